//! The summary of a sweep: per cell × plan, the estimates of the swept metrics
//! ([`Spec::swept`](crate::metric::Spec::swept)) over all runs, the runs with a phantom
//! suspect and those with a real one, the paired differences of the plan minus each earlier
//! plan on the same seeds, and whether C's advantage holds in a cell.
//!
//! The world of run `i` is drawn from `run_seed(base, scenario, i)` in every cell exactly as
//! `mc` draws it (a field a cell overrides is fixed, its draw discarded: see the scenario
//! crate), and the detector's per-cycle draws come from the same seed, so every cell and
//! every plan sees the same worlds and the same random numbers: the cells are paired, and a
//! difference between two cells is the effect of the swept values alone. The sweep of a run
//! and the merge of its shards build their summary with the same function ([`assemble`]).

use phantasis_model::Policy;
use phantasis_runner::metrics::Metrics;

use crate::batch::Batch;
use crate::error::BatchError;
use crate::estimate::{Estimates, Pairs, Pass, Runs, PASSES};
use crate::grid::{Cell, Grid};
use crate::metric::Metric;
use crate::row::{FailureLine, RunRow, ScenarioInfo};
use crate::settings::Settings;
use crate::stats::{Mean, PairedRate, Rate};

/// The run sets of a cell: all runs, those with a phantom suspect, those with a real one.
pub const SETS: [(&str, Option<bool>); 3] = [
    ("all", None),
    ("phantom", Some(false)),
    ("real", Some(true)),
];

fn swept() -> impl Iterator<Item = Metric> {
    Metric::ALL.into_iter().filter(|m| m.spec().swept)
}

/// The estimates of one run set (all runs, phantom-suspect runs or real-suspect runs).
#[derive(Debug, Clone, PartialEq)]
pub struct SetSummary {
    /// Finished runs.
    pub n: u64,
    /// Rates of the swept yes/no metrics (Wilson 95 %).
    pub rates: Estimates<Rate>,
    /// Means of the swept numbers (Student t 95 %).
    pub means: Estimates<Mean>,
}

impl SetSummary {
    fn of(runs: &Runs) -> SetSummary {
        SetSummary {
            n: runs.n(),
            rates: runs.rates(),
            means: runs.means(),
        }
    }

    /// The rate of `metric`, if swept.
    pub fn rate(&self, metric: Metric) -> Option<&Rate> {
        self.rates.get(metric)
    }
}

/// A plan minus an earlier one in one run set, on the seeds where both finished.
#[derive(Debug, Clone, PartialEq)]
pub struct PairedSet {
    /// Seeds where both finished.
    pub pairs: u64,
    /// Differences of the swept rates (Newcombe's hybrid score 95 %).
    pub rates: Estimates<PairedRate>,
    /// Means of the per-seed differences of the swept numbers (Student t 95 %).
    pub means: Estimates<Mean>,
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
    /// The estimates of each run set of [`SETS`], in order.
    pub sets: [SetSummary; 3],
    /// The plan minus each earlier plan of the sweep (its baseline), per run set of
    /// [`SETS`].
    pub minus: Vec<(Policy, [PairedSet; 3])>,
}

impl CellRow {
    /// Finished runs with a phantom suspect.
    pub fn phantom(&self) -> &SetSummary {
        &self.sets[1]
    }

    /// Finished runs with a real suspect.
    pub fn real(&self) -> &SetSummary {
        &self.sets[2]
    }

    /// All finished runs.
    pub fn all(&self) -> &SetSummary {
        &self.sets[0]
    }
}

/// A finished (or interrupted) sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The scenario, with its `--set` overrides.
    pub scenario: ScenarioInfo,
    /// The settings it ran with.
    pub settings: Settings,
    /// The grid.
    pub grid: Grid,
    /// Rows in grid order, plans in order within a cell.
    pub rows: Vec<CellRow>,
    /// The runs of each cell, in grid order.
    pub batches: Vec<Batch>,
    /// Failed runs with their cells in words, in row order.
    pub failures: Vec<(String, RunRow)>,
    /// Whether it was stopped before every cell was done.
    pub interrupted: bool,
}

impl Sweep {
    /// The failed runs as the command line reports them.
    pub fn failure_lines(&self) -> impl Iterator<Item = FailureLine<'_>> {
        self.failures.iter().map(|(cell, row)| FailureLine {
            cell: Some(cell.as_str()),
            row,
        })
    }
}

