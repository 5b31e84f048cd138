//! `phantasis sense FILE [--seed N]`: the ego drives at its desired speed with no planner;
//! prints, per sensor cycle, each track's id, position, existence and (for teaching and
//! debugging) the hidden origin of the detection that last updated it.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use phantasis_runner::model::time::micros_to_secs;
use phantasis_runner::model::Origin;
use phantasis_runner::planner::Workspace;
use phantasis_runner::{draw_instance, episode, Driver};

/// Arguments of `phantasis sense`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario file.
    pub file: PathBuf,
    /// Seed of the run (its `[random]` draws and the sensor's).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

fn origin(o: Origin) -> String {
    match o {
        Origin::Real(id) => format!("real:{id}"),
        Origin::Phantom(id) => format!("phantom:{id}"),
        Origin::Clutter => "clutter".to_string(),
    }
}

/// Runs the command.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let scenario = super::load::scenario(&args.file)?;
    let instance = draw_instance(&scenario, args.seed);
    let record = episode(
        &instance,
        Driver::Free,
        args.seed,
        &mut Workspace::default(),
    )?;
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    writeln!(
        out,
        "# scenario {} seed {} suspect {}",
        instance.name,
        args.seed,
        origin(record.suspect_origin)
    )?;
    writeln!(
        out,
        "{:>8} {:>6} {:>10} {:>10} {:>9} {:>10}  origin",
        "t_s", "track", "x_m", "y_m", "existence", "detections"
    )?;
    for cycle in &record.sensor {
        for track in &cycle.tracks {
            writeln!(
                out,
                "{:>8.2} {:>6} {:>10.2} {:>10.2} {:>9.4} {:>10}  {}",
                micros_to_secs(cycle.t_us),
                track.id,
                track.x,
                track.y,
                track.existence,
                track.detections,
                origin(track.origin)
            )?;
        }
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}
