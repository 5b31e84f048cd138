//! The worst runs of a batch and their MCAP logs.
//!
//! Per scenario and plan, the `--log-worst` worst finished runs: collisions first, then the
//! hardest braking (largest `max_decel`), ties by run index, a total order. A batch keeps no
//! frames, so each log is made by replaying the run from its seed
//! ([`phantasis_runner::replay_mcap`]): the log of the run the batch measured.

use std::path::{Path, PathBuf};

use phantasis_model::Policy;
use phantasis_runner::metrics::Metrics;
use phantasis_runner::replay_mcap;
use phantasis_scenario::Scenario;
use rayon::prelude::*;

use crate::engine::thread_pool;
use crate::error::BatchError;
use crate::row::{Batch, RunRow, ScenarioSet};

/// The `k` worst finished runs of `plan` in `scenario`: collisions first, then the hardest
/// braking (largest `max_decel`), ties by run index.
pub fn worst_runs<'a>(batch: &'a Batch, scenario: &str, plan: Policy, k: usize) -> Vec<&'a RunRow> {
    let mut rows: Vec<(&RunRow, &Metrics)> = batch
        .rows
        .iter()
        .filter(|r| r.scenario == scenario && r.plan == plan)
        .filter_map(|r| r.metrics().map(|m| (r, m)))
        .collect();
    rows.sort_by(|(ra, a), (rb, b)| {
        b.collision
            .cmp(&a.collision)
            .then(b.max_decel.total_cmp(&a.max_decel))
            .then(ra.run_index.cmp(&rb.run_index))
    });
    rows.into_iter().take(k).map(|(r, _)| r).collect()
}

/// Every worst run of `batch` to log, in scenario, plan, rank order.
pub fn logged_runs(batch: &Batch) -> impl Iterator<Item = &RunRow> {
    batch.scenarios.iter().flat_map(move |info| {
        batch
            .settings
            .plans()
            .iter()
            .flat_map(move |&plan| worst_runs(batch, &info.name, plan, batch.settings.log_worst()))
    })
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
    let runs: Vec<(&RunRow, &Scenario)> = logged_runs(batch)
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
