//! `phantasis sweep SCENARIO [--grid PATH=V1,V2,...]... [--tp LIST] [--fp LIST] [--prior LIST]
//! [--assumed-tp LIST] [--assumed-fp LIST] [--set PATH=VALUE]... [--runs N] [--plans A,B,C]
//! [--seed S] [--threads K] [--out DIR] [--shard K/N] [--resume] [--progress MODE]`: the
//! Monte Carlo over a grid of any fields of the scenario file (`phantasis_batch::grid`,
//! `phantasis_batch::sweep`).
//!
//! `--grid` takes a field path and comma-separated values (TOML values; a bare word is a
//! string); `--tp`, `--fp`, `--prior`, `--assumed-tp` and `--assumed-fp` are shorthands of
//! the grid axes `sensor.tp`, `sensor.fp`, `tracker.birth_prior`,
//! `tracker.assumed_rates.tp` and `tracker.assumed_rates.fp`. The grid is the cartesian
//! product of every axis given, on top of the `--set` overrides, and every cell runs the
//! same seeds. Writes `sweep.csv`, `collision.svg`, `harsh_brake.svg`, `advantage.svg`
//! (with A, B and C), `lines.svg` (a grid that varies along one axis), `runs.csv` and the report page
//! `index.html` into `--out` (default `results/sweep`). Flags and every cell's scenario are
//! checked before anything runs (exit 2, one line per problem naming the flag and value).
//! Progress shows on stderr as in `mc` (`--progress`); at the end it prints the sweep's size
//! as given (`200 runs x 3 plans x 16 cells`), the files, and the headline per cell. Exit
//! status: 0; 1 when a run failed; 130 when stopped by Ctrl-C or SIGTERM (then only the
//! journal is written).
//!
//! As in `mc`, every finished run is appended to the journal `runs.partial.csv` in `--out`
//! (rows keyed by the cell's index in grid order) and `--resume` goes on from it. With
//! `--shard K/N` the directory gets the shard's per-run rows, `sweep_runs.csv`, and
//! `shard.json` instead of the aggregates; `phantasis merge` writes the sweep's files from
//! all shards.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::anyhow;
use phantasis_batch::grid::{cell_scenarios, parse_list, AxisSpec, GridAxes, SHORTHANDS};
use phantasis_batch::headline::sweep_lines;
use phantasis_batch::journal::JOURNAL_FILE;
use phantasis_batch::row::ScenarioSet;
use phantasis_batch::session::{Finished, Place, Session};
use phantasis_batch::settings::{Plans, SettingsBuilder};
use phantasis_batch::work::Work;
use phantasis_batch::BatchError;

use super::load;
use super::out::outln;
use super::progress::{Mode, Progress};

/// Flags of `phantasis sweep`, as parsed (no I/O).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario file.
    pub scenario: PathBuf,
    /// An axis of the grid: a field path of the scenario file and its values,
    /// comma-separated (repeatable): `--grid planner.p_confirm=0.6,0.8,0.9`.
    #[arg(long, value_name = "PATH=V1,V2,...", allow_hyphen_values = true)]
    pub grid: Vec<String>,
    /// True-positive rates of the detector, comma-separated (the axis `sensor.tp`).
    #[arg(long, allow_hyphen_values = true)]
    pub tp: Option<String>,
    /// False-positive rates of the detector, comma-separated (the axis `sensor.fp`).
    #[arg(long, allow_hyphen_values = true)]
    pub fp: Option<String>,
    /// Birth priors of the tracker, comma-separated (default: the scenario's).
    #[arg(long, allow_hyphen_values = true)]
    pub prior: Option<String>,
    /// True-positive rates the tracker and planner assume (default: the true ones).
    #[arg(long, allow_hyphen_values = true)]
    pub assumed_tp: Option<String>,
    /// False-positive rates the tracker and planner assume (default: the true ones).
    #[arg(long, allow_hyphen_values = true)]
    pub assumed_fp: Option<String>,
    /// Runs per cell; run i has the same seed in every cell.
    #[arg(long, default_value_t = 200)]
    pub runs: u64,
    /// Plans to compare, comma-separated (A, B, C).
    #[arg(long, default_value = "A,B,C")]
    pub plans: String,
    /// Base seed of the run seeds.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output directory.
    #[arg(long, default_value = "results/sweep")]
    pub out: PathBuf,
    /// Run only shard K of N: the run indices r with r mod N = K - 1, in every cell.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Go on from the journal (runs.partial.csv) an interrupted run left in --out.
    #[arg(long)]
    pub resume: bool,
    /// How progress shows on stderr: a bar (on a terminal), a line every few seconds (off
    /// a terminal: CI, cluster jobs), JSON lines for tools, or nothing.
    #[arg(long, value_enum, default_value_t = Mode::Auto)]
    pub progress: Mode,
    #[command(flatten)]
    pub set: load::SetArgs,
}

