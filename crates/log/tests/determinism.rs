//! Identical frames give byte-identical files.

mod common;

use common::{episode, write_log};

#[test]
fn two_writes_of_the_same_frames_are_byte_identical() {
    let dir = tempfile::tempdir().expect("tempdir");
    let first = dir.path().join("first.mcap");
    let second = dir.path().join("second.mcap");
    write_log(&first, &episode());
    // The second write runs on another thread, after the first has finished.
    let frames = episode();
    let path = second.clone();
    std::thread::spawn(move || write_log(&path, &frames))
        .join()
        .expect("thread");
    let a = std::fs::read(&first).expect("read");
    let b = std::fs::read(&second).expect("read");
    assert!(a.len() > 1000);
    assert!(a == b, "files differ ({} and {} bytes)", a.len(), b.len());

    // The comparison is sensitive: the smallest change in one number changes the file.
    let mut frames = episode();
    frames[17].tracks[0].existence = f64::from_bits(frames[17].tracks[0].existence.to_bits() + 1);
    let third = dir.path().join("third.mcap");
    write_log(&third, &frames);
    assert_ne!(std::fs::read(&third).expect("read"), a);
}
