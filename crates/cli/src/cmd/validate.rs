//! `phantasis validate FILE...`: check scenario files without running them.
//!
//! Prints `<file>: ok` on stdout for each valid file and one line per problem on stderr for
//! the others (`scenarios/x.toml:14:1: sensor.tp = 1.3 is outside [0, 1]`); exits 0 when
//! every file is valid, 2 otherwise.

use std::path::PathBuf;
use std::process::ExitCode;

use phantasis_runner::scenario::validate_files;

use super::out::outln;

/// Flags of `phantasis validate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario files to check.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
}

/// Checks every file and reports; the exit status is 0 when all are valid, else 2.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let validation = validate_files(&args.files);
    for line in &validation.ok {
        outln!("{line}")?;
    }
    for problem in &validation.problems {
        eprintln!("{problem}");
    }
    Ok(ExitCode::from(validation.exit_code()))
}
