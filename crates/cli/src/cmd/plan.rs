//! `phantasis plan --input FILE`: answer one plan request (`planner.md`'s JSON) and print
//! the plan as one JSON document on stdout.
//!
//! `-` reads the request from standard input. A file that cannot be read, JSON that does not
//! parse (reported as `file:line:column: message`, unknown fields included) or a request the
//! planner rejects (`file: objects[0].std[3] = -1 is negative`) is an error: nothing is
//! printed on stdout and the command exits 2.

use std::io::Read;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{anyhow, Context};
use phantasis_runner::model::PlanRequest;
use phantasis_runner::planner::{parse_request, plan, Workspace};

use super::out::outln;

/// Flags of `phantasis plan`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The plan request, JSON (`-` for standard input).
    #[arg(long, value_name = "FILE")]
    pub input: PathBuf,
    /// Print the result indented instead of on one line.
    #[arg(long)]
    pub pretty: bool,
}

/// Reads the request, plans, and prints the result; errors name the file and the field.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let from_stdin = args.input.as_os_str() == "-";
    let name = if from_stdin {
        "<stdin>".to_string()
    } else {
        args.input.display().to_string()
    };
    let text = if from_stdin {
        let mut text = String::new();
        std::io::stdin()
            .read_to_string(&mut text)
            .map_err(|e| anyhow!("{name}: cannot be read: {e}"))?;
        text
    } else {
        std::fs::read_to_string(&args.input).map_err(|e| anyhow!("{name}: cannot be read: {e}"))?
    };
    let request: PlanRequest = parse_request(&text).map_err(|e| anyhow!("{name}:{e}"))?;
    let result = plan(&request, &mut Workspace::new()).map_err(|e| anyhow!("{name}: {e}"))?;
    let json = if args.pretty {
        serde_json::to_string_pretty(&result)
    } else {
        serde_json::to_string(&result)
    }
    .with_context(|| format!("{name}: cannot write the result"))?;
    outln!("{json}").map_err(|e| anyhow!("<stdout>: cannot write the result: {e}"))?;
    Ok(ExitCode::SUCCESS)
}
