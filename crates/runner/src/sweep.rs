//! Detector-rate sweeps: the Monte Carlo of [`crate::mc`] over a grid of detector rates,
//! birth priors and assumed rates.
//!
//! The grid is the cartesian product of its axes: true rates `tp × fp`, optionally the
//! tracker's birth prior, and optionally the rates the tracker (and through it the planner's
//! weights) assumes. A cell overrides the drawn instance of every run after its `[random]`
//! draws:
//!
//! ```text
//! sensor.rates          = (tp, fp)                      (tn = 1 - fp, fn = 1 - tp)
//! tracker.birth_prior   = prior                         (the scenario's when no --prior)
//! tracker.assumed_rates = (assumed_tp, assumed_fp)      (each the true one when not given)
//! ```
//!
//! The world of run `i` is drawn from [`run_seed`](crate::seeds::run_seed)`(base, scenario,
//! i)` exactly as `mc` draws it, and the detector's per-cycle draws come from the same seed,
//! so every cell and every plan sees the same worlds and the same random numbers: the cells
//! are paired, and a difference between two cells is the effect of the rates alone.
//!
//! A grid is valid when every rate is a finite probability in `[0, 1]`, every prior is in
//! `(0, 1)` (the tracker's own bounds), no axis is empty or repeats a value, and the assumed
//! pair of every cell is informative: `tp = fp = 0` makes a detection impossible under both
//! hypotheses of the existence filter, `tp = fp = 1` a miss, and the filter could never update.
//!
//! Shards and restarts: [`run_sweep_selected`] runs the run indices of one shard in every cell
//! and skips the runs a journal recorded, keyed by the cell's index in grid order; a shard
//! directory holds those per-run rows (`sweep_runs.csv`, see [`crate::shard`]) instead of the
//! aggregates, and the merge of all shards assembles ([`assemble`]) the sweep the unsharded
//! command gives.
//!
//! # `sweep.csv`
//!
//! One row per cell × plan, cells in grid order (tp, then fp, prior, assumed tp, assumed fp,
//! each ascending), plans in order. Columns `scenario`, `plan`, `tp`, `fp`, `prior`,
//! `assumed_tp`, `assumed_fp` (the effective values of the cell), `runs` (asked for), `failed`,
//! then for each of the run sets `all`, `phantom` (suspect is a ghost) and `real` (suspect is
//! real): `<set>_n` (finished runs); `<set>_collision`, `<set>_harsh_brake`,
//! `<set>_comfort_ok` each as `_count`, the rate, `_lo` and `_hi` (Wilson 95 %); and
//! `<set>_max_decel` (m/s²) and `<set>_time_lost` (s) each as the mean, `_lo` and `_hi`
//! (Student t 95 %). Numbers are [`fmt_f64`] (shortest round-trip); an estimate that does not
//! exist is empty.
//!
//! # Figures
//!
//! `collision.svg` and `harsh_brake.svg`: heat maps of the rate over tp (x) × fp (y), one
//! panel per plan (columns) and per run set phantom / real and slice of the other axes (rows),
//! one colour scale per figure. `advantage.svg` (when A, B and C all run): per cell, whether
//! C's collision rate is no higher than B's, below A's, and C's harsh-brake rate on phantom
//! runs below B's (point estimates; a green cell has all three).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use phantasis_model::{DetectorRates, Policy};
use phantasis_planner::Workspace;
use phantasis_scenario::{Instance, Scenario};
use plotters::prelude::*;

use crate::error::RunError;
use crate::mc::{self, Batch, Control, McError, McSettings, RunJob, RunRow};
use crate::metrics::{self, Metrics};
use crate::records::fmt_f64;
use crate::shard::Shard;
use crate::stats::{Mean, Rate};
use crate::{draw_instance, episode, Driver};

/// The axes of a sweep. `None` axes take the cell's true rate (assumed rates) or the
/// scenario's value (prior).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Grid {
    /// True-positive rates of the detector.
    pub tp: Vec<f64>,
    /// False-positive rates of the detector.
    pub fp: Vec<f64>,
    /// Birth priors of the tracker.
    pub prior: Option<Vec<f64>>,
    /// True-positive rates the tracker and planner assume.
    pub assumed_tp: Option<Vec<f64>>,
    /// False-positive rates the tracker and planner assume.
    pub assumed_fp: Option<Vec<f64>>,
}

