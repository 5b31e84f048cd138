//! The trajectory-following controller: longitudinal feed-forward plus feedback on the
//! front bumper's path position, lateral pure pursuit on the reference path.
//!
//! **Longitudinal.** The reference ([`LongitudinalReference`]) gives the front bumper's
//! `s_ref(t)`, `v_ref(t)`, `a_ref(t)`. With the measured front-bumper arc length `s` and speed
//! `v`,
//!
//! ```text
//! a_cmd = a_ref(t + p) + k_speed · (v_ref(t) - v) + k_position · (s_ref(t) - s),   p = x·τ
//! ```
//!
//! The feed-forward is read a preview `p` ahead because the actuator's first-order lag `τ`
//! (`VehicleParams::accel_lag_s`) delays the actual acceleration. For a step of size `A` in
//! the reference acceleration, a command stepping `p` early leaves the speed error
//! `A (p - τ + τ e^{-p/τ})` at the step and `A (τ - p)` after the transient, of opposite
//! signs. Equal magnitudes, the smallest worst case, give `x = 1 - e^{-x}/2`, so
//! `x` = [`PREVIEW_LAG_FRACTION`] ≈ 0.768 and a peak speed error of `A τ (1 - x)` (0.14 m/s for
//! a 3 m/s² step through a 0.2 s lag) before feedback. (`p = τ` would be exact for a ramp of
//! the acceleration but leaves `A τ / e` = 0.22 m/s at a step.)
//!
//! **Full brake.** A reference that is an emergency brake (the planner's plan Z: a
//! jerk-limited ramp to its full deceleration, then standstill) is followed so that the
//! feedback can only add braking, never take it away:
//!
//! ```text
//! a_cmd = min(a_ref(t + p), a_cmd of tracking),   and -b once the reference stands while v > 0
//! ```
//!
//! with `b` the full brake's deceleration. Tracking alone would brake less than the plan
//! whenever the ego is slower or further back than the plan's pinned start (the plan starts
//! from the predicted pins, the ego lags them by the actuator's lag), so an emergency brake
//! would reach only part of its deceleration; an emergency brake stops as soon as it can.
//!
//! **Lateral.** Pure pursuit from the rear axle: with the rear axle projected to `s_r` and
//! the look-ahead `L = max(lookahead_min, v · lookahead_time)`, the goal is the path point at
//! `s_r + L`. With `α` the goal's bearing in the vehicle frame and `l_d` its distance,
//!
//! ```text
//! δ = atan(2 · l_wb · sin α / l_d)
//! ```
//!
//! the steering of the circle through the rear axle, tangent to the heading, through the
//! goal. On a constant-curvature path it holds the path exactly in steady state.

use phantasis_model::trig::sin_cos;
use phantasis_model::{ControllerParams, EgoState, VehicleParams};

use crate::error::{finite, non_negative, positive, SimError};
use crate::path::ReferencePath;
use crate::vehicle::{front_s, validate_vehicle_params, Control};

/// The feed-forward preview as a fraction of the acceleration lag: the root of
/// `x = 1 - e^{-x}/2` (module docs).
pub const PREVIEW_LAG_FRACTION: f64 = 0.768_039_047_013_465_5;

/// The front bumper's reference at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceSample {
    /// Arc length, m.
    pub s_m: f64,
    /// Speed, m/s.
    pub v_mps: f64,
    /// Acceleration, m/s².
    pub a_mps2: f64,
}

/// What the longitudinal controller tracks: the front bumper's motion along the path over
/// time.
pub trait LongitudinalReference {
    /// The reference at simulation time `t_s`, s.
    fn sample(&self, t_s: f64) -> ReferenceSample;
}

/// A constant-speed reference, used when there is no plan: `s = s0 + v (t - t0)`, `a = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantSpeedReference {
    /// Time at which the bumper is at `s0_m`, s.
    pub t0_s: f64,
    /// Arc length at `t0_s`, m.
    pub s0_m: f64,
    /// Speed, m/s.
    pub v_mps: f64,
}

impl LongitudinalReference for ConstantSpeedReference {
    fn sample(&self, t_s: f64) -> ReferenceSample {
        ReferenceSample {
            s_m: self.s0_m + self.v_mps * (t_s - self.t0_s),
            v_mps: self.v_mps,
            a_mps2: 0.0,
        }
    }
}

