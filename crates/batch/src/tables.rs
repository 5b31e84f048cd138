//! The summaries of a batch as tables for reading: what `summary.md` ([`crate::markdown`])
//! and the report page ([`crate::report`]) show, built once and rendered by each.
//!
//! Per scenario: a **headline** table (one row per suspect and plan, the columns of
//! [`Metric::HEADLINE`]), then per suspect a **full** table (one row per metric of the table
//! in reading order, [`Metric::READING`], one column per plan), the **split** rates of
//! [`SPLITS`] (the collision rate among the avoidable runs and among the others, one column
//! per plan), the **diagnostics** (one row per metric of [`Metric::DIAGNOSTICS`], one column
//! per plan) and the **paired** differences (one row per paired metric, one column per plan
//! pair). A metric that no run
//! of the scenario has (a time to cross without crossing lanes, a gap without an object
//! ahead) is left out of its tables and named in their note. Plan and suspect labels say
//! what the letters mean in the scenario ([`ScenarioKind`]). Rates are percentages with
//! their Wilson interval and count, means have three decimals with their interval, all from
//! the reported summary ([`Summary::reported`]: exact zeros, clamped intervals) and
//! formatted without negative zeros ([`crate::format`]).

use phantasis_model::Policy;
use phantasis_runner::meaning::ScenarioKind;

use crate::format::{capitalized, fixed, signed};
use crate::metric::{Metric, SPLITS};
use crate::stats::{Mean, PairedRate, Rate};
use crate::summary::{Group, Paired, ScenarioSummary, Summary};

/// What a cell shows when its estimate does not exist.
pub const NONE: &str = "–";

/// One table for reading.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// What it shows, in a few words.
    pub title: String,
    /// Column headers.
    pub columns: Vec<String>,
    /// Rows of cells, one per column.
    pub rows: Vec<Vec<String>>,
    /// A line under it (what was left out), if any.
    pub note: Option<String>,
}

/// A rate as a percentage with `decimals` decimals and its interval: `18.0 % [15.7, 20.4]`.
pub fn rate_text(rate: Option<&Rate>, decimals: usize) -> String {
    match rate.and_then(|r| r.rate.zip(r.ci)) {
        Some((r, ci)) => format!(
            "{} % [{}, {}]",
            fixed(100.0 * r, decimals),
            fixed(100.0 * ci.lo, decimals),
            fixed(100.0 * ci.hi, decimals)
        ),
        None => NONE.to_string(),
    }
}

/// A mean with `decimals` decimals and its interval: `2.320 [2.180, 2.460]`.
pub fn mean_text(m: Option<&Mean>, decimals: usize) -> String {
    match m.map(|m| (m.mean, m.ci)) {
        Some((Some(x), Some(ci))) => format!(
            "{} [{}, {}]",
            fixed(x, decimals),
            fixed(ci.lo, decimals),
            fixed(ci.hi, decimals)
        ),
        Some((Some(x), None)) => fixed(x, decimals),
        _ => NONE.to_string(),
    }
}

fn paired_rate_text(p: Option<&PairedRate>) -> String {
    let Some(p) = p else {
        return NONE.to_string();
    };
    let p_value = if p.mcnemar_p < 1e-3 {
        format!("{:.1e}", p.mcnemar_p)
    } else {
        fixed(p.mcnemar_p, 3)
    };
    match (p.diff, p.ci) {
        (Some(d), Some(ci)) => format!(
            "{} pp [{}, {}], p = {p_value}",
            signed(100.0 * d, 2),
            signed(100.0 * ci.lo, 2),
            signed(100.0 * ci.hi, 2)
        ),
        _ => NONE.to_string(),
    }
}

fn paired_mean_text(m: Option<&Mean>) -> String {
    match m.map(|m| (m.mean, m.ci)) {
        Some((Some(x), Some(ci))) => {
            format!(
                "{} [{}, {}]",
                signed(x, 3),
                signed(ci.lo, 3),
                signed(ci.hi, 3)
            )
        }
        Some((Some(x), None)) => signed(x, 3),
        _ => NONE.to_string(),
    }
}

/// A rate's cell of a full table: the rate with its interval and its count.
fn counted_rate_text(rate: Option<&Rate>, decimals: usize) -> String {
    let count = rate.map_or(String::new(), |r| format!(" ({}/{})", r.count, r.n));
    format!("{}{count}", rate_text(rate, decimals.saturating_sub(1)))
}