/// One point of the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// True-positive rate of the detector.
    pub tp: f64,
    /// False-positive rate of the detector.
    pub fp: f64,
    /// Birth prior (`None`: the scenario's).
    pub prior: Option<f64>,
    /// Assumed true-positive rate (`None`: `tp`).
    pub assumed_tp: Option<f64>,
    /// Assumed false-positive rate (`None`: `fp`).
    pub assumed_fp: Option<f64>,
}

impl Cell {
    /// The detector's true rates.
    pub fn rates(&self) -> DetectorRates {
        DetectorRates::new(self.tp, self.fp)
    }

    /// The rates the tracker and planner assume.
    pub fn assumed(&self) -> DetectorRates {
        DetectorRates::new(
            self.assumed_tp.unwrap_or(self.tp),
            self.assumed_fp.unwrap_or(self.fp),
        )
    }

    /// Applies the cell to a drawn instance (see the module docs).
    pub fn apply(&self, instance: &mut Instance) {
        instance.sensor.rates = self.rates();
        if let Some(prior) = self.prior {
            instance.tracker.birth_prior = prior;
        }
        instance.tracker.assumed_rates =
            (self.assumed_tp.is_some() || self.assumed_fp.is_some()).then(|| self.assumed());
    }

    /// The other axes than tp × fp, which select a figure's row.
    fn slice(&self) -> (Option<f64>, Option<f64>, Option<f64>) {
        (self.prior, self.assumed_tp, self.assumed_fp)
    }
}

/// What can stop a sweep.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// An axis of the grid or a setting is invalid; `flag` names it as the command line does.
    #[error("{flag}: {message}")]
    Grid {
        /// The axis or setting (`--tp`, `--fp`, `--prior`, `--assumed-tp`, `--assumed-fp`,
        /// `--runs`, `--plans`, `--threads`).
        flag: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The Monte Carlo of a cell or the writing of a result failed.
    #[error(transparent)]
    Mc(#[from] McError),
}

fn grid_error(flag: &'static str, message: String) -> SweepError {
    SweepError::Grid { flag, message }
}

/// Parses a comma-separated list of numbers for `flag` (empty items are errors).
pub fn parse_list(flag: &'static str, text: &str) -> Result<Vec<f64>, SweepError> {
    if text.trim().is_empty() {
        return Err(grid_error(
            flag,
            "empty list (expected numbers, e.g. 0.7,0.9)".into(),
        ));
    }
    text.split(',')
        .map(|item| {
            let item = item.trim();
            if item.is_empty() {
                return Err(grid_error(flag, format!("`{text}` has an empty item")));
            }
            item.parse::<f64>()
                .map_err(|_| grid_error(flag, format!("`{item}` is not a number")))
        })
        .collect()
}

/// An axis as checked: flag, values, the test each value must pass, the reason it fails.
type Axis<'a> = (
    &'static str,
    Option<&'a Vec<f64>>,
    &'a dyn Fn(f64) -> bool,
    &'a str,
);

