//! Shards of a batch, their manifests, and the merge of all shards into the results of the
//! unsharded batch, byte for byte.
//!
//! # Partition
//!
//! Run index `r` (of every scenario, and of every sweep cell) belongs to shard `K` of `N`
//! (`1 ≤ K ≤ N`) when
//!
//! ```text
//! r mod N = K − 1
//! ```
//!
//! so the shards are disjoint, their union is every run, and their sizes differ by at most
//! one run index. Seeds depend on (base seed, scenario, run index) only, so a run has the same
//! seed, and the same metrics, in a shard as in the whole batch.
//!
//! # Shard directory
//!
//! `mc --shard K/N` writes its usual records of the shard's runs (`runs.csv`, `timing.csv`,
//! summaries, plots, the logs of the shard's own worst runs) and `shard.json`; `sweep --shard
//! K/N` writes `sweep_runs.csv` (the per-run rows of every cell, in the journal's row layout,
//! [`crate::journal::columns`]) and `shard.json`. `shard.json` ([`Manifest`]) holds the full
//! configuration ([`RunConfig`]: command, scenarios with content hashes, plans, runs, base
//! seed, worst-run logs, the sweep grid), its hash, `K/N`, the code version of the program,
//! and whether every run of the shard was done.
//!
//! # Merge
//!
//! [`merge`] reads every directory before it writes anything, and refuses (naming the
//! directories) shards of different configurations or code versions (or of another version
//! than the merging program), shards of different `N` (their run indices overlap), a shard
//! given twice, missing shards (naming them), and incomplete shards (stopped, or a row missing,
//! duplicated or outside the shard). It then sorts the union of the rows and writes what the
//! unsharded command writes, with the same functions: `mc` records, plots and logs, or the
//! sweep's `sweep.csv` and figures. The global `k` worst runs of a plan are among the union
//! of each shard's `k` worst (the ranking is a total order), so the worst-run logs are copied
//! from the shard that ran them; a log is a function of its run, so the bytes are those of
//! the unsharded batch. `timing.csv` is the union of the shards' wall-clock solve times: like
//! every `timing.csv`, it is not reproducible.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use phantasis_model::Policy;
use serde::{Deserialize, Serialize};

use crate::journal;
use crate::mc::{self, Batch, McError, McSettings, RunRow, ScenarioInfo};
use crate::records::{
    fmt_f64, parse_runs_record, parse_timing_fields, write_atomic, RUNS_COLUMNS, TIMING_COLUMNS,
};
use crate::seeds::fnv1a64;
use crate::sweep::{self, Grid, Sweep, SweepSettings};

/// The manifest's file name in a shard directory.
pub const MANIFEST_FILE: &str = "shard.json";

/// The per-run rows of a sweep shard.
pub const SWEEP_RUNS_FILE: &str = "sweep_runs.csv";

/// Identifies the layout of `shard.json`.
pub const MANIFEST_FORMAT: &str = "phantasis-shard/1";

/// Shard `k` of `n` (1-based): the run indices `r` with `r mod n = k − 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Shard {
    /// Which shard, from 1.
    pub k: u64,
    /// How many shards.
    pub n: u64,
}

