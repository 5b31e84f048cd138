//! The journal of a running batch: every finished run appended as one line to
//! `runs.partial.csv` in the output directory, so a batch killed by a scheduler, a power cut
//! or Ctrl-C loses at most the last unflushed lines, and `--resume` goes on where it stopped.
//!
//! # Layout
//!
//! ```text
//! # phantasis-journal/1 config=<16 hex digits> shard=<K>/<N> version=<code version>
//! cell,scenario,plan,run,seed,suspect_real,status,collision,...,error,solve_us_p50,solve_us_max
//! 0,cut_in,A,3,1234...,false,ok,false,0.0,inf,...,,812,2051
//! ```
//!
//! The first line names the configuration ([`crate::shard::RunConfig::hash`]), the shard and
//! the code version that wrote it; a journal is resumed only by the same three. Then one CSV
//! row per run, in the order the runs finished: `cell` (the sweep cell's index in grid order,
//! 0 for `mc`), the [`crate::records`] `runs.csv` columns, and the two solve times of
//! `timing.csv`. Floats are written with Rust's shortest round-trip formatting, so a row read
//! back holds the same bits, and the final records do not depend on which rows came from the
//! journal. Error messages are kept verbatim (CSV quoting).
//!
//! # Flushing
//!
//! Rows are buffered and written (with `fdatasync`) every [`FLUSH_RUNS`] rows or
//! [`FLUSH_INTERVAL`] of wall time, whichever comes first, and once more when the batch ends.
//! Wall time decides only when lines are written, never what they hold. A flush writes whole
//! lines; a kill during a write can leave a torn last line, which [`Journal::resume`] drops.
//!
//! # Resuming
//!
//! [`Journal::resume`] reads the rows, checks that each belongs to the configuration (known
//! scenario and plan, run index in range and in the shard, seed equal to
//! [`run_seed`]), keeps the first row of a run recorded twice, cuts
//! the file after its last whole line and appends from there. A journal with another header
//! is refused, naming what differs. When the batch ends uninterrupted and its records are
//! written, the journal is removed ([`remove`]).

use std::fs::{File, OpenOptions};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::mc::{McError, RunRow};
use crate::records::{parse_runs_record, parse_timing_fields, runs_record, timing_fields};
use crate::seeds::run_seed;
use crate::shard::Shard;

/// The journal's file name in the output directory.
pub const JOURNAL_FILE: &str = "runs.partial.csv";

/// Identifies the layout of the journal (the start of its first line).
pub const JOURNAL_FORMAT: &str = "phantasis-journal/1";

/// Rows buffered before a flush.
pub const FLUSH_RUNS: usize = 64;

/// Wall time after which buffered rows are flushed.
pub const FLUSH_INTERVAL: Duration = Duration::from_secs(2);

/// What the first line of a journal names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Header {
    /// [`crate::shard::RunConfig::hash`] of the configuration.
    pub config: String,
    /// The shard of run indices.
    pub shard: Shard,
    /// The code version of the program.
    pub version: String,
}

impl Header {
    fn line(&self) -> String {
        format!(
            "# {JOURNAL_FORMAT} config={} shard={} version={}\n",
            self.config, self.shard, self.version
        )
    }

    fn parse(line: &str) -> Option<Header> {
        let rest = line.strip_prefix(&format!("# {JOURNAL_FORMAT} "))?;
        let mut parts = rest.splitn(3, ' ');
        let config = parts.next()?.strip_prefix("config=")?.to_string();
        let shard = Shard::parse(parts.next()?.strip_prefix("shard=")?).ok()?;
        let version = parts.next()?.strip_prefix("version=")?.to_string();
        Some(Header {
            config,
            shard,
            version,
        })
    }
}

/// What a journal's rows must fit: the runs of the configuration.
#[derive(Debug, Clone, Copy)]
pub struct Scope<'a> {
    /// Scenario names.
    pub scenarios: &'a [String],
    /// Plans.
    pub plans: &'a [phantasis_model::Policy],
    /// Runs per scenario (and cell).
    pub runs: u64,
    /// Base seed.
    pub base_seed: u64,
    /// Cells of the sweep (1 for `mc`).
    pub cells: usize,
}

/// The column names of a journal row (also of a sweep shard's `sweep_runs.csv`).
pub fn columns() -> Vec<&'static str> {
    let mut columns = vec!["cell"];
    columns.extend(crate::records::RUNS_COLUMNS);
    columns.extend(["solve_us_p50", "solve_us_max"]);
    columns
}