impl Grid {
    /// Checks every axis; returns every problem, each naming its flag.
    pub fn validate(&self) -> Vec<SweepError> {
        let mut problems = Vec::new();
        let probability = |x: f64| x.is_finite() && (0.0..=1.0).contains(&x);
        let prior_ok = |x: f64| x.is_finite() && x > 0.0 && x < 1.0;
        let axes: [Axis<'_>; 5] = [
            ("--tp", Some(&self.tp), &probability, "is outside [0, 1]"),
            ("--fp", Some(&self.fp), &probability, "is outside [0, 1]"),
            (
                "--prior",
                self.prior.as_ref(),
                &prior_ok,
                "is outside (0, 1)",
            ),
            (
                "--assumed-tp",
                self.assumed_tp.as_ref(),
                &probability,
                "is outside [0, 1]",
            ),
            (
                "--assumed-fp",
                self.assumed_fp.as_ref(),
                &probability,
                "is outside [0, 1]",
            ),
        ];
        for (flag, values, ok, reason) in axes {
            let Some(values) = values else { continue };
            if values.is_empty() {
                problems.push(grid_error(flag, "empty list".into()));
            }
            for &v in values {
                if !ok(v) {
                    problems.push(grid_error(flag, format!("{} {reason}", fmt_f64(v))));
                }
            }
            let mut sorted = values.clone();
            sorted.sort_by(f64::total_cmp);
            if sorted.windows(2).any(|w| w[0] == w[1]) {
                problems.push(grid_error(flag, "a value is given twice".into()));
            }
        }
        if problems.is_empty() {
            for cell in self.cells() {
                let a = cell.assumed();
                if a.tp == a.fp && (a.tp == 0.0 || a.tp == 1.0) {
                    let flag = if self.assumed_fp.is_some() {
                        "--assumed-fp"
                    } else {
                        "--fp"
                    };
                    let what = if a.tp == 0.0 { "a detection" } else { "a miss" };
                    problems.push(grid_error(
                        flag,
                        format!(
                            "fp = {} with tp = {}: {what} is impossible under both hypotheses, \
                             so the existence filter cannot update",
                            fmt_f64(a.fp),
                            fmt_f64(a.tp)
                        ),
                    ));
                    break;
                }
            }
        }
        problems
    }

    /// The cells in grid order: tp, then fp, prior, assumed tp, assumed fp, each ascending.
    pub fn cells(&self) -> Vec<Cell> {
        let sorted = |v: &[f64]| {
            let mut v = v.to_vec();
            v.sort_by(f64::total_cmp);
            v
        };
        let optional = |v: &Option<Vec<f64>>| match v {
            Some(v) => sorted(v).into_iter().map(Some).collect(),
            None => vec![None],
        };
        let mut cells = Vec::new();
        for &tp in &sorted(&self.tp) {
            for &fp in &sorted(&self.fp) {
                for &prior in &optional(&self.prior) {
                    for &assumed_tp in &optional(&self.assumed_tp) {
                        for &assumed_fp in &optional(&self.assumed_fp) {
                            cells.push(Cell {
                                tp,
                                fp,
                                prior,
                                assumed_tp,
                                assumed_fp,
                            });
                        }
                    }
                }
            }
        }
        cells
    }
}

/// What a sweep runs.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSettings {
    /// The grid.
    pub grid: Grid,
    /// Runs per cell (the same run seeds in every cell).
    pub runs: u64,
    /// Plans compared (A, B, C).
    pub plans: Vec<Policy>,
    /// Worker threads.
    pub threads: usize,
    /// Base seed of the run seeds.
    pub base_seed: u64,
}

impl SweepSettings {
    /// The Monte Carlo settings of one cell (no worst-run logs).
    pub fn mc(&self) -> McSettings {
        McSettings {
            runs: self.runs,
            plans: self.plans.clone(),
            threads: self.threads,
            base_seed: self.base_seed,
            log_worst: 0,
        }
    }

    /// Checks the grid and the Monte Carlo settings; every problem names its flag.
    pub fn validate(&self) -> Vec<SweepError> {
        let mut problems = self.grid.validate();
        if let Err(McError::Setting { field, message }) = self.mc().validate() {
            let flag = match field {
                "runs" => "--runs",
                "threads" => "--threads",
                _ => "--plans",
            };
            problems.push(grid_error(flag, message));
        }
        problems
    }
}

/// The estimates of one run set (all runs, phantom-suspect runs or real-suspect runs).
#[derive(Debug, Clone, PartialEq)]
pub struct SetSummary {
    /// Finished runs.
    pub n: u64,
    /// Collision rate (Wilson 95 %).
    pub collision: Rate,
    /// Harsh-brake rate (Wilson 95 %).
    pub harsh_brake: Rate,
    /// Comfort rate (Wilson 95 %).
    pub comfort_ok: Rate,
    /// Mean maximum deceleration, m/s² (Student t 95 %).
    pub max_decel: Mean,
    /// Mean time lost, s (Student t 95 %).
    pub time_lost: Mean,
}