/// A plan's positions `s_i` at `t_i = t0 + i·ts`, interpolated with the forward differences
/// of `planner.md`: `v_i = (s_{i+1} - s_i)/ts`, `a_i = (s_{i+2} - 2 s_{i+1} + s_i)/ts²`.
///
/// `a_i` is the speed change between the interval midpoints `t_i + ts/2` and
/// `t_{i+1} + ts/2`, so it is centred on `t_{i+1}`; the acceleration centred on the interval
/// `[t_i, t_{i+1})` is `ā_i = (a_{i-1} + a_i)/2` (one-sided at the ends, 0 with two points).
/// On that interval, with `u = t - t_i`, the reference is the parabola through `s_i` and
/// `s_{i+1}` with acceleration `ā_i`:
///
/// ```text
/// s(t) = s_i + v_i u + ā_i u (u - ts)/2,   v(t) = v_i + ā_i (u - ts/2),   a(t) = ā_i
/// ```
///
/// It passes through every support point, is exact for constant acceleration, and does not
/// shift a change of acceleration in time. Before `t0` the first interval's parabola is
/// extended; after the last point the reference continues at the last interval's end speed
/// (never below 0) with zero acceleration.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanReference {
    t0_s: f64,
    ts_s: f64,
    s_m: Vec<f64>,
}

impl PlanReference {
    /// A reference from support points `s_m` at `t0_s + i·ts_s`. Needs at least two finite
    /// points and a positive `ts_s`.
    pub fn new(t0_s: f64, ts_s: f64, s_m: Vec<f64>) -> Result<PlanReference, SimError> {
        finite("reference.t0_s", t0_s)?;
        positive("reference.ts_s", ts_s)?;
        if s_m.len() < 2 {
            return Err(SimError::ReferenceTooShort { len: s_m.len() });
        }
        // The field is named only for the first bad point: no formatting per replan.
        if let Some((i, s)) = s_m.iter().enumerate().find(|(_, s)| !s.is_finite()) {
            finite(&format!("reference.s[{i}]"), *s)?;
        }
        Ok(PlanReference { t0_s, ts_s, s_m })
    }

    /// Time of the first support point, s.
    pub fn t0_s(&self) -> f64 {
        self.t0_s
    }

    /// Step between support points, s.
    pub fn ts_s(&self) -> f64 {
        self.ts_s
    }

    /// The support points, m.
    pub fn points_m(&self) -> &[f64] {
        &self.s_m
    }

    /// The second difference `a_k`, m/s² (`k <= n - 3`).
    fn second_difference(&self, k: usize) -> f64 {
        let s = &self.s_m;
        (s[k + 2] - 2.0 * s[k + 1] + s[k]) / (self.ts_s * self.ts_s)
    }

    /// The acceleration centred on interval `i`, `ā_i = (a_{i-1} + a_i)/2`, m/s².
    fn accel(&self, i: usize) -> f64 {
        let n = self.s_m.len();
        if n < 3 {
            return 0.0;
        }
        let hi = i.min(n - 3);
        let lo = i.saturating_sub(1).min(n - 3);
        0.5 * (self.second_difference(lo) + self.second_difference(hi))
    }
}

impl LongitudinalReference for PlanReference {
    fn sample(&self, t_s: f64) -> ReferenceSample {
        let ts = self.ts_s;
        let n = self.s_m.len();
        let last = n - 2;
        let rel = (t_s - self.t0_s) / ts;
        let t_end = self.t0_s + (n - 1) as f64 * ts;
        if t_s >= t_end {
            let v_i = (self.s_m[last + 1] - self.s_m[last]) / ts;
            let v_end = (v_i + 0.5 * self.accel(last) * ts).max(0.0);
            return ReferenceSample {
                s_m: self.s_m[n - 1] + v_end * (t_s - t_end),
                v_mps: v_end,
                a_mps2: 0.0,
            };
        }
        let i = if rel <= 0.0 {
            0
        } else {
            (rel.floor() as usize).min(last)
        };
        let u = t_s - (self.t0_s + i as f64 * ts);
        let v_i = (self.s_m[i + 1] - self.s_m[i]) / ts;
        let a_i = self.accel(i);
        ReferenceSample {
            s_m: self.s_m[i] + v_i * u + 0.5 * a_i * u * (u - ts),
            v_mps: v_i + a_i * (u - 0.5 * ts),
            a_mps2: a_i,
        }
    }
}

