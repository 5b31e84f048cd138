//! `phantasis run FILE --plan A|B|C [--seed N] [--set PATH=VALUE]... [--mcap out.mcap]
//! [--plot out.svg] [--json]`: one closed-loop episode; prints its metrics and diagnostics
//! as a table (or JSON: `phantasis_batch::records::metric_values`, where an infinite number
//! is `"inf"` and one that does not apply is `null`; the table writes `inf` and `n/a`), and
//! writes its MCAP log and path-time figure when asked. The `seed` and `set` columns of a
//! batch's `runs.csv` reproduce its row.

use std::path::PathBuf;
use std::process::ExitCode;

use phantasis_batch::records;
use phantasis_runner::model::Policy;
use phantasis_runner::planner::Workspace;
use phantasis_runner::{drive, figure, logging, metrics, Driver};

use super::out::outln;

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
    /// Write the episode as an MCAP log (opens in Foxglove and Lichtblick).
    #[arg(long, value_name = "OUT.mcap")]
    pub mcap: Option<PathBuf>,
    /// Write the path-time figure (SVG) of the run.
    #[arg(long, value_name = "OUT.svg")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub set: super::load::SetArgs,
}

fn parse_plan(s: &str) -> Result<Policy, String> {
    match s.parse::<Policy>()? {
        Policy::Z => Err("plan Z is the fallback, not a policy to run (expected A, B or C)".into()),
        p => Ok(p),
    }
}

/// Runs the command.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let scenario = super::load::scenario(&args.file, &args.set.set)?;
    // The output paths are checked before the episode runs: nothing is written unless all
    // can be.
    if let Some(path) = &args.mcap {
        super::load::writable_file("--mcap", path)?;
    }
    if let Some(path) = &args.plot {
        super::load::writable_file("--plot", path)?;
    }
    let (instance, record) = drive(
        &scenario,
        Driver::Planner(args.plan),
        args.seed,
        &mut Workspace::default(),
    )?;
    let m = metrics::compute(&instance, &record);
    if let Some(path) = &args.mcap {
        logging::write_mcap(
            path,
            logging::RunId {
                scenario: &scenario,
                seed: args.seed,
                code_version: super::load::CODE_VERSION,
            },
            &instance,
            &record,
        )?;
    }
    if let Some(path) = &args.plot {
        let run = figure::FigureRun {
            instance: &instance,
            seed: args.seed,
        };
        figure::path_time_svg(run, &record, path)?;
    }
    if args.json {
        outln!("{}", records::metrics_json(&m))?;
    } else {
        for (name, value) in records::metric_values(&m) {
            let text = match value {
                serde_json::Value::Null => "n/a".to_string(),
                serde_json::Value::String(s) => s,
                other => other.to_string(),
            };
            outln!("{name:<18} {text}")?;
        }
    }
    Ok(ExitCode::SUCCESS)
}
