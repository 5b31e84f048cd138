//! Validation of a whole parsed file: the range of every number, the consistency between
//! fields, and the `[random]` entries against the fields they draw.
//!
//! Checks that relate two numbers use each number's whole interval: its value, or the
//! support of its distribution when `[random]` draws it. So a file that passes cannot draw
//! an invalid instance. Equalities and divisibilities (rates, the time grid, `v_ref`) cannot
//! hold over an interval; the numbers they involve are fixed (see `fields`).

use std::collections::BTreeMap;

use phantasis_model::time::{micros_to_secs, secs_to_micros};
use phantasis_model::{DetectorRates, MotionModel, PathSpec};

use crate::fields::{check_value, fmt_num, for_each_number, lookup};
use crate::numbers::{Numbers, Span};
use crate::parse::{table_of, RandomEntry, Report};
use crate::spec::FileSpec;
use crate::{geometry, limits};

/// Runs every check of a parsed file; the `[random]` entries of `pinned` draw fields an
/// override fixed, which are checked as their fixed values.
pub(crate) fn check_file(
    file: &FileSpec,
    random: &[RandomEntry],
    pinned: &[String],
    report: &mut Report<'_>,
) {
    check_name(file, report);
    let mut values = BTreeMap::new();
    let mut scratch = file.clone();
    for_each_number(&mut scratch, &mut |n| {
        if let Some(v) = n.slot.get() {
            match check_value(&n.rule, v) {
                Some(message) => report.field(&[], &n.path, message),
                None => {
                    values.insert(n.path, v);
                }
            }
        }
    });
    let supports = check_random(file, random, pinned, report);
    let numbers = Numbers { values, supports };
    check_rates(file.sensor.rates(), "sensor", report);
    if let Some(r) = file.tracker.assumed_rates {
        check_rates(r, "tracker.assumed_rates", report);
    }
    check_informative(file, &numbers, report);
    check_time_grid(&numbers, report);
    check_speeds(file, &numbers, report);
    check_vehicle(&numbers, report);
    check_tracker(file, &numbers, report);
    check_road(file, &numbers, report);
    check_ids(file, report);
    limits::check_budget(file, &numbers, report);
    geometry::check_geometry(file, &numbers, report);
}

fn check_name(file: &FileSpec, report: &mut Report<'_>) {
    let ok = !file.name.is_empty()
        && file
            .name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if !ok {
        let message = format!(
            "= {:?} is not a name of letters, digits, `_` and `-`",
            file.name
        );
        report.field(&[], "name", message);
    }
}

/// Checks each `[random]` entry; returns the supports of the valid ones by field path.
fn check_random(
    file: &FileSpec,
    random: &[RandomEntry],
    pinned: &[String],
    report: &mut Report<'_>,
) -> BTreeMap<String, (f64, f64)> {
    let mut supports = BTreeMap::new();
    for entry in random {
        let Some(dist) = &entry.dist else { continue };
        if pinned.contains(&entry.key) {
            // The file as written passed this check; the draw is discarded.
            continue;
        }
        let shown = format!("random.\"{}\"", entry.key);
        if report.failed.contains(table_of(&entry.key)) {
            continue;
        }
        if let Some(problem) = dist.own_problem() {
            report.push_at(entry.position, &shown, format!("= {dist} {problem}"));
            continue;
        }
        let Some((rule, _)) = lookup(file, &entry.key) else {
            let message = format!(
                "names no number of the file (`{}` is not a field)",
                entry.key
            );
            report.push_at(entry.position, &shown, message);
            continue;
        };
        if let Some(why) = &rule.fixed {
            let message = format!("cannot be drawn: {} {why}", entry.key);
            report.push_at(entry.position, &shown, message);
            continue;
        }
        if let Some(problem) = dist.support_problem(&rule, &entry.key) {
            report.push_at(entry.position, &shown, format!("= {dist} {problem}"));
            continue;
        }
        supports.insert(entry.key.clone(), dist.support());
    }
    supports
}