impl Default for Shard {
    fn default() -> Self {
        Shard::WHOLE
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

impl Shard {
    /// The whole batch: shard 1 of 1.
    pub const WHOLE: Shard = Shard { k: 1, n: 1 };

    /// Parses `K/N` with `1 ≤ K ≤ N`; the error says what is wrong (without a flag name).
    pub fn parse(text: &str) -> Result<Shard, String> {
        let form = || format!("`{text}` is not K/N (e.g. 2/8: the second of 8 shards)");
        let (k, n) = text.trim().split_once('/').ok_or_else(form)?;
        let k: u64 = k.trim().parse().map_err(|_| form())?;
        let n: u64 = n.trim().parse().map_err(|_| form())?;
        if n == 0 {
            return Err(format!("`{text}`: N must be at least 1"));
        }
        if k == 0 || k > n {
            return Err(format!("`{text}`: K must be between 1 and N = {n}"));
        }
        Ok(Shard { k, n })
    }

    /// Whether run index `run` belongs to the shard.
    pub fn contains(&self, run: u64) -> bool {
        run % self.n == self.k - 1
    }

    /// How many of the run indices `0..runs` belong to the shard.
    pub fn count(&self, runs: u64) -> u64 {
        let first = self.k - 1;
        if runs <= first {
            0
        } else {
            (runs - first).div_ceil(self.n)
        }
    }
}

/// The grid of a sweep and the scenario's birth prior, as recorded: every number as its
/// shortest round-trip text, so it reads back to the same bits.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SweepConfig {
    /// True-positive rates.
    pub tp: Vec<String>,
    /// False-positive rates.
    pub fp: Vec<String>,
    /// Birth priors, if given.
    pub prior: Option<Vec<String>>,
    /// Assumed true-positive rates, if given.
    pub assumed_tp: Option<Vec<String>>,
    /// Assumed false-positive rates, if given.
    pub assumed_fp: Option<Vec<String>>,
    /// The scenario's own birth prior.
    pub scenario_prior: String,
}

fn texts(v: &[f64]) -> Vec<String> {
    v.iter().map(|x| fmt_f64(*x)).collect()
}

fn numbers(v: &[String]) -> Result<Vec<f64>, String> {
    v.iter()
        .map(|t| {
            t.parse::<f64>()
                .map_err(|_| format!("`{t}` is not a number"))
        })
        .collect()
}

impl SweepConfig {
    /// The record of `grid` with the scenario's birth prior.
    pub fn of(grid: &Grid, scenario_prior: f64) -> SweepConfig {
        SweepConfig {
            tp: texts(&grid.tp),
            fp: texts(&grid.fp),
            prior: grid.prior.as_deref().map(texts),
            assumed_tp: grid.assumed_tp.as_deref().map(texts),
            assumed_fp: grid.assumed_fp.as_deref().map(texts),
            scenario_prior: fmt_f64(scenario_prior),
        }
    }

    /// The grid recorded.
    pub fn grid(&self) -> Result<Grid, String> {
        let optional = |v: &Option<Vec<String>>| v.as_deref().map(numbers).transpose();
        Ok(Grid {
            tp: numbers(&self.tp)?,
            fp: numbers(&self.fp)?,
            prior: optional(&self.prior)?,
            assumed_tp: optional(&self.assumed_tp)?,
            assumed_fp: optional(&self.assumed_fp)?,
        })
    }
}

/// Everything the results of a batch depend on but the code: what a shard, a journal and the
/// merge check.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunConfig {
    /// `mc` or `sweep`.
    pub command: String,
    /// The scenarios, sorted by name, with their files and content hashes.
    pub scenarios: Vec<ScenarioInfo>,
    /// Plans, sorted.
    pub plans: Vec<Policy>,
    /// Runs per scenario (per cell for a sweep).
    pub runs: u64,
    /// Base seed.
    pub base_seed: u64,
    /// Worst runs logged per plan and scenario (0 for a sweep).
    pub log_worst: usize,
    /// The grid, for a sweep.
    pub sweep: Option<SweepConfig>,
}

impl RunConfig {
    /// The configuration of an `mc` batch.
    pub fn mc(scenarios: Vec<ScenarioInfo>, settings: &McSettings) -> RunConfig {
        let mut plans = settings.plans.clone();
        plans.sort_unstable();
        RunConfig {
            command: "mc".to_string(),
            scenarios,
            plans,
            runs: settings.runs,
            base_seed: settings.base_seed,
            log_worst: settings.log_worst,
            sweep: None,
        }
    }

    /// The configuration of a sweep of one scenario.
    pub fn sweep(
        scenario: ScenarioInfo,
        scenario_prior: f64,
        settings: &SweepSettings,
    ) -> RunConfig {
        let mut plans = settings.plans.clone();
        plans.sort_unstable();
        RunConfig {
            command: "sweep".to_string(),
            scenarios: vec![scenario],
            plans,
            runs: settings.runs,
            base_seed: settings.base_seed,
            log_worst: 0,
            sweep: Some(SweepConfig::of(&settings.grid, scenario_prior)),
        }
    }

    /// FNV-1a of the configuration's JSON text, 16 hex digits.
    pub fn hash(&self) -> String {
        let text = serde_json::to_string(self).unwrap_or_default();
        format!("{:016x}", fnv1a64(text.as_bytes()))
    }

    /// The first field in which `other` differs, as `field (this; other)`.
    fn difference(&self, other: &RunConfig) -> Option<String> {
        let show = |v: &dyn erased::Show| v.show();
        let fields: [(&str, &dyn erased::Show, &dyn erased::Show); 7] = [
            ("command", &self.command, &other.command),
            ("scenarios", &self.scenarios, &other.scenarios),
            ("plans", &self.plans, &other.plans),
            ("runs", &self.runs, &other.runs),
            ("seed", &self.base_seed, &other.base_seed),
            ("log-worst", &self.log_worst, &other.log_worst),
            ("sweep grid", &self.sweep, &other.sweep),
        ];
        fields
            .iter()
            .find(|(_, a, b)| show(*a) != show(*b))
            .map(|(name, a, b)| format!("{name} ({}; {})", show(*a), show(*b)))
    }

