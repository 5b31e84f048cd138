//! Occluded intersection in closed loop: with an uncompliant car on the hidden cross street,
//! the plan that ignores the occlusion (A) collides on some seeds; the plan that keeps a
//! full brake before the conflict zone possible for the hypothetical car (C) collides on
//! none of them, and crosses later than A where A got through.

use std::path::Path;

use phantasis_runner::planner::Workspace;
use phantasis_runner::scenario::Scenario;
use phantasis_runner::{draw_instance, episode, metrics, model::Policy, Driver};

fn scenario() -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/variants/occluded_intersection_uncompliant.toml");
    Scenario::load(&path).expect("occluded_intersection_uncompliant validates")
}

fn run(s: &Scenario, policy: Policy, seed: u64) -> metrics::Metrics {
    let instance = draw_instance(s, seed);
    let record = episode(
        &instance,
        Driver::Planner(policy),
        seed,
        &mut Workspace::default(),
    )
    .expect("episode runs");
    metrics::compute(&record)
}

#[test]
fn c_does_not_collide_with_an_uncompliant_hidden_car_where_a_does() {
    let s = scenario();
    let mut a_collided = 0;
    for seed in 0..16 {
        let instance = draw_instance(&s, seed);
        assert!(instance.suspect.real, "the variant always has the car");
        let a = run(&s, Policy::A, seed);
        let c = run(&s, Policy::C, seed);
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
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/phantom_ahead.toml");
    let s = Scenario::load(&path).expect("phantom_ahead validates");
    assert_eq!(run(&s, Policy::C, 1).time_to_cross, None);
}