/// The fields of one journal row.
pub fn record(cell: usize, row: &RunRow) -> Vec<String> {
    let mut fields = vec![cell.to_string()];
    fields.extend(runs_record(row));
    if let crate::mc::Outcome::Failed(message) = &row.outcome {
        // The verbatim message: CSV quoting keeps its line breaks.
        if let Some(last) = fields.last_mut() {
            *last = message.clone();
        }
    }
    fields.extend(timing_fields(row));
    fields
}

/// Reads one journal row back (the inverse of [`record`]).
pub fn parse_record(fields: &csv::StringRecord) -> Result<(usize, RunRow), String> {
    let all: Vec<&str> = fields.iter().collect();
    let expected = columns().len();
    if all.len() != expected {
        return Err(format!("{} fields, expected {expected}", all.len()));
    }
    let cell = all[0]
        .parse::<usize>()
        .map_err(|_| format!("cell `{}` is malformed", all[0]))?;
    let solve = parse_timing_fields(all[expected - 2], all[expected - 1])?;
    let row = parse_runs_record(&all[1..expected - 2], solve)?;
    Ok((cell, row))
}

/// Checks that a row read back belongs to `scope`.
pub fn check_row(cell: usize, row: &RunRow, scope: &Scope<'_>, shard: Shard) -> Result<(), String> {
    if !scope.scenarios.contains(&row.scenario) {
        return Err(format!("scenario `{}` is not in the batch", row.scenario));
    }
    if !scope.plans.contains(&row.plan) {
        return Err(format!("plan {} is not in the batch", row.plan));
    }
    if cell >= scope.cells {
        return Err(format!("cell {cell} is not in the grid"));
    }
    if row.run_index >= scope.runs || !shard.contains(row.run_index) {
        return Err(format!(
            "run {} is not a run of shard {shard} of {} runs",
            row.run_index, scope.runs
        ));
    }
    if row.seed != run_seed(scope.base_seed, &row.scenario, row.run_index) {
        return Err(format!(
            "seed {} is not the seed of run {} of {}",
            row.seed, row.run_index, row.scenario
        ));
    }
    Ok(())
}

struct Inner {
    file: File,
    buffer: Vec<u8>,
    pending: usize,
    last_flush: Instant,
    error: Option<std::io::Error>,
}

impl Inner {
    fn flush(&mut self) {
        if self.error.is_some() || self.buffer.is_empty() {
            return;
        }
        let result = self
            .file
            .write_all(&self.buffer)
            .and_then(|()| self.file.sync_data());
        if let Err(e) = result {
            self.error = Some(e);
        }
        self.buffer.clear();
        self.pending = 0;
        self.last_flush = Instant::now();
    }
}

/// A journal opened to go on with, and the `(cell, row)` pairs it recorded.
pub type Resumed = (Journal, Vec<(usize, RunRow)>);

/// An open journal, shared by the workers of a batch.
pub struct Journal {
    path: PathBuf,
    inner: Mutex<Inner>,
}

fn journal_error(path: &Path, message: String) -> McError {
    McError::Journal {
        path: path.to_path_buf(),
        message,
    }
}

impl Journal {
    /// Starts a new, empty journal in `dir` (replacing an older one).
    pub fn create(dir: &Path, header: &Header) -> Result<Journal, McError> {
        let path = dir.join(JOURNAL_FILE);
        let mut text = header.line();
        let mut writer = csv::Writer::from_writer(Vec::new());
        let header_row = writer
            .write_record(columns())
            .and_then(|()| writer.flush().map_err(csv::Error::from));
        header_row.map_err(|e| McError::io(&path, std::io::Error::other(e.to_string())))?;
        let columns_line = writer
            .into_inner()
            .map_err(|e| McError::io(&path, std::io::Error::other(e.to_string())))?;
        text.push_str(&String::from_utf8_lossy(&columns_line));
        let mut file = File::create(&path).map_err(|e| McError::io(&path, e))?;
        file.write_all(text.as_bytes())
            .and_then(|()| file.sync_data())
            .map_err(|e| McError::io(&path, e))?;
        Ok(Journal::open(path, file))
    }

    fn open(path: PathBuf, file: File) -> Journal {
        Journal {
            path,
            inner: Mutex::new(Inner {
                file,
                buffer: Vec::new(),
                pending: 0,
                last_flush: Instant::now(),
                error: None,
            }),
        }
    }

