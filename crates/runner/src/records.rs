//! The result files of a Monte Carlo batch, and the summaries they hold.
//!
//! Every file is written to a temporary name beside it and renamed into place
//! ([`write_atomic`]): a run killed while writing leaves the previous file or the new one,
//! never half of one.
//!
//! Every file except `timing.csv` is a function of the command's arguments only: the same
//! arguments give byte-identical files on any number of threads and for any order of the
//! scenario arguments. `timing.csv` holds the planner's wall-clock solve times and is the
//! only file that differs between two runs of one command.
//!
//! Numbers in the CSV files are written with Rust's shortest round-trip formatting (`{:?}` of
//! `f64`, e.g. `0.5`, `12.0`, `2.5e-13`: reading the text back gives the same bits); an
//! infinite value is `inf`. JSON
//! numbers are serde_json's shortest round-trip form; an estimate that does not exist (no
//! runs, or fewer than two values for an interval) is `null`. `summary.md` rounds for
//! reading (rates as percentages with two decimals, means with three).
//!
//! # `runs.csv`
//!
//! One row per scenario × plan × run, sorted by scenario name, plan, run index. Columns:
//!
//! | column | meaning |
//! |---|---|
//! | `scenario` | scenario name |
//! | `plan` | `A`, `B` or `C` |
//! | `run` | run index within the scenario, from 0 |
//! | `seed` | run seed, `run_seed(base seed, scenario, run)`: `phantasis run FILE --plan P --seed SEED` reproduces the row |
//! | `suspect_real` | `true` / `false`: ground truth of the suspect object (empty if unknown) |
//! | `status` | `ok` or `failed` |
//! | `collision` | `true` / `false` |
//! | `impact_speed` | relative speed at the first overlap, m/s (0 without collision) |
//! | `min_gap` | smallest bumper-to-bumper gap to a real object ahead in the lane, m (`inf` if none) |
//! | `min_ttc` | smallest time to collision, s (`inf` if never closing) |
//! | `max_decel` | largest deceleration, m/s² (positive) |
//! | `max_jerk` | largest absolute longitudinal jerk, m/s³ |
//! | `rms_jerk` | root mean square longitudinal jerk, m/s³ |
//! | `harsh_brake` | `true` / `false`: a deceleration beyond 4.05 m/s² |
//! | `comfort_ok` | `true` / `false`: all nuPlan comfort bounds held |
//! | `time_lost` | time lost against an unobstructed ego at `v_ref`, s |
//! | `plan_z_count` | replans that fell back to plan Z |
//! | `time_to_cross` | time the ego's rear passed the far edge of the last conflict zone, s (`inf` if never; empty in a scenario without crossing lanes) |
//! | `error` | the error or panic message of a failed run (empty when `ok`) |
//!
//! The metric columns are empty in a failed row.
//!
//! # `timing.csv`
//!
//! `scenario`, `plan`, `run`, `seed` as in `runs.csv`, then `solve_us_p50` and
//! `solve_us_max`: the median and largest planner solve time of the run, µs (wall clock;
//! empty in a failed row). Same row order as `runs.csv`.
//!
//! # `summary.json`
//!
//! ```text
//! { "format": "phantasis-mc-summary/1", "base_seed", "runs" (per scenario), "plans",
//!   "confidence": 0.95, "interrupted", "runs_planned", "runs_finished", "runs_failed",
//!   "scenarios": [ { "scenario", "file", "content_hash",
//!       "groups": [ { "plan", "suspect_real", "runs" (finished), "failed",
//!           "rates": { "collision" | "harsh_brake" | "comfort_ok":
//!                      { "count", "n", "rate", "ci": { "lo", "hi" } } },
//!           "means": { "impact_speed" | "min_gap" | "min_ttc" | "max_decel" | "max_jerk" |
//!                      "rms_jerk" | "time_lost" | "plan_z_count" | "time_to_cross":
//!                      { "n", "mean", "ci": { "lo", "hi" } } } } ],
//!       "paired": [ { "plan", "baseline", "suspect_real", "pairs",
//!           "rates": { "collision" | "harsh_brake" | "comfort_ok":
//!                      { "table": { "both", "first_only", "second_only", "neither" },
//!                        "diff", "ci": { "lo", "hi" }, "mcnemar_p" } },
//!           "means": { same keys as the group means: the mean of plan − baseline per seed } } ]
//!   } ] }
//! ```
//!
//! Groups are one per plan and `suspect_real` (phantom runs first, then real ones, each in
//! plan order); failed runs are counted in `failed` and left out of every estimate. Rates get
//! Wilson 95 % intervals; means get Student t 95 % intervals. `min_gap` and `min_ttc` are
//! infinite in runs with no real object ahead (or never closing): their mean is over the
//! finite values, and their `n` is the number of finite values. Paired comparisons are every
//! later plan minus every earlier one (C − A, C − B, B − A) over the run indices where both
//! finished, split by `suspect_real`: `first_only` counts seeds where only `plan` had the
//! outcome, `second_only` those where only `baseline` had it; `diff` is the difference of the
//! two rates with Newcombe's hybrid score interval, `mcnemar_p` McNemar's exact two-sided
//! p-value on the discordant pairs; a paired mean uses only seeds where both values are
//! finite. The statistics are those of [`crate::stats`].
//!
//! # `summary.md`
//!
//! The same estimates as tables for reading, per scenario and `suspect_real` (a ground truth
//! with no run is left out): rates, means, and the paired differences; a note when the batch
//! was interrupted, and the failed runs.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use phantasis_model::Policy;
use serde::Serialize;

