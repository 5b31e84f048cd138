//! The merge of all shards of a batch into the results of the unsharded batch, byte for byte.
//!
//! [`merge`] reads every directory before it writes anything, and refuses (naming the
//! directories) shards of different configurations or code versions (or of another version
//! than the merging program), shards of different `N` (their run indices overlap), a shard
//! given twice, missing shards (naming them), and incomplete shards (stopped, or a row missing,
//! duplicated or outside the shard). The rows go, a row at a time as each shard is read, to
//! the merged batch's temporary file ([`crate::store`]), which merges each group's sorted
//! runs (one per shard) into record order; the merge then writes what the unsharded command
//! writes, with the same functions: `mc` records, plots and logs, or the sweep's
//! `sweep.csv`, figures and `runs.csv`. The global `k` worst runs of a plan are among the union
//! of each shard's `k` worst (the ranking is a total order), so the worst-run logs are copied
//! from the shard that ran them; a log is a function of its run, so the bytes are those of
//! the unsharded batch. `timing.csv` is the union of the shards' wall-clock solve times (their
//! histograms and path counts too), and `replans.csv` is made from that union as the
//! unsharded batch makes it from its runs: like every `timing.csv`, they are not
//! reproducible.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use csv::StringRecord;

use crate::batch::Batch;
use crate::codec::{self, Columns, Fields, Layout, TIMING_COLUMNS};
use crate::config::RunConfig;
use crate::error::BatchError;
use crate::files::write_atomic;
use crate::manifest::{remove_manifest, Manifest, MANIFEST_FILE};
use crate::output::{write_sweep, write_tables, SWEEP_RUNS_FILE};
use crate::partition::Shard;
use crate::row::RunRow;
use crate::settings::{Plans, Settings, SettingsBuilder};
use crate::store::{RowsBuilder, Spill};
use crate::sweep::{assemble, Sweep, Swept};
use crate::worst::{log_name, logged_runs};

/// What a merge produced.
#[derive(Debug, Clone)]
pub enum Merged {
    /// The `mc` batch of all shards.
    Mc(Batch),
    /// The sweep of all shards.
    Sweep(Sweep),
}

fn refused(message: String) -> BatchError {
    BatchError::Refused(message)
}

/// A CSV file of a shard directory: its path, reader and checked header.
struct ShardFile {
    path: PathBuf,
    reader: csv::Reader<std::fs::File>,
    columns: Arc<Columns>,
    record: StringRecord,
    line: usize,
}

impl ShardFile {
    /// Opens `dir/name` and checks that its first line holds `columns`.
    fn open<C: AsRef<str>>(dir: &Path, name: &str, columns: &[C]) -> Result<ShardFile, BatchError> {
        let path = dir.join(name);
        let mut reader = csv::ReaderBuilder::new()
            .flexible(true)
            .from_path(&path)
            .map_err(|e| refused(format!("{}: {e}", path.display())))?;
        let headers = reader
            .headers()
            .map_err(|e| refused(format!("{}: line 1: {e}", path.display())))?
            .clone();
        if headers.iter().ne(columns.iter().map(AsRef::as_ref)) {
            return Err(refused(format!(
                "{}: line 1: not the expected column names",
                path.display()
            )));
        }
        Ok(ShardFile {
            path,
            reader,
            columns: Columns::new(&headers),
            record: StringRecord::new(),
            line: 1,
        })
    }

    /// The error of the row last read.
    fn bad(&self, message: &dyn std::fmt::Display) -> BatchError {
        refused(format!(
            "{}: line {}: {message}",
            self.path.display(),
            self.line
        ))
    }

    /// The fields of the next row (`None` at the end of the file).
    fn next(&mut self) -> Result<Option<Fields>, BatchError> {
        self.line += 1;
        match self.reader.read_record(&mut self.record) {
            Ok(false) => Ok(None),
            Ok(true) => Fields::with(&self.columns, &self.record)
                .map(Some)
                .map_err(|m| self.bad(&m)),
            Err(e) => Err(self.bad(&e)),
        }
    }
}

