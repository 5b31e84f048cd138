//! What the batch layer's tests share: the shipped scenarios (as the runner's tests load
//! them), settings, a batch run to its end, sinks that count runs or stop a batch, a fast
//! stand-in for the per-run function whose metrics are a closed form of (plan, run index),
//! and a directory reader.

#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use phantasis_batch::batch::Batch;
use phantasis_batch::codec::Schema;
use phantasis_batch::config::RunConfig;
use phantasis_batch::engine::{run_mc, Job, Selection};
use phantasis_batch::grid::{cell_scenarios, AxisSpec, Grid, GridAxes};
use phantasis_batch::row::{RunRow, ScenarioSet};
use phantasis_batch::settings::{Plans, Settings, SettingsBuilder};
use phantasis_batch::sink::Sink;
use phantasis_batch::work::Work;
use phantasis_model::Policy;
use phantasis_planner::{SolvePath, Workspace};
use phantasis_runner::diagnostics::Diagnostics;
use phantasis_runner::metrics::Metrics;
use phantasis_runner::replan_times::ReplanTimes;
use phantasis_runner::RunError;
use phantasis_scenario::Scenario;

#[path = "../../../runner/tests/common/mod.rs"]
mod runner;

pub use runner::scenario;

/// The grid of `axes` and the scenario of each of its cells, for a sweep of `set`'s one
/// scenario.
pub fn grid_of(set: &ScenarioSet, axes: Vec<AxisSpec>) -> (Grid, Vec<Scenario>) {
    let grid = GridAxes { axes }.build().expect("valid grid");
    let cells = cell_scenarios(&set.scenarios()[0], &grid).expect("valid cells");
    (grid, cells)
}

/// The columns of `work`'s rows, as its configuration records them.
pub fn schema(work: &Work<'_>) -> Schema {
    RunConfig::of(work).schema()
}

/// Runs of the stand-in's batches; runs `0..RUNS/2` have a phantom suspect, the rest a real one.
pub const RUNS: u64 = 10;

/// The code version the tests write into summaries, logs and shard manifests.
pub const VERSION: &str = "0.0.0 (test)";

/// The shipped scenarios `names` as the set of a batch.
pub fn scenarios(names: &[&str]) -> ScenarioSet {
    ScenarioSet::new(names.iter().map(|n| scenario(n)).collect()).expect("distinct names")
}

/// Valid settings: `runs` per scenario, `plans`, on `threads` workers, from `base_seed`,
/// logging the `log_worst` worst runs.
pub fn settings(
    runs: u64,
    plans: &[Policy],
    threads: usize,
    base_seed: u64,
    log_worst: usize,
) -> Settings {
    SettingsBuilder {
        runs,
        plans: Plans::new(plans.iter().copied()).expect("valid plans"),
        threads,
        base_seed,
        log_worst,
    }
    .build()
    .expect("valid settings")
}

/// The whole Monte Carlo of `set` with `settings` and the per-run function `run`.
pub fn mc<F>(set: &ScenarioSet, settings: &Settings, run: F) -> Batch
where
    F: Fn(&Job<'_>, &mut Workspace) -> Result<Metrics, RunError> + Sync,
{
    let never = AtomicBool::new(false);
    run_mc(
        &Work::mc(set, settings),
        Selection::default(),
        &[],
        &never,
        run,
    )
    .expect("batch runs")
}

/// A sink that counts the runs that finished and sets `stop` once `limit` did.
pub struct StopAfter<'a> {
    /// The stop flag of the batch.
    pub stop: &'a AtomicBool,
    /// Runs after which to stop (`usize::MAX`: never).
    pub limit: usize,
    /// Runs finished so far.
    pub done: AtomicUsize,
}

impl<'a> StopAfter<'a> {
    /// Stops the batch of `stop` once `limit` runs finished.
    pub fn new(stop: &'a AtomicBool, limit: usize) -> StopAfter<'a> {
        StopAfter {
            stop,
            limit,
            done: AtomicUsize::new(0),
        }
    }

    /// Runs finished so far.
    pub fn count(&self) -> usize {
        self.done.load(Ordering::SeqCst)
    }
}

impl Sink for StopAfter<'_> {
    fn finished(&self, _cell: usize, _row: &RunRow) {
        if self.done.fetch_add(1, Ordering::SeqCst) + 1 == self.limit {
            self.stop.store(true, Ordering::SeqCst);
        }
    }
}

/// Replans of a stand-in run as a closed form of (plan index `p`, run index): 3 to 7
/// replans, solve times spread over 1 µs to about 16 ms, every deciding stage.
pub fn stand_in_replans(p: u64, run_index: u64) -> Vec<(u64, SolvePath)> {
    let stages = [
        SolvePath::Certificate,
        SolvePath::ClarabelFast,
        SolvePath::ClarabelDefault,
        SolvePath::Hold,
        SolvePath::PlanZ,
    ];
    (0..3 + run_index % 5)
        .map(|i| {
            let us = 1 + (run_index * 7919 + i * 104_729 + p * 1_299_709) % 16_000;
            (us, stages[((run_index + i + p) % 5) as usize])
        })
        .collect()
}

/// Metrics as a closed form of (plan, run index).
pub fn stand_in(plan: Policy, run_index: u64) -> Metrics {
    let p = match plan {
        Policy::A => 0.0,
        Policy::B => 1.0,
        _ => 2.0,
    };
    let decel = p + run_index as f64 / 4.0;
    let mut replans = ReplanTimes::default();
    for (us, path) in stand_in_replans(p as u64, run_index) {
        replans.add(us, path);
    }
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
        solve_us_max: replans.max_us(),
        replans,
        suspect_real: run_index >= RUNS / 2,
        time_to_cross: None,
        diagnostics: Diagnostics {
            avoidable: (run_index >= RUNS / 2).then_some(run_index % 3 == 0),
            detect_dist: Some(10.0 + run_index as f64),
            plan_z_solver: u32::from(plan == Policy::C),
            ..Diagnostics::default()
        },
    }
}

/// The stand-in as a per-run function.
pub fn stand_in_run(job: &Job<'_>, _: &mut Workspace) -> Result<Metrics, RunError> {
    Ok(stand_in(job.plan, job.run_index))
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
