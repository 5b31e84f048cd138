//! Scripted real objects and phantom sources: their state over time in path coordinates,
//! and their box and velocity in the plane.
//!
//! **Real objects** ([`ObjectScript`]) exist from `appear_s` on; before it they are neither
//! physical nor detectable. They enter at `(s_m, d_m)` at `appear_s` and move with their
//! profiles, whose times (`at_s`) are absolute simulation times:
//!
//! ```text
//! s(t) = s_m + ∫_{appear}^{t} u(τ) dτ
//! u(t) = 0                                        Stopped
//!      = u₀                                       Constant
//!      = u₀ (t < at),  sgn(u₀)·max(0, |u₀| - b (t - at))  (t >= at)      Brake
//! d(t) = d_m + (d₁ - d_m) · (1 - cos(π r))/2,  r = clamp((t - at)/T, 0, 1)   Change
//! ḋ(t) = (d₁ - d_m) · π/(2T) · sin(π r)
//! d(t) = d_m - sgn(d_m) · x(t - at)                                      Cross
//! x(τ) = u τ                      (τ <= τ_b, or always when b = 0)
//!      = u τ_b + u r - b r²/2,  r = min(τ - τ_b, u/b)   (τ > τ_b),  τ_b = max(0, (D - u²/2b)/u)
//!   with b raised to u²/(2D) when that is larger (a yielding driver stands at its line)
//! ```
//!
//! (`Cross`: a vehicle on a crossing lane driving toward and across the path at `u`; when it
//! yields, `b > 0`, it brakes so as to stand after `D = |stop_d_m - d_m|`.)
//!
//! all integrated in closed form (a braking object travels `u₀²/(2b)` after `at` and then
//! stands). A negative constant speed is an oncoming object.
//!
//! **Phantom sources** ([`PhantomSource`]) are active in `[start_s, start_s + duration_s)`;
//! while active the ghost appears at `s(t) = s_m + u (t - start_s)`, `d = d_m`, moving at its
//! apparent speed `u` along the path. Phantoms are not physical: they never collide.
//!
//! **In the plane** the centre is `p(s) + d·n(s)` and the velocity is
//! `ṡ (1 - κ_g d) t(s) + ḋ n(s)` (κ_g the path's geometric curvature, see
//! [`ReferencePath`]). The box heading is the path heading plus
//! `atan2(ḋ, ṡ (1 - κ_g d))` while the object moves faster than [`MOVING_SPEED_MPS`], else
//! the path heading.

use phantasis_model::trig::sin_cos;
use phantasis_model::{LateralMotion, ObjectScript, OrientedBox, PhantomSource, SpeedProfile};

use crate::error::{finite, non_negative, positive, SimError};
use crate::path::ReferencePath;

/// Below this plane speed an object's box keeps the path heading, m/s.
pub const MOVING_SPEED_MPS: f64 = 0.01;

/// An object's state in the path coordinates of the ego's reference path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathState {
    /// Arc length of the centre, m.
    pub s_m: f64,
    /// Lateral offset of the centre, m (positive left).
    pub d_m: f64,
    /// Rate of change of `s`, m/s.
    pub speed_along_mps: f64,
    /// Rate of change of `d`, m/s.
    pub speed_lateral_mps: f64,
}

/// An object's body and velocity in the plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneState {
    /// The body.
    pub bbox: OrientedBox,
    /// Velocity of the centre along x, m/s.
    pub vx_mps: f64,
    /// Velocity of the centre along y, m/s.
    pub vy_mps: f64,
}

/// Checks a real object's script: finite positions and times, positive size, positive
/// deceleration and lane-change duration.
pub fn validate_object_script(script: &ObjectScript) -> Result<(), SimError> {
    let f = |name: &str| format!("object[{}].{name}", script.id);
    finite(&f("s_m"), script.s_m)?;
    finite(&f("d_m"), script.d_m)?;
    positive(&f("length_m"), script.length_m)?;
    positive(&f("width_m"), script.width_m)?;
    finite(&f("appear_s"), script.appear_s)?;
    match script.speed {
        SpeedProfile::Stopped => {}
        SpeedProfile::Constant { speed_mps } => {
            finite(&f("speed.speed_mps"), speed_mps)?;
        }
        SpeedProfile::Brake {
            speed_mps,
            at_s,
            decel_mps2,
        } => {
            finite(&f("speed.speed_mps"), speed_mps)?;
            finite(&f("speed.at_s"), at_s)?;
            positive(&f("speed.decel_mps2"), decel_mps2)?;
        }
    }
    if let LateralMotion::Change {
        at_s,
        duration_s,
        to_d_m,
    } = script.lateral
    {
        finite(&f("lateral.at_s"), at_s)?;
        positive(&f("lateral.duration_s"), duration_s)?;
        finite(&f("lateral.to_d_m"), to_d_m)?;
    }
    if let LateralMotion::Cross {
        at_s,
        speed_mps,
        stop_d_m,
        decel_mps2,
    } = script.lateral
    {
        finite(&f("lateral.at_s"), at_s)?;
        positive(&f("lateral.speed_mps"), speed_mps)?;
        finite(&f("lateral.stop_d_m"), stop_d_m)?;
        non_negative(&f("lateral.decel_mps2"), decel_mps2)?;
    }
    Ok(())
}