impl SetSummary {
    fn of(runs: &[&Metrics]) -> SetSummary {
        let mean = |get: fn(&Metrics) -> f64| {
            let values: Vec<f64> = runs
                .iter()
                .map(|m| get(m))
                .filter(|v| v.is_finite())
                .collect();
            Mean::of(&values)
        };
        SetSummary {
            n: runs.len() as u64,
            collision: Rate::of(runs.iter().map(|m| m.collision)),
            harsh_brake: Rate::of(runs.iter().map(|m| m.harsh_brake)),
            comfort_ok: Rate::of(runs.iter().map(|m| m.comfort_ok)),
            max_decel: mean(|m| m.max_decel),
            time_lost: mean(|m| m.time_lost),
        }
    }
}

/// One row of `sweep.csv`: one cell × plan.
#[derive(Debug, Clone, PartialEq)]
pub struct CellRow {
    /// The cell.
    pub cell: Cell,
    /// The plan.
    pub plan: Policy,
    /// Runs that failed (left out of every estimate).
    pub failed: u64,
    /// All finished runs.
    pub all: SetSummary,
    /// Finished runs with a phantom suspect.
    pub phantom: SetSummary,
    /// Finished runs with a real suspect.
    pub real: SetSummary,
}

/// A finished (or interrupted) sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The scenario's name.
    pub scenario: String,
    /// The settings it ran with.
    pub settings: SweepSettings,
    /// The birth prior of the scenario file (the prior of cells without one).
    pub scenario_prior: f64,
    /// Rows in grid order, plans in order within a cell.
    pub rows: Vec<CellRow>,
    /// Failed runs: (cell, plan, run index, seed, message), in row order.
    pub failures: Vec<(Cell, Policy, u64, u64, String)>,
    /// Whether it was stopped before every cell was done.
    pub interrupted: bool,
}

/// The per-run function of a cell: the run's instance as `mc` draws it, with the cell
/// applied, driven by the job's plan.
pub fn simulate_cell(
    cell: &Cell,
    job: &RunJob<'_>,
    workspace: &mut Workspace,
) -> Result<Metrics, RunError> {
    let mut instance = draw_instance(job.scenario, job.seed);
    cell.apply(&mut instance);
    let record = episode(&instance, Driver::Planner(job.plan), job.seed, workspace)?;
    Ok(metrics::compute(&record))
}

fn cell_rows(cell: Cell, batch: &Batch) -> Vec<CellRow> {
    batch
        .settings
        .plans
        .iter()
        .map(|&plan| {
            let rows: Vec<_> = batch.rows.iter().filter(|r| r.plan == plan).collect();
            let runs = |truth: Option<bool>| -> Vec<&Metrics> {
                rows.iter()
                    .filter_map(|r| r.metrics())
                    .filter(|m| truth.is_none_or(|t| m.suspect_real == t))
                    .collect()
            };
            CellRow {
                cell,
                plan,
                failed: rows.iter().filter(|r| r.metrics().is_none()).count() as u64,
                all: SetSummary::of(&runs(None)),
                phantom: SetSummary::of(&runs(Some(false))),
                real: SetSummary::of(&runs(Some(true))),
            }
        })
        .collect()
}

/// Runs every cell of `settings.grid` on `scenario`: per cell the Monte Carlo of
/// [`mc::run_batch`] with [`simulate_cell`]. Stops taking cells when `control.stop` is set.
pub fn run_sweep(
    scenario: &Scenario,
    settings: &SweepSettings,
    control: Control<'_>,
) -> Result<Sweep, SweepError> {
    run_sweep_selected(scenario, settings, SweepSelection::default(), control).map(|(s, _)| s)
}

/// What receives each new row of a sweep, with its cell's index in grid order.
pub type CellSink<'a> = dyn Fn(usize, &RunRow) + Sync + 'a;

/// Which runs of a sweep this process does: [`mc::Selection`] per cell, with rows keyed by
/// the cell's index in grid order.
#[derive(Default)]
pub struct SweepSelection<'a> {
    /// The shard of run indices (the same in every cell).
    pub shard: Shard,
    /// Rows recorded earlier, as `(cell index, row)`: not run again.
    pub recorded: Vec<(usize, RunRow)>,
    /// Called with every new row and its cell index.
    pub sink: Option<&'a CellSink<'a>>,
}

