//! The few lines `mc`, `sweep` and `merge` print at their end, after the file list: the
//! headline metrics ([`Metric::HEADLINE`]) per scenario and suspect (or per sweep cell), one
//! column per plan, plain numbers (rates in %, means in their unit); the intervals are in
//! `summary.md` and `index.html`. Lines stay within 80 columns for the three plans.
//!
//! ```text
//!              collision %         harsh brake %       time lost s
//!              A     B     C       A     B     C       A     B     C
//! crosswalk
//!   phantom    0.0   0.0   0.0     27.2  95.5  91.8    0.33  2.95  2.34
//!   real       18.0  0.0   0.0     64.8  98.1  96.3    0.99  4.00  3.08
//! ```

use phantasis_model::Policy;

use crate::estimate::Estimates;
use crate::format::fixed;
use crate::metric::Metric;
use crate::stats::{Mean, Rate};
use crate::summary::Summary;
use crate::sweep::Sweep;
use crate::tables::{truths, NONE};

/// Width of a number's column, characters.
const NUMBER: usize = 6;
/// Indent of a row's label under its scenario, characters.
const LABEL: usize = 13;

/// A rate in % or a mean, plain.
fn number(metric: Metric, rates: &Estimates<Rate>, means: &Estimates<Mean>) -> String {
    if metric.is_rate() {
        rates
            .get(metric)
            .and_then(|r| r.rate)
            .map_or(NONE.to_string(), |r| fixed(100.0 * r, 1))
    } else {
        means
            .get(metric)
            .and_then(|m| m.mean)
            .map_or(NONE.to_string(), |m| fixed(m, 2))
    }
}

/// The two header lines: each headline metric over its plans' columns, then the letters.
fn header(plans: &[Policy]) -> Vec<String> {
    let block = NUMBER * plans.len() + 2;
    let mut names = " ".repeat(LABEL);
    let mut letters = " ".repeat(LABEL);
    for m in Metric::HEADLINE {
        let spec = m.spec();
        let unit = if m.is_rate() { "%" } else { spec.unit };
        names.push_str(&format!("{:<block$}", format!("{} {unit}", spec.short)));
        for p in plans {
            letters.push_str(&format!("{:<NUMBER$}", p.to_string()));
        }
        letters.push_str("  ");
    }
    vec![names.trim_end().to_string(), letters.trim_end().to_string()]
}

/// A row: its label, then per headline metric a number per plan.
fn row(label: &str, cells: impl Fn(Metric) -> Vec<String>) -> String {
    let mut line = format!("{:<LABEL$}", format!("  {label}"));
    for m in Metric::HEADLINE {
        for c in cells(m) {
            line.push_str(&format!("{c:<NUMBER$}"));
        }
        line.push_str("  ");
    }
    line.trim_end().to_string()
}

/// The headline lines of an `mc` batch (its reported summary).
pub fn mc_lines(summary: &Summary) -> Vec<String> {
    let mut lines = header(&summary.plans);
    for s in &summary.scenarios {
        lines.push(s.scenario.clone());
        for real in truths(s) {
            let groups: Vec<_> = s.groups.iter().filter(|g| g.suspect_real == real).collect();
            lines.push(row(s.kind.suspect_short(real), |m| {
                groups
                    .iter()
                    .map(|g| number(m, &g.rates, &g.means))
                    .collect()
            }));
        }
    }
    lines
}

/// The headline lines of a sweep: per cell its label, then a row over all runs.
pub fn sweep_lines(sweep: &Sweep) -> Vec<String> {
    let plans = sweep.settings.plans();
    let mut lines = header(plans);
    for cell in sweep.grid.cells() {
        let rows: Vec<_> = sweep.rows.iter().filter(|r| r.cell == *cell).collect();
        lines.push(sweep.grid.describe(cell));
        lines.push(row("all runs", |m| {
            rows.iter()
                .map(|r| {
                    if m.spec().swept {
                        number(m, &r.all().rates, &r.all().means)
                    } else {
                        NONE.to_string()
                    }
                })
                .collect()
        }));
    }
    lines
}
