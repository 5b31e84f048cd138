//! The command line under hostile input and faults: no panic, no abort, a refusal with exit
//! 2 naming the field or flag, exit 74 for a failed write, a held output directory refused
//! naming its holder, a tampered journal refused naming its line, and a batch stopped by
//! SIGTERM that exits without replaying its worst runs and resumes to the uninterrupted
//! files.

mod common;

use std::path::Path;
use std::process::{Command, Output, Stdio};

use common::{
    assert_same, path, phantasis, phantasis_stdin, scenario, spawn_until_journaled,
    spawn_until_journaled_with,
};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn plan_stdin(input: &str) -> Output {
    phantasis_stdin(&["plan", "--input", "-"], input)
}

/// One line on stderr holding `needle`, exit 2, nothing on stdout.
fn assert_refused(o: &Output, needle: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(o.stdout.is_empty());
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains(needle), "{err}");
}

#[test]
fn the_plan_requests_of_the_fault_matrix_are_refused_naming_their_field() {
    let cases = [
        (
            r#"{"params":{"pin":18446744073709551615},"detector":{"tp":0.9,"fp":0.1},"policy":"C","pinned":[]}"#,
            "params.pin = 18446744073709551615 is not below params.n",
        ),
        (
            r#"{"params":{"n":18446744073709551615},"detector":{"tp":0.9,"fp":0.1},"policy":"C","pinned":[0,1,2]}"#,
            "params.n = 18446744073709551615 is above the limit of 1000 horizon steps",
        ),
        (
            r#"{"params":{"ts":1e-300},"detector":{"tp":0.9,"fp":0.1},"policy":"C","pinned":[0,1,2]}"#,
            "params.ts = 1e-300 is outside [0.001, 10] s",
        ),
        (
            r#"{"params":{"ts":1e300},"detector":{"tp":0.9,"fp":0.1},"policy":"C","pinned":[0,1,2]}"#,
            "params.ts = 1e300 is outside [0.001, 10] s",
        ),
        (
            r#"[{}, {"tp":0.9,"fp":0.1}, "C", [0,1.39,2.78], []]"#,
            "<stdin>:1:1: the request is written as an array",
        ),
    ];
    for (input, needle) in cases {
        assert_refused(&plan_stdin(input), needle);
    }
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    path(&p).to_string()
}

const SMALL: &str = r#"name = "small"

[episode]
duration_s = 2.0

[road]
path = { kind = "straight", length_m = 100.0 }

[suspect]
id = 1
p_real = 0.5
ghost_duration_s = 0.5
s_m = 40.0
d_m = 0.0
length_m = 4.5
width_m = 1.8
speed = { kind = "stopped" }
lateral = { kind = "keep" }
"#;

#[test]
fn what_every_run_refuses_validate_refuses_too_with_its_line() {
    let dir = tempfile::tempdir().expect("tmp");
    let cases = [
        (
            SMALL.replace(
                "path = { kind = \"straight\", length_m = 100.0 }",
                "path = { kind = \"arc\", curvature_1pm = 0.02, length_m = 400.0 }",
            ),
            ":7:24: road.path.curvature_1pm = 0.02 with road.path.length_m = 400 turns 8 rad",
        ),
        (
            SMALL.replace(
                "path = { kind = \"straight\", length_m = 100.0 }",
                "path = { kind = \"polyline\", points = [[0,0],[60,0],[-200,0.001]] }",
            ),
            "road.path.points[1] turns the path by 180° (a cusp)",
        ),
        (
            SMALL.replace("s_m = 40.0", "s_m = 4.0"),
            ":13:1: suspect.s_m overlaps the ego at t = 0",
        ),
        (
            SMALL.replace("duration_s = 2.0", "duration_s = 1000000.0"),
            "makes 100000000 vehicle steps, above the limit of 1000000 per episode",
        ),
        (
            SMALL.replace("[road]", "episode2 = 1\n[road]"),
            "is unknown",
        ),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let file = write(dir.path(), &format!("f{i}.toml"), text);
        for command in ["validate", "run"] {
            let mut args = vec![command, &file];
            if command == "run" {
                args.extend(["--plan", "C"]);
            }
            let o = phantasis(&args);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{command} {i}: {err}");
            assert!(err.contains(needle), "{command} {i}: {err}");
            assert!(err.contains(&format!("f{i}.toml:")), "{command} {i}: {err}");
        }
    }
}