/// [`run_sweep`] over the runs of `selection`; also returns each cell's batch (in grid
/// order, as far as the sweep went), the per-run rows a shard records.
pub fn run_sweep_selected(
    scenario: &Scenario,
    settings: &SweepSettings,
    selection: SweepSelection<'_>,
    control: Control<'_>,
) -> Result<(Sweep, Vec<Batch>), SweepError> {
    if let Some(first) = settings.validate().into_iter().next() {
        return Err(first);
    }
    let mut plans = settings.plans.clone();
    plans.sort_unstable();
    let settings = SweepSettings {
        plans,
        ..settings.clone()
    };
    let mut batches = Vec::new();
    let mut interrupted = false;
    let mut recorded = selection.recorded;
    for (index, cell) in settings.grid.cells().into_iter().enumerate() {
        if control.stop.load(std::sync::atomic::Ordering::Relaxed) {
            interrupted = true;
            break;
        }
        let (mine, rest): (Vec<_>, Vec<_>) = recorded.into_iter().partition(|(c, _)| *c == index);
        recorded = rest;
        let sink = |row: &RunRow| {
            if let Some(sink) = selection.sink {
                sink(index, row);
            }
        };
        let cell_selection = mc::Selection {
            shard: selection.shard,
            recorded: mine.into_iter().map(|(_, row)| row).collect(),
            sink: Some(&sink),
        };
        let batch = mc::run_selected(
            std::slice::from_ref(scenario),
            &settings.mc(),
            cell_selection,
            control,
            |job: &RunJob<'_>, ws: &mut Workspace| simulate_cell(&cell, job, ws),
        )?;
        interrupted |= batch.interrupted;
        let stop = batch.interrupted;
        batches.push(batch);
        if stop {
            break;
        }
    }
    let sweep = assemble(
        scenario.name(),
        scenario.nominal().tracker.birth_prior,
        &settings,
        &batches,
        interrupted,
    );
    Ok((sweep, batches))
}

/// The sweep of the per-cell batches (grid order, `settings.plans` sorted): its rows and
/// failures. [`run_sweep`] and the merge of sweep shards ([`crate::shard::merge`]) both
/// build their sweep here.
pub fn assemble(
    scenario: &str,
    scenario_prior: f64,
    settings: &SweepSettings,
    batches: &[Batch],
    interrupted: bool,
) -> Sweep {
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    for (cell, batch) in settings.grid.cells().into_iter().zip(batches) {
        for row in batch.failed() {
            let message = match &row.outcome {
                mc::Outcome::Failed(m) => m.clone(),
                mc::Outcome::Ok(_) => String::new(),
            };
            failures.push((cell, row.plan, row.run_index, row.seed, message));
        }
        rows.extend(cell_rows(cell, batch));
    }
    Sweep {
        scenario: scenario.to_string(),
        scenario_prior,
        settings: settings.clone(),
        rows,
        failures,
        interrupted,
    }
}

