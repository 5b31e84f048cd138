//! The summaries of a Monte Carlo batch: what `summary.json` holds and `summary.md`, the
//! plots and the regression gate read.
//!
//! Groups are one per plan and `suspect_real` (phantom runs first, then real ones, each in
//! plan order); failed runs are counted in `failed` and left out of every estimate. Every
//! metric of the table ([`Metric::ALL`]) is estimated: a rate with its Wilson 95 % interval,
//! a mean with its Student t 95 % interval over the finite values. Paired comparisons are
//! every later plan minus every earlier one (C − A, C − B, B − A) over the run indices where
//! both finished, split by `suspect_real`. The rates of [`crate::metric::SPLITS`] are split
//! by their second metric (the collision rate by `avoidable`).
//!
//! What the files report ([`Summary::reported`]) differs from the estimates in two rules,
//! for reading: a mean or an interval end within [`ZERO_TOL`] of zero is exactly 0 (a plan
//! that never brakes has a largest deceleration of about 1e-12 m/s² from the vehicle
//! model's round-off: that is no deceleration), and the interval of the mean of a quantity
//! with a lower bound in the metric table (every nonnegative one: impact speed, gaps, times,
//! decelerations, jerks, counts) is clamped to it, `[max(lo, 0), max(hi, 0)]`; a rate's
//! interval is Wilson's, inside [0, 1] by construction. The regression gate reads the
//! estimates as computed.

use phantasis_model::Policy;
use phantasis_runner::meaning::ScenarioKind;
use serde::Serialize;

use crate::batch::Batch;
use crate::error::BatchError;
use crate::estimate::{Estimates, Pairs, Pass, Runs, Split, PASSES};
use crate::metric::Metric;
use crate::row::ScenarioInfo;
use crate::stats::{Interval, Mean, PairedRate, Rate};

/// Identifies the layout of `summary.json`.
pub const SUMMARY_FORMAT: &str = "phantasis-mc-summary/1";

/// A reported mean or interval end within this of zero (in the metric's unit) is 0.
pub const ZERO_TOL: f64 = 1e-9;

/// Everything `summary.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// [`SUMMARY_FORMAT`].
    pub format: &'static str,
    /// The code version of the program that wrote it (the package version and `git
    /// describe` of its build, as in `shard.json`); empty until [`Summary::reported`].
    pub code_version: String,
    /// Base seed of the run seeds.
    pub base_seed: u64,
    /// Runs per scenario asked for.
    pub runs: u64,
    /// Plans compared.
    pub plans: Vec<Policy>,
    /// Level of every interval.
    pub confidence: f64,
    /// Whether the batch was stopped before every run was done.
    pub interrupted: bool,
    /// Runs asked for (scenarios × plans × runs).
    pub runs_planned: u64,
    /// Runs that finished or failed.
    pub runs_finished: u64,
    /// Runs that failed.
    pub runs_failed: u64,
    /// Per scenario, sorted by name.
    pub scenarios: Vec<ScenarioSummary>,
}

/// The summaries of one scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScenarioSummary {
    /// Scenario name.
    pub scenario: String,
    /// The file as given.
    pub file: String,
    /// Hash of the effective text (the file's bytes when nothing is overridden).
    pub content_hash: String,
    /// What the scenario is about (`existence`, `occlusion` or `intention`): what its plan
    /// letters and suspect mean.
    pub kind: ScenarioKind,
    /// The `--set` overrides of the scenario, as `PATH=VALUE`: `phantasis run FILE --plan P
    /// --seed SEED` with them reproduces any of its rows.
    pub set: Vec<String>,
    /// One per plan × `suspect_real`.
    pub groups: Vec<Group>,
    /// Paired differences between plans on the same seeds.
    pub paired: Vec<Paired>,
}