use crate::mc::{Batch, McError, Outcome, RunRow};
use crate::metrics::Metrics;
use crate::stats::{Mean, PairedRate, Rate};

/// Identifies the layout of `summary.json`.
pub const SUMMARY_FORMAT: &str = "phantasis-mc-summary/1";

/// Everything `summary.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// [`SUMMARY_FORMAT`].
    pub format: &'static str,
    /// Base seed of the run seeds.
    pub base_seed: u64,
    /// Runs per scenario asked for.
    pub runs: u64,
    /// Plans compared.
    pub plans: Vec<String>,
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
    /// Hash of the file's bytes.
    pub content_hash: String,
    /// One per plan × `suspect_real`.
    pub groups: Vec<Group>,
    /// Paired differences between plans on the same seeds.
    pub paired: Vec<Paired>,
}

/// The runs of one plan with one ground truth of the suspect.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Group {
    /// Plan.
    pub plan: String,
    /// Ground truth of the suspect.
    pub suspect_real: bool,
    /// Finished runs (the estimates' runs).
    pub runs: u64,
    /// Failed runs (left out of the estimates).
    pub failed: u64,
    /// Rates with Wilson intervals.
    pub rates: Rates<Rate>,
    /// Means with Student t intervals.
    pub means: Means,
}

/// Plan minus baseline on the seeds where both finished.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Paired {
    /// The plan (first).
    pub plan: String,
    /// The baseline (second).
    pub baseline: String,
    /// Ground truth of the suspect.
    pub suspect_real: bool,
    /// Seeds where both finished.
    pub pairs: u64,
    /// Differences of rates, McNemar's exact p.
    pub rates: Rates<PairedRate>,
    /// Means of the per-seed differences.
    pub means: Means,
}

/// The binary outcomes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Rates<T> {
    /// Collision.
    pub collision: T,
    /// Harsh brake (deceleration beyond 4.05 m/s²).
    pub harsh_brake: T,
    /// All comfort bounds held.
    pub comfort_ok: T,
}

/// The averaged metrics (units of [`Metrics`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Means {
    /// Impact speed, m/s (0 without collision).
    pub impact_speed: Mean,
    /// Minimum gap, m (finite values only).
    pub min_gap: Mean,
    /// Minimum time to collision, s (finite values only).
    pub min_ttc: Mean,
    /// Maximum deceleration, m/s².
    pub max_decel: Mean,
    /// Maximum absolute jerk, m/s³.
    pub max_jerk: Mean,
    /// RMS jerk, m/s³.
    pub rms_jerk: Mean,
    /// Time lost, s.
    pub time_lost: Mean,
    /// Plan-Z fallbacks per run.
    pub plan_z_count: Mean,
    /// Time to cross, s (runs that crossed only; `n` 0 without crossing lanes).
    pub time_to_cross: Mean,
}

type Getter = fn(&Metrics) -> f64;

impl Means {
    fn build(mut estimate: impl FnMut(Getter) -> Mean) -> Means {
        Means {
            impact_speed: estimate(|m| m.impact_speed),
            min_gap: estimate(|m| m.min_gap),
            min_ttc: estimate(|m| m.min_ttc),
            max_decel: estimate(|m| m.max_decel),
            max_jerk: estimate(|m| m.max_jerk),
            rms_jerk: estimate(|m| m.rms_jerk),
            time_lost: estimate(|m| m.time_lost),
            plan_z_count: estimate(|m| f64::from(m.plan_z_count)),
            time_to_cross: estimate(|m| m.time_to_cross.unwrap_or(f64::NAN)),
        }
    }
}

