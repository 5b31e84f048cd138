//! The registry of every number of a scenario file: its dotted path, its valid range, and
//! whether `[random]` may draw it.
//!
//! One function, [`for_each_number`], walks the parsed file and hands out each number with
//! its rule and a mutable slot. Range validation, the lookup of `[random]` keys, the check of
//! a distribution's support and the application of a draw all go through it, so a field's
//! rule is written exactly once.

use std::fmt;

use phantasis_model::{LateralMotion, PathSpec, SpeedProfile};

use crate::spec::FileSpec;

/// One end of a range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum End {
    /// The end value belongs to the range.
    Closed(f64),
    /// The end value does not belong to the range.
    Open(f64),
    /// No bound on this side.
    Unbounded,
}

/// An interval of valid values of a number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Range {
    pub lo: End,
    pub hi: End,
}

impl Range {
    pub const ANY: Range = Range {
        lo: End::Unbounded,
        hi: End::Unbounded,
    };
    pub const POSITIVE: Range = Range {
        lo: End::Open(0.0),
        hi: End::Unbounded,
    };
    pub const NON_NEGATIVE: Range = Range {
        lo: End::Closed(0.0),
        hi: End::Unbounded,
    };
    pub const NEGATIVE: Range = Range {
        lo: End::Unbounded,
        hi: End::Open(0.0),
    };
    pub const PROBABILITY: Range = Range {
        lo: End::Closed(0.0),
        hi: End::Closed(1.0),
    };

    /// Whether `x` (finite) lies in the range.
    pub fn contains(&self, x: f64) -> bool {
        let above = match self.lo {
            End::Closed(lo) => x >= lo,
            End::Open(lo) => x > lo,
            End::Unbounded => true,
        };
        let below = match self.hi {
            End::Closed(hi) => x <= hi,
            End::Open(hi) => x < hi,
            End::Unbounded => true,
        };
        x.is_finite() && above && below
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.lo {
            End::Closed(lo) => write!(f, "[{lo}, ")?,
            End::Open(lo) => write!(f, "({lo}, ")?,
            End::Unbounded => f.write_str("(-inf, ")?,
        }
        match self.hi {
            End::Closed(hi) => write!(f, "{hi}]"),
            End::Open(hi) => write!(f, "{hi})"),
            End::Unbounded => f.write_str("inf)"),
        }
    }
}

/// What kind of values a number takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// Any real number in the range.
    Real,
    /// A duration or step that must be a whole number of microseconds.
    Micros,
    /// A whole number.
    Integer,
}

/// The rule of one number of the file.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Rule {
    pub range: Range,
    pub kind: Kind,
    /// Why `[random]` may not draw this number (`None`: it may).
    pub fixed: Option<String>,
}

/// A mutable view of one number in the parsed file.
pub(crate) enum Slot<'a> {
    Real(&'a mut f64),
    /// An optional number; `None` when the file omits it.
    Optional(&'a mut Option<f64>),
    Count(&'a mut usize),
    Id(&'a mut u32),
}

impl Slot<'_> {
    /// The current value, `None` for an omitted optional number.
    pub fn get(&self) -> Option<f64> {
        match self {
            Slot::Real(x) => Some(**x),
            Slot::Optional(x) => **x,
            Slot::Count(n) => Some(**n as f64),
            Slot::Id(n) => Some(f64::from(**n)),
        }
    }

    /// Stores a drawn value (whole numbers are only ever drawn for counts, exactly).
    pub fn set(&mut self, value: f64) {
        match self {
            Slot::Real(x) => **x = value,
            Slot::Optional(x) => **x = Some(value),
            Slot::Count(n) => **n = value.round().max(0.0) as usize,
            Slot::Id(n) => **n = value.round().clamp(0.0, f64::from(u32::MAX)) as u32,
        }
    }
}

/// One number handed out by [`for_each_number`].
pub(crate) struct Number<'a> {
    pub path: String,
    pub slot: Slot<'a>,
    pub rule: Rule,
}

struct Walker<'v> {
    visit: &'v mut dyn FnMut(Number<'_>),
}