    /// The journal scope of the configuration.
    fn cells(&self) -> Result<usize, String> {
        match &self.sweep {
            Some(s) => Ok(s.grid()?.cells().len()),
            None => Ok(1),
        }
    }
}

mod erased {
    /// A field shown as compact JSON, to compare and to name in a message.
    pub trait Show {
        fn show(&self) -> String;
    }
    impl<T: serde::Serialize> Show for T {
        fn show(&self) -> String {
            serde_json::to_string(self).unwrap_or_default()
        }
    }
}

/// `shard.json`: what a shard directory holds and how it was made.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`MANIFEST_FORMAT`].
    pub format: String,
    /// The code version of the program that ran the shard.
    pub version: String,
    /// Which shard.
    pub shard: Shard,
    /// Whether every run of the shard was done.
    pub complete: bool,
    /// [`RunConfig::hash`] of `config`.
    pub config_hash: String,
    /// The configuration.
    pub config: RunConfig,
}

impl Manifest {
    /// The manifest of shard `shard` of `config`, run by `version`.
    pub fn new(config: RunConfig, shard: Shard, version: &str, complete: bool) -> Manifest {
        Manifest {
            format: MANIFEST_FORMAT.to_string(),
            version: version.to_string(),
            shard,
            complete,
            config_hash: config.hash(),
            config,
        }
    }

    /// Writes `dir/shard.json` (temporary name, then rename).
    pub fn write(&self, dir: &Path) -> Result<PathBuf, McError> {
        let path = dir.join(MANIFEST_FILE);
        let mut text = serde_json::to_string_pretty(self)
            .map_err(|e| McError::io(&path, std::io::Error::other(e)))?;
        text.push('\n');
        write_atomic(&path, text.as_bytes())?;
        Ok(path)
    }

    /// Reads `dir/shard.json`.
    pub fn read(dir: &Path) -> Result<Manifest, MergeError> {
        let path = dir.join(MANIFEST_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            refused(format!(
                "{}: no readable {MANIFEST_FILE} ({e}): not a shard directory, or its run \
                 did not finish",
                dir.display()
            ))
        })?;
        let manifest: Manifest =
            serde_json::from_str(&text).map_err(|e| refused(format!("{}: {e}", path.display())))?;
        if manifest.format != MANIFEST_FORMAT {
            return Err(refused(format!(
                "{}: format `{}`, expected {MANIFEST_FORMAT}",
                path.display(),
                manifest.format
            )));
        }
        Ok(manifest)
    }
}

/// Removes a `shard.json` left in `dir` by an earlier sharded run (an unsharded run's
/// directory is not a shard).
pub fn remove_manifest(dir: &Path) -> Result<(), McError> {
    let path = dir.join(MANIFEST_FILE);
    match std::fs::remove_file(&path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(McError::io(&path, e)),
    }
}

/// Why shards cannot be merged, or the merged results not written.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// The shards do not make one whole; the message names the directories.
    #[error("{0}")]
    Refused(String),
    /// Writing the results failed.
    #[error(transparent)]
    Mc(#[from] McError),
}

fn refused(message: String) -> MergeError {
    MergeError::Refused(message)
}

/// What a merge produced.
#[derive(Debug, Clone)]
pub enum Merged {
    /// The `mc` batch of all shards.
    Mc(Batch),
    /// The sweep of all shards.
    Sweep(Sweep),
}

