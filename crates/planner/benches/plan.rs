//! Replan cost of plans C, A and B on the default grid (n = 60, P = 2, ts = 0.1 s) with one
//! confirmed and one uncertain object, with a persistent workspace and with a fresh solver
//! per call. The interior-point iterations of each case are printed before it runs.
//!
//! `cargo bench -p phantasis-planner --bench plan`

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use phantasis_model::{DetectorRates, ObjectPrediction, PlanRequest, PlannerParams, Policy};
use phantasis_planner::{initial_pins, plan, Workspace};

/// The ego at 12 m/s, a confirmed lead 35 m ahead at 10 m/s, an uncertain stationary object
/// 60 m ahead (the scene of `examples/latency.rs`).
fn scene(policy: Policy) -> PlanRequest {
    let params = PlannerParams::default();
    let n = params.n;
    let pinned = initial_pins(100.0, 12.0, 0.0, &params);
    let t = |i: usize| i as f64 * params.ts;
    let lead = ObjectPrediction {
        id: 1,
        existence: 0.99,
        mean: (0..n).map(|i| 135.0 + 10.0 * t(i)).collect(),
        std: (0..n).map(|i| 0.3 + 0.05 * t(i)).collect(),
        speed: vec![10.0; n],
        present: None,
        kind: phantasis_model::ObjectKind::Tracked,
    };
    let suspect = ObjectPrediction {
        id: 2,
        existence: 0.3,
        mean: vec![160.0; n],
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
    }
}

fn replan(c: &mut Criterion) {
    for policy in [Policy::C, Policy::A, Policy::B] {
        let request = scene(policy);
        let result = plan(&request, &mut Workspace::new()).expect("the benchmark scene is valid");
        eprintln!(
            "plan {policy}: {} iterations, status {}",
            result.iterations, result.status
        );
        let mut ws = Workspace::new();
        c.bench_function(&format!("plan_{policy}_persistent"), |b| {
            b.iter(|| plan(std::hint::black_box(&request), &mut ws).map(|r| r.iterations))
        });
        c.bench_function(&format!("plan_{policy}_fresh"), |b| {
            b.iter(|| {
                plan(std::hint::black_box(&request), &mut Workspace::new()).map(|r| r.iterations)
            })
        });
    }
}

criterion_group!(benches, replan);
criterion_main!(benches);
