//! Property test: over random scenes, every returned plan satisfies every constraint of its
//! policy (checked independently from the returned s), and every failure is plan Z with its
//! reason.

mod common;

use phantasis_model::{
    DetectorRates, ObjectPrediction, PlanRequest, PlannerParams, Policy, Weighting,
};
use phantasis_planner::{initial_pins, plan, Workspace};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

#[derive(Debug, Clone)]
struct ObjectDraw {
    ahead_m: f64,
    speed_mps: f64,
    std_m: f64,
    std_growth: f64,
    existence: f64,
    present_from: usize,
    present_len: usize,
}

#[derive(Debug, Clone)]
struct SceneDraw {
    grid: (usize, usize, f64),
    s0: f64,
    v0: f64,
    a0: f64,
    v_ref: f64,
    tp: f64,
    fp: f64,
    policy: Policy,
    existence_weighting: bool,
    risk: bool,
    objects: Vec<ObjectDraw>,
}

fn object_draw() -> impl Strategy<Value = ObjectDraw> {
    let ahead = prop_oneof![-5.0..20.0f64, 0.0..90.0f64, 0.0..90.0f64];
    let from = prop_oneof![Just(0usize), 0usize..40];
    (
        ahead,
        -3.0..15.0f64,
        0.1..2.0f64,
        0.0..0.5f64,
        0.0..=1.0f64,
        from,
        1usize..60,
    )
        .prop_map(
            |(ahead_m, speed_mps, std_m, std_growth, existence, present_from, present_len)| {
                ObjectDraw {
                    ahead_m,
                    speed_mps,
                    std_m,
                    std_growth,
                    existence,
                    present_from,
                    present_len,
                }
            },
        )
}

fn scene_draw() -> impl Strategy<Value = SceneDraw> {
    let grid = prop_oneof![
        Just((12usize, 1usize, 0.2)),
        Just((20, 2, 0.1)),
        Just((30, 3, 0.1)),
        Just((40, 2, 0.2))
    ];
    let policy = prop_oneof![
        Just(Policy::A),
        Just(Policy::B),
        Just(Policy::C),
        Just(Policy::C)
    ];
    (
        grid,
        (0.0..500.0f64, 0.0..16.0f64, -3.0..2.0f64, 5.0..16.0f64),
        (0.5..=1.0f64, 0.0..0.7f64),
        policy,
        (any::<bool>(), prop::bool::weighted(0.2)),
        prop::collection::vec(object_draw(), 0..4),
    )
        .prop_map(
            |(
                grid,
                (s0, v0, a0, v_ref),
                (tp, fp),
                policy,
                (existence_weighting, risk),
                objects,
            )| SceneDraw {
                grid,
                s0,
                v0,
                a0,
                v_ref,
                tp,
                fp,
                policy,
                existence_weighting,
                risk,
                objects,
            },
        )
}

fn request(d: &SceneDraw) -> PlanRequest {
    let (n, pin, ts) = d.grid;
    let params = PlannerParams {
        n,
        pin,
        ts,
        v_ref: d.v_ref,
        weighting: if d.existence_weighting {
            Weighting::Existence
        } else {
            Weighting::Paper
        },
        risk_weight: if d.risk { 30.0 } else { 0.0 },
        risk_iterations: 2,
        ..PlannerParams::default()
    };
    let pinned = initial_pins(d.s0, d.v0, d.a0, &params);
    let origin = pinned[pin];
    let objects = d
        .objects
        .iter()
        .enumerate()
        .map(|(k, o)| {
            let t = |i: usize| (i as f64 - pin as f64) * ts;
            ObjectPrediction {
                id: 10 + k as u64,
                existence: o.existence,
                mean: (0..n)
                    .map(|i| origin + o.ahead_m + o.speed_mps * t(i).max(0.0))
                    .collect(),
                std: (0..n)
                    .map(|i| o.std_m + o.std_growth * t(i).abs())
                    .collect(),
                speed: vec![o.speed_mps; n],
                present: Some(
                    (0..n)
                        .map(|i| i >= o.present_from && i < o.present_from + o.present_len)
                        .collect(),
                ),
                kind: phantasis_model::ObjectKind::Tracked,
            }
        })
        .collect();
    PlanRequest {
        params,
        detector: DetectorRates::new(d.tp, d.fp),
        policy: d.policy,
        pinned,
        objects,
        confirmed: Vec::new(),
        crossing: None,
    }
}

proptest! {
    #![proptest_config(Config { cases: 96, rng_seed: RngSeed::Fixed(2020), failure_persistence: None, ..Config::default() })]

    #[test]
    fn every_plan_satisfies_its_policys_constraints_or_is_plan_z_with_a_reason(d in scene_draw()) {
        let request = request(&d);
        let result = plan(&request, &mut Workspace::new()).map_err(|e| TestCaseError::fail(e.to_string()))?;
        if let Err(problem) = common::check(&request, &result) {
            return Err(TestCaseError::fail(format!("{problem}; status {}", result.status)));
        }
    }

    #[test]
    fn the_certified_solves_agree_with_clarabel_alone(d in scene_draw()) {
        // The active-set optimum and the full-brake infeasibility certificate against
        // clarabel's interior-point method on the same request.
        let request = request(&d);
        let fail = |e: phantasis_planner::PlanError| TestCaseError::fail(e.to_string());
        let fast = plan(&request, &mut Workspace::new()).map_err(fail)?;
        let ip = plan(&request, &mut Workspace::interior_point_only()).map_err(fail)?;
        let certified = fast.fallback.as_deref().is_some_and(|r| r.starts_with("infeasible: even a full brake"));
        let ip_infeasible = ip.fallback.as_deref().is_some_and(|r| r.contains("PrimalInfeasible"));
        prop_assert_eq!(certified, ip_infeasible, "{:?} / {:?}", fast.fallback, ip.fallback);
        prop_assert_eq!(fast.policy, ip.policy, "{:?} / {:?}", fast.fallback, ip.fallback);
        if fast.fallback.is_none() {
            let scale = ip.cost.abs().max(1.0);
            prop_assert!(fast.cost <= ip.cost + 1e-8 * scale, "{} vs {}", fast.cost, ip.cost);
            prop_assert!(fast.cost >= ip.cost - 1e-6 * scale, "{} vs {}", fast.cost, ip.cost);
        }
    }
}

/// The draws above include plans and both kinds of fallback, so the property is not vacuous.
#[test]
fn the_scene_distribution_produces_plans_and_both_kinds_of_fallback() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::new(Config {
        rng_seed: RngSeed::Fixed(2020),
        ..Config::default()
    });
    let (mut solved, mut stopping, mut infeasible) = (0, 0, 0);
    let mut ws = Workspace::new();
    for _ in 0..96 {
        let Ok(tree) = scene_draw().new_tree(&mut runner) else {
            continue;
        };
        let Ok(result) = plan(&request(&tree.current()), &mut ws) else {
            continue;
        };
        match result.fallback.as_deref() {
            None => solved += 1,
            Some(reason) if reason.contains("inside the pinned stopping distance") => stopping += 1,
            Some(reason) if reason.starts_with("infeasible: even a full brake") => infeasible += 1,
            Some(_) => {}
        }
    }
    assert!(
        solved >= 30 && stopping >= 3 && infeasible >= 3,
        "solved {solved}, stopping {stopping}, infeasible {infeasible}"
    );
}
