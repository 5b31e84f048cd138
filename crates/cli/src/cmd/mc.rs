//! `phantasis mc [SCENARIO...] [--runs N] [--plans A,B,C] [--threads K] [--seed S]
//! [--out DIR] [--log-worst K] [--shard K/N] [--resume]`: the Monte Carlo comparison of plans.
//!
//! Every scenario (default: every `scenarios/*.toml`, sorted by name) runs `--runs` seeds,
//! each driven by every plan; the results go to `--out` (default `results/latest`):
//! `runs.csv`, `timing.csv`, `summary.json`, `summary.md`, `plots/<scenario>.svg` and the
//! MCAP logs of the `--log-worst` worst runs per plan in `logs/`. Flags and files are checked
//! before anything runs or is written (exit 2, one line per problem). A progress bar shows on
//! stderr when it is a terminal. Exit status: 0; 1 when a run failed (the failed seeds are
//! named); 130 when stopped by Ctrl-C or SIGTERM (a batch scheduler's time limit): the runs
//! in progress finish, what finished is written, and the summary says it was interrupted.
//!
//! Every finished run is appended to the journal `runs.partial.csv` in `--out` as it goes
//! (`phantasis_runner::journal`); `--resume` reads it back (refusing a journal of another
//! configuration, shard or code version), skips the runs it holds and gives records
//! byte-identical to an uninterrupted run; the journal is removed once the records of an
//! uninterrupted batch are written. `--shard K/N` runs the run indices `r` with
//! `r mod N = K − 1` and adds `shard.json` (`phantasis_runner::shard`); `phantasis merge`
//! combines the shards.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::anyhow;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use phantasis_runner::journal;
use phantasis_runner::mc::{self, Control, McSettings, Outcome, RunRow, Selection, DEFAULT_RUNS};
use phantasis_runner::model::Policy;
use phantasis_runner::scenario::Scenario;
use phantasis_runner::shard::{self, Manifest, RunConfig, Shard};

use super::load;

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
}

/// What the flags resolve to: loaded scenarios and checked settings.
struct Resolved {
    scenarios: Vec<Scenario>,
    settings: McSettings,
    shard: Option<Shard>,
    out: PathBuf,
}

fn parse_plan(name: &str) -> Result<Policy, String> {
    match name.trim().parse::<Policy>() {
        Ok(Policy::Z) => Err(
            "--plans: plan Z is the fallback, not a policy to run (expected A, B or C)".to_string(),
        ),
        Ok(p) => Ok(p),
        Err(_) => Err(format!(
            "--plans: `{name}` is not a plan (expected A, B or C)"
        )),
    }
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
    let mut plans = Vec::new();
    for name in &args.plans {
        match parse_plan(name) {
            Ok(p) if plans.contains(&p) => {
                problems.push(format!("--plans: plan {p} is given twice"));
            }
            Ok(p) => plans.push(p),
            Err(e) => problems.push(e),
        }
    }
    if args.plans.is_empty() {
        problems.push("--plans: no plan given (expected some of A, B, C)".to_string());
    }
    plans.sort_unstable();
    let settings = McSettings {
        runs: args.runs,
        plans,
        threads: load::threads(args.threads),
        base_seed: args.seed,
        log_worst: args.log_worst,
    };
    if settings.runs == 0 {
        problems.push("--runs: 0 runs: must be at least 1".to_string());
    }
    if settings.threads == 0 {
        problems.push("--threads: 0 threads: must be at least 1".to_string());
    }
    let shard = load::shard(args.shard.as_deref(), &mut problems);
    let files = if args.scenarios.is_empty() {
        default_scenarios().unwrap_or_else(|e| {
            problems.push(e);
            Vec::new()
        })
    } else {
        args.scenarios.clone()
    };
    let scenarios = load::scenarios(&files, &mut problems);
    if !problems.is_empty() {
        return Err(anyhow!(problems.join("\n")));
    }
    Ok(Resolved {
        scenarios,
        settings,
        shard: args.shard.is_some().then_some(shard),
        out: args.out.clone(),
    })
}

/// The progress bar: runs done, runs/s and ETA, drawn only when stderr is a terminal.
fn progress_bar(total: u64) -> ProgressBar {
    let target = if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let bar = ProgressBar::with_draw_target(Some(total), target);
    if let Ok(style) = ProgressStyle::with_template(
        "{elapsed_precise} [{bar:40}] {pos}/{len} runs, {per_sec}, ETA {eta}",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

/// Runs the command.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let resolved = resolve(args)?;
    let settings = &resolved.settings;
    let out = &resolved.out;
    let shard = resolved.shard.unwrap_or(Shard::WHOLE);
    let infos = mc::scenario_infos(&resolved.scenarios)?;
    let config = RunConfig::mc(infos.clone(), settings);
    let header = journal::Header {
        config: config.hash(),
        shard,
        version: load::CODE_VERSION.to_string(),
    };
    let names: Vec<String> = infos.iter().map(|i| i.name.clone()).collect();
    let scope = journal::Scope {
        scenarios: &names,
        plans: &config.plans,
        runs: settings.runs,
        base_seed: settings.base_seed,
        cells: 1,
    };
    let (journal, rows) = load::open_journal(out, &header, &scope, args.resume)?;
    let recorded: Vec<_> = rows.into_iter().map(|(_, r)| r).collect();

    let stop = load::stop_flag()?;
    let total =
        resolved.scenarios.len() as u64 * settings.plans.len() as u64 * shard.count(settings.runs);
    let bar = progress_bar(total);
    bar.set_position(recorded.len() as u64);
    let tick = || bar.inc(1);
    let control = Control {
        stop: &stop,
        progress: &tick,
    };
    let sink = |row: &RunRow| journal.record(0, row);
    let selection = Selection {
        shard,
        recorded,
        sink: Some(&sink),
    };
    let batch = mc::run_selected(
        &resolved.scenarios,
        settings,
        selection,
        control,
        mc::simulate,
    );
    let flushed = journal.finish();
    let batch = batch?;
    flushed?;
    bar.finish_and_clear();

    mc::write_results(&batch, &resolved.scenarios, out)?;
    match resolved.shard {
        Some(shard) => {
            Manifest::new(config, shard, load::CODE_VERSION, !batch.interrupted).write(out)?;
        }
        None => shard::remove_manifest(out)?,
    }
    if !batch.interrupted {
        journal::remove(out)?;
    }
    let shard_note = resolved
        .shard
        .map_or(String::new(), |s| format!(" (shard {s}), shard.json"));
    println!(
        "{} of {} runs in {}: summary.md, summary.json, runs.csv, timing.csv, plots/, logs/{shard_note}",
        batch.rows.len(),
        batch.planned,
        out.display()
    );

    let failed: Vec<_> = batch.failed().collect();
    if !failed.is_empty() {
        eprintln!("phantasis: {} runs failed:", failed.len());
        for row in &failed {
            let message = match &row.outcome {
                Outcome::Failed(m) => m.as_str(),
                Outcome::Ok(_) => "",
            };
            eprintln!(
                "  {} plan {} run {} seed {}: {message}",
                row.scenario, row.plan, row.run_index, row.seed
            );
        }
    }
    if batch.interrupted {
        eprintln!(
            "phantasis: interrupted; {} of {} runs finished and were written; \
             the same command with --resume goes on",
            batch.rows.len(),
            batch.planned
        );
        return Ok(ExitCode::from(130));
    }
    Ok(if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