/// The runs of one plan with one ground truth of the suspect.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Group {
    /// Plan.
    pub plan: Policy,
    /// Ground truth of the suspect.
    pub suspect_real: bool,
    /// Finished runs (the estimates' runs).
    pub runs: u64,
    /// Failed runs (left out of the estimates).
    pub failed: u64,
    /// Rates with Wilson intervals, one per yes/no metric.
    pub rates: Estimates<Rate>,
    /// Means with Student t intervals, one per number.
    pub means: Estimates<Mean>,
    /// Rates split by another yes/no metric (the collision rate by `avoidable`).
    pub splits: Estimates<Split>,
}

/// Plan minus baseline on the seeds where both finished.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Paired {
    /// The plan (first).
    pub plan: Policy,
    /// The baseline (second).
    pub baseline: Policy,
    /// Ground truth of the suspect.
    pub suspect_real: bool,
    /// Seeds where both finished.
    pub pairs: u64,
    /// Differences of rates, McNemar's exact p.
    pub rates: Estimates<PairedRate>,
    /// Means of the per-seed differences.
    pub means: Estimates<Mean>,
}

/// Computes every summary of `batch`, streaming its rows ([`scenario_summary`]).
pub fn summarize(batch: &Batch) -> Result<Summary, BatchError> {
    let scenarios = batch
        .scenarios
        .iter()
        .map(|info| scenario_summary(batch, info))
        .collect::<Result<_, _>>()?;
    Ok(Summary {
        format: SUMMARY_FORMAT,
        code_version: String::new(),
        base_seed: batch.settings.base_seed(),
        runs: batch.settings.runs(),
        plans: batch.settings.plans().to_vec(),
        confidence: 0.95,
        interrupted: batch.interrupted,
        runs_planned: batch.planned,
        runs_finished: batch.rows.len() as u64,
        runs_failed: batch.rows.failed_count() as u64,
        scenarios,
    })
}

/// The summaries of scenario `info` in `batch`: its plans read side by side on their seeds
/// ([`crate::store::Rows::lockstep`]), twice ([`PASSES`]).
fn scenario_summary(batch: &Batch, info: &ScenarioInfo) -> Result<ScenarioSummary, BatchError> {
    let plans = batch.settings.plans();
    // Per ground truth (phantom, real): per plan its runs and failures, per pair of plans
    // (every later one minus every earlier one) the pairs.
    let mut runs: Vec<Vec<(Runs, u64)>> = (0..2)
        .map(|_| plans.iter().map(|_| (Runs::new(Metric::ALL), 0)).collect())
        .collect();
    let order: Vec<(usize, usize)> = (0..plans.len())
        .rev()
        .flat_map(|i| (0..i).map(move |j| (i, j)))
        .collect();
    let mut pairs: Vec<Vec<Pairs>> = (0..2)
        .map(|_| order.iter().map(|_| Pairs::new(Metric::ALL)).collect())
        .collect();
    for pass in PASSES {
        batch.rows.lockstep(&info.name, plans, |rows| {
            for (p, row) in rows.iter().enumerate() {
                let Some(row) = row else { continue };
                let Some(real) = row.suspect_real else {
                    continue;
                };
                let (group, failed) = &mut runs[usize::from(real)][p];
                match row.metrics() {
                    Some(m) => group.add(pass, m),
                    None if pass == Pass::First => *failed += 1,
                    None => {}
                }
            }
            for (k, &(i, j)) in order.iter().enumerate() {
                let (Some(x), Some(y)) = (&rows[i], &rows[j]) else {
                    continue;
                };
                let (Some(mx), Some(my)) = (x.metrics(), y.metrics()) else {
                    continue;
                };
                match (x.suspect_real, y.suspect_real) {
                    (Some(a), Some(b)) if a == b => pairs[usize::from(a)][k].add(pass, mx, my),
                    _ => {}
                }
            }
        })?;
    }
    let mut groups = Vec::new();
    let mut paired = Vec::new();
    for real in [false, true] {
        for (&plan, (group, failed)) in plans.iter().zip(&runs[usize::from(real)]) {
            groups.push(Group {
                plan,
                suspect_real: real,
                runs: group.n(),
                failed: *failed,
                rates: group.rates(),
                means: group.means(),
                splits: group.splits(),
            });
        }
        for (&(i, j), p) in order.iter().zip(&pairs[usize::from(real)]) {
            paired.push(Paired {
                plan: plans[i],
                baseline: plans[j],
                suspect_real: real,
                pairs: p.n(),
                rates: p.rates(),
                means: p.means(),
            });
        }
    }
    Ok(ScenarioSummary {
        scenario: info.name.clone(),
        file: info.file.clone(),
        content_hash: info.content_hash.clone(),
        kind: info.kind,
        set: info.set.clone(),
        groups,
        paired,
    })
}

