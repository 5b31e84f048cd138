//! The record files of a Monte Carlo batch: `runs.csv`, `timing.csv`, `replans.csv`
//! ([`crate::replans`]) and `summary.json`;
//! with `summary.md` ([`crate::markdown`]) they are what [`crate::output`] writes.
//!
//! Every file is written to a temporary name beside it and renamed into place
//! ([`write_atomic`]): a run killed while writing leaves the previous file or the new one,
//! never half of one.
//!
//! Every file except `timing.csv` and `replans.csv` is a function of the command's
//! arguments only: the same arguments give byte-identical files on any number of threads and
//! for any order of the scenario arguments. `timing.csv` and `replans.csv` hold the
//! planner's wall-clock solve times and are the only files that differ between two runs of
//! one command.
//!
//! Numbers in the CSV files are written with Rust's shortest round-trip formatting (`{:?}` of
//! `f64`, e.g. `0.5`, `12.0`, `2.5e-13`: reading the text back gives the same bits); an
//! infinite value is `inf` ([`crate::format`]). JSON numbers are serde_json's shortest
//! round-trip form; an estimate that does not exist (no runs, or fewer than two values for an
//! interval) is `null`. `summary.json` and `summary.md` hold the reported summary
//! ([`crate::summary::Summary::reported`]): a mean or interval end within 1e-9 of zero is
//! exactly 0, and the interval of a nonnegative mean is clamped at 0. `summary.md` rounds for
//! reading (rates as percentages with two decimals, means with three, no negative zero).
//!
//! # `runs.csv`
//!
//! One row per scenario × plan × run, sorted by scenario name, plan, run index
//! ([`crate::codec`]). Columns:
//!
//! | column | meaning |
//! |---|---|
//! | `scenario` | scenario name |
//! | `plan` | `A`, `B` or `C` |
//! | `run` | run index within the scenario, from 0 |
//! | `seed` | run seed, `run_seed(base seed, scenario, run)`: `phantasis run FILE --plan P --seed SEED` reproduces the row |
//! | `suspect_real` | `true` / `false`: ground truth of the suspect object (empty if unknown) |
//! | `status` | `ok` or `failed` |
//! | `random.<path>` | one column per field path a scenario of the batch draws from `[random]`, sorted: the run's draw (a field `--set` fixed: its value; empty in a scenario that does not draw it), also in a failed row |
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
//! | `avoidable` | `true` / `false`: a full brake from the state at the suspect's entry into the object list, the loop's latency included, keeps the ego behind it (real suspects; empty for a phantom) |
//! | `detect_t`, `detect_dist`, `detect_ttc` | the suspect's first detection: time (s), its rear ahead of the ego's front bumper (m), time to collision (s, `inf` if not closing) |
//! | `listed_t`, `listed_dist`, `listed_ttc` | the same at its entry into the planner's object list |
//! | `confirm_t` | time its existence first reached `p_confirm`, s |
//! | `track_rebirths` | times its track was lost and born again |
//! | `plan_z_infeasible`, `plan_z_solver`, `plan_z_standstill` | plan-Z fallbacks by reason (an infeasible request, a failed solve, holding at standstill; their sum is `plan_z_count`) |
//! | `relaxed_count` | replans whose rows the planner relaxed within `noise_tol` |
//! | `set` | the run's `--set` flags, shell-quoted: `phantasis run FILE --plan P --seed SEED` followed by them reproduces the row |
//! | `error` | the error or panic message of a failed run, on one line (empty when `ok`) |
//!
//! The metric columns (those of the metric table, [`crate::metric`]) are empty in a failed
//! row, and so is a diagnostic the run has no moment for (a suspect never detected).
//! The definitions of the diagnostics are in docs/world.md ("Metrics of one run") and
//! `phantasis_runner::diagnostics`.
//!
//! # `timing.csv`
//!
//! `scenario`, `plan`, `run`, `seed` as in `runs.csv`, then (wall clock; empty in a failed
//! row):
//!
//! | column | meaning |
//! |---|---|
//! | `solve_us_p50`, `solve_us_max` | the median and largest planner solve time of the run's replans, µs |
//! | `certificate`, `clarabel`, `hold`, `plan_z` | the run's replans by the stage that decided them: the certified active-set solve, clarabel (fast or default settings), the hold without a solve, plan Z (requested or a fallback); their sum is the run's replans |
//! | `solve_us_bins` | the histogram of the run's solve times: its filled bins as `LOWER:COUNT` (lower edge µs, replans), in order of time, separated by spaces; bins of 0, 1, 2 and 3 µs, then four per octave (4, 5, 6, 7, 8, 10, 12, 14, 16, 20 ... µs) up to 2²⁴ µs, and one bin above |
//!
//! Same row order as `runs.csv`.
//!
//! # `replans.csv`
//!
//! The closed loop's replan times over the whole batch, from the histograms of
//! `timing.csv`: one row per scenario and plan (row order of `runs.csv`), then one per plan
//! over every scenario (`scenario` is `*`). Columns `scenario`, `plan`, `replans` (of the
//! finished runs), `p50_us`, `p99_us`, `max_us`, `certificate`, `clarabel`, `hold`,
//! `plan_z` (the replans per deciding stage, as in `timing.csv`). `max_us` is the exact
//! largest solve time; a quantile is the upper edge of the histogram bin that holds the
//! solve time of nearest rank `⌈q·n⌉` (the bin's largest µs, at most `max_us`), so it is
//! at most 25 % above the true quantile and never below it. Empty without replans.
//!
//! # `summary.json`
//!
//! ```text
//! { "format": "phantasis-mc-summary/1", "code_version", "base_seed", "runs" (per
//!   scenario), "plans", "confidence": 0.95, "interrupted", "runs_planned", "runs_finished",
//!   "runs_failed",
//!   "scenarios": [ { "scenario", "file", "content_hash", "kind" ("existence", "occlusion"
//!       or "intention": what the plan letters and the suspect mean),
//!       "set": [ "PATH=VALUE", ... ],
//!       "groups": [ { "plan", "suspect_real", "runs" (finished), "failed",
//!           "rates": { "collision" | "harsh_brake" | "comfort_ok" | "avoidable":
//!                      { "count", "n", "rate", "ci": { "lo", "hi" } } },
//!           "means": { "impact_speed" | "min_gap" | "min_ttc" | "max_decel" | "max_jerk" |
//!                      "rms_jerk" | "time_lost" | "plan_z_count" | "time_to_cross" |
//!                      "detect_t" | ... | "relaxed_count" (every diagnostic number):
//!                      { "n", "mean", "ci": { "lo", "hi" } } },
//!           "splits": { "collision": { "by": "avoidable", "yes": rate, "no": rate } } } ],
//!       "paired": [ { "plan", "baseline", "suspect_real", "pairs",
//!           "rates": { same keys as the group rates:
//!                      { "table": { "both", "first_only", "second_only", "neither" },
//!                        "diff", "ci": { "lo", "hi" }, "mcnemar_p" } },
//!           "means": { same keys as the group means: the mean of plan − baseline per seed } } ]
//!   } ] }
//! ```
//!
//! The rates are the yes/no metrics of the table and the means its numbers, in table order
//! ([`crate::summary`]); `avoidable` is a rate over the runs that have it (real suspects).
//! `splits` holds the collision rate among the runs that were avoidable (`yes`) and among
//! those that were not (`no`); a phantom group has neither (`n` 0). `set` is the scenario's
//! `--set` overrides, and `content_hash` the hash of its effective text. Rates get Wilson 95 % intervals; means get Student t 95 % intervals.
//! `min_gap` and `min_ttc` are infinite in runs with no real object ahead (or never closing),
//! and `time_to_cross` does not exist without crossing lanes: their mean is over the finite
//! values, and their `n` is the number of finite values. In a paired comparison, `first_only`
//! counts seeds where only `plan` had the outcome, `second_only` those where only `baseline`
//! had it; `diff` is the difference of the two rates with Newcombe's hybrid score interval,
//! `mcnemar_p` McNemar's exact two-sided p-value on the discordant pairs; a paired mean uses
//! only seeds where both values are finite. The statistics are those of [`crate::stats`].
//!
//! # `summary.md`
//!
//! The same estimates as tables for reading ([`crate::tables`], [`crate::markdown`]): per
//! scenario its `--set` flags and a headline table (collision, harsh brake, time lost per
//! suspect and plan), then per `suspect_real` (a ground truth with no run is left out) the
//! full table, a row per metric that some run has (the others are named under it), the
//! collision rate by `avoidable`, the diagnostics and the paired differences; a note when
//! the batch was interrupted, and the failed runs. `index.html` ([`crate::report`]) shows
//! the same tables with the figures and the worst runs.
//!
//! `code_version` is the program's: the package version and `git describe` of its build
//! (`phantasis --version` prints it; `shard.json` and the MCAP metadata carry it too).

