//! Golden closed-loop runs: every shipped scenario at a fixed seed, plans A, B and C, against
//! the metrics recorded in `tests/golden/metrics.json`.
//!
//! A change that moves a metric fails here until the change is understood and the record is
//! regenerated with
//!
//! ```text
//! PHANTASIS_BLESS=1 cargo test --release -p phantasis-runner --test golden
//! ```
//!
//! Floats compare to 1e-6 relative (plus 1e-9 absolute), booleans and counts exactly. The
//! wall-clock solve times are not recorded.
//!
//! The active-set solve is warm started across replans; started cold it returns the same
//! optima to their accuracy, not bit for bit, so the record must agree with the same runs
//! started cold (`SolverOptions::warm_start` off) by the same rule on every metric.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use phantasis_runner::planner::{SolverOptions, Workspace};
use phantasis_runner::scenario::Scenario;
use phantasis_runner::{draw_instance, episode, metrics, model::Policy, Driver};
use serde_json::Value;

const SEED: u64 = 7;

fn record_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/metrics.json")
}

fn read_record(path: &Path) -> BTreeMap<String, Value> {
    let text = std::fs::read_to_string(path).expect("the golden record exists");
    serde_json::from_str(&text).expect("valid record")
}

/// The metrics of `got` that differ from `want`'s, for every metric `want` records.
fn moved(got: &BTreeMap<String, Value>, want: &BTreeMap<String, Value>) -> Vec<String> {
    let mut diffs = Vec::new();
    for (key, want) in want {
        let got = &got[key];
        for (metric, w) in want.as_object().expect("object") {
            let g = &got[metric];
            if !close(g, w) {
                diffs.push(format!("{key} {metric}: recorded {w}, now {g}"));
            }
        }
    }
    diffs
}

fn current() -> BTreeMap<String, Value> {
    runs(SolverOptions::default())
}

/// The metrics of every shipped scenario at `SEED`, plans A, B and C, solved with `options`.
fn runs(options: SolverOptions) -> BTreeMap<String, Value> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("scenarios/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    let mut out = BTreeMap::new();
    for file in files {
        let scenario = Scenario::load(&file).expect("shipped scenario validates");
        let instance = draw_instance(&scenario, SEED);
        for policy in [Policy::A, Policy::B, Policy::C] {
            let record = episode(
                &instance,
                Driver::Planner(policy),
                SEED,
                &mut Workspace::with_options(options),
            )
            .expect("episode runs");
            let mut m = serde_json::to_value(metrics::compute(&instance, &record))
                .expect("metrics serialize");
            let map = m.as_object_mut().expect("metrics are an object");
            map.remove("solve_us_p50");
            map.remove("solve_us_max");
            out.insert(format!("{}/{policy}", scenario.name()), m);
        }
    }
    out
}

fn close(got: &Value, want: &Value) -> bool {
    match (got, want) {
        (Value::Number(g), Value::Number(w)) => {
            let (g, w) = (
                g.as_f64().unwrap_or(f64::NAN),
                w.as_f64().unwrap_or(f64::NAN),
            );
            (g - w).abs() <= 1e-9 + 1e-6 * w.abs()
        }
        _ => got == want,
    }
}

#[test]
fn shipped_scenarios_match_their_recorded_metrics() {
    let now = current();
    if std::env::var_os("PHANTASIS_BLESS").is_some() {
        std::fs::create_dir_all(record_path().parent().expect("dir")).expect("create dir");
        let text = serde_json::to_string_pretty(&now).expect("serialize") + "\n";
        std::fs::write(record_path(), text).expect("write record");
        return;
    }
    let recorded = read_record(&record_path());
    assert_eq!(
        recorded.keys().collect::<Vec<_>>(),
        now.keys().collect::<Vec<_>>(),
        "scenario/plan set changed"
    );
    let diffs = moved(&now, &recorded);
    assert!(diffs.is_empty(), "metrics moved:\n{}", diffs.join("\n"));
}

#[test]
fn record_agrees_with_cold_started_solves() {
    let cold = runs(SolverOptions {
        warm_start: false,
        ..SolverOptions::default()
    });
    let recorded = read_record(&record_path());
    assert_eq!(
        cold.keys().collect::<Vec<_>>(),
        recorded.keys().collect::<Vec<_>>(),
        "scenario/plan set changed"
    );
    let diffs = moved(&cold, &recorded);
    assert!(diffs.is_empty(), "metrics moved:\n{}", diffs.join("\n"));
}
