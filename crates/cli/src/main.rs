//! The `phantasis` command line.
//!
//! Flags are parsed by clap into plain argument structs with no I/O; each subcommand module
//! resolves them into the settings that run and returns an exit code. Every input fault
//! (a bad file, a bad flag, a malformed request) ends with one message per problem on stderr
//! naming the file, line and field, exit status 2, and nothing written.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cmd;

/// How should a motion planner treat an object that may not exist?
#[derive(Debug, Parser)]
#[command(name = "phantasis", version = cmd::CODE_VERSION, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Check scenario files; exit 0 when all are valid, else 2 with one message per problem.
    Validate(cmd::validate::Args),
    /// Drive a scenario at the desired speed with no planner; print where the ego ended.
    Sim(cmd::sim::Args),
    /// Drive a scenario with no planner; print every track per sensor cycle.
    Sense(cmd::sense::Args),
    /// Run one closed-loop episode with a planner policy; print its metrics.
    Run(cmd::run::Args),
    /// Answer one plan request (planner.md's JSON) and print the plan as JSON.
    Plan(cmd::plan::Args),
    /// Compare plans over many seeded runs of scenarios; write records, summaries, plots, logs.
    Mc(cmd::mc::Args),
    /// Run the Monte Carlo over a grid of any scenario fields; write sweep.csv and figures.
    Sweep(cmd::sweep::Args),
    /// Re-run a recorded baseline and fail on a regression of its metrics.
    Regress(cmd::regress::Args),
    /// Combine the shard directories of `mc --shard` or `sweep --shard` into one result.
    Merge(cmd::merge::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Validate(args) => cmd::validate::run(&args),
        Command::Plan(args) => cmd::plan::run(&args),
        Command::Mc(args) => cmd::mc::run(&args),
        Command::Sweep(args) => cmd::sweep::run(&args),
        Command::Regress(args) => cmd::regress::run(&args),
        Command::Merge(args) => cmd::merge::run(&args),
        Command::Sim(args) => cmd::sim::run(&args),
        Command::Run(args) => cmd::run::run(&args),
        Command::Sense(args) => cmd::sense::run(&args),
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            eprintln!("phantasis: {err:#}");
            ExitCode::from(2)
        }
    }
}