/// The rows of one shard directory.
fn read_rows(dir: &Path, manifest: &Manifest) -> Result<Vec<(usize, RunRow)>, MergeError> {
    let bad = |file: &str, line: usize, m: String| {
        refused(format!("{}: line {line}: {m}", dir.join(file).display()))
    };
    let reader = |file: &str| {
        let path = dir.join(file);
        csv::ReaderBuilder::new()
            .flexible(true)
            .from_path(&path)
            .map_err(|e| refused(format!("{}: {e}", path.display())))
    };
    let check_header = |file: &str, r: &mut csv::Reader<std::fs::File>, expected: &[&str]| {
        let header: Vec<String> = r
            .headers()
            .map_err(|e| bad(file, 1, e.to_string()))?
            .iter()
            .map(str::to_string)
            .collect();
        if header != expected {
            return Err(bad(file, 1, "not the expected column names".to_string()));
        }
        Ok(())
    };
    let mut rows = Vec::new();
    if manifest.config.sweep.is_some() {
        let mut r = reader(SWEEP_RUNS_FILE)?;
        check_header(SWEEP_RUNS_FILE, &mut r, &journal::columns())?;
        for (i, record) in r.records().enumerate() {
            let record = record.map_err(|e| bad(SWEEP_RUNS_FILE, i + 2, e.to_string()))?;
            rows.push(journal::parse_record(&record).map_err(|m| bad(SWEEP_RUNS_FILE, i + 2, m))?);
        }
    } else {
        let mut runs = reader("runs.csv")?;
        check_header("runs.csv", &mut runs, &RUNS_COLUMNS)?;
        let mut timing = reader("timing.csv")?;
        check_header("timing.csv", &mut timing, &TIMING_COLUMNS)?;
        let mut times = timing.records();
        for (i, record) in runs.records().enumerate() {
            let line = i + 2;
            let record = record.map_err(|e| bad("runs.csv", line, e.to_string()))?;
            let fields: Vec<&str> = record.iter().collect();
            let time = times
                .next()
                .ok_or_else(|| bad("timing.csv", line, "missing row".to_string()))?
                .map_err(|e| bad("timing.csv", line, e.to_string()))?;
            let t: Vec<&str> = time.iter().collect();
            if t.len() != TIMING_COLUMNS.len() || t[..4] != fields.get(..4).unwrap_or(&[])[..] {
                return Err(bad(
                    "timing.csv",
                    line,
                    "does not match runs.csv".to_string(),
                ));
            }
            let solve = parse_timing_fields(t[4], t[5]).map_err(|m| bad("timing.csv", line, m))?;
            let row = parse_runs_record(&fields, solve).map_err(|m| bad("runs.csv", line, m))?;
            rows.push((0, row));
        }
    }
    Ok(rows)
}

