//! The regression gate: a recorded Monte Carlo configuration, its metrics, and the rule that
//! decides whether a new run of it is worse.
//!
//! A baseline (`results/baseline.json`) records the configuration (scenario files by path,
//! relative to the baseline's directory, with their content hashes; runs; plans; base seed),
//! the platform it was measured on, and every metric of the Monte Carlo summary per scenario ×
//! plan × ground truth of the suspect: the rates `collision`, `harsh_brake`, `comfort_ok`
//! (count and n) and the means `impact_speed`, `min_gap`, `min_ttc`, `max_decel`,
//! `max_jerk`, `rms_jerk`, `time_lost`, `plan_z_count` (n, mean, sample standard deviation;
//! over finite values, as in `summary.json`), plus the runs and failed runs of the group.
//!
//! # The rule
//!
//! Each metric has a worse direction: higher is worse for `collision`, `harsh_brake`,
//! `impact_speed`, `max_decel`, `max_jerk`, `rms_jerk`, `time_lost`, `plan_z_count` and
//! `failed`; lower is worse for `comfort_ok`, `min_gap` and `min_ttc`.
//!
//! - **Same platform** (the [`Platform`] fingerprint matches: target and the hash of a fixed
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
use std::path::{Path, PathBuf};

use phantasis_model::Policy;
use serde::{Deserialize, Serialize};

use crate::mc::Batch;
use crate::metrics::Metrics;
use crate::records::fmt_f64;
use crate::seeds::fnv1a64;
use crate::stats::{mcnemar_exact, PairTable};

/// Identifies the layout of a baseline file.
pub const BASELINE_FORMAT: &str = "phantasis-baseline/1";

/// The standard normal 0.995 quantile, `Φ⁻¹(0.995)`: the two-sided 99 % critical value.
pub const Z_99: f64 = 2.575_829_303_548_901;

/// Significance level of the invariants' McNemar test.
pub const INVARIANT_ALPHA: f64 = 0.01;

/// Where a baseline was measured.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Platform {
    /// `arch-os-env` of the build, e.g. `x86_64-linux-gnu`.
    pub target: String,
    /// FNV-1a of the bits of a fixed computation with the transcendental functions the
    /// simulation uses (16 hex digits).
    pub fp_hash: String,
}

/// The fingerprint of this build.
pub fn platform() -> Platform {
    let env = if cfg!(target_env = "gnu") {
        "gnu"
    } else if cfg!(target_env = "musl") {
        "musl"
    } else if cfg!(target_env = "msvc") {
        "msvc"
    } else {
        "none"
    };
    let mut bytes = Vec::new();
    for i in 1..=200 {
        let x = f64::from(i) * 0.173_205_080_756_887_72;
        let y = 1.0 / x;
        for v in [
            x.sin(),
            x.cos(),
            x.tan(),
            x.exp(),
            x.ln(),
            x.atan(),
            y.atan2(x - 10.0),
            x.hypot(y),
            x.powf(1.37),
            x.sqrt(),
            (y - 0.5).asin(),
            x.sinh(),
            x.tanh(),
        ] {
            bytes.extend_from_slice(&v.to_bits().to_le_bytes());
        }
    }
    Platform {
        target: format!("{}-{}-{env}", std::env::consts::ARCH, std::env::consts::OS),
        fp_hash: format!("{:016x}", fnv1a64(&bytes)),
    }
}

/// A scenario of the configuration.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ScenarioRef {
    /// The file, relative to the baseline's directory (`/`-separated).
    pub path: String,
    /// Its `name`.
    pub name: String,
    /// Its content hash ([`phantasis_scenario::Scenario::content_hash`]).
    pub content_hash: String,
}

/// The Monte Carlo a baseline records.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Config {
    /// Scenario files, sorted by name.
    pub scenarios: Vec<ScenarioRef>,
    /// Runs per scenario.
    pub runs: u64,
    /// Plans, in order.
    pub plans: Vec<Policy>,
    /// Base seed.
    pub base_seed: u64,
}

/// A rate's counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RateStat {
    /// Runs with the outcome.
    pub count: u64,
    /// Runs counted.
    pub n: u64,
}

/// A mean's sufficient statistics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeanStat {
    /// Values averaged (finite ones only).
    pub n: u64,
    /// Their mean (`None` without values).
    pub mean: Option<f64>,
    /// Their sample standard deviation, denominator `n - 1` (`None` below two values).
    pub sd: Option<f64>,
}

