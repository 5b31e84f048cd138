//! Replan latency: times 5000 replans of the benchmark scene (n = 60, P = 2, ts = 0.1 s, one
//! uncertain and one confirmed object; `benches/common/mod.rs`) for plans A, B and C, with a
//! persistent workspace and with a fresh one per call, each with the default solve and with
//! clarabel's interior-point method only, and with a persistent workspace answering into one
//! reused result (`plan_into`), and prints p50/p99 in µs with the last replan's active-set
//! steps, warm-started members and active cones.
//!
//! `cargo run --release -p phantasis-planner --example latency [REPLANS] [POLICIES] [MODES]`:
//! REPLANS defaults to 5000, POLICIES are letters (default `CAB`), MODES is a comma-separated
//! choice of `persistent`, `fresh`, `ip-persistent`, `ip-fresh`, `reuse` (default: all five).
//! This is a measurement, not a test.

#[path = "../benches/common/mod.rs"]
mod common;

use std::time::Instant;

use phantasis_model::Policy;
use phantasis_planner::{plan, plan_into, Workspace};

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
        .unwrap_or_else(|| "persistent,fresh,ip-persistent,ip-fresh,reuse".into());
    let modes: Vec<&str> = modes.split(',').collect();
    println!("replans per row: {replans}");
    println!(
        "{:<6} {:<14} {:>8} {:>8} {:>8} {:>6} {:>8} {:>6} {:>6} {:>6}",
        "policy",
        "workspace",
        "p50_us",
        "p99_us",
        "max_us",
        "iters",
        "status",
        "steps",
        "warm",
        "cones"
    );
    for &policy in &policies {
        for &mode in &modes {
            let (persistent, make) = match mode {
                "persistent" | "reuse" => (true, Workspace::new as fn() -> Workspace),
                "fresh" => (false, Workspace::new as fn() -> Workspace),
                "ip-persistent" => (true, Workspace::interior_point_only as fn() -> Workspace),
                "ip-fresh" => (false, Workspace::interior_point_only as fn() -> Workspace),
                other => {
                    eprintln!("unknown mode {other}");
                    std::process::exit(2);
                }
            };
            let mut ws = make();
            let mut times = Vec::with_capacity(replans);
            let mut iterations = 0;
            let mut status = String::new();
            let mut stats = phantasis_planner::SolveStats::default();
            let mut reused = None;
            for k in 0..replans {
                let request = common::scene(policy, k);
                if !persistent {
                    ws = make();
                }
                let result = match (mode, reused.as_mut()) {
                    ("reuse", Some(out)) => {
                        let start = Instant::now();
                        plan_into(&request, &mut ws, out).expect("the benchmark scene is valid");
                        times.push(start.elapsed().as_secs_f64() * 1e6);
                        out
                    }
                    _ => {
                        let start = Instant::now();
                        let result = plan(&request, &mut ws).expect("the benchmark scene is valid");
                        times.push(start.elapsed().as_secs_f64() * 1e6);
                        // The previous result is dropped after the timing, as before.
                        reused.insert(result)
                    }
                };
                iterations = result.iterations;
                status.clone_from(&result.status);
                stats = ws.last_stats().copied().unwrap_or_default();
            }
            times.sort_by(f64::total_cmp);
            println!(
                "{:<6} {:<14} {:>8.1} {:>8.1} {:>8.1} {:>6} {:>8} {:>6} {:>6} {:>6}",
                policy.as_str(),
                mode,
                percentile(&times, 0.5),
                percentile(&times, 0.99),
                times[times.len() - 1],
                iterations,
                status,
                stats.active_set_steps,
                stats.warm_members,
                stats.active_cones
            );
        }
    }
}
