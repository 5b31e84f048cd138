//! Sweeps: the grid is the cartesian product of its axes, invalid axes are named, a cell with
//! the scenario's own rates is the Monte Carlo itself, every cell runs the same seeds, and the
//! result is the same on 1 or 2 threads.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use phantasis_runner::mc::{self, Control, McSettings};
use phantasis_runner::model::{DetectorRates, Policy};
use phantasis_runner::scenario::Scenario;
use phantasis_runner::seeds::run_seed;
use phantasis_runner::sweep::{self, Cell, Grid, Sweep, SweepError, SweepSettings};
use phantasis_runner::{draw_instance, stats};

fn scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(format!("{name}.toml"));
    Scenario::load(&path).expect("shipped scenario validates")
}

fn grid(tp: &[f64], fp: &[f64]) -> Grid {
    Grid {
        tp: tp.to_vec(),
        fp: fp.to_vec(),
        ..Grid::default()
    }
}

fn run(scenario: &Scenario, settings: &SweepSettings) -> Sweep {
    let stop = AtomicBool::new(false);
    let control = Control {
        stop: &stop,
        progress: &|| {},
    };
    sweep::run_sweep(scenario, settings, control).expect("sweep runs")
}

fn flags(problems: &[SweepError]) -> Vec<&'static str> {
    problems
        .iter()
        .map(|e| match e {
            SweepError::Grid { flag, .. } => *flag,
            SweepError::Mc(_) => "mc",
        })
        .collect()
}

#[test]
fn cells_are_the_cartesian_product_in_ascending_order() {
    let g = Grid {
        tp: vec![0.9, 0.7],
        fp: vec![0.6, 0.2, 0.4],
        prior: Some(vec![0.3, 0.1]),
        assumed_tp: None,
        assumed_fp: Some(vec![0.5]),
    };
    let cells = g.cells();
    assert_eq!(cells.len(), 2 * 3 * 2);
    // Every combination once, by brute force over the axes as given.
    for tp in [0.9, 0.7] {
        for fp in [0.6, 0.2, 0.4] {
            for prior in [0.3, 0.1] {
                let hits = cells
                    .iter()
                    .filter(|c| {
                        c.tp == tp
                            && c.fp == fp
                            && c.prior == Some(prior)
                            && c.assumed_fp == Some(0.5)
                    })
                    .count();
                assert_eq!(hits, 1, "tp {tp} fp {fp} prior {prior}");
            }
        }
    }
    let keys: Vec<(f64, f64, f64)> = cells
        .iter()
        .map(|c| (c.tp, c.fp, c.prior.unwrap_or(f64::NAN)))
        .collect();
    assert!(keys.windows(2).all(|w| w[0] < w[1]), "ascending: {keys:?}");
    assert!(cells.iter().all(|c| c.assumed_tp.is_none()));
}

#[test]
fn invalid_axes_are_named() {
    let bad = |g: Grid| flags(&g.validate());
    assert_eq!(bad(grid(&[1.3], &[0.5])), vec!["--tp"]);
    assert_eq!(bad(grid(&[0.9], &[-0.1])), vec!["--fp"]);
    assert_eq!(bad(grid(&[f64::NAN], &[0.5])), vec!["--tp"]);
    assert_eq!(bad(grid(&[], &[0.5])), vec!["--tp"]);
    assert_eq!(bad(grid(&[0.9, 0.9], &[0.5])), vec!["--tp"]);
    // tp = fp = 1: a miss is impossible under both hypotheses.
    assert_eq!(bad(grid(&[0.9, 1.0], &[1.0])), vec!["--fp"]);
    // fp = 1 with tp < 1 is informative (a miss proves existence) and allowed.
    assert!(bad(grid(&[0.9], &[1.0])).is_empty());
    let with_prior = |p: f64| Grid {
        prior: Some(vec![p]),
        ..grid(&[0.9], &[0.5])
    };
    assert_eq!(bad(with_prior(1.0)), vec!["--prior"]);
    assert_eq!(bad(with_prior(0.0)), vec!["--prior"]);
    assert!(bad(with_prior(0.5)).is_empty());
    // Assumed tp = fp = 0: a detection is impossible under both hypotheses.
    let assumed = Grid {
        assumed_tp: Some(vec![0.0]),
        assumed_fp: Some(vec![0.0]),
        ..grid(&[0.9], &[0.5])
    };
    assert_eq!(bad(assumed), vec!["--assumed-fp"]);
    assert!(matches!(
        sweep::parse_list("--tp", "0.7,,0.9"),
        Err(SweepError::Grid { flag: "--tp", .. })
    ));
    assert!(matches!(
        sweep::parse_list("--fp", " "),
        Err(SweepError::Grid { flag: "--fp", .. })
    ));
    assert_eq!(
        sweep::parse_list("--tp", "0.7, 0.95").ok(),
        Some(vec![0.7, 0.95])
    );
    let settings = SweepSettings {
        grid: grid(&[0.9], &[0.5]),
        runs: 0,
        plans: vec![Policy::Z],
        threads: 1,
        base_seed: 0,
    };
    assert_eq!(flags(&settings.validate()), vec!["--runs"]);
}

