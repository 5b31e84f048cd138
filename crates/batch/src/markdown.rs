//! The text of `summary.md`: the tables of [`crate::tables`] in Markdown. Per scenario its
//! `--set` overrides and its headline table first, then per suspect the full table, the
//! split rates, the diagnostics and the paired differences, so a reader sees the answer
//! before the details; the failed runs last.

use std::fmt::Write as _;

use phantasis_scenario::set_flags;

use crate::batch::Batch;
use crate::error::BatchError;
use crate::summary::Summary;
use crate::tables::{diagnostics, full, headline, paired, preamble, splits, truths, Table};

/// Width at which paragraphs are wrapped, characters.
const WRAP: usize = 96;

/// `text` wrapped at [`WRAP`] characters on spaces.
fn wrap(text: &str) -> String {
    let mut out = String::new();
    let mut line = 0;
    for word in text.split_whitespace() {
        if line > 0 && line + 1 + word.chars().count() > WRAP {
            out.push('\n');
            line = 0;
        } else if line > 0 {
            out.push(' ');
            line += 1;
        }
        out.push_str(word);
        line += word.chars().count();
    }
    out
}

fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace(['\n', '\r'], " ")
}

/// A table in Markdown, with its note under it.
fn table(md: &mut String, t: &Table) {
    let header: Vec<String> = t.columns.iter().map(|c| cell(c)).collect();
    let _ = writeln!(md, "| {} |", header.join(" | "));
    let _ = writeln!(md, "|{}", "---|".repeat(t.columns.len()));
    for row in &t.rows {
        let cells: Vec<String> = row.iter().map(|c| cell(c)).collect();
        let _ = writeln!(md, "| {} |", cells.join(" | "));
    }
    if let Some(note) = &t.note {
        let _ = writeln!(md, "\n{}", wrap(note));
    }
    md.push('\n');
}

/// The text of `summary.md` (from the reported summary, [`Summary::reported`]).
pub fn markdown(batch: &Batch, summary: &Summary) -> Result<String, BatchError> {
    let mut md = String::new();
    let plans: Vec<String> = summary.plans.iter().map(|p| p.to_string()).collect();
    let _ = writeln!(
        md,
        "# Monte Carlo comparison of plans {}\n",
        plans.join(", ")
    );
    for paragraph in preamble(summary) {
        let _ = writeln!(md, "{}\n", wrap(&paragraph));
    }
    if summary.interrupted {
        let note = format!(
            "**Interrupted:** the batch was stopped before every run was done; the estimates \
             cover the {} runs that finished.",
            summary.runs_finished
        );
        let _ = writeln!(md, "{}\n", wrap(&note));
    }
    for s in &summary.scenarios {
        let _ = writeln!(
            md,
            "## {} (`{}`, hash {})\n",
            s.scenario, s.file, s.content_hash
        );
        if !s.set.is_empty() {
            let _ = writeln!(md, "Overridden: `{}`\n", set_flags(&s.set));
        }
        table(&mut md, &headline(s));
        for real in truths(s) {
            let _ = writeln!(md, "### Runs: {}\n", s.kind.suspect_label(real));
            table(&mut md, &full(s, real));
            for (caption, t) in splits(s, real) {
                let _ = writeln!(md, "{caption}:\n");
                table(&mut md, &t);
            }
            if let Some(d) = diagnostics(s, real) {
                let _ = writeln!(md, "Diagnostics:\n");
                table(&mut md, &d);
            }
            if let Some(p) = paired(s, real) {
                let _ = writeln!(md, "Paired on the same seeds:\n");
                table(&mut md, &p);
            }
        }
    }
    let failed = batch.failed()?;
    if !failed.is_empty() {
        let _ = writeln!(md, "## Failed runs\n");
        let _ = writeln!(md, "| scenario | plan | run | seed | error |");
        let _ = writeln!(md, "|---|---|---|---|---|");
        for r in failed {
            let message = cell(r.failure().unwrap_or_default());
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {message} |",
                r.scenario, r.plan, r.run_index, r.seed
            );
        }
    }
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paragraphs_wrap_on_words_below_the_width() {
        let text = "word ".repeat(60);
        let wrapped = wrap(&text);
        assert!(wrapped.lines().all(|l| l.chars().count() <= WRAP));
        assert_eq!(wrapped.split_whitespace().count(), 60);
        assert_eq!(wrap("a  b\nc"), "a b c");
    }
}