impl<T> Rates<T> {
    fn build(mut estimate: impl FnMut(fn(&Metrics) -> bool) -> T) -> Rates<T> {
        Rates {
            collision: estimate(|m| m.collision),
            harsh_brake: estimate(|m| m.harsh_brake),
            comfort_ok: estimate(|m| m.comfort_ok),
        }
    }
}

/// The finished runs of one scenario, plan and ground truth, by run index.
fn finished<'a>(
    rows: &'a [RunRow],
    scenario: &str,
    plan: Policy,
    real: bool,
) -> BTreeMap<u64, &'a Metrics> {
    rows.iter()
        .filter(|r| r.scenario == scenario && r.plan == plan && r.suspect_real == Some(real))
        .filter_map(|r| r.metrics().map(|m| (r.run_index, m)))
        .collect()
}

/// Computes every summary of `batch`.
pub fn summarize(batch: &Batch) -> Summary {
    let plans = &batch.settings.plans;
    let scenarios = batch
        .scenarios
        .iter()
        .map(|info| {
            let mut groups = Vec::new();
            let mut paired = Vec::new();
            for real in [false, true] {
                for &plan in plans {
                    let runs = finished(&batch.rows, &info.name, plan, real);
                    let failed = batch
                        .rows
                        .iter()
                        .filter(|r| r.scenario == info.name && r.plan == plan)
                        .filter(|r| r.suspect_real == Some(real) && r.metrics().is_none())
                        .count() as u64;
                    groups.push(Group {
                        plan: plan.to_string(),
                        suspect_real: real,
                        runs: runs.len() as u64,
                        failed,
                        rates: Rates::build(|get| Rate::of(runs.values().map(|m| get(m)))),
                        means: Means::build(|get| {
                            let values: Vec<f64> = runs
                                .values()
                                .map(|m| get(m))
                                .filter(|v| v.is_finite())
                                .collect();
                            Mean::of(&values)
                        }),
                    });
                }
                for (i, &first) in plans.iter().enumerate().rev() {
                    for &second in &plans[..i] {
                        paired.push(pair(batch, &info.name, first, second, real));
                    }
                }
            }
            ScenarioSummary {
                scenario: info.name.clone(),
                file: info.file.clone(),
                content_hash: info.content_hash.clone(),
                groups,
                paired,
            }
        })
        .collect();
    Summary {
        format: SUMMARY_FORMAT,
        base_seed: batch.settings.base_seed,
        runs: batch.settings.runs,
        plans: plans.iter().map(|p| p.to_string()).collect(),
        confidence: 0.95,
        interrupted: batch.interrupted,
        runs_planned: batch.planned,
        runs_finished: batch.rows.len() as u64,
        runs_failed: batch.failed().count() as u64,
        scenarios,
    }
}

fn pair(batch: &Batch, scenario: &str, first: Policy, second: Policy, real: bool) -> Paired {
    let a = finished(&batch.rows, scenario, first, real);
    let b = finished(&batch.rows, scenario, second, real);
    let pairs: Vec<(&Metrics, &Metrics)> = a
        .iter()
        .filter_map(|(run, x)| b.get(run).map(|y| (*x, *y)))
        .collect();
    Paired {
        plan: first.to_string(),
        baseline: second.to_string(),
        suspect_real: real,
        pairs: pairs.len() as u64,
        rates: Rates::build(|get| PairedRate::of(pairs.iter().map(|(x, y)| (get(x), get(y))))),
        means: Means::build(|get| {
            let diffs: Vec<f64> = pairs
                .iter()
                .map(|(x, y)| (get(x), get(y)))
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(|(x, y)| x - y)
                .collect();
            Mean::of(&diffs)
        }),
    }
}

/// A float as Rust's shortest round-trip text (`{:?}`: `0.5`, `12.0`, `2.5e-13`); `inf`,
/// `-inf` and `NaN` for the others.
pub fn fmt_f64(x: f64) -> String {
    format!("{x:?}")
}

/// Column names of `runs.csv`, in order.
pub const RUNS_COLUMNS: [&str; 19] = [
    "scenario",
    "plan",
    "run",
    "seed",
    "suspect_real",
    "status",
    "collision",
    "impact_speed",
    "min_gap",
    "min_ttc",
    "max_decel",
    "max_jerk",
    "rms_jerk",
    "harsh_brake",
    "comfort_ok",
    "time_lost",
    "plan_z_count",
    "time_to_cross",
    "error",
];