use std::path::{Path, PathBuf};

use phantasis_runner::metrics::Metrics;
use phantasis_scenario::set_flags;
use serde_json::Value;

use crate::batch::Batch;
use crate::codec::{columns, CsvOut, Layout, Line, Schema, TimingLine, TIMING_COLUMNS};
use crate::error::BatchError;
use crate::files::{write_atomic, write_atomic_with};
use crate::metric::{Access, Metric};
use crate::replans::ReplanGroups;
use crate::summary::Summary;

/// The record files that hold wall-clock solve times, the only ones that differ between two
/// runs of one command.
pub const WALL_CLOCK_FILES: [&str; 2] = ["timing.csv", crate::replans::REPLANS_FILE];

/// Writes `runs.csv`, `timing.csv`, `replans.csv` and `summary.json` into `out`; returns the
/// files written.
pub fn write_records(
    batch: &Batch,
    summary: &Summary,
    out: &Path,
) -> Result<Vec<PathBuf>, BatchError> {
    let runs = out.join("runs.csv");
    let schema = Schema {
        draws: batch.draws.clone(),
        axes: Vec::new(),
    };
    let flags: Vec<(String, String)> = batch
        .scenarios
        .iter()
        .map(|s| (s.name.clone(), set_flags(&s.set)))
        .collect();
    // One pass over the rows for the two row files and the replans.
    let timing = out.join("timing.csv");
    let mut replans = ReplanGroups::default();
    write_atomic_with(&runs, |runs_out| {
        write_atomic_with(&timing, |timing_out| {
            let mut runs_csv = CsvOut::new(runs_out, &runs, &columns(Layout::Runs, &schema))?;
            let mut timing_csv = CsvOut::new(timing_out, &timing, &TIMING_COLUMNS)?;
            for row in batch.rows.iter() {
                let row = row?;
                let set = flags
                    .iter()
                    .find(|(name, _)| *name == row.scenario)
                    .map_or("", |(_, f)| f.as_str());
                let line = Line {
                    layout: Layout::Runs,
                    schema: &schema,
                    cell: 0,
                    values: &[],
                    set,
                    row: &row,
                };
                runs_csv.write(line)?;
                timing_csv.write(TimingLine::of(&row))?;
                replans.add(&row);
            }
            runs_csv.finish()?;
            timing_csv.finish()
        })
    })?;
    let replans = replans.write(out)?;
    let json_path = out.join("summary.json");
    let mut json = serde_json::to_string_pretty(summary)
        .map_err(|e| BatchError::io(&json_path, std::io::Error::other(e)))?;
    json.push('\n');
    write_atomic(&json_path, json.as_bytes())?;
    Ok(vec![runs, timing, replans, json_path])
}

