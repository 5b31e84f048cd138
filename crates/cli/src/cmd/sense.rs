//! `phantasis sense FILE [--seed N]`: the ego drives at its desired speed with no planner;
//! prints, per sensor cycle, each track's id, position, existence and (for teaching and
//! debugging) the hidden origin of the detection that last updated it.

use std::fmt::Write;
use std::process::ExitCode;

use phantasis_runner::model::time::micros_to_secs;
use phantasis_runner::model::Origin;

/// Arguments of `phantasis sense`: the scenario file and the run's seed.
pub type Args = super::load::DriveArgs;

fn origin(o: Origin) -> String {
    match o {
        Origin::Real(id) => format!("real:{id}"),
        Origin::Phantom(id) => format!("phantom:{id}"),
        Origin::Clutter => "clutter".to_string(),
    }
}

/// Runs the command.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let (instance, record) = super::load::free_drive(args)?;
    // The whole listing first, then one write (a reader that stops early is not a fault).
    let mut out = String::new();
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
    super::out::text(&out)?;
    Ok(ExitCode::SUCCESS)
}
