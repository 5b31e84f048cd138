//! `index.html`: one self-contained static page per `mc` and sweep output directory, to open
//! in a browser from the directory (no server, no network, no script).
//!
//! An `mc` page holds, per scenario, its `--set` overrides, the headline table, its figure,
//! the full tables, split rates, diagnostics and paired differences of [`crate::tables`],
//! and its worst runs with the command that reproduces each and a link to its MCAP log in
//! `logs/`. A sweep page holds its axes and overrides, its figures, a headline table (per
//! cell and plan, the headline metrics the sweep estimates over all runs) and `sweep.csv`
//! in full. Figures are inline: each SVG as a `data:image/svg+xml`
//! image (base64), so the page is one file; styles are inline too. Text is escaped for
//! HTML; the page depends on the results only, so it is byte-identical from run to run.

use base64::Engine as _;
use phantasis_runner::metrics::Metrics;
use phantasis_scenario::set_flags;

use crate::batch::Batch;
use crate::error::BatchError;
use crate::format::fixed;
use crate::metric::Metric;
use crate::summary::Summary;
use crate::sweep::Sweep;
use crate::tables::{
    diagnostics, full, headline, mean_text, paired, preamble, rate_text, splits, truths, Table,
};
use crate::worst::{log_name, worst_runs};

/// The report's file name in an output directory.
pub const REPORT_FILE: &str = "index.html";

const STYLE: &str = "body{font-family:sans-serif;margin:2em auto;max-width:1200px;\
padding:0 1em;color:#222}h1{font-size:1.6em}h2{margin-top:2em;border-bottom:1px solid #ccc}\
table{border-collapse:collapse;margin:0.5em 0 1em;font-size:0.9em}\
th,td{border:1px solid #ccc;padding:0.25em 0.6em;text-align:left;vertical-align:top}\
th{background:#f3f3f3}td.num{font-variant-numeric:tabular-nums}\
figure{margin:1em 0}figure img{max-width:100%;height:auto;border:1px solid #eee}\
code{background:#f6f6f6;padding:0 0.2em}p.note{color:#555;font-size:0.9em}\
nav a{margin-right:1em}";

/// `text` with `&`, `<`, `>`, `"` and `'` escaped for HTML.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Markdown-style `code` spans of `text` as `<code>`, the rest escaped.
fn inline(text: &str) -> String {
    text.split('`')
        .enumerate()
        .map(|(i, part)| {
            if i % 2 == 1 {
                format!("<code>{}</code>", escape(part))
            } else {
                escape(part)
            }
        })
        .collect()
}

/// A page with `title` and `body`.
fn page(title: &str, body: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n{body}</body>\n</html>\n",
        escape(title)
    )
}

/// A table as HTML, its note under it.
fn table(html: &mut String, t: &Table) {
    html.push_str("<table>\n<tr>");
    for c in &t.columns {
        html.push_str(&format!("<th>{}</th>", escape(c)));
    }
    html.push_str("</tr>\n");
    for row in &t.rows {
        html.push_str("<tr>");
        for (i, c) in row.iter().enumerate() {
            let class = if i > 0 { " class=\"num\"" } else { "" };
            html.push_str(&format!("<td{class}>{}</td>", inline(c)));
        }
        html.push_str("</tr>\n");
    }
    html.push_str("</table>\n");
    if let Some(note) = &t.note {
        html.push_str(&format!("<p class=\"note\">{}</p>\n", escape(note)));
    }
}

/// An SVG figure inline, as a base64 `data:` image, with its file name as caption.
fn figure(html: &mut String, name: &str, svg: &str) {
    let data = base64::engine::general_purpose::STANDARD.encode(svg.as_bytes());
    html.push_str(&format!(
        "<figure><img src=\"data:image/svg+xml;base64,{data}\" alt=\"{}\">\
         <figcaption>{}</figcaption></figure>\n",
        escape(name),
        escape(name)
    ));
}

/// The `id` of a scenario's section.
fn anchor(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect()
}