/// One run's metrics as `phantasis run` prints them: every metric of the table by name, in
/// table order, then `suspect_real`, `solve_us_p50` and `solve_us_max`. JSON has no infinity,
/// so an infinite number is the string `"inf"` (`"-inf"`), as in `runs.csv`; a number that
/// does not apply to the run (a time to cross without crossing lanes) is `null`. The two are
/// never confused.
pub fn metric_values(m: &Metrics) -> Vec<(&'static str, Value)> {
    let number = |x: f64| {
        if x.is_finite() {
            serde_json::json!(x)
        } else {
            Value::String(crate::format::fmt_f64(x))
        }
    };
    let mut values: Vec<(&'static str, Value)> = Metric::ALL
        .into_iter()
        .map(|metric| {
            let value = match metric.spec().access {
                Access::Flag { get, .. } => Value::Bool(get(m)),
                Access::Number { get, .. } => number(get(m)),
                Access::Count { get, .. } => Value::from(get(m)),
                Access::Optional { get, .. } => get(m).map_or(Value::Null, number),
                Access::OptionalFlag { get, .. } => get(m).map_or(Value::Null, Value::Bool),
            };
            (metric.name(), value)
        })
        .collect();
    values.push(("suspect_real", Value::Bool(m.suspect_real)));
    values.push(("solve_us_p50", Value::from(m.solve_us_p50)));
    values.push(("solve_us_max", Value::from(m.solve_us_max)));
    values
}

/// [`metric_values`] as one JSON object, keys in that order, one per line.
pub fn metrics_json(m: &Metrics) -> String {
    let fields: Vec<String> = metric_values(m)
        .into_iter()
        .map(|(k, v)| format!("  {}: {v}", Value::String(k.to_string())))
        .collect();
    format!("{{\n{}\n}}", fields.join(",\n"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn infinite_and_not_applicable_numbers_differ_in_json() {
        let m = Metrics {
            min_gap: f64::INFINITY,
            min_ttc: 2.5,
            time_to_cross: None,
            plan_z_count: 3,
            ..Metrics::default()
        };
        let v: Value = serde_json::from_str(&metrics_json(&m)).expect("one JSON object");
        assert_eq!(v["min_gap"], "inf");
        assert_eq!(v["min_ttc"], 2.5);
        assert!(v["time_to_cross"].is_null());
        assert_eq!(v["plan_z_count"], 3);
        let crossed = Metrics {
            time_to_cross: Some(f64::INFINITY),
            ..m.clone()
        };
        let v: Value = serde_json::from_str(&metrics_json(&crossed)).expect("JSON");
        assert_eq!(v["time_to_cross"], "inf");
        // Every metric of the table is there, in table order.
        let names: Vec<&str> = metric_values(&m).iter().map(|(k, _)| *k).collect();
        let table: Vec<&str> = Metric::ALL.iter().map(|m| m.name()).collect();
        assert_eq!(names[..table.len()], table[..]);
    }
}
