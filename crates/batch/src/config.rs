//! The identity of a batch: everything its results depend on but the code, recorded in a
//! shard's manifest, hashed into a journal's header, and checked by the merge and by
//! `--resume`.

use phantasis_model::Policy;
use phantasis_runner::seeds::{fnv1a64, run_seed};
use serde::{Deserialize, Serialize};

use crate::codec::Schema;
use crate::grid::{flag_named, AxisSpec, Grid, GridAxes};
use crate::partition::Shard;
use crate::row::{RunRow, ScenarioInfo};
use crate::work::Work;

/// One axis of a sweep as recorded: its flag, its path and its values as TOML text in grid
/// order, so it reads back to the same grid.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct AxisConfig {
    /// The flag that gave it (`--grid`, `--tp`, ...).
    pub flag: String,
    /// The field path.
    pub path: String,
    /// The values, in grid order.
    pub values: Vec<String>,
}

/// The grid of a sweep, as recorded.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SweepConfig {
    /// The axes, in order.
    pub axes: Vec<AxisConfig>,
}

impl SweepConfig {
    /// The record of `grid`.
    pub fn of(grid: &Grid) -> SweepConfig {
        SweepConfig {
            axes: grid
                .axes()
                .iter()
                .map(|a| AxisConfig {
                    flag: a.flag().to_string(),
                    path: a.path().to_string(),
                    values: a.values(),
                })
                .collect(),
        }
    }

    /// The grid recorded.
    pub fn grid(&self) -> Result<Grid, String> {
        let axes = self
            .axes
            .iter()
            .map(|a| AxisSpec {
                flag: flag_named(&a.flag),
                path: a.path.clone(),
                values: a.values.clone(),
            })
            .collect();
        GridAxes { axes }.build().map_err(|problems| {
            let messages: Vec<String> = problems.iter().map(|e| e.to_string()).collect();
            messages.join("; ")
        })
    }
}

/// Everything the results of a batch depend on but the code: what a shard, a journal and the
/// merge check.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunConfig {
    /// `mc` or `sweep`.
    pub command: String,
    /// The scenarios, sorted by name, with their files, their `--set` overrides and the
    /// content hashes of their effective texts.
    pub scenarios: Vec<ScenarioInfo>,
    /// Plans, sorted.
    pub plans: Vec<Policy>,
    /// Runs per scenario (per cell for a sweep).
    pub runs: u64,
    /// Base seed.
    pub base_seed: u64,
    /// Worst runs logged per plan and scenario (0 for a sweep).
    pub log_worst: usize,
    /// The field paths the scenarios draw from `[random]`, sorted: the draw columns.
    pub draws: Vec<String>,
    /// The grid, for a sweep.
    pub sweep: Option<SweepConfig>,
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

impl RunConfig {
    /// The configuration of `work`: an `mc` batch, or a sweep of its one scenario.
    pub fn of(work: &Work<'_>) -> RunConfig {
        let settings = work.settings;
        let sweep = work.grid().map(SweepConfig::of);
        RunConfig {
            command: if sweep.is_some() { "sweep" } else { "mc" }.to_string(),
            scenarios: work.scenarios.infos().to_vec(),
            plans: settings.plans().to_vec(),
            runs: settings.runs(),
            base_seed: settings.base_seed(),
            log_worst: if sweep.is_some() {
                0
            } else {
                settings.log_worst()
            },
            draws: work.draws(),
            sweep,
        }
    }

    /// FNV-1a of the configuration's JSON text, 16 hex digits.
    pub fn hash(&self) -> String {
        let text = serde_json::to_string(self).unwrap_or_default();
        format!("{:016x}", fnv1a64(text.as_bytes()))
    }

    /// The first field in which `other` differs, as `field (this; other)`.
    pub fn difference(&self, other: &RunConfig) -> Option<String> {
        let show = |v: &dyn erased::Show| v.show();
        let fields: [(&str, &dyn erased::Show, &dyn erased::Show); 8] = [
            ("command", &self.command, &other.command),
            ("scenarios", &self.scenarios, &other.scenarios),
            ("plans", &self.plans, &other.plans),
            ("runs", &self.runs, &other.runs),
            ("seed", &self.base_seed, &other.base_seed),
            ("log-worst", &self.log_worst, &other.log_worst),
            ("draws", &self.draws, &other.draws),
            ("sweep grid", &self.sweep, &other.sweep),
        ];
        fields
            .iter()
            .find(|(_, a, b)| show(*a) != show(*b))
            .map(|(name, a, b)| format!("{name} ({}; {})", show(*a), show(*b)))
    }

