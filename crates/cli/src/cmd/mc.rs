//! `phantasis mc [SCENARIO...] [--runs N] [--plans A,B,C] [--threads K] [--seed S]
//! [--set PATH=VALUE]... [--out DIR] [--log-worst K] [--shard K/N] [--resume]
//! [--progress MODE]`: the Monte Carlo comparison of plans. `--set` overrides a field of
//! every scenario file, checked as the file is; the effective scenario is what the journal,
//! the shards and the records name.
//!
//! Every scenario (default: every `scenarios/*.toml`, sorted by name) runs `--runs` seeds,
//! each driven by every plan; the results go to `--out` (default `results/latest`):
//! `runs.csv`, `timing.csv`, `summary.json`, `summary.md`, `plots/<scenario>.svg` and the
//! MCAP logs of the `--log-worst` worst runs per plan in `logs/`, and the report page
//! `index.html`. Flags and files are checked before anything runs or is written (exit 2, one
//! line per problem). Progress shows on stderr (`--progress`, [`super::progress`]: a bar on
//! a terminal, a line every few seconds off one). At the end it prints the batch's size as
//! given (`20 runs x 3 plans x 7 scenarios = 420 runs`), the files, and the headline per
//! scenario and suspect (`phantasis_batch::headline`). Exit status: 0; 1 when a run failed (the failed seeds are
//! named); 130 when stopped by Ctrl-C or SIGTERM (a batch scheduler's time limit): the runs
//! in progress finish, what finished is written, and the summary says it was interrupted.
//!
//! Every finished run is appended to the journal `runs.partial.csv` in `--out` as it goes
//! (`phantasis_batch::journal`); `--resume` reads it back (refusing a journal of another
//! configuration, shard or code version), skips the runs it holds and gives records
//! byte-identical to an uninterrupted run; the journal is removed once the records of an
//! uninterrupted batch are written (`phantasis_batch::session`). `--shard K/N` runs the run
//! indices `r` with `r mod N = K − 1` and adds `shard.json` (`phantasis_batch::manifest`);
//! `phantasis merge` combines the shards.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::anyhow;
use phantasis_batch::headline::mc_lines;
use phantasis_batch::partition::Shard;
use phantasis_batch::row::{FailureLine, ScenarioSet};
use phantasis_batch::session::{Finished, Place, Session};
use phantasis_batch::settings::{Plans, Settings, SettingsBuilder, DEFAULT_RUNS};
use phantasis_batch::summary::summarize;
use phantasis_batch::work::Work;

use super::load;
use super::out::outln;
use super::progress::{Mode, Progress};

/// Where the scenario files are looked for when none is given.
const SCENARIO_DIR: &str = "scenarios";

/// Flags of `phantasis mc`, as parsed (no I/O).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario files (default: every scenarios/*.toml, sorted by name).
    #[arg(value_name = "SCENARIO")]
    pub scenarios: Vec<PathBuf>,
    /// Runs per scenario; each run is one seed, driven by every plan.
    #[arg(long, default_value_t = DEFAULT_RUNS)]
    pub runs: u64,
    /// Plans to compare, comma-separated (A, B, C).
    #[arg(long, value_delimiter = ',', default_value = "A,B,C")]
    pub plans: Vec<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Base seed; run i of scenario s has seed run_seed(S, s, i), listed in runs.csv.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output directory.
    #[arg(long, default_value = "results/latest")]
    pub out: PathBuf,
    /// Worst runs per plan and scenario to log as MCAP (collisions, then hardest braking).
    #[arg(long, default_value_t = 2)]
    pub log_worst: usize,
    /// Run only shard K of N: the run indices r with r mod N = K - 1 (1 <= K <= N).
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

/// What the flags resolve to: loaded scenarios and checked settings.
struct Resolved {
    scenarios: ScenarioSet,
    settings: Settings,
    shard: Option<Shard>,
}

/// The default scenario files: `scenarios/*.toml`, sorted by file name.
fn default_scenarios() -> Result<Vec<PathBuf>, String> {
    let dir = Path::new(SCENARIO_DIR);
    let entries = std::fs::read_dir(dir).map_err(|e| {
        format!("{SCENARIO_DIR}/: cannot be read ({e}); give scenario files or run from the project root")
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(format!("{SCENARIO_DIR}/: holds no .toml scenario file"));
    }
    Ok(files)
}

/// Checks every flag and loads every file; all problems are reported, one per line.
fn resolve(args: &Args) -> anyhow::Result<Resolved> {
    let mut problems = Vec::new();
    let plans = load::checked(
        Plans::parse(args.plans.iter().map(String::as_str)),
        &mut problems,
    );
    let settings = load::checked(
        SettingsBuilder {
            runs: args.runs,
            plans: plans.unwrap_or_default(),
            threads: load::threads(args.threads),
            base_seed: args.seed,
            log_worst: args.log_worst,
        }
        .build(),
        &mut problems,
    );
    let shard = load::shard(args.shard.as_deref(), &mut problems);
    let files = if args.scenarios.is_empty() {
        default_scenarios().unwrap_or_else(|e| {
            problems.push(e);
            Vec::new()
        })
    } else {
        args.scenarios.clone()
    };
    let overrides = load::overrides(&args.set.set, &mut problems);
    let scenarios = load::scenarios(&files, &overrides, &mut problems);
    match (scenarios, settings) {
        (Some(scenarios), Some(settings)) if problems.is_empty() => Ok(Resolved {
            scenarios,
            settings,
            shard: args.shard.is_some().then_some(shard),
        }),
        _ => Err(anyhow!(problems.join("\n"))),
    }
}

/// Runs the command.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let resolved = resolve(args)?;
    let out = &args.out;
    let place = Place {
        out,
        shard: resolved.shard,
        resume: args.resume,
        version: load::CODE_VERSION,
    };
    let session = Session::open(Work::mc(&resolved.scenarios, &resolved.settings), place)?;
    load::note_fresh_start(session.resumed_nothing(), out);
    let stop = load::stop_flag()?;
    let progress = Progress::new(args.progress, session.planned(), session.recorded());
    let Finished::Mc { batch, .. } = session.run(&[&progress], &stop)? else {
        unreachable!("the session of a Monte Carlo finishes its batch");
    };
    let settings = &resolved.settings;
    let size = load::batch_size(
        settings.runs(),
        settings.plans().len(),
        batch.scenarios.len(),
        "scenario",
        batch.rows.len() as u64,
        batch.planned,
    );
    let shard_note = resolved
        .shard
        .map_or(String::new(), |s| format!(" (shard {s}; shard.json)"));
    outln!("{size}{shard_note}")?;
    outln!(
        "in {}: index.html, summary.md, summary.json, runs.csv, timing.csv, replans.csv, \
         plots/, logs/",
        out.display()
    )?;
    for line in mc_lines(&summarize(&batch)?.reported(load::CODE_VERSION)) {
        outln!("{line}")?;
    }
    let failed = load::report_failures(
        batch
            .failed()?
            .iter()
            .map(|row| FailureLine { cell: None, row }),
    );
    if batch.interrupted {
        eprintln!(
            "phantasis: interrupted; {} of {} runs finished and were written, without \
             the worst-run logs; the same command with --resume goes on and writes them",
            batch.rows.len(),
            batch.planned
        );
        return Ok(ExitCode::from(130));
    }
    Ok(if failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
