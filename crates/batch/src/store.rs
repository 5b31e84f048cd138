//! Where a batch keeps its rows: a temporary file, not memory, so a batch's memory does not
//! grow with its runs.
//!
//! Rows are written as they arrive, in the journal's layout ([`Layout::Journal`]: the one
//! row schema, which reads back bit for bit; a row's draws are those of the batch's draw
//! columns), into one anonymous temporary file per batch run ([`Spill`]: the operating
//! system removes it when its last handle closes, so a killed process leaves nothing
//! behind). Rows of one scenario and plan (a *group*) are buffered together and written in
//! extents of up to [`EXTENT_BYTES`]; the buffers are written out whenever the scenario
//! changes, so at most one scenario's buffers are held. What stays in memory per group is
//! its list of extents.
//!
//! [`Rows`] reads the rows back an extent at a time and decodes them a row at a time: every
//! row in record order ([`Rows::iter`]), one group in run order ([`Rows::stream`]), or the
//! plans of a scenario side by side on their run indices ([`Rows::lockstep`]: the paired
//! comparisons). The engine hands rows over in job order (scenario, then run index), so a
//! fresh batch's groups are in run order as written. A group whose rows arrived as several
//! sorted runs (a resumed journal's rows, then the new ones; a merge's shards one after the
//! other) has them merged into one when the rows are finished, reading each run an extent
//! at a time.

use std::fmt;
use std::fs::File;
use std::io::{Cursor, Read, Seek, SeekFrom, Write};
use std::iter::Peekable;
use std::sync::{Arc, Mutex};

use csv::StringRecord;
use phantasis_model::Policy;

use crate::codec::{columns, Columns, Fields, Layout, Line, Schema};
use crate::error::BatchError;
use crate::row::{RunRow, ScenarioInfo};

/// A group's buffer is written out when it holds this many bytes.
pub const EXTENT_BYTES: usize = 64 * 1024;

/// The error of the temporary file: an I/O error (exit 74), named by the directory it is in.
fn spill_error(e: impl fmt::Display) -> BatchError {
    BatchError::io(
        &std::env::temp_dir(),
        std::io::Error::other(format!("the temporary file of the batch's rows: {e}")),
    )
}

/// A stretch of the temporary file: `len` bytes from `offset`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Extent {
    offset: u64,
    len: u64,
}

/// The temporary file of a batch's rows, shared by the rows of all its cells.
pub struct Spill {
    file: Mutex<(File, u64)>,
}

impl fmt::Debug for Spill {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Spill")
    }
}

impl Spill {
    /// A new, empty temporary file (in the system's temporary directory).
    pub fn new() -> Result<Arc<Spill>, BatchError> {
        let file = tempfile::tempfile().map_err(spill_error)?;
        Ok(Arc::new(Spill {
            file: Mutex::new((file, 0)),
        }))
    }

    fn append(&self, bytes: &[u8]) -> Result<Extent, BatchError> {
        let mut held = self.file.lock().unwrap_or_else(|p| p.into_inner());
        let (file, end) = &mut *held;
        file.seek(SeekFrom::Start(*end)).map_err(spill_error)?;
        file.write_all(bytes).map_err(spill_error)?;
        let extent = Extent {
            offset: *end,
            len: bytes.len() as u64,
        };
        *end += extent.len;
        Ok(extent)
    }

    /// Appends `bytes` (if any) as the next of `extents`, and empties them.
    fn seal(&self, bytes: &mut Vec<u8>, extents: &mut Vec<Extent>) -> Result<(), BatchError> {
        if !bytes.is_empty() {
            extents.push(self.append(bytes)?);
            bytes.clear();
        }
        Ok(())
    }

    fn read(&self, extent: Extent) -> Result<Vec<u8>, BatchError> {
        let mut held = self.file.lock().unwrap_or_else(|p| p.into_inner());
        let (file, _) = &mut *held;
        file.seek(SeekFrom::Start(extent.offset))
            .map_err(spill_error)?;
        let mut bytes = vec![0; extent.len as usize];
        file.read_exact(&mut bytes).map_err(spill_error)?;
        Ok(bytes)
    }
}