/// `tn = 1 - fp` and `fn = 1 - tp` when given, to [`DetectorRates::CONSISTENCY_TOL`].
fn check_rates(rates: DetectorRates, at: &str, report: &mut Report<'_>) {
    let in_range = |x: f64| x.is_finite() && (0.0..=1.0).contains(&x);
    if !(in_range(rates.tp) && in_range(rates.fp)) {
        return;
    }
    let pairs = [
        ("tn", rates.tn, "fp", DetectorRates { fn_: None, ..rates }),
        ("fn", rates.fn_, "tp", DetectorRates { tn: None, ..rates }),
    ];
    for (name, value, other, alone) in pairs {
        let Some(value) = value.filter(|v| in_range(*v)) else {
            continue;
        };
        if alone.validate().is_err() {
            let complement = 1.0 - if other == "fp" { rates.fp } else { rates.tp };
            let message = format!(
                "= {} disagrees with 1 - {at}.{other} = {}",
                fmt_num(value),
                fmt_num(complement)
            );
            report.field(&[], &format!("{at}.{name}"), message);
        }
    }
}

/// The rates the existence filter uses (the assumed ones, else the sensor's) let it update:
/// with `tp = fp = 0` a detection is impossible under both hypotheses, with `tp = fp = 1` a
/// miss, and the filter could never move.
fn check_informative(file: &FileSpec, numbers: &Numbers, report: &mut Report<'_>) {
    let at = if file.tracker.assumed_rates.is_some() {
        "tracker.assumed_rates"
    } else {
        "sensor"
    };
    let (Some(tp), Some(fp)) = (
        numbers.get(&format!("{at}.tp")),
        numbers.get(&format!("{at}.fp")),
    ) else {
        return;
    };
    if tp.drawn || fp.drawn || tp.lo != fp.lo || !(tp.lo == 0.0 || tp.lo == 1.0) {
        return;
    }
    let what = if tp.lo == 0.0 {
        "a detection"
    } else {
        "a miss"
    };
    let message = format!(
        "= {} with {at}.tp = {}: {what} is impossible under both hypotheses, so the \
         existence filter cannot update",
        fmt_num(fp.lo),
        fmt_num(tp.lo)
    );
    report.field(&["tracker", "sensor"], &format!("{at}.fp"), message);
}

/// dt divides the sensor cycle, the cycle divides the replanning period `pin · ts`, the
/// duration is a whole number of replanning periods, and `n >= 2·pin + 4`.
fn check_time_grid(numbers: &Numbers, report: &mut Report<'_>) {
    let get = |p: &str| numbers.get(p).map(|s| s.lo);
    let (Some(pin), Some(n)) = (get("planner.pin"), get("planner.n")) else {
        return;
    };
    let (pin, n) = (pin as i64, n as i64);
    let least = pin.saturating_mul(2).saturating_add(4);
    if n < least {
        let message = format!("= {n} is below 2 · planner.pin + 4 = {least}");
        report.field(&[], "planner.n", message);
    }
    let us = |p: &str| get(p).map(secs_to_micros);
    let (Some(dt), Some(cycle), Some(ts), Some(duration)) = (
        us("episode.dt_s"),
        us("sensor.cycle_s"),
        us("planner.ts"),
        us("episode.duration_s"),
    ) else {
        return;
    };
    let secs = |us: i64| fmt_num(micros_to_secs(us));
    // Zero would only come from a step below 1 µs, which its own check reports.
    let divides = |step: i64, whole: i64| step > 0 && whole % step == 0;
    if !divides(dt, cycle) {
        let message = format!(
            "= {} does not divide sensor.cycle_s = {}",
            secs(dt),
            secs(cycle)
        );
        report.field(&["sensor"], "episode.dt_s", message);
    }
    let Some(replan) = pin.checked_mul(ts) else {
        let message =
            format!("= {pin} makes the replanning period planner.pin · planner.ts too long");
        report.field(&[], "planner.pin", message);
        return;
    };
    let period = format!(
        "the replanning period planner.pin · planner.ts = {} s",
        secs(replan)
    );
    if !divides(cycle, replan) {
        let message = format!("= {} does not divide {period}", secs(cycle));
        report.field(&["planner"], "sensor.cycle_s", message);
    }
    if !divides(replan, duration) {
        let message = format!("= {} is not a multiple of {period}", secs(duration));
        report.field(&["planner"], "episode.duration_s", message);
    }
}