/// Parses `--plans`: comma-separated, each of A, B, C at most once (empty items are skipped).
pub fn parse_plans(text: &str) -> Result<Plans, Vec<BatchError>> {
    Plans::parse(text.split(',').filter(|s| !s.trim().is_empty()))
}

/// The axes of the shorthands and of every `--grid`, in order; each problem names its flag.
fn axes(args: &Args, problems: &mut Vec<String>) -> Vec<AxisSpec> {
    let lists = [
        &args.tp,
        &args.fp,
        &args.prior,
        &args.assumed_tp,
        &args.assumed_fp,
    ];
    let mut axes = Vec::new();
    for ((flag, path), list) in SHORTHANDS.iter().zip(lists) {
        let Some(text) = list else { continue };
        match parse_list(flag, text) {
            Ok(values) => axes.push(AxisSpec::numbers(flag, path, &values)),
            Err(e) => problems.push(e.to_string()),
        }
    }
    for text in &args.grid {
        match AxisSpec::grid(text) {
            Ok(axis) => axes.push(axis),
            Err(e) => problems.push(e.to_string()),
        }
    }
    axes
}

/// Runs the command.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let mut problems = Vec::new();
    let axes = axes(args, &mut problems);
    let plans = load::checked(parse_plans(&args.plans), &mut problems);
    let grid = load::checked(GridAxes { axes }.build(), &mut problems);
    let scenario = match load::scenario(&args.scenario, &args.set.set) {
        Ok(s) => Some(s),
        Err(e) => {
            problems.push(format!("{e:#}"));
            None
        }
    };
    let settings = SettingsBuilder {
        runs: args.runs,
        plans: plans.unwrap_or_default(),
        threads: load::threads(args.threads),
        base_seed: args.seed,
        log_worst: 0,
    }
    .build()
    // A sweep names the first problem of its settings.
    .map_err(|mut problems| {
        problems.truncate(1);
        problems
    });
    let settings = load::checked(settings, &mut problems);
    let cells = match (&scenario, &grid) {
        (Some(s), Some(g)) => cell_scenarios(s, g)
            .map_err(|lines| problems.extend(lines))
            .ok(),
        _ => None,
    };
    let shard = load::shard(args.shard.as_deref(), &mut problems);
    let (Some(scenario), Some(grid), Some(cells), Some(settings), true) =
        (scenario, grid, cells, settings, problems.is_empty())
    else {
        return Err(anyhow!(problems.join("\n")));
    };

    let sharded = args.shard.is_some();
    let out = &args.out;
    let scenarios = ScenarioSet::new(vec![scenario])?;
    let place = Place {
        out,
        shard: sharded.then_some(shard),
        resume: args.resume,
        version: load::CODE_VERSION,
    };
    let work = Work::sweep(&scenarios, &settings, &grid, &cells);
    let session = Session::open(work, place)?;
    load::note_fresh_start(session.resumed_nothing(), out);
    let stop = load::stop_flag()?;
    let progress = Progress::new(args.progress, session.planned(), session.recorded());
    let Finished::Sweep { sweep, written } = session.run(&[&progress], &stop)? else {
        unreachable!("the session of a sweep finishes its sweep");
    };
    if sweep.interrupted {
        eprintln!(
            "phantasis: interrupted; the finished runs are in {}: the same command with \
             --resume goes on",
            out.join(JOURNAL_FILE).display()
        );
        return Ok(ExitCode::from(130));
    }
    let shard_note = if sharded {
        format!(" (shard {shard})")
    } else {
        String::new()
    };
    let cell_count = grid.cells().len();
    let planned = cell_count as u64 * settings.plans().len() as u64 * settings.runs();
    let size = load::batch_size(
        settings.runs(),
        settings.plans().len(),
        cell_count,
        "cell",
        planned,
        planned,
    );
    outln!(
        "{size}, of {}{shard_note}: {}",
        sweep.scenario.name,
        written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    )?;
    if !sharded {
        for line in sweep_lines(&sweep) {
            outln!("{line}")?;
        }
    }
    if load::report_failures(sweep.failure_lines()) {
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}