/// A group's cell of `metric`: a rate with its count, or a mean (with the runs it counts
/// when it is over part of them).
fn group_cell(g: &Group, metric: Metric, decimals: usize) -> String {
    if metric.is_rate() {
        return counted_rate_text(g.rates.get(metric), decimals);
    }
    let m = g.means.get(metric);
    match metric.spec().counted {
        Some(_) => format!(
            "{} ({}/{})",
            mean_text(m, decimals),
            m.map_or(0, |m| m.n),
            g.runs
        ),
        None => mean_text(m, decimals),
    }
}

/// Whether some run of `groups` has a value of `metric` (every metric applies when no run
/// finished, so that the empty table still shows what it would hold).
pub fn applies(groups: &[&Group], metric: Metric) -> bool {
    groups.iter().all(|g| g.runs == 0)
        || groups.iter().any(|g| {
            if metric.is_rate() {
                g.rates.get(metric).is_some_and(|r| r.n > 0)
            } else {
                g.means.get(metric).is_some_and(|m| m.n > 0)
            }
        })
}

/// The groups of a scenario with ground truth `real`, in plan order.
fn groups_of(s: &ScenarioSummary, real: bool) -> Vec<&Group> {
    s.groups.iter().filter(|g| g.suspect_real == real).collect()
}

/// The ground truths of the suspect that occur in a scenario's runs.
pub fn truths(s: &ScenarioSummary) -> Vec<bool> {
    [false, true]
        .into_iter()
        .filter(|&real| {
            s.groups
                .iter()
                .any(|g| g.suspect_real == real && g.runs + g.failed > 0)
        })
        .collect()
}

fn left_out_note(groups: &[&Group], metrics: &[Metric]) -> Option<String> {
    let out: Vec<&str> = metrics
        .iter()
        .filter(|&&m| !applies(groups, m))
        .map(|m| m.spec().short)
        .collect();
    (!out.is_empty()).then(|| format!("Left out, no run has a value: {}.", out.join(", ")))
}

/// A plan's column header in scenario kind `kind`: `C (existence-aware)`.
fn plan_header(kind: ScenarioKind, plan: Policy) -> String {
    kind.plan_label(plan)
}

/// The headline table of a scenario: a row per suspect and plan, the headline metrics.
pub fn headline(s: &ScenarioSummary) -> Table {
    let mut columns = vec!["suspect".to_string(), "plan".to_string()];
    columns.extend(Metric::HEADLINE.map(|m| m.column()));
    let mut rows = Vec::new();
    for real in truths(s) {
        for g in groups_of(s, real) {
            let mut row = vec![
                s.kind.suspect_label(real).to_string(),
                plan_header(s.kind, g.plan),
            ];
            row.extend(Metric::HEADLINE.map(|m| {
                if m.is_rate() {
                    rate_text(g.rates.get(m), 1)
                } else {
                    mean_text(g.means.get(m), 2)
                }
            }));
            rows.push(row);
        }
    }
    Table {
        title: format!("{}: headline", s.scenario),
        columns,
        rows,
        note: None,
    }
}

/// The header and the runs row of a table with a column per plan of `groups`.
fn plan_columns(s: &ScenarioSummary, groups: &[&Group]) -> (Vec<String>, Vec<String>) {
    let mut columns = vec!["metric".to_string()];
    columns.extend(groups.iter().map(|g| plan_header(s.kind, g.plan)));
    let mut runs = vec!["runs".to_string()];
    runs.extend(groups.iter().map(|g| {
        if g.failed > 0 {
            format!("{} (+{} failed)", g.runs, g.failed)
        } else {
            g.runs.to_string()
        }
    }));
    (columns, runs)
}

/// The table of `metrics` over a scenario's runs with ground truth `real`: a row per
/// applicable metric, a column per plan.
fn per_metric(s: &ScenarioSummary, real: bool, metrics: &[Metric], title: String) -> Table {
    let groups = groups_of(s, real);
    let (columns, runs) = plan_columns(s, &groups);
    let mut rows = vec![runs];
    for &metric in metrics.iter().filter(|&&m| applies(&groups, m)) {
        let mut row = vec![metric.column()];
        row.extend(groups.iter().map(|g| group_cell(g, metric, 3)));
        rows.push(row);
    }
    Table {
        title,
        columns,
        rows,
        note: left_out_note(&groups, metrics),
    }
}

/// The full table of a scenario's runs with ground truth `real`: a row per applicable
/// metric of [`Metric::READING`], a column per plan.
pub fn full(s: &ScenarioSummary, real: bool) -> Table {
    let title = format!("{}: {}", s.scenario, s.kind.suspect_label(real));
    per_metric(s, real, &Metric::READING, title)
}