/// The worst runs of a scenario: plan, run, seed, what made them worst, the command that
/// reproduces each (with the scenario's `--set` flags `set`) and its log.
fn worst_table(
    html: &mut String,
    batch: &Batch,
    scenario: &str,
    file: &str,
    set: &str,
) -> Result<(), BatchError> {
    let k = batch.settings.log_worst();
    if k == 0 {
        return Ok(());
    }
    html.push_str(
        "<h3>Worst runs</h3>\n<table>\n<tr><th>plan</th><th>run</th><th>seed</th>\
                   <th>collision</th><th>max decel m/s²</th><th>reproduce</th><th>log</th></tr>\n",
    );
    for &plan in batch.settings.plans() {
        for row in worst_runs(batch, scenario, plan, k)? {
            let Some(m): Option<&Metrics> = row.metrics() else {
                continue;
            };
            let name = log_name(&row);
            let set = if set.is_empty() {
                String::new()
            } else {
                format!(" {set}")
            };
            let command = format!(
                "phantasis run {file} --plan {plan} --seed {}{set} --mcap {name}",
                row.seed
            );
            html.push_str(&format!(
                "<tr><td>{plan}</td><td class=\"num\">{}</td><td class=\"num\">{}</td>\
                 <td>{}</td><td class=\"num\">{}</td><td><code>{}</code></td>\
                 <td><a href=\"logs/{}\">{}</a></td></tr>\n",
                row.run_index,
                row.seed,
                if m.collision { "yes" } else { "no" },
                fixed(m.max_decel, 2),
                escape(&command),
                escape(&name),
                escape(&name)
            ));
        }
    }
    html.push_str("</table>\n");
    Ok(())
}

/// The page of an `mc` directory: `summary` reported, `figures` as (scenario, SVG text).
pub fn mc_page(
    batch: &Batch,
    summary: &Summary,
    figures: &[(String, String)],
) -> Result<String, BatchError> {
    let plans: Vec<String> = summary.plans.iter().map(|p| p.to_string()).collect();
    let title = format!("Monte Carlo comparison of plans {}", plans.join(", "));
    let mut html = format!("<h1>{}</h1>\n", escape(&title));
    for paragraph in preamble(summary) {
        html.push_str(&format!("<p>{}</p>\n", inline(&paragraph)));
    }
    if summary.interrupted {
        html.push_str(&format!(
            "<p><strong>Interrupted:</strong> the estimates cover the {} runs that \
             finished.</p>\n",
            summary.runs_finished
        ));
    }
    html.push_str(
        "<p>Files: <a href=\"summary.md\">summary.md</a>, <a href=\"summary.json\">\
         summary.json</a>, <a href=\"runs.csv\">runs.csv</a>, <a href=\"timing.csv\">\
         timing.csv</a>, <a href=\"replans.csv\">replans.csv</a>.</p>\n<nav>",
    );
    for s in &summary.scenarios {
        html.push_str(&format!(
            "<a href=\"#{}\">{}</a>",
            anchor(&s.scenario),
            escape(&s.scenario)
        ));
    }
    html.push_str("</nav>\n");
    for s in &summary.scenarios {
        html.push_str(&format!(
            "<h2 id=\"{}\">{}</h2>\n<p>File <code>{}</code>, hash {}.</p>\n",
            anchor(&s.scenario),
            escape(&s.scenario),
            escape(&s.file),
            escape(&s.content_hash)
        ));
        let set = set_flags(&s.set);
        if !s.set.is_empty() {
            html.push_str(&format!(
                "<p>Overridden: <code>{}</code></p>\n",
                escape(&set)
            ));
        }
        table(&mut html, &headline(s));
        if let Some((_, svg)) = figures.iter().find(|(name, _)| *name == s.scenario) {
            figure(&mut html, &format!("plots/{}.svg", s.scenario), svg);
        }
        for real in truths(s) {
            html.push_str(&format!(
                "<h3>Runs: {}</h3>\n",
                escape(s.kind.suspect_label(real))
            ));
            table(&mut html, &full(s, real));
            for (caption, t) in splits(s, real) {
                html.push_str(&format!("<p>{}:</p>\n", escape(&caption)));
                table(&mut html, &t);
            }
            if let Some(d) = diagnostics(s, real) {
                html.push_str("<p>Diagnostics:</p>\n");
                table(&mut html, &d);
            }
            if let Some(p) = paired(s, real) {
                html.push_str("<p>Paired on the same seeds:</p>\n");
                table(&mut html, &p);
            }
        }
        worst_table(&mut html, batch, &s.scenario, &s.file, &set)?;
    }
    Ok(page(&title, &html))
}

