//! The regression gate's rule: whether a new run of a baseline's configuration
//! ([`crate::baseline`]) is worse, and the invariants every run must hold.
//!
//! # The rule
//!
//! Each metric has a worse direction, in the metric table ([`crate::metric::Spec::worse`]):
//! higher is worse for `collision`, `harsh_brake`, `impact_speed`, `max_decel`, `max_jerk`,
//! `rms_jerk`, `time_lost` and `plan_z_count`; lower is worse for `comfort_ok`, `min_gap` and
//! `min_ttc`. More `failed` runs are worse.
//!
//! - **Same platform** (the [`Platform`](crate::baseline::Platform) fingerprint matches: target and the hash of a fixed
//!   floating-point computation). The run is deterministic, so every number must match
//!   exactly (means compared as recorded, after the same JSON round trip). Any difference is
//!   reported; a difference in the worse direction is a regression.
//! - **Across platforms** (the fingerprint differs: another libm may round transcendental
//!   functions differently and flip a few runs). A rate regresses when it is worse and the
//!   two-sided two-proportion z-test with pooled variance rejects equality at 99 %:
//!   `p̂ = (k₁ + k₂)/(n₁ + n₂)`, `z = (p₂ - p₁) / √(p̂(1 - p̂)(1/n₁ + 1/n₂))`, `|z| > 2.5758`
//!   (baseline 1, new run 2). A mean regresses when it is worse and the 99 % interval of the
//!   difference of the means excludes 0: `|m₂ - m₁| > 2.5758 · √(s₁²/n₁ + s₂²/n₂)`.
//!   The tests are two-sided at 99 % and flag the worse direction only, so an unchanged
//!   metric is flagged by chance with probability 0.5 %; improvements are reported, never
//!   flagged.
//! - Failed runs never pass: more failed runs than recorded is a regression on any platform.
//!
//! # Invariants
//!
//! Checked on the new run alone, whatever the baseline says, per scenario, when B and C ran:
//!
//! 1. C's collision rate is no higher than B's beyond tolerance: on the seeds where both
//!    finished, with `b` the seeds where only C collided and `c` those where only B did, it
//!    fails when `b > c` and McNemar's exact two-sided test gives `p < 0.01`.
//! 2. On phantom runs C's harsh-brake rate is below B's: it fails when C braked harshly on at
//!    least as many phantom seeds as B, unless neither did (both rates 0: nothing to improve
//!    on).
//!
//! A scenario whose content hash differs from the baseline's is not run: the gate reports it
//! and asks for `--update`.

use std::collections::BTreeMap;

use phantasis_model::Policy;

use crate::baseline::{MeanStat, RateStat, ScenarioStat};
use crate::batch::Batch;
use crate::error::BatchError;
use crate::format::fmt_f64;
use crate::metric::{Metric, Worse};
use crate::row::RunRow;
use crate::stats::{mcnemar_exact, PairTable};

/// The standard normal 0.995 quantile, `Φ⁻¹(0.995)`: the two-sided 99 % critical value.
pub const Z_99: f64 = 2.575_829_303_548_901;

/// Significance level of the invariants' McNemar test.
pub const INVARIANT_ALPHA: f64 = 0.01;

/// Whether a larger value of the metric called `name` is worse (`false`: a smaller one is);
/// a name the table does not know (a metric of an older baseline) counts as higher-is-worse.
pub fn higher_is_worse(name: &str) -> bool {
    Metric::named(name).is_none_or(|m| m.spec().worse == Worse::Higher)
}

/// The two-proportion z statistic with pooled variance of `k2/n2` (new) against `k1/n1`
/// (baseline); 0 when the pooled rate is 0 or 1 (the rates are then equal); `None` when a
/// sample is empty.
pub fn two_proportion_z(k1: u64, n1: u64, k2: u64, n2: u64) -> Option<f64> {
    if n1 == 0 || n2 == 0 || k1 > n1 || k2 > n2 {
        return None;
    }
    let (n1f, n2f) = (n1 as f64, n2 as f64);
    let pooled = (k1 + k2) as f64 / (n1f + n2f);
    let var = pooled * (1.0 - pooled) * (1.0 / n1f + 1.0 / n2f);
    if var <= 0.0 {
        return Some(0.0);
    }
    Some((k2 as f64 / n2f - k1 as f64 / n1f) / var.sqrt())
}

