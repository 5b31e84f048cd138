//! The ego: a kinematic single-track model (CommonRoad's KS model) with actuator dynamics,
//! stepped as a pure function.
//!
//! State ([`EgoState`]): rear-axle position (x, y), m; heading ψ, rad; speed v >= 0, m/s;
//! actual acceleration a, m/s²; steering angle δ, rad. One step of length `dt`:
//!
//! - **Steering**: the command is clamped to `±δ_max`; the angle moves toward it by at most
//!   `δ̇_max · dt`, at constant rate over the step:
//!   `δ₁ = δ₀ + clamp(clamp(δ_cmd, ±δ_max) - δ₀, ±δ̇_max·dt)`, `δ(t) = δ₀ + (δ₁ - δ₀) t/dt`.
//! - **Acceleration**: the command is clamped to `[a_min, a_max]` (`a_c`) and the actual
//!   acceleration follows it through the first-order lag `a' = (a_c - a)/τ`, integrated
//!   exactly: `a(t) = a_c + (a₀ - a_c) e^{-t/τ}`, so it stays inside the limits. The speed is
//!   its exact integral `v(t) = v₀ + a_c t + (a₀ - a_c) τ (1 - e^{-t/τ})`. With `τ = 0` the
//!   acceleration equals `a_c` at once.
//! - **Pose**: `x' = v cos ψ`, `y' = v sin ψ`, `ψ' = v tan δ / l_wb`, one classic RK4 step
//!   with the exact `v(t)` and `δ(t)` at the stage times.
//! - **Standstill**: the speed never goes below 0. When `v(t)` would cross 0 inside the step
//!   (at its first root `t_stop`, found by bisection), RK4 integrates the pose over
//!   `[0, t_stop]` only, and the vehicle is then at rest with `v = 0` and `a = 0` (brakes
//!   cannot push it backwards). If the clamped command is positive it drives off again from
//!   `a = 0` for the rest of the step. Each RK4 step thus sees a smooth speed, so the scheme
//!   keeps its order away from the stopping instant.

use phantasis_model::trig::{sin_cos, tan};
use phantasis_model::{EgoState, OrientedBox, VehicleParams};

use crate::error::{finite, non_negative, positive, SimError};
use crate::path::ReferencePath;

/// The actuator commands of one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Control {
    /// Commanded longitudinal acceleration, m/s² (clamped to the vehicle's limits).
    pub accel_cmd_mps2: f64,
    /// Commanded steering angle, rad (clamped to `±steer_max_rad`).
    pub steer_cmd_rad: f64,
}

/// Checks the vehicle settings: positive dimensions, the rear axle inside the body
/// (`0 < rear_axle_to_front <= length`), a non-negative lag, `a_min < 0 < a_max`,
/// `0 < δ_max < π/2` and a positive steering rate.
pub fn validate_vehicle_params(p: &VehicleParams) -> Result<(), SimError> {
    positive("vehicle.wheelbase_m", p.wheelbase_m)?;
    positive("vehicle.length_m", p.length_m)?;
    positive("vehicle.width_m", p.width_m)?;
    positive("vehicle.rear_axle_to_front_m", p.rear_axle_to_front_m)?;
    if p.rear_axle_to_front_m > p.length_m {
        return Err(SimError::OutOfRange {
            field: "vehicle.rear_axle_to_front_m".into(),
            value: p.rear_axle_to_front_m,
            requirement: "must not exceed vehicle.length_m",
        });
    }
    non_negative("vehicle.accel_lag_s", p.accel_lag_s)?;
    positive("vehicle.accel_max_mps2", p.accel_max_mps2)?;
    finite("vehicle.accel_min_mps2", p.accel_min_mps2)?;
    if p.accel_min_mps2 >= 0.0 {
        return Err(SimError::OutOfRange {
            field: "vehicle.accel_min_mps2".into(),
            value: p.accel_min_mps2,
            requirement: "must be < 0",
        });
    }
    positive("vehicle.steer_max_rad", p.steer_max_rad)?;
    if p.steer_max_rad >= std::f64::consts::FRAC_PI_2 {
        return Err(SimError::OutOfRange {
            field: "vehicle.steer_max_rad".into(),
            value: p.steer_max_rad,
            requirement: "must be < π/2",
        });
    }
    positive("vehicle.steer_rate_max_radps", p.steer_rate_max_radps)?;
    Ok(())
}

/// The exact longitudinal motion under a constant clamped command `a_c` from `(v₀, a₀)`.
#[derive(Debug, Clone, Copy)]
struct Longitudinal {
    v0: f64,
    a0: f64,
    a_c: f64,
    tau: f64,
}

