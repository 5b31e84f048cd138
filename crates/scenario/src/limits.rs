//! The resource budget of a scenario (see [`phantasis_model::limits`]): a file whose episode
//! would not fit it is refused when it is checked, naming the field, instead of a run that
//! aborts or runs for hours.
//!
//! The limits apply to the whole support of a drawn number, as every check of the file does:
//! the vehicle steps `duration_s / dt_s` with the objects of a run (real objects, phantom
//! sources and the suspect), the number of objects, occluders, crossings and polyline points,
//! and the magnitude of every position (a field in metres, `_m`, and the polyline points) and
//! every speed (`_mps`, `planner.v_max`), and the planner's step and horizon.

use phantasis_model::limits::{
    episode_fault, MAX_ACTORS, MAX_HORIZON_STEPS, MAX_POLYLINE_POINTS, MAX_POSITION_M,
    MAX_SPEED_MPS, MAX_TS_S, MIN_TS_S,
};
use phantasis_model::time::secs_to_micros;
use phantasis_model::PathSpec;

use crate::fields::fmt_num;
use crate::numbers::Numbers;
use crate::parse::Report;
use crate::spec::FileSpec;

/// Reports every limit of [`phantasis_model::limits`] the file breaks.
pub(crate) fn check_budget(file: &FileSpec, numbers: &Numbers, report: &mut Report<'_>) {
    let lists = [
        ("objects", file.objects.len()),
        ("phantoms", file.phantoms.len()),
        ("occluders", file.occluders.len()),
        ("crossings", file.crossings.len()),
    ];
    for (field, len) in lists {
        if len > MAX_ACTORS {
            let message = format!("has {len} entries, above the limit of {MAX_ACTORS}");
            report.field(&[], field, message);
        }
    }
    if let PathSpec::Polyline { points } = &file.road.path {
        if points.len() > MAX_POLYLINE_POINTS {
            let message = format!(
                "has {} points, above the limit of {MAX_POLYLINE_POINTS}",
                points.len()
            );
            report.field(&[], "road.path.points", message);
        }
    }
    let get = |p: &str| numbers.get(p);
    if let (Some(duration), Some(dt)) = (get("episode.duration_s"), get("episode.dt_s")) {
        let (duration_us, dt_us) = (secs_to_micros(duration.hi), secs_to_micros(dt.lo));
        if dt_us > 0 && duration_us > 0 {
            let steps = (duration_us / dt_us) as u64;
            let objects = (file.objects.len() + file.phantoms.len() + 1) as u64;
            if let Some(fault) = episode_fault(steps, objects) {
                let message = format!(
                    "= {} s at episode.dt_s = {} s {fault}",
                    fmt_num(duration.hi),
                    fmt_num(dt.lo)
                );
                report.field(&[], "episode.duration_s", message);
            }
        }
    }
    if let Some(ts) = get("planner.ts") {
        if ts.lo < MIN_TS_S || ts.hi > MAX_TS_S {
            let message = format!(
                "= {} is outside the limits [{MIN_TS_S}, {MAX_TS_S}] s",
                fmt_num(if ts.lo < MIN_TS_S { ts.lo } else { ts.hi })
            );
            report.field(&[], "planner.ts", message);
        }
    }
    if let Some(n) = get("planner.n") {
        if n.hi > MAX_HORIZON_STEPS as f64 {
            let message = format!(
                "= {} is above the limit of {MAX_HORIZON_STEPS} horizon steps",
                fmt_num(n.hi)
            );
            report.field(&[], "planner.n", message);
        }
    }
    for (path, bound, unit) in bounded_paths(numbers) {
        let Some(span) = get(&path) else { continue };
        let widest = if span.lo.abs() > span.hi.abs() {
            span.lo
        } else {
            span.hi
        };
        if widest.abs() > bound {
            let verb = if span.drawn { "can be drawn as" } else { "=" };
            let message = format!(
                "{verb} {} {unit}, beyond the limit of {} {unit}",
                fmt_num(widest),
                fmt_num(bound)
            );
            report.field(&[], &path, message);
        }
    }
}

/// The paths of the positions and speeds of the file with their limit and unit.
fn bounded_paths(numbers: &Numbers) -> Vec<(String, f64, &'static str)> {
    let paths: std::collections::BTreeSet<&String> = numbers
        .values
        .keys()
        .chain(numbers.supports.keys())
        .collect();
    paths
        .into_iter()
        .filter_map(|path| {
            let leaf = path.rsplit('.').next().unwrap_or(path);
            if leaf.ends_with("_m") || path.starts_with("road.path.points") {
                Some((path.clone(), MAX_POSITION_M, "m"))
            } else if leaf.ends_with("_mps") || path == "planner.v_max" {
                Some((path.clone(), MAX_SPEED_MPS, "m/s"))
            } else {
                None
            }
        })
        .collect()
}
