//! The closed loop's replans, counted: runs `RUNS` episodes of every scenario file given and
//! plan (A, B, C, seeds as `phantasis mc --seed 0` draws them) and prints, per plan, how many
//! replans each stage of the planner decided, why the active-set solve found no certificate
//! where it did not, the replan times (µs, wall clock: p50, p99, max, read from the
//! histogram of [`ReplanTimes`] as `replans.csv` of `phantasis mc` reads them) and the
//! slowest replans with their statistics.
//!
//! `cargo run --release -p phantasis-runner --example replans -- RUNS [cold] FILE...`; with
//! `cold` every active-set solve starts from the empty working set
//! ([`SolverOptions::warm_start`] off). This is a measurement, not a test.

use std::collections::BTreeMap;

use phantasis_model::Policy;
use phantasis_planner::{SolverOptions, Workspace};
use phantasis_runner::replan_times::ReplanTimes;
use phantasis_runner::seeds::run_seed;
use phantasis_runner::{draw_instance, episode, Driver};
use phantasis_scenario::Scenario;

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
        slowest.sort_by_key(|s| std::cmp::Reverse(s.0));
        for (us, name, s) in slowest.iter().take(8) {
            println!(
                "  slow: {us} us {name} {:?} steps {} warm {} rows {} cones {} active cones {}",
                s.path, s.active_set_steps, s.warm_members, s.rows, s.cones, s.active_cones
            );
        }
    }
}
