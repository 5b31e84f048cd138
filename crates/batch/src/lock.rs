//! The exclusive lock of an output directory while a batch writes it.
//!
//! Two batches writing one directory would interleave their journals and overwrite each
//! other's records, and both would report success. So a batch (`mc`, `sweep`, `merge`)
//! first creates the lock file [`LOCK_FILE`] in its output directory with `create_new`
//! (atomic: exactly one of two writers creates it), holding who writes:
//!
//! ```text
//! pid=4242 host=node17 started=1765900000
//! ```
//!
//! (the process id, the host name and the start time in seconds since the Unix epoch). The
//! lock is removed when the batch ends, also when it ends with an error. A second writer finds
//! the file and refuses with a message naming the holder.
//!
//! **Stale locks.** A process killed with SIGKILL (or a power cut) leaves its lock behind.
//! A lock is stale, and is taken over, when it names this host and a process id that does not
//! run (no `/proc/<pid>`) or a lock file that cannot be read as one. A lock of another host
//! is never taken over (its process cannot be seen from here): after a node failure, remove
//! the file by hand once the job is known to be gone.

use std::fs::OpenOptions;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use crate::error::BatchError;

/// The lock file's name in the output directory.
pub const LOCK_FILE: &str = ".phantasis.lock";

/// Who holds a lock: what its file says.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Holder {
    /// The process id.
    pub pid: u32,
    /// The host name.
    pub host: String,
    /// The start time, s since the Unix epoch.
    pub started: u64,
}

impl Holder {
    fn this_process() -> Holder {
        Holder {
            pid: std::process::id(),
            host: host_name(),
            started: SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
        }
    }

    fn line(&self) -> String {
        format!(
            "pid={} host={} started={}\n",
            self.pid, self.host, self.started
        )
    }

    /// Reads the text of a lock file; `None` when it is not one.
    pub fn parse(text: &str) -> Option<Holder> {
        let mut parts = text.trim_end().splitn(3, ' ');
        let pid = parts.next()?.strip_prefix("pid=")?.parse().ok()?;
        let host = parts.next()?.strip_prefix("host=")?.to_string();
        let started = parts.next()?.strip_prefix("started=")?.parse().ok()?;
        Some(Holder { pid, host, started })
    }

    /// Whether the holder is gone: it ran on this host and its process does not run. (Only
    /// where `/proc` lists the processes; elsewhere a holder is never known to be gone.)
    fn is_gone(&self) -> bool {
        self.host == host_name()
            && Path::new("/proc/self").exists()
            && !Path::new("/proc").join(self.pid.to_string()).exists()
    }
}

/// This host's name (`/proc/sys/kernel/hostname`, else `$HOSTNAME`, else `unknown`).
fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|h| h.trim().replace(' ', "_"))
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "unknown".to_string())
}

/// The lock of one output directory, held until dropped.
#[derive(Debug)]
pub struct DirLock {
    path: PathBuf,
}

impl DirLock {
    /// Creates `dir` if needed and takes its lock (see the module docs); refuses, naming the
    /// holder, when another live batch holds it.
    pub fn acquire(dir: &Path) -> Result<DirLock, BatchError> {
        std::fs::create_dir_all(dir).map_err(|e| BatchError::io(dir, e))?;
        let path = dir.join(LOCK_FILE);
        let ours = Holder::this_process();
        // Two attempts: the second after removing a stale lock.
        for _ in 0..2 {
            match OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(mut file) => {
                    file.write_all(ours.line().as_bytes())
                        .and_then(|()| file.sync_data())
                        .map_err(|e| BatchError::io(&path, e))?;
                    return Ok(DirLock { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let text = std::fs::read_to_string(&path).unwrap_or_default();
                    match Holder::parse(&text) {
                        Some(holder) if !holder.is_gone() => {
                            return Err(BatchError::Refused(format!(
                                "--out {}: another batch is writing it (pid {} on host {}, \
                                 started at {} s since the epoch; lock file {}); wait for it \
                                 to end, or remove the lock file if that process is gone",
                                dir.display(),
                                holder.pid,
                                holder.host,
                                holder.started,
                                path.display()
                            )));
                        }
                        // Stale, or not a lock file: take it over.
                        _ => crate::files::remove_if_present(&path)?,
                    }
                }
                Err(e) => return Err(BatchError::io(&path, e)),
            }
        }
        Err(BatchError::Refused(format!(
            "--out {}: the lock file {} keeps reappearing; another batch is starting there",
            dir.display(),
            path.display()
        )))
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Nothing to report on failure: the next writer finds a stale lock and takes it over.
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_writer_is_refused_naming_the_holder_and_the_lock_goes_with_the_first() {
        let dir = tempfile::tempdir().expect("tmp");
        let first = DirLock::acquire(dir.path()).expect("first");
        let err = DirLock::acquire(dir.path())
            .expect_err("second")
            .to_string();
        let pid = std::process::id();
        assert!(
            err.contains(&format!("another batch is writing it (pid {pid} on host")),
            "{err}"
        );
        drop(first);
        assert!(!dir.path().join(LOCK_FILE).exists());
        DirLock::acquire(dir.path()).expect("free again");
    }

    #[test]
    fn a_lock_of_a_dead_process_on_this_host_is_taken_over_another_hosts_is_not() {
        let dir = tempfile::tempdir().expect("tmp");
        let path = dir.path().join(LOCK_FILE);
        // Above the largest pid Linux hands out (2^22).
        let dead = Holder {
            pid: 4_194_305,
            host: host_name(),
            started: 1,
        };
        std::fs::write(&path, dead.line()).expect("write");
        let lock = DirLock::acquire(dir.path()).expect("stale lock taken over");
        let now = Holder::parse(&std::fs::read_to_string(&path).expect("read")).expect("a lock");
        assert_eq!(now.pid, std::process::id());
        drop(lock);
        let elsewhere = Holder {
            host: format!("{}-elsewhere", host_name()),
            ..dead
        };
        std::fs::write(&path, elsewhere.line()).expect("write");
        let err = DirLock::acquire(dir.path())
            .expect_err("refused")
            .to_string();
        assert!(err.contains("pid 4194305 on host"), "{err}");
    }
}
