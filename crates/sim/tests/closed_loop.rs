//! The controller on the vehicle, closed loop: tracking a braking reference and holding an
//! arc, with the default gains and the vehicle's 0.2 s acceleration lag.

use phantasis_model::{ControllerParams, EgoState, PathSpec, VehicleParams};
use phantasis_sim::{
    front_s, step, ConstantSpeedReference, Controller, LongitudinalReference, PlanReference,
    ReferencePath,
};

const DT: f64 = 0.01;

/// Cruise at v₀ until t_b, then brake at b to standstill: the closed form of the reference.
fn braking(s0: f64, v0: f64, t_b: f64, b: f64, t: f64) -> (f64, f64) {
    if t <= t_b {
        return (s0 + v0 * t, v0);
    }
    let u = (t - t_b).min(v0 / b);
    (s0 + v0 * t_b + v0 * u - 0.5 * b * u * u, v0 - b * u)
}

/// Runs the closed loop for 12 s and returns the largest position and speed errors against
/// the closed form.
fn track_braking(t_b: f64) -> (f64, f64, EgoState) {
    let vehicle = VehicleParams::default();
    let ctl = Controller::new(ControllerParams::default(), vehicle.clone()).unwrap();
    let path = ReferencePath::new(&PathSpec::Straight { length_m: 300.0 }).unwrap();
    let (v0, b) = (13.9, 3.0);
    let s0 = vehicle.rear_axle_to_front_m;
    let ts = 0.1;
    let points: Vec<f64> = (0..=130)
        .map(|i| braking(s0, v0, t_b, b, i as f64 * ts).0)
        .collect();
    let reference = PlanReference::new(0.0, ts, points).unwrap();
    let mut state = EgoState {
        v: v0,
        ..EgoState::default()
    };
    let (mut max_ds, mut max_dv) = (0.0f64, 0.0f64);
    for k in 0..1200 {
        let t = k as f64 * DT;
        let control = ctl.command(&state, &path, &reference, t).unwrap();
        state = step(&state, &control, &vehicle, DT).unwrap();
        let (s_ref, v_ref) = braking(s0, v0, t_b, b, t + DT);
        max_ds = max_ds.max((front_s(&state, &vehicle, &path) - s_ref).abs());
        max_dv = max_dv.max((state.v - v_ref).abs());
    }
    (max_ds, max_dv, state)
}

#[test]
fn tracks_a_braking_reference_to_standstill() {
    let (ds, dv, end) = track_braking(2.0);
    eprintln!("braking at 2 s: max |Δs| = {ds:.4} m, max |Δv| = {dv:.4} m/s");
    assert!(ds <= 0.2, "position error {ds} m");
    assert!(dv <= 0.2, "speed error {dv} m/s");
    assert!(end.v < 0.05, "still moving at {} m/s", end.v);
    // A grid-unaligned braking start.
    let (ds, dv, _) = track_braking(3.05);
    eprintln!("braking at 3.05 s: max |Δs| = {ds:.4} m, max |Δv| = {dv:.4} m/s");
    assert!(ds <= 0.2 && dv <= 0.2, "{ds} m, {dv} m/s");
}

#[test]
fn holds_a_fifty_metre_arc_at_ten_metres_per_second() {
    let vehicle = VehicleParams::default();
    let ctl = Controller::new(ControllerParams::default(), vehicle.clone()).unwrap();
    let path = ReferencePath::new(&PathSpec::Arc {
        curvature_1pm: 0.02,
        length_m: 250.0,
    })
    .unwrap();
    let reference = ConstantSpeedReference {
        t0_s: 0.0,
        s0_m: vehicle.rear_axle_to_front_m,
        v_mps: 10.0,
    };
    let mut state = EgoState {
        v: 10.0,
        ..EgoState::default()
    };
    let mut max_d = 0.0f64;
    for k in 0..1200 {
        let t = k as f64 * DT;
        let control = ctl.command(&state, &path, &reference, t).unwrap();
        state = step(&state, &control, &vehicle, DT).unwrap();
        if t >= 3.0 {
            max_d = max_d.max(path.project(state.x, state.y).1.abs());
        }
    }
    eprintln!("arc: max |d| after 3 s = {max_d:.4} m");
    assert!(max_d < 0.2, "lateral error {max_d} m");
    // Kept pace with the reference: 12 s at 10 m/s.
    let s_ref = reference.sample(12.0).s_m;
    assert!((front_s(&state, &vehicle, &path) - s_ref).abs() < 0.2);
}
