//! `phantasis regress`: the unchanged code passes its own baseline, a baseline better than
//! the code fails naming the metric, a changed scenario file fails asking for `--update`,
//! and a missing baseline is an input fault.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::phantasis;

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A baseline of phantom_ahead (a copy in a fresh directory), 4 runs × A, B, C.
fn recorded() -> (tempfile::TempDir, PathBuf, PathBuf) {
    let dir = tempfile::tempdir().expect("tempdir");
    let scenarios = dir.path().join("scenarios");
    std::fs::create_dir_all(&scenarios).expect("mkdir");
    let file = scenarios.join("phantom_ahead.toml");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/phantom_ahead.toml"),
        &file,
    )
    .expect("copy scenario");
    let baseline = dir.path().join("results/baseline.json");
    let o = phantasis(&[
        "regress",
        "--baseline",
        baseline.to_str().expect("utf-8"),
        "--update",
        file.to_str().expect("utf-8"),
        "--runs",
        "4",
        "--threads",
        "2",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    (dir, baseline, file)
}

fn regress(baseline: &Path) -> Output {
    phantasis(&["regress", "--baseline", baseline.to_str().expect("utf-8")])
}

#[test]
fn unchanged_code_passes_and_a_better_baseline_fails_naming_the_metric() {
    let (_dir, baseline, _) = recorded();
    let json = std::fs::read_to_string(&baseline).expect("baseline");
    assert!(
        json.contains("\"path\": \"../scenarios/phantom_ahead.toml\""),
        "{json}"
    );
    let o = regress(&baseline);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}{}",
        text(&o.stdout),
        text(&o.stderr)
    );
    assert!(text(&o.stdout).contains("no number changed"));

    // Make the baseline better than the code: one event fewer in the first rate where more
    // is worse and that has an event.
    let mut value: serde_json::Value = serde_json::from_str(&json).expect("json");
    let mut edited = None;
    'find: for s in value["scenarios"].as_array_mut().expect("scenarios") {
        let scenario = s["scenario"].as_str().expect("name").to_string();
        for g in s["groups"].as_array_mut().expect("groups") {
            let plan = g["plan"].as_str().expect("plan").to_string();
            let truth = if g["suspect_real"].as_bool() == Some(true) {
                "real"
            } else {
                "phantom"
            };
            for metric in ["collision", "harsh_brake"] {
                let count = g["rates"][metric]["count"].as_u64().expect("count");
                if count > 0 {
                    g["rates"][metric]["count"] = (count - 1).into();
                    edited = Some(format!("{scenario} {plan} {truth} {metric}"));
                    break 'find;
                }
            }
        }
    }
    let edited = edited.expect("some run collided or braked harshly");
    std::fs::write(
        &baseline,
        serde_json::to_string_pretty(&value).expect("json"),
    )
    .expect("write");
    let o = regress(&baseline);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stdout));
    assert!(
        text(&o.stderr).contains(&edited),
        "`{edited}` not named: {}",
        text(&o.stderr)
    );
    assert!(text(&o.stdout).contains("REGRESSION"));

    // --update records the code's numbers again, and the gate passes.
    let o = phantasis(&[
        "regress",
        "--baseline",
        baseline.to_str().expect("utf-8"),
        "--update",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert_eq!(std::fs::read_to_string(&baseline).expect("baseline"), json);
}

#[test]
fn a_changed_scenario_file_fails_asking_for_update() {
    let (_dir, baseline, file) = recorded();
    let mut source = std::fs::read_to_string(&file).expect("scenario");
    source.push_str("\n# edited\n");
    std::fs::write(&file, source).expect("write");
    let o = regress(&baseline);
    assert_eq!(o.status.code(), Some(1));
    let stderr = text(&o.stderr);
    assert!(
        stderr.contains("content hash") && stderr.contains("--update"),
        "{stderr}"
    );
}

#[test]
fn a_missing_baseline_or_a_stray_flag_is_an_input_fault() {
    let dir = tempfile::tempdir().expect("tempdir");
    let missing = dir.path().join("none.json");
    let o = regress(&missing);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("--update"));
    let o = phantasis(&[
        "regress",
        "--baseline",
        missing.to_str().expect("utf-8"),
        "--runs",
        "3",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("only with --update"));
}
