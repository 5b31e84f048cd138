//! Sweeps: the grid is the cartesian product of any fields, bad values are named by their
//! flag, a cell is the scenario with the cell's values written into it (the same as `mc`
//! with `--set`), every cell runs the same seeds and the same other draws, `sweep.csv` holds
//! the paired differences of the runs, and the result is the same on 1 or 2 threads.

mod common;

use std::collections::BTreeMap;
use std::sync::atomic::AtomicBool;

use common::{grid_of, scenario, scenarios, settings};
use phantasis_batch::engine::{run_batch, simulate, Selection};
use phantasis_batch::grid::{cell_scenarios, parse_list, AxisSpec, Grid, GridAxes};
use phantasis_batch::output::{write_results, write_sweep};
use phantasis_batch::row::ScenarioSet;
use phantasis_batch::settings::SettingsBuilder;
use phantasis_batch::stats::{Mean, PairedRate};
use phantasis_batch::sweep::{assemble, Sweep, Swept};
use phantasis_batch::sweep_csv::{csv_columns, csv_text};
use phantasis_batch::work::Work;
use phantasis_batch::BatchError;
use phantasis_model::{DetectorRates, Policy};
use phantasis_runner::draw_instance;
use phantasis_runner::seeds::run_seed;
use phantasis_scenario::{Override, Overrides};

const ABC: [Policy; 3] = [Policy::A, Policy::B, Policy::C];

fn rates(tp: &[f64], fp: &[f64]) -> Vec<AxisSpec> {
    vec![
        AxisSpec::numbers("--tp", "sensor.tp", tp),
        AxisSpec::numbers("--fp", "sensor.fp", fp),
    ]
}

/// The sweep of `grid` (with its cell scenarios) on `set`.
fn run(
    set: &ScenarioSet,
    grid: &Grid,
    cells: &[phantasis_scenario::Scenario],
    runs: u64,
    threads: usize,
    seed: u64,
) -> Sweep {
    let settings = settings(runs, &ABC, threads, seed, 0);
    let work = Work::sweep(set, &settings, grid, cells);
    let never = AtomicBool::new(false);
    let batches = run_batch(&work, Selection::default(), &[], &never, simulate).expect("runs");
    let swept = Swept {
        scenario: &set.infos()[0],
        settings: &settings,
        grid,
    };
    assemble(swept, batches, false).expect("rows")
}

fn problems(name: &str, axes: Vec<AxisSpec>) -> Vec<String> {
    let set = scenarios(&[name]);
    let built = GridAxes { axes }.build();
    match built {
        Err(e) => e.iter().map(|e| e.to_string()).collect(),
        Ok(grid) => cell_scenarios(&set.scenarios()[0], &grid)
            .err()
            .unwrap_or_default(),
    }
}

#[test]
fn cells_are_the_cartesian_product_in_grid_order() {
    let set = scenarios(&["phantom_ahead"]);
    let mut axes = rates(&[0.9, 0.7], &[0.6, 0.2, 0.4]);
    axes.push(AxisSpec::numbers(
        "--prior",
        "tracker.birth_prior",
        &[0.3, 0.1],
    ));
    axes.push(AxisSpec::numbers(
        "--assumed-fp",
        "tracker.assumed_rates.fp",
        &[0.5],
    ));
    let (grid, cells) = grid_of(&set, axes);
    assert_eq!(cells.len(), 2 * 3 * 2);
    // Every combination once, by brute force over the axes as given.
    let nominal: Vec<_> = cells.iter().map(|s| s.nominal()).collect();
    for tp in [0.9, 0.7] {
        for fp in [0.6, 0.2, 0.4] {
            for prior in [0.3, 0.1] {
                let hits = nominal
                    .iter()
                    .filter(|n| {
                        n.sensor.rates == DetectorRates::new(tp, fp)
                            && n.tracker.birth_prior == prior
                            // The assumed tp follows the true one.
                            && n.tracker.assumed_rates == Some(DetectorRates::new(tp, 0.5))
                    })
                    .count();
                assert_eq!(hits, 1, "tp {tp} fp {fp} prior {prior}");
            }
        }
    }
    // Ascending on each axis, the first slowest.
    let keys: Vec<(f64, f64, f64)> = nominal
        .iter()
        .map(|n| (n.sensor.rates.tp, n.sensor.rates.fp, n.tracker.birth_prior))
        .collect();
    assert!(keys.windows(2).all(|w| w[0] < w[1]), "ascending: {keys:?}");
    assert_eq!(
        grid.describe(&grid.cells()[0]),
        "sensor.tp=0.7 sensor.fp=0.2 tracker.birth_prior=0.1 tracker.assumed_rates.fp=0.5"
    );
    // Cells of other fields than rates: a string axis keeps its order.
    let (grid, cells) = grid_of(
        &set,
        vec![
            AxisSpec::grid("planner.weighting=existence,paper").expect("valid"),
            AxisSpec::grid("planner.b_safe=6,4").expect("valid"),
        ],
    );
    let got: Vec<(phantasis_model::Weighting, f64)> = cells
        .iter()
        .map(|s| (s.nominal().planner.weighting, s.nominal().planner.b_safe))
        .collect();
    use phantasis_model::Weighting::{Existence, Paper};
    assert_eq!(
        got,
        [
            (Existence, 4.0),
            (Existence, 6.0),
            (Paper, 4.0),
            (Paper, 6.0)
        ]
    );
    assert_eq!(grid.shown(&grid.cells()[1]), ["existence", "6"]);
}

