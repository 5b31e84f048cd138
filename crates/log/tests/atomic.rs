//! A file appears under the final name only after `finish`; otherwise nothing is left behind
//! (drop, error, panic), or at most the hidden temporary file (a killed process).

mod common;

use std::path::Path;
use std::process::Command;

use phantasis_log::{EpisodeLog, LogError};

use common::{dir_names, episode, metadata, write_log};

/// Set in the child process of the "killed midway" test: the directory to write into.
const CHILD_DIR_ENV: &str = "PHANTASIS_LOG_TEST_ABORT_DIR";

#[test]
fn the_final_name_appears_only_after_finish() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.mcap");
    let mut log = EpisodeLog::create(&path, &metadata()).expect("create");
    for f in &episode()[..10] {
        log.write_frame(f).expect("write");
    }
    assert!(!path.exists());
    assert_eq!(
        log.temp_path().parent(),
        Some(dir.path()),
        "temporary file beside the target"
    );
    assert!(log.temp_path().exists());
    let temp = log.temp_path().to_path_buf();
    let out = log.finish().expect("finish");
    assert_eq!(out, path);
    assert!(path.exists() && !temp.exists());
    assert_eq!(dir_names(dir.path()), ["run.mcap"]);
}

#[test]
fn dropping_without_finish_leaves_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.mcap");
    {
        let mut log = EpisodeLog::create(&path, &metadata()).expect("create");
        for f in &episode() {
            log.write_frame(f).expect("write");
        }
        assert_eq!(
            dir_names(dir.path()).len(),
            1,
            "only the temporary file while writing"
        );
    }
    assert!(dir_names(dir.path()).is_empty());
}

#[test]
fn a_rejected_frame_names_the_field_and_dropping_then_leaves_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.mcap");
    let mut log = EpisodeLog::create(&path, &metadata()).expect("create");
    let frames = episode();
    log.write_frame(&frames[0]).expect("write");
    let mut bad = frames[1].clone();
    bad.tracks[0].bbox.y = f64::NAN;
    match log.write_frame(&bad) {
        Err(LogError::NonFinite { field, .. }) => assert_eq!(field, "tracks[0].y"),
        other => panic!("expected a NonFinite error, got {other:?}"),
    }
    drop(log);
    assert!(dir_names(dir.path()).is_empty());
}

#[test]
fn a_panic_while_writing_leaves_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.mcap");
    let p = path.clone();
    let result = std::thread::spawn(move || {
        let mut log = EpisodeLog::create(&p, &metadata()).expect("create");
        for f in &episode()[..5] {
            log.write_frame(f).expect("write");
        }
        panic!("the episode failed midway");
    })
    .join();
    assert!(result.is_err());
    assert!(dir_names(dir.path()).is_empty());
}

#[test]
fn an_existing_file_is_replaced_only_by_finish() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.mcap");
    std::fs::write(&path, b"old").expect("write old");
    {
        let mut log = EpisodeLog::create(&path, &metadata()).expect("create");
        log.write_frame(&episode()[0]).expect("write");
    }
    assert_eq!(std::fs::read(&path).expect("read"), b"old");
    write_log(&path, &episode());
    let bytes = std::fs::read(&path).expect("read");
    assert_eq!(&bytes[..8], b"\x89MCAP0\r\n", "MCAP magic");
    assert_eq!(dir_names(dir.path()), ["run.mcap"]);
}

#[test]
fn a_path_without_a_file_name_is_rejected() {
    assert!(matches!(
        EpisodeLog::create(Path::new(".."), &metadata()),
        Err(LogError::BadPath(_))
    ));
}

/// The child half of [`a_killed_process_leaves_no_file_under_the_final_name`].
fn write_then_abort(dir: &Path) -> ! {
    let mut log = EpisodeLog::create(&dir.join("run.mcap"), &metadata()).expect("create");
    for f in &episode() {
        log.write_frame(f).expect("write");
    }
    std::process::abort();
}

#[test]
fn a_killed_process_leaves_no_file_under_the_final_name() {
    if let Some(dir) = std::env::var_os(CHILD_DIR_ENV) {
        write_then_abort(Path::new(&dir));
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let exe = std::env::current_exe().expect("test binary");
    let status = Command::new(exe)
        .args([
            "a_killed_process_leaves_no_file_under_the_final_name",
            "--exact",
            "--test-threads=1",
        ])
        .env(CHILD_DIR_ENV, dir.path())
        .output()
        .expect("spawn child")
        .status;
    assert!(!status.success(), "the child aborted");
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        assert_eq!(
            status.signal(),
            Some(6),
            "killed by SIGABRT, not a normal failure"
        );
    }
    let names = dir_names(dir.path());
    assert!(!dir.path().join("run.mcap").exists());
    // The child got midway: its temporary file is there, hidden and marked as temporary.
    assert_eq!(names.len(), 1, "{names:?}");
    assert!(
        names[0].starts_with(".run.mcap.") && names[0].ends_with(".tmp"),
        "{names:?}"
    );
}
