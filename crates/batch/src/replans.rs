//! `replans.csv`: the replan-time distribution of the closed loop over a whole batch, per
//! scenario and plan and per plan over every scenario, from the replans the runs really
//! made (each run's histogram in `timing.csv`, [`phantasis_runner::replan_times`]).
//!
//! The histograms of the runs add bin by bin, so the file is the same function of the runs'
//! `timing.csv` rows whether they came from one process, a resumed journal or the merge of
//! shards. Like `timing.csv` it is wall clock and differs between two runs of one command.

use std::collections::BTreeMap;
use std::path::Path;

use phantasis_model::Policy;
use phantasis_runner::replan_times::ReplanTimes;

use crate::batch::Batch;
use crate::codec::csv_bytes;
use crate::error::BatchError;
use crate::files::write_atomic;
use crate::row::RunRow;

/// The file's name in an `mc` output directory.
pub const REPLANS_FILE: &str = "replans.csv";

/// The `scenario` field of a plan's row over every scenario.
pub const ALL_SCENARIOS: &str = "*";

/// Column names of `replans.csv`, in order.
pub const REPLANS_COLUMNS: [&str; 10] = [
    "scenario",
    "plan",
    "replans",
    "p50_us",
    "p99_us",
    "max_us",
    "certificate",
    "clarabel",
    "hold",
    "plan_z",
];

/// The replans of finished runs given in row order, per (scenario, plan), then per plan
/// over every scenario ([`ALL_SCENARIOS`]), plans in order.
#[derive(Debug, Clone, Default)]
pub struct ReplanGroups {
    groups: Vec<(String, Policy, ReplanTimes)>,
    all: BTreeMap<Policy, ReplanTimes>,
}

impl ReplanGroups {
    /// Adds the replans of `row` (none if it failed).
    pub fn add(&mut self, row: &RunRow) {
        let Some(m) = row.metrics() else { return };
        match self.groups.last_mut() {
            Some((s, p, times)) if *s == row.scenario && *p == row.plan => times.merge(&m.replans),
            _ => self
                .groups
                .push((row.scenario.clone(), row.plan, m.replans.clone())),
        }
        self.all.entry(row.plan).or_default().merge(&m.replans);
    }

    /// The groups: per (scenario, plan) in row order, then per plan over every scenario.
    pub fn groups(self) -> Vec<(String, Policy, ReplanTimes)> {
        let mut groups = self.groups;
        groups.extend(
            self.all
                .into_iter()
                .map(|(plan, times)| (ALL_SCENARIOS.to_string(), plan, times)),
        );
        groups
    }

    /// Writes `replans.csv` of the groups into `out`; returns its path.
    pub fn write(self, out: &Path) -> Result<std::path::PathBuf, BatchError> {
        let path = out.join(REPLANS_FILE);
        let groups = self.groups();
        let rows = groups.iter().map(|(s, p, t)| fields(s, *p, t));
        write_atomic(&path, &csv_bytes(&path, &REPLANS_COLUMNS, rows)?)?;
        Ok(path)
    }
}

/// The fields of one row of `replans.csv`: the quantiles empty without replans.
fn fields(scenario: &str, plan: Policy, times: &ReplanTimes) -> Vec<String> {
    let q = |f: f64| {
        times
            .quantile_us(f)
            .map_or(String::new(), |us| us.to_string())
    };
    let p = times.paths();
    vec![
        scenario.to_string(),
        plan.to_string(),
        times.replans().to_string(),
        q(0.5),
        q(0.99),
        q(1.0),
        p.certificate.to_string(),
        p.clarabel.to_string(),
        p.hold.to_string(),
        p.plan_z.to_string(),
    ]
}

/// Writes `replans.csv` of `batch` into `out`; returns its path.
pub fn write_replans(batch: &Batch, out: &Path) -> Result<std::path::PathBuf, BatchError> {
    let mut groups = ReplanGroups::default();
    for row in batch.rows.iter() {
        groups.add(&row?);
    }
    groups.write(out)
}