#[test]
fn bad_values_are_named_by_their_flag() {
    assert_eq!(
        problems("phantom_ahead", rates(&[0.9, 1.3], &[0.5])),
        ["--tp 1.3: sensor.tp = 1.3 is outside [0, 1]"]
    );
    assert_eq!(
        problems("phantom_ahead", rates(&[0.9], &[f64::NAN])),
        ["--fp nan: sensor.fp = NaN is not a finite number"]
    );
    // tp = fp = 1: a miss is impossible under both hypotheses, named by the fp axis.
    assert_eq!(
        problems("phantom_ahead", rates(&[0.9, 1.0], &[1.0])),
        [
            "--fp 1.0: sensor.fp = 1 with sensor.tp = 1: a miss is impossible under both \
          hypotheses, so the existence filter cannot update"
        ]
    );
    // fp = 1 with tp < 1 is informative (a miss proves existence) and allowed.
    assert!(problems("phantom_ahead", rates(&[0.9], &[1.0])).is_empty());
    let mut prior = rates(&[0.9], &[0.5]);
    prior.push(AxisSpec::numbers("--prior", "tracker.birth_prior", &[1.0]));
    assert_eq!(
        problems("phantom_ahead", prior),
        ["--prior 1.0: tracker.birth_prior = 1 is outside (0, 1)"]
    );
    assert_eq!(
        problems(
            "phantom_ahead",
            vec![
                AxisSpec::numbers("--assumed-tp", "tracker.assumed_rates.tp", &[0.0]),
                AxisSpec::numbers("--assumed-fp", "tracker.assumed_rates.fp", &[0.0]),
            ]
        ),
        [
            "--assumed-fp 0.0: tracker.assumed_rates.fp = 0 with tracker.assumed_rates.tp = 0: \
          a detection is impossible under both hypotheses, so the existence filter cannot \
          update"
        ]
    );
    let grid = |text: &str| vec![AxisSpec::grid(text).expect("PATH=V,...")];
    assert_eq!(
        problems("phantom_ahead", grid("planner.weighting=paper,sometimes"))[0]
            .split(", expected")
            .next(),
        Some("--grid planner.weighting=sometimes: planner.weighting = \"sometimes\" is unknown")
    );
    // A cross-field problem keeps its place in the file and names the value.
    let v_max = problems("phantom_ahead", grid("planner.v_max=16.7,5"));
    assert_eq!(v_max.len(), 1, "{v_max:?}");
    assert!(
        v_max[0].contains("ego.desired_speed_mps")
            && v_max[0].ends_with("(with --grid planner.v_max=5)"),
        "{v_max:?}"
    );
    assert_eq!(
        problems("phantom_ahead", grid("planner.b_safe=4,4.0")),
        ["--grid: planner.b_safe: a value is given twice"]
    );
    assert!(matches!(
        parse_list("--tp", "0.7,,0.9"),
        Err(BatchError::Setting { field: "--tp", .. })
    ));
    assert!(matches!(
        parse_list("--fp", " "),
        Err(BatchError::Setting { field: "--fp", .. })
    ));
    assert_eq!(parse_list("--tp", "0.7, 0.95").ok(), Some(vec![0.7, 0.95]));
    let zero = SettingsBuilder {
        runs: 0,
        threads: 1,
        ..SettingsBuilder::default()
    };
    assert!(matches!(
        zero.build().expect_err("invalid")[..],
        [BatchError::Setting {
            field: "--runs",
            ..
        }]
    ));
}