/// Checks a phantom source: finite position, speed and start, positive size and duration.
pub fn validate_phantom_source(src: &PhantomSource) -> Result<(), SimError> {
    let f = |name: &str| format!("phantom[{}].{name}", src.id);
    finite(&f("s_m"), src.s_m)?;
    finite(&f("d_m"), src.d_m)?;
    positive(&f("length_m"), src.length_m)?;
    positive(&f("width_m"), src.width_m)?;
    finite(&f("speed_mps"), src.speed_mps)?;
    finite(&f("start_s"), src.start_s)?;
    positive(&f("duration_s"), src.duration_s)?;
    Ok(())
}

/// Along-path speed of a profile at absolute time `t`, m/s.
fn profile_speed(profile: &SpeedProfile, t: f64) -> f64 {
    match *profile {
        SpeedProfile::Stopped => 0.0,
        SpeedProfile::Constant { speed_mps } => speed_mps,
        SpeedProfile::Brake {
            speed_mps,
            at_s,
            decel_mps2,
        } => {
            if t < at_s {
                speed_mps
            } else {
                speed_mps.signum() * (speed_mps.abs() - decel_mps2 * (t - at_s)).max(0.0)
            }
        }
    }
}

/// An antiderivative of [`profile_speed`] in `t`, m.
fn profile_distance(profile: &SpeedProfile, t: f64) -> f64 {
    match *profile {
        SpeedProfile::Stopped => 0.0,
        SpeedProfile::Constant { speed_mps } => speed_mps * t,
        SpeedProfile::Brake {
            speed_mps,
            at_s,
            decel_mps2,
        } => {
            if t <= at_s {
                speed_mps * t
            } else {
                let u0 = speed_mps.abs();
                let braking = (t - at_s).min(u0 / decel_mps2);
                speed_mps.signum()
                    * (u0 * at_s + u0 * braking - 0.5 * decel_mps2 * braking * braking)
            }
        }
    }
}

/// Lateral offset and its rate at absolute time `t`: (m, m/s).
fn lateral(motion: &LateralMotion, d0: f64, t: f64) -> (f64, f64) {
    match *motion {
        LateralMotion::Keep => (d0, 0.0),
        LateralMotion::Change {
            at_s,
            duration_s,
            to_d_m,
        } => {
            let r = ((t - at_s) / duration_s).clamp(0.0, 1.0);
            let pi = std::f64::consts::PI;
            let d = d0 + (to_d_m - d0) * 0.5 * (1.0 - (pi * r).cos());
            let rate = if r > 0.0 && r < 1.0 {
                (to_d_m - d0) * pi / (2.0 * duration_s) * (pi * r).sin()
            } else {
                0.0
            };
            (d, rate)
        }
        LateralMotion::Cross {
            at_s,
            speed_mps,
            stop_d_m,
            decel_mps2,
        } => {
            let toward = -d0.signum();
            let toward = if toward == 0.0 { -1.0 } else { toward };
            if t < at_s {
                return (d0, 0.0);
            }
            let (x, rate) = cross_travel(speed_mps, (stop_d_m - d0).abs(), decel_mps2, t - at_s);
            (d0 + toward * x, toward * rate)
        }
    }
}

/// Distance travelled and speed after `tau` s of a crossing drive at `u` m/s that, when
/// `b > 0`, brakes at `b` so as to stand after `stop` m (at once and at `u²/(2 stop)` when
/// `stop < u²/(2b)`: a yielding driver brakes as hard as it takes): (m, m/s).
fn cross_travel(u: f64, stop: f64, b: f64, tau: f64) -> (f64, f64) {
    if b <= 0.0 {
        return (u * tau, u);
    }
    let b = if stop > 0.0 {
        b.max(u * u / (2.0 * stop))
    } else {
        b
    };
    let cruise = ((stop - u * u / (2.0 * b)) / u).max(0.0);
    if tau <= cruise {
        return (u * tau, u);
    }
    let r = (tau - cruise).min(u / b);
    (u * cruise + u * r - 0.5 * b * r * r, u - b * r)
}

