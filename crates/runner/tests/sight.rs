//! The sight-distance speed limit in closed loop: on a straight road seen only to the sensor's
//! range, the hypothetical stopped vehicle at the end of the visible path holds plan C at the
//! speed that can stop within the visible distance, the closed form with the reaction and
//! the latencies included; plan A, which ignores it, drives at its desired speed, and plan B,
//! which treats it as real, slower than C.

use phantasis_runner::frame::Episode;
use phantasis_runner::model::Policy;
use phantasis_runner::planner::Workspace;
use phantasis_runner::scenario::Scenario;
use phantasis_runner::sensor::hypothetical::HYPOTHETICAL_PATH_ID;
use phantasis_runner::{draw_instance, episode, Driver};

/// A straight road seen to 30 m (a short-range sensor); the ego wants 16 m/s and starts at
/// 8 m/s; nothing on the road (the suspect is a ghost behind the ego, never in view).
const ROAD: &str = r#"
name = "short_sight"
description = "Straight road seen to 30 m"

[episode]
duration_s = 20.0
dt_s = 0.01

[road]
lane_width_m = 3.5
path = { kind = "straight", length_m = 600.0 }

[ego]
desired_speed_mps = 16.0
initial_speed_mps = 8.0

[sensor]
cycle_s = 0.1
range_m = 30.0
tp = 0.9
fp = 0.2

[occlusion]
along_path = true

[suspect]
id = 1
p_real = 0.0
ghost_duration_s = 0.1
s_m = -50.0
d_m = 0.0
length_m = 4.5
width_m = 1.8
speed = { kind = "stopped" }
lateral = { kind = "keep" }
"#;

/// One 20 s episode of the road.
fn drive(policy: Policy) -> Episode {
    let scenario = Scenario::parse(ROAD, "short_sight.toml").expect("valid scenario");
    let instance = draw_instance(&scenario, 3);
    let record = episode(
        &instance,
        Driver::Planner(policy),
        3,
        &mut Workspace::default(),
    )
    .expect("episode runs");
    assert!(record.collision.is_none());
    record
}

/// The ego's mean speed over the last 5 s, m/s: its progress over them.
fn settled_speed(record: &Episode) -> f64 {
    let front = |t_us| {
        record
            .frames
            .iter()
            .find(|f| f.t_us == t_us)
            .expect("a frame")
            .ego_front_s
    };
    (front(20_000_000) - front(15_000_000)) / 5.0
}

/// `v` with `v t + v² / (2 b) = d`: the closed form `√(2 b d)` with a reaction time `t`.
fn sight_speed(b: f64, t: f64, d: f64) -> f64 {
    -b * t + ((b * t) * (b * t) + 2.0 * b * d).sqrt()
}

#[test]
fn plan_c_drives_at_the_speed_that_stops_within_the_visible_distance() {
    let (b, t_react, d0, k_std) = (6.0, 0.3, 2.0, 3.0 * 0.01);
    let c = drive(Policy::C);
    // Every plan of the last 5 s keeps its stop before the hypothetical vehicle possible at
    // the next plan's first pinned state (index 2P = 4, its backward speed), and nearly all
    // keep it exactly possible: that speed is the closed form for the distance left there
    // (the others brake a little after their pins were rebuilt from the measured state: the
    // vehicle runs ahead of its plan until it is 0.5 m off, every 2.2 s here).
    let (mut checked, mut exact) = (0, 0);
    for p in c.plans.iter().filter(|p| p.t0_us >= 15_000_000) {
        let hypothetical = p
            .objects
            .iter()
            .find(|o| o.id == HYPOTHETICAL_PATH_ID)
            .expect("the end of the visible path");
        let s = &p.result.branches[0].s;
        let v = (s[4] - s[3]) / 0.1;
        let room = hypothetical.mean[4] - k_std - d0 - s[4];
        let limit = sight_speed(b, t_react, room);
        assert!(v <= limit + 1e-6, "t0 {}: {v} above {limit} m/s", p.t0_us);
        exact += usize::from((v - limit).abs() < 1e-3);
        checked += 1;
    }
    assert_eq!(checked, 25);
    assert!(exact >= 18, "{exact} of {checked} plans at the limit");
    // In closed loop the hypothetical vehicle stands at the end of the view 0.5 s ago
    // (detect_latency_s), v · 0.5 s nearer than 30 m, and the plan's index 2P is 0.4 s after
    // its view: with t_react the speed that stops within the visible distance is
    //     v (0.3 + 0.4 + 0.5) + v² / (2 b) = 30 - 2 - 0.03,   v = 12.48 m/s.
    let closed_form = sight_speed(b, t_react + 0.4 + 0.5, 30.0 - d0 - k_std);
    assert!((closed_form - 12.48).abs() < 0.01);
    // The ego settles within 3 % of it (2 % above: the vehicle runs ahead of its plans by
    // up to the 0.5 m at which the pins are rebuilt, so it sees a little farther).
    let settled = settled_speed(&c);
    assert!(
        (settled - closed_form).abs() < 0.03 * closed_form,
        "C settles at {settled} m/s, the closed form is {closed_form} m/s"
    );
    let a = settled_speed(&drive(Policy::A));
    assert!((a - 16.0).abs() < 0.05, "A at {a} m/s");
    let b_speed = settled_speed(&drive(Policy::B));
    assert!(
        b_speed < settled - 1.0,
        "B at {b_speed} m/s, C at {settled} m/s"
    );
}