/// `a <= b` over both intervals: the largest `a` may not exceed the smallest `b`.
fn at_most(numbers: &Numbers, a: &str, b: &str, report: &mut Report<'_>) {
    let (Some(x), Some(y)) = (numbers.get(a), numbers.get(b)) else {
        return;
    };
    if x.hi > y.lo {
        report.field(&[table_of(b)], a, above(x, y, b));
    }
}

fn above(x: Span, y: Span, b: &str) -> String {
    let left = if x.drawn {
        format!("can be drawn up to {}, above", fmt_num(x.hi))
    } else {
        format!("= {} is above", fmt_num(x.hi))
    };
    let right = if y.drawn {
        format!("{b}, which can be drawn as low as {}", fmt_num(y.lo))
    } else {
        format!("{b} = {}", fmt_num(y.lo))
    };
    format!("{left} {right}")
}

fn check_speeds(file: &FileSpec, numbers: &Numbers, report: &mut Report<'_>) {
    at_most(numbers, "ego.desired_speed_mps", "planner.v_max", report);
    if file.ego.initial_speed_mps.is_some()
        || numbers.supports.contains_key("ego.initial_speed_mps")
    {
        at_most(numbers, "ego.initial_speed_mps", "planner.v_max", report);
    }
    if file.v_ref_given {
        let (v_ref, desired) = (file.planner.v_ref, file.ego.desired_speed_mps);
        if v_ref.is_finite() && (v_ref - desired).abs() > 1e-9 {
            let message = format!(
                "= {} disagrees with ego.desired_speed_mps = {} (planner.v_ref follows the desired speed; leave it out)",
                fmt_num(v_ref),
                fmt_num(desired)
            );
            report.field(&["ego"], "planner.v_ref", message);
        }
    }
}

fn check_vehicle(numbers: &Numbers, report: &mut Report<'_>) {
    at_most(
        numbers,
        "ego.vehicle.wheelbase_m",
        "ego.vehicle.rear_axle_to_front_m",
        report,
    );
    at_most(
        numbers,
        "ego.vehicle.rear_axle_to_front_m",
        "ego.vehicle.length_m",
        report,
    );
    // The planner may not ask for more than the vehicle can do.
    at_most(
        numbers,
        "ego.vehicle.accel_min_mps2",
        "planner.a_min",
        report,
    );
    at_most(
        numbers,
        "planner.a_max",
        "ego.vehicle.accel_max_mps2",
        report,
    );
    at_most(numbers, "planner.p_release", "planner.p_confirm", report);
    at_most(numbers, "planner.b_safe", "planner.b_z", report);
    at_most(numbers, "planner.b_hypothetical", "planner.b_z", report);
    if let (Some(b), Some(a)) = (numbers.get("planner.b_z"), numbers.get("planner.a_min")) {
        if b.hi > -a.hi {
            let shown = Span {
                lo: -a.hi,
                hi: -a.lo,
                drawn: a.drawn,
            };
            report.field(
                &["planner"],
                "planner.b_z",
                above(b, shown, "-planner.a_min"),
            );
        }
    }
    if let (Some(b), Some(a)) = (
        numbers.get("planner.b_safe"),
        numbers.get("ego.vehicle.accel_min_mps2"),
    ) {
        if b.hi > -a.hi {
            let shown = Span {
                lo: -a.hi,
                hi: -a.lo,
                drawn: a.drawn,
            };
            let message = above(b, shown, "-ego.vehicle.accel_min_mps2");
            report.field(&["ego"], "planner.b_safe", message);
        }
    }
}

