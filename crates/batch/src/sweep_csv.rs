//! `sweep.csv`: one row per cell × plan, cells in grid order (the first axis slowest, each
//! axis in its order), plans in order.
//!
//! Columns `scenario`, `plan`, one column per axis named by its field path (`sensor.tp`,
//! `planner.weighting`: the cell's value, a string without its quotes), `runs` (asked for),
//! `failed`, then for each of the run sets `all`, `phantom` (suspect is a ghost) and `real`
//! (suspect is real):
//!
//! - `<set>_n` (finished runs); each swept rate of the metric table (`collision`,
//!   `harsh_brake`, `comfort_ok`) as `<set>_<metric>_count`, the rate, `_lo` and `_hi`
//!   (Wilson 95 %); and each swept mean (`max_decel` in m/s², `time_lost` in s) as the mean,
//!   `_lo` and `_hi` (Student t 95 %);
//! - for each plan `Q` but the last, the row's plan minus `Q` on the seeds where both
//!   finished (filled in the rows of the plans after `Q`: C − A and C − B in C's row, B − A
//!   in B's): `<set>_pairs_minus_Q`, each swept rate's difference `<set>_<metric>_minus_Q`
//!   with `_lo` and `_hi` (Newcombe's hybrid score 95 %, as `summary.json`'s paired rates),
//!   each swept mean's mean per-seed difference with `_lo` and `_hi` (Student t 95 %).
//!
//! Numbers are shortest round-trip text ([`crate::format`]); an estimate that does not exist
//! (or a difference to a later plan) is empty.

use std::path::Path;

use phantasis_model::Policy;

use crate::codec::csv_bytes;
use crate::error::BatchError;
use crate::format::fmt_opt;
use crate::metric::Metric;
use crate::stats::{Interval, Mean};
use crate::sweep::{CellRow, Sweep, SETS};

fn swept(rate: bool) -> impl Iterator<Item = Metric> {
    Metric::ALL
        .into_iter()
        .filter(move |m| m.spec().swept && m.is_rate() == rate)
}

/// The plans of `sweep` that another is compared with: all but the last.
fn baselines(sweep: &Sweep) -> &[Policy] {
    let plans = sweep.settings.plans();
    &plans[..plans.len().saturating_sub(1)]
}

/// Column names of `sweep.csv`, in order.
pub fn csv_columns(sweep: &Sweep) -> Vec<String> {
    let mut columns: Vec<String> = vec!["scenario".into(), "plan".into()];
    columns.extend(sweep.grid.axes().iter().map(|a| a.path().to_string()));
    columns.extend(["runs".into(), "failed".into()]);
    for (set, _) in SETS {
        columns.push(format!("{set}_n"));
        for rate in swept(true) {
            for suffix in ["_count", "", "_lo", "_hi"] {
                columns.push(format!("{set}_{}{suffix}", rate.name()));
            }
        }
        for mean in swept(false) {
            for suffix in ["", "_lo", "_hi"] {
                columns.push(format!("{set}_{}{suffix}", mean.name()));
            }
        }
        for q in baselines(sweep) {
            columns.push(format!("{set}_pairs_minus_{q}"));
            for metric in swept(true).chain(swept(false)) {
                for suffix in ["", "_lo", "_hi"] {
                    columns.push(format!("{set}_{}_minus_{q}{suffix}", metric.name()));
                }
            }
        }
    }
    columns
}

fn estimate(value: Option<f64>, ci: Option<Interval>) -> [String; 3] {
    [
        fmt_opt(value),
        fmt_opt(ci.map(|i| i.lo)),
        fmt_opt(ci.map(|i| i.hi)),
    ]
}

fn mean(m: Option<&Mean>) -> [String; 3] {
    estimate(m.and_then(|m| m.mean), m.and_then(|m| m.ci))
}

/// The fields of one `sweep.csv` row.
pub fn csv_record(sweep: &Sweep, row: &CellRow) -> Vec<String> {
    let mut record = vec![sweep.scenario.name.clone(), row.plan.to_string()];
    record.extend(sweep.grid.shown(&row.cell));
    record.extend([sweep.settings.runs().to_string(), row.failed.to_string()]);
    for (i, set) in row.sets.iter().enumerate() {
        record.push(set.n.to_string());
        for (_, rate) in set.rates.iter() {
            record.push(rate.count.to_string());
            record.extend(estimate(rate.rate, rate.ci));
        }
        for (_, m) in set.means.iter() {
            record.extend(mean(Some(m)));
        }
        for q in baselines(sweep) {
            let paired = row.minus.iter().find(|(b, _)| b == q).map(|(_, p)| &p[i]);
            record.push(paired.map_or(String::new(), |p| p.pairs.to_string()));
            for metric in swept(true) {
                let d = paired.and_then(|p| p.rates.get(metric));
                record.extend(estimate(d.and_then(|d| d.diff), d.and_then(|d| d.ci)));
            }
            for metric in swept(false) {
                record.extend(mean(paired.and_then(|p| p.means.get(metric))));
            }
        }
    }
    record
}

/// The text of `sweep.csv`.
pub fn csv_text(sweep: &Sweep) -> Result<String, BatchError> {
    let columns = csv_columns(sweep);
    let records = sweep.rows.iter().map(|row| csv_record(sweep, row));
    let bytes = csv_bytes(Path::new("sweep.csv"), &columns, records)?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}
