//! `phantasis sweep SCENARIO --tp LIST --fp LIST [--prior LIST] [--assumed-tp LIST]
//! [--assumed-fp LIST] [--runs N] [--plans A,B,C] [--seed S] [--threads K] [--out DIR]
//! [--shard K/N] [--resume]`: the Monte Carlo over a grid of detector rates
//! (`phantasis_runner::sweep`).
//!
//! LIST is comma-separated numbers; the grid is their cartesian product, and every cell runs
//! the same seeds. Writes `sweep.csv`, `collision.svg`, `harsh_brake.svg` and
//! `advantage.svg` into `--out` (default `results/sweep`). Flags are checked before anything
//! runs (exit 2, one line per problem naming the flag). Exit status: 0; 1 when a run failed;
//! 130 when stopped by Ctrl-C or SIGTERM (then only the journal is written).
//!
//! As in `mc`, every finished run is appended to the journal `runs.partial.csv` in `--out`
//! (rows keyed by the cell's index in grid order) and `--resume` goes on from it. With
//! `--shard K/N` the directory gets the shard's per-run rows, `sweep_runs.csv`, and
//! `shard.json` instead of the aggregates; `phantasis merge` writes the sweep's files from
//! all shards.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::anyhow;
use phantasis_runner::journal;
use phantasis_runner::mc::{self, Control, RunRow};
use phantasis_runner::model::Policy;
use phantasis_runner::shard::{self, Manifest, RunConfig};
use phantasis_runner::sweep::{self, Grid, SweepSelection, SweepSettings};

use super::load;

/// Flags of `phantasis sweep`, as parsed (no I/O).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario file.
    pub scenario: PathBuf,
    /// True-positive rates of the detector, comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    pub tp: String,
    /// False-positive rates of the detector, comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    pub fp: String,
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
}

/// Parses `--plans`: each of A, B, C at most once.
pub fn parse_plans(text: &str, problems: &mut Vec<String>) -> Vec<Policy> {
    let mut plans = Vec::new();
    if text.trim().is_empty() {
        problems.push("--plans: no plan given (expected some of A, B, C)".into());
    }
    for name in text.split(',').filter(|s| !s.trim().is_empty()) {
        match name.trim().parse::<Policy>() {
            Ok(Policy::Z) => problems.push(
                "--plans: plan Z is the fallback, not a policy to run (expected A, B or C)".into(),
            ),
            Ok(p) if plans.contains(&p) => {
                problems.push(format!("--plans: plan {p} is given twice"))
            }
            Ok(p) => plans.push(p),
            Err(_) => problems.push(format!(
                "--plans: `{name}` is not a plan (expected A, B or C)"
            )),
        }
    }
    plans.sort_unstable();
    plans
}

/// Runs the command.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let mut problems = Vec::new();
    let mut list = |flag: &'static str, text: Option<&String>| {
        text.and_then(|t| match sweep::parse_list(flag, t) {
            Ok(v) => Some(v),
            Err(e) => {
                problems.push(e.to_string());
                None
            }
        })
    };
    let tp = list("--tp", Some(&args.tp));
    let fp = list("--fp", Some(&args.fp));
    let prior = list("--prior", args.prior.as_ref());
    let assumed_tp = list("--assumed-tp", args.assumed_tp.as_ref());
    let assumed_fp = list("--assumed-fp", args.assumed_fp.as_ref());
    let plans = parse_plans(&args.plans, &mut problems);
    let scenario = match load::scenario(&args.scenario) {
        Ok(s) => Some(s),
        Err(e) => {
            problems.push(format!("{e:#}"));
            None
        }
    };
    let parsed_all = problems.is_empty();
    let settings = SweepSettings {
        grid: Grid {
            tp: tp.unwrap_or_default(),
            fp: fp.unwrap_or_default(),
            prior,
            assumed_tp,
            assumed_fp,
        },
        runs: args.runs,
        plans,
        threads: load::threads(args.threads),
        base_seed: args.seed,
    };
    if parsed_all {
        problems.extend(settings.validate().iter().map(|e| e.to_string()));
    }
    let shard = load::shard(args.shard.as_deref(), &mut problems);
    let Some(scenario) = scenario.filter(|_| problems.is_empty()) else {
        return Err(anyhow!(problems.join("\n")));
    };

    let sharded = args.shard.is_some();
    let out = &args.out;
    let info = mc::scenario_infos(std::slice::from_ref(&scenario))?.remove(0);
    let config = RunConfig::sweep(
        info.clone(),
        scenario.nominal().tracker.birth_prior,
        &settings,
    );
    let header = journal::Header {
        config: config.hash(),
        shard,
        version: load::CODE_VERSION.to_string(),
    };
    let names = [info.name.clone()];
    let scope = journal::Scope {
        scenarios: &names,
        plans: &config.plans,
        runs: settings.runs,
        base_seed: settings.base_seed,
        cells: settings.grid.cells().len(),
    };
    let (journal, recorded) = load::open_journal(out, &header, &scope, args.resume)?;

    let stop = load::stop_flag()?;
    let tick = || {};
    let control = Control {
        stop: &stop,
        progress: &tick,
    };
    let sink = |cell: usize, row: &RunRow| journal.record(cell, row);
    let selection = SweepSelection {
        shard,
        recorded,
        sink: Some(&sink),
    };
    let swept = sweep::run_sweep_selected(&scenario, &settings, selection, control);
    let flushed = journal.finish();
    let (result, batches) = swept?;
    flushed?;
    if result.interrupted {
        eprintln!(
            "phantasis: interrupted; the finished runs are in {}: the same command with \
             --resume goes on",
            out.join(journal::JOURNAL_FILE).display()
        );
        return Ok(ExitCode::from(130));
    }
    let written = if sharded {
        vec![
            shard::write_sweep_runs(&batches, out)?,
            Manifest::new(config, shard, load::CODE_VERSION, true).write(out)?,
        ]
    } else {
        shard::remove_manifest(out)?;
        sweep::write_sweep(&result, out)?
    };
    journal::remove(out)?;
    let shard_note = if sharded {
        format!(" (shard {shard})")
    } else {
        String::new()
    };
    println!(
        "{} cells × {} plans × {} runs of {}{shard_note}: {}",
        settings.grid.cells().len(),
        result.settings.plans.len(),
        settings.runs,
        result.scenario,
        written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    if !result.failures.is_empty() {
        eprintln!("phantasis: {} runs failed:", result.failures.len());
        for (cell, plan, run, seed, message) in &result.failures {
            eprintln!(
                "  tp {} fp {} plan {plan} run {run} seed {seed}: {message}",
                cell.tp, cell.fp
            );
        }
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}