/// The publication rule's M at most its N; under the IMM, the steady model not noisier than
/// the maneuvering one.
fn check_tracker(file: &FileSpec, numbers: &Numbers, report: &mut Report<'_>) {
    at_most(
        numbers,
        "tracker.publish_hits",
        "tracker.publish_cycles",
        report,
    );
    if file.tracker.motion_model == MotionModel::Imm {
        at_most(
            numbers,
            "tracker.steady_accel_noise_mps2",
            "tracker.accel_noise_mps2",
            report,
        );
    }
}

fn check_road(file: &FileSpec, numbers: &Numbers, report: &mut Report<'_>) {
    let length = match &file.road.path {
        PathSpec::Straight { .. } | PathSpec::Arc { .. } => numbers
            .get("road.path.length_m")
            .map(|s| (s.lo, "road.path.length_m")),
        PathSpec::Polyline { points } => {
            if points.len() < 2 {
                let message = format!("has {} point(s); a polyline needs at least 2", points.len());
                report.field(&[], "road.path.points", message);
                return;
            }
            let mut total = 0.0;
            for (i, w) in points.windows(2).enumerate() {
                let step = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
                if step.is_finite() && step == 0.0 {
                    let message = format!(
                        "= [{}, {}] repeats the point before it",
                        fmt_num(w[1][0]),
                        fmt_num(w[1][1])
                    );
                    report.field(&[], &format!("road.path.points[{}]", i + 1), message);
                }
                total += step;
            }
            total.is_finite().then_some((total, "road.path.points"))
        }
    };
    let (Some((length, field)), Some(v_max), Some(duration)) = (
        length,
        numbers.get("planner.v_max"),
        numbers.get("episode.duration_s"),
    ) else {
        return;
    };
    let reach = v_max.hi * duration.hi;
    if length < reach {
        let what = if field == "road.path.points" {
            "span"
        } else {
            "="
        };
        let message = format!(
            "{what} {} m is shorter than planner.v_max · episode.duration_s = {} m, the farthest the ego can drive",
            fmt_num(length),
            fmt_num(reach)
        );
        report.field(&["planner", "episode"], field, message);
    }
}

/// Ids are unique over the real objects, the phantom sources and the suspect.
fn check_ids(file: &FileSpec, report: &mut Report<'_>) {
    let mut seen: BTreeMap<u32, String> = BTreeMap::new();
    let ids = file
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| (o.id, format!("objects[{i}].id")))
        .chain(
            file.phantoms
                .iter()
                .enumerate()
                .map(|(i, g)| (g.id, format!("phantoms[{i}].id"))),
        )
        .chain([(file.suspect.id, "suspect.id".to_string())]);
    for (id, path) in ids {
        if let Some(first) = seen.get(&id) {
            let message = format!("= {id} is already used by {first}");
            report.field(&[table_of(first)], &path, message);
        } else {
            seen.insert(id, path);
        }
    }
    let mut lanes: BTreeMap<u32, String> = BTreeMap::new();
    for (i, lane) in file.crossings.iter().enumerate() {
        let path = format!("crossings[{i}].id");
        if let Some(first) = lanes.get(&lane.id) {
            let message = format!("= {} is already used by {first}", lane.id);
            report.field(&[], &path, message);
        } else {
            lanes.insert(lane.id, path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::Kind;

    #[test]
    fn kind_of_timing_fields_is_micros() {
        let file = FileSpec::placeholder();
        for p in [
            "episode.dt_s",
            "sensor.cycle_s",
            "planner.ts",
            "episode.duration_s",
        ] {
            let (rule, _) = lookup(&file, p).unwrap();
            assert_eq!(rule.kind, Kind::Micros, "{p}");
            assert!(rule.fixed.is_some(), "{p}");
        }
    }
}
