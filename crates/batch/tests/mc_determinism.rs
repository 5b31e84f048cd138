//! The Monte Carlo batch is a function of its arguments: the run seeds follow
//! `run_seed(base, scenario, run)`, a row is what a single `phantasis run` with its seed
//! gives, and every result file but `timing.csv` is byte-identical on 1 or 2 threads and for
//! either order of the scenarios.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use common::{files, scenarios, settings};

use phantasis_batch::batch::Batch;
use phantasis_batch::engine::simulate;
use phantasis_batch::output::write_results;
use phantasis_batch::records::WALL_CLOCK_FILES;
use phantasis_batch::row::ScenarioSet;
use phantasis_model::Policy;
use phantasis_planner::Workspace;
use phantasis_runner::replan_times::ReplanTimes;
use phantasis_runner::seeds::run_seed;
use phantasis_runner::{draw_instance, episode, metrics, Driver};

const RUNS: u64 = 6;
const BASE_SEED: u64 = 11;

fn batch(set: &ScenarioSet, threads: usize) -> Batch {
    let plans = [Policy::C, Policy::A, Policy::B];
    common::mc(
        set,
        &settings(RUNS, &plans, threads, BASE_SEED, 1),
        simulate,
    )
}

#[test]
fn outputs_do_not_depend_on_threads_or_scenario_order() {
    let forward = scenarios(&["cut_in", "crosswalk"]);
    let backward = scenarios(&["crosswalk", "cut_in"]);
    let dirs: Vec<tempfile::TempDir> = (0..3).map(|_| tempfile::tempdir().expect("tmp")).collect();
    for (dir, (scenarios, threads)) in
        dirs.iter()
            .zip([(&forward, 1), (&forward, 2), (&backward, 2)])
    {
        let b = batch(scenarios, threads);
        assert!(!b.interrupted);
        assert_eq!(b.rows.len() as u64, 2 * 3 * RUNS);
        write_results(&b, scenarios, dir.path(), common::VERSION).expect("results written");
    }
    let mut outputs: Vec<BTreeMap<PathBuf, Vec<u8>>> =
        dirs.iter().map(|d| files(d.path())).collect();
    for o in &mut outputs {
        for wall_clock in WALL_CLOCK_FILES {
            assert!(o.remove(Path::new(wall_clock)).is_some());
        }
    }
    let reference = &outputs[0];
    // runs.csv, summary.json, summary.md, index.html, two plots, and 1 log per plan per
    // scenario.
    assert_eq!(reference.len(), 4 + 2 + 6, "{:?}", reference.keys());
    let runs_csv = String::from_utf8(reference[Path::new("runs.csv")].clone()).expect("utf8");
    assert_eq!(runs_csv.lines().count() as u64, 1 + 2 * 3 * RUNS);
    for (i, other) in outputs.iter().enumerate().skip(1) {
        assert_eq!(
            reference.keys().collect::<Vec<_>>(),
            other.keys().collect::<Vec<_>>(),
            "file set {i}"
        );
        for (name, bytes) in reference {
            assert!(
                bytes == &other[name],
                "{} differs in output {i}",
                name.display()
            );
        }
    }
}

#[test]
fn rows_carry_derived_seeds_and_reproduce_single_runs() {
    let set = scenarios(&["phantom_ahead"]);
    let b = batch(&set, 2);
    // Sorted by plan, then run index; every plan of one run index shares its seed.
    let rows = b.rows.to_vec().expect("rows");
    let keys: Vec<(Policy, u64)> = rows.iter().map(|r| (r.plan, r.run_index)).collect();
    let expected: Vec<(Policy, u64)> = [Policy::A, Policy::B, Policy::C]
        .into_iter()
        .flat_map(|p| (0..RUNS).map(move |i| (p, i)))
        .collect();
    assert_eq!(keys, expected);
    for row in &rows {
        assert_eq!(
            row.seed,
            run_seed(BASE_SEED, "phantom_ahead", row.run_index)
        );
        // What `phantasis run scenarios/phantom_ahead.toml --plan P --seed SEED` computes.
        let instance = draw_instance(&set.scenarios()[0], row.seed);
        let single = episode(
            &instance,
            Driver::Planner(row.plan),
            row.seed,
            &mut Workspace::new(),
        )
        .expect("episode runs");
        let m = metrics::compute(&instance, &single);
        let got = row.metrics().expect("run finished");
        assert_eq!(row.suspect_real, Some(instance.suspect.real));
        // Everything but the wall-clock solve times is identical.
        let deterministic = |m: &metrics::Metrics| metrics::Metrics {
            solve_us_p50: 0,
            solve_us_max: 0,
            replans: ReplanTimes::default(),
            ..m.clone()
        };
        assert_eq!(
            deterministic(got),
            deterministic(&m),
            "run {}",
            row.run_index
        );
    }
    let seeds: Vec<u64> = rows.iter().take(RUNS as usize).map(|r| r.seed).collect();
    let mut distinct = seeds.clone();
    distinct.sort_unstable();
    distinct.dedup();
    assert_eq!(distinct.len(), seeds.len());
}
