//! The planner's steady state allocates nothing: a stream of replans through
//! `plan_into`, each certified by the active-set solve (or the standstill hold), counts no
//! heap allocation after its first few, for A, B and C; and every one of those plans is the
//! plan that `plan` returns for the same stream.
//!
//! The count is dhat's (`dhat::Alloc` as this test binary's global allocator): every
//! allocation and reallocation of the process while the replan runs.

#[path = "../benches/common/mod.rs"]
mod scene;

use phantasis_model::{ObjectKind, ObjectPrediction, PlanRequest, PlanResult, Policy};
use phantasis_planner::{plan, plan_into, SolvePath, Workspace};

#[global_allocator]
static ALLOC: dhat::Alloc = dhat::Alloc;

/// Heap blocks allocated so far by the process.
fn blocks() -> u64 {
    dhat::HeapStats::get().total_blocks
}

/// The bench scene of replan `k` with three more stationary objects far ahead, so that the
/// object lists have five entries.
fn crowded(policy: Policy, k: usize) -> PlanRequest {
    let mut r = scene::scene(policy, k);
    let n = r.params.n;
    for (id, at, p) in [(3, 190.0, 0.95), (4, 205.0, 0.5), (5, 230.0, 0.2)] {
        r.objects.push(ObjectPrediction {
            id,
            existence: p,
            mean: vec![at; n],
            std: vec![0.4; n],
            speed: vec![0.0; n],
            present: None,
            kind: ObjectKind::Tracked,
        });
    }
    r
}

/// A standing ego 1 m inside the bound of a stopped car: the standstill hold.
fn standing(policy: Policy, k: usize) -> PlanRequest {
    let mut r = scene::scene(policy, k);
    let n = r.params.n;
    r.pinned = vec![100.0; r.params.pin + 1];
    r.objects = vec![ObjectPrediction {
        id: 1,
        existence: 0.99,
        mean: vec![101.3 + 0.001 * (k % 7) as f64; n],
        std: vec![0.1; n],
        speed: vec![0.0; n],
        present: None,
        kind: ObjectKind::Tracked,
    }];
    r
}

/// Runs `replans` requests through `plan_into` (one workspace, one result) and through
/// `plan` (another workspace): the allocations of each `plan_into` call from the sixth on,
/// after asserting that both give the same plan and that `path` decided it.
fn stream(requests: &[PlanRequest], path: SolvePath) -> Vec<u64> {
    let (mut ws, mut reference_ws) = (Workspace::new(), Workspace::new());
    let mut out: PlanResult = plan(&requests[0], &mut ws).unwrap();
    let mut counts = Vec::new();
    for (k, r) in requests.iter().enumerate() {
        let before = blocks();
        plan_into(r, &mut ws, &mut out).unwrap();
        let after = blocks();
        let mut expected = plan(r, &mut reference_ws).unwrap();
        expected.solve_time_us = out.solve_time_us;
        assert_eq!(out, expected, "replan {k}");
        assert_eq!(ws.last_stats().unwrap().path, path, "replan {k}");
        if k >= 5 {
            counts.push(after - before);
        }
    }
    counts
}

#[test]
fn certified_replans_and_holds_allocate_nothing_in_the_steady_state() {
    let _profiler = dhat::Profiler::builder().testing().build();
    for policy in [Policy::A, Policy::B, Policy::C] {
        for (name, make, path) in [
            (
                "bench scene",
                scene::scene as fn(Policy, usize) -> PlanRequest,
                SolvePath::Certificate,
            ),
            ("five objects", crowded, SolvePath::Certificate),
            ("standing inside the bound", standing, SolvePath::Hold),
        ] {
            let requests: Vec<PlanRequest> = (0..60).map(|k| make(policy, k)).collect();
            let counts = stream(&requests, path);
            assert!(
                counts.iter().all(|&c| c == 0),
                "{policy:?}, {name}: allocations per replan {counts:?}"
            );
        }
    }
}
