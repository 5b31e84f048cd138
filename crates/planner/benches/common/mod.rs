//! The benchmark scene shared by `benches/plan.rs` and `examples/latency.rs`.

use phantasis_model::{DetectorRates, ObjectPrediction, PlanRequest, PlannerParams, Policy};
use phantasis_planner::initial_pins;

/// Replan `k` of the benchmark scene: the ego at 12 m/s, a confirmed lead vehicle 35 m
/// ahead at 10 m/s, and an uncertain stationary object 60 m ahead; with `k > 0` positions
/// move a little (`0.01 m · (k mod 50)`) so that every replan has new numbers.
pub fn scene(policy: Policy, k: usize) -> PlanRequest {
    let params = PlannerParams::default();
    let n = params.n;
    let shift = 0.01 * (k % 50) as f64;
    let pinned = initial_pins(100.0 + shift, 12.0, 0.0, &params);
    let t = |i: usize| i as f64 * params.ts;
    let lead = ObjectPrediction {
        id: 1,
        existence: 0.99,
        mean: (0..n).map(|i| 135.0 + shift + 10.0 * t(i)).collect(),
        std: (0..n).map(|i| 0.3 + 0.05 * t(i)).collect(),
        speed: vec![10.0; n],
        present: None,
        kind: phantasis_model::ObjectKind::Tracked,
    };
    let suspect = ObjectPrediction {
        id: 2,
        existence: 0.3,
        mean: vec![160.0 - shift; n],
        std: vec![0.5; n],
        speed: vec![0.0; n],
        present: None,
        kind: phantasis_model::ObjectKind::Tracked,
    };
    PlanRequest {
        params,
        detector: DetectorRates::new(0.9, 0.6),
        policy,
        pinned,
        objects: vec![lead, suspect],
        confirmed: Vec::new(),
        crossing: None,
    }
}