impl Longitudinal {
    /// `a(t) = a_c + (a₀ - a_c) e^{-t/τ}`, m/s².
    fn accel(&self, t: f64) -> f64 {
        if self.tau <= 0.0 {
            self.a_c
        } else {
            self.a_c + (self.a0 - self.a_c) * (-t / self.tau).exp()
        }
    }

    /// `v(t) = v₀ + a_c t + (a₀ - a_c) τ (1 - e^{-t/τ})`, m/s (may be negative: the caller
    /// stops at the first root).
    fn speed(&self, t: f64) -> f64 {
        if self.tau <= 0.0 {
            self.v0 + self.a_c * t
        } else {
            self.v0 + self.a_c * t - (self.a0 - self.a_c) * self.tau * (-t / self.tau).exp_m1()
        }
    }

    /// The first time in [0, h] at which the speed reaches 0 while decreasing, s.
    ///
    /// `a(t)` is monotone, so `v` is convex or concave. If `a_c < 0` the minimum of `v` on
    /// [0, h] is at an end; if `a₀ < 0 <= a_c` the speed falls until `a` crosses 0 at
    /// `t* = τ ln((a_c - a₀)/a_c)` and rises after; otherwise it never falls. On [0, t_min]
    /// there is exactly one sign change when `v(t_min) < 0`.
    fn stop_time(&self, h: f64) -> Option<f64> {
        if self.v0 <= 0.0 && (self.a0 < 0.0 || (self.a0 == 0.0 && self.a_c < 0.0)) {
            return Some(0.0);
        }
        let t_min = if self.a_c < 0.0 {
            h
        } else if self.a0 < 0.0 && self.tau > 0.0 {
            if self.a_c > 0.0 {
                (self.tau * ((self.a_c - self.a0) / self.a_c).ln()).min(h)
            } else {
                h
            }
        } else {
            return None;
        };
        if self.speed(t_min) >= 0.0 {
            return None;
        }
        let (mut lo, mut hi) = (0.0, t_min);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if self.speed(mid) >= 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(lo)
    }
}