/// Hands every row of one shard directory to `each`, as `(cell, row)`, in the order of its
/// files: one row in memory at a time.
fn read_rows(
    dir: &Path,
    manifest: &Manifest,
    mut each: impl FnMut(usize, RunRow) -> Result<(), BatchError>,
) -> Result<(), BatchError> {
    let schema = manifest.config.schema();
    if manifest.config.sweep.is_some() {
        let columns = codec::columns(Layout::Journal, &schema);
        let mut file = ShardFile::open(dir, SWEEP_RUNS_FILE, &columns)?;
        while let Some(fields) = file.next()? {
            let (cell, row) = fields.decode().map_err(|m| file.bad(&m))?;
            each(cell, row)?;
        }
        return Ok(());
    }
    let mut runs = ShardFile::open(dir, "runs.csv", &codec::columns(Layout::Runs, &schema))?;
    let mut timing = ShardFile::open(dir, "timing.csv", &TIMING_COLUMNS)?;
    while let Some(mut fields) = runs.next()? {
        let Some(time) = timing.next()? else {
            return Err(timing.bad(&"missing row"));
        };
        if !fields.same_run(&time) {
            return Err(timing.bad(&"does not match runs.csv"));
        }
        fields.add_solve_times(&time);
        let (cell, row) = fields.decode().map_err(|m| runs.bad(&m))?;
        each(cell, row)?;
    }
    Ok(())
}

/// Checks that `shards` (directory, manifest) are every shard of one configuration, made by
/// `version`.
fn check_set(shards: &[(PathBuf, Manifest)], version: &str) -> Result<(), BatchError> {
    let Some((dir0, first)) = shards.first() else {
        return Err(refused("no shard directory given".to_string()));
    };
    if first.version != version {
        return Err(refused(format!(
            "{}: written by code version `{}`, this program is `{version}`: merge with the \
             program that ran the shards",
            dir0.display(),
            first.version
        )));
    }
    for (dir, m) in shards {
        if m.version != first.version {
            return Err(refused(format!(
                "{} and {}: written by different code versions (`{}`, `{}`)",
                dir0.display(),
                dir.display(),
                first.version,
                m.version
            )));
        }
        if let Some(diff) = first.config.difference(&m.config) {
            return Err(refused(format!(
                "{} and {}: different configurations: {diff}",
                dir0.display(),
                dir.display()
            )));
        }
        if m.config_hash != m.config.hash() {
            return Err(refused(format!(
                "{}: {MANIFEST_FILE} was edited (its config_hash does not match its config)",
                dir.display()
            )));
        }
        if m.shard.n != first.shard.n {
            return Err(refused(format!(
                "{} (shard {}) and {} (shard {}): split into different numbers of shards, \
                 so their run indices overlap",
                dir0.display(),
                first.shard,
                dir.display(),
                m.shard
            )));
        }
        if !m.complete {
            return Err(refused(format!(
                "{}: shard {} is incomplete (stopped before all its runs were done); finish \
                 it with --resume",
                dir.display(),
                m.shard
            )));
        }
    }
    let mut by_k: Vec<(u64, &PathBuf)> = shards.iter().map(|(d, m)| (m.shard.k, d)).collect();
    by_k.sort();
    for pair in by_k.windows(2) {
        if pair[0].0 == pair[1].0 {
            return Err(refused(format!(
                "shard {}/{} is given twice ({} and {}): their run indices overlap",
                pair[0].0,
                first.shard.n,
                pair[0].1.display(),
                pair[1].1.display()
            )));
        }
    }
    let present: BTreeSet<u64> = by_k.iter().map(|(k, _)| *k).collect();
    let missing: Vec<String> = (1..=first.shard.n)
        .filter(|k| !present.contains(k))
        .map(|k| format!("{k}/{}", first.shard.n))
        .collect();
    if !missing.is_empty() {
        return Err(refused(format!(
            "{} of {} shards missing: {}",
            missing.len(),
            first.shard.n,
            missing.join(", ")
        )));
    }
    Ok(())
}

/// The settings a configuration ran with (on one thread: a merge runs nothing).
fn settings_of(config: &RunConfig) -> Result<Settings, BatchError> {
    let joined = |problems: Vec<BatchError>| {
        let messages: Vec<String> = problems.iter().map(|e| e.to_string()).collect();
        refused(format!("{MANIFEST_FILE}: {}", messages.join("; ")))
    };
    SettingsBuilder {
        runs: config.runs,
        plans: Plans::new(config.plans.iter().copied()).map_err(joined)?,
        threads: 1,
        base_seed: config.base_seed,
        log_worst: config.log_worst,
    }
    .build()
    .map_err(joined)
}