/// The diagnostics of a scenario's runs with ground truth `real` ([`Metric::DIAGNOSTICS`]:
/// the suspect's detection, listing and confirmation, plan-Z fallbacks by reason): a row per
/// applicable one, a column per plan; `None` when none applies.
pub fn diagnostics(s: &ScenarioSummary, real: bool) -> Option<Table> {
    let title = format!(
        "{}: diagnostics, {}",
        s.scenario,
        s.kind.suspect_label(real)
    );
    let table = per_metric(s, real, &Metric::DIAGNOSTICS, title);
    (table.rows.len() > 1).then_some(table)
}

/// The rates of [`SPLITS`] over a scenario's runs with ground truth `real`, as (caption,
/// table): per split a row for the runs where the splitting metric holds and one for those
/// where it does not, a column per plan; a split no run of them has is left out (a phantom
/// suspect is never avoidable or not).
pub fn splits(s: &ScenarioSummary, real: bool) -> Vec<(String, Table)> {
    let groups = groups_of(s, real);
    let (columns, runs) = plan_columns(s, &groups);
    SPLITS
        .iter()
        .filter_map(|&(metric, by)| {
            let split = |g: &Group| g.splits.get(metric).cloned();
            let has = groups
                .iter()
                .any(|g| split(g).is_some_and(|sp| sp.yes.n + sp.no.n > 0));
            if !has {
                return None;
            }
            let (m, b) = (metric.spec().short, by.spec().short);
            let mut rows = vec![runs.clone()];
            for (words, holds) in [
                (format!("{m} when {b}"), true),
                (format!("{m} when not {b}"), false),
            ] {
                let mut row = vec![words];
                row.extend(groups.iter().map(|g| {
                    let rate = split(g).map(|sp| if holds { sp.yes } else { sp.no });
                    counted_rate_text(rate.as_ref(), 3)
                }));
                rows.push(row);
            }
            let caption = format!("{} by {b}", capitalized(m));
            let table = Table {
                title: format!("{}: {caption}, {}", s.scenario, s.kind.suspect_label(real)),
                columns: columns.clone(),
                rows,
                note: None,
            };
            Some((caption, table))
        })
        .collect()
}

/// The paired differences of a scenario's runs with ground truth `real`: a row per paired
/// applicable metric, a column per plan pair (none when fewer than two plans ran).
pub fn paired(s: &ScenarioSummary, real: bool) -> Option<Table> {
    let pairs: Vec<&Paired> = s.paired.iter().filter(|p| p.suspect_real == real).collect();
    if pairs.is_empty() {
        return None;
    }
    let mut columns = vec!["metric".to_string()];
    columns.extend(pairs.iter().map(|p| format!("{} − {}", p.plan, p.baseline)));
    let mut count = vec!["pairs".to_string()];
    count.extend(pairs.iter().map(|p| p.pairs.to_string()));
    let mut rows = vec![count];
    let metrics: Vec<Metric> = Metric::READING
        .into_iter()
        .filter(|m| m.spec().paired)
        .collect();
    let groups = groups_of(s, real);
    for &metric in metrics.iter().filter(|&&m| applies(&groups, m)) {
        let mut row = vec![format!("Δ {}", metric.column())];
        row.extend(pairs.iter().map(|p| {
            if metric.is_rate() {
                paired_rate_text(p.rates.get(metric))
            } else {
                paired_mean_text(p.means.get(metric))
            }
        }));
        rows.push(row);
    }
    Some(Table {
        title: format!(
            "{}: paired on the same seeds, {}",
            s.scenario,
            s.kind.suspect_label(real)
        ),
        columns,
        rows,
        note: left_out_note(&groups, &metrics),
    })
}

/// The words under a batch's title: its runs, seed, how intervals are made and reported,
/// how to reproduce a run.
pub fn preamble(summary: &Summary) -> Vec<String> {
    let mut lines = vec![format!(
        "{} runs per scenario, base seed {}; {} of {} runs finished, {} failed. Code \
         version: {}.",
        summary.runs,
        summary.base_seed,
        summary.runs_finished,
        summary.runs_planned,
        summary.runs_failed,
        summary.code_version
    )];
    lines.push(
        "Intervals are 95 %: Wilson for rates, Student t for means, Newcombe's hybrid score \
         for paired rate differences (pp: percentage points), with McNemar's exact p on the \
         discordant pairs. The interval of a nonnegative mean (impact speed, gaps, times, \
         decelerations, jerks, counts) is clamped at 0, and a value within 1e-9 of 0 is 0."
            .to_string(),
    );
    lines.push(
        "`phantasis run FILE --plan P --seed SEED` with the row's `set` flags reproduces any \
         row of `runs.csv`; \
         `timing.csv` and `replans.csv` (wall-clock solve times) are the only files that \
         differ between two runs of this command."
            .to_string(),
    );
    lines
}