impl Walker<'_> {
    fn put(
        &mut self,
        path: String,
        slot: Slot<'_>,
        range: Range,
        kind: Kind,
        fixed: Option<String>,
    ) {
        (self.visit)(Number {
            path,
            slot,
            rule: Rule { range, kind, fixed },
        });
    }

    fn real(&mut self, path: impl Into<String>, x: &mut f64, range: Range) {
        self.put(path.into(), Slot::Real(x), range, Kind::Real, None);
    }

    fn fixed_real(&mut self, path: impl Into<String>, x: &mut f64, range: Range, why: &str) {
        self.put(
            path.into(),
            Slot::Real(x),
            range,
            Kind::Real,
            Some(why.to_string()),
        );
    }

    fn step(&mut self, path: &str, x: &mut f64) {
        self.put(
            path.into(),
            Slot::Real(x),
            Range::POSITIVE,
            Kind::Micros,
            Some(TIME_GRID.into()),
        );
    }

    fn id(&mut self, path: String, x: &mut u32) {
        let why = Some("is an identifier".to_string());
        self.put(path, Slot::Id(x), Range::NON_NEGATIVE, Kind::Integer, why);
    }

    /// A negative along-path speed is an oncoming object.
    fn speed(&mut self, at: &str, speed: &mut SpeedProfile) {
        match speed {
            SpeedProfile::Stopped => {}
            SpeedProfile::Constant { speed_mps } => {
                self.real(format!("{at}.speed.speed_mps"), speed_mps, Range::ANY);
            }
            SpeedProfile::Brake {
                speed_mps,
                at_s,
                decel_mps2,
            } => {
                self.real(format!("{at}.speed.speed_mps"), speed_mps, Range::ANY);
                self.real(format!("{at}.speed.at_s"), at_s, Range::NON_NEGATIVE);
                self.real(
                    format!("{at}.speed.decel_mps2"),
                    decel_mps2,
                    Range::POSITIVE,
                );
            }
        }
    }

    fn lateral(&mut self, at: &str, lateral: &mut LateralMotion) {
        match lateral {
            LateralMotion::Keep => {}
            LateralMotion::Change {
                at_s,
                duration_s,
                to_d_m,
            } => {
                self.real(format!("{at}.lateral.at_s"), at_s, Range::NON_NEGATIVE);
                self.real(
                    format!("{at}.lateral.duration_s"),
                    duration_s,
                    Range::POSITIVE,
                );
                self.real(format!("{at}.lateral.to_d_m"), to_d_m, Range::ANY);
            }
            LateralMotion::Cross {
                at_s,
                speed_mps,
                stop_d_m,
                decel_mps2,
            } => {
                self.real(format!("{at}.lateral.at_s"), at_s, Range::NON_NEGATIVE);
                self.real(
                    format!("{at}.lateral.speed_mps"),
                    speed_mps,
                    Range::POSITIVE,
                );
                self.real(format!("{at}.lateral.stop_d_m"), stop_d_m, Range::ANY);
                self.real(
                    format!("{at}.lateral.decel_mps2"),
                    decel_mps2,
                    Range::NON_NEGATIVE,
                );
            }
        }
    }
}

const TIME_GRID: &str = "fixes the time grid";
const RATE_TN: &str = "must equal 1 - fp";
const RATE_FN: &str = "must equal 1 - tp";