    /// The columns of the batch's rows beyond the fixed ones.
    pub fn schema(&self) -> Schema {
        Schema {
            draws: self.draws.clone(),
            axes: self.sweep.as_ref().map_or(Vec::new(), |s| {
                s.axes.iter().map(|a| a.path.clone()).collect()
            }),
        }
    }

    /// The runs the configuration holds, to check rows read back against.
    pub fn scope(&self) -> Result<Scope, String> {
        let cells = match &self.sweep {
            Some(s) => s.grid()?.cells().len(),
            None => 1,
        };
        Ok(Scope {
            scenarios: self.scenarios.iter().map(|s| s.name.clone()).collect(),
            plans: self.plans.clone(),
            runs: self.runs,
            base_seed: self.base_seed,
            cells,
        })
    }
}

/// The runs of a configuration: what a row read back from a journal or a shard must belong
/// to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Scope {
    /// Scenario names.
    pub scenarios: Vec<String>,
    /// Plans.
    pub plans: Vec<Policy>,
    /// Runs per scenario (and cell).
    pub runs: u64,
    /// Base seed.
    pub base_seed: u64,
    /// Cells of the sweep (1 for `mc`).
    pub cells: usize,
}

impl Scope {
    /// Checks that `row` of `cell` is a run of shard `shard` of the configuration: a known
    /// scenario and plan, a run index in range and in the shard, the seed of its run index.
    pub fn check(&self, cell: usize, row: &RunRow, shard: Shard) -> Result<(), String> {
        if !self.scenarios.contains(&row.scenario) {
            return Err(format!("scenario `{}` is not in the batch", row.scenario));
        }
        if !self.plans.contains(&row.plan) {
            return Err(format!("plan {} is not in the batch", row.plan));
        }
        if cell >= self.cells {
            return Err(format!("cell {cell} is not in the grid"));
        }
        if row.run_index >= self.runs || !shard.contains(row.run_index) {
            return Err(format!(
                "run {} is not a run of shard {shard} of {} runs",
                row.run_index, self.runs
            ));
        }
        if row.seed != run_seed(self.base_seed, &row.scenario, row.run_index) {
            return Err(format!(
                "seed {} is not the seed of run {} of {}",
                row.seed, row.run_index, row.scenario
            ));
        }
        Ok(())
    }

    /// How many runs shard `shard` holds: scenarios × plans × cells × its run indices.
    pub fn count(&self, shard: Shard) -> u64 {
        let per_run = (self.scenarios.len() as u64)
            .saturating_mul(self.plans.len() as u64)
            .saturating_mul(self.cells as u64);
        shard.count(self.runs).saturating_mul(per_run)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_recorded_grid_reads_back_to_the_same_grid() {
        let grid = GridAxes {
            axes: vec![
                AxisSpec::numbers("--tp", "sensor.tp", &[0.7, 1.0 / 3.0, 0.1]),
                AxisSpec::grid("planner.weighting=existence,paper").expect("valid"),
                AxisSpec::numbers("--assumed-fp", "tracker.assumed_rates.fp", &[2.5e-13]),
            ],
        }
        .build()
        .expect("valid");
        let config = SweepConfig::of(&grid);
        let text = serde_json::to_string(&config).expect("json");
        let back: SweepConfig = serde_json::from_str(&text).expect("parses");
        let again = back.grid().expect("valid");
        assert_eq!(again, grid);
        let tp = again.axes()[0].numbers().expect("numbers");
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&tp), bits(&[0.1, 1.0 / 3.0, 0.7]));
        assert_eq!(again.axes()[1].shown(), ["existence", "paper"]);
        assert_eq!(again.axes()[2].flag(), "--assumed-fp");
    }
}