/// Column names of `timing.csv`, in order.
pub const TIMING_COLUMNS: [&str; 6] = [
    "scenario",
    "plan",
    "run",
    "seed",
    "solve_us_p50",
    "solve_us_max",
];

/// The fields of one `runs.csv` row.
pub fn runs_record(row: &RunRow) -> Vec<String> {
    let mut record = vec![
        row.scenario.clone(),
        row.plan.to_string(),
        row.run_index.to_string(),
        row.seed.to_string(),
        row.suspect_real.map_or(String::new(), |r| r.to_string()),
    ];
    match &row.outcome {
        Outcome::Ok(m) => {
            record.push("ok".to_string());
            record.extend([
                m.collision.to_string(),
                fmt_f64(m.impact_speed),
                fmt_f64(m.min_gap),
                fmt_f64(m.min_ttc),
                fmt_f64(m.max_decel),
                fmt_f64(m.max_jerk),
                fmt_f64(m.rms_jerk),
                m.harsh_brake.to_string(),
                m.comfort_ok.to_string(),
                fmt_f64(m.time_lost),
                m.plan_z_count.to_string(),
                m.time_to_cross.map_or(String::new(), fmt_f64),
                String::new(),
            ]);
        }
        Outcome::Failed(message) => {
            record.push("failed".to_string());
            record.extend(std::iter::repeat_n(String::new(), 12));
            record.push(message.replace(['\n', '\r'], " "));
        }
    }
    record
}

fn timing_record(row: &RunRow) -> Vec<String> {
    let [p50, max] = timing_fields(row);
    vec![
        row.scenario.clone(),
        row.plan.to_string(),
        row.run_index.to_string(),
        row.seed.to_string(),
        p50,
        max,
    ]
}

fn write_csv<const N: usize>(
    path: &Path,
    columns: [&str; N],
    rows: impl Iterator<Item = Vec<String>>,
) -> Result<(), McError> {
    write_atomic(path, &csv_bytes(path, &columns, rows)?)
}

/// The CSV text of a header and rows.
pub(crate) fn csv_bytes(
    path: &Path,
    columns: &[&str],
    rows: impl Iterator<Item = Vec<String>>,
) -> Result<Vec<u8>, McError> {
    let csv_error = |e: csv::Error| McError::io(path, std::io::Error::other(e.to_string()));
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record(columns).map_err(csv_error)?;
    for record in rows {
        writer.write_record(&record).map_err(csv_error)?;
    }
    writer
        .into_inner()
        .map_err(|e| McError::io(path, std::io::Error::other(e.to_string())))
}

/// Writes `bytes` to `path` through a temporary file beside it (`<name>.tmp`) and a rename,
/// so a reader (or a run killed while writing) never sees a half-written file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), McError> {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".tmp");
    let tmp = path.with_file_name(name);
    std::fs::write(&tmp, bytes).map_err(|e| McError::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| McError::io(path, e))
}

/// Reads back the fields of one `runs.csv` row ([`RUNS_COLUMNS`], in order) with the solve
/// times of its `timing.csv` row; the inverse of [`runs_record`] for rows whose error message
/// holds no line break. The error says which field is malformed.
pub fn parse_runs_record(
    fields: &[&str],
    solve_us: (Option<u64>, Option<u64>),
) -> Result<RunRow, String> {
    if fields.len() != RUNS_COLUMNS.len() {
        return Err(format!(
            "{} fields, expected {}",
            fields.len(),
            RUNS_COLUMNS.len()
        ));
    }
    let field = |i: usize| fields[i];
    let bad = |i: usize| format!("{} `{}` is malformed", RUNS_COLUMNS[i], fields[i]);
    let int = |i: usize| field(i).parse::<u64>().map_err(|_| bad(i));
    let float = |i: usize| field(i).parse::<f64>().map_err(|_| bad(i));
    let boolean = |i: usize| field(i).parse::<bool>().map_err(|_| bad(i));
    let plan = field(1).parse::<Policy>().map_err(|_| bad(1))?;
    let suspect_real = match field(4) {
        "" => None,
        _ => Some(boolean(4)?),
    };
    let outcome = match field(5) {
        "ok" => {
            let plan_z_count = field(16).parse::<u32>().map_err(|_| bad(16))?;
            let (Some(solve_us_p50), Some(solve_us_max)) = solve_us else {
                return Err("solve times of a finished run are missing".to_string());
            };
            Outcome::Ok(Metrics {
                collision: boolean(6)?,
                impact_speed: float(7)?,
                min_gap: float(8)?,
                min_ttc: float(9)?,
                max_decel: float(10)?,
                max_jerk: float(11)?,
                rms_jerk: float(12)?,
                harsh_brake: boolean(13)?,
                comfort_ok: boolean(14)?,
                time_lost: float(15)?,
                plan_z_count,
                solve_us_p50,
                solve_us_max,
                suspect_real: suspect_real.ok_or_else(|| bad(4))?,
                time_to_cross: match field(17) {
                    "" => None,
                    _ => Some(float(17)?),
                },
            })
        }
        "failed" => Outcome::Failed(field(18).to_string()),
        _ => return Err(bad(5)),
    };
    Ok(RunRow {
        scenario: field(0).to_string(),
        plan,
        run_index: int(2)?,
        seed: int(3)?,
        suspect_real,
        outcome,
    })
}

