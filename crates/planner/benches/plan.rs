//! Replan cost of plans C, A and B on the default grid (n = 60, P = 2, ts = 0.1 s) with one
//! confirmed and one uncertain object: with a persistent workspace and with a fresh one per
//! call, each with the default solve (the certified active-set solve, clarabel when it finds
//! no certificate) and with clarabel's interior-point method only. The interior-point
//! iterations of each case are printed before it runs.
//!
//! `cargo bench -p phantasis-planner --bench plan`

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use phantasis_model::Policy;
use phantasis_planner::{plan, Workspace};

fn replan(c: &mut Criterion) {
    for policy in [Policy::C, Policy::A, Policy::B] {
        let request = common::scene(policy, 0);
        for (method, make) in [
            ("", Workspace::new as fn() -> Workspace),
            ("_interior_point", Workspace::interior_point_only),
        ] {
            let result = plan(&request, &mut make()).expect("the benchmark scene is valid");
            eprintln!(
                "plan {policy}{method}: {} iterations, status {}",
                result.iterations, result.status
            );
            let mut ws = make();
            c.bench_function(&format!("plan_{policy}{method}_persistent"), |b| {
                b.iter(|| plan(std::hint::black_box(&request), &mut ws).map(|r| r.iterations))
            });
            c.bench_function(&format!("plan_{policy}{method}_fresh"), |b| {
                b.iter(|| plan(std::hint::black_box(&request), &mut make()).map(|r| r.iterations))
            });
        }
    }
}

criterion_group!(benches, replan);
criterion_main!(benches);
