//! The journal of a running batch: every finished run appended as one line to
//! `runs.partial.csv` in the output directory, so a batch killed by a scheduler, a power cut
//! or Ctrl-C loses at most the lines not yet written, and `--resume` goes on where it stopped.
//!
//! # Layout
//!
//! ```text
//! # phantasis-journal/2 config=<16 hex digits> shard=<K>/<N> version=<code version>
//! cell,scenario,plan,run,seed,suspect_real,status,random.suspect.s_m,...,collision,...,error,solve_us_p50,solve_us_max,certificate,clarabel,hold,plan_z,solve_us_bins,check
//! 0,cut_in,A,3,1234...,false,ok,31.7...,false,0.0,inf,...,,812,2051,120,2,3,5,640:3 768:41 ... 2048:1,5f1c0a9e3b2d4c87
//! ```
//!
//! The first line names the configuration ([`crate::config::RunConfig::hash`]), the shard and
//! the code version that wrote it; a journal is resumed only by the same three. Then one CSV
//! row per run, in the order the runs finished, in the journal layout of [`crate::codec`]:
//! `cell` (the sweep cell's index in grid order, 0 for `mc`), the `runs.csv` columns but
//! `set` (its draws and metrics), the solve-time columns of `timing.csv`, and `check`: the
//! 64-bit FNV-1a hash of the row's text before its last comma, in 16 hex digits. Floats are written with Rust's shortest round-trip
//! formatting, so a row read back holds the same bits, and the final records do not depend on
//! which rows came from the journal. Error messages are kept verbatim (CSV quoting).
//!
//! # Writing
//!
//! Rows are buffered. When a run finishes and [`FLUSH_RUNS`] rows are buffered, or
//! [`FLUSH_INTERVAL`] of wall time has passed since the last write, the buffer is written and
//! synced (`fdatasync`); once more when the batch ends. So a run that finishes after a quiet
//! spell is written at once, and while no run finishes nothing is written. Wall time decides
//! only when lines are written, never what they hold. A write holds whole lines; a kill
//! during a write can leave a torn last line, which [`Journal::resume`] drops.
//!
//! # Resuming
//!
//! [`Journal::resume`] reads the rows, checks that each belongs to the configuration (known
//! scenario and plan, run index in range and in the shard, the seed of its run index:
//! [`crate::config::Scope::check`]) and that its `check` is the hash of its text, so a row
//! changed after it was written (a digit, a flag, a `NaN`) is refused naming its line; a run
//! recorded twice must be recorded identically (its first row is kept). Then it cuts the
//! file after its last whole line and appends from there. A journal with another header is
//! refused, naming what differs. When the batch ends uninterrupted and its records are
//! written, the journal is removed ([`remove`]).

use std::fs::{File, OpenOptions};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

use phantasis_runner::seeds::fnv1a64;

use crate::codec::{self, Columns, Fields, Layout, Line, Schema};
use crate::config::Scope;
use crate::error::BatchError;
use crate::files;
use crate::partition::Shard;
use crate::row::RunRow;
use crate::sink::Sink;

/// The journal's file name in the output directory.
pub const JOURNAL_FILE: &str = "runs.partial.csv";

/// Identifies the layout of the journal (the start of its first line).
pub const JOURNAL_FORMAT: &str = "phantasis-journal/2";

/// The last column of the journal: the hash of the row's text before it.
pub const CHECK_COLUMN: &str = "check";

/// Rows buffered before they are written.
pub const FLUSH_RUNS: usize = 64;

/// Wall time after which the next finished run writes what is buffered.
pub const FLUSH_INTERVAL: Duration = Duration::from_secs(2);

/// What the first line of a journal names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Header {
    /// [`crate::config::RunConfig::hash`] of the configuration.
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
    schema: Schema,
    inner: Mutex<Inner>,
}

fn journal_error(path: &Path, message: String) -> BatchError {
    BatchError::Journal {
        path: path.to_path_buf(),
        message,
    }
}

