//! The command line's contract: input faults exit 2 with one line per problem naming the file,
//! line and field, print nothing on stdout and write no file; valid input exits 0.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{phantasis, phantasis_stdin};

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const SUSPECT: &str = r#"
[suspect]
id = 1
p_real = 0.5
ghost_duration_s = 1.0
s_m = 40.0
d_m = 0.0
length_m = 4.5
width_m = 1.8
speed = { kind = "stopped" }
lateral = { kind = "keep" }
"#;

fn write(dir: &Path, name: &str, text: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write fixture");
    path
}

/// Asserts an input fault: exit 2, nothing on stdout, no panic, the expected stderr lines.
fn assert_fault(o: &Output, expected_lines: &[&str]) {
    assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(o));
    assert!(
        o.stdout.is_empty(),
        "stdout must stay empty: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    let err = stderr(o);
    assert!(!err.contains("panicked"), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), expected_lines.len(), "{err}");
    for (line, want) in lines.iter().zip(expected_lines) {
        assert!(line.contains(want), "`{line}` should contain `{want}`");
    }
}

#[test]
fn every_shipped_scenario_validates() {
    let mut files: Vec<String> = std::fs::read_dir(scenarios())
        .expect("scenarios/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| p.display().to_string())
        .collect();
    files.sort();
    assert!(files.len() >= 5);
    let args: Vec<&str> = std::iter::once("validate")
        .chain(files.iter().map(String::as_str))
        .collect();
    let o = phantasis(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn a_bad_value_names_file_line_and_field() {
    let dir = tempfile::tempdir().expect("tempdir");
    let text = format!("name = \"bad\"\n[sensor]\ntp = 1.3\nfp = 0.6\n{SUSPECT}");
    let bad = write(dir.path(), "bad.toml", text.as_bytes());
    let bad_s = bad.display().to_string();
    let o = phantasis(&["validate", &bad_s]);
    assert_fault(
        &o,
        &[&format!("{bad_s}:3:1: sensor.tp = 1.3 is outside [0, 1]")],
    );
    for cmd in ["sim", "sense"] {
        let o = phantasis(&[cmd, &bad_s]);
        assert_fault(
            &o,
            &[&format!("{bad_s}:3:1: sensor.tp = 1.3 is outside [0, 1]")],
        );
    }
}

#[test]
fn missing_and_binary_files_give_one_line() {
    let dir = tempfile::tempdir().expect("tempdir");
    let missing = dir.path().join("nope.toml").display().to_string();
    let binary = write(
        dir.path(),
        "blob.toml",
        &[0x7f, b'E', b'L', b'F', 0, 1, 2, 0xff],
    )
    .display()
    .to_string();
    for cmd in ["validate", "sim", "sense"] {
        assert_fault(
            &phantasis(&[cmd, &missing]),
            &[&format!("{missing}: cannot be read")],
        );
        assert_fault(&phantasis(&[cmd, &binary]), &[&binary]);
    }
    let o = phantasis(&["run", &missing, "--plan", "C"]);
    assert_fault(&o, &[&missing]);
}

#[test]
fn run_rejects_plan_z_and_unknown_plans_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let file = scenarios().join("phantom_ahead.toml").display().to_string();
    let mcap = dir.path().join("out.mcap");
    let mcap_s = mcap.display().to_string();
    for plan in ["Z", "Q"] {
        let o = phantasis(&["run", &file, "--plan", plan, "--mcap", &mcap_s]);
        assert_eq!(o.status.code(), Some(2));
        assert!(o.stdout.is_empty());
        assert!(stderr(&o).contains("plan"), "{}", stderr(&o));
    }
    assert_eq!(
        std::fs::read_dir(dir.path()).expect("dir").count(),
        0,
        "nothing may be written"
    );
}

#[test]
fn plan_reads_a_request_and_rejects_bad_fields() {
    let ok = r#"{"detector": {"tp": 0.9, "fp": 0.1}, "policy": "A", "pinned": [0.0, 1.0, 2.0]}"#;
    let o = phantasis_stdin(&["plan", "--input", "-"], ok);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON document");
    assert_eq!(v["policy"], "A");
    // With no object the optimum holds the pinned speed of 10 m/s (v_ref 13.9 pulls it up):
    // the plan never slows below the pins' speed and respects v_max.
    let v_plan: Vec<f64> = v["branches"][0]["v"]
        .as_array()
        .expect("v")
        .iter()
        .map(|x| x.as_f64().expect("f64"))
        .collect();
    assert_eq!(v_plan.len(), 59);
    assert!(
        v_plan.iter().all(|x| (9.999..=16.7 + 1e-6).contains(x)),
        "{v_plan:?}"
    );

    let bad = [
        (
            r#"{"detector": {"tp": 1.9, "fp": 0.1}, "policy": "A", "pinned": [0.0, 1.0, 2.0]}"#,
            "detector.tp",
        ),
        (
            r#"{"detector": {"tp": 0.9, "fp": 0.1}, "policy": "A", "pinned": [0.0, 1.0]}"#,
            "pinned",
        ),
        (
            r#"{"detector": {"tp": 0.9, "fp": 0.1}, "policy": "A", "pinned": [0.0, 2.0, 1.0]}"#,
            "pinned",
        ),
        (
            r#"{"detector": {"tp": 0.9, "fp": 0.1}, "policy": "A", "pinned": [0.0, 1.0, 2.0], "extra": 1}"#,
            "extra",
        ),
    ];
    for (input, field) in bad {
        let o = phantasis_stdin(&["plan", "--input", "-"], input);
        assert_eq!(o.status.code(), Some(2), "{input}");
        assert!(o.stdout.is_empty(), "{input}");
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(field), "`{err}` should name `{field}`");
    }
}