/// Merges the shard directories `dirs` into `out` (see the module docs); `version` is the
/// code version of the merging program. Nothing is written unless every check passes.
/// Returns the merged result and the files written.
pub fn merge(
    dirs: &[PathBuf],
    out: &Path,
    version: &str,
) -> Result<(Merged, Vec<PathBuf>), BatchError> {
    let mut shards = Vec::new();
    for dir in dirs {
        shards.push((dir.clone(), Manifest::read(dir)?));
    }
    if let Ok(out_real) = out.canonicalize() {
        for dir in dirs {
            if dir.canonicalize().is_ok_and(|d| d == out_real) {
                return Err(refused(format!(
                    "--out {}: is one of the shard directories",
                    out.display()
                )));
            }
        }
    }
    check_set(&shards, version)?;
    let config = &shards[0].1.config;
    let scope = config
        .scope()
        .map_err(|m| refused(format!("{}: sweep grid: {m}", shards[0].0.display())))?;
    // The rows go to the merged batch's temporary file shard by shard: one shard's rows are
    // in memory at a time.
    let spill = Spill::new()?;
    let mut cells: Vec<RowsBuilder> = (0..scope.cells)
        .map(|_| RowsBuilder::new(spill.clone(), config.draws.clone()))
        .collect();
    for (dir, m) in &shards {
        let mut seen = BTreeSet::new();
        read_rows(dir, m, |cell, row| {
            scope
                .check(cell, &row, m.shard)
                .map_err(|e| refused(format!("{}: {e}", dir.display())))?;
            if !seen.insert((cell, row.scenario.clone(), row.plan, row.run_index)) {
                return Err(refused(format!(
                    "{}: run {} of {} plan {} is recorded twice",
                    dir.display(),
                    row.run_index,
                    row.scenario,
                    row.plan
                )));
            }
            match cells.get_mut(cell) {
                Some(c) => c.push(&row),
                None => Ok(()),
            }
        })?;
        let expected = scope.count(m.shard);
        if seen.len() as u64 != expected {
            return Err(refused(format!(
                "{}: shard {} is incomplete: {} of its {expected} runs recorded",
                dir.display(),
                m.shard,
                seen.len()
            )));
        }
    }
    let settings = settings_of(config)?;
    // Held while the merged results are written (dropped when this function returns).
    let _lock = crate::lock::DirLock::acquire(out)?;
    let n = shards[0].1.shard.n;
    match &config.sweep {
        None => {
            let planned = (scope.scenarios.len() * config.plans.len()) as u64 * config.runs;
            let rows = cells.swap_remove(0).finish(&config.scenarios)?;
            let batch = Batch {
                settings,
                scenarios: config.scenarios.clone(),
                draws: config.draws.clone(),
                rows,
                planned,
                interrupted: false,
            };
            // The logs to copy, each from the shard that ran it; all found before writing.
            let mut logs = Vec::new();
            for row in logged_runs(&batch)? {
                let name = log_name(&row);
                let k = Shard::of(row.run_index, n).k;
                let Some((dir, _)) = shards.iter().find(|(_, m)| m.shard.k == k) else {
                    continue;
                };
                let source = dir.join("logs").join(&name);
                if !source.is_file() {
                    return Err(refused(format!(
                        "{}: lacks the log of one of its worst runs",
                        source.display()
                    )));
                }
                logs.push((source, name));
            }
            let mut written = write_tables(&batch, out, version)?;
            remove_manifest(out)?;
            for (source, name) in logs {
                let target = out.join("logs").join(&name);
                let bytes = std::fs::read(&source).map_err(|e| BatchError::io(&source, e))?;
                write_atomic(&target, &bytes)?;
                written.push(target);
            }
            Ok((Merged::Mc(batch), written))
        }
        Some(sweep_config) => {
            let grid = sweep_config
                .grid()
                .map_err(|m| refused(format!("sweep grid: {m}")))?;
            let planned = config.plans.len() as u64 * config.runs;
            let batches: Vec<Batch> = cells
                .into_iter()
                .map(|rows| {
                    Ok(Batch {
                        settings: settings.clone(),
                        scenarios: config.scenarios.clone(),
                        draws: config.draws.clone(),
                        rows: rows.finish(&config.scenarios)?,
                        planned,
                        interrupted: false,
                    })
                })
                .collect::<Result<_, BatchError>>()?;
            let Some(scenario) = config.scenarios.first() else {
                return Err(refused(format!(
                    "{}: a sweep of no scenario",
                    shards[0].0.display()
                )));
            };
            let swept = Swept {
                scenario,
                settings: &settings,
                grid: &grid,
            };
            let merged = assemble(swept, batches, false)?;
            let written = write_sweep(&merged, out)?;
            remove_manifest(out)?;
            Ok((Merged::Sweep(merged), written))
        }
    }
}