/// The check of a row's text: 64-bit FNV-1a, 16 lowercase hex digits.
fn check_of(text: &[u8]) -> String {
    format!("{:016x}", fnv1a64(text))
}

/// The row's text with its check appended, ending the line.
fn sealed(mut line: Vec<u8>) -> Vec<u8> {
    if line.last() == Some(&b'\n') {
        line.pop();
    }
    let check = check_of(&line);
    line.push(b',');
    line.extend_from_slice(check.as_bytes());
    line.push(b'\n');
    line
}

/// Checks that the raw text of a journal record (its line end included) ends with the check
/// of the text before it.
fn verify(raw: &[u8]) -> Result<(), String> {
    let text = raw.strip_suffix(b"\n").unwrap_or(raw);
    let text = text.strip_suffix(b"\r").unwrap_or(text);
    let Some(comma) = text.iter().rposition(|&b| b == b',') else {
        return Err(format!("has no {CHECK_COLUMN} column"));
    };
    let (content, found) = (&text[..comma], &text[comma + 1..]);
    let expected = check_of(content);
    if found != expected.as_bytes() {
        return Err(format!(
            "{CHECK_COLUMN} {} does not match the row's text (its hash is {expected}): the row \
             was changed after it was written; run without --resume to start afresh",
            String::from_utf8_lossy(found)
        ));
    }
    Ok(())
}

fn line_bytes(schema: &Schema, cell: usize, row: &RunRow) -> Result<Vec<u8>, std::io::Error> {
    Line::journal(schema, cell, row).csv().map(sealed)
}

/// The journal's column names: the codec's journal layout and the check.
fn journal_columns(schema: &Schema) -> Vec<String> {
    let mut names = codec::columns(Layout::Journal, schema);
    names.push(CHECK_COLUMN.to_string());
    names
}

impl Journal {
    /// Starts a new, empty journal in `dir` (replacing an older one) for rows with the
    /// columns of `schema`.
    pub fn create(dir: &Path, header: &Header, schema: &Schema) -> Result<Journal, BatchError> {
        let path = dir.join(JOURNAL_FILE);
        let names = journal_columns(schema);
        let columns = codec::csv_bytes(&path, &names, [(); 0])?;
        let mut text = header.line().into_bytes();
        text.extend_from_slice(&columns);
        let mut file = File::create(&path).map_err(|e| BatchError::io(&path, e))?;
        file.write_all(&text)
            .and_then(|()| file.sync_data())
            .map_err(|e| BatchError::io(&path, e))?;
        Ok(Journal::open(path, schema, file))
    }

    fn open(path: PathBuf, schema: &Schema, file: File) -> Journal {
        Journal {
            path,
            schema: schema.clone(),
            inner: Mutex::new(Inner {
                file,
                buffer: Vec::new(),
                pending: 0,
                last_flush: Instant::now(),
                error: None,
            }),
        }
    }