/// A real object's path state at time `t_s`, or `None` before it appears.
pub fn object_path_state(script: &ObjectScript, t_s: f64) -> Option<PathState> {
    if t_s < script.appear_s {
        return None;
    }
    let s_m = script.s_m + profile_distance(&script.speed, t_s)
        - profile_distance(&script.speed, script.appear_s);
    let (d_m, speed_lateral_mps) = lateral(&script.lateral, script.d_m, t_s);
    Some(PathState {
        s_m,
        d_m,
        speed_along_mps: profile_speed(&script.speed, t_s),
        speed_lateral_mps,
    })
}

/// Places a path state with the given size in the plane (module docs).
pub fn plane_state(
    state: &PathState,
    length_m: f64,
    width_m: f64,
    path: &ReferencePath,
) -> PlaneState {
    let (x, y) = path.point_offset(state.s_m, state.d_m);
    let psi = path.heading(state.s_m);
    let along = state.speed_along_mps * (1.0 - path.geometric_curvature(state.s_m) * state.d_m);
    let lat = state.speed_lateral_mps;
    let yaw = if along.hypot(lat) > MOVING_SPEED_MPS {
        psi + lat.atan2(along)
    } else {
        psi
    };
    let (s, c) = sin_cos(psi);
    PlaneState {
        bbox: OrientedBox {
            x,
            y,
            yaw,
            length: length_m,
            width: width_m,
        },
        vx_mps: along * c - lat * s,
        vy_mps: along * s + lat * c,
    }
}

/// A real object's body and velocity at `t_s`, or `None` before it appears.
pub fn object_plane_state(
    script: &ObjectScript,
    t_s: f64,
    path: &ReferencePath,
) -> Option<PlaneState> {
    object_path_state(script, t_s).map(|st| plane_state(&st, script.length_m, script.width_m, path))
}

/// A real object's body at `t_s`, or `None` before it appears.
pub fn object_box(script: &ObjectScript, t_s: f64, path: &ReferencePath) -> Option<OrientedBox> {
    object_plane_state(script, t_s, path).map(|p| p.bbox)
}

/// Whether a phantom source is active at `t_s`: `start_s <= t_s < start_s + duration_s`.
pub fn phantom_active(src: &PhantomSource, t_s: f64) -> bool {
    t_s >= src.start_s && t_s < src.start_s + src.duration_s
}

/// A phantom's apparent path state at `t_s`, or `None` when the source is not active.
pub fn phantom_path_state(src: &PhantomSource, t_s: f64) -> Option<PathState> {
    phantom_active(src, t_s).then_some(PathState {
        s_m: src.s_m + src.speed_mps * (t_s - src.start_s),
        d_m: src.d_m,
        speed_along_mps: src.speed_mps,
        speed_lateral_mps: 0.0,
    })
}

/// A phantom's apparent body and velocity at `t_s`, or `None` when not active.
pub fn phantom_plane_state(
    src: &PhantomSource,
    t_s: f64,
    path: &ReferencePath,
) -> Option<PlaneState> {
    phantom_path_state(src, t_s).map(|st| plane_state(&st, src.length_m, src.width_m, path))
}

/// A phantom's apparent body at `t_s`, or `None` when not active.
pub fn phantom_box(src: &PhantomSource, t_s: f64, path: &ReferencePath) -> Option<OrientedBox> {
    phantom_plane_state(src, t_s, path).map(|p| p.bbox)
}

#[cfg(test)]
mod tests {
    use super::*;
    use phantasis_model::PathSpec;

