//! `--shard`, `--resume` and `phantasis merge` on the real binary: bad shard values exit 2
//! naming the flag and write nothing; two `mc` shards merge into the unsharded files; a
//! shard of another code version is refused; a run killed with SIGKILL midway and resumed
//! writes the files of an uninterrupted run, byte for byte; a journal of another
//! configuration is refused and left as it was; a sweep stopped by SIGTERM (exit 130, its
//! journal flushed) and resumed writes the files of an uninterrupted sweep.

mod common;

use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::Command;

use common::{assert_same, path, phantasis, scenario, spawn_until_journaled};

#[test]
fn bad_shard_values_exit_2_naming_the_flag() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("out");
    let file = scenario("free_road");
    for bad in ["0/4", "5/4", "1/0", "two", "1/4/2"] {
        for command in ["mc", "sweep"] {
            let mut args = vec![command, &file, "--runs", "2", "--out", path(&out)];
            if command == "sweep" {
                args.extend(["--tp", "0.9", "--fp", "0.1"]);
            }
            args.extend(["--shard", bad]);
            let o = phantasis(&args);
            let stderr = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{command} {bad}: {stderr}");
            assert!(
                stderr.contains("--shard") && stderr.contains(bad),
                "{command} {bad}: {stderr}"
            );
            assert_eq!(stderr.lines().count(), 1, "{stderr}");
            assert!(!out.exists(), "{command} {bad}: something was written");
        }
    }
}

#[test]
fn two_mc_shards_merge_into_the_unsharded_files() {
    let root = tempfile::tempdir().expect("tmp");
    let file = scenario("phantom_ahead");
    let base = [
        "mc",
        &file,
        "--runs",
        "5",
        "--seed",
        "9",
        "--log-worst",
        "1",
    ];
    let run = |out: &Path, extra: &[&str]| {
        let mut args = base.to_vec();
        args.extend(["--out", path(out)]);
        args.extend_from_slice(extra);
        let o = phantasis(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let whole = root.path().join("whole");
    run(&whole, &["--threads", "2"]);
    let (s1, s2) = (root.path().join("s1"), root.path().join("s2"));
    run(&s1, &["--shard", "1/2", "--threads", "1"]);
    run(&s2, &["--shard", "2/2", "--threads", "2"]);
    let manifest = std::fs::read_to_string(s1.join("shard.json")).expect("manifest");
    assert!(manifest.contains("\"version\": \"0.1.0"), "{manifest}");
    let merged = root.path().join("merged");
    let o = phantasis(&["merge", path(&s2), path(&s1), "--out", path(&merged)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_same(&whole, &merged);

    // A shard written by other code.
    let edited = manifest.replacen("\"version\": \"", "\"version\": \"other ", 1);
    std::fs::write(s1.join("shard.json"), edited).expect("written");
    let refused = root.path().join("refused");
    let o = phantasis(&["merge", path(&s1), path(&s2), "--out", path(&refused)]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("code version"), "{stderr}");
    assert!(!refused.exists());
}

#[test]
fn a_run_killed_with_sigkill_resumes_to_the_uninterrupted_files() {
    let root = tempfile::tempdir().expect("tmp");
    let (cut_in, free_road) = (scenario("cut_in"), scenario("free_road"));
    // 2 scenarios × 40 runs × 3 plans = 240 runs; the journal flushes every 64 (or 2 s).
    let base = [
        "mc",
        &cut_in,
        &free_road,
        "--runs",
        "40",
        "--seed",
        "3",
        "--log-worst",
        "1",
        "--threads",
        "2",
    ];
    let with_out = |out: &Path, extra: &[&str]| {
        let mut args = base.to_vec();
        args.extend(["--out", path(out)]);
        args.extend_from_slice(extra);
        args.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let whole = root.path().join("whole");
    let o = phantasis(
        &with_out(&whole, &[])
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        !whole.join("runs.partial.csv").exists(),
        "journal left behind"
    );

    let killed = root.path().join("killed");
    let (mut child, journal) = spawn_until_journaled(&with_out(&killed, &[]), &killed);
    child.kill().expect("SIGKILL");
    let status = child.wait().expect("waits");
    assert_eq!(status.signal(), Some(9), "{status:?}");
    // Killed midway: some runs journaled, no records written yet.
    let recorded = std::fs::read_to_string(&journal)
        .expect("journal")
        .lines()
        .count()
        - 2;
    assert!(recorded > 0 && recorded < 240, "{recorded} runs journaled");
    assert!(!killed.join("runs.csv").exists());

    // A journal of another configuration is refused, and left as it was.
    let before = std::fs::read(&journal).expect("journal");
    let mut other = with_out(&killed, &["--resume"]);
    other[6] = "7".to_string(); // --seed 7
    let o = phantasis(&other.iter().map(String::as_str).collect::<Vec<_>>());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--resume") && stderr.contains("another configuration"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(&journal).expect("journal"), before);

    let resume = with_out(&killed, &["--resume"]);
    let o = phantasis(&resume.iter().map(String::as_str).collect::<Vec<_>>());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(!stderr.contains("afresh"), "{stderr}");
    assert!(!journal.exists(), "journal left behind");
    assert_same(&whole, &killed);
}

#[test]
fn a_sweep_stopped_by_sigterm_resumes_to_the_uninterrupted_files() {
    let root = tempfile::tempdir().expect("tmp");
    let file = scenario("cut_in");
    // 4 cells × 3 plans × 20 runs = 240 runs.
    let base = [
        "sweep",
        &file,
        "--tp",
        "0.6,0.9",
        "--fp",
        "0.1,0.3",
        "--runs",
        "20",
        "--threads",
        "2",
    ];
    let with_out = |out: &Path, extra: &[&str]| {
        let mut args: Vec<String> = base.iter().map(|s| s.to_string()).collect();
        args.extend(["--out".to_string(), path(out).to_string()]);
        args.extend(extra.iter().map(|s| s.to_string()));
        args
    };
    let whole = root.path().join("whole");
    let o = phantasis(
        &with_out(&whole, &[])
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let stopped = root.path().join("stopped");
    let (mut child, journal) = spawn_until_journaled(&with_out(&stopped, &[]), &stopped);
    // What a Slurm time limit sends.
    let term = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(term.success());
    let status = child.wait().expect("waits");
    assert_eq!(status.code(), Some(130), "{status:?}");
    // Stopped in good order: the journal holds every finished run; no aggregates written.
    let recorded = std::fs::read_to_string(&journal)
        .expect("journal")
        .lines()
        .count()
        - 2;
    assert!(recorded > 0 && recorded < 240, "{recorded} runs journaled");
    assert!(!stopped.join("sweep.csv").exists());

    let o = phantasis(
        &with_out(&stopped, &["--resume"])
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!journal.exists(), "journal left behind");
    assert_same(&whole, &stopped);
}