/// Checks the controller gains: non-negative gains and look-ahead time, a positive minimum
/// look-ahead.
pub fn validate_controller_params(p: &ControllerParams) -> Result<(), SimError> {
    non_negative("controller.k_speed", p.k_speed)?;
    non_negative("controller.k_position", p.k_position)?;
    positive("controller.lookahead_min_m", p.lookahead_min_m)?;
    non_negative("controller.lookahead_time_s", p.lookahead_time_s)?;
    Ok(())
}

/// The longitudinal tracking of a reference at one time.
struct Tracking {
    /// The reference now.
    now: ReferenceSample,
    /// The feed-forward term: the reference's acceleration a preview ahead, m/s².
    feed_forward_mps2: f64,
    /// Feed-forward plus feedback, m/s².
    accel_mps2: f64,
}

/// The controller: gains plus the vehicle it drives (wheelbase, actuator lag). Holds no
/// state; every command is a function of its arguments.
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    params: ControllerParams,
    vehicle: VehicleParams,
}

impl Controller {
    /// A controller with validated gains and vehicle settings.
    pub fn new(params: ControllerParams, vehicle: VehicleParams) -> Result<Controller, SimError> {
        validate_controller_params(&params)?;
        validate_vehicle_params(&vehicle)?;
        Ok(Controller { params, vehicle })
    }

    /// The gains.
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// The vehicle settings.
    pub fn vehicle(&self) -> &VehicleParams {
        &self.vehicle
    }

    /// The commands at time `t_s` for the ego in `state`, tracking `reference` along `path`
    /// (equations in the module docs). Errs only when a command is not finite (a NaN in the
    /// reference or the state).
    pub fn command<R: LongitudinalReference + ?Sized>(
        &self,
        state: &EgoState,
        path: &ReferencePath,
        reference: &R,
        t_s: f64,
    ) -> Result<Control, SimError> {
        let tracking = self.tracking(state, path, reference, t_s);
        self.control(state, path, tracking.accel_mps2)
    }

    /// The commands for following `reference` as a full brake at `decel_mps2` (module
    /// docs: the reference's acceleration or harder; `-decel_mps2` once the reference stands
    /// while the ego moves). Errs as [`Controller::command`] does, and for a deceleration
    /// that is not positive.
    pub fn brake_command<R: LongitudinalReference + ?Sized>(
        &self,
        state: &EgoState,
        path: &ReferencePath,
        reference: &R,
        t_s: f64,
        decel_mps2: f64,
    ) -> Result<Control, SimError> {
        positive("control.brake_decel_mps2", decel_mps2)?;
        let tracking = self.tracking(state, path, reference, t_s);
        let mut control = self.control(state, path, tracking.accel_mps2)?;
        control.accel_cmd_mps2 = if tracking.now.v_mps <= 0.0 && state.v > 0.0 {
            -decel_mps2
        } else {
            control.accel_cmd_mps2.min(tracking.feed_forward_mps2)
        };
        Ok(control)
    }

    /// The commands with the longitudinal command `accel_mps2` and pure pursuit's steering;
    /// errs when either is not finite.
    fn control(
        &self,
        state: &EgoState,
        path: &ReferencePath,
        accel_mps2: f64,
    ) -> Result<Control, SimError> {
        Ok(Control {
            accel_cmd_mps2: finite("control.accel_cmd_mps2", accel_mps2)?,
            steer_cmd_rad: finite("control.steer_cmd_rad", self.steer_command(state, path))?,
        })
    }

    /// Tracking of the reference at `t_s`: `a_cmd = a_ref(t + x·τ) + k_speed (v_ref - v) +
    /// k_position (s_ref - s)`, with the reference now and its feed-forward term.
    fn tracking<R: LongitudinalReference + ?Sized>(
        &self,
        state: &EgoState,
        path: &ReferencePath,
        reference: &R,
        t_s: f64,
    ) -> Tracking {
        let now = reference.sample(t_s);
        let feed_forward_mps2 = reference
            .sample(t_s + PREVIEW_LAG_FRACTION * self.vehicle.accel_lag_s)
            .a_mps2;
        let s = front_s(state, &self.vehicle, path);
        Tracking {
            now,
            feed_forward_mps2,
            accel_mps2: feed_forward_mps2
                + self.params.k_speed * (now.v_mps - state.v)
                + self.params.k_position * (now.s_m - s),
        }
    }

