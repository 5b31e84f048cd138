//! A batch session: what `mc` and `sweep` do around the engine, written once.
//!
//! ```text
//! configuration → journal header → (resume or create the journal) → run → finish
//!     → write the results → the shard's manifest → remove the journal
//! ```
//!
//! [`Session::open`] derives the configuration ([`RunConfig`]) and the journal's header from
//! the work, takes the output directory's lock ([`crate::lock`]: a second batch on the same
//! directory is refused, naming the first) and opens the journal in it: with `--resume` the one found
//! there (a journal of another configuration, shard or code version is refused) with the runs
//! it recorded, else a new one. [`Session::run`] runs the rest with the journal as the first
//! [`Sink`], then writes:
//!
//! - `mc`: the records, plots and worst-run logs of the batch (also of an interrupted one,
//!   which says so), then `shard.json` for a shard (complete or not) or the removal of an old
//!   one; the journal is removed once an uninterrupted batch is written.
//! - `sweep`: nothing when interrupted (the journal holds what finished); else `sweep.csv`,
//!   its figures and `runs.csv`, or for a shard its per-run rows `sweep_runs.csv` and
//!   `shard.json`; then the journal is removed.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use phantasis_model::limits::MAX_BATCH_JOBS;

use crate::batch::Batch;
use crate::config::{RunConfig, Scope};
use crate::engine::{run_batch, simulate, Selection};
use crate::error::BatchError;
use crate::journal::{self, Header, Journal};
use crate::lock::DirLock;
use crate::manifest::{remove_manifest, Manifest};
use crate::output::{write_results, write_sweep, write_sweep_runs};
use crate::partition::Shard;
use crate::row::RunRow;
use crate::sink::Sink;
use crate::sweep::{assemble, Sweep, Swept};
use crate::work::Work;

/// Where a session writes and how: the command line's `--out`, `--shard`, `--resume`, and
/// the program's code version.
#[derive(Debug, Clone, Copy)]
pub struct Place<'a> {
    /// The output directory.
    pub out: &'a Path,
    /// The shard, when one was asked for (`--shard`); `None` runs the whole batch.
    pub shard: Option<Shard>,
    /// Go on from the journal in `out` (`--resume`).
    pub resume: bool,
    /// The code version of the program (journal headers and manifests carry it).
    pub version: &'a str,
}

/// A batch ready to run: its configuration and its open journal.
pub struct Session<'a> {
    work: Work<'a>,
    place: Place<'a>,
    config: RunConfig,
    scope: Scope,
    journal: Journal,
    recorded: Vec<(usize, RunRow)>,
    resumed_nothing: bool,
    lock: DirLock,
}

/// What a session did.
#[derive(Debug)]
pub enum Finished {
    /// An `mc` batch, written (also when interrupted).
    Mc {
        /// The batch.
        batch: Batch,
        /// The files written.
        written: Vec<PathBuf>,
    },
    /// A sweep; written unless interrupted.
    Sweep {
        /// The sweep.
        sweep: Sweep,
        /// The files written (none when interrupted).
        written: Vec<PathBuf>,
    },
}

impl<'a> Session<'a> {
    /// Opens the session of `work` in `place`: the configuration, the journal's header, and
    /// the journal (see the module docs). The output directory is created.
    pub fn open(work: Work<'a>, place: Place<'a>) -> Result<Session<'a>, BatchError> {
        let config = RunConfig::of(&work);
        let shard = place.shard.unwrap_or(Shard::WHOLE);
        let header = Header {
            config: config.hash(),
            shard,
            version: place.version.to_string(),
        };
        let scope = config.scope().map_err(BatchError::Refused)?;
        let jobs = scope.count(shard);
        if jobs > MAX_BATCH_JOBS {
            let message = format!(
                "{jobs} runs (runs x plans x scenarios x cells{}) are above the limit of \
                 {MAX_BATCH_JOBS} per process; split the batch with --shard K/N",
                if shard == Shard::WHOLE {
                    ""
                } else {
                    " of the shard"
                }
            );
            return Err(BatchError::Setting {
                field: "--runs",
                message,
            });
        }
        let schema = config.schema();
        let out = place.out;
        let lock = DirLock::acquire(out).map_err(|e| match e {
            BatchError::Io { path, source } => BatchError::Refused(format!(
                "--out {}: cannot be created: {}",
                path.display(),
                source
            )),
            other => other,
        })?;
        let resumed = if place.resume {
            Journal::resume(out, &header, &schema, &scope)
                .map_err(|e| BatchError::Refused(format!("--resume: {e}")))?
        } else {
            None
        };
        let resumed_nothing = place.resume && resumed.is_none();
        let (journal, recorded) = match resumed {
            Some(found) => found,
            None => (Journal::create(out, &header, &schema)?, Vec::new()),
        };
        Ok(Session {
            work,
            place,
            config,
            scope,
            journal,
            recorded,
            resumed_nothing,
            lock,
        })
    }

    /// Whether `--resume` found no journal to go on with (the session starts afresh).
    pub fn resumed_nothing(&self) -> bool {
        self.resumed_nothing
    }

    /// How many runs the journal recorded before.
    pub fn recorded(&self) -> u64 {
        self.recorded.len() as u64
    }

    /// How many runs the session's shard holds in all.
    pub fn planned(&self) -> u64 {
        self.scope.count(self.place.shard.unwrap_or(Shard::WHOLE))
    }

    /// Runs the runs the journal lacks (each new row to the journal, then to `sinks`), stops
    /// taking runs when `stop` is set, and writes the results (see the module docs).
    pub fn run(self, sinks: &[&dyn Sink], stop: &AtomicBool) -> Result<Finished, BatchError> {
        let Session {
            work,
            place,
            config,
            journal,
            recorded,
            lock,
            ..
        } = self;
        // Held until the results are written (dropped when this function returns).
        let _lock = lock;
        let shard = place.shard.unwrap_or(Shard::WHOLE);
        let mut all: Vec<&dyn Sink> = vec![&journal];
        all.extend_from_slice(sinks);
        let selection = Selection { shard, recorded };
        let mut batches = run_batch(&work, selection, &all, stop, simulate)?;
        let interrupted = batches.iter().any(|b| b.interrupted);
        let out = place.out;
        let manifest = |complete| Manifest::new(config.clone(), shard, place.version, complete);
        let Some(grid) = work.grid() else {
            let batch = batches.swap_remove(0);
            let mut written = write_results(&batch, work.scenarios, out, place.version)?;
            match place.shard {
                Some(_) => written.push(manifest(!interrupted).write(out)?),
                None => remove_manifest(out)?,
            }
            if !interrupted {
                journal::remove(out)?;
            }
            return Ok(Finished::Mc { batch, written });
        };
        let Some(scenario) = work.scenarios.infos().first() else {
            return Err(BatchError::Refused("a sweep runs one scenario".to_string()));
        };
        let swept = Swept {
            scenario,
            settings: work.settings,
            grid,
        };
        let sweep = assemble(swept, batches, interrupted)?;
        if interrupted {
            return Ok(Finished::Sweep {
                sweep,
                written: Vec::new(),
            });
        }
        let written = match place.shard {
            Some(_) => vec![
                write_sweep_runs(&sweep.batches, out)?,
                manifest(true).write(out)?,
            ],
            None => {
                remove_manifest(out)?;
                write_sweep(&sweep, out)?
            }
        };
        journal::remove(out)?;
        Ok(Finished::Sweep { sweep, written })
    }
}