#[test]
fn output_paths_are_checked_before_the_episode_runs() {
    let dir = tempfile::tempdir().expect("tmp");
    let file = write(dir.path(), "small.toml", SMALL);
    let mcap = dir.path().join("a.mcap");
    let o = phantasis(&[
        "run",
        &file,
        "--plan",
        "C",
        "--mcap",
        path(&mcap),
        "--plot",
        "no/such/dir/x.svg",
    ]);
    assert_refused(
        &o,
        "--plot no/such/dir/x.svg: the directory no/such/dir does not exist",
    );
    assert!(!mcap.exists(), "the log was written before the check");
}

#[test]
fn batches_beyond_the_job_limit_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().expect("tmp");
    let file = write(dir.path(), "small.toml", SMALL);
    let out = dir.path().join("out");
    let o = phantasis(&["mc", &file, "--runs", "1000000000000", "--out", path(&out)]);
    assert_refused(&o, "--runs: 3000000000000 runs (runs x plans x scenarios x cells) are above the limit of 2000000 per process");
    assert!(!out.exists());
}

#[test]
fn a_held_output_directory_is_refused_naming_its_holder() {
    let dir = tempfile::tempdir().expect("tmp");
    let file = write(dir.path(), "small.toml", SMALL);
    let out = dir.path().join("out");
    std::fs::create_dir(&out).expect("mkdir");
    // This test process holds it (alive, on this host).
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .unwrap_or_else(|_| "unknown".to_string());
    let holder = format!("pid={} host={host} started=1\n", std::process::id());
    std::fs::write(out.join(".phantasis.lock"), &holder).expect("lock");
    let o = phantasis(&["mc", &file, "--runs", "2", "--out", path(&out)]);
    assert_refused(
        &o,
        &format!(
            "another batch is writing it (pid {} on host {host}",
            std::process::id()
        ),
    );
    assert!(!out.join("runs.partial.csv").exists());
    assert_eq!(
        std::fs::read_to_string(out.join(".phantasis.lock")).expect("kept"),
        holder
    );
    // Once the holder is gone the lock is taken over, and removed at the end.
    std::fs::remove_file(out.join(".phantasis.lock")).expect("rm");
    let o = phantasis(&[
        "mc",
        &file,
        "--runs",
        "2",
        "--log-worst",
        "0",
        "--out",
        path(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!out.join(".phantasis.lock").exists());
}

#[test]
fn a_tampered_journal_is_refused_naming_its_line() {
    let dir = tempfile::tempdir().expect("tmp");
    let file = scenario("phantom_ahead");
    let out = dir.path().join("out");
    let args = |extra: &[&str]| {
        let mut a: Vec<String> = [
            "mc",
            &file,
            "--runs",
            "400",
            "--threads",
            "2",
            "--log-worst",
            "0",
            "--out",
            path(&out),
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let (mut child, journal) = spawn_until_journaled(&args(&[]), &out);
    child.kill().expect("SIGKILL");
    child.wait().expect("waits");
    let text = std::fs::read_to_string(&journal).expect("journal");
    let columns: Vec<&str> = text.lines().nth(1).expect("columns").split(',').collect();
    let at = columns
        .iter()
        .position(|c| *c == "collision")
        .expect("column");
    // Flip the collision flag of the first run recorded (line 3).
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut fields: Vec<String> = lines[2].split(',').map(String::from).collect();
    fields[at] = if fields[at] == "false" {
        "true".into()
    } else {
        "false".into()
    };
    lines[2] = fields.join(",");
    std::fs::write(&journal, lines.join("\n") + "\n").expect("write");
    let o = phantasis(&args(&["--resume"]));
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("line 3: check ") && err.contains("was changed after it was written"),
        "{err}"
    );
    assert!(!out.join("runs.csv").exists());
}

#[test]
fn a_batch_stopped_by_sigterm_skips_the_worst_run_logs_and_resumes_to_the_whole() {
    let root = tempfile::tempdir().expect("tmp");
    let file = scenario("cut_in");
    let with_out = |out: &Path, extra: &[&str]| {
        let mut a: Vec<String> = [
            "mc",
            &file,
            "--runs",
            "100",
            "--threads",
            "2",
            "--log-worst",
            "100",
            "--progress",
            "none",
            "--out",
            path(out),
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let whole = root.path().join("whole");
    let o = phantasis(&with_out(&whole, &[]));
    assert!(o.status.success(), "{}", stderr(&o));
    let logs = |dir: &Path| {
        std::fs::read_dir(dir.join("logs"))
            .map(|d| d.count())
            .unwrap_or(0)
    };
    assert!(logs(&whole) > 0);

    let stopped = root.path().join("stopped");
    let mut args = with_out(&stopped, &[]);
    args.retain(|a| a != "--progress" && a != "none");
    let (child, _) = spawn_until_journaled_with(&args, &stopped, Stdio::piped());
    let term = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(term.success());
    let o = child.wait_with_output().expect("waits");
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{err}");
    // The first line after the signal says what happens; no empty line.
    let after: Vec<&str> = err
        .lines()
        .skip_while(|l| !l.contains("stopping"))
        .collect();
    assert!(
        after[0].starts_with("phantasis: stopping after the runs in progress"),
        "{err}"
    );
    assert!(err.lines().all(|l| !l.is_empty()), "{err:?}");
    assert!(err.contains("without the worst-run logs"), "{err}");
    assert!(stopped.join("summary.json").exists());
    assert_eq!(logs(&stopped), 0, "worst runs were replayed after SIGTERM");

    let o = phantasis(&with_out(&stopped, &["--resume"]));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same(&whole, &stopped);
}

#[test]
fn temporary_files_a_killed_writer_left_are_removed_by_the_next_batch() {
    let dir = tempfile::tempdir().expect("tmp");
    let file = write(dir.path(), "small.toml", SMALL);
    let out = dir.path().join("out");
    std::fs::create_dir_all(out.join("logs")).expect("mkdir");
    std::fs::create_dir_all(out.join("plots")).expect("mkdir");
    let left = [
        out.join("summary.json.tmp"),
        out.join("plots/small.svg.tmp"),
        out.join("logs/.small_C_1.mcap.4242.0.tmp"),
    ];
    for p in &left {
        std::fs::write(p, b"half").expect("write");
    }
    let o = phantasis(&["mc", &file, "--runs", "2", "--out", path(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    for p in &left {
        assert!(!p.exists(), "{} left behind", p.display());
    }
}

#[test]
fn more_worker_threads_than_the_limit_are_refused() {
    let dir = tempfile::tempdir().expect("tmp");
    let file = write(dir.path(), "small.toml", SMALL);
    let out = dir.path().join("out");
    let o = phantasis(&[
        "mc",
        &file,
        "--runs",
        "2",
        "--threads",
        "100000",
        "--out",
        path(&out),
    ]);
    assert_refused(&o, "--threads: 100000 threads: above the limit of 256");
    assert!(!out.exists());
}

/// A reader that stops early (`phantasis run ... | head -1`) is not a fault: the closed pipe
/// ends the output quietly and the command exits with its own status, for every command that
/// prints to standard output.
#[test]
fn a_closed_standard_output_ends_the_output_without_a_panic() {
    let file = scenario("phantom_ahead");
    let dir = tempfile::tempdir().expect("tmp");
    let request = dir.path().join("request.json");
    std::fs::write(
        &request,
        r#"{"detector":{"tp":0.9,"fp":0.1},"policy":"A","pinned":[0,1.39,2.78]}"#,
    )
    .expect("written");
    let commands: [&[&str]; 5] = [
        &["run", &file, "--plan", "C", "--seed", "5"],
        &["sim", &file, "--seed", "5"],
        &["sense", &file, "--seed", "5"],
        &["validate", &file, &file, &file],
        &["plan", "--input", path(&request)],
    ];
    for args in commands {
        let mut child = Command::new(env!("CARGO_BIN_EXE_phantasis"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawns");
        // The reading end closes before the command has written anything.
        drop(child.stdout.take());
        let o = child.wait_with_output().expect("exits");
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}