/// The headline of a sweep: a row per cell and plan, the headline metrics it estimates over
/// all runs.
pub fn sweep_headline(sweep: &Sweep) -> Table {
    let metrics: Vec<Metric> = Metric::HEADLINE
        .into_iter()
        .filter(|m| m.spec().swept)
        .collect();
    let mut columns = vec!["cell".to_string(), "plan".to_string()];
    columns.extend(metrics.iter().map(|m| m.column()));
    let rows = sweep
        .rows
        .iter()
        .map(|row| {
            let mut cells = vec![sweep.grid.describe(&row.cell), row.plan.to_string()];
            cells.extend(metrics.iter().map(|&m| {
                if m.is_rate() {
                    rate_text(row.all().rate(m), 1)
                } else {
                    mean_text(row.all().means.get(m), 2)
                }
            }));
            cells
        })
        .collect();
    Table {
        title: format!("{}: sweep headline, all runs", sweep.scenario.name),
        columns,
        rows,
        note: None,
    }
}

/// The page of a sweep directory: `figures` as (file name, SVG text), `csv` the text of
/// `sweep.csv`.
pub fn sweep_page(sweep: &Sweep, figures: &[(String, String)], csv: &str) -> String {
    let paths: Vec<&str> = sweep.grid.axes().iter().map(|a| a.path()).collect();
    let title = format!(
        "Sweep of {} over {}",
        sweep.scenario.name,
        paths.join(" × ")
    );
    let mut html = format!("<h1>{}</h1>\n", escape(&title));
    let axes: Vec<String> = sweep
        .grid
        .axes()
        .iter()
        .map(|a| format!("`{}` = {}", a.path(), a.shown().join(", ")))
        .collect();
    let mut words = format!(
        "Scenario `{}`. Axes: {}. {} cells, plans {}, {} runs per cell (the same seeds in \
         every cell), base seed {}. Rates with Wilson 95 % intervals, means with Student t \
         95 % intervals.",
        sweep.scenario.file,
        axes.join("; "),
        sweep.grid.cells().len(),
        sweep
            .settings
            .plans()
            .iter()
            .map(|p| p.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        sweep.settings.runs(),
        sweep.settings.base_seed()
    );
    if !sweep.scenario.set.is_empty() {
        words.push_str(&format!(
            " Overridden in every cell: `{}`.",
            set_flags(&sweep.scenario.set)
        ));
    }
    html.push_str(&format!(
        "<p>{}</p>\n<p>Files: <a href=\"sweep.csv\">sweep.csv</a>, <a href=\"runs.csv\">\
         runs.csv</a> (every run, with the <code>set</code> flags that reproduce it).</p>\n",
        inline(&words)
    ));
    for (name, svg) in figures {
        figure(&mut html, name, svg);
    }
    html.push_str("<h2>Headline</h2>\n");
    table(&mut html, &sweep_headline(sweep));
    html.push_str("<h2>sweep.csv</h2>\n");
    let mut reader = csv::ReaderBuilder::new().from_reader(csv.as_bytes());
    let columns: Vec<String> = reader
        .headers()
        .map(|h| h.iter().map(str::to_string).collect())
        .unwrap_or_default();
    let rows: Vec<Vec<String>> = reader
        .records()
        .filter_map(Result::ok)
        .map(|r| r.iter().map(str::to_string).collect())
        .collect();
    table(
        &mut html,
        &Table {
            title: "sweep.csv".to_string(),
            columns,
            rows,
            note: None,
        },
    );
    page(&title, &html)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_and_code_spans_marked() {
        assert_eq!(escape("a<b & \"c\"'"), "a&lt;b &amp; &quot;c&quot;&#39;");
        assert_eq!(
            inline("run `x <y>` now"),
            "run <code>x &lt;y&gt;</code> now"
        );
        assert_eq!(anchor("cut_in 2"), "cut-in-2");
    }
}