#[test]
fn a_planner_sweep_is_the_monte_carlo_with_set_byte_for_byte_per_cell() {
    let set = scenarios(&["phantom_ahead"]);
    let (grid, cells) = grid_of(
        &set,
        vec![AxisSpec::grid("planner.p_confirm=0.95,0.6").expect("valid")],
    );
    let runs = 4;
    let sweep = run(&set, &grid, &cells, runs, 2, 5);
    let dir = tempfile::tempdir().expect("tmp");
    write_sweep(&sweep, &dir.path().join("sweep")).expect("written");
    let sweep_runs = std::fs::read_to_string(dir.path().join("sweep/runs.csv")).expect("runs.csv");
    for (cell, value) in ["0.6", "0.95"].into_iter().enumerate() {
        let o = Override::assign(&format!("planner.p_confirm={value}")).expect("valid");
        let file = scenario("phantom_ahead");
        let with_set = phantasis_scenario::Scenario::load_with(
            std::path::Path::new(file.origin()),
            &Overrides::new(vec![o]).expect("one"),
        )
        .expect("valid");
        let mc_set = ScenarioSet::new(vec![with_set]).expect("one");
        let batch = common::mc(&mc_set, &settings(runs, &ABC, 1, 5, 0), simulate);
        let out = dir.path().join(format!("mc{cell}"));
        write_results(&batch, &mc_set, &out, common::VERSION).expect("written");
        let mc_runs = std::fs::read_to_string(out.join("runs.csv")).expect("runs.csv");
        // The sweep's rows of the cell, without `cell` and the value, are mc's rows.
        let prefix = format!("{cell},{value},");
        let cell_rows: Vec<&str> = sweep_runs
            .lines()
            .filter_map(|l| l.strip_prefix(&prefix))
            .collect();
        let mc_rows: Vec<&str> = mc_runs.lines().skip(1).collect();
        assert_eq!(cell_rows.len(), 3 * runs as usize);
        assert_eq!(cell_rows, mc_rows, "cell {cell}");
        assert!(
            mc_rows[0].contains("--set 'planner.p_confirm="),
            "{}",
            mc_rows[0]
        );
    }
    let header = sweep_runs.lines().next().expect("header");
    assert!(
        header.starts_with("cell,planner.p_confirm,scenario,plan,run,seed,"),
        "{header}"
    );
}

#[test]
fn cells_share_seeds_and_a_swept_draw_leaves_the_others() {
    let set = scenarios(&["lead_vehicle_clutter"]);
    let (grid, cells) = grid_of(
        &set,
        vec![AxisSpec::grid("sensor.clutter_mean=0.5,2.0").expect("valid")],
    );
    let sweep = run(&set, &grid, &cells, 3, 2, 8);
    let s = &set.scenarios()[0];
    // The phantom/real split is the one of the run seeds in both cells.
    let real = (0..3)
        .filter(|&i| {
            draw_instance(s, run_seed(8, "lead_vehicle_clutter", i))
                .suspect
                .real
        })
        .count() as u64;
    for row in &sweep.rows {
        assert_eq!(row.real().n, real);
        assert_eq!(row.phantom().n, 3 - real);
    }
    // Every draw but the swept one is the same in both cells, run by run.
    let draws = |cell: usize| -> BTreeMap<(u64, Policy), Vec<(String, f64)>> {
        sweep.batches[cell]
            .rows
            .to_vec()
            .expect("rows")
            .iter()
            .map(|r| ((r.run_index, r.plan), r.drawn.clone()))
            .collect()
    };
    let (low, high) = (draws(0), draws(1));
    assert_eq!(low.len(), 9);
    for (key, a) in &low {
        let b = &high[key];
        for ((name, x), (other, y)) in a.iter().zip(b) {
            assert_eq!(name, other);
            if name == "sensor.clutter_mean" {
                assert_eq!((*x, *y), (0.5, 2.0), "{key:?}");
            } else {
                assert_eq!(x.to_bits(), y.to_bits(), "{key:?} {name}");
            }
        }
    }
}