/// The solve-time fields of one `timing.csv` row (empty for a failed run).
pub fn timing_fields(row: &RunRow) -> [String; 2] {
    row.metrics().map_or([String::new(), String::new()], |m| {
        [m.solve_us_p50.to_string(), m.solve_us_max.to_string()]
    })
}

/// Parses the solve-time fields written by [`timing_fields`].
pub fn parse_timing_fields(p50: &str, max: &str) -> Result<(Option<u64>, Option<u64>), String> {
    let one = |name: &str, text: &str| match text {
        "" => Ok(None),
        t => t
            .parse::<u64>()
            .map(Some)
            .map_err(|_| format!("{name} `{t}` is malformed")),
    };
    Ok((one("solve_us_p50", p50)?, one("solve_us_max", max)?))
}

/// Writes `runs.csv`, `timing.csv`, `summary.json` and `summary.md` into `out`.
pub fn write_records(
    batch: &Batch,
    summary: &Summary,
    out: &Path,
) -> Result<Vec<PathBuf>, McError> {
    let runs = out.join("runs.csv");
    write_csv(&runs, RUNS_COLUMNS, batch.rows.iter().map(runs_record))?;
    let timing = out.join("timing.csv");
    write_csv(
        &timing,
        TIMING_COLUMNS,
        batch.rows.iter().map(timing_record),
    )?;
    let json_path = out.join("summary.json");
    let mut json = serde_json::to_string_pretty(summary)
        .map_err(|e| McError::io(&json_path, std::io::Error::other(e)))?;
    json.push('\n');
    write_atomic(&json_path, json.as_bytes())?;
    let md_path = out.join("summary.md");
    write_atomic(&md_path, markdown(batch, summary).as_bytes())?;
    Ok(vec![runs, timing, json_path, md_path])
}

fn pct(rate: &Rate) -> String {
    match (rate.rate, rate.ci) {
        (Some(r), Some(ci)) => format!(
            "{:.2} % [{:.2}, {:.2}]",
            100.0 * r,
            100.0 * ci.lo,
            100.0 * ci.hi
        ),
        _ => "–".to_string(),
    }
}

fn mean(m: &Mean) -> String {
    match (m.mean, m.ci) {
        (Some(x), Some(ci)) => format!("{x:.3} [{:.3}, {:.3}]", ci.lo, ci.hi),
        (Some(x), None) => format!("{x:.3}"),
        _ => "–".to_string(),
    }
}

fn finite_mean(m: &Mean, runs: u64) -> String {
    format!("{} ({}/{runs})", mean(m), m.n)
}

fn paired_pct(p: &PairedRate) -> String {
    let p_value = if p.mcnemar_p < 1e-3 {
        format!("{:.1e}", p.mcnemar_p)
    } else {
        format!("{:.3}", p.mcnemar_p)
    };
    match (p.diff, p.ci) {
        (Some(d), Some(ci)) => format!(
            "{:+.2} pp [{:+.2}, {:+.2}], p = {p_value}",
            100.0 * d,
            100.0 * ci.lo,
            100.0 * ci.hi
        ),
        _ => "–".to_string(),
    }
}

fn signed_mean(m: &Mean) -> String {
    match (m.mean, m.ci) {
        (Some(x), Some(ci)) => format!("{x:+.3} [{:+.3}, {:+.3}]", ci.lo, ci.hi),
        (Some(x), None) => format!("{x:+.3}"),
        _ => "–".to_string(),
    }
}