    fn car(speed: SpeedProfile, lateral: LateralMotion) -> ObjectScript {
        ObjectScript {
            id: 1,
            s_m: 40.0,
            d_m: 0.0,
            length_m: 4.5,
            width_m: 1.8,
            speed,
            lateral,
            appear_s: 0.0,
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    /// From d = 30 m at 10 m/s from t = 1 s; yielding at 2.5 m/s² to stand at d = 5 m: it
    /// cruises 25 - 20 = 5 m (0.5 s), then brakes 4 s over 20 m.
    #[test]
    fn crossing_vehicle_yields_at_its_stop_line_or_drives_on() {
        let cross = |decel_mps2| LateralMotion::Cross {
            at_s: 1.0,
            speed_mps: 10.0,
            stop_d_m: 5.0,
            decel_mps2,
        };
        let mut o = car(SpeedProfile::Stopped, cross(2.5));
        o.d_m = 30.0;
        let at = |o: &ObjectScript, t: f64| object_path_state(o, t).unwrap();
        assert!(close(at(&o, 0.5).d_m, 30.0) && close(at(&o, 0.5).speed_lateral_mps, 0.0));
        assert!(close(at(&o, 1.5).d_m, 25.0) && close(at(&o, 1.5).speed_lateral_mps, -10.0));
        // 2 s into braking: 20 - 5 = 15 m more, speed 5 m/s.
        assert!(close(at(&o, 3.5).d_m, 10.0) && close(at(&o, 3.5).speed_lateral_mps, -5.0));
        assert!(close(at(&o, 9.0).d_m, 5.0) && close(at(&o, 9.0).speed_lateral_mps, 0.0));
        // Not yielding, from the right: crosses at 10 m/s.
        let mut o = car(SpeedProfile::Stopped, cross(0.0));
        o.d_m = -30.0;
        assert!(close(at(&o, 5.0).d_m, 10.0) && close(at(&o, 5.0).speed_lateral_mps, 10.0));
        assert!(validate_object_script(&car(SpeedProfile::Stopped, cross(-1.0))).is_err());
        // Yielding at 1 m/s² would take 50 m; the stop line is 25 m away, so it brakes at
        // 100/50 = 2 m/s² from t = 1 s and stands at d = 5 m after 5 s.
        let mut o = car(SpeedProfile::Stopped, cross(1.0));
        o.d_m = 30.0;
        assert!(
            close(at(&o, 2.0).d_m, 30.0 - 10.0 + 1.0) && close(at(&o, 2.0).speed_lateral_mps, -8.0)
        );
        assert!(close(at(&o, 7.0).d_m, 5.0));
    }

    /// 10 m/s, braking at 4 m/s² from t = 2 s: stops at t = 4.5 s after 20 + 12.5 m.
    #[test]
    fn brake_profile_matches_the_closed_form() {
        let o = car(
            SpeedProfile::Brake {
                speed_mps: 10.0,
                at_s: 2.0,
                decel_mps2: 4.0,
            },
            LateralMotion::Keep,
        );
        let at = |t: f64| object_path_state(&o, t).unwrap();
        assert!(close(at(1.0).s_m, 50.0) && close(at(1.0).speed_along_mps, 10.0));
        // t = 3: 20 m cruising, then 10·1 - 2·1² = 8 m braking; speed 6 m/s.
        assert!(close(at(3.0).s_m, 68.0) && close(at(3.0).speed_along_mps, 6.0));
        assert!(close(at(4.5).s_m, 72.5) && close(at(4.5).speed_along_mps, 0.0));
        assert!(close(at(10.0).s_m, 72.5) && at(10.0).speed_along_mps == 0.0);
    }

    #[test]
    fn oncoming_brake_mirrors_the_forward_one() {
        let o = car(
            SpeedProfile::Brake {
                speed_mps: -10.0,
                at_s: 2.0,
                decel_mps2: 4.0,
            },
            LateralMotion::Keep,
        );
        let st = object_path_state(&o, 3.0).unwrap();
        assert!(close(st.s_m, 12.0) && close(st.speed_along_mps, -6.0));
    }

    /// An object that appears at 1 s enters at s_m and moves from there.
    #[test]
    fn appearance_gates_and_starts_the_motion() {
        let o = ObjectScript {
            appear_s: 1.0,
            ..car(
                SpeedProfile::Constant { speed_mps: 5.0 },
                LateralMotion::Keep,
            )
        };
        let path = ReferencePath::new(&PathSpec::Straight { length_m: 100.0 }).unwrap();
        assert!(object_path_state(&o, 0.999).is_none());
        assert!(object_box(&o, 0.5, &path).is_none());
        assert!(close(object_path_state(&o, 1.0).unwrap().s_m, 40.0));
        assert!(close(object_path_state(&o, 3.0).unwrap().s_m, 50.0));
    }

    /// From d = 0 to 3.5 m over [2, 6] s: midpoint at 4 s with the peak rate 3.5π/8 m/s,
    /// the target at 6 s; on a straight path the box heading is atan2(ḋ, ṡ).
    #[test]
    fn lane_change_reaches_its_target_through_the_midpoint() {
        let o = car(
            SpeedProfile::Constant { speed_mps: 8.0 },
            LateralMotion::Change {
                at_s: 2.0,
                duration_s: 4.0,
                to_d_m: 3.5,
            },
        );
        let path = ReferencePath::new(&PathSpec::Straight { length_m: 200.0 }).unwrap();
        assert!(close(object_path_state(&o, 1.0).unwrap().d_m, 0.0));
        let mid = object_path_state(&o, 4.0).unwrap();
        assert!(close(mid.d_m, 1.75));
        let peak = 3.5 * std::f64::consts::PI / 8.0;
        assert!(close(mid.speed_lateral_mps, peak));
        let end = object_path_state(&o, 6.0).unwrap();
        assert!(close(end.d_m, 3.5) && end.speed_lateral_mps == 0.0);
        assert!(close(object_path_state(&o, 9.0).unwrap().d_m, 3.5));
        let ps = object_plane_state(&o, 4.0, &path).unwrap();
        assert!(close(ps.bbox.yaw, peak.atan2(8.0)));
        assert!(close(ps.bbox.x, 72.0) && close(ps.bbox.y, 1.75));
        assert!(close(ps.vx_mps, 8.0) && close(ps.vy_mps, peak));
    }

    /// On a left arc of radius 50 m, a point 2 m left of the path moving at ṡ = 10 m/s turns
    /// on a radius of 48 m at the path's angular rate: plane speed 10·48/50 m/s.
    #[test]
    fn offset_object_on_an_arc_moves_at_the_offset_radius() {
        let o = ObjectScript {
            d_m: 2.0,
            ..car(
                SpeedProfile::Constant { speed_mps: 10.0 },
                LateralMotion::Keep,
            )
        };
        let path = ReferencePath::new(&PathSpec::Arc {
            curvature_1pm: 0.02,
            length_m: 150.0,
        })
        .unwrap();
        let ps = object_plane_state(&o, 1.0, &path).unwrap();
        let psi: f64 = 50.0 * 0.02;
        assert!(close(ps.vx_mps, 9.6 * psi.cos()) && close(ps.vy_mps, 9.6 * psi.sin()));
        assert!(close(ps.bbox.x, 48.0 * psi.sin()) && close(ps.bbox.y, 50.0 - 48.0 * psi.cos()));
        assert!(close(ps.bbox.yaw, psi));
    }

    #[test]
    fn stopped_object_keeps_the_path_heading() {
        let o = car(SpeedProfile::Stopped, LateralMotion::Keep);
        let path = ReferencePath::new(&PathSpec::Arc {
            curvature_1pm: -0.01,
            length_m: 100.0,
        })
        .unwrap();
        let b = object_box(&o, 5.0, &path).unwrap();
        assert!(close(b.yaw, -0.4));
    }

    #[test]
    fn phantom_is_active_in_its_half_open_window() {
        let src = PhantomSource {
            id: 3,
            s_m: 30.0,
            d_m: -1.0,
            length_m: 4.0,
            width_m: 1.8,
            speed_mps: 2.0,
            start_s: 1.0,
            duration_s: 0.5,
        };
        let path = ReferencePath::new(&PathSpec::Straight { length_m: 100.0 }).unwrap();
        assert!(phantom_box(&src, 0.99, &path).is_none());
        assert!(phantom_box(&src, 1.5, &path).is_none());
        let b = phantom_box(&src, 1.25, &path).unwrap();
        assert!(close(b.x, 30.5) && close(b.y, -1.0) && b.yaw == 0.0);
        assert!(close(phantom_path_state(&src, 1.0).unwrap().s_m, 30.0));
    }

    #[test]
    fn validation_rejects_bad_scripts() {
        let good = car(SpeedProfile::Stopped, LateralMotion::Keep);
        assert!(validate_object_script(&good).is_ok());
        let bad = [
            ObjectScript {
                length_m: 0.0,
                ..good.clone()
            },
            ObjectScript {
                s_m: f64::NAN,
                ..good.clone()
            },
            car(
                SpeedProfile::Brake {
                    speed_mps: 5.0,
                    at_s: 1.0,
                    decel_mps2: 0.0,
                },
                LateralMotion::Keep,
            ),
            car(
                SpeedProfile::Stopped,
                LateralMotion::Change {
                    at_s: 1.0,
                    duration_s: 0.0,
                    to_d_m: 1.0,
                },
            ),
        ];
        for o in bad {
            assert!(validate_object_script(&o).is_err(), "{o:?}");
        }
        let src = PhantomSource {
            id: 1,
            s_m: 1.0,
            d_m: 0.0,
            length_m: 1.0,
            width_m: 1.0,
            speed_mps: 0.0,
            start_s: 0.0,
            duration_s: 0.0,
        };
        assert!(validate_phantom_source(&src).is_err());
        assert!(validate_phantom_source(&PhantomSource {
            duration_s: 1.0,
            ..src
        })
        .is_ok());
    }
}