/// Checks that `shards` (directory, manifest) are every shard of one configuration, made by
/// `version`.
fn check_set(shards: &[(PathBuf, Manifest)], version: &str) -> Result<(), MergeError> {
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

/// Merges the shard directories `dirs` into `out` (see the module docs); `version` is the
/// code version of the merging program. Nothing is written unless every check passes.
/// Returns the merged result and the files written.
pub fn merge(
    dirs: &[PathBuf],
    out: &Path,
    version: &str,
) -> Result<(Merged, Vec<PathBuf>), MergeError> {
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
    let cells = config
        .cells()
        .map_err(|m| refused(format!("{}: sweep grid: {m}", shards[0].0.display())))?;
    let names: Vec<String> = config.scenarios.iter().map(|s| s.name.clone()).collect();
    let scope = journal::Scope {
        scenarios: &names,
        plans: &config.plans,
        runs: config.runs,
        base_seed: config.base_seed,
        cells,
    };
    let mut all: Vec<(usize, RunRow)> = Vec::new();
    for (dir, m) in &shards {
        let rows = read_rows(dir, m)?;
        let expected =
            m.shard.count(config.runs) * (names.len() * config.plans.len() * cells) as u64;
        let mut seen = BTreeSet::new();
        for (cell, row) in &rows {
            journal::check_row(*cell, row, &scope, m.shard)
                .map_err(|e| refused(format!("{}: {e}", dir.display())))?;
            if !seen.insert((*cell, row.scenario.clone(), row.plan, row.run_index)) {
                return Err(refused(format!(
                    "{}: run {} of {} plan {} is recorded twice",
                    dir.display(),
                    row.run_index,
                    row.scenario,
                    row.plan
                )));
            }
        }
        if seen.len() as u64 != expected {
            return Err(refused(format!(
                "{}: shard {} is incomplete: {} of its {expected} runs recorded",
                dir.display(),
                m.shard,
                seen.len()
            )));
        }
        all.extend(rows);
    }
    let settings = McSettings {
        runs: config.runs,
        plans: config.plans.clone(),
        threads: 1,
        base_seed: config.base_seed,
        log_worst: config.log_worst,
    };
    let batch_of = |rows: Vec<RunRow>, planned: u64| {
        let mut rows = rows;
        mc::sort_rows(&mut rows, &config.scenarios);
        Batch {
            settings: settings.clone(),
            scenarios: config.scenarios.clone(),
            rows,
            planned,
            interrupted: false,
        }
    };
    match &config.sweep {
        None => {
            let planned = (names.len() * config.plans.len()) as u64 * config.runs;
            let batch = batch_of(all.into_iter().map(|(_, r)| r).collect(), planned);
            // The logs to copy, each from the shard that ran it; all found before writing.
            let mut logs = Vec::new();
            for info in &batch.scenarios {
                for &plan in &batch.settings.plans {
                    for row in mc::worst_runs(&batch, &info.name, plan, config.log_worst) {
                        let name = mc::log_name(&info.name, plan, row.seed);
                        let k = row.run_index % shards[0].1.shard.n + 1;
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
                }
            }
            let mut written = mc::write_tables(&batch, out)?;
            remove_manifest(out)?;
            for (source, name) in logs {
                let target = out.join("logs").join(&name);
                let bytes = std::fs::read(&source).map_err(|e| McError::io(&source, e))?;
                write_atomic(&target, &bytes)?;
                written.push(target);
            }
            Ok((Merged::Mc(batch), written))
        }
        Some(sweep_config) => {
            let grid = sweep_config
                .grid()
                .map_err(|m| refused(format!("sweep grid: {m}")))?;
            let prior: f64 = sweep_config.scenario_prior.parse().map_err(|_| {
                refused(format!(
                    "scenario_prior `{}` is not a number",
                    sweep_config.scenario_prior
                ))
            })?;
            let settings = SweepSettings {
                grid,
                runs: config.runs,
                plans: config.plans.clone(),
                threads: 1,
                base_seed: config.base_seed,
            };
            let planned = config.plans.len() as u64 * config.runs;
            let mut per_cell: Vec<Vec<RunRow>> = vec![Vec::new(); cells];
            for (cell, row) in all {
                per_cell[cell].push(row);
            }
            let batches: Vec<Batch> = per_cell
                .into_iter()
                .map(|rows| batch_of(rows, planned))
                .collect();
            let merged = sweep::assemble(&names[0], prior, &settings, &batches, false);
            let written = sweep::write_sweep(&merged, out)?;
            remove_manifest(out)?;
            Ok((Merged::Sweep(merged), written))
        }
    }
}

/// Writes the per-run rows of a sweep shard (`sweep_runs.csv`, cell by cell in grid order).
pub fn write_sweep_runs(batches: &[Batch], dir: &Path) -> Result<PathBuf, McError> {
    std::fs::create_dir_all(dir).map_err(|e| McError::io(dir, e))?;
    let path = dir.join(SWEEP_RUNS_FILE);
    let rows = batches
        .iter()
        .enumerate()
        .flat_map(|(cell, b)| b.rows.iter().map(move |r| journal::record(cell, r)));
    let bytes = crate::records::csv_bytes(&path, &journal::columns(), rows)?;
    write_atomic(&path, &bytes)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_run_indices_evenly() {
        for n in 1..=7u64 {
            for runs in [0u64, 1, 5, 13, 40] {
                let mut owners = vec![0u32; runs as usize];
                for k in 1..=n {
                    let shard = Shard { k, n };
                    let members: Vec<u64> = (0..runs).filter(|&r| shard.contains(r)).collect();
                    assert_eq!(members.len() as u64, shard.count(runs), "{shard} of {runs}");
                    for r in members {
                        owners[r as usize] += 1;
                    }
                    // Balanced: floor or ceil of runs / n.
                    let c = shard.count(runs);
                    assert!(c == runs / n || c == runs.div_ceil(n), "{shard}: {c}");
                }
                assert!(owners.iter().all(|&o| o == 1), "n {n}, runs {runs}");
            }
        }
    }

    #[test]
    fn shard_text_is_checked() {
        assert_eq!(Shard::parse("2/8"), Ok(Shard { k: 2, n: 8 }));
        assert_eq!(Shard::parse(" 1 / 1 "), Ok(Shard::WHOLE));
        for bad in [
            "0/4", "5/4", "1/0", "x", "1/", "/4", "-1/4", "1/4/2", "1.5/4",
        ] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        assert!(Shard::parse("5/4")
            .unwrap_err()
            .contains("between 1 and N = 4"));
        assert_eq!(Shard { k: 3, n: 4 }.to_string(), "3/4");
    }

    #[test]
    fn a_recorded_grid_reads_back_bit_for_bit() {
        let grid = Grid {
            tp: vec![0.1, 1.0 / 3.0, 0.7],
            fp: vec![2.5e-13],
            prior: Some(vec![0.3]),
            assumed_tp: None,
            assumed_fp: Some(vec![0.05]),
        };
        let config = SweepConfig::of(&grid, 0.2);
        let text = serde_json::to_string(&config).expect("json");
        let back: SweepConfig = serde_json::from_str(&text).expect("parses");
        let again = back.grid().expect("numbers");
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&again.tp), bits(&grid.tp));
        assert_eq!(bits(&again.fp), bits(&grid.fp));
        assert_eq!(again, grid);
    }
}