/// One classic RK4 step of `(x, y, ψ)' = (v cos ψ, v sin ψ, v tan δ / l_wb)` from `t0` over
/// `h`, with the speed and steering given as functions of the step's time.
fn rk4_pose(
    pose: [f64; 3],
    t0: f64,
    h: f64,
    wheelbase_m: f64,
    speed: impl Fn(f64) -> f64,
    steer: impl Fn(f64) -> f64,
) -> [f64; 3] {
    // The speed and the steering's tangent at the step's three times, each once (the
    // midpoint's serve k2 and k3).
    let at = |t: f64| {
        let v = speed(t);
        (v, v * tan(steer(t)) / wheelbase_m)
    };
    let f = |(v, yaw_rate): (f64, f64), q: [f64; 3]| -> [f64; 3] {
        let (sin, cos) = sin_cos(q[2]);
        [v * cos, v * sin, yaw_rate]
    };
    let add =
        |q: [f64; 3], k: [f64; 3], c: f64| [q[0] + c * k[0], q[1] + c * k[1], q[2] + c * k[2]];
    let mid = at(t0 + 0.5 * h);
    let k1 = f(at(t0), pose);
    let k2 = f(mid, add(pose, k1, 0.5 * h));
    let k3 = f(mid, add(pose, k2, 0.5 * h));
    let k4 = f(at(t0 + h), add(pose, k3, h));
    let mut out = pose;
    for i in 0..3 {
        out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// Advances the ego by `dt_s` under `control` (see the module docs for the equations).
///
/// Pure: the next state depends only on the arguments. A state's steering angle and
/// acceleration outside the limits are first clamped to them. Rejects a non-positive or non-finite
/// `dt_s`, a non-finite state or command, a negative speed and invalid `params`.
pub fn step(
    state: &EgoState,
    control: &Control,
    params: &VehicleParams,
    dt_s: f64,
) -> Result<EgoState, SimError> {
    positive("dt_s", dt_s)?;
    validate_vehicle_params(params)?;
    for (field, value) in [
        ("ego.x", state.x),
        ("ego.y", state.y),
        ("ego.yaw", state.yaw),
        ("ego.a", state.a),
        ("ego.steer", state.steer),
        ("control.accel_cmd_mps2", control.accel_cmd_mps2),
        ("control.steer_cmd_rad", control.steer_cmd_rad),
    ] {
        finite(field, value)?;
    }
    non_negative("ego.v", state.v)?;

    let steer_max = params.steer_max_rad;
    let steer0 = state.steer.clamp(-steer_max, steer_max);
    let target = control.steer_cmd_rad.clamp(-steer_max, steer_max);
    let max_change = params.steer_rate_max_radps * dt_s;
    let steer1 = steer0 + (target - steer0).clamp(-max_change, max_change);
    let steer = |t: f64| steer0 + (steer1 - steer0) * (t / dt_s);

    let (a_min, a_max) = (params.accel_min_mps2, params.accel_max_mps2);
    let a_c = control.accel_cmd_mps2.clamp(a_min, a_max);
    let lon = Longitudinal {
        v0: state.v,
        a0: state.a.clamp(a_min, a_max),
        a_c,
        tau: params.accel_lag_s,
    };
    let l_wb = params.wheelbase_m;
    let pose = [state.x, state.y, state.yaw];

    let (pose, v, a) = match lon.stop_time(dt_s) {
        None => {
            let pose = rk4_pose(pose, 0.0, dt_s, l_wb, |t| lon.speed(t).max(0.0), steer);
            (pose, lon.speed(dt_s).max(0.0), lon.accel(dt_s))
        }
        Some(t_stop) => {
            let pose = if t_stop > 0.0 {
                rk4_pose(pose, 0.0, t_stop, l_wb, |t| lon.speed(t).max(0.0), steer)
            } else {
                pose
            };
            let rest = dt_s - t_stop;
            if a_c > 0.0 && rest > 0.0 {
                let off = Longitudinal {
                    v0: 0.0,
                    a0: 0.0,
                    a_c,
                    tau: params.accel_lag_s,
                };
                let speed = |t: f64| off.speed(t - t_stop).max(0.0);
                let pose = rk4_pose(pose, t_stop, rest, l_wb, speed, steer);
                (pose, off.speed(rest).max(0.0), off.accel(rest))
            } else {
                (pose, 0.0, 0.0)
            }
        }
    };
    Ok(EgoState {
        x: pose[0],
        y: pose[1],
        yaw: pose[2],
        v,
        a,
        steer: steer1,
    })
}

/// The centre of the front bumper, m: the rear axle plus `rear_axle_to_front` along the
/// heading.
pub fn front_bumper(state: &EgoState, params: &VehicleParams) -> (f64, f64) {
    let r = params.rear_axle_to_front_m;
    let (sin, cos) = sin_cos(state.yaw);
    (state.x + r * cos, state.y + r * sin)
}

/// The ego's body: a box of the vehicle's length and width along the heading, centred at
/// the rear axle plus `rear_axle_to_front - length/2` along the heading.
pub fn ego_box(state: &EgoState, params: &VehicleParams) -> OrientedBox {
    let off = params.rear_axle_to_front_m - 0.5 * params.length_m;
    let (sin, cos) = sin_cos(state.yaw);
    OrientedBox {
        x: state.x + off * cos,
        y: state.y + off * sin,
        yaw: state.yaw,
        length: params.length_m,
        width: params.width_m,
    }
}

/// The arc length of the front bumper along `path`, m: the `s` the planner plans.
pub fn front_s(state: &EgoState, params: &VehicleParams, path: &ReferencePath) -> f64 {
    let (x, y) = front_bumper(state, params);
    path.project(x, y).0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(
        state: EgoState,
        control: Control,
        params: &VehicleParams,
        dt: f64,
        n: usize,
    ) -> EgoState {
        (0..n).fold(state, |s, _| step(&s, &control, params, dt).unwrap())
    }

    #[test]
    fn steering_moves_at_most_its_rate_and_stops_at_its_limit() {
        let p = VehicleParams::default();
        let c = Control {
            accel_cmd_mps2: 0.0,
            steer_cmd_rad: 2.0,
        };
        let s1 = step(&EgoState::default(), &c, &p, 0.01).unwrap();
        assert!((s1.steer - 0.004).abs() < 1e-15);
        // 0.6 rad at 0.4 rad/s takes 1.5 s; after 2 s the angle sits at the limit.
        let s = run(EgoState::default(), c, &p, 0.01, 200);
        assert!((s.steer - 0.6).abs() < 1e-12);
        let back = Control {
            accel_cmd_mps2: 0.0,
            steer_cmd_rad: 0.59,
        };
        let s2 = step(&s, &back, &p, 0.01).unwrap();
        assert!((s2.steer - 0.596).abs() < 1e-12);
    }

    /// The lag's closed form: from a = 0 and a command of 2 m/s² for 1 s,
    /// a = 2 (1 - e^{-5}) and v = v₀ + 2 (1 - 0.2 (1 - e^{-5})).
    #[test]
    fn acceleration_lag_matches_the_closed_form() {
        let p = VehicleParams::default();
        let start = EgoState {
            v: 5.0,
            ..EgoState::default()
        };
        let c = Control {
            accel_cmd_mps2: 2.0,
            steer_cmd_rad: 0.0,
        };
        let s = run(start, c, &p, 0.01, 100);
        let decay = (-5.0f64).exp();
        assert!((s.a - 2.0 * (1.0 - decay)).abs() < 1e-9);
        assert!((s.v - (5.0 + 2.0 * (1.0 - 0.2 * (1.0 - decay)))).abs() < 1e-9);
    }

    #[test]
    fn acceleration_is_clamped_to_its_limits() {
        let p = VehicleParams::default();
        let start = EgoState {
            v: 5.0,
            ..EgoState::default()
        };
        let up = run(
            start,
            Control {
                accel_cmd_mps2: 50.0,
                steer_cmd_rad: 0.0,
            },
            &p,
            0.01,
            300,
        );
        assert!(up.a <= 3.0 && up.a > 3.0 - 1e-5);
        let fast = EgoState {
            v: 30.0,
            ..EgoState::default()
        };
        let down = run(
            fast,
            Control {
                accel_cmd_mps2: -50.0,
                steer_cmd_rad: 0.0,
            },
            &p,
            0.01,
            300,
        );
        assert!(down.a >= -9.0 && down.a < -9.0 + 1e-5);
    }

    /// Braking hard from 1 m/s: the speed never goes below 0, and the stopping distance
    /// matches an independent fine Euler integration of v' = a, a' = (a_c - a)/τ.
    #[test]
    fn hard_braking_from_low_speed_stops_at_zero() {
        let p = VehicleParams::default();
        let c = Control {
            accel_cmd_mps2: -9.0,
            steer_cmd_rad: 0.0,
        };
        let mut s = EgoState {
            v: 1.0,
            ..EgoState::default()
        };
        for _ in 0..200 {
            s = step(&s, &c, &p, 0.01).unwrap();
            assert!(s.v >= 0.0);
        }
        assert_eq!(s.v, 0.0);
        assert_eq!(s.a, 0.0);

        let (mut x, mut v, mut a) = (0.0f64, 1.0f64, 0.0f64);
        let h = 1e-6;
        while v > 0.0 {
            x += v * h;
            v += a * h;
            a += (-9.0 - a) / 0.2 * h;
        }
        assert!((s.x - x).abs() < 1e-4, "{} vs {}", s.x, x);
    }

    /// A stopped vehicle told to brake stays at rest; told to drive, it drives off.
    #[test]
    fn standstill_holds_and_releases() {
        let p = VehicleParams::default();
        let rest = EgoState::default();
        let held = run(
            rest,
            Control {
                accel_cmd_mps2: -3.0,
                steer_cmd_rad: 0.0,
            },
            &p,
            0.01,
            50,
        );
        assert_eq!((held.x, held.v, held.a), (0.0, 0.0, 0.0));
        let off = run(
            held,
            Control {
                accel_cmd_mps2: 1.0,
                steer_cmd_rad: 0.0,
            },
            &p,
            0.01,
            100,
        );
        let decay = (-5.0f64).exp();
        assert!((off.v - (1.0 - 0.2 * (1.0 - decay))).abs() < 1e-9);
    }

    #[test]
    fn bumper_and_box_are_placed_along_the_heading() {
        let p = VehicleParams::default();
        let s = EgoState {
            x: 1.0,
            y: 2.0,
            yaw: std::f64::consts::FRAC_PI_2,
            ..EgoState::default()
        };
        let (fx, fy) = front_bumper(&s, &p);
        assert!((fx - 1.0).abs() < 1e-12 && (fy - 5.6).abs() < 1e-12);
        let b = ego_box(&s, &p);
        assert!((b.x - 1.0).abs() < 1e-12 && (b.y - 3.35).abs() < 1e-12);
        assert_eq!((b.length, b.width, b.yaw), (4.5, 1.8, s.yaw));
    }

    #[test]
    fn rejects_bad_inputs() {
        let p = VehicleParams::default();
        let ok = Control::default();
        let s = EgoState {
            v: 3.0,
            ..EgoState::default()
        };
        assert!(step(&s, &ok, &p, 0.0).is_err());
        assert!(step(&s, &ok, &p, f64::NAN).is_err());
        assert!(step(&EgoState { v: -1.0, ..s }, &ok, &p, 0.01).is_err());
        assert!(step(&EgoState { yaw: f64::NAN, ..s }, &ok, &p, 0.01).is_err());
        let nan = Control {
            accel_cmd_mps2: f64::NAN,
            steer_cmd_rad: 0.0,
        };
        assert!(step(&s, &nan, &p, 0.01).is_err());
        let bad = VehicleParams {
            rear_axle_to_front_m: 5.0,
            ..VehicleParams::default()
        };
        assert!(step(&s, &ok, &bad, 0.01).is_err());
        let bad = VehicleParams {
            accel_min_mps2: 1.0,
            ..VehicleParams::default()
        };
        assert!(validate_vehicle_params(&bad).is_err());
        assert!(validate_vehicle_params(&p).is_ok());
    }
}