/// The z statistic of the difference of two means, new minus baseline, with the standard
/// error `√(s₁²/n₁ + s₂²/n₂)`; infinite (signed) when that is 0 and the means differ; `None`
/// when a mean or a deviation is missing.
pub fn mean_difference_z(old: &MeanStat, new: &MeanStat) -> Option<f64> {
    let (m1, m2) = (old.mean?, new.mean?);
    let (s1, s2) = (old.sd?, new.sd?);
    let se = (s1 * s1 / old.n as f64 + s2 * s2 / new.n as f64).sqrt();
    let diff = m2 - m1;
    if se > 0.0 {
        Some(diff / se)
    } else if diff == 0.0 {
        Some(0.0)
    } else {
        Some(diff.signum() * f64::INFINITY)
    }
}

/// What a comparison found for one number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Worse beyond the rule: the gate fails.
    Regression,
    /// Worse, but within the cross-platform tolerance.
    WorseWithinTolerance,
    /// Better (or a count that has no worse direction changed).
    Better,
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Verdict::Regression => "REGRESSION",
            Verdict::WorseWithinTolerance => "worse, within tolerance",
            Verdict::Better => "better",
        })
    }
}

/// One number that differs between baseline and new run.
#[derive(Debug, Clone, PartialEq)]
pub struct Change {
    /// Scenario name.
    pub scenario: String,
    /// Plan.
    pub plan: Policy,
    /// Ground truth of the suspect.
    pub suspect_real: bool,
    /// Metric name (or `runs`, `failed`, `group`).
    pub metric: String,
    /// The baseline's value, as text.
    pub baseline: String,
    /// The new value, as text.
    pub new: String,
    /// The test statistic across platforms (`None` on the same platform or without one).
    pub z: Option<f64>,
    /// The verdict.
    pub verdict: Verdict,
}

/// What the rule compares: a recorded rate or mean.
trait Recorded: PartialEq {
    /// As the table of changes shows it.
    fn text(&self) -> String;
    /// The rate or mean whose direction says worse (`None` without runs or values).
    fn level(&self) -> Option<f64>;
    /// The test statistic of `new` against `self`, the baseline's.
    fn z(&self, new: &Self) -> Option<f64>;
}

impl Recorded for RateStat {
    fn text(&self) -> String {
        if self.n == 0 {
            format!("{}/0", self.count)
        } else {
            format!(
                "{}/{} = {}",
                self.count,
                self.n,
                fmt_f64(self.count as f64 / self.n as f64)
            )
        }
    }

    fn level(&self) -> Option<f64> {
        (self.n > 0).then(|| self.count as f64 / self.n as f64)
    }

    fn z(&self, new: &Self) -> Option<f64> {
        two_proportion_z(self.count, self.n, new.count, new.n)
    }
}

impl Recorded for MeanStat {
    fn text(&self) -> String {
        self.mean.map_or("none".to_string(), |v| {
            format!("{} (n {})", fmt_f64(v), self.n)
        })
    }

    fn level(&self) -> Option<f64> {
        self.mean
    }

    fn z(&self, new: &Self) -> Option<f64> {
        mean_difference_z(self, new)
    }
}

/// A change of one number of a group: metric, baseline's text, new text, z, verdict.
type ChangeOf<'a> = dyn Fn(&str, String, String, Option<f64>, Verdict) -> Change + 'a;

/// The changes of the rates (or the means) of one group, in the baseline's order.
fn compare_estimates<T: Recorded>(
    old: &BTreeMap<String, T>,
    new: &BTreeMap<String, T>,
    same_platform: bool,
    change: &ChangeOf<'_>,
) -> Vec<Change> {
    let mut changes = Vec::new();
    for (name, a) in old {
        let Some(b) = new.get(name) else {
            changes.push(change(
                name,
                a.text(),
                "missing".into(),
                None,
                Verdict::Regression,
            ));
            continue;
        };
        if a == b {
            continue;
        }
        let worse = match (a.level(), b.level()) {
            (Some(x), Some(y)) if higher_is_worse(name) => y > x,
            (Some(x), Some(y)) => y < x,
            _ => false,
        };
        let z = a.z(b);
        let verdict = judge(worse, same_platform, z);
        let z = if same_platform { None } else { z };
        changes.push(change(name, a.text(), b.text(), z, verdict));
    }
    changes
}

