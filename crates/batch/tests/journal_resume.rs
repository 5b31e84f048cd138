//! A batch stopped midway with its rows journaled, then resumed from the journal, runs only
//! the runs the journal lacks and writes the files of an uninterrupted batch, byte for byte:
//! for `mc` (with the closed-form stand-in) and for a sweep (real runs, rows keyed by cell).

mod common;

use std::sync::atomic::AtomicBool;

use common::{assert_same_files, grid_of, scenarios, schema, settings, stand_in_run, StopAfter};
use phantasis_batch::config::Scope;
use phantasis_batch::engine::{run_batch, run_mc, simulate, Selection};
use phantasis_batch::grid::AxisSpec;
use phantasis_batch::journal::{self, Header, Journal};
use phantasis_batch::output::{write_results, write_sweep};
use phantasis_batch::partition::Shard;
use phantasis_batch::sweep::{assemble, Swept};
use phantasis_batch::work::Work;
use phantasis_model::Policy;

fn header() -> Header {
    Header {
        config: "0123456789abcdef".to_string(),
        shard: Shard::WHOLE,
        version: "test".to_string(),
    }
}

const ABC: [Policy; 3] = [Policy::A, Policy::B, Policy::C];

#[test]
fn a_stopped_mc_resumes_from_its_journal_to_the_same_files() {
    let set = scenarios(&["free_road", "cut_in"]);
    let settings = settings(10, &ABC, 2, 21, 0);
    let work = Work::mc(&set, &settings);
    let root = tempfile::tempdir().expect("tmp");
    let (whole, resumed) = (root.path().join("whole"), root.path().join("resumed"));
    let never = AtomicBool::new(false);
    let full = common::mc(&set, &settings, stand_in_run);
    write_results(&full, &set, &whole, common::VERSION).expect("written");

    // Stopped after 17 of 60 runs, every finished row journaled.
    std::fs::create_dir_all(&resumed).expect("dir");
    let journal = Journal::create(&resumed, &header(), &schema(&work)).expect("journal");
    let stop = AtomicBool::new(false);
    let tick = StopAfter::new(&stop, 17);
    let selection = Selection::default();
    let part = run_mc(&work, selection, &[&journal, &tick], &stop, stand_in_run).expect("part");
    assert!(part.interrupted);
    let first = part.rows.len();
    assert!((17..=18).contains(&first), "{first} rows");

    let scope = Scope {
        scenarios: vec!["cut_in".to_string(), "free_road".to_string()],
        plans: ABC.to_vec(),
        runs: 10,
        base_seed: 21,
        cells: 1,
    };
    let (journal, rows) = Journal::resume(&resumed, &header(), &schema(&work), &scope)
        .expect("resumes")
        .expect("a journal");
    assert_eq!(rows.len(), first);
    let count = StopAfter::new(&never, usize::MAX);
    let selection = Selection {
        shard: Shard::WHOLE,
        recorded: rows,
    };
    let rest = run_mc(&work, selection, &[&journal, &count], &never, stand_in_run).expect("rest");
    // Only the runs the journal lacked ran; the batch is whole.
    assert_eq!(count.count(), 60 - first);
    assert!(!rest.interrupted);
    assert_eq!(
        rest.rows.to_vec().expect("rows"),
        full.rows.to_vec().expect("rows")
    );
    write_results(&rest, &set, &resumed, common::VERSION).expect("written");
    journal::remove(&resumed).expect("removed");
    assert_same_files(&whole, &resumed, &[]);
}

#[test]
fn a_stopped_sweep_resumes_from_its_journal_to_the_same_files() {
    let set = scenarios(&["cut_in"]);
    let (grid, cell_scenarios) = grid_of(
        &set,
        vec![
            AxisSpec::numbers("--tp", "sensor.tp", &[0.9]),
            AxisSpec::numbers("--fp", "sensor.fp", &[0.1, 0.4]),
        ],
    );
    let settings = settings(3, &ABC, 1, 2, 0);
    let work = Work::sweep(&set, &settings, &grid, &cell_scenarios);
    let swept = Swept {
        scenario: &set.infos()[0],
        settings: &settings,
        grid: &grid,
    };
    let root = tempfile::tempdir().expect("tmp");
    let (whole, resumed) = (root.path().join("whole"), root.path().join("resumed"));
    let never = AtomicBool::new(false);
    let cells = run_batch(&work, Selection::default(), &[], &never, simulate).expect("sweep");
    write_sweep(&assemble(swept, cells, false).expect("rows"), &whole).expect("written");

    // One worker, stopped after 11 of 18 runs: all of cell 0 and 2 runs of cell 1.
    std::fs::create_dir_all(&resumed).expect("dir");
    let journal = Journal::create(&resumed, &header(), &schema(&work)).expect("journal");
    let stop = AtomicBool::new(false);
    let tick = StopAfter::new(&stop, 11);
    let part = run_batch(
        &work,
        Selection::default(),
        &[&journal, &tick],
        &stop,
        simulate,
    )
    .expect("part");
    assert!(part.iter().any(|cell| cell.interrupted));

    let scope = Scope {
        scenarios: vec!["cut_in".to_string()],
        plans: ABC.to_vec(),
        runs: 3,
        base_seed: 2,
        cells: 2,
    };
    let (journal, rows) = Journal::resume(&resumed, &header(), &schema(&work), &scope)
        .expect("resumes")
        .expect("a journal");
    let cells: Vec<usize> = rows.iter().map(|(c, _)| *c).collect();
    assert_eq!(cells, [vec![0; 9], vec![1; 2]].concat());
    let count = StopAfter::new(&never, usize::MAX);
    let selection = Selection {
        shard: Shard::WHOLE,
        recorded: rows,
    };
    let rest = run_batch(&work, selection, &[&journal, &count], &never, simulate).expect("rest");
    assert_eq!(count.count(), 18 - 11);
    assert!(rest.iter().all(|cell| !cell.interrupted));
    write_sweep(&assemble(swept, rest, false).expect("rows"), &resumed).expect("written");
    journal::remove(&resumed).expect("removed");
    assert_same_files(&whole, &resumed, &[]);
}
