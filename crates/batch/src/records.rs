//! The record files of a Monte Carlo batch: `runs.csv`, `timing.csv` and `summary.json`;
//! with `summary.md` ([`crate::markdown`]) they are what [`crate::output`] writes.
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
//! infinite value is `inf` ([`crate::format`]). JSON numbers are serde_json's shortest
//! round-trip form; an estimate that does not exist (no runs, or fewer than two values for an
//! interval) is `null`. `summary.md` rounds for reading (rates as percentages with two
//! decimals, means with three).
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
//! `scenario`, `plan`, `run`, `seed` as in `runs.csv`, then `solve_us_p50` and
//! `solve_us_max`: the median and largest planner solve time of the run, µs (wall clock;
//! empty in a failed row). Same row order as `runs.csv`.
//!
//! # `summary.json`
//!
//! ```text
//! { "format": "phantasis-mc-summary/1", "base_seed", "runs" (per scenario), "plans",
//!   "confidence": 0.95, "interrupted", "runs_planned", "runs_finished", "runs_failed",
//!   "scenarios": [ { "scenario", "file", "content_hash", "set": [ "PATH=VALUE", ... ],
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
//! The same estimates as tables for reading ([`crate::markdown`]), per scenario and
//! `suspect_real` (a ground truth with no run is left out): rates, means, the collision
//! rate by `avoidable`, and the paired differences; the scenario's `--set` flags, a note
//! when the batch was interrupted, and the failed runs.

use std::path::{Path, PathBuf};

use phantasis_scenario::set_flags;

use crate::codec::{columns, csv_bytes, Layout, Line, Schema, TimingLine, TIMING_COLUMNS};
use crate::error::BatchError;
use crate::files::write_atomic;
use crate::row::Batch;
use crate::summary::Summary;

/// Writes `runs.csv`, `timing.csv` and `summary.json` into `out`; returns the files written.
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
    let lines = batch.rows.iter().map(|row| Line {
        layout: Layout::Runs,
        schema: &schema,
        cell: 0,
        values: &[],
        set: flags
            .iter()
            .find(|(name, _)| *name == row.scenario)
            .map_or("", |(_, f)| f.as_str()),
        row,
    });
    write_atomic(
        &runs,
        &csv_bytes(&runs, &columns(Layout::Runs, &schema), lines)?,
    )?;
    let timing = out.join("timing.csv");
    let times = batch.rows.iter().map(TimingLine::of);
    write_atomic(&timing, &csv_bytes(&timing, &TIMING_COLUMNS, times)?)?;
    let json_path = out.join("summary.json");
    let mut json = serde_json::to_string_pretty(summary)
        .map_err(|e| BatchError::io(&json_path, std::io::Error::other(e)))?;
    json.push('\n');
    write_atomic(&json_path, json.as_bytes())?;
    Ok(vec![runs, timing, json_path])
}
