//! `phantasis sim FILE [--seed N]`: the ego drives its path at its desired speed with no
//! planner; prints where it ended, its speed, and whether and when it hit a real object.

use std::process::ExitCode;

use phantasis_runner::model::time::micros_to_secs;

use super::out::outln;

/// Arguments of `phantasis sim`: the scenario file and the run's seed.
pub type Args = super::load::DriveArgs;

/// Runs the command.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let (instance, record) = super::load::free_drive(args)?;
    let last = record
        .frames
        .last()
        .ok_or_else(|| anyhow::anyhow!("the episode recorded no frame"))?;
    outln!(
        "scenario   {} (seed {}, suspect {})",
        instance.name,
        args.seed,
        if instance.suspect.real {
            "real"
        } else {
            "phantom"
        }
    )?;
    outln!(
        "ended at   t = {:.2} s, s = {:.2} m, x = {:.2} m, y = {:.2} m",
        micros_to_secs(last.t_us),
        last.ego_front_s,
        last.ego.x,
        last.ego.y
    )?;
    outln!("speed      {:.2} m/s", last.ego.v)?;
    match &record.collision {
        Some(c) => outln!(
            "collision  yes: object {} at t = {:.2} s, relative speed {:.2} m/s",
            c.object_id,
            micros_to_secs(c.t_us),
            c.relative_speed_mps
        )?,
        None => outln!("collision  no")?,
    }
    Ok(ExitCode::SUCCESS)
}