    /// Opens the journal in `dir` to go on with it: checks its header against `header` and
    /// each row against `scope`, and returns the rows recorded, as `(cell, row)`. `Ok(None)`
    /// when `dir` holds no journal (or not even its whole first lines): start afresh.
    pub fn resume(
        dir: &Path,
        header: &Header,
        scope: &Scope<'_>,
    ) -> Result<Option<Resumed>, McError> {
        let path = dir.join(JOURNAL_FILE);
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(McError::io(&path, e)),
        };
        // Only whole lines count: a kill during a flush can leave a torn last line.
        let whole = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let text = String::from_utf8_lossy(&bytes[..whole]);
        let Some(first_end) = text.find('\n') else {
            return Ok(None);
        };
        let first = &text[..first_end];
        let found = Header::parse(first).ok_or_else(|| {
            journal_error(&path, format!("`{first}` is not a {JOURNAL_FORMAT} header"))
        })?;
        let differs = |what: &str, theirs: &str, ours: &str| {
            journal_error(
                &path,
                format!(
                    "was written by another {what} ({theirs}; this run: {ours}); \
                     run without --resume to start afresh"
                ),
            )
        };
        if found.config != header.config {
            return Err(differs("configuration", &found.config, &header.config));
        }
        if found.shard != header.shard {
            return Err(differs(
                "shard",
                &found.shard.to_string(),
                &header.shard.to_string(),
            ));
        }
        if found.version != header.version {
            return Err(differs("code version", &found.version, &header.version));
        }
        let body = &text[first_end + 1..];
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(true)
            .from_reader(body.as_bytes());
        let names: Vec<String> = reader
            .headers()
            .map_err(|e| journal_error(&path, e.to_string()))?
            .iter()
            .map(str::to_string)
            .collect();
        if names.is_empty() {
            return Ok(None);
        }
        if names != columns() {
            return Err(journal_error(
                &path,
                "line 2 does not hold the journal's column names".to_string(),
            ));
        }
        let mut rows: Vec<(usize, RunRow)> = Vec::new();
        let mut seen = std::collections::BTreeSet::new();
        for (i, record) in reader.records().enumerate() {
            let line = i + 3;
            let record = record.map_err(|e| journal_error(&path, format!("line {line}: {e}")))?;
            let (cell, row) = parse_record(&record)
                .and_then(|(cell, row)| {
                    check_row(cell, &row, scope, header.shard).map(|()| (cell, row))
                })
                .map_err(|m| journal_error(&path, format!("line {line}: {m}")))?;
            if seen.insert((cell, row.scenario.clone(), row.plan, row.run_index)) {
                rows.push((cell, row));
            }
        }
        let file = OpenOptions::new()
            .write(true)
            .open(&path)
            .map_err(|e| McError::io(&path, e))?;
        file.set_len(whole as u64)
            .map_err(|e| McError::io(&path, e))?;
        let mut file = file;
        std::io::Seek::seek(&mut file, std::io::SeekFrom::End(0))
            .map_err(|e| McError::io(&path, e))?;
        Ok(Some((Journal::open(path, file), rows)))
    }

    /// Appends the row of a finished run (buffered; see the module docs).
    pub fn record(&self, cell: usize, row: &RunRow) {
        let mut writer = csv::Writer::from_writer(Vec::new());
        let line = writer
            .write_record(record(cell, row))
            .map_err(|e| std::io::Error::other(e.to_string()))
            .and_then(|()| {
                writer
                    .into_inner()
                    .map_err(|e| std::io::Error::other(e.to_string()))
            });
        let mut inner = match self.inner.lock() {
            Ok(guard) => guard,
            Err(poisoned) => poisoned.into_inner(),
        };
        match line {
            Ok(line) => inner.buffer.extend_from_slice(&line),
            Err(e) => {
                inner.error.get_or_insert(e);
            }
        }
        inner.pending += 1;
        if inner.pending >= FLUSH_RUNS || inner.last_flush.elapsed() >= FLUSH_INTERVAL {
            inner.flush();
        }
    }

    /// Writes what is buffered; the first write error of the journal's life, if any.
    pub fn finish(self) -> Result<(), McError> {
        let mut inner = match self.inner.into_inner() {
            Ok(inner) => inner,
            Err(poisoned) => poisoned.into_inner(),
        };
        inner.flush();
        match inner.error {
            Some(e) => Err(McError::io(&self.path, e)),
            None => Ok(()),
        }
    }
}

