//! What the command line's tests share: the binary run with arguments, the shipped scenario
//! files, directories compared byte for byte, and a run waited on until its journal holds a
//! flushed run.

#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use phantasis_batch::records::WALL_CLOCK_FILES;

/// The binary run with `args`, no input, its output captured.
pub fn phantasis<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_phantasis"))
        .args(args)
        .stdin(Stdio::null())
        .output()
        .expect("the binary runs")
}

/// The binary run with `args` and `input` on its standard input, its output captured.
pub fn phantasis_stdin(args: &[&str], input: &str) -> Output {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_phantasis"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(input.as_bytes())
        .expect("write stdin");
    child.wait_with_output().expect("the binary ends")
}

/// The standard output of a run of `args` that must succeed.
pub fn ok<S: AsRef<std::ffi::OsStr> + std::fmt::Debug>(args: &[S]) -> String {
    let o = phantasis(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The shipped scenario file `name`.
pub fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../../scenarios/{name}.toml"))
        .to_str()
        .expect("utf-8 path")
        .to_string()
}

/// `p` as text.
pub fn path(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// Every file under `dir` but the wall-clock ones (`timing.csv`, `replans.csv`), relative
/// path to bytes.
pub fn files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).expect("readable") {
            let p = entry.expect("entry").path();
            if p.is_dir() {
                stack.push(p);
            } else if p
                .file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| !WALL_CLOCK_FILES.contains(&n))
            {
                let rel = p.strip_prefix(dir).expect("inside").to_path_buf();
                out.insert(rel, std::fs::read(&p).expect("readable"));
            }
        }
    }
    out
}

/// Asserts that `a` and `b` hold the same files with the same bytes (but the wall-clock
/// ones).
pub fn assert_same(a: &Path, b: &Path) {
    let (fa, fb) = (files(a), files(b));
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>());
    for (name, bytes) in &fa {
        assert!(bytes == &fb[name], "{} differs", name.display());
    }
}

/// The binary started with `args` (output in `out`), once its journal holds a flushed run
/// (more than its two header lines); the run must still be going then.
pub fn spawn_until_journaled(args: &[String], out: &Path) -> (Child, PathBuf) {
    spawn_until_journaled_with(args, out, Stdio::null())
}

/// [`spawn_until_journaled`] with the child's standard error going to `stderr`.
pub fn spawn_until_journaled_with(args: &[String], out: &Path, stderr: Stdio) -> (Child, PathBuf) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_phantasis"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(stderr)
        .spawn()
        .expect("spawns");
    let journal = out.join("runs.partial.csv");
    let started = Instant::now();
    while std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count()) <= 2 {
        assert!(
            child.try_wait().expect("waits").is_none(),
            "the run ended before its journal was flushed"
        );
        assert!(started.elapsed() < Duration::from_secs(120), "no flush");
        std::thread::sleep(Duration::from_millis(10));
    }
    (child, journal)
}
