//! The text of `summary.md`: the estimates of [`crate::summary`] as tables for reading, one
//! column per metric in the reading order of the metric table ([`Metric::READING`]), and the
//! split rates of [`SPLITS`].

use std::fmt::Write as _;

use phantasis_scenario::set_flags;

use crate::format::capitalized;
use crate::metric::{Metric, SPLITS};
use crate::row::Batch;
use crate::stats::{Mean, PairedRate, Rate};
use crate::summary::{Group, Paired, Summary};

const NONE: &str = "–";

fn pct(rate: Option<&Rate>) -> String {
    match rate.and_then(|r| r.rate.zip(r.ci)) {
        Some((r, ci)) => format!(
            "{:.2} % [{:.2}, {:.2}]",
            100.0 * r,
            100.0 * ci.lo,
            100.0 * ci.hi
        ),
        None => NONE.to_string(),
    }
}

fn mean(m: Option<&Mean>) -> String {
    match m.map(|m| (m.mean, m.ci)) {
        Some((Some(x), Some(ci))) => format!("{x:.3} [{:.3}, {:.3}]", ci.lo, ci.hi),
        Some((Some(x), None)) => format!("{x:.3}"),
        _ => NONE.to_string(),
    }
}

fn paired_pct(p: Option<&PairedRate>) -> String {
    let Some(p) = p else {
        return NONE.to_string();
    };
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
        _ => NONE.to_string(),
    }
}

fn signed_mean(m: Option<&Mean>) -> String {
    match m.map(|m| (m.mean, m.ci)) {
        Some((Some(x), Some(ci))) => format!("{x:+.3} [{:+.3}, {:+.3}]", ci.lo, ci.hi),
        Some((Some(x), None)) => format!("{x:+.3}"),
        _ => NONE.to_string(),
    }
}

/// A table's header line and rule: `| first | ... |` and `|---|...|`.
fn header(md: &mut String, columns: &[String]) {
    let _ = writeln!(md, "| {} |", columns.join(" | "));
    let _ = writeln!(md, "|{}", "---|".repeat(columns.len()));
}

/// One cell of a group's row: a rate, a mean, or a mean over part of the runs with their
/// count.
fn group_cell(g: &Group, metric: Metric) -> String {
    if metric.is_rate() {
        return pct(g.rates.get(metric));
    }
    let m = g.means.get(metric);
    match metric.spec().counted {
        Some(_) => format!("{} ({}/{})", mean(m), m.map_or(0, |m| m.n), g.runs),
        None => mean(m),
    }
}

fn paired_cell(p: &Paired, metric: Metric) -> String {
    if metric.is_rate() {
        paired_pct(p.rates.get(metric))
    } else {
        signed_mean(p.means.get(metric))
    }
}

/// The text of `summary.md`.
pub fn markdown(batch: &Batch, summary: &Summary) -> String {
    let mut md = String::new();
    let plans: Vec<String> = summary.plans.iter().map(|p| p.to_string()).collect();
    let _ = writeln!(
        md,
        "# Monte Carlo comparison of plans {}\n",
        plans.join(", ")
    );
    let _ = writeln!(
        md,
        "{} runs per scenario, base seed {}; {} of {} runs finished, {} failed. \
         Intervals are 95 %: Wilson for rates, Student t for means, Newcombe's hybrid score \
         for paired rate differences (pp: percentage points), with McNemar's exact p on the \
         discordant pairs. `phantasis run FILE --plan P --seed SEED` with the row's `set` \
         flags reproduces any row of `runs.csv`; `timing.csv` (wall-clock solve times) is the \
         only file that differs between two runs of this command.\n",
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
    let paired_metrics: Vec<Metric> = Metric::READING
        .into_iter()
        .filter(|m| m.spec().paired)
        .collect();
    for s in &summary.scenarios {
        let _ = writeln!(
            md,
            "## {} (`{}`, hash {})\n",
            s.scenario, s.file, s.content_hash
        );
        if !s.set.is_empty() {
            let _ = writeln!(md, "Overridden: `{}`\n", set_flags(&s.set));
        }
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
            let mut columns = vec!["plan".to_string(), "runs".to_string()];
            columns.extend(Metric::READING.map(Metric::column));
            header(&mut md, &columns);
            for g in s.groups.iter().filter(|g| g.suspect_real == real) {
                let failed = if g.failed > 0 {
                    format!(" (+{} failed)", g.failed)
                } else {
                    String::new()
                };
                let mut cells = vec![g.plan.to_string(), format!("{}{failed}", g.runs)];
                cells.extend(Metric::READING.map(|m| group_cell(g, m)));
                let _ = writeln!(md, "| {} |", cells.join(" | "));
            }
            for (metric, by) in SPLITS {
                let groups: Vec<&Group> = s
                    .groups
                    .iter()
                    .filter(|g| g.suspect_real == real)
                    .filter(|g| {
                        g.splits
                            .get(metric)
                            .is_some_and(|sp| sp.yes.n + sp.no.n > 0)
                    })
                    .collect();
                if groups.is_empty() {
                    continue;
                }
                let (m, b) = (metric.spec().short, by.spec().short);
                let _ = writeln!(md, "\n{} by {b} ({truth}):\n", capitalized(m));
                let columns = [
                    "plan".to_string(),
                    format!("{b} runs"),
                    format!("{m} when {b}"),
                    format!("not {b} runs"),
                    format!("{m} when not {b}"),
                ];
                header(&mut md, &columns);
                for g in groups {
                    let Some(sp) = g.splits.get(metric) else {
                        continue;
                    };
                    let _ = writeln!(
                        md,
                        "| {} | {} | {} | {} | {} |",
                        g.plan,
                        sp.yes.n,
                        pct(Some(&sp.yes)),
                        sp.no.n,
                        pct(Some(&sp.no))
                    );
                }
            }
            let paired: Vec<&Paired> = s.paired.iter().filter(|p| p.suspect_real == real).collect();
            if !paired.is_empty() {
                let _ = writeln!(md, "\nPaired on the same seeds ({truth}):\n");
                let mut columns = vec!["difference".to_string(), "pairs".to_string()];
                columns.extend(paired_metrics.iter().map(|m| format!("Δ {}", m.column())));
                header(&mut md, &columns);
                for p in paired {
                    let mut cells =
                        vec![format!("{} − {}", p.plan, p.baseline), p.pairs.to_string()];
                    cells.extend(paired_metrics.iter().map(|&m| paired_cell(p, m)));
                    let _ = writeln!(md, "| {} |", cells.join(" | "));
                }
            }
            md.push('\n');
        }
    }
    let failed: Vec<_> = batch.failed().collect();
    if !failed.is_empty() {
        let _ = writeln!(md, "## Failed runs\n");
        let _ = writeln!(md, "| scenario | plan | run | seed | error |");
        let _ = writeln!(md, "|---|---|---|---|---|");
        for r in failed {
            let message = r
                .failure()
                .unwrap_or_default()
                .replace('|', "\\|")
                .replace(['\n', '\r'], " ");
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {message} |",
                r.scenario, r.plan, r.run_index, r.seed
            );
        }
    }
    md
}