/// Removes the journal of `dir` (after the batch's records are written); no journal is fine.
pub fn remove(dir: &Path) -> Result<(), McError> {
    let path = dir.join(JOURNAL_FILE);
    match std::fs::remove_file(&path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(McError::io(&path, e)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::Outcome;
    use crate::metrics::Metrics;
    use phantasis_model::Policy;

    fn row(run_index: u64, x: f64) -> RunRow {
        RunRow {
            scenario: "s".to_string(),
            plan: Policy::B,
            run_index,
            seed: run_seed(5, "s", run_index),
            suspect_real: Some(run_index % 2 == 0),
            outcome: Outcome::Ok(Metrics {
                collision: run_index == 1,
                impact_speed: x / 3.0,
                min_gap: f64::INFINITY,
                min_ttc: 1e-300 * x,
                max_decel: 0.1 + x,
                max_jerk: x.sqrt(),
                rms_jerk: std::f64::consts::PI * x,
                harsh_brake: false,
                comfort_ok: true,
                time_lost: -0.0,
                plan_z_count: 7,
                solve_us_p50: 11,
                solve_us_max: 13,
                suspect_real: run_index % 2 == 0,
                time_to_cross: (run_index % 3 == 0).then_some(x / 7.0),
            }),
        }
    }

    fn header() -> Header {
        Header {
            config: "00ff".to_string(),
            shard: Shard { k: 2, n: 3 },
            version: "v 1 (abc)".to_string(),
        }
    }

    fn scope(names: &[String]) -> Scope<'_> {
        Scope {
            scenarios: names,
            plans: &[Policy::A, Policy::B],
            runs: 20,
            base_seed: 5,
            cells: 2,
        }
    }

    #[test]
    fn rows_read_back_bit_for_bit_and_a_torn_line_is_dropped() {
        let dir = tempfile::tempdir().expect("tmp");
        let names = vec!["s".to_string()];
        let journal = Journal::create(dir.path(), &header()).expect("created");
        let failed = RunRow {
            outcome: Outcome::Failed("panicked: a, \"b\"\nc\rd".to_string()),
            suspect_real: None,
            ..row(4, 0.0)
        };
        let written = [(0, row(1, 0.7)), (1, row(7, 1.0 / 3.0)), (1, failed)];
        for (cell, r) in &written {
            journal.record(*cell, r);
        }
        journal.finish().expect("flushed");
        // A kill in the middle of the next flush: half a line, no line end.
        let path = dir.path().join(JOURNAL_FILE);
        let mut bytes = std::fs::read(&path).expect("read");
        let whole = bytes.len();
        bytes.extend_from_slice(b"0,s,B,10,123,true,ok,fal");
        std::fs::write(&path, &bytes).expect("write");
        let (journal, rows) = Journal::resume(dir.path(), &header(), &scope(&names))
            .expect("resumes")
            .expect("a journal");
        assert_eq!(rows, written.to_vec());
        // Float fields hold the same bits (PartialEq would also accept 0.0 for -0.0).
        let bits = |r: &RunRow| {
            r.metrics()
                .map(|m| (m.time_lost.to_bits(), m.min_ttc.to_bits()))
        };
        assert_eq!(bits(&rows[0].1), bits(&written[0].1));
        // The torn tail is cut before appending goes on.
        assert_eq!(std::fs::metadata(&path).expect("meta").len(), whole as u64);
        journal.record(0, &row(13, 2.0));
        journal.finish().expect("flushed");
        let (_, again) = Journal::resume(dir.path(), &header(), &scope(&names))
            .expect("resumes")
            .expect("a journal");
        assert_eq!(again.len(), 4);
        assert_eq!(again[3], (0, row(13, 2.0)));
    }

    #[test]
    fn another_configuration_or_a_foreign_row_is_refused() {
        let dir = tempfile::tempdir().expect("tmp");
        let names = vec!["s".to_string()];
        Journal::create(dir.path(), &header())
            .expect("created")
            .finish()
            .expect("flushed");
        let other = Header {
            config: "00fe".to_string(),
            ..header()
        };
        let err = Journal::resume(dir.path(), &other, &scope(&names))
            .err()
            .expect("refused")
            .to_string();
        assert!(
            err.contains("another configuration (00ff; this run: 00fe)"),
            "{err}"
        );
        let moved = Header {
            shard: Shard { k: 1, n: 3 },
            ..header()
        };
        let err = Journal::resume(dir.path(), &moved, &scope(&names))
            .err()
            .expect("refused")
            .to_string();
        assert!(err.contains("another shard (2/3; this run: 1/3)"), "{err}");
        // Run 3 is in shard 1/3 (3 mod 3 = 0), not in 2/3.
        let journal = Journal::create(dir.path(), &header()).expect("created");
        journal.record(0, &row(3, 1.0));
        journal.finish().expect("flushed");
        let err = Journal::resume(dir.path(), &header(), &scope(&names))
            .err()
            .expect("refused")
            .to_string();
        assert!(
            err.contains("line 3: run 3 is not a run of shard 2/3"),
            "{err}"
        );
        // No journal at all: start afresh.
        let empty = tempfile::tempdir().expect("tmp");
        assert!(Journal::resume(empty.path(), &header(), &scope(&names))
            .expect("fine")
            .is_none());
    }
}
