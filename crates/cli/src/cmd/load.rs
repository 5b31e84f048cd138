//! Loading a scenario for a command (every problem of the file on its own line), and the
//! free drive that `sim` and `sense` share.

use std::path::{Path, PathBuf};

use phantasis_runner::frame::Episode;
use phantasis_runner::planner::Workspace;
use phantasis_runner::scenario::{Instance, Scenario};
use phantasis_runner::{draw_instance, episode, Driver};

/// Loads and validates `path`; the error lists every problem, one per line.
pub fn scenario(path: &Path) -> anyhow::Result<Scenario> {
    Scenario::load(path).map_err(|e| anyhow::anyhow!("{e}"))
}

/// A scenario file and a run seed: what `sim` and `sense` take.
#[derive(Debug, clap::Args)]
pub struct DriveArgs {
    /// The scenario file.
    pub file: PathBuf,
    /// Seed of the run (its `[random]` draws and the sensor's).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// Runs the scenario of `args` with no planner: the ego holds its desired speed.
pub fn free_drive(args: &DriveArgs) -> anyhow::Result<(Instance, Episode)> {
    let scenario = scenario(&args.file)?;
    let instance = draw_instance(&scenario, args.seed);
    let record = episode(
        &instance,
        Driver::Free,
        args.seed,
        &mut Workspace::default(),
    )?;
    Ok((instance, record))
}
