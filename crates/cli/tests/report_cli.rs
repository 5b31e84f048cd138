//! What `mc`, `sweep` and `run` print and write for a person or a tool: progress lines and
//! JSON on stderr, the batch size as given and the headline at the end (checked against
//! summary.json), the report page with every figure inline, `run --json`'s infinite and
//! not-applicable values, and the code version in `--version`, summary.json and the logs.

mod common;

use common::phantasis;

use std::path::{Path, PathBuf};
use std::process::Output;

use base64::Engine as _;
use serde_json::Value;

fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(format!("{name}.toml"))
        .display()
        .to_string()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A small `mc` of crosswalk and occluded_intersection into `out` with `progress`.
fn mc(out: &Path, progress: &str) -> Output {
    let o = phantasis(&[
        "mc",
        &scenario("crosswalk"),
        &scenario("occluded_intersection"),
        "--runs",
        "4",
        "--threads",
        "2",
        "--log-worst",
        "1",
        "--progress",
        progress,
        "--out",
        &out.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    o
}

#[test]
fn mc_prints_its_size_as_given_and_the_headline_of_its_summary() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("mc");
    let o = mc(&out, "lines");
    let stdout = text(&o.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(
        lines[0],
        "4 runs x 3 plans x 2 scenarios = 24 runs, all finished"
    );
    assert!(lines[1].starts_with("in ") && lines[1].contains(": index.html, summary.md"));
    // The headline: per scenario and suspect the collision and harsh-brake rates (%) and the
    // mean time lost of plans A, B, C, as summary.json has them.
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("json"))
            .expect("JSON");
    let mut rows = 0;
    for s in summary["scenarios"].as_array().expect("scenarios") {
        let name = s["scenario"].as_str().expect("name");
        let at = lines
            .iter()
            .position(|l| *l == name)
            .expect("scenario line");
        let suspect_rows: Vec<&str> = lines[at + 1..]
            .iter()
            .take_while(|l| l.starts_with("  "))
            .copied()
            .collect();
        let kind = s["kind"].as_str().expect("kind");
        let mut next = suspect_rows.iter();
        for real in [false, true] {
            let groups: Vec<&Value> = s["groups"]
                .as_array()
                .expect("groups")
                .iter()
                .filter(|g| g["suspect_real"] == real)
                .collect();
            if groups.iter().all(|g| g["runs"] == 0) {
                continue;
            }
            let line = next.next().expect("a row per suspect that occurs");
            let label = match (kind, real) {
                ("existence", false) => "phantom",
                ("existence", true) => "real",
                (_, false) => "no car",
                (_, true) => "car",
            };
            let rest = line.trim_start().strip_prefix(label).expect("label first");
            let numbers: Vec<&str> = rest.split_whitespace().collect();
            assert_eq!(numbers.len(), 9, "{line}");
            for (p, g) in groups.iter().enumerate() {
                let collision = g["rates"]["collision"]["rate"].as_f64().expect("rate");
                let harsh = g["rates"]["harsh_brake"]["rate"].as_f64().expect("rate");
                let lost = g["means"]["time_lost"]["mean"].as_f64().expect("mean");
                assert_eq!(numbers[p], reading(100.0 * collision, 1), "{line}");
                assert_eq!(numbers[3 + p], reading(100.0 * harsh, 1), "{line}");
                assert_eq!(numbers[6 + p], reading(lost, 2), "{line}");
            }
            rows += 1;
        }
        assert!(next.next().is_none(), "{name}: no extra row");
    }
    assert!(rows >= 3, "{stdout}");
    // Progress off a terminal: lines, the last one at the end.
    let stderr = text(&o.stderr);
    let last = stderr.lines().last().expect("a progress line");
    assert!(
        last.starts_with("progress: 24/24 runs (100.0 %), "),
        "{last}"
    );
    assert!(
        last.contains(" runs/s, elapsed ") && last.ends_with(" s"),
        "{last}"
    );
}

/// `x` with `decimals` decimals, without the sign of a zero (a reader's number).
fn reading(x: f64, decimals: usize) -> String {
    let t = format!("{x:.decimals$}");
    if t.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        t.trim_start_matches('-').to_string()
    } else {
        t
    }
}

#[test]
fn progress_json_is_one_object_per_line_and_none_is_silent() {
    let dir = tempfile::tempdir().expect("tmp");
    let o = mc(&dir.path().join("json"), "json");
    let objects: Vec<Value> = text(&o.stderr)
        .lines()
        .map(|l| serde_json::from_str(l).expect("every line is one JSON object"))
        .collect();
    let last = objects.last().expect("a final object");
    assert_eq!(last["done"], 24);
    assert_eq!(last["total"], 24);
    assert_eq!(last["finished"], true);
    assert_eq!(last["eta_s"], 0.0);
    let rate = last["runs_per_s"].as_f64().expect("rate");
    let elapsed = last["elapsed_s"].as_f64().expect("elapsed");
    assert!(rate > 0.0 && elapsed >= 0.0);
    let quiet = mc(&dir.path().join("none"), "none");
    assert!(quiet.stderr.is_empty(), "{}", text(&quiet.stderr));
}