/// Hands every number of `file` to `visit`, in a fixed order.
pub(crate) fn for_each_number(file: &mut FileSpec, visit: &mut dyn FnMut(Number<'_>)) {
    let mut w = Walker { visit };
    let (pos, non_neg, any) = (Range::POSITIVE, Range::NON_NEGATIVE, Range::ANY);

    w.step("episode.duration_s", &mut file.episode.duration_s);
    w.step("episode.dt_s", &mut file.episode.dt_s);

    w.real("road.lane_width_m", &mut file.road.lane_width_m, pos);
    match &mut file.road.path {
        PathSpec::Straight { length_m } => w.real("road.path.length_m", length_m, pos),
        PathSpec::Arc {
            curvature_1pm,
            length_m,
        } => {
            w.real("road.path.curvature_1pm", curvature_1pm, any);
            w.real("road.path.length_m", length_m, pos);
        }
        PathSpec::Polyline { points } => {
            for (i, point) in points.iter_mut().enumerate() {
                for (j, c) in point.iter_mut().enumerate() {
                    let path = format!("road.path.points[{i}][{j}]");
                    w.fixed_real(path, c, any, "is a polyline point");
                }
            }
        }
    }

    let ego = &mut file.ego;
    let v_ref_fixed = file
        .v_ref_given
        .then(|| "is tied to planner.v_ref, which the file gives".into());
    w.put(
        "ego.desired_speed_mps".into(),
        Slot::Real(&mut ego.desired_speed_mps),
        pos,
        Kind::Real,
        v_ref_fixed,
    );
    w.put(
        "ego.initial_speed_mps".into(),
        Slot::Optional(&mut ego.initial_speed_mps),
        non_neg,
        Kind::Real,
        None,
    );
    let v = &mut ego.vehicle;
    w.real("ego.vehicle.wheelbase_m", &mut v.wheelbase_m, pos);
    w.real("ego.vehicle.length_m", &mut v.length_m, pos);
    w.real("ego.vehicle.width_m", &mut v.width_m, pos);
    w.real(
        "ego.vehicle.rear_axle_to_front_m",
        &mut v.rear_axle_to_front_m,
        pos,
    );
    w.real("ego.vehicle.accel_lag_s", &mut v.accel_lag_s, pos);
    w.real(
        "ego.vehicle.accel_min_mps2",
        &mut v.accel_min_mps2,
        Range::NEGATIVE,
    );
    w.real("ego.vehicle.accel_max_mps2", &mut v.accel_max_mps2, pos);
    let steer = Range {
        lo: End::Open(0.0),
        hi: End::Open(std::f64::consts::FRAC_PI_2),
    };
    w.real("ego.vehicle.steer_max_rad", &mut v.steer_max_rad, steer);
    w.real(
        "ego.vehicle.steer_rate_max_radps",
        &mut v.steer_rate_max_radps,
        pos,
    );

    let c = &mut file.controller;
    w.real("controller.k_speed", &mut c.k_speed, non_neg);
    w.real("controller.k_position", &mut c.k_position, non_neg);
    w.real("controller.lookahead_min_m", &mut c.lookahead_min_m, pos);
    w.real(
        "controller.lookahead_time_s",
        &mut c.lookahead_time_s,
        non_neg,
    );

    let s = &mut file.sensor;
    w.step("sensor.cycle_s", &mut s.cycle_s);
    w.real("sensor.range_m", &mut s.range_m, pos);
    let half = Range {
        lo: End::Open(0.0),
        hi: End::Closed(180.0),
    };
    w.real("sensor.half_angle_deg", &mut s.half_angle_deg, half);
    rates(
        &mut w, "sensor", &mut s.tp, &mut s.fp, &mut s.tn, &mut s.fn_,
    );
    w.real("sensor.clutter_mean", &mut s.clutter_mean, non_neg);
    w.real("sensor.pos_noise_m", &mut s.pos_noise_m, non_neg);
    w.real("sensor.vel_noise_mps", &mut s.vel_noise_mps, non_neg);

    let t = &mut file.tracker;
    w.real(
        "tracker.p_survive",
        &mut t.p_survive,
        Range {
            lo: End::Open(0.0),
            hi: End::Closed(1.0),
        },
    );
    w.real(
        "tracker.birth_prior",
        &mut t.birth_prior,
        Range {
            lo: End::Open(0.0),
            hi: End::Open(1.0),
        },
    );
    w.real(
        "tracker.p_delete",
        &mut t.p_delete,
        Range {
            lo: End::Closed(0.0),
            hi: End::Open(1.0),
        },
    );
    w.real("tracker.gate_chi2", &mut t.gate_chi2, pos);
    if let Some(r) = &mut t.assumed_rates {
        rates(
            &mut w,
            "tracker.assumed_rates",
            &mut r.tp,
            &mut r.fp,
            &mut r.tn,
            &mut r.fn_,
        );
    }
    w.real("tracker.accel_noise_mps2", &mut t.accel_noise_mps2, non_neg);
    w.real(
        "tracker.steady_accel_noise_mps2",
        &mut t.steady_accel_noise_mps2,
        non_neg,
    );
    w.real(
        "tracker.mode_switch_p",
        &mut t.mode_switch_p,
        Range {
            lo: End::Open(0.0),
            hi: End::Open(1.0),
        },
    );
    w.real("tracker.motion_z", &mut t.motion_z, non_neg);
    w.real("tracker.speed_std_mps", &mut t.speed_std_mps, non_neg);
    w.real("tracker.presence_z", &mut t.presence_z, non_neg);
    let cycles = Range {
        lo: End::Closed(1.0),
        hi: End::Closed(phantasis_model::TrackerSettings::MAX_PUBLISH_CYCLES as f64),
    };
    for (path, count) in [
        ("tracker.publish_hits", &mut t.publish_hits),
        ("tracker.publish_cycles", &mut t.publish_cycles),
    ] {
        w.put(path.into(), Slot::Count(count), cycles, Kind::Integer, None);
    }
    let misses = Range {
        lo: End::Closed(0.0),
        hi: End::Closed(phantasis_model::TrackerSettings::MAX_PUBLISH_CYCLES as f64),
    };
    w.put(
        "tracker.delete_misses".into(),
        Slot::Count(&mut t.delete_misses),
        misses,
        Kind::Integer,
        None,
    );

    let p = &mut file.planner;
    w.step("planner.ts", &mut p.ts);
    w.put(
        "planner.n".into(),
        Slot::Count(&mut p.n),
        non_neg,
        Kind::Integer,
        Some(TIME_GRID.into()),
    );
    let at_least_one = Range {
        lo: End::Closed(1.0),
        hi: End::Unbounded,
    };
    w.put(
        "planner.pin".into(),
        Slot::Count(&mut p.pin),
        at_least_one,
        Kind::Integer,
        Some(TIME_GRID.into()),
    );
    w.fixed_real(
        "planner.v_ref",
        &mut p.v_ref,
        pos,
        "follows ego.desired_speed_mps",
    );
    w.real("planner.v_max", &mut p.v_max, pos);
    w.real("planner.a_min", &mut p.a_min, Range::NEGATIVE);
    w.real("planner.a_max", &mut p.a_max, pos);
    w.real("planner.w_v", &mut p.w_v, non_neg);
    w.real("planner.w_a", &mut p.w_a, non_neg);
    w.real("planner.w_j", &mut p.w_j, non_neg);
    w.real("planner.d0", &mut p.d0, non_neg);
    w.real("planner.time_gap", &mut p.time_gap, non_neg);
    w.real("planner.t_react", &mut p.t_react, non_neg);
    w.real("planner.b_safe", &mut p.b_safe, pos);
    w.real("planner.b_z", &mut p.b_z, pos);
    w.real("planner.b_comfort", &mut p.b_comfort, non_neg);
    w.real("planner.b_obj", &mut p.b_obj, pos);
    w.real("planner.truncation_k", &mut p.truncation_k, pos);
    w.real(
        "planner.p_confirm",
        &mut p.p_confirm,
        Range {
            lo: End::Open(0.0),
            hi: End::Closed(1.0),
        },
    );
    w.real(
        "planner.p_release",
        &mut p.p_release,
        Range {
            lo: End::Closed(0.0),
            hi: End::Closed(1.0),
        },
    );
    w.real("planner.risk_weight", &mut p.risk_weight, non_neg);
    w.real("planner.d_comfort", &mut p.d_comfort, non_neg);
    w.real("planner.trust_region", &mut p.trust_region, pos);
    w.put(
        "planner.risk_iterations".into(),
        Slot::Count(&mut p.risk_iterations),
        at_least_one,
        Kind::Integer,
        None,
    );
    w.real("planner.j_z", &mut p.j_z, pos);
    w.real("planner.reinit_tolerance", &mut p.reinit_tolerance, pos);
    w.real("planner.noise_tol", &mut p.noise_tol, non_neg);
    w.put(
        "planner.b_hypothetical".into(),
        Slot::Optional(&mut p.b_hypothetical),
        pos,
        Kind::Real,
        None,
    );
    w.real("planner.conflict_margin", &mut p.conflict_margin, non_neg);

    for (i, o) in file.objects.iter_mut().enumerate() {
        let at = format!("objects[{i}]");
        w.id(format!("{at}.id"), &mut o.id);
        w.real(format!("{at}.s_m"), &mut o.s_m, any);
        w.real(format!("{at}.d_m"), &mut o.d_m, any);
        w.real(format!("{at}.length_m"), &mut o.length_m, pos);
        w.real(format!("{at}.width_m"), &mut o.width_m, pos);
        w.speed(&at, &mut o.speed);
        w.lateral(&at, &mut o.lateral);
        w.real(format!("{at}.appear_s"), &mut o.appear_s, non_neg);
    }

    for (i, g) in file.phantoms.iter_mut().enumerate() {
        let at = format!("phantoms[{i}]");
        w.id(format!("{at}.id"), &mut g.id);
        w.real(format!("{at}.s_m"), &mut g.s_m, any);
        w.real(format!("{at}.d_m"), &mut g.d_m, any);
        w.real(format!("{at}.length_m"), &mut g.length_m, pos);
        w.real(format!("{at}.width_m"), &mut g.width_m, pos);
        w.real(format!("{at}.speed_mps"), &mut g.speed_mps, any);
        w.real(format!("{at}.start_s"), &mut g.start_s, non_neg);
        w.real(format!("{at}.duration_s"), &mut g.duration_s, pos);
    }

    for (i, o) in file.occluders.iter_mut().enumerate() {
        let at = format!("occluders[{i}]");
        w.real(format!("{at}.s_m"), &mut o.s_m, any);
        w.real(format!("{at}.d_m"), &mut o.d_m, any);
        w.real(format!("{at}.length_m"), &mut o.length_m, pos);
        w.real(format!("{at}.width_m"), &mut o.width_m, pos);
    }

    for (i, c) in file.crossings.iter_mut().enumerate() {
        let at = format!("crossings[{i}]");
        w.id(format!("{at}.id"), &mut c.id);
        w.real(format!("{at}.s_m"), &mut c.s_m, any);
        w.real(format!("{at}.width_m"), &mut c.width_m, pos);
        w.real(format!("{at}.speed_limit_mps"), &mut c.speed_limit_mps, pos);
    }

    let o = &mut file.occlusion;
    w.real("occlusion.b_comfort_mps2", &mut o.b_comfort_mps2, pos);
    w.real("occlusion.release_window_s", &mut o.release_window_s, pos);
    w.real(
        "occlusion.release_decel_mps2",
        &mut o.release_decel_mps2,
        pos,
    );
    w.real("occlusion.a_clear_mps2", &mut o.a_clear_mps2, pos);
    w.real(
        "occlusion.detect_latency_s",
        &mut o.detect_latency_s,
        non_neg,
    );
    w.real("occlusion.lane_step_m", &mut o.lane_step_m, pos);
    w.real("occlusion.length_m", &mut o.length_m, pos);

    if let Some(it) = file.intention.as_mut() {
        let open = Range {
            lo: End::Open(0.0),
            hi: End::Open(1.0),
        };
        w.real("intention.prior_go", &mut it.prior_go, open);
        w.real("intention.window_s", &mut it.window_s, pos);
        w.real("intention.sigma_mps2", &mut it.sigma_mps2, pos);
        w.real("intention.yield_decel_mps2", &mut it.yield_decel_mps2, pos);
        w.real(
            "intention.p_braking_if_yield",
            &mut it.p_braking_if_yield,
            open,
        );
        w.real(
            "intention.h_max_nats",
            &mut it.h_max_nats,
            Range {
                lo: End::Open(0.0),
                hi: End::Closed(std::f64::consts::LN_2),
            },
        );
    }

    let q = &mut file.suspect;
    w.id("suspect.id".into(), &mut q.id);
    w.real("suspect.p_real", &mut q.p_real, Range::PROBABILITY);
    w.real("suspect.ghost_duration_s", &mut q.ghost_duration_s, pos);
    w.real("suspect.s_m", &mut q.s_m, any);
    w.real("suspect.d_m", &mut q.d_m, any);
    w.real("suspect.length_m", &mut q.length_m, pos);
    w.real("suspect.width_m", &mut q.width_m, pos);
    w.speed("suspect", &mut q.speed);
    w.lateral("suspect", &mut q.lateral);
    w.real("suspect.appear_s", &mut q.appear_s, non_neg);
}

/// The four rates of a detector table; a rate whose complement is given is tied to it.
fn rates(
    w: &mut Walker<'_>,
    at: &str,
    tp: &mut f64,
    fp: &mut f64,
    tn: &mut Option<f64>,
    fn_: &mut Option<f64>,
) {
    let prob = Range::PROBABILITY;
    let tied = |other: &str, given: bool| {
        given.then(|| format!("is tied to {at}.{other}, which the file gives"))
    };
    let tp_fixed = tied("fn", fn_.is_some());
    let fp_fixed = tied("tn", tn.is_some());
    w.put(
        format!("{at}.tp"),
        Slot::Real(tp),
        prob,
        Kind::Real,
        tp_fixed,
    );
    w.put(
        format!("{at}.fp"),
        Slot::Real(fp),
        prob,
        Kind::Real,
        fp_fixed,
    );
    w.put(
        format!("{at}.tn"),
        Slot::Optional(tn),
        prob,
        Kind::Real,
        Some(RATE_TN.into()),
    );
    w.put(
        format!("{at}.fn"),
        Slot::Optional(fn_),
        prob,
        Kind::Real,
        Some(RATE_FN.into()),
    );
}

/// The rule and current value of the number at `path`, or `None` when the file has no such
/// number.
pub(crate) fn lookup(file: &FileSpec, path: &str) -> Option<(Rule, Option<f64>)> {
    let mut scratch = file.clone();
    let mut found = None;
    for_each_number(&mut scratch, &mut |n| {
        if found.is_none() && n.path == path {
            found = Some((n.rule, n.slot.get()));
        }
    });
    found
}

/// Writes `value` into the number at `path` (which [`lookup`] found).
pub(crate) fn assign(file: &mut FileSpec, path: &str, value: f64) {
    for_each_number(file, &mut |mut n| {
        if n.path == path {
            n.slot.set(value);
        }
    });
}

/// The rule's check of one present value: `Some(problem text)` when it is invalid.
pub(crate) fn check_value(rule: &Rule, value: f64) -> Option<String> {
    let shown = fmt_num(value);
    if !value.is_finite() {
        return Some(format!("= {shown} is not a finite number"));
    }
    if !rule.range.contains(value) {
        return Some(format!("= {shown} is outside {}", rule.range));
    }
    if rule.kind == Kind::Micros {
        if !phantasis_model::time::is_whole_micros(value) {
            return Some(format!("= {shown} is not a whole number of microseconds"));
        }
        if phantasis_model::time::secs_to_micros(value) < 1 {
            return Some(format!("= {shown} is shorter than one microsecond"));
        }
    }
    None
}

/// A number as the messages print it: Rust's shortest round-trip form, with the noise of
/// computed values (`1 - 0.9`) rounded away at 12 significant digits.
pub(crate) fn fmt_num(x: f64) -> String {
    // Round to 12 significant digits in decimal, then print the nearest double's shortest
    // form.
    let rounded = format!("{x:.11e}").parse::<f64>().unwrap_or(x);
    format!("{rounded}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_print_and_contain_as_written() {
        let r = Range {
            lo: End::Open(0.0),
            hi: End::Closed(180.0),
        };
        assert_eq!(r.to_string(), "(0, 180]");
        assert!(
            !r.contains(0.0) && r.contains(1e-12) && r.contains(180.0) && !r.contains(180.0001)
        );
        assert_eq!(Range::PROBABILITY.to_string(), "[0, 1]");
        assert_eq!(Range::NEGATIVE.to_string(), "(-inf, 0)");
        assert!(!Range::ANY.contains(f64::NAN) && !Range::ANY.contains(f64::INFINITY));
    }

    #[test]
    fn numbers_print_without_float_noise() {
        assert_eq!(fmt_num(1.0 - 0.9), "0.1");
        assert_eq!(fmt_num(1.3), "1.3");
        assert_eq!(fmt_num(12.0), "12");
        assert_eq!(fmt_num(-0.0105), "-0.0105");
        assert_eq!(fmt_num(1.0 / 3.0), "0.333333333333");
        assert_eq!(fmt_num(1e-12), "0.000000000001");
        assert_eq!(fmt_num(f64::NAN), "NaN");
    }

    #[test]
    fn every_path_is_unique_and_assign_round_trips() {
        let mut file = FileSpec::placeholder();
        file.tracker.assumed_rates = Some(phantasis_model::DetectorRates::new(0.8, 0.2));
        let mut paths = Vec::new();
        for_each_number(&mut file, &mut |n| paths.push(n.path));
        let mut sorted = paths.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), paths.len());
        assert!(paths.contains(&"tracker.assumed_rates.fp".to_string()));
        assign(&mut file, "sensor.clutter_mean", 2.5);
        assert_eq!(file.sensor.clutter_mean, 2.5);
        assign(&mut file, "ego.initial_speed_mps", 7.0);
        assert_eq!(file.ego.initial_speed_mps, Some(7.0));
        assign(&mut file, "planner.risk_iterations", 5.0);
        assert_eq!(file.planner.risk_iterations, 5);
    }
}
