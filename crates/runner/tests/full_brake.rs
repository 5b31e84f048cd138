//! Plan Z in the closed loop brakes at the vehicle's full braking capability: a stopped car
//! first reported inside the stopping distance is met with `b_z`, not with the reserve's
//! `b_safe`.

use phantasis_runner::model::Policy;
use phantasis_runner::scenario::Scenario;
use phantasis_runner::{draw_instance, episode, metrics, planner::Workspace, Driver};

/// A stopped car whose rear is 24.15 m ahead of the ego's front bumper at 13.9 m/s (its
/// centre 30 m along the path, the bumper at 3.6 m). The first plan that sees it (t0 = 0.2 s,
/// its pins 2.8 m further) has at most 21.3 m minus 3 std to the car: a full brake from its
/// pins needs 0.3·13.9 + 13.9²/16 = 16.2 m plus d0 = 2 m and the noise tolerance 0.5 m, so
/// the plan is plan Z; 13.9²/(2·6) = 16.1 m at b_safe would not stop in time.
fn scenario(b_z: f64) -> Scenario {
    let text = format!(
        r#"
name = "close_stopped_car"
description = "a stopped car reported inside the stopping distance"
[episode]
duration_s = 6.0
dt_s = 0.01
[road]
lane_width_m = 3.5
path = {{ kind = "straight", length_m = 200.0 }}
[ego]
desired_speed_mps = 13.9
[sensor]
cycle_s = 0.1
tp = 1.0
fp = 0.5
[planner]
b_z = {b_z}
[suspect]
id = 1
p_real = 1.0
ghost_duration_s = 1.0
s_m = 30.0
d_m = 0.0
length_m = 4.5
width_m = 1.8
speed = {{ kind = "stopped" }}
lateral = {{ kind = "keep" }}
appear_s = 0.0
"#
    );
    Scenario::parse(&text, "close_stopped_car.toml").expect("valid scenario")
}

/// The episode's largest deceleration (m/s²), whether a plan fell back to plan Z, and
/// whether the ego hit the car.
fn run(b_z: f64) -> (f64, bool, bool) {
    let s = scenario(b_z);
    let instance = draw_instance(&s, 1);
    let record = episode(
        &instance,
        Driver::Planner(Policy::B),
        1,
        &mut Workspace::new(),
    )
    .expect("episode runs");
    let fell_back = record.plans.iter().any(|p| p.result.fallback.is_some());
    let m = metrics::compute(&instance, &record);
    (m.max_decel, fell_back, m.collision)
}

#[test]
fn plan_z_brakes_at_the_full_brake() {
    // b_z = 8 m/s² (the default, the plans' a_min): the vehicle reaches it (its own limit is
    // 9 m/s²; the controller's feedback adds a little).
    let (decel, fell_back, hit) = run(8.0);
    assert!(fell_back, "the car is inside the stopping distance");
    assert!((7.8..=9.0).contains(&decel), "{decel} m/s²");
    assert!(!hit, "the full brake stops in time");
    // With b_z = b_safe = 6 m/s², plan Z brakes at the reserve's deceleration only, and the
    // same car is hit.
    let (soft, fell_back, hit) = run(6.0);
    assert!(fell_back);
    assert!(soft < 7.0, "{soft} m/s²");
    assert!(hit, "6 m/s² does not stop in time");
}