    /// Opens the journal in `dir` to go on with it: checks its header against `header`, its
    /// columns against `schema` and each row against `scope`, and returns the rows recorded,
    /// as `(cell, row)`. `Ok(None)` when `dir` holds no journal (or not even its whole first
    /// lines): start afresh.
    pub fn resume(
        dir: &Path,
        header: &Header,
        schema: &Schema,
        scope: &Scope,
    ) -> Result<Option<Resumed>, BatchError> {
        let path = dir.join(JOURNAL_FILE);
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(BatchError::io(&path, e)),
        };
        // Only whole lines count: a kill during a write can leave a torn last line.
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
        let names = reader
            .headers()
            .map_err(|e| journal_error(&path, e.to_string()))?
            .clone();
        if names.is_empty() {
            return Ok(None);
        }
        if names.iter().ne(journal_columns(schema)) {
            return Err(journal_error(
                &path,
                "line 2 does not hold the journal's column names".to_string(),
            ));
        }
        let mut rows: Vec<(usize, RunRow)> = Vec::new();
        let mut first_of: std::collections::BTreeMap<_, (usize, Vec<u8>)> = Default::default();
        let mut record = csv::StringRecord::new();
        let names = Columns::new(&names);
        loop {
            let start = reader.position().byte() as usize;
            // The file's line: the body starts at its second line.
            let line = reader.position().line() as usize + 1;
            let more = reader
                .read_record(&mut record)
                .map_err(|e| journal_error(&path, format!("line {line}: {e}")))?;
            if !more {
                break;
            }
            let raw = &body.as_bytes()[start..reader.position().byte() as usize];
            let at_line = |m: String| journal_error(&path, format!("line {line}: {m}"));
            verify(raw).map_err(at_line)?;
            let (cell, row) = Fields::with(&names, &record)
                .and_then(|fields| fields.decode())
                .and_then(|(cell, row)| scope.check(cell, &row, header.shard).map(|()| (cell, row)))
                .map_err(at_line)?;
            let key = (cell, row.scenario.clone(), row.plan, row.run_index);
            let content = raw[..raw.iter().rposition(|&b| b == b',').unwrap_or(0)].to_vec();
            match first_of.get(&key) {
                None => {
                    first_of.insert(key, (line, content));
                    rows.push((cell, row));
                }
                Some((first, text)) if *text != content => {
                    return Err(at_line(format!(
                        "records run {} of {} plan {} again, with other values than line \
                         {first}; run without --resume to start afresh",
                        row.run_index, row.scenario, row.plan
                    )));
                }
                Some(_) => {}
            }
        }
        let mut file = OpenOptions::new()
            .write(true)
            .open(&path)
            .map_err(|e| BatchError::io(&path, e))?;
        file.set_len(whole as u64)
            .map_err(|e| BatchError::io(&path, e))?;
        std::io::Seek::seek(&mut file, std::io::SeekFrom::End(0))
            .map_err(|e| BatchError::io(&path, e))?;
        Ok(Some((Journal::open(path, schema, file), rows)))
    }

    fn lock(&self) -> MutexGuard<'_, Inner> {
        match self.inner.lock() {
            Ok(guard) => guard,
            Err(poisoned) => poisoned.into_inner(),
        }
    }

    /// Appends the row of a finished run (buffered; see the module docs).
    pub fn record(&self, cell: usize, row: &RunRow) {
        let line = line_bytes(&self.schema, cell, row);
        let mut inner = self.lock();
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
    pub fn finish(&self) -> Result<(), BatchError> {
        let mut inner = self.lock();
        inner.flush();
        match inner.error.take() {
            Some(e) => Err(BatchError::io(&self.path, e)),
            None => Ok(()),
        }
    }
}

impl Sink for Journal {
    fn finished(&self, cell: usize, row: &RunRow) {
        self.record(cell, row);
    }

    fn finish(&self) -> Result<(), BatchError> {
        Journal::finish(self)
    }

    fn broken(&self) -> bool {
        self.lock().error.is_some()
    }
}

