//! The result directories: what `mc`, `sweep`, a sweep shard and the merge write, each file
//! through the one atomic write ([`crate::files::write_atomic`]).
//!
//! An `mc` directory holds the records ([`crate::records`]), `summary.md`
//! ([`crate::markdown`]), `plots/<scenario>.svg` ([`crate::plots`]),
//! `logs/<scenario>_<plan>_seed<seed>.mcap` ([`crate::worst`]) and the report page
//! `index.html` ([`crate::report`]); older `.svg` files in `plots/` and `.mcap` files in
//! `logs/` are removed first, so the directory describes one batch. A sweep directory holds
//! `sweep.csv` ([`crate::sweep_csv`]), its figures ([`crate::heatmap`]), `runs.csv`, every
//! run of every cell with the cell's values ([`crate::codec::Layout::SweepRuns`]), and
//! `index.html`; a sweep shard's, the per-run rows `sweep_runs.csv`.

use std::path::{Path, PathBuf};

use phantasis_model::Policy;

use phantasis_scenario::{set_flags, Override};

use crate::batch::Batch;
use crate::codec::{self, Layout, Line, Schema};
use crate::error::BatchError;
use crate::files::{create_dir, remove_with_extension, write_atomic};
use crate::heatmap::{advantage_map, line_plot, rate_heatmaps, HEATMAPS};
use crate::markdown::markdown;
use crate::plots::figures;
use crate::records::write_records;
use crate::report::{mc_page, sweep_page, REPORT_FILE};
use crate::row::RunRow;
use crate::row::ScenarioSet;
use crate::summary::summarize;
use crate::sweep::Sweep;
use crate::sweep_csv::csv_text;
use crate::worst::write_worst_logs;

/// The per-run rows of a sweep shard.
pub const SWEEP_RUNS_FILE: &str = "sweep_runs.csv";

/// Writes every result of `batch` into `out`: the records, the plots and the logs of the
/// worst runs, replayed from `scenarios` (not for an interrupted batch, which ends within
/// seconds: its resumed run writes them); `version` is the program's code version. Returns
/// the files written.
pub fn write_results(
    batch: &Batch,
    scenarios: &ScenarioSet,
    out: &Path,
    version: &str,
) -> Result<Vec<PathBuf>, BatchError> {
    let mut written = write_tables(batch, out, version)?;
    if batch.interrupted {
        // A stopped batch exits within seconds: replaying its worst runs could take minutes.
        return Ok(written);
    }
    written.extend(write_worst_logs(
        batch,
        scenarios,
        &out.join("logs"),
        version,
    )?);
    Ok(written)
}

/// Everything of [`write_results`] but the logs: the records, the plots and the report
/// page, with `plots/` and `logs/` created and emptied of older `.svg` and `.mcap` files
/// (and the three directories of temporary `.tmp` files a killed writer left).
pub fn write_tables(batch: &Batch, out: &Path, version: &str) -> Result<Vec<PathBuf>, BatchError> {
    let plots = out.join("plots");
    let logs = out.join("logs");
    for dir in [out, &plots, &logs] {
        create_dir(dir)?;
    }
    // Temporary files of a writer killed between its write and its rename (SIGKILL, a
    // power cut): the lock says no other writer is at work here.
    for dir in [out, &plots, &logs] {
        remove_with_extension(dir, "tmp")?;
    }
    remove_with_extension(&plots, "svg")?;
    remove_with_extension(&logs, "mcap")?;
    let summary = summarize(batch)?.reported(version);
    let mut written = write_records(batch, &summary, out)?;
    let md = out.join("summary.md");
    write_atomic(&md, markdown(batch, &summary)?.as_bytes())?;
    written.push(md);
    let figures = figures(batch, &summary, &plots)?;
    for (scenario, svg) in &figures {
        let path = plots.join(format!("{scenario}.svg"));
        write_atomic(&path, svg.as_bytes())?;
        written.push(path);
    }
    let report = out.join(REPORT_FILE);
    write_atomic(&report, mc_page(batch, &summary, &figures)?.as_bytes())?;
    written.push(report);
    Ok(written)
}