/// Column names of `sweep.csv`, in order.
pub fn csv_columns() -> Vec<String> {
    let mut columns: Vec<String> = [
        "scenario",
        "plan",
        "tp",
        "fp",
        "prior",
        "assumed_tp",
        "assumed_fp",
        "runs",
        "failed",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for set in ["all", "phantom", "real"] {
        columns.push(format!("{set}_n"));
        for rate in ["collision", "harsh_brake", "comfort_ok"] {
            for suffix in ["_count", "", "_lo", "_hi"] {
                columns.push(format!("{set}_{rate}{suffix}"));
            }
        }
        for mean in ["max_decel", "time_lost"] {
            for suffix in ["", "_lo", "_hi"] {
                columns.push(format!("{set}_{mean}{suffix}"));
            }
        }
    }
    columns
}

fn opt(x: Option<f64>) -> String {
    x.map_or(String::new(), fmt_f64)
}

/// The fields of one `sweep.csv` row.
pub fn csv_record(sweep: &Sweep, row: &CellRow) -> Vec<String> {
    let c = &row.cell;
    let assumed = c.assumed();
    let mut record = vec![
        sweep.scenario.clone(),
        row.plan.to_string(),
        fmt_f64(c.tp),
        fmt_f64(c.fp),
        fmt_f64(c.prior.unwrap_or(sweep.scenario_prior)),
        fmt_f64(assumed.tp),
        fmt_f64(assumed.fp),
        sweep.settings.runs.to_string(),
        row.failed.to_string(),
    ];
    for set in [&row.all, &row.phantom, &row.real] {
        record.push(set.n.to_string());
        for rate in [&set.collision, &set.harsh_brake, &set.comfort_ok] {
            record.push(rate.count.to_string());
            record.push(opt(rate.rate));
            record.push(opt(rate.ci.map(|i| i.lo)));
            record.push(opt(rate.ci.map(|i| i.hi)));
        }
        for mean in [&set.max_decel, &set.time_lost] {
            record.push(opt(mean.mean));
            record.push(opt(mean.ci.map(|i| i.lo)));
            record.push(opt(mean.ci.map(|i| i.hi)));
        }
    }
    record
}

/// The text of `sweep.csv`.
pub fn csv_text(sweep: &Sweep) -> Result<String, McError> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    let io = |e: csv::Error| McError::io(Path::new("sweep.csv"), std::io::Error::other(e));
    writer.write_record(csv_columns()).map_err(io)?;
    for row in &sweep.rows {
        writer.write_record(csv_record(sweep, row)).map_err(io)?;
    }
    let bytes = writer
        .into_inner()
        .map_err(|e| McError::io(Path::new("sweep.csv"), std::io::Error::other(e.to_string())))?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

/// Whether C's advantage holds in one cell (point estimates over the cell's runs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Advantage {
    /// C's collision rate (all runs) is no higher than B's.
    pub collision_le_b: bool,
    /// C's collision rate (all runs) is below A's.
    pub collision_lt_a: bool,
    /// C's harsh-brake rate on phantom runs is below B's.
    pub phantom_harsh_lt_b: bool,
}

impl Advantage {
    /// All three hold.
    pub fn holds(&self) -> bool {
        self.collision_le_b && self.collision_lt_a && self.phantom_harsh_lt_b
    }
}

/// C's advantage in `cell`, when rows of A, B and C with finished runs exist.
pub fn advantage(sweep: &Sweep, cell: &Cell) -> Option<Advantage> {
    let row = |plan| {
        sweep
            .rows
            .iter()
            .find(|r| r.cell == *cell && r.plan == plan)
    };
    let (a, b, c) = (row(Policy::A)?, row(Policy::B)?, row(Policy::C)?);
    let rate = |r: &Rate| r.rate;
    Some(Advantage {
        collision_le_b: rate(&c.all.collision)? <= rate(&b.all.collision)?,
        collision_lt_a: rate(&c.all.collision)? < rate(&a.all.collision)?,
        phantom_harsh_lt_b: rate(&c.phantom.harsh_brake)? < rate(&b.phantom.harsh_brake)?,
    })
}

/// Writes `sweep.csv`, `collision.svg`, `harsh_brake.svg` and (with A, B and C)
/// `advantage.svg` into `out`; returns the files written.
pub fn write_sweep(sweep: &Sweep, out: &Path) -> Result<Vec<PathBuf>, McError> {
    std::fs::create_dir_all(out).map_err(|e| McError::io(out, e))?;
    let mut files = vec![(out.join("sweep.csv"), csv_text(sweep)?)];
    let heat = |name: &str, title: &str, get: fn(&SetSummary) -> &Rate| {
        let path = out.join(name);
        rate_heatmaps(sweep, title, get)
            .map(|svg| (path.clone(), svg))
            .map_err(|message| McError::Plot { path, message })
    };
    files.push(heat("collision.svg", "collision rate", |s| &s.collision)?);
    files.push(heat("harsh_brake.svg", "harsh-brake rate", |s| {
        &s.harsh_brake
    })?);
    let abc = [Policy::A, Policy::B, Policy::C]
        .iter()
        .all(|p| sweep.settings.plans.contains(p));
    if abc {
        let path = out.join("advantage.svg");
        let svg = advantage_map(sweep).map_err(|message| McError::Plot {
            path: path.clone(),
            message,
        })?;
        files.push((path, svg));
    }
    let mut written = Vec::new();
    for (path, text) in files {
        let tmp = path.with_extension("tmp");
        std::fs::write(&tmp, text).map_err(|e| McError::io(&tmp, e))?;
        std::fs::rename(&tmp, &path).map_err(|e| McError::io(&path, e))?;
        written.push(path);
    }
    Ok(written)
}