#[test]
fn sweep_csv_holds_paired_differences_and_threads_do_not_matter() {
    let set = scenarios(&["phantom_ahead"]);
    let (grid, cells) = grid_of(&set, rates(&[0.8], &[0.4, 0.6]));
    let one = run(&set, &grid, &cells, 6, 1, 9);
    let two = run(&set, &grid, &cells, 6, 2, 9);
    let text = csv_text(&one).expect("csv");
    assert_eq!(text, csv_text(&two).expect("csv"));
    let columns = csv_columns(&one);
    assert!(text.lines().all(|l| l.split(',').count() == columns.len()));
    assert_eq!(text.lines().count(), 1 + 2 * 3);
    // C − B of cell 1 against the runs themselves: the paired rate of the per-seed outcomes
    // and the mean of the per-seed differences.
    let rows = one.batches[1].rows.to_vec().expect("rows");
    let by = |plan: Policy| -> BTreeMap<u64, &phantasis_runner::metrics::Metrics> {
        rows.iter()
            .filter(|r| r.plan == plan)
            .filter_map(|r| r.metrics().map(|m| (r.run_index, m)))
            .collect()
    };
    let (b, c) = (by(Policy::B), by(Policy::C));
    let harsh = PairedRate::of(c.iter().map(|(i, m)| (m.harsh_brake, b[i].harsh_brake)));
    let decel: Vec<f64> = c
        .iter()
        .map(|(i, m)| m.max_decel - b[i].max_decel)
        .collect();
    let decel = Mean::of(&decel);
    let row: Vec<&str> = text
        .lines()
        .find(|l| l.starts_with("phantom_ahead,C,0.8,0.6,"))
        .expect("row C of cell 1")
        .split(',')
        .collect();
    let field = |name: &str| row[columns.iter().position(|c| c == name).expect(name)];
    let f = |x: Option<f64>| x.map_or(String::new(), |x| format!("{x:?}"));
    assert_eq!(field("all_pairs_minus_B"), "6");
    assert_eq!(field("all_harsh_brake_minus_B"), f(harsh.diff));
    assert_eq!(
        field("all_harsh_brake_minus_B_lo"),
        f(harsh.ci.map(|i| i.lo))
    );
    assert_eq!(
        field("all_harsh_brake_minus_B_hi"),
        f(harsh.ci.map(|i| i.hi))
    );
    assert_eq!(field("all_max_decel_minus_B"), f(decel.mean));
    assert_eq!(field("all_max_decel_minus_B_lo"), f(decel.ci.map(|i| i.lo)));
    assert!(!field("all_collision_minus_A").is_empty());
    // A's row has no difference.
    let a_row = text
        .lines()
        .find(|l| l.starts_with("phantom_ahead,A,0.8,0.6,"))
        .expect("A");
    let a: Vec<&str> = a_row.split(',').collect();
    let at = columns
        .iter()
        .position(|c| c == "all_pairs_minus_A")
        .expect("column");
    assert_eq!(a[at], "");
}

#[test]
fn a_line_plot_is_drawn_for_a_grid_that_varies_along_one_axis_only() {
    let set = scenarios(&["phantom_ahead"]);
    let has_lines = |tp: &[f64], fp: &[f64]| {
        let (grid, cells) = grid_of(&set, rates(tp, fp));
        let sweep = run(&set, &grid, &cells, 1, 1, 7);
        phantasis_batch::heatmap::line_plot(&sweep).map(|svg| svg.expect("drawn"))
    };
    // One varying axis, whichever it is: a line per plan.
    for svg in [
        has_lines(&[0.9, 0.6], &[0.2]),
        has_lines(&[0.9], &[0.2, 0.6]),
    ] {
        let svg = svg.expect("a line plot");
        assert!(svg.starts_with("<svg"));
    }
    // Two varying axes, or none: heat maps only.
    assert!(has_lines(&[0.9, 0.6], &[0.2, 0.6]).is_none());
    assert!(has_lines(&[0.9], &[0.2]).is_none());
}
