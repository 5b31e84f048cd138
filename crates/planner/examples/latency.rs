//! Replan latency: times 5000 replans of the default benchmark scene (n = 60, P = 2,
//! ts = 0.1 s, one uncertain and one confirmed object) for plans A, B and C, with a
//! persistent workspace and with a fresh one per call, and prints p50/p99 in µs.
//!
//! `cargo run --release -p phantasis-planner --example latency [REPLANS] [POLICIES] [MODES]`:
//! REPLANS defaults to 5000, POLICIES are letters (default `CAB`), MODES is `persistent`,
//! `fresh` or both comma-separated (the default). This is a measurement, not a test.

use std::time::Instant;

use phantasis_model::{DetectorRates, ObjectPrediction, PlanRequest, PlannerParams, Policy};
use phantasis_planner::{initial_pins, plan, Workspace};

/// The benchmark scene at replan `k`: the ego at 12 m/s, a confirmed lead vehicle 35 m ahead
/// at 10 m/s, and an uncertain stationary object 60 m ahead; positions move a little with k
/// so that every replan has new numbers.
fn scene(policy: Policy, k: usize) -> PlanRequest {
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
    }
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn main() {
    let replans: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(5000);
    let policies: Vec<Policy> = std::env::args()
        .nth(2)
        .unwrap_or_else(|| "CAB".into())
        .chars()
        .filter_map(|c| c.to_string().parse().ok())
        .collect();
    let modes = std::env::args()
        .nth(3)
        .unwrap_or_else(|| "persistent,fresh".into());
    println!("replans per row: {replans}");
    println!(
        "{:<6} {:<11} {:>8} {:>8} {:>8} {:>6} {:>8}",
        "policy", "workspace", "p50_us", "p99_us", "max_us", "iters", "status"
    );
    for &policy in &policies {
        for persistent in [true, false]
            .into_iter()
            .filter(|&p| modes.contains(if p { "persistent" } else { "fresh" }))
        {
            let mut ws = Workspace::new();
            let mut times = Vec::with_capacity(replans);
            let mut iterations = 0;
            let mut status = String::new();
            for k in 0..replans {
                let request = scene(policy, k);
                if !persistent {
                    ws = Workspace::new();
                }
                let start = Instant::now();
                let result = plan(&request, &mut ws).expect("the benchmark scene is valid");
                times.push(start.elapsed().as_secs_f64() * 1e6);
                iterations = result.iterations;
                status = result.status;
            }
            times.sort_by(f64::total_cmp);
            println!(
                "{:<6} {:<11} {:>8.1} {:>8.1} {:>8.1} {:>6} {:>8}",
                policy.as_str(),
                if persistent { "persistent" } else { "fresh" },
                percentile(&times, 0.5),
                percentile(&times, 0.99),
                times[times.len() - 1],
                iterations,
                status
            );
        }
    }
}