/// The text of `summary.md`.
pub fn markdown(batch: &Batch, summary: &Summary) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Monte Carlo comparison of plans {}\n",
        summary.plans.join(", ")
    );
    let _ = writeln!(
        md,
        "{} runs per scenario, base seed {}; {} of {} runs finished, {} failed. \
         Intervals are 95 %: Wilson for rates, Student t for means, Newcombe's hybrid score \
         for paired rate differences (pp: percentage points), with McNemar's exact p on the \
         discordant pairs. `phantasis run FILE --plan P --seed SEED` reproduces any row of \
         `runs.csv`; `timing.csv` (wall-clock solve times) is the only file that differs \
         between two runs of this command.\n",
        summary.runs,
        summary.base_seed,
        summary.runs_finished,
        summary.runs_planned,
        summary.runs_failed
    );
    if summary.interrupted {
        let _ = writeln!(
            md,
            "**Interrupted:** the batch was stopped before every run was done; the estimates \
             cover the {} runs that finished.\n",
            summary.runs_finished
        );
    }
    for s in &summary.scenarios {
        let _ = writeln!(
            md,
            "## {} (`{}`, hash {})\n",
            s.scenario, s.file, s.content_hash
        );
        for real in [false, true] {
            let occurs = s
                .groups
                .iter()
                .any(|g| g.suspect_real == real && g.runs + g.failed > 0);
            if !occurs {
                continue;
            }
            let truth = if real {
                "real suspect"
            } else {
                "phantom suspect"
            };
            let _ = writeln!(md, "### Runs with a {truth}\n");
            let _ = writeln!(
                md,
                "| plan | runs | collision | harsh brake | comfort ok | max decel m/s² | \
                 time lost s | impact speed m/s | max jerk m/s³ | rms jerk m/s³ | \
                 min gap m (finite/runs) | min TTC s (finite/runs) | plan Z per run | \
                 time to cross s (crossed/runs) |"
            );
            let _ = writeln!(
                md,
                "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
            );
            for g in s.groups.iter().filter(|g| g.suspect_real == real) {
                let failed = if g.failed > 0 {
                    format!(" (+{} failed)", g.failed)
                } else {
                    String::new()
                };
                let _ = writeln!(
                    md,
                    "| {} | {}{failed} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    g.plan,
                    g.runs,
                    pct(&g.rates.collision),
                    pct(&g.rates.harsh_brake),
                    pct(&g.rates.comfort_ok),
                    mean(&g.means.max_decel),
                    mean(&g.means.time_lost),
                    mean(&g.means.impact_speed),
                    mean(&g.means.max_jerk),
                    mean(&g.means.rms_jerk),
                    finite_mean(&g.means.min_gap, g.runs),
                    finite_mean(&g.means.min_ttc, g.runs),
                    mean(&g.means.plan_z_count),
                    finite_mean(&g.means.time_to_cross, g.runs),
                );
            }
            let paired: Vec<&Paired> = s.paired.iter().filter(|p| p.suspect_real == real).collect();
            if !paired.is_empty() {
                let _ = writeln!(
                    md,
                    "\nPaired on the same seeds ({truth}):\n\n\
                     | difference | pairs | Δ collision | Δ harsh brake | Δ comfort ok | \
                     Δ max decel m/s² | Δ time lost s | Δ impact speed m/s | Δ max jerk m/s³ |"
                );
                let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
                for p in paired {
                    let _ = writeln!(
                        md,
                        "| {} − {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                        p.plan,
                        p.baseline,
                        p.pairs,
                        paired_pct(&p.rates.collision),
                        paired_pct(&p.rates.harsh_brake),
                        paired_pct(&p.rates.comfort_ok),
                        signed_mean(&p.means.max_decel),
                        signed_mean(&p.means.time_lost),
                        signed_mean(&p.means.impact_speed),
                        signed_mean(&p.means.max_jerk),
                    );
                }
            }
            md.push('\n');
        }
    }
    let failed: Vec<&RunRow> = batch.failed().collect();
    if !failed.is_empty() {
        let _ = writeln!(md, "## Failed runs\n");
        let _ = writeln!(md, "| scenario | plan | run | seed | error |");
        let _ = writeln!(md, "|---|---|---|---|---|");
        for r in failed {
            let message = match &r.outcome {
                Outcome::Failed(m) => m.replace('|', "\\|").replace(['\n', '\r'], " "),
                Outcome::Ok(_) => String::new(),
            };
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {message} |",
                r.scenario, r.plan, r.run_index, r.seed
            );
        }
    }
    md
}
