//! The worst runs of a batch and their MCAP logs.
//!
//! Per scenario and plan, the `--log-worst` worst finished runs: collisions first, then the
//! hardest braking (largest `max_decel`), ties by run index, a total order. A batch keeps no
//! frames, so each log is made by replaying the run from its seed
//! ([`phantasis_runner::replay_mcap`]): the log of the run the batch measured.

use std::path::{Path, PathBuf};

use phantasis_model::Policy;
use phantasis_runner::replay_mcap;
use phantasis_scenario::Scenario;
use rayon::prelude::*;

use crate::batch::Batch;
use crate::engine::thread_pool;
use crate::error::BatchError;
use crate::row::{RunRow, ScenarioSet};

/// The `k` worst finished runs of `plan` in `scenario`: collisions first, then the hardest
/// braking (largest `max_decel`), ties by run index.
pub fn worst_runs(
    batch: &Batch,
    scenario: &str,
    plan: Policy,
    k: usize,
) -> Result<Vec<RunRow>, BatchError> {
    // The ranking is a total order: the k first of the rows streamed through a list kept
    // sorted and cut at k are the k first of the sorted rows.
    let mut worst: Vec<(RunRow, bool, f64)> = Vec::with_capacity(k + 1);
    if k == 0 {
        return Ok(Vec::new());
    }
    for row in batch.rows.stream(scenario, plan) {
        let row = row?;
        let Some(m) = row.metrics() else { continue };
        let (collision, decel) = (m.collision, m.max_decel);
        let before = |(w, c, d): &(RunRow, bool, f64)| {
            c.cmp(&collision)
                .reverse()
                .then(d.total_cmp(&decel).reverse())
                .then(w.run_index.cmp(&row.run_index))
                .is_lt()
        };
        let at = worst.partition_point(before);
        if at < k {
            worst.insert(at, (row, collision, decel));
            worst.truncate(k);
        }
    }
    Ok(worst.into_iter().map(|(row, _, _)| row).collect())
}

/// Every worst run of `batch` to log, in scenario, plan, rank order.
pub fn logged_runs(batch: &Batch) -> Result<Vec<RunRow>, BatchError> {
    let mut runs = Vec::new();
    for info in &batch.scenarios {
        for &plan in batch.settings.plans() {
            runs.extend(worst_runs(
                batch,
                &info.name,
                plan,
                batch.settings.log_worst(),
            )?);
        }
    }
    Ok(runs)
}

/// The log file of a run: `<scenario>_<plan>_seed<seed>.mcap`.
pub fn log_name(row: &RunRow) -> String {
    format!("{}_{}_seed{}.mcap", row.scenario, row.plan, row.seed)
}

/// Replays the worst runs of `batch` ([`logged_runs`]) and writes their MCAP logs into `dir`,
/// their metadata naming the program's `version`; returns the files written, in scenario,
/// plan, rank order. The replays run on the batch's `--threads` workers (each log is its
/// own file, the same bytes whatever the thread count); the first error in that order is
/// returned.
pub fn write_worst_logs(
    batch: &Batch,
    scenarios: &ScenarioSet,
    dir: &Path,
    version: &str,
) -> Result<Vec<PathBuf>, BatchError> {
    let logged = logged_runs(batch)?;
    let runs: Vec<(&RunRow, &Scenario)> = logged
        .iter()
        .filter_map(|row| scenarios.find(&row.scenario).map(|s| (row, s)))
        .collect();
    let pool = thread_pool(batch.settings.threads())?;
    let logs: Vec<Result<PathBuf, BatchError>> = pool.install(|| {
        runs.par_iter()
            .map(|&(row, scenario)| {
                let path = dir.join(log_name(row));
                replay_mcap(scenario, row.plan, row.seed, version, &path).map_err(|source| {
                    BatchError::Log {
                        scenario: row.scenario.clone(),
                        plan: row.plan,
                        seed: row.seed,
                        source,
                    }
                })
            })
            .collect()
    });
    logs.into_iter().collect()
}
