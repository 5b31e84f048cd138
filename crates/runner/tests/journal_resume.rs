//! A batch stopped midway with its rows journaled, then resumed from the journal, runs only
//! the runs the journal lacks and writes the files of an uninterrupted batch, byte for byte:
//! for `mc` (with the closed-form stand-in) and for a sweep (real runs, rows keyed by cell).

mod common;

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use common::{assert_same_files, scenario, stand_in};
use phantasis_runner::journal::{self, Header, Journal, Scope};
use phantasis_runner::mc::{self, Control, McSettings, RunRow, Selection};
use phantasis_runner::model::Policy;
use phantasis_runner::shard::Shard;
use phantasis_runner::sweep::{self, Grid, SweepSelection, SweepSettings};

fn header() -> Header {
    Header {
        config: "0123456789abcdef".to_string(),
        shard: Shard::WHOLE,
        version: "test".to_string(),
    }
}

#[test]
fn a_stopped_mc_resumes_from_its_journal_to_the_same_files() {
    let scenarios = [scenario("free_road"), scenario("cut_in")];
    let settings = McSettings {
        runs: 10,
        plans: vec![Policy::A, Policy::B, Policy::C],
        threads: 2,
        base_seed: 21,
        log_worst: 0,
    };
    let run = |job: &mc::RunJob<'_>, _: &mut _| Ok(stand_in(job.plan, job.run_index));
    let root = tempfile::tempdir().expect("tmp");
    let (whole, resumed) = (root.path().join("whole"), root.path().join("resumed"));
    let never = AtomicBool::new(false);
    let quiet = Control {
        stop: &never,
        progress: &|| {},
    };
    let full = mc::run_batch(&scenarios, &settings, quiet, run).expect("batch");
    mc::write_results(&full, &scenarios, &whole).expect("written");

    // Stopped after 17 of 60 runs, every finished row journaled.
    std::fs::create_dir_all(&resumed).expect("dir");
    let journal = Journal::create(&resumed, &header()).expect("journal");
    let stop = AtomicBool::new(false);
    let done = AtomicUsize::new(0);
    let tick = || {
        if done.fetch_add(1, Ordering::SeqCst) + 1 == 17 {
            stop.store(true, Ordering::SeqCst);
        }
    };
    let sink = |row: &RunRow| journal.record(0, row);
    let selection = Selection {
        sink: Some(&sink),
        ..Selection::default()
    };
    let control = Control {
        stop: &stop,
        progress: &tick,
    };
    let part = mc::run_selected(&scenarios, &settings, selection, control, run).expect("part");
    journal.finish().expect("flushed");
    assert!(part.interrupted);
    let first = part.rows.len();
    assert!((17..=18).contains(&first), "{first} rows");

    let names = vec!["cut_in".to_string(), "free_road".to_string()];
    let scope = Scope {
        scenarios: &names,
        plans: &settings.plans,
        runs: 10,
        base_seed: 21,
        cells: 1,
    };
    let (journal, rows) = Journal::resume(&resumed, &header(), &scope)
        .expect("resumes")
        .expect("a journal");
    assert_eq!(rows.len(), first);
    let ran = AtomicUsize::new(0);
    let count = || {
        ran.fetch_add(1, Ordering::SeqCst);
    };
    let sink = |row: &RunRow| journal.record(0, row);
    let selection = Selection {
        shard: Shard::WHOLE,
        recorded: rows.into_iter().map(|(_, r)| r).collect(),
        sink: Some(&sink),
    };
    let control = Control {
        stop: &never,
        progress: &count,
    };
    let rest = mc::run_selected(&scenarios, &settings, selection, control, run).expect("rest");
    journal.finish().expect("flushed");
    // Only the runs the journal lacked ran; the batch is whole.
    assert_eq!(ran.load(Ordering::SeqCst), 60 - first);
    assert!(!rest.interrupted);
    assert_eq!(rest.rows, full.rows);
    mc::write_results(&rest, &scenarios, &resumed).expect("written");
    journal::remove(&resumed).expect("removed");
    assert_same_files(&whole, &resumed, &[]);
}

#[test]
fn a_stopped_sweep_resumes_from_its_journal_to_the_same_files() {
    let scenario = scenario("cut_in");
    let settings = SweepSettings {
        grid: Grid {
            tp: vec![0.9],
            fp: vec![0.1, 0.4],
            prior: None,
            assumed_tp: None,
            assumed_fp: None,
        },
        runs: 3,
        plans: vec![Policy::A, Policy::B, Policy::C],
        threads: 1,
        base_seed: 2,
    };
    let root = tempfile::tempdir().expect("tmp");
    let (whole, resumed) = (root.path().join("whole"), root.path().join("resumed"));
    let never = AtomicBool::new(false);
    let quiet = Control {
        stop: &never,
        progress: &|| {},
    };
    let full = sweep::run_sweep(&scenario, &settings, quiet).expect("sweep");
    sweep::write_sweep(&full, &whole).expect("written");

    // One worker, stopped after 11 of 18 runs: all of cell 0 and 2 runs of cell 1.
    std::fs::create_dir_all(&resumed).expect("dir");
    let journal = Journal::create(&resumed, &header()).expect("journal");
    let stop = AtomicBool::new(false);
    let done = AtomicUsize::new(0);
    let tick = || {
        if done.fetch_add(1, Ordering::SeqCst) + 1 == 11 {
            stop.store(true, Ordering::SeqCst);
        }
    };
    let sink = |cell: usize, row: &RunRow| journal.record(cell, row);
    let selection = SweepSelection {
        sink: Some(&sink),
        ..SweepSelection::default()
    };
    let control = Control {
        stop: &stop,
        progress: &tick,
    };
    let (part, _) =
        sweep::run_sweep_selected(&scenario, &settings, selection, control).expect("part");
    journal.finish().expect("flushed");
    assert!(part.interrupted);

    let names = vec!["cut_in".to_string()];
    let scope = Scope {
        scenarios: &names,
        plans: &settings.plans,
        runs: 3,
        base_seed: 2,
        cells: 2,
    };
    let (journal, rows) = Journal::resume(&resumed, &header(), &scope)
        .expect("resumes")
        .expect("a journal");
    let cells: Vec<usize> = rows.iter().map(|(c, _)| *c).collect();
    assert_eq!(cells, [vec![0; 9], vec![1; 2]].concat());
    let ran = AtomicUsize::new(0);
    let count = || {
        ran.fetch_add(1, Ordering::SeqCst);
    };
    let selection = SweepSelection {
        shard: Shard::WHOLE,
        recorded: rows,
        sink: None,
    };
    let control = Control {
        stop: &never,
        progress: &count,
    };
    let (rest, _) =
        sweep::run_sweep_selected(&scenario, &settings, selection, control).expect("rest");
    journal.finish().expect("flushed");
    assert_eq!(ran.load(Ordering::SeqCst), 18 - 11);
    sweep::write_sweep(&rest, &resumed).expect("written");
    journal::remove(&resumed).expect("removed");
    assert_same_files(&whole, &resumed, &[]);
}