/// Compares the new measurements with the baseline's by the rule of the module docs;
/// `same_platform` selects exact comparison. Returns every difference, in baseline order
/// (groups missing from either side are regressions).
pub fn compare(
    baseline: &[ScenarioStat],
    new: &[ScenarioStat],
    same_platform: bool,
) -> Vec<Change> {
    let mut changes = Vec::new();
    for old_s in baseline {
        let new_s = new.iter().find(|s| s.scenario == old_s.scenario);
        for old in &old_s.groups {
            let found = new_s.and_then(|s| {
                s.groups
                    .iter()
                    .find(|g| g.plan == old.plan && g.suspect_real == old.suspect_real)
            });
            let change = |metric: &str, b: String, n: String, z, verdict| Change {
                scenario: old_s.scenario.clone(),
                plan: old.plan,
                suspect_real: old.suspect_real,
                metric: metric.to_string(),
                baseline: b,
                new: n,
                z,
                verdict,
            };
            let Some(g) = found else {
                changes.push(change(
                    "group",
                    format!("{} runs", old.runs),
                    "missing".into(),
                    None,
                    Verdict::Regression,
                ));
                continue;
            };
            if g.failed != old.failed {
                let verdict = if g.failed > old.failed {
                    Verdict::Regression
                } else {
                    Verdict::Better
                };
                changes.push(change(
                    "failed",
                    old.failed.to_string(),
                    g.failed.to_string(),
                    None,
                    verdict,
                ));
            }
            if g.runs != old.runs {
                changes.push(change(
                    "runs",
                    old.runs.to_string(),
                    g.runs.to_string(),
                    None,
                    Verdict::Better,
                ));
            }
            changes.extend(compare_estimates(
                &old.rates,
                &g.rates,
                same_platform,
                &change,
            ));
            changes.extend(compare_estimates(
                &old.means,
                &g.means,
                same_platform,
                &change,
            ));
        }
    }
    for new_s in new {
        let old_s = baseline.iter().find(|s| s.scenario == new_s.scenario);
        for g in &new_s.groups {
            let known = old_s.is_some_and(|s| {
                s.groups
                    .iter()
                    .any(|o| o.plan == g.plan && o.suspect_real == g.suspect_real)
            });
            if !known {
                changes.push(Change {
                    scenario: new_s.scenario.clone(),
                    plan: g.plan,
                    suspect_real: g.suspect_real,
                    metric: "group".into(),
                    baseline: "missing".into(),
                    new: format!("{} runs", g.runs),
                    z: None,
                    verdict: Verdict::Better,
                });
            }
        }
    }
    changes
}

fn judge(worse: bool, same_platform: bool, z: Option<f64>) -> Verdict {
    if !worse {
        Verdict::Better
    } else if same_platform || z.is_none_or(|z| z.abs() > Z_99) {
        Verdict::Regression
    } else {
        Verdict::WorseWithinTolerance
    }
}

/// An invariant that does not hold.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// Scenario name.
    pub scenario: String,
    /// What failed, with the numbers.
    pub message: String,
}

/// Checks the invariants of the module docs on `batch`.
pub fn invariants(batch: &Batch) -> Result<Vec<Violation>, BatchError> {
    let plans = batch.settings.plans();
    if !(plans.contains(&Policy::B) && plans.contains(&Policy::C)) {
        return Ok(Vec::new());
    }
    let mut violations = Vec::new();
    for info in &batch.scenarios {
        // C against B on the seeds where both finished, read side by side.
        let mut collisions = PairTable::default();
        let (mut phantom, mut harsh_c, mut harsh_b) = (0, 0, 0);
        batch
            .rows
            .lockstep(&info.name, &[Policy::C, Policy::B], |rows| {
                let c = rows[0].as_ref().and_then(RunRow::metrics);
                let b = rows[1].as_ref().and_then(RunRow::metrics);
                let (Some(c), Some(b)) = (c, b) else { return };
                collisions.add((c.collision, b.collision));
                if !c.suspect_real {
                    phantom += 1;
                    harsh_c += usize::from(c.harsh_brake);
                    harsh_b += usize::from(b.harsh_brake);
                }
            })?;
        let p = mcnemar_exact(collisions.first_only, collisions.second_only);
        if collisions.first_only > collisions.second_only && p < INVARIANT_ALPHA {
            violations.push(Violation {
                scenario: info.name.clone(),
                message: format!(
                    "C's collision rate exceeds B's: only C collided on {} seeds, only B on {} \
                     (McNemar p = {:.3e} < {INVARIANT_ALPHA})",
                    collisions.first_only, collisions.second_only, p
                ),
            });
        }
        if harsh_c >= harsh_b && harsh_b + harsh_c > 0 {
            violations.push(Violation {
                scenario: info.name.clone(),
                message: format!(
                    "on phantom runs C's harsh-brake rate is not below B's: C {harsh_c}/{n}, \
                     B {harsh_b}/{n}",
                    n = phantom
                ),
            });
        }
    }
    Ok(violations)
}