/// `x`, or exactly 0 when it is within [`ZERO_TOL`] of zero.
pub fn snap(x: f64) -> f64 {
    if x.abs() < ZERO_TOL {
        0.0
    } else {
        x
    }
}

fn snap_interval(ci: Option<Interval>, floor: Option<f64>) -> Option<Interval> {
    let clamp = |x: f64| floor.map_or(x, |f| x.max(f));
    ci.map(|ci| Interval {
        lo: clamp(snap(ci.lo)),
        hi: clamp(snap(ci.hi)),
    })
}

fn reported_mean(m: &mut Mean, floor: Option<f64>) {
    m.mean = m.mean.map(snap);
    m.ci = snap_interval(m.ci, floor);
}

impl Summary {
    /// The summary as the files report it, written by `code_version` (the module docs: exact
    /// zeros, intervals of bounded means clamped to their bound).
    pub fn reported(mut self, code_version: &str) -> Summary {
        self.code_version = code_version.to_string();
        for s in &mut self.scenarios {
            for g in &mut s.groups {
                for (metric, mean) in g.means.iter_mut() {
                    reported_mean(mean, metric.spec().lower_bound);
                }
            }
            for p in &mut s.paired {
                for (_, rate) in p.rates.iter_mut() {
                    rate.diff = rate.diff.map(snap);
                    rate.ci = snap_interval(rate.ci, None);
                }
                for (_, mean) in p.means.iter_mut() {
                    reported_mean(mean, None);
                }
            }
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reported_means_are_exact_zeros_and_clamped_to_their_bound() {
        // Impact speeds of 2 collisions in 60 runs: the Student t interval reaches below 0.
        let mut values = vec![0.0; 58];
        values.extend([2.0, 2.1]);
        let raw = Mean::of(&values);
        assert!(raw.ci.expect("ci").lo < 0.0);
        let mut m = raw;
        reported_mean(&mut m, Metric::ImpactSpeed.spec().lower_bound);
        let ci = m.ci.expect("ci");
        assert_eq!(ci.lo, 0.0);
        assert_eq!(ci.hi, raw.ci.expect("ci").hi);
        assert_eq!(m.mean, raw.mean);
        // Round-off of a plan that never brakes: exactly 0.
        let mut tiny = Mean::of(&[3e-13, 6e-13, 1e-12]);
        reported_mean(&mut tiny, Metric::MaxDecel.spec().lower_bound);
        assert_eq!(tiny.mean.map(f64::to_bits), Some(0.0f64.to_bits()));
        let ci = tiny.ci.expect("ci");
        assert_eq!((ci.lo.to_bits(), ci.hi.to_bits()), (0, 0));
        // Time lost may be negative: no clamp, a negative zero becomes 0.
        let mut lost = Mean::of(&[-0.5, -0.1, 0.2]);
        reported_mean(&mut lost, Metric::TimeLost.spec().lower_bound);
        assert!(lost.ci.expect("ci").lo < -0.5);
        assert_eq!(snap(-1e-13).to_bits(), 0.0f64.to_bits());
    }
}