/// The metrics of one scenario × plan × ground truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupStat {
    /// Plan.
    pub plan: Policy,
    /// Ground truth of the suspect.
    pub suspect_real: bool,
    /// Finished runs.
    pub runs: u64,
    /// Failed runs.
    pub failed: u64,
    /// Rates by metric name.
    pub rates: BTreeMap<String, RateStat>,
    /// Means by metric name.
    pub means: BTreeMap<String, MeanStat>,
}

/// The groups of one scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioStat {
    /// Scenario name.
    pub scenario: String,
    /// Phantom runs first, then real ones, each in plan order.
    pub groups: Vec<GroupStat>,
}

/// A baseline file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    /// [`BASELINE_FORMAT`].
    pub format: String,
    /// Where it was measured.
    pub platform: Platform,
    /// What ran.
    pub config: Config,
    /// What it measured.
    pub scenarios: Vec<ScenarioStat>,
}

/// What can go wrong reading or writing a baseline.
#[derive(Debug, thiserror::Error)]
pub enum RegressError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not a baseline.
    #[error("{path}: not a baseline file: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

type RateGetter = fn(&Metrics) -> bool;
type MeanGetter = fn(&Metrics) -> f64;

/// The rate metrics, by name.
pub const RATES: [(&str, RateGetter); 3] = [
    ("collision", |m| m.collision),
    ("harsh_brake", |m| m.harsh_brake),
    ("comfort_ok", |m| m.comfort_ok),
];

/// The mean metrics, by name.
pub const MEANS: [(&str, MeanGetter); 8] = [
    ("impact_speed", |m| m.impact_speed),
    ("min_gap", |m| m.min_gap),
    ("min_ttc", |m| m.min_ttc),
    ("max_decel", |m| m.max_decel),
    ("max_jerk", |m| m.max_jerk),
    ("rms_jerk", |m| m.rms_jerk),
    ("time_lost", |m| m.time_lost),
    ("plan_z_count", |m| f64::from(m.plan_z_count)),
];

/// Whether a larger value of `metric` is worse (`false`: a smaller one is).
pub fn higher_is_worse(metric: &str) -> bool {
    !matches!(metric, "comfort_ok" | "min_gap" | "min_ttc")
}

/// The mean and sample standard deviation of finite `values`.
fn mean_stat(values: &[f64]) -> MeanStat {
    let n = values.len();
    let mean = (n > 0).then(|| values.iter().sum::<f64>() / n as f64);
    let sd = mean.filter(|_| n >= 2).map(|m| {
        let ss: f64 = values.iter().map(|v| (v - m) * (v - m)).sum();
        (ss / (n - 1) as f64).sqrt()
    });
    MeanStat {
        n: n as u64,
        mean,
        sd,
    }
}