/// The rows of one scenario and plan.
#[derive(Debug, Clone)]
struct Group {
    scenario: String,
    plan: Policy,
    extents: Vec<Extent>,
    rows: usize,
}

/// A group while rows arrive.
#[derive(Debug)]
struct Pending {
    group: Group,
    buffer: Vec<u8>,
    last_run: Option<u64>,
    /// Where each sorted run of its rows after the first begins: an index into its extents
    /// (a row that arrives before the last one's run index begins a new run).
    runs: Vec<usize>,
}

/// The codec of the temporary file: the journal's layout with a batch's draw columns.
#[derive(Debug, Clone)]
struct Codec {
    spill: Arc<Spill>,
    schema: Schema,
    header: Arc<Columns>,
}

impl Codec {
    fn encode(&self, row: &RunRow, out: &mut Vec<u8>) -> Result<(), BatchError> {
        let line = Line::journal(&self.schema, 0, row)
            .csv()
            .map_err(spill_error)?;
        out.extend_from_slice(&line);
        Ok(())
    }

    /// The reader of the rows of `extent`.
    fn open(&self, extent: Extent) -> Result<csv::Reader<Cursor<Vec<u8>>>, BatchError> {
        let bytes = self.spill.read(extent)?;
        Ok(csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(Cursor::new(bytes)))
    }

    /// The row of `record`, a line of the temporary file.
    fn decode(&self, record: &StringRecord) -> Result<RunRow, BatchError> {
        let fields = Fields::with(&self.header, record).map_err(spill_error)?;
        Ok(fields.decode().map_err(spill_error)?.1)
    }

    /// The rows of `group`, in the order they were written, a row at a time.
    fn stream<'a>(&'a self, group: Option<&'a Group>) -> Stream<'a> {
        self.stream_extents(group.map_or(&[][..], |g| &g.extents))
    }

    /// The rows of `extents`, in order, a row at a time.
    fn stream_extents<'a>(&'a self, extents: &'a [Extent]) -> Stream<'a> {
        Stream {
            codec: self,
            extents: extents.iter(),
            reader: None,
            record: StringRecord::new(),
        }
    }

    /// The rows of `extents`, sorted runs of run indices beginning at the extents `runs`
    /// (and at the first), merged into one sorted run (of two rows of one run index, the
    /// earlier run's first) and written again: the new extents.
    fn merge_runs(&self, extents: &[Extent], runs: &[usize]) -> Result<Vec<Extent>, BatchError> {
        let starts = std::iter::once(0).chain(runs.iter().copied());
        let ends = runs.iter().copied().chain(std::iter::once(extents.len()));
        let mut streams: Vec<_> = starts
            .zip(ends)
            .map(|(a, b)| self.stream_extents(&extents[a..b]).peekable())
            .collect();
        let mut merged = Vec::new();
        let mut bytes = Vec::new();
        while let Some((k, _)) = smallest(&mut streams)? {
            if let Some(Ok(row)) = streams[k].next() {
                self.encode(&row, &mut bytes)?;
            }
            if bytes.len() >= EXTENT_BYTES {
                self.spill.seal(&mut bytes, &mut merged)?;
            }
        }
        self.spill.seal(&mut bytes, &mut merged)?;
        Ok(merged)
    }
}

