//! What the runner's tests share: the shipped scenarios, one closed-loop episode's metrics,
//! a fast stand-in for the per-run function whose metrics are a closed form of (plan, run
//! index), and a directory reader.

#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use phantasis_runner::metrics::Metrics;
use phantasis_runner::model::Policy;
use phantasis_runner::scenario::Scenario;

/// Runs of the stand-in's batches; runs `0..RUNS/2` have a phantom suspect, the rest a real one.
pub const RUNS: u64 = 10;

/// A shipped scenario by name.
pub fn scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(format!("{name}.toml"));
    Scenario::load(&path).expect("shipped scenario validates")
}

/// The metrics of one closed-loop episode of `s` at `seed` driven by `policy`.
pub fn closed_loop(s: &Scenario, policy: Policy, seed: u64) -> Metrics {
    let instance = phantasis_runner::draw_instance(s, seed);
    let record = phantasis_runner::episode(
        &instance,
        phantasis_runner::Driver::Planner(policy),
        seed,
        &mut phantasis_runner::planner::Workspace::default(),
    )
    .expect("episode runs");
    phantasis_runner::metrics::compute(&record)
}

/// Metrics as a closed form of (plan, run index).
pub fn stand_in(plan: Policy, run_index: u64) -> Metrics {
    let p = match plan {
        Policy::A => 0.0,
        Policy::B => 1.0,
        _ => 2.0,
    };
    let decel = p + run_index as f64 / 4.0;
    Metrics {
        collision: plan == Policy::A && run_index % 4 == 1,
        impact_speed: 0.0,
        min_gap: if run_index % 2 == 0 {
            f64::INFINITY
        } else {
            run_index as f64
        },
        min_ttc: f64::INFINITY,
        max_decel: decel,
        max_jerk: 2.0 * decel,
        rms_jerk: 0.5,
        harsh_brake: decel > 4.05,
        comfort_ok: decel <= 4.05,
        time_lost: 0.1 * p,
        plan_z_count: 0,
        solve_us_p50: 1,
        solve_us_max: 2,
        suspect_real: run_index >= RUNS / 2,
        time_to_cross: None,
    }
}

/// Every file under `dir`, relative path to bytes.
pub fn files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).expect("readable") {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let rel = path.strip_prefix(dir).expect("inside").to_path_buf();
                out.insert(rel, std::fs::read(&path).expect("readable"));
            }
        }
    }
    out
}

/// Asserts that two directories hold the same files with the same bytes, but for `except`.
pub fn assert_same_files(a: &Path, b: &Path, except: &[&str]) {
    let mut fa = files(a);
    let mut fb = files(b);
    for name in except {
        fa.remove(Path::new(name));
        fb.remove(Path::new(name));
    }
    assert_eq!(
        fa.keys().collect::<Vec<_>>(),
        fb.keys().collect::<Vec<_>>(),
        "file sets of {} and {}",
        a.display(),
        b.display()
    );
    for (name, bytes) in &fa {
        assert!(bytes == &fb[name], "{} differs", name.display());
    }
}
