//! `phantasis merge DIR... --out DIR`: combines the shard directories of `mc --shard K/N` or
//! `sweep --shard K/N` into the results the unsharded command writes, byte for byte (all but
//! the wall-clock `timing.csv`, which is the union of the shards' solve times, and
//! `replans.csv`, made from that union).
//!
//! Every directory is read and checked before anything is written
//! (`phantasis_batch::merge`): shards of another configuration or code version, a
//! shard given twice, shards of different N (overlapping run indices), missing shards
//! (named) and incomplete shards are refused with exit status 2 and one line naming the
//! directories. Exit status: 0; 1 when the merged results hold failed runs (they are
//! written, and the failed seeds named).

use std::path::PathBuf;
use std::process::ExitCode;

use phantasis_batch::merge::{merge, Merged};
use phantasis_batch::row::FailureLine;

use super::load;
use super::out::outln;

/// Flags of `phantasis merge`, as parsed (no I/O).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The shard directories (every shard K/N of one run, each once).
    #[arg(value_name = "DIR", required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output directory of the merged results.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs the command.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let (merged, written) = merge(&args.dirs, &args.out, load::CODE_VERSION)?;
    outln!(
        "{} shards merged into {}: {} files",
        args.dirs.len(),
        args.out.display(),
        written.len()
    )?;
    let failed = match &merged {
        Merged::Mc(batch) => load::report_failures(
            batch
                .failed()?
                .iter()
                .map(|row| FailureLine { cell: None, row }),
        ),
        Merged::Sweep(sweep) => load::report_failures(sweep.failure_lines()),
    };
    Ok(if failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
