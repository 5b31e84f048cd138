//! The file helpers every writer uses: one atomic write for every result file, figure, log
//! copy, manifest and baseline, and the removal of what a directory held before.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use crate::error::BatchError;

/// Writes `bytes` to `path` through a temporary file beside it (`<name>.tmp`) and a rename,
/// so a reader (or a run killed while writing) never sees a half-written file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), BatchError> {
    write_atomic_with(path, |w| {
        w.write_all(bytes).map_err(|e| BatchError::io(path, e))
    })
}

/// Writes to `path` what `fill` writes into a buffered writer, atomically as
/// [`write_atomic`]: a large file streams to disk instead of being built in memory first.
/// An error of `fill` (or of the disk) leaves the previous file, if any, and no temporary.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> Result<(), BatchError>,
) -> Result<(), BatchError> {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".tmp");
    let tmp = path.with_file_name(name);
    let io = |e: std::io::Error| BatchError::io(path, e);
    let written = File::create(&tmp)
        .map_err(io)
        .and_then(|file| {
            let mut writer = BufWriter::new(file);
            fill(&mut writer)?;
            writer.into_inner().map_err(|e| io(e.into_error()))
        })
        .and_then(|_| std::fs::rename(&tmp, path).map_err(io));
    if written.is_err() {
        // Nothing half-written stays behind (a full disk leaves a partial temporary file).
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// Creates `dir` and its parents (fine if they exist).
pub fn create_dir(dir: &Path) -> Result<(), BatchError> {
    std::fs::create_dir_all(dir).map_err(|e| BatchError::io(dir, e))
}

/// Removes the file `path`; no such file is fine.
pub fn remove_if_present(path: &Path) -> Result<(), BatchError> {
    match std::fs::remove_file(path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(BatchError::io(path, e)),
    }
}

/// Removes the files of `dir` whose extension is `ext` (not its subdirectories).
pub fn remove_with_extension(dir: &Path, ext: &str) -> Result<(), BatchError> {
    let entries = std::fs::read_dir(dir).map_err(|e| BatchError::io(dir, e))?;
    for entry in entries {
        let path = entry.map_err(|e| BatchError::io(dir, e))?.path();
        if path.is_file() && path.extension().is_some_and(|e| e == ext) {
            std::fs::remove_file(&path).map_err(|e| BatchError::io(&path, e))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_atomic_write_leaves_only_the_file() {
        let dir = tempfile::tempdir().expect("tmp");
        let path = dir.path().join("a.csv");
        write_atomic(&path, b"one").expect("written");
        write_atomic(&path, b"two").expect("replaced");
        assert_eq!(std::fs::read(&path).expect("read"), b"two");
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .expect("list")
            .map(|e| e.expect("entry").file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("a.csv")]);
        let failed = write_atomic_with(&path, |w| {
            w.write_all(b"half").expect("buffered");
            Err(BatchError::Refused("stopped".to_string()))
        });
        assert!(failed.is_err());
        assert_eq!(
            std::fs::read(&path).expect("read"),
            b"two",
            "the old file stays"
        );
        write_atomic_with(&path, |w| {
            w.write_all(b"three").map_err(|e| BatchError::io(&path, e))
        })
        .expect("streamed");
        assert_eq!(std::fs::read(&path).expect("read"), b"three");
        remove_if_present(&path).expect("removed");
        remove_if_present(&path).expect("no file is fine");
        assert!(!path.exists());
    }
}
