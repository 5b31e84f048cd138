//! `phantasis sweep SCENARIO --tp LIST --fp LIST [--prior LIST] [--assumed-tp LIST]
//! [--assumed-fp LIST] [--runs N] [--plans A,B,C] [--seed S] [--threads K] [--out DIR]`:
//! the Monte Carlo over a grid of detector rates (`phantasis_runner::sweep`).
//!
//! LIST is comma-separated numbers; the grid is their cartesian product, and every cell runs
//! the same seeds. Writes `sweep.csv`, `collision.svg`, `harsh_brake.svg` and
//! `advantage.svg` into `--out` (default `results/sweep`). Flags are checked before anything
//! runs (exit 2, one line per problem naming the flag). Exit status: 0; 1 when a run failed;
//! 130 when stopped by Ctrl-C (nothing is written then).

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::anyhow;
use phantasis_runner::mc::{Control, McSettings};
use phantasis_runner::model::Policy;
use phantasis_runner::sweep::{self, Grid, SweepSettings};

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
    let scenario = match super::load::scenario(&args.scenario) {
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
        threads: args
            .threads
            .unwrap_or_else(|| McSettings::default().threads),
        base_seed: args.seed,
    };
    if parsed_all {
        problems.extend(settings.validate().iter().map(|e| e.to_string()));
    }
    let Some(scenario) = scenario.filter(|_| problems.is_empty()) else {
        return Err(anyhow!(problems.join("\n")));
    };

    let stop = Arc::new(AtomicBool::new(false));
    let handler_stop = Arc::clone(&stop);
    ctrlc::set_handler(move || {
        if handler_stop.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("\nphantasis: stopping after the runs in progress (Ctrl-C again to quit now)");
    })
    .map_err(|e| anyhow!("cannot install the Ctrl-C handler: {e}"))?;
    let tick = || {};
    let control = Control {
        stop: &stop,
        progress: &tick,
    };
    let result = sweep::run_sweep(&scenario, &settings, control)?;
    if result.interrupted {
        eprintln!("phantasis: interrupted; nothing written");
        return Ok(ExitCode::from(130));
    }
    let written = sweep::write_sweep(&result, &args.out)?;
    println!(
        "{} cells × {} plans × {} runs of {}: {}",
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