type Slice = (Option<f64>, Option<f64>, Option<f64>);

fn slices(sweep: &Sweep) -> Vec<Slice> {
    let mut out: Vec<Slice> = Vec::new();
    for row in &sweep.rows {
        let s = row.cell.slice();
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

fn slice_label(sweep: &Sweep, s: &Slice) -> String {
    let mut parts = vec![format!(
        "prior {}",
        fmt_f64(s.0.unwrap_or(sweep.scenario_prior))
    )];
    if let Some(tp) = s.1 {
        parts.push(format!("assumed tp {}", fmt_f64(tp)));
    }
    if let Some(fp) = s.2 {
        parts.push(format!("assumed fp {}", fmt_f64(fp)));
    }
    parts.join(", ")
}

fn axis_values(sweep: &Sweep) -> (Vec<f64>, Vec<f64>) {
    let mut tp: Vec<f64> = sweep.settings.grid.tp.clone();
    let mut fp: Vec<f64> = sweep.settings.grid.fp.clone();
    tp.sort_by(f64::total_cmp);
    fp.sort_by(f64::total_cmp);
    (tp, fp)
}

/// One heat-map panel: values (or none) on the tp × fp grid, with text labels.
struct HeatPanel {
    caption: String,
    /// `(tp index, fp index, colour weight in [0, 1], fill, label)`.
    cells: Vec<(usize, usize, RGBColor, String)>,
}

const PANEL: (u32, u32) = (430, 380);

fn draw_panels(
    title: &str,
    columns: usize,
    panels: &[HeatPanel],
    tp: &[f64],
    fp: &[f64],
) -> Result<String, String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let rows = panels.len().div_ceil(columns.max(1)).max(1);
    let mut svg = String::new();
    {
        let size = (
            (PANEL.0 * columns as u32).max(1000),
            PANEL.1 * rows as u32 + 50,
        );
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let body = root
            .titled(title, ("sans-serif", 20))
            .map_err(|e| err(&e))?;
        let areas = body.split_evenly((rows, columns));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            let (nx, ny) = (tp.len() as u32, fp.len() as u32);
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.caption, ("sans-serif", 15))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(50)
                .build_cartesian_2d(
                    (0..nx.saturating_sub(1)).into_segmented(),
                    (0..ny.saturating_sub(1)).into_segmented(),
                )
                .map_err(|e| err(&e))?;
            let label = |values: &[f64], v: &SegmentValue<u32>| match v {
                SegmentValue::CenterOf(i) => values
                    .get(*i as usize)
                    .map_or(String::new(), |x| fmt_f64(*x)),
                _ => String::new(),
            };
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("detector tp")
                .y_desc("detector fp")
                .x_label_formatter(&|v| label(tp, v))
                .y_label_formatter(&|v| label(fp, v))
                .draw()
                .map_err(|e| err(&e))?;
            for (ix, iy, fill, text) in &panel.cells {
                let (ix, iy) = (*ix as u32, *iy as u32);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [
                            (SegmentValue::Exact(ix), SegmentValue::Exact(iy)),
                            (SegmentValue::Exact(ix + 1), SegmentValue::Exact(iy + 1)),
                        ],
                        fill.filled(),
                    )))
                    .map_err(|e| err(&e))?;
                chart
                    .draw_series(std::iter::once(Text::new(
                        text.clone(),
                        (SegmentValue::CenterOf(ix), SegmentValue::CenterOf(iy)),
                        ("sans-serif", 12).into_font().color(&BLACK),
                    )))
                    .map_err(|e| err(&e))?;
            }
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// White at 0 to dark red at `top`.
fn heat_color(value: f64, top: f64) -> RGBColor {
    let w = if top > 0.0 {
        (value / top).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mix = |from: f64, to: f64| (from + (to - from) * w).round() as u8;
    RGBColor(mix(255.0, 180.0), mix(255.0, 20.0), mix(255.0, 30.0))
}

fn rate_heatmaps(
    sweep: &Sweep,
    what: &str,
    get: fn(&SetSummary) -> &Rate,
) -> Result<String, String> {
    let (tp, fp) = axis_values(sweep);
    let top = sweep
        .rows
        .iter()
        .flat_map(|r| [get(&r.phantom).rate, get(&r.real).rate])
        .flatten()
        .fold(0.0, f64::max);
    let mut panels = Vec::new();
    for slice in slices(sweep) {
        for (truth, pick) in [
            (
                "phantom runs",
                (|r: &CellRow| &r.phantom) as fn(&CellRow) -> &SetSummary,
            ),
            ("real runs", |r: &CellRow| &r.real),
        ] {
            for &plan in &sweep.settings.plans {
                let cells = sweep
                    .rows
                    .iter()
                    .filter(|r| r.plan == plan && r.cell.slice() == slice)
                    .filter_map(|r| {
                        let ix = tp.iter().position(|&x| x == r.cell.tp)?;
                        let iy = fp.iter().position(|&y| y == r.cell.fp)?;
                        let rate = get(pick(r));
                        Some(match rate.rate {
                            Some(v) => (
                                ix,
                                iy,
                                heat_color(v, top),
                                format!("{:.1} % ({}/{})", 100.0 * v, rate.count, rate.n),
                            ),
                            None => (ix, iy, RGBColor(220, 220, 220), "no runs".to_string()),
                        })
                    })
                    .collect();
                panels.push(HeatPanel {
                    caption: format!("plan {plan}, {truth}, {}", slice_label(sweep, &slice)),
                    cells,
                });
            }
        }
    }
    let title = format!(
        "{}: {what}, {} runs per cell, seed {} (white 0 %, dark red {:.1} %)",
        sweep.scenario,
        sweep.settings.runs,
        sweep.settings.base_seed,
        100.0 * top
    );
    draw_panels(&title, sweep.settings.plans.len(), &panels, &tp, &fp)
}

fn advantage_map(sweep: &Sweep) -> Result<String, String> {
    let (tp, fp) = axis_values(sweep);
    let mark = |b: bool| if b { "yes" } else { "no" };
    let panels: Vec<HeatPanel> = slices(sweep)
        .into_iter()
        .map(|slice| {
            let cells = sweep
                .rows
                .iter()
                .filter(|r| r.plan == Policy::C && r.cell.slice() == slice)
                .filter_map(|r| {
                    let ix = tp.iter().position(|&x| x == r.cell.tp)?;
                    let iy = fp.iter().position(|&y| y == r.cell.fp)?;
                    Some(match advantage(sweep, &r.cell) {
                        Some(adv) => {
                            let fill = if adv.holds() {
                                RGBColor(120, 200, 120)
                            } else if adv.collision_le_b && adv.phantom_harsh_lt_b {
                                RGBColor(250, 220, 120)
                            } else {
                                RGBColor(240, 140, 130)
                            };
                            let mut text = String::new();
                            let _ = write!(
                                text,
                                "{} {} {}",
                                mark(adv.collision_le_b),
                                mark(adv.collision_lt_a),
                                mark(adv.phantom_harsh_lt_b)
                            );
                            (ix, iy, fill, text)
                        }
                        None => (ix, iy, RGBColor(220, 220, 220), "no runs".to_string()),
                    })
                })
                .collect();
            HeatPanel {
                caption: slice_label(sweep, &slice),
                cells,
            }
        })
        .collect();
    let title = format!(
        "{}: C's advantage (coll. C ≤ B, coll. C < A, phantom harsh C < B; green: all)",
        sweep.scenario
    );
    draw_panels(&title, panels.len().min(3), &panels, &tp, &fp)
}
