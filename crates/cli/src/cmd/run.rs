//! `phantasis run FILE --plan A|B|C [--seed N] [--mcap out.mcap] [--json]`: one closed-loop
//! episode; prints its metrics as a table (or JSON).

use std::path::PathBuf;
use std::process::ExitCode;

use phantasis_runner::model::Policy;
use phantasis_runner::planner::Workspace;
use phantasis_runner::{draw_instance, episode, metrics, Driver};

/// Arguments of `phantasis run`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario file.
    pub file: PathBuf,
    /// The planner policy: A (ignore), B (treat as real) or C (existence-aware).
    #[arg(long, value_parser = parse_plan)]
    pub plan: Policy,
    /// Seed of the run (its `[random]` draws and the sensor's).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print the metrics as JSON.
    #[arg(long)]
    pub json: bool,
}

fn parse_plan(s: &str) -> Result<Policy, String> {
    match s.parse::<Policy>()? {
        Policy::Z => Err("plan Z is the fallback, not a policy to run (expected A, B or C)".into()),
        p => Ok(p),
    }
}

/// Runs the command.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let scenario = super::load::scenario(&args.file)?;
    let instance = draw_instance(&scenario, args.seed);
    let record = episode(
        &instance,
        Driver::Planner(args.plan),
        args.seed,
        &mut Workspace::default(),
    )?;
    let m = metrics::compute(&record);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&m)?);
    } else {
        let v = serde_json::to_value(&m)?;
        if let Some(map) = v.as_object() {
            for (k, val) in map {
                println!("{k:<14} {val}");
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