/// Of `streams`, the first whose next row has the smallest run index, with that index
/// (`None` when every stream has ended); a stream's error ends the search.
fn smallest(streams: &mut [Peekable<Stream<'_>>]) -> Result<Option<(usize, u64)>, BatchError> {
    let mut next: Option<(usize, u64)> = None;
    for (k, stream) in streams.iter_mut().enumerate() {
        match stream.peek() {
            Some(Ok(row)) if next.is_none_or(|(_, run)| row.run_index < run) => {
                next = Some((k, row.run_index));
            }
            Some(Err(_)) => {
                if let Some(Err(e)) = stream.next() {
                    return Err(e);
                }
            }
            _ => {}
        }
    }
    Ok(next)
}

/// The rows of one scenario and plan, in run order, read an extent and decoded a row at a
/// time.
pub struct Stream<'a> {
    codec: &'a Codec,
    extents: std::slice::Iter<'a, Extent>,
    reader: Option<csv::Reader<Cursor<Vec<u8>>>>,
    record: StringRecord,
}

impl Stream<'_> {
    fn next_row(&mut self) -> Result<Option<RunRow>, BatchError> {
        loop {
            if let Some(reader) = &mut self.reader {
                if reader.read_record(&mut self.record).map_err(spill_error)? {
                    return self.codec.decode(&self.record).map(Some);
                }
                self.reader = None;
            }
            let Some(&extent) = self.extents.next() else {
                return Ok(None);
            };
            self.reader = Some(self.codec.open(extent)?);
        }
    }
}

impl Iterator for Stream<'_> {
    type Item = Result<RunRow, BatchError>;

    fn next(&mut self) -> Option<Self::Item> {
        match self.next_row() {
            Ok(row) => row.map(Ok),
            Err(e) => {
                // The stream ends at its first error.
                self.extents = [].iter();
                self.reader = None;
                Some(Err(e))
            }
        }
    }
}

/// Rows of a batch as they arrive, in any order.
#[derive(Debug)]
pub struct RowsBuilder {
    codec: Codec,
    pending: Vec<Pending>,
    scenario: Option<String>,
    failed: usize,
}

impl RowsBuilder {
    /// Rows with the draw columns `draws`, kept in `spill`.
    pub fn new(spill: Arc<Spill>, draws: Vec<String>) -> RowsBuilder {
        let schema = Schema {
            draws,
            axes: Vec::new(),
        };
        let header = Columns::new(columns(Layout::Journal, &schema));
        RowsBuilder {
            codec: Codec {
                spill,
                schema,
                header,
            },
            pending: Vec::new(),
            scenario: None,
            failed: 0,
        }
    }

    /// Adds `row`.
    pub fn push(&mut self, row: &RunRow) -> Result<(), BatchError> {
        if self.scenario.as_deref() != Some(row.scenario.as_str()) {
            self.write_out()?;
            self.scenario = Some(row.scenario.clone());
        }
        let at = match self
            .pending
            .iter()
            .position(|p| p.group.plan == row.plan && p.group.scenario == row.scenario)
        {
            Some(at) => at,
            None => {
                self.pending.push(Pending {
                    group: Group {
                        scenario: row.scenario.clone(),
                        plan: row.plan,
                        extents: Vec::new(),
                        rows: 0,
                    },
                    buffer: Vec::new(),
                    last_run: None,
                    runs: Vec::new(),
                });
                self.pending.len() - 1
            }
        };
        let p = &mut self.pending[at];
        if p.last_run.is_some_and(|last| row.run_index <= last) {
            self.codec.spill.seal(&mut p.buffer, &mut p.group.extents)?;
            p.runs.push(p.group.extents.len());
        }
        self.codec.encode(row, &mut p.buffer)?;
        p.last_run = Some(row.run_index);
        p.group.rows += 1;
        if row.metrics().is_none() {
            self.failed += 1;
        }
        if p.buffer.len() >= EXTENT_BYTES {
            self.codec.spill.seal(&mut p.buffer, &mut p.group.extents)?;
        }
        Ok(())
    }

    /// Writes every buffer out (and frees it).
    fn write_out(&mut self) -> Result<(), BatchError> {
        for p in &mut self.pending {
            self.codec.spill.seal(&mut p.buffer, &mut p.group.extents)?;
            p.buffer = Vec::new();
        }
        Ok(())
    }

