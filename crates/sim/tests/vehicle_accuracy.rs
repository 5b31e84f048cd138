//! Accuracy of the kinematic single-track model against closed forms: a straight line, the
//! steady circle of radius `l_wb / tan δ`, and the fourth order of RK4.

use phantasis_model::{EgoState, VehicleParams};
use phantasis_sim::{step, Control};

fn drive(
    start: EgoState,
    control: Control,
    params: &VehicleParams,
    dt: f64,
    steps: usize,
) -> EgoState {
    (0..steps).fold(start, |s, _| step(&s, &control, params, dt).unwrap())
}

#[test]
fn straight_line_at_constant_speed_covers_v_t() {
    let p = VehicleParams::default();
    let start = EgoState {
        v: 13.9,
        yaw: 0.7,
        ..EgoState::default()
    };
    let end = drive(start, Control::default(), &p, 0.01, 1200);
    let dist = 13.9 * 12.0;
    assert!((end.x - dist * 0.7f64.cos()).abs() < 1e-9, "{}", end.x);
    assert!((end.y - dist * 0.7f64.sin()).abs() < 1e-9, "{}", end.y);
    assert_eq!(end.v, 13.9);
}

/// With the steering held at δ the rear axle circles the centre at distance l_wb / tan δ,
/// to the left of the start heading.
#[test]
fn constant_steering_drives_the_kinematic_circle() {
    let p = VehicleParams::default();
    for (delta, v) in [(0.3, 10.0), (-0.5, 5.0), (0.05, 15.0)] {
        let radius = p.wheelbase_m / f64::tan(delta);
        let start = EgoState {
            v,
            steer: delta,
            ..EgoState::default()
        };
        let control = Control {
            accel_cmd_mps2: 0.0,
            steer_cmd_rad: delta,
        };
        let mut s = start;
        for _ in 0..1000 {
            s = step(&s, &control, &p, 0.01).unwrap();
            let dist = s.x.hypot(s.y - radius);
            assert!(
                (dist / radius.abs() - 1.0).abs() < 1e-3,
                "δ = {delta}: {dist} vs {radius}"
            );
        }
        // Heading after 10 s: ψ = v t / R.
        assert!((s.yaw - v * 10.0 / radius).abs() < 1e-6);
    }
}

/// Error of the position at t = 5 s on the circle against the analytic solution
/// x = R sin(ωt), y = R (1 - cos ωt), ω = v / R; RK4's global error is O(dt⁴), so halving
/// dt divides it by about 16.
#[test]
fn rk4_position_error_falls_sixteenfold_when_dt_halves() {
    let p = VehicleParams::default();
    let (delta, v, t_end) = (0.4, 12.0, 5.0);
    let radius = p.wheelbase_m / f64::tan(delta);
    let omega = v / radius;
    let (xa, ya) = (
        radius * (omega * t_end).sin(),
        radius * (1.0 - (omega * t_end).cos()),
    );
    let error = |dt: f64| {
        let steps = (t_end / dt).round() as usize;
        let start = EgoState {
            v,
            steer: delta,
            ..EgoState::default()
        };
        let s = drive(
            start,
            Control {
                accel_cmd_mps2: 0.0,
                steer_cmd_rad: delta,
            },
            &p,
            dt,
            steps,
        );
        (s.x - xa).hypot(s.y - ya)
    };
    let (e1, e2, e3) = (error(0.1), error(0.05), error(0.025));
    let (r1, r2) = (e1 / e2, e2 / e3);
    eprintln!("RK4 error at 5 s: {e1:.3e} (0.1 s), {e2:.3e} (0.05 s), {e3:.3e} (0.025 s); ratios {r1:.2}, {r2:.2}");
    assert!(e1 > 1e-9, "error {e1} too small to measure the order");
    assert!((12.0..=20.0).contains(&r1), "ratio {r1} ({e1} / {e2})");
    assert!((12.0..=20.0).contains(&r2), "ratio {r2} ({e2} / {e3})");
}