/// Removes the journal of `dir` (after the batch's records are written); no journal is fine.
pub fn remove(dir: &Path) -> Result<(), BatchError> {
    files::remove_if_present(&dir.join(JOURNAL_FILE))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::row::Outcome;
    use phantasis_model::Policy;
    use phantasis_runner::metrics::Metrics;
    use phantasis_runner::replan_times::{PathCounts, ReplanTimes};
    use phantasis_runner::seeds::run_seed;

    fn row(run_index: u64, x: f64) -> RunRow {
        RunRow {
            scenario: "s".to_string(),
            plan: Policy::B,
            run_index,
            seed: run_seed(5, "s", run_index),
            suspect_real: Some(run_index % 2 == 0),
            drawn: vec![("suspect.s_m".to_string(), 20.0 + x / 7.0)],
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
                replans: replans(),
                suspect_real: run_index % 2 == 0,
                time_to_cross: (run_index % 3 == 0).then_some(x / 7.0),
                ..Metrics::default()
            }),
        }
    }

    /// Two replans, of 11 µs and 13 µs (bins 10 µs and 12 µs), one certified, one plan Z.
    fn replans() -> ReplanTimes {
        let paths = PathCounts {
            certificate: 1,
            plan_z: 1,
            ..PathCounts::default()
        };
        ReplanTimes::from_parts(&[(10, 1), (12, 1)], 13, paths).expect("consistent")
    }

    fn header() -> Header {
        Header {
            config: "00ff".to_string(),
            shard: Shard { k: 2, n: 3 },
            version: "v 1 (abc)".to_string(),
        }
    }

    fn schema() -> Schema {
        Schema {
            draws: vec!["suspect.s_m".to_string()],
            axes: Vec::new(),
        }
    }

    fn scope() -> Scope {
        Scope {
            scenarios: vec!["s".to_string()],
            plans: vec![Policy::A, Policy::B],
            runs: 20,
            base_seed: 5,
            cells: 2,
        }
    }

    #[test]
    fn rows_read_back_bit_for_bit_and_a_torn_line_is_dropped() {
        let dir = tempfile::tempdir().expect("tmp");
        let journal = Journal::create(dir.path(), &header(), &schema()).expect("created");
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
        // A kill in the middle of the next write: half a line, no line end.
        let path = dir.path().join(JOURNAL_FILE);
        let mut bytes = std::fs::read(&path).expect("read");
        let whole = bytes.len();
        bytes.extend_from_slice(b"0,s,B,10,123,true,ok,fal");
        std::fs::write(&path, &bytes).expect("write");
        let (journal, rows) = Journal::resume(dir.path(), &header(), &schema(), &scope())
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
        let (_, again) = Journal::resume(dir.path(), &header(), &schema(), &scope())
            .expect("resumes")
            .expect("a journal");
        assert_eq!(again.len(), 4);
        assert_eq!(again[3], (0, row(13, 2.0)));
    }

    #[test]
    fn another_configuration_or_a_foreign_row_is_refused() {
        let dir = tempfile::tempdir().expect("tmp");
        Journal::create(dir.path(), &header(), &schema())
            .expect("created")
            .finish()
            .expect("flushed");
        let other = Header {
            config: "00fe".to_string(),
            ..header()
        };
        let err = Journal::resume(dir.path(), &other, &schema(), &scope())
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
        let err = Journal::resume(dir.path(), &moved, &schema(), &scope())
            .err()
            .expect("refused")
            .to_string();
        assert!(err.contains("another shard (2/3; this run: 1/3)"), "{err}");
        // Run 3 is in shard 1/3 (3 mod 3 = 0), not in 2/3.
        let journal = Journal::create(dir.path(), &header(), &schema()).expect("created");
        journal.record(0, &row(3, 1.0));
        journal.finish().expect("flushed");
        let err = Journal::resume(dir.path(), &header(), &schema(), &scope())
            .err()
            .expect("refused")
            .to_string();
        assert!(
            err.contains("line 3: run 3 is not a run of shard 2/3"),
            "{err}"
        );
        // Another schema (a scenario that draws another field) is refused.
        let drawn = Schema {
            draws: vec!["sensor.clutter_mean".to_string()],
            axes: Vec::new(),
        };
        let err = Journal::resume(dir.path(), &header(), &drawn, &scope())
            .err()
            .expect("refused")
            .to_string();
        assert!(
            err.contains("line 2 does not hold the journal's column names"),
            "{err}"
        );
        // No journal at all: start afresh.
        let empty = tempfile::tempdir().expect("tmp");
        assert!(
            Journal::resume(empty.path(), &header(), &schema(), &scope())
                .expect("fine")
                .is_none()
        );
    }

    /// A journal of three rows, its path and its text.
    fn written() -> (tempfile::TempDir, PathBuf, String) {
        let dir = tempfile::tempdir().expect("tmp");
        let journal = Journal::create(dir.path(), &header(), &schema()).expect("created");
        for (cell, r) in [(0, row(1, 0.25)), (1, row(4, 0.5)), (0, row(7, 2.0))] {
            journal.record(cell, &r);
        }
        journal.finish().expect("flushed");
        let path = dir.path().join(JOURNAL_FILE);
        let text = std::fs::read_to_string(&path).expect("read");
        (dir, path, text)
    }

    fn refusal(dir: &Path) -> String {
        Journal::resume(dir, &header(), &schema(), &scope())
            .err()
            .expect("refused")
            .to_string()
    }

    /// The value of column `name` in line `line` (1-based) of `text`.
    fn field(text: &str, line: usize, name: &str) -> String {
        let columns: Vec<&str> = text.lines().nth(1).expect("columns").split(',').collect();
        let at = columns.iter().position(|c| *c == name).expect("column");
        text.lines()
            .nth(line - 1)
            .expect("line")
            .split(',')
            .nth(at)
            .expect("field")
            .to_string()
    }

    fn replace_field(text: &str, line: usize, name: &str, value: &str) -> String {
        let columns: Vec<&str> = text.lines().nth(1).expect("columns").split(',').collect();
        let at = columns.iter().position(|c| *c == name).expect("column");
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let mut fields: Vec<String> = lines[line - 1].split(',').map(String::from).collect();
        fields[at] = value.to_string();
        lines[line - 1] = fields.join(",");
        lines.join("\n") + "\n"
    }

    #[test]
    fn every_row_carries_the_hash_of_its_text() {
        let (_dir, _path, text) = written();
        assert!(text.starts_with("# phantasis-journal/2 "), "{text}");
        for line in text.lines().skip(2) {
            let (content, check) = line.rsplit_once(',').expect("a check");
            assert_eq!(check, format!("{:016x}", fnv1a64(content.as_bytes())));
        }
    }

    #[test]
    fn a_changed_digit_a_nan_or_a_flipped_flag_is_refused_naming_its_line() {
        let (dir, path, text) = written();
        let max_decel = field(&text, 4, "max_decel");
        let changed_digit = {
            let mut chars: Vec<char> = max_decel.chars().collect();
            let last = chars.len() - 1;
            chars[last] = if chars[last] == '1' { '2' } else { '1' };
            chars.into_iter().collect::<String>()
        };
        let cases = [
            replace_field(&text, 4, "max_decel", &changed_digit),
            replace_field(&text, 5, "plan_z_count", "8"),
            replace_field(&text, 3, "time_lost", "NaN"),
            replace_field(&text, 4, "collision", "true"),
        ];
        let lines = [4, 5, 3, 4];
        for (tampered, line) in cases.iter().zip(lines) {
            assert_ne!(tampered, &text);
            std::fs::write(&path, tampered).expect("write");
            let err = refusal(dir.path());
            assert!(
                err.contains(&format!("line {line}: check ")) && err.contains("was changed"),
                "{err}"
            );
        }
        // The untouched journal resumes with its three rows.
        std::fs::write(&path, &text).expect("write");
        let (_, rows) = Journal::resume(dir.path(), &header(), &schema(), &scope())
            .expect("resumes")
            .expect("a journal");
        assert_eq!(rows.len(), 3);
    }

    #[test]
    fn an_altered_copy_inserted_before_its_row_is_refused() {
        let (dir, path, text) = written();
        let lines: Vec<&str> = text.lines().collect();
        // A copy of line 4 with another max_decel, resealed with a valid check, before it.
        let altered = replace_field(&text, 4, "max_decel", "0.125");
        let copy = altered.lines().nth(3).expect("line");
        let (content, _) = copy.rsplit_once(',').expect("check");
        let resealed = format!("{content},{:016x}", fnv1a64(content.as_bytes()));
        let mut out: Vec<&str> = lines[..3].to_vec();
        out.push(&resealed);
        out.extend_from_slice(&lines[3..]);
        std::fs::write(&path, out.join("\n") + "\n").expect("write");
        let err = refusal(dir.path());
        assert!(
            err.contains("line 5: records run 4 of s plan B again, with other values than line 4"),
            "{err}"
        );
        // Without resealing, the copy's own check fails first.
        let mut out: Vec<&str> = lines[..3].to_vec();
        out.push(copy);
        out.extend_from_slice(&lines[3..]);
        std::fs::write(&path, out.join("\n") + "\n").expect("write");
        assert!(refusal(dir.path()).contains("line 4: check "));
    }
}
