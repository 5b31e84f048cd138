//! `phantasis sweep`: invalid grids exit 2 naming the flag and write nothing; a valid grid
//! writes one CSV row per cell × plan and the figures.

mod common;

use std::path::{Path, PathBuf};

use common::phantasis;

fn scenario() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/phantom_ahead.toml")
}

/// Runs a sweep into a fresh directory with `extra` flags; expects exit 2 and `flag` named
/// on stderr, and that nothing was written.
fn rejected(extra: &[&str], flag: &str) {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("out");
    let file = scenario();
    let mut args = vec![
        "sweep",
        file.to_str().expect("utf-8 path"),
        "--runs",
        "1",
        "--out",
        out.to_str().expect("utf-8 path"),
    ];
    args.extend_from_slice(extra);
    let o = phantasis(&args);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{extra:?}: {stderr}");
    assert!(
        stderr.contains(flag),
        "{extra:?}: `{flag}` not named in: {stderr}"
    );
    assert!(o.stdout.is_empty(), "{extra:?}");
    assert!(!out.exists(), "{extra:?}: wrote {}", out.display());
}

#[test]
fn invalid_grids_exit_2_naming_the_flag() {
    rejected(
        &["--tp", "1.3", "--fp", "0.5"],
        "--tp 1.3: sensor.tp = 1.3 is outside [0, 1]",
    );
    rejected(
        &["--tp", "0.9", "--fp", "-0.2"],
        "--fp -0.2: sensor.fp = -0.2 is outside [0, 1]",
    );
    rejected(&["--tp", "", "--fp", "0.5"], "--tp: empty list");
    rejected(&["--tp", "0.9,,0.8", "--fp", "0.5"], "--tp");
    rejected(&["--tp", "0.9", "--fp", "x"], "--fp: `x` is not a number");
    rejected(
        &["--tp", "0.9", "--fp", "nan"],
        "--fp nan: sensor.fp = NaN is not a finite number",
    );
    rejected(
        &["--tp", "1", "--fp", "1"],
        "--fp 1.0: sensor.fp = 1 with sensor.tp = 1",
    );
    rejected(
        &["--tp", "0.9", "--fp", "0.5", "--prior", "1"],
        "--prior 1.0: tracker.birth_prior = 1 is outside (0, 1)",
    );
    rejected(
        &[
            "--tp",
            "0.9",
            "--fp",
            "0.5",
            "--assumed-tp",
            "0",
            "--assumed-fp",
            "0",
        ],
        "--assumed-fp 0.0: tracker.assumed_rates.fp = 0 with tracker.assumed_rates.tp = 0",
    );
    rejected(
        &["--tp", "0.9", "--fp", "0.5", "--assumed-tp", "2"],
        "--assumed-tp 2.0: tracker.assumed_rates.tp = 2 is outside [0, 1]",
    );
    rejected(
        &["--tp", "0.9", "--fp", "0.5", "--plans", "A,X"],
        "--plans: `X` is not a plan",
    );
    rejected(
        &["--tp", "0.9", "--fp", "0.5", "--plans", "A,Z"],
        "--plans: plan Z",
    );
    rejected(
        &["--tp", "0.9", "--fp", "0.5,0.5"],
        "--fp: sensor.fp: a value is given twice",
    );
    // Any field, any value; and no axis at all.
    rejected(
        &["--grid", "planner.b_safe=4,9.5"],
        "--grid planner.b_safe=9.5: planner.b_safe = 9.5 is above planner.b_z = 8",
    );
    rejected(
        &["--grid", "planner.weighting=paper,sometimes"],
        "--grid planner.weighting=sometimes: planner.weighting = \"sometimes\" is unknown",
    );
    rejected(
        &["--grid", "planner.p_confirm"],
        "--grid: `planner.p_confirm` is not PATH=V1,V2,...",
    );
    rejected(
        &["--grid", "planner.nope=1,2"],
        "--grid planner.nope=1: planner.nope is unknown",
    );
    rejected(&["--plans", "A"], "--grid: no axis given");
    rejected(
        &["--tp", "0.8,0.9", "--grid", "sensor.tp=0.5"],
        "--grid: sensor.tp: is swept twice (also by --tp sensor.tp)",
    );
    rejected(
        &["--grid", "sensor.tp=0.5,0.8", "--set", "sensor.tp=0.7"],
        "--set sensor.tp=0.7: sets sensor.tp, as --grid sensor.tp=0.5 does",
    );
    rejected(
        &["--grid", "planner.b_safe=4", "--set", "sensor.fp=2"],
        "--set sensor.fp=2: sensor.fp = 2 is outside [0, 1]",
    );
}

#[test]
fn a_grid_writes_one_row_per_cell_and_plan_and_the_figures() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("sweep");
    let file = scenario();
    let o = phantasis(&[
        "sweep",
        file.to_str().expect("utf-8 path"),
        "--tp",
        "0.95,0.8",
        "--fp",
        "0.3",
        "--runs",
        "2",
        "--plans",
        "C,B",
        "--threads",
        "2",
        "--out",
        out.to_str().expect("utf-8 path"),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let csv = std::fs::read_to_string(out.join("sweep.csv")).expect("sweep.csv");
    let header: Vec<&str> = csv.lines().next().expect("header").split(',').collect();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(
        &header[..6],
        [
            "scenario",
            "plan",
            "sensor.tp",
            "sensor.fp",
            "runs",
            "failed"
        ]
    );
    // 2 cells × 2 plans, tp ascending, plans in order; every cell ran 2 runs.
    let keys: Vec<(&str, &str, &str)> = rows.iter().map(|r| (r[1], r[2], r[3])).collect();
    assert_eq!(
        keys,
        vec![
            ("B", "0.8", "0.3"),
            ("C", "0.8", "0.3"),
            ("B", "0.95", "0.3"),
            ("C", "0.95", "0.3")
        ]
    );
    let at = |name: &str| header.iter().position(|c| *c == name).expect(name);
    for r in &rows {
        let n = |name: &str| r[at(name)].parse::<u64>().expect("count");
        assert_eq!(n("all_n"), 2);
        assert_eq!(n("phantom_n") + n("real_n"), 2);
        // C's row holds C − B on the 2 seeds; B's row has no difference.
        let pairs = r[at("all_pairs_minus_B")];
        assert_eq!(pairs, if r[1] == "C" { "2" } else { "" });
    }
    for svg in ["collision.svg", "harsh_brake.svg"] {
        let text = std::fs::read_to_string(out.join(svg)).expect("figure");
        assert!(text.starts_with("<svg"), "{svg}");
    }
    // Without plan A there is no advantage map; the grid varies along tp alone (fp holds
    // one value), so it has a line plot.
    assert!(!out.join("advantage.svg").exists());
    assert!(out.join("lines.svg").exists());
    let runs = std::fs::read_to_string(out.join("runs.csv")).expect("runs.csv");
    assert_eq!(runs.lines().count(), 1 + 2 * 2 * 2);
    assert!(
        runs.starts_with("cell,sensor.tp,sensor.fp,scenario,"),
        "{runs}"
    );
}
