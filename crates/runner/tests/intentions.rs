//! Unprotected crossing in closed loop: the plan that assumes the other driver yields (A)
//! collides with drivers who go on some seeds; the intention-aware plan (C) collides on none
//! of these seeds and, against drivers who yield, crosses no later than the plan that always
//! yields (B) on average.

mod common;

use phantasis_runner::model::LateralMotion;
use phantasis_runner::{draw_instance, model::Policy};

#[test]
fn c_reads_the_intention_a_ignores_it_b_always_waits() {
    let s = common::scenario("unprotected_crossing");
    let (mut a_collided, mut yielders) = (0, 0);
    let (mut b_time, mut c_time) = (0.0, 0.0);
    for seed in 0..24 {
        let instance = draw_instance(&s, seed);
        let yields = matches!(
            instance.objects.last().map(|o| &o.lateral),
            Some(LateralMotion::Cross { decel_mps2, .. }) if *decel_mps2 > 0.0
        );
        let a = common::closed_loop(&s, Policy::A, seed);
        let c = common::closed_loop(&s, Policy::C, seed);
        assert!(!c.collision, "seed {seed}: C collided");
        a_collided += usize::from(a.collision);
        if yields {
            let b = common::closed_loop(&s, Policy::B, seed);
            yielders += 1;
            b_time += b.time_to_cross.expect("a crossing");
            c_time += c.time_to_cross.expect("a crossing");
        }
    }
    assert!(a_collided >= 1, "A never collided on 24 seeds");
    assert!(yielders >= 5, "{yielders} yielding drivers");
    assert!(
        c_time <= b_time,
        "C {c_time} s vs B {b_time} s over {yielders} yielders"
    );
}