    /// Pure pursuit: `δ = atan(2 l_wb sin α / l_d)`, rad.
    fn steer_command(&self, state: &EgoState, path: &ReferencePath) -> f64 {
        let lookahead = self
            .params
            .lookahead_min_m
            .max(state.v * self.params.lookahead_time_s);
        let (s_rear, _) = path.project(state.x, state.y);
        let (gx, gy) = path.point(s_rear + lookahead);
        let (dx, dy) = (gx - state.x, gy - state.y);
        let (s, c) = sin_cos(state.yaw);
        let (along, left) = (c * dx + s * dy, -s * dx + c * dy);
        let dist = along.hypot(left);
        if dist <= 0.0 {
            return 0.0;
        }
        let sin_alpha = left / dist;
        (2.0 * self.vehicle.wheelbase_m * sin_alpha / dist).atan()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Samples of s(t) = 3 + 10 t - 1.5 t² (constant acceleration -3): the interpolation
    /// reproduces position, speed and acceleration exactly between the points.
    #[test]
    fn plan_reference_is_exact_for_constant_acceleration() {
        let f = |t: f64| 3.0 + 10.0 * t - 1.5 * t * t;
        let t0 = 2.0;
        let s: Vec<f64> = (0..10).map(|i| f(0.1 * i as f64)).collect();
        let r = PlanReference::new(t0, 0.1, s).unwrap();
        for t in [0.0, 0.03, 0.25, 0.5, 0.77, 0.86] {
            let x = r.sample(t0 + t);
            assert!((x.s_m - f(t)).abs() < 1e-9, "s at {t}");
            assert!((x.v_mps - (10.0 - 3.0 * t)).abs() < 1e-9, "v at {t}");
            assert!((x.a_mps2 + 3.0).abs() < 1e-9, "a at {t}");
        }
        // After the last point (t = 0.9): constant speed 10 - 2.7 = 7.3 m/s.
        let x = r.sample(t0 + 1.9);
        assert!((x.v_mps - 7.3).abs() < 1e-9 && x.a_mps2 == 0.0);
        assert!((x.s_m - (f(0.9) + 7.3)).abs() < 1e-9);
    }

    /// The preview fraction solves x = 1 - e^{-x}/2, and with it the two speed-error
    /// extremes of a step through the lag, computed by integrating the lag numerically, are
    /// equal.
    #[test]
    fn preview_fraction_balances_the_step_errors() {
        let x = PREVIEW_LAG_FRACTION;
        assert!((x - (1.0 - 0.5 * (-x).exp())).abs() < 1e-9);
        // Unit step at t = 0, lag 1 s, command stepping at -x: integrate the error.
        let (h, mut a, mut e, mut t) = (1e-5, 0.0f64, 0.0f64, -x);
        let (mut lowest, mut highest) = (0.0f64, 0.0f64);
        while t < 30.0 {
            let a_ref = if t >= 0.0 { 1.0 } else { 0.0 };
            e += (a_ref - a) * h;
            a += (1.0 - a) * h;
            t += h;
            lowest = lowest.min(e);
            highest = highest.max(e);
        }
        assert!((lowest + highest).abs() < 1e-4, "{lowest} {highest}");
        assert!((highest - (1.0 - x)).abs() < 1e-4);
    }

    /// A full brake: a reference ramping from 10 m/s at -8 m/s² (already at its full
    /// deceleration). An ego 1 m behind and 0.5 m/s slower than the plan gets the plan's -8
    /// where tracking alone asks for less; an ego ahead and faster gets tracking's harder
    /// command; once the reference stands, a moving ego gets -8 and a standing one tracking.
    #[test]
    fn a_full_brake_is_never_softened_by_the_feedback() {
        let vehicle = VehicleParams::default();
        let gains = ControllerParams::default();
        let ctl = Controller::new(gains.clone(), vehicle.clone()).unwrap();
        let path =
            ReferencePath::new(&phantasis_model::PathSpec::Straight { length_m: 500.0 }).unwrap();
        let s: Vec<f64> = (0..30)
            .map(|i| {
                let t = (0.1 * i as f64).min(1.25);
                10.0 * t - 4.0 * t * t
            })
            .collect();
        let reference = PlanReference::new(0.0, 0.1, s).unwrap();
        let bumper = vehicle.rear_axle_to_front_m;
        let at = |front_s: f64, v: f64| EgoState {
            x: front_s - bumper,
            v,
            ..EgoState::default()
        };
        // t = 0.3 s: the reference is at 2.64 m, 7.6 m/s, -8 m/s².
        let behind = at(2.64 - 1.0, 7.1);
        let tracking = ctl.command(&behind, &path, &reference, 0.3).unwrap();
        let expected = -8.0 + gains.k_speed * 0.5 + gains.k_position * 1.0;
        assert!((tracking.accel_cmd_mps2 - expected).abs() < 1e-6);
        let brake = ctl
            .brake_command(&behind, &path, &reference, 0.3, 8.0)
            .unwrap();
        assert!((brake.accel_cmd_mps2 + 8.0).abs() < 1e-9, "{brake:?}");
        let ahead = at(2.64 + 1.0, 8.1);
        let tracking = ctl.command(&ahead, &path, &reference, 0.3).unwrap();
        let brake = ctl
            .brake_command(&ahead, &path, &reference, 0.3, 8.0)
            .unwrap();
        assert!(tracking.accel_cmd_mps2 < -8.0);
        assert_eq!(brake.accel_cmd_mps2, tracking.accel_cmd_mps2);
        // t = 2 s: the reference stands at 6.25 m.
        let moving = ctl
            .brake_command(&at(5.0, 1.0), &path, &reference, 2.0, 8.0)
            .unwrap();
        assert_eq!(moving.accel_cmd_mps2, -8.0);
        let standing = at(5.0, 0.0);
        let hold = ctl
            .brake_command(&standing, &path, &reference, 2.0, 8.0)
            .unwrap();
        let tracked = ctl.command(&standing, &path, &reference, 2.0).unwrap();
        assert_eq!(hold.accel_cmd_mps2, tracked.accel_cmd_mps2.min(0.0));
        assert!(ctl
            .brake_command(&standing, &path, &reference, 2.0, 0.0)
            .is_err());
    }

    #[test]
    fn plan_reference_rejects_bad_input() {
        assert!(PlanReference::new(0.0, 0.1, vec![1.0]).is_err());
        assert!(PlanReference::new(0.0, 0.0, vec![1.0, 2.0]).is_err());
        assert!(PlanReference::new(0.0, 0.1, vec![1.0, f64::NAN]).is_err());
    }

    #[test]
    fn constant_speed_reference() {
        let r = ConstantSpeedReference {
            t0_s: 1.0,
            s0_m: 4.0,
            v_mps: 12.0,
        };
        let x = r.sample(3.5);
        assert_eq!((x.s_m, x.v_mps, x.a_mps2), (34.0, 12.0, 0.0));
    }

    /// At rest on the path with the reference at rest 1 m ahead: the command is k_position
    /// · 1 m; on the path heading along it, the steering is 0. Half a metre left of a
    /// straight path at 10 m/s, the goal 8 m ahead on the path is at bearing α with
    /// sin α = -0.5/√64.25.
    #[test]
    fn command_matches_hand_computation() {
        let vehicle = VehicleParams::default();
        let ctl = Controller::new(ControllerParams::default(), vehicle.clone()).unwrap();
        let path =
            ReferencePath::new(&phantasis_model::PathSpec::Straight { length_m: 200.0 }).unwrap();
        let state = EgoState {
            x: 10.0,
            ..EgoState::default()
        };
        let reference = ConstantSpeedReference {
            t0_s: 0.0,
            s0_m: 14.6,
            v_mps: 0.0,
        };
        let c = ctl.command(&state, &path, &reference, 0.0).unwrap();
        let k_p = ControllerParams::default().k_position;
        assert!((c.accel_cmd_mps2 - k_p).abs() < 1e-12);
        assert_eq!(c.steer_cmd_rad, 0.0);

        let moving = EgoState {
            x: 10.0,
            y: 0.5,
            v: 10.0,
            ..EgoState::default()
        };
        let gains = ControllerParams::default();
        let l = gains.lookahead_min_m.max(gains.lookahead_time_s * 10.0);
        let ld = (l * l + 0.25f64).sqrt();
        let expected = (2.0 * 2.7 * (-0.5 / ld) / ld).atan();
        let c = ctl.command(&moving, &path, &reference, 0.0).unwrap();
        assert!((c.steer_cmd_rad - expected).abs() < 1e-12);
    }
}