/// Every metric of `batch`, per scenario × plan × ground truth.
pub fn measure(batch: &Batch) -> Vec<ScenarioStat> {
    batch
        .scenarios
        .iter()
        .map(|info| {
            let mut groups = Vec::new();
            for real in [false, true] {
                for &plan in &batch.settings.plans {
                    let rows: Vec<_> = batch
                        .rows
                        .iter()
                        .filter(|r| r.scenario == info.name && r.plan == plan)
                        .filter(|r| r.suspect_real == Some(real))
                        .collect();
                    let done: Vec<&Metrics> = rows.iter().filter_map(|r| r.metrics()).collect();
                    groups.push(GroupStat {
                        plan,
                        suspect_real: real,
                        runs: done.len() as u64,
                        failed: (rows.len() - done.len()) as u64,
                        rates: RATES
                            .iter()
                            .map(|(name, get)| {
                                let count = done.iter().filter(|m| get(m)).count() as u64;
                                let stat = RateStat {
                                    count,
                                    n: done.len() as u64,
                                };
                                (name.to_string(), stat)
                            })
                            .collect(),
                        means: MEANS
                            .iter()
                            .map(|(name, get)| {
                                let values: Vec<f64> = done
                                    .iter()
                                    .map(|m| get(m))
                                    .filter(|v| v.is_finite())
                                    .collect();
                                (name.to_string(), mean_stat(&values))
                            })
                            .collect(),
                    });
                }
            }
            ScenarioStat {
                scenario: info.name.clone(),
                groups,
            }
        })
        .collect()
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

fn rate_text(r: &RateStat) -> String {
    if r.n == 0 {
        format!("{}/0", r.count)
    } else {
        format!(
            "{}/{} = {}",
            r.count,
            r.n,
            fmt_f64(r.count as f64 / r.n as f64)
        )
    }
}

fn mean_text(m: &MeanStat) -> String {
    m.mean.map_or("none".to_string(), |v| {
        format!("{} (n {})", fmt_f64(v), m.n)
    })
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
            for (name, r1) in &old.rates {
                let Some(r2) = g.rates.get(name) else {
                    changes.push(change(
                        name,
                        rate_text(r1),
                        "missing".into(),
                        None,
                        Verdict::Regression,
                    ));
                    continue;
                };
                if r1 == r2 {
                    continue;
                }
                let p = |r: &RateStat| (r.n > 0).then(|| r.count as f64 / r.n as f64);
                let worse = match (p(r1), p(r2)) {
                    (Some(a), Some(b)) if higher_is_worse(name) => b > a,
                    (Some(a), Some(b)) => b < a,
                    _ => false,
                };
                let z = two_proportion_z(r1.count, r1.n, r2.count, r2.n);
                let verdict = judge(worse, same_platform, z);
                let z = if same_platform { None } else { z };
                changes.push(change(name, rate_text(r1), rate_text(r2), z, verdict));
            }
            for (name, m1) in &old.means {
                let Some(m2) = g.means.get(name) else {
                    changes.push(change(
                        name,
                        mean_text(m1),
                        "missing".into(),
                        None,
                        Verdict::Regression,
                    ));
                    continue;
                };
                if m1 == m2 {
                    continue;
                }
                let worse = match (m1.mean, m2.mean) {
                    (Some(a), Some(b)) if higher_is_worse(name) => b > a,
                    (Some(a), Some(b)) => b < a,
                    _ => false,
                };
                let z = mean_difference_z(m1, m2);
                let verdict = judge(worse, same_platform, z);
                let z = if same_platform { None } else { z };
                changes.push(change(name, mean_text(m1), mean_text(m2), z, verdict));
            }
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
pub fn invariants(batch: &Batch) -> Vec<Violation> {
    let plans = &batch.settings.plans;
    if !(plans.contains(&Policy::B) && plans.contains(&Policy::C)) {
        return Vec::new();
    }
    let mut violations = Vec::new();
    for info in &batch.scenarios {
        let runs = |plan: Policy| -> BTreeMap<u64, &Metrics> {
            batch
                .rows
                .iter()
                .filter(|r| r.scenario == info.name && r.plan == plan)
                .filter_map(|r| r.metrics().map(|m| (r.run_index, m)))
                .collect()
        };
        let (b, c) = (runs(Policy::B), runs(Policy::C));
        let pairs: Vec<(&Metrics, &Metrics)> = c
            .iter()
            .filter_map(|(i, mc)| b.get(i).map(|mb| (*mc, *mb)))
            .collect();
        let collisions = PairTable::of(pairs.iter().map(|(c, b)| (c.collision, b.collision)));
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
        let phantom: Vec<_> = pairs.iter().filter(|(c, _)| !c.suspect_real).collect();
        let harsh_c = phantom.iter().filter(|(c, _)| c.harsh_brake).count();
        let harsh_b = phantom.iter().filter(|(_, b)| b.harsh_brake).count();
        if harsh_c >= harsh_b && harsh_b + harsh_c > 0 {
            violations.push(Violation {
                scenario: info.name.clone(),
                message: format!(
                    "on phantom runs C's harsh-brake rate is not below B's: C {harsh_c}/{n}, \
                     B {harsh_b}/{n}",
                    n = phantom.len()
                ),
            });
        }
    }
    violations
}

/// Reads a baseline file.
pub fn read_baseline(path: &Path) -> Result<Baseline, RegressError> {
    let text = std::fs::read_to_string(path).map_err(|source| RegressError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let baseline: Baseline = serde_json::from_str(&text).map_err(|e| RegressError::Format {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    if baseline.format != BASELINE_FORMAT {
        return Err(RegressError::Format {
            path: path.to_path_buf(),
            message: format!("format `{}`, expected `{BASELINE_FORMAT}`", baseline.format),
        });
    }
    Ok(baseline)
}

/// The text of a baseline file (pretty JSON, newline-terminated).
pub fn baseline_text(baseline: &Baseline) -> String {
    let mut text = serde_json::to_string_pretty(baseline).unwrap_or_default();
    text.push('\n');
    text
}

/// `stats` after the JSON round trip a baseline file makes, so that new measurements compare
/// with recorded ones on equal terms.
pub fn round_trip(stats: &[ScenarioStat]) -> Vec<ScenarioStat> {
    serde_json::to_string(stats)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_else(|| stats.to_vec())
}

/// Writes a baseline atomically: a temporary file in the same directory, then a rename.
pub fn write_baseline(path: &Path, baseline: &Baseline) -> Result<(), RegressError> {
    let io = |source| RegressError::Io {
        path: path.to_path_buf(),
        source,
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, baseline_text(baseline)).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}
