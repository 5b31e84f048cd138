//! Files that cannot be scenarios, and the report of `phantasis validate`.

mod common;

use std::path::{Path, PathBuf};

use common::{line_of, BASE};
use phantasis_scenario::{validate_files, Scenario};

fn one_line(path: &Path) -> String {
    let err = Scenario::load(path).unwrap_err();
    assert_eq!(err.problems.len(), 1);
    let line = err.to_string();
    assert_eq!(line.lines().count(), 1);
    line
}

#[test]
fn missing_file_is_one_line_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nothere.toml");
    let line = one_line(&path);
    assert!(
        line.starts_with(&format!("{}: cannot be read: ", path.display())),
        "{line}"
    );
}

#[test]
fn binary_and_non_utf8_files_are_one_line_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    let binary = dir.path().join("image.toml");
    std::fs::write(
        &binary,
        [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a, 0, 0, 0, 13],
    )
    .unwrap();
    assert_eq!(
        one_line(&binary),
        format!(
            "{}: is not a text file (it contains NUL bytes)",
            binary.display()
        )
    );

    let latin1 = dir.path().join("latin1.toml");
    std::fs::write(&latin1, b"name = \"caf\xe9\"\n").unwrap();
    assert_eq!(
        one_line(&latin1),
        format!(
            "{}: is not UTF-8 text (invalid byte at offset 11)",
            latin1.display()
        )
    );

    // A directory is not a file either.
    assert!(
        one_line(dir.path()).starts_with(&format!("{}: cannot be read: ", dir.path().display()))
    );
}

#[test]
fn validate_reports_ok_lines_and_every_problem() {
    let dir = tempfile::tempdir().unwrap();
    let good = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/phantom_ahead.toml");
    let bad = dir.path().join("bad.toml");
    let text = BASE
        .replace("tp = 0.9", "tp = 1.3")
        .replace("length_m = 4.5", "length_m = 0.0");
    std::fs::write(&bad, &text).unwrap();
    let missing = dir.path().join("missing.toml");

    let v = validate_files(&[good.clone(), bad.clone(), missing.clone()]);
    assert_eq!(v.ok, [format!("{}: ok", good.display())]);
    let lines: Vec<String> = v.problems.iter().map(|p| p.to_string()).collect();
    assert_eq!(lines.len(), 3);
    let b = bad.display();
    assert_eq!(
        lines[0],
        format!(
            "{b}:{}:1: sensor.tp = 1.3 is outside [0, 1]",
            line_of(&text, "tp = 1.3")
        )
    );
    assert_eq!(
        lines[1],
        format!(
            "{b}:{}:1: suspect.length_m = 0 is outside (0, inf)",
            line_of(&text, "length_m = 0.0")
        )
    );
    assert!(lines[2].starts_with(&format!("{}: cannot be read: ", missing.display())));
    assert_eq!(v.exit_code(), 2);

    let all_good = validate_files(&[good.clone(), good]);
    assert_eq!(
        (
            all_good.ok.len(),
            all_good.problems.len(),
            all_good.exit_code()
        ),
        (2, 0, 0)
    );
}
