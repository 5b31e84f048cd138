//! Occluded intersection in closed loop: with an uncompliant car on the hidden cross street,
//! the plan that ignores the occlusion (A) collides on some seeds; the plan that keeps a
//! full brake before the conflict zone possible for the hypothetical car (C) collides on
//! none of them, and crosses later than A where A got through.

mod common;

use phantasis_runner::scenario::Scenario;
use phantasis_runner::{draw_instance, model::Policy};

fn scenario() -> Scenario {
    common::scenario("variants/occluded_intersection_uncompliant")
}

#[test]
fn c_does_not_collide_with_an_uncompliant_hidden_car_where_a_does() {
    let s = scenario();
    let mut a_collided = 0;
    for seed in 0..16 {
        let instance = draw_instance(&s, seed);
        assert!(instance.suspect.real, "the variant always has the car");
        let a = common::closed_loop(&s, Policy::A, seed);
        let c = common::closed_loop(&s, Policy::C, seed);
        assert!(!c.collision, "seed {seed}: C collided");
        // C waited where it could not see: it crosses later than A.
        let (ta, tc) = (
            a.time_to_cross.expect("a crossing"),
            c.time_to_cross.expect("a crossing"),
        );
        if !a.collision && ta.is_finite() {
            assert!(tc > ta, "seed {seed}: C crossed at {tc} s, A at {ta} s");
        }
        a_collided += usize::from(a.collision);
    }
    // A collides on a share of the seeds (25 % over 200 runs of the Monte Carlo).
    assert!(a_collided >= 1, "A never collided on 16 seeds");
}

#[test]
fn scenarios_without_crossings_report_no_time_to_cross() {
    let s = common::scenario("phantom_ahead");
    assert_eq!(common::closed_loop(&s, Policy::C, 1).time_to_cross, None);
}

#[test]
fn on_the_blind_curve_c_stops_within_sight_and_loses_less_time_than_b() {
    let s = common::scenario("blind_curve");
    let (mut real, mut phantom) = (0, 0);
    for seed in 0..16 {
        let instance = draw_instance(&s, seed);
        let a = common::closed_loop(&s, Policy::A, seed);
        let b = common::closed_loop(&s, Policy::B, seed);
        let c = common::closed_loop(&s, Policy::C, seed);
        assert!(!c.collision && !b.collision, "seed {seed}");
        if instance.suspect.real {
            real += 1;
        } else {
            // Nothing stands beyond the bend: A drives through at its desired speed, C slows
            // down to what it can stop within its sight, B crawls toward the end of its view.
            phantom += 1;
            assert!(
                a.time_lost.abs() < 0.05,
                "seed {seed}: A lost {}",
                a.time_lost
            );
            assert!(
                a.time_lost < c.time_lost && c.time_lost < b.time_lost,
                "seed {seed}: A {} C {} B {}",
                a.time_lost,
                c.time_lost,
                b.time_lost
            );
        }
    }
    assert!(real >= 4 && phantom >= 4, "{real} real, {phantom} phantom");
}
