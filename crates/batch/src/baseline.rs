//! The regression gate's baseline: a recorded Monte Carlo configuration and its metrics
//! (`results/baseline.json`), and the fingerprint of the platform it was measured on.
//!
//! A baseline records the configuration (scenario files by path, relative to the baseline's
//! directory, with their content hashes; runs; plans; base seed), the platform it was
//! measured on, and every gated metric of the metric table ([`crate::metric`]) per scenario ×
//! plan × ground truth of the suspect: the rates `collision`, `harsh_brake`, `comfort_ok`
//! (count and n) and the means `impact_speed`, `min_gap`, `min_ttc`, `max_decel`,
//! `max_jerk`, `rms_jerk`, `time_lost`, `plan_z_count` (n, mean, sample standard deviation;
//! over finite values, as in `summary.json`), plus the runs and failed runs of the group.
//! The rule that compares a new run with it is [`crate::regress`]'s.

use std::collections::BTreeMap;
use std::path::Path;

use phantasis_model::Policy;
use phantasis_runner::seeds::fnv1a64;
use serde::{Deserialize, Serialize};

use crate::batch::Batch;
use crate::error::BatchError;
use crate::files::{create_dir, write_atomic};
use crate::metric::Metric;
use crate::summary::summarize;

/// Identifies the layout of a baseline file.
pub const BASELINE_FORMAT: &str = "phantasis-baseline/1";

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

/// Every gated metric of `batch` ([`Spec::gated`](crate::metric::Spec::gated)), per
/// scenario × plan × ground truth: the groups of its summary ([`summarize`]).
pub fn measure(batch: &Batch) -> Result<Vec<ScenarioStat>, BatchError> {
    let gated = |m: &Metric| m.spec().gated;
    Ok(summarize(batch)?
        .scenarios
        .into_iter()
        .map(|s| ScenarioStat {
            scenario: s.scenario,
            groups: s
                .groups
                .into_iter()
                .map(|g| {
                    let rates = g
                        .rates
                        .iter()
                        .filter(|(m, _)| gated(m))
                        .map(|(m, r)| {
                            (
                                m.name().to_string(),
                                RateStat {
                                    count: r.count,
                                    n: r.n,
                                },
                            )
                        })
                        .collect();
                    let means = g
                        .means
                        .iter()
                        .filter(|(m, _)| gated(m))
                        .map(|(m, x)| {
                            let stat = MeanStat {
                                n: x.n,
                                mean: x.mean,
                                sd: x.sd,
                            };
                            (m.name().to_string(), stat)
                        })
                        .collect();
                    GroupStat {
                        plan: g.plan,
                        suspect_real: g.suspect_real,
                        runs: g.runs,
                        failed: g.failed,
                        rates,
                        means,
                    }
                })
                .collect(),
        })
        .collect())
}

/// Reads a baseline file.
pub fn read_baseline(path: &Path) -> Result<Baseline, BatchError> {
    // A baseline that cannot be read is a bad input (exit 2), not a failed write.
    let text = std::fs::read_to_string(path).map_err(|e| BatchError::Baseline {
        path: path.to_path_buf(),
        message: format!("cannot be read: {e}"),
    })?;
    let baseline: Baseline = serde_json::from_str(&text).map_err(|e| BatchError::Baseline {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    if baseline.format != BASELINE_FORMAT {
        return Err(BatchError::Baseline {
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

/// Writes a baseline atomically (a temporary file in the same directory, then a rename),
/// creating its directory.
pub fn write_baseline(path: &Path, baseline: &Baseline) -> Result<(), BatchError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        create_dir(dir)?;
    }
    write_atomic(path, baseline_text(baseline).as_bytes())
}