#[test]
fn a_cell_overrides_rates_prior_and_assumed_rates() {
    let s = scenario("phantom_ahead");
    let mut instance = draw_instance(&s, 5);
    let cell = Cell {
        tp: 0.8,
        fp: 0.3,
        prior: Some(0.4),
        assumed_tp: None,
        assumed_fp: Some(0.1),
    };
    cell.apply(&mut instance);
    assert_eq!(instance.sensor.rates, DetectorRates::new(0.8, 0.3));
    assert_eq!(instance.tracker.birth_prior, 0.4);
    assert_eq!(
        instance.tracker.assumed_rates,
        Some(DetectorRates::new(0.8, 0.1))
    );
    let plain = Cell {
        assumed_fp: None,
        prior: None,
        ..cell
    };
    let mut instance = draw_instance(&s, 5);
    plain.apply(&mut instance);
    assert_eq!(instance.tracker.assumed_rates, None);
    // The scenario's prior (0.2, as written in phantom_ahead.toml) is kept.
    assert_eq!(instance.tracker.birth_prior, 0.2);
}

#[test]
fn the_scenarios_own_rates_reproduce_the_monte_carlo_and_cells_share_seeds() {
    let s = scenario("phantom_ahead");
    let runs = 3;
    let settings = SweepSettings {
        // The scenario's own rates (tp 0.9, fp 0.6) and a second cell.
        grid: grid(&[0.9], &[0.3, 0.6]),
        runs,
        plans: vec![Policy::C],
        threads: 2,
        base_seed: 4,
    };
    let result = run(&s, &settings);
    assert_eq!(result.rows.len(), 2);
    let stop = AtomicBool::new(false);
    let control = Control {
        stop: &stop,
        progress: &|| {},
    };
    let mc_settings = McSettings {
        runs,
        plans: vec![Policy::C],
        threads: 1,
        base_seed: 4,
        log_worst: 0,
    };
    let batch = mc::run_batch(
        std::slice::from_ref(&s),
        &mc_settings,
        control,
        mc::simulate,
    )
    .expect("batch runs");
    let own = result
        .rows
        .iter()
        .find(|r| r.cell.fp == 0.6)
        .expect("cell fp 0.6");
    let max_decel: Vec<f64> = batch
        .rows
        .iter()
        .filter_map(|r| r.metrics().map(|m| m.max_decel))
        .collect();
    assert_eq!(own.all.max_decel, stats::Mean::of(&max_decel));
    let harsh = batch
        .rows
        .iter()
        .filter(|r| r.metrics().is_some_and(|m| m.harsh_brake))
        .count() as u64;
    assert_eq!(own.all.harsh_brake.count, harsh);
    // Both cells see the same worlds: the phantom/real split is the one of the run seeds.
    let real = (0..runs)
        .filter(|&i| {
            draw_instance(&s, run_seed(4, "phantom_ahead", i))
                .suspect
                .real
        })
        .count() as u64;
    for row in &result.rows {
        assert_eq!(row.real.n, real, "cell fp {}", row.cell.fp);
        assert_eq!(row.phantom.n, runs - real);
    }
}

#[test]
fn assumed_rates_equal_to_the_true_ones_change_nothing_and_threads_do_not_matter() {
    let s = scenario("phantom_ahead");
    let base = SweepSettings {
        grid: grid(&[0.8], &[0.4]),
        runs: 2,
        plans: vec![Policy::B, Policy::C],
        threads: 1,
        base_seed: 9,
    };
    let explicit = SweepSettings {
        grid: Grid {
            assumed_tp: Some(vec![0.8]),
            assumed_fp: Some(vec![0.4]),
            ..base.grid.clone()
        },
        threads: 2,
        ..base.clone()
    };
    let (a, b) = (run(&s, &base), run(&s, &explicit));
    let strip = |s: &Sweep| -> Vec<_> {
        s.rows
            .iter()
            .map(|r| (r.plan, r.all.clone(), r.phantom.clone(), r.real.clone()))
            .collect()
    };
    assert_eq!(strip(&a), strip(&b));
    // Byte-identical CSV on 1 and 2 threads.
    let two = run(
        &s,
        &SweepSettings {
            threads: 2,
            ..base.clone()
        },
    );
    assert_eq!(
        sweep::csv_text(&a).expect("csv"),
        sweep::csv_text(&two).expect("csv")
    );
    // Column count agrees with the header.
    let text = sweep::csv_text(&a).expect("csv");
    let widths: Vec<usize> = text.lines().map(|l| l.split(',').count()).collect();
    assert_eq!(widths.len(), 1 + 2);
    assert!(widths.iter().all(|&w| w == sweep::csv_columns().len()));
}
