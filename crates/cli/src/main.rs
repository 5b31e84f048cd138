//! The `phantasis` command line.
//!
//! Flags are parsed by clap into plain argument structs with no I/O; each subcommand module
//! resolves them into the settings that run and returns an exit code. Every input fault
//! (a bad file, a bad flag, a malformed request) ends with one message per problem on stderr
//! naming the file, line and field, exit status 2, and nothing written.
//!
//! Exit statuses, decided here for every command (README, "Exit statuses"):
//!
//! | status | meaning |
//! |---|---|
//! | 0 | done |
//! | 1 | runs failed, or a regression (`regress`) |
//! | 2 | bad input: a file, a flag, a request, an output directory held by another batch |
//! | 74 | an input/output failure while reading or writing results (disk full, permissions) |
//! | 130 | interrupted (Ctrl-C, SIGTERM, SIGHUP): what finished is written |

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
            eprintln!("phantasis: {}", message(&err));
            ExitCode::from(status(&err))
        }
    }
}

/// Input faults exit 2.
const BAD_INPUT: u8 = 2;

/// A failure to read or write files exits 74 (`EX_IOERR` of sysexits.h).
const IO_FAILURE: u8 = 74;

/// The exit status of an error: [`IO_FAILURE`] when an operating system error on a file is
/// among its causes, else [`BAD_INPUT`]. (Reading an input file is an input fault: those
/// errors carry the file's name and the cause as text, not as an I/O error.)
fn status(err: &anyhow::Error) -> u8 {
    if err
        .chain()
        .any(|cause| cause.downcast_ref::<std::io::Error>().is_some())
    {
        IO_FAILURE
    } else {
        BAD_INPUT
    }
}

/// The error with each cause once: a cause whose text the message already holds (an error
/// that prints its source) is not repeated.
fn message(err: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in err.chain() {
        let part = cause.to_string();
        if !text.contains(&part) {
            if !text.is_empty() {
                text.push_str(": ");
            }
            text.push_str(&part);
        }
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_io_failure_exits_74_with_its_cause_once_and_input_faults_exit_2() {
        let full = std::io::Error::from_raw_os_error(28);
        let cause = full.to_string();
        let err = anyhow::Error::new(phantasis_batch::BatchError::io(
            std::path::Path::new("out/runs.partial.csv"),
            full,
        ));
        let text = message(&err);
        assert_eq!(text.matches(&cause).count(), 1, "{text}");
        assert_eq!(text, format!("out/runs.partial.csv: {cause}"));
        assert_eq!(status(&err), IO_FAILURE);
        let wrapped = err.context("mc");
        assert_eq!(
            message(&wrapped),
            format!("mc: out/runs.partial.csv: {cause}")
        );
        let fault = anyhow::anyhow!("x.toml:3:1: sensor.tp = 1.3 is outside [0, 1]");
        assert_eq!(status(&fault), BAD_INPUT);
    }
}