    /// The rows, their groups in record order: by scenario in the order of `scenarios`,
    /// then plan; each group in run order.
    pub fn finish(mut self, scenarios: &[ScenarioInfo]) -> Result<Rows, BatchError> {
        self.write_out()?;
        let mut groups = Vec::with_capacity(self.pending.len());
        for p in self.pending {
            let mut group = p.group;
            // Rows of a resumed journal before the new ones, or of a merge's shards one
            // after the other: sorted runs, merged into one.
            if !p.runs.is_empty() {
                group.extents = self.codec.merge_runs(&group.extents, &p.runs)?;
            }
            groups.push(group);
        }
        let rank = |name: &str| scenarios.iter().position(|s| s.name == name);
        groups.sort_by_key(|g| (rank(&g.scenario), g.plan));
        Ok(Rows {
            failed: self.failed,
            groups,
            codec: self.codec,
        })
    }
}

/// The rows of a finished (or interrupted) batch, kept in its temporary file, sorted by
/// scenario (in the batch's order), plan, run index: the row order of every record.
#[derive(Debug, Clone)]
pub struct Rows {
    codec: Codec,
    groups: Vec<Group>,
    failed: usize,
}

impl Rows {
    /// `rows` (in any order), kept in a new temporary file.
    pub fn of(
        rows: &[RunRow],
        draws: Vec<String>,
        scenarios: &[ScenarioInfo],
    ) -> Result<Rows, BatchError> {
        let mut builder = RowsBuilder::new(Spill::new()?, draws);
        for row in rows {
            builder.push(row)?;
        }
        builder.finish(scenarios)
    }

    /// How many rows (runs that finished or failed).
    pub fn len(&self) -> usize {
        self.groups.iter().map(|g| g.rows).sum()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// How many of them failed.
    pub fn failed_count(&self) -> usize {
        self.failed
    }

    /// The rows of `plan` in `scenario`, in run order (none if it has none), read an extent
    /// at a time.
    pub fn stream(&self, scenario: &str, plan: Policy) -> Stream<'_> {
        let group = self
            .groups
            .iter()
            .find(|g| g.plan == plan && g.scenario == scenario);
        self.codec.stream(group)
    }

    /// Every run index of `scenario` that a row of one of `plans` has, in ascending order,
    /// with the row of each plan (`None` where the plan has none), handed to `each`: the
    /// runs of several plans side by side on their common seeds, read an extent at a time.
    pub fn lockstep(
        &self,
        scenario: &str,
        plans: &[Policy],
        mut each: impl FnMut(&[Option<RunRow>]),
    ) -> Result<(), BatchError> {
        let mut streams: Vec<_> = plans
            .iter()
            .map(|&plan| self.stream(scenario, plan).peekable())
            .collect();
        let mut at: Vec<Option<RunRow>> = vec![None; plans.len()];
        while let Some((_, run)) = smallest(&mut streams)? {
            for (stream, slot) in streams.iter_mut().zip(&mut at) {
                *slot = match stream.peek() {
                    Some(Ok(row)) if row.run_index == run => stream.next().and_then(Result::ok),
                    _ => None,
                };
            }
            each(&at);
        }
        Ok(())
    }

    /// Every row in record order, read an extent at a time.
    pub fn iter(&self) -> impl Iterator<Item = Result<RunRow, BatchError>> + '_ {
        self.groups
            .iter()
            .flat_map(|group| self.codec.stream(Some(group)))
    }

    /// Every row, in record order, in memory.
    pub fn to_vec(&self) -> Result<Vec<RunRow>, BatchError> {
        self.iter().collect()
    }

    /// The failed rows, in record order.
    pub fn failed(&self) -> Result<Vec<RunRow>, BatchError> {
        let mut failed = Vec::new();
        if self.failed > 0 {
            for row in self.iter() {
                let row = row?;
                if row.metrics().is_none() {
                    failed.push(row);
                }
            }
        }
        Ok(failed)
    }
}