/// Whether a finished run with the suspect's ground truth `real` belongs to the run set of
/// ground truth `truth` (`None`: all).
fn in_set(truth: Option<bool>, real: bool) -> bool {
    truth.is_none_or(|t| t == real)
}

/// The rows of `sweep.csv` of one cell, streaming its rows: the plans side by side on their
/// seeds, twice ([`PASSES`]).
fn cell_rows(cell: &Cell, batch: &Batch) -> Result<Vec<CellRow>, BatchError> {
    let plans = batch.settings.plans();
    let mut runs: Vec<[Runs; 3]> = plans
        .iter()
        .map(|_| SETS.map(|_| Runs::new(swept())))
        .collect();
    // Per plan, its pairs with each earlier plan, per run set.
    let mut pairs: Vec<Vec<[Pairs; 3]>> = (0..plans.len())
        .map(|i| (0..i).map(|_| SETS.map(|_| Pairs::new(swept()))).collect())
        .collect();
    let mut failed = vec![0_u64; plans.len()];
    for pass in PASSES {
        for info in &batch.scenarios {
            batch.rows.lockstep(&info.name, plans, |rows| {
                let finished: Vec<Option<&Metrics>> = rows
                    .iter()
                    .map(|r| r.as_ref().and_then(RunRow::metrics))
                    .collect();
                for (i, row) in rows.iter().enumerate() {
                    if pass == Pass::First && row.as_ref().is_some_and(|r| r.metrics().is_none()) {
                        failed[i] += 1;
                    }
                    let Some(m) = finished[i] else { continue };
                    for (set, &(_, truth)) in runs[i].iter_mut().zip(&SETS) {
                        if in_set(truth, m.suspect_real) {
                            set.add(pass, m);
                        }
                    }
                    for (j, sets) in pairs[i].iter_mut().enumerate() {
                        let Some(y) = finished[j] else { continue };
                        for (set, &(_, truth)) in sets.iter_mut().zip(&SETS) {
                            if in_set(truth, m.suspect_real) && in_set(truth, y.suspect_real) {
                                set.add(pass, m, y);
                            }
                        }
                    }
                }
            })?;
        }
    }
    Ok(plans
        .iter()
        .enumerate()
        .map(|(i, &plan)| CellRow {
            cell: cell.clone(),
            plan,
            failed: failed[i],
            sets: [0, 1, 2].map(|k| SetSummary::of(&runs[i][k])),
            minus: plans[..i]
                .iter()
                .zip(&pairs[i])
                .map(|(&baseline, sets)| {
                    let set = [0, 1, 2].map(|k| PairedSet {
                        pairs: sets[k].n(),
                        rates: sets[k].rates(),
                        means: sets[k].means(),
                    });
                    (baseline, set)
                })
                .collect(),
        })
        .collect())
}

/// What a sweep is of: its scenario, settings and grid.
#[derive(Debug, Clone, Copy)]
pub struct Swept<'a> {
    /// The scenario, with its `--set` overrides.
    pub scenario: &'a ScenarioInfo,
    /// The settings.
    pub settings: &'a Settings,
    /// The grid.
    pub grid: &'a Grid,
}

/// The sweep of the per-cell batches (in grid order): its rows and failures.
pub fn assemble(
    swept: Swept<'_>,
    batches: Vec<Batch>,
    interrupted: bool,
) -> Result<Sweep, BatchError> {
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    for (cell, batch) in swept.grid.cells().iter().zip(&batches) {
        let described = swept.grid.describe(cell);
        failures.extend(
            batch
                .failed()?
                .into_iter()
                .map(|row| (described.clone(), row)),
        );
        rows.extend(cell_rows(cell, batch)?);
    }
    Ok(Sweep {
        scenario: swept.scenario.clone(),
        settings: swept.settings.clone(),
        grid: swept.grid.clone(),
        rows,
        batches,
        failures,
        interrupted,
    })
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
            .find(|r| r.cell.index == cell.index && r.plan == plan)
    };
    let (a, b, c) = (row(Policy::A)?, row(Policy::B)?, row(Policy::C)?);
    let rate = |set: &SetSummary, metric| set.rate(metric).and_then(|r| r.rate);
    let collision = |r: &CellRow| rate(r.all(), Metric::Collision);
    let phantom_harsh = |r: &CellRow| rate(r.phantom(), Metric::HarshBrake);
    Some(Advantage {
        collision_le_b: collision(c)? <= collision(b)?,
        collision_lt_a: collision(c)? < collision(a)?,
        phantom_harsh_lt_b: phantom_harsh(c)? < phantom_harsh(b)?,
    })
}