/// Writes `sweep.csv`, a heat map per rate of [`HEATMAPS`], (with A, B and C)
/// `advantage.svg`, (for a grid that varies along one axis) `lines.svg`, `runs.csv` and the report page
/// into `out`; returns the files written.
pub fn write_sweep(sweep: &Sweep, out: &Path) -> Result<Vec<PathBuf>, BatchError> {
    create_dir(out)?;
    let mut files = vec![(out.join("sweep.csv"), csv_text(sweep)?.into_bytes())];
    let figure = |name: &str, svg: Result<String, String>| {
        let path = out.join(name);
        svg.map(|svg| (path.clone(), svg.into_bytes()))
            .map_err(|message| BatchError::Plot { path, message })
    };
    for metric in HEATMAPS {
        let name = format!("{}.svg", metric.name());
        files.push(figure(&name, rate_heatmaps(sweep, metric))?);
    }
    let abc = [Policy::A, Policy::B, Policy::C]
        .iter()
        .all(|p| sweep.settings.plans().contains(p));
    if abc {
        files.push(figure("advantage.svg", advantage_map(sweep))?);
    }
    if let Some(svg) = line_plot(sweep) {
        files.push(figure("lines.svg", svg)?);
    }
    let svgs: Vec<(String, String)> = files
        .iter()
        .filter(|(path, _)| path.extension().is_some_and(|e| e == "svg"))
        .map(|(path, svg)| {
            let name = path
                .file_name()
                .map_or(String::new(), |n| n.to_string_lossy().into_owned());
            (name, String::from_utf8_lossy(svg).into_owned())
        })
        .collect();
    let page = sweep_page(sweep, &svgs, &String::from_utf8_lossy(&files[0].1));
    // Refused before anything is written.
    let runs = out.join("runs.csv");
    let cells = cell_flags(sweep, &runs)?;
    let mut written = Vec::new();
    for (path, bytes) in files {
        write_atomic(&path, &bytes)?;
        written.push(path);
    }
    write_sweep_runs_csv(sweep, &runs, &cells)?;
    written.push(runs);
    let report = out.join(REPORT_FILE);
    write_atomic(&report, page.as_bytes())?;
    written.push(report);
    Ok(written)
}

/// Each cell's values as shown and the `--set` flags that reproduce it, in grid order (the
/// error names `path`, the file they are for).
fn cell_flags(sweep: &Sweep, path: &Path) -> Result<Vec<(Vec<String>, String)>, BatchError> {
    let refused = |m: String| BatchError::Refused(format!("{}: {m}", path.display()));
    let set: Vec<Override> = sweep
        .scenario
        .set
        .iter()
        .map(|a| Override::assign(a).map_err(|m| refused(format!("--set {a}: {m}"))))
        .collect::<Result<_, _>>()?;
    let mut cells: Vec<(Vec<String>, String)> = Vec::new();
    for c in sweep.grid.cells() {
        let assignments = sweep
            .grid
            .assignments(c, &set)
            .map_err(|p| refused(p.to_string()))?;
        cells.push((sweep.grid.shown(c), set_flags(&assignments)));
    }
    Ok(cells)
}

/// Writes `runs.csv` of a sweep to `path`: every run of every cell, cell by cell in grid
/// order, with the cell's values and the `--set` flags that reproduce it (`cells`, from
/// [`cell_flags`]).
fn write_sweep_runs_csv(
    sweep: &Sweep,
    path: &Path,
    cells: &[(Vec<String>, String)],
) -> Result<(), BatchError> {
    let schema = Schema {
        draws: sweep
            .batches
            .first()
            .map_or(Vec::new(), |b| b.draws.clone()),
        axes: sweep
            .grid
            .axes()
            .iter()
            .map(|a| a.path().to_string())
            .collect(),
    };
    let lines =
        sweep
            .batches
            .iter()
            .zip(cells)
            .enumerate()
            .flat_map(|(cell, (batch, (values, flags)))| {
                let schema = &schema;
                lines_of(batch, move |row| {
                    Line {
                        layout: Layout::SweepRuns,
                        schema,
                        cell,
                        values,
                        set: flags,
                        row,
                    }
                    .fields()
                })
            });
    codec::try_write_csv(path, &codec::columns(Layout::SweepRuns, &schema), lines)
}

/// Writes the per-run rows of a sweep shard (`sweep_runs.csv`, cell by cell in grid order).
pub fn write_sweep_runs(batches: &[Batch], dir: &Path) -> Result<PathBuf, BatchError> {
    create_dir(dir)?;
    let path = dir.join(SWEEP_RUNS_FILE);
    let schema = Schema {
        draws: batches.first().map_or(Vec::new(), |b| b.draws.clone()),
        axes: Vec::new(),
    };
    let rows = batches.iter().enumerate().flat_map(|(cell, b)| {
        let schema = &schema;
        lines_of(b, move |row| Line::journal(schema, cell, row).fields())
    });
    codec::try_write_csv(&path, &codec::columns(Layout::Journal, &schema), rows)?;
    Ok(path)
}

/// Every row of `batch`, read from its store, as the fields of its line (`line` of the row).
fn lines_of<'a>(
    batch: &'a Batch,
    line: impl Fn(&RunRow) -> Vec<String> + 'a,
) -> impl Iterator<Item = Result<Vec<String>, BatchError>> + 'a {
    batch.rows.iter().map(move |row| row.map(|row| line(&row)))
}
