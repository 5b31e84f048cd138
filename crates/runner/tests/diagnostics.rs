//! Per-run diagnostics on a scripted run against values computed by hand: a stopped car ahead,
//! a detector that never misses it (tp = 1), no survival loss, publication at the first
//! detection.
//!
//! At t = 0 the ego's front bumper is at 3.6 m (rear axle at 0), at 10 m/s with no
//! acceleration. The car's rear is at `s_m - 2` (4 m long). Existence starts from the birth
//! prior 0.2 updated by each detection with tp = 1, fp = 0.5: odds 0.25 · 2^k after k
//! detections, so it reaches p_confirm = 0.9 (odds 9) at the 6th detection, t = 0.5 s.
//!
//! Avoidable: the car enters the object list at t = 0, a replan instant, so the latency is
//! the pinned segment 2 · 0.1 s plus the lag 0.2 s = 0.4 s (4 m at 10 m/s); the ramp to
//! -8 m/s² at 30 m/s³ lasts 8/30 s and covers 10 τ - 5 τ³ m, leaving 10 - 15 τ² m/s, then
//! v²/16 m to rest: the front stops at 15.1596 m. A car whose rear is 5 cm beyond is
//! avoidable, 5 cm short is not.

mod common;

use phantasis_runner::metrics::{self, Metrics};
use phantasis_runner::model::Policy;
use phantasis_runner::planner::Workspace;
use phantasis_runner::scenario::Scenario;
use phantasis_runner::{drive, Driver};

fn scripted(s_m: f64, p_real: f64) -> Scenario {
    let tracker = "p_survive = 1.0\nbirth_prior = 0.2\npublish_hits = 1\npublish_cycles = 1";
    let text = common::stopped_car(s_m, p_real, 1.0, tracker);
    Scenario::parse(&text, "scripted.toml").expect("valid")
}

fn run(s: &Scenario, plan: Policy) -> Metrics {
    let (instance, record) =
        drive(s, Driver::Planner(plan), 3, &mut Workspace::new()).expect("episode runs");
    metrics::compute(&instance, &record)
}

fn close(got: Option<f64>, want: f64) -> bool {
    got.is_some_and(|g| (g - want).abs() < 1e-9)
}

/// Where the front comes to rest under the latency and the full brake (module docs).
fn stop_m() -> f64 {
    let tau: f64 = 8.0 / 30.0;
    let v = 10.0 - 15.0 * tau * tau;
    3.6 + 4.0 + 10.0 * tau - 5.0 * tau.powi(3) + v * v / 16.0
}

#[test]
fn detection_listing_and_confirmation_of_a_car_far_ahead() {
    let m = run(&scripted(60.0, 1.0), Policy::C);
    let d = &m.diagnostics;
    // Rear at 58 m, front at 3.6 m, closing at 10 m/s.
    assert!(close(d.detect_t, 0.0), "{d:?}");
    assert!(close(d.detect_dist, 54.4), "{d:?}");
    assert!(close(d.detect_ttc, 5.44), "{d:?}");
    assert_eq!((d.listed_t, d.listed_dist), (d.detect_t, d.detect_dist));
    assert!(close(d.confirm_t, 0.5), "{d:?}");
    assert_eq!(d.track_rebirths, 0);
    // Far enough to stop: avoidable, and no plan-Z fallback of any kind.
    assert_eq!(d.avoidable, Some(true));
    assert_eq!(
        (d.plan_z_infeasible, d.plan_z_solver, d.plan_z_standstill),
        (0, 0, 0)
    );
    assert_eq!(m.plan_z_count, 0);
}

#[test]
fn avoidable_is_the_full_brake_from_the_listing_state() {
    let stop = stop_m();
    assert!((stop - 15.15963).abs() < 1e-5, "{stop}");
    for (margin, expected) in [(0.05, true), (-0.05, false)] {
        let s_m = stop + margin + 2.0;
        for plan in [Policy::A, Policy::B] {
            let m = run(&scripted(s_m, 1.0), plan);
            assert_eq!(
                m.diagnostics.avoidable,
                Some(expected),
                "rear {margin:+} m from the stop, plan {plan}"
            );
            assert!(close(m.diagnostics.detect_dist, s_m - 2.0 - 3.6));
        }
    }
    // Plan B stops in time where it is avoidable, from the same state.
    let b = run(&scripted(stop + 1.0 + 2.0, 1.0), Policy::B);
    assert_eq!(b.diagnostics.avoidable, Some(true));
    assert!(!b.collision);
}

#[test]
fn a_phantom_suspect_has_no_avoidable_and_its_place_is_the_sources() {
    let m = run(&scripted(60.0, 0.0), Policy::A);
    let d = &m.diagnostics;
    assert_eq!(d.avoidable, None);
    // A ghost is reported with fp = 0.5: its first report is at some cycle; the distance
    // is its source's rear ahead of the ego's front then.
    let t = d.detect_t.expect("reported within 3 s at fp 0.5");
    let front = 3.6 + 10.0 * t; // plan A ignores it: the ego holds 10 m/s
    assert!(
        (d.detect_dist.expect("a distance") - (58.0 - front)).abs() < 0.05,
        "{d:?}"
    );
}
