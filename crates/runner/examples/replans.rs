//! The closed loop's replans, counted: runs `RUNS` episodes of every scenario file given and
//! plan (A, B, C, seeds as `phantasis mc --seed 0` draws them) and prints, per plan, how many
//! replans each stage of the planner decided, why the active-set solve found no certificate
//! where it did not, the replan times (µs, wall clock: p50, p99, max, read from the
//! histogram of [`ReplanTimes`] as `replans.csv` of `phantasis mc` reads them), the replans
//! above the 150 µs p99 target by deciding stage and, for the certified ones, by their
//! number of working-set changes, and the slowest replans with their statistics.
//!
//! `cargo run --release -p phantasis-runner --example replans -- RUNS [cold] FILE...`; with
//! `cold` every active-set solve starts from the empty working set
//! ([`SolverOptions::warm_start`] off). This is a measurement, not a test.

use std::collections::BTreeMap;

use phantasis_model::Policy;
use phantasis_planner::{SolvePath, SolverOptions, Workspace};
use phantasis_runner::replan_times::ReplanTimes;
use phantasis_runner::seeds::run_seed;
use phantasis_runner::{draw_instance, episode, Driver};
use phantasis_scenario::Scenario;

/// The p99 target of a plan C replan, µs.
const TAIL_US: u64 = 150;

/// Buckets of working-set changes: first count, name.
const STEP_BUCKETS: [(u32, &str); 5] =
    [(0, "0"), (1, "1-4"), (5, "5-9"), (10, "10-19"), (20, "20+")];

fn main() {
    let mut args = std::env::args().skip(1);
    let runs: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(20);
    let mut files: Vec<String> = args.collect();
    let cold = files.first().is_some_and(|f| f == "cold");
    if cold {
        files.remove(0);
    }
    let mut ws = Workspace::with_options(SolverOptions {
        warm_start: !cold,
        ..SolverOptions::default()
    });
    for policy in [Policy::A, Policy::B, Policy::C] {
        let mut reasons: BTreeMap<String, usize> = BTreeMap::new();
        let mut times = ReplanTimes::default();
        let mut slowest = Vec::new();
        for file in &files {
            let scenario = match Scenario::load(std::path::Path::new(file)) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("{file}: {e}");
                    std::process::exit(2);
                }
            };
            for run in 0..runs {
                let seed = run_seed(0, scenario.name(), run);
                let instance = draw_instance(&scenario, seed);
                let Ok(ep) = episode(&instance, Driver::Planner(policy), seed, &mut ws) else {
                    continue;
                };
                times.merge(&ReplanTimes::of(&ep.plans));
                for p in &ep.plans {
                    if let Some(r) = p.solve.uncertified {
                        let what = format!("{r:?} -> {:?}", p.solve.path);
                        *reasons.entry(what).or_default() += 1;
                    }
                    slowest.push((p.result.solve_time_us, scenario.name().to_string(), p.solve));
                }
            }
        }
        let q = |f: f64| times.quantile_us(f).unwrap_or(0);
        println!(
            "plan {policy}: {} replans, p50 {} us, p99 {} us, max {} us",
            times.replans(),
            q(0.5),
            q(0.99),
            times.max_us()
        );
        println!("  decided by: {:?}", times.paths());
        println!("  no certificate: {reasons:?}");
        // The tail against the p99 target: by deciding stage, and the certified replans by
        // their number of working-set changes.
        let mut by_path: BTreeMap<String, (usize, usize, u64)> = BTreeMap::new();
        let mut by_steps = [(0_usize, 0_usize); STEP_BUCKETS.len()];
        for (us, _, s) in &slowest {
            let slow = usize::from(*us > TAIL_US);
            let e = by_path.entry(format!("{:?}", s.path)).or_default();
            e.0 += 1;
            e.1 += slow;
            e.2 += us;
            if s.path == SolvePath::Certificate {
                let b = STEP_BUCKETS
                    .iter()
                    .rposition(|&(from, _)| s.active_set_steps >= from)
                    .unwrap_or(0);
                by_steps[b].0 += 1;
                by_steps[b].1 += slow;
            }
        }
        for (path, (n, slow, total)) in &by_path {
            println!(
                "  {path}: {n} replans, {slow} above {TAIL_US} us, mean {} us",
                total / *n as u64
            );
        }
        for ((_, name), (n, slow)) in STEP_BUCKETS.iter().zip(by_steps) {
            println!("  certified in {name} steps: {n} replans, {slow} above {TAIL_US} us");
        }
        slowest.sort_by_key(|s| std::cmp::Reverse(s.0));
        // Exact quantiles (the histogram's are its bins' upper edges) and the work done.
        let exact = |f: f64| {
            let at = ((1.0 - f) * slowest.len() as f64) as usize;
            slowest.get(at).map_or(0, |s| s.0)
        };
        let steps: u64 = slowest
            .iter()
            .map(|s| u64::from(s.2.active_set_steps))
            .sum();
        println!(
            "  exact: p50 {} us, p99 {} us; {} working-set changes, {} us in all",
            exact(0.5),
            exact(0.99),
            steps,
            slowest.iter().map(|s| s.0).sum::<u64>()
        );
        for (us, name, s) in slowest.iter().take(8) {
            println!(
                "  slow: {us} us {name} {:?} steps {} warm {} rows {} cones {} active cones {}",
                s.path, s.active_set_steps, s.warm_members, s.rows, s.cones, s.active_cones
            );
        }
    }
}