#[test]
fn the_report_page_holds_every_figure_and_links_every_worst_log() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("mc");
    mc(&out, "none");
    let html = std::fs::read_to_string(out.join("index.html")).expect("index.html");
    assert!(html.starts_with("<!DOCTYPE html>"));
    for name in ["crosswalk", "occluded_intersection"] {
        let svg = std::fs::read(out.join("plots").join(format!("{name}.svg"))).expect("svg");
        let data = base64::engine::general_purpose::STANDARD.encode(&svg);
        assert!(
            html.contains(&format!("data:image/svg+xml;base64,{data}\"")),
            "{name}: the page holds the figure byte for byte"
        );
    }
    let logs: Vec<PathBuf> = std::fs::read_dir(out.join("logs"))
        .expect("logs")
        .map(|e| e.expect("entry").path())
        .collect();
    assert_eq!(logs.len(), 2 * 3, "one worst run per plan and scenario");
    for log in logs {
        let name = log
            .file_name()
            .expect("name")
            .to_string_lossy()
            .into_owned();
        assert!(html.contains(&format!("href=\"logs/{name}\"")), "{name}");
    }
    // The scenario's meaning of the letters and the suspect, not the existence wording.
    assert!(html.contains("A (ignores the occlusion)"));
    assert!(html.contains("a car on the cross street"));
    // Self-contained: nothing is fetched, nothing runs.
    for remote in ["src=\"http", "href=\"http", "<link", "<script"] {
        assert!(!html.contains(remote), "{remote}");
    }
}

#[test]
fn a_sweep_writes_its_page_and_prints_its_size_and_headline() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("sweep");
    let o = phantasis(&[
        "sweep",
        &scenario("phantom_ahead"),
        "--tp",
        "0.9",
        "--fp",
        "0.2,0.6",
        "--runs",
        "2",
        "--progress",
        "json",
        "--out",
        &out.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    assert!(
        stdout.starts_with("2 runs x 3 plans x 2 cells = 12 runs, all finished, of phantom_ahead"),
        "{stdout}"
    );
    assert!(
        stdout.contains("\nsensor.tp=0.9 sensor.fp=0.2\n")
            && stdout.contains("\nsensor.tp=0.9 sensor.fp=0.6\n"),
        "{stdout}"
    );
    // Two heat maps, the advantage map and the line plot of the one varying axis.
    let html = std::fs::read_to_string(out.join("index.html")).expect("index.html");
    assert_eq!(html.matches("data:image/svg+xml;base64,").count(), 4);
    assert!(out.join("lines.svg").exists());
    let last: Value =
        serde_json::from_str(text(&o.stderr).lines().last().expect("line")).expect("JSON");
    assert_eq!(
        (last["done"].as_u64(), last["total"].as_u64()),
        (Some(12), Some(12))
    );
}

#[test]
fn run_json_tells_infinite_from_not_applicable() {
    // crosswalk has no crossing lane: time_to_cross does not apply (null); its phantom runs
    // have no object ahead: min_gap is infinite ("inf").
    let o = phantasis(&[
        "run",
        &scenario("crosswalk"),
        "--plan",
        "C",
        "--seed",
        "3",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert!(v["time_to_cross"].is_null());
    assert_eq!(v["min_gap"], "inf");
    let table = phantasis(&["run", &scenario("crosswalk"), "--plan", "C", "--seed", "3"]);
    let t = text(&table.stdout);
    assert!(
        t.lines()
            .any(|l| l.split_whitespace().eq(["time_to_cross", "n/a"])),
        "{t}"
    );
    assert!(
        t.lines()
            .any(|l| l.split_whitespace().eq(["min_gap", "inf"])),
        "{t}"
    );
    // With a crossing lane, the time to cross is a number.
    let o = phantasis(&[
        "run",
        &scenario("occluded_intersection"),
        "--plan",
        "A",
        "--seed",
        "3",
        "--json",
    ]);
    let v: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert!(v["time_to_cross"].is_number(), "{v}");
}

#[test]
fn the_code_version_is_the_same_in_version_summary_and_logs() {
    let version = text(&phantasis(&["--version"]).stdout);
    let code = version
        .trim()
        .strip_prefix("phantasis ")
        .expect("phantasis <version>")
        .to_string();
    assert!(code.starts_with(env!("CARGO_PKG_VERSION")), "{code}");
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("mc");
    mc(&out, "none");
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("json"))
            .expect("JSON");
    assert_eq!(summary["code_version"], code.as_str());
    let log = std::fs::read_dir(out.join("logs"))
        .expect("logs")
        .next()
        .expect("a log")
        .expect("entry")
        .path();
    let bytes = std::fs::read(log).expect("log");
    let summary = mcap::Summary::read(&bytes).expect("summary").expect("one");
    let index = summary.metadata_indexes.first().expect("metadata");
    let meta = mcap::read::metadata(&bytes, index).expect("metadata");
    assert_eq!(meta.metadata.get("code_version"), Some(&code));
}
