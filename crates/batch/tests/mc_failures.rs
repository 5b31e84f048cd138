//! A run that panics or errors becomes a failed row and the batch completes; a stop request
//! leaves a marked, partial batch; the worst runs are ranked as documented; the records hold
//! what the rows hold. The per-run function here is a fast stand-in whose metrics are a
//! closed-form function of the seed, so every expectation is computed independently.

mod common;

use std::sync::atomic::AtomicBool;

use common::{scenarios, stand_in, StopAfter, RUNS};

use phantasis_batch::codec::{columns, Layout, Schema};
use phantasis_batch::engine::{run_mc, Job, Selection};
use phantasis_batch::metric::Metric;
use phantasis_batch::output::write_tables;
use phantasis_batch::row::{Outcome, RunRow};
use phantasis_batch::settings::Settings;
use phantasis_batch::summary::summarize;
use phantasis_batch::work::Work;
use phantasis_batch::worst::{log_name, worst_runs};
use phantasis_model::Policy;
use phantasis_planner::{PlanError, Workspace};
use phantasis_runner::metrics::Metrics;
use phantasis_runner::{draw_instance, RunError};

fn settings(threads: usize) -> Settings {
    common::settings(RUNS, &[Policy::A, Policy::B, Policy::C], threads, 3, 2)
}

fn faulty(job: &Job<'_>, _: &mut Workspace) -> Result<Metrics, RunError> {
    match (job.plan, job.run_index) {
        (Policy::B, 2) => panic!("injected fault in run 2"),
        (Policy::C, 7) => Err(RunError::Plan(PlanError::Invalid {
            field: "pinned[0]".to_string(),
            value: "NaN".to_string(),
            reason: "is not finite".to_string(),
        })),
        (plan, i) => Ok(stand_in(plan, i)),
    }
}

#[test]
fn a_failing_run_is_recorded_and_the_rest_completes() {
    let set = scenarios(&["free_road"]);
    let stop = AtomicBool::new(false);
    let tick = StopAfter::new(&stop, usize::MAX);
    let settings = settings(2);
    let work = Work::mc(&set, &settings);
    let batch = run_mc(&work, Selection::default(), &[&tick], &stop, faulty).expect("batch");
    assert!(!batch.interrupted);
    assert_eq!(batch.rows.len() as u64, 3 * RUNS);
    assert_eq!(tick.count() as u64, 3 * RUNS);
    let failed = batch.failed().expect("rows");
    assert_eq!(failed.len(), 2);
    let (panicked, errored) = (&failed[0], &failed[1]);
    assert_eq!((panicked.plan, panicked.run_index), (Policy::B, 2));
    assert_eq!(
        panicked.outcome,
        Outcome::Failed("panicked: injected fault in run 2".to_string())
    );
    assert_eq!(
        panicked.seed,
        phantasis_runner::seeds::run_seed(3, "free_road", 2)
    );
    // A failed row still knows the truth of its seed, from drawing the instance again.
    assert_eq!(
        panicked.suspect_real,
        Some(
            draw_instance(&set.scenarios()[0], panicked.seed)
                .suspect
                .real
        )
    );
    assert_eq!((errored.plan, errored.run_index), (Policy::C, 7));
    assert_eq!(
        errored.outcome,
        Outcome::Failed("planner: pinned[0] = NaN is not finite".to_string())
    );
    for row in batch
        .rows
        .to_vec()
        .expect("rows")
        .iter()
        .filter(|r| matches!(r.outcome, Outcome::Ok(_)))
    {
        assert_eq!(row.metrics(), Some(&stand_in(row.plan, row.run_index)));
    }

    // The records: the failed row with empty metrics and its message; the summary counts it
    // as failed and leaves it out of the estimates.
    let dir = tempfile::tempdir().expect("tmp");
    let summary = summarize(&batch).expect("summary");
    write_tables(&batch, dir.path(), common::VERSION).expect("written");
    let csv = std::fs::read_to_string(dir.path().join("runs.csv")).expect("runs.csv");
    let lines: Vec<&str> = csv.lines().collect();
    let schema = Schema {
        draws: batch.draws.clone(),
        axes: Vec::new(),
    };
    assert_eq!(lines[0], columns(Layout::Runs, &schema).join(","));
    // free_road draws three fields: the failed run has its draws, but no metric and no set.
    assert_eq!(schema.draws.len(), 3);
    let b2 = lines
        .iter()
        .find(|l| l.starts_with("free_road,B,2,"))
        .expect("row B 2");
    let empty = ",".repeat(Metric::ALL.len() + 2);
    assert!(
        b2.ends_with(&format!("{empty}panicked: injected fault in run 2")),
        "{b2}"
    );
    let drawn: Vec<String> = panicked
        .drawn
        .iter()
        .map(|(_, v)| format!("{v:?}"))
        .collect();
    assert!(
        b2.contains(&format!(",failed,{},", drawn.join(","))),
        "{b2}"
    );
    assert_eq!(summary.runs_failed, 2);
    let truth = panicked.suspect_real.expect("known");
    let group = summary.scenarios[0]
        .groups
        .iter()
        .find(|g| g.plan == Policy::B && g.suspect_real == truth)
        .expect("group");
    assert_eq!(group.failed, 1);
    // Stand-in truth: runs 0..4 phantom, 5..9 real; the failed run 2 is not among B's runs.
    assert_eq!(group.runs, if truth { 5 } else { 4 });
    let md = std::fs::read_to_string(dir.path().join("summary.md")).expect("summary.md");
    assert!(md.contains("## Failed runs"));
    assert!(md.contains(&format!("| free_road | B | 2 | {} |", panicked.seed)));
}

#[test]
fn paired_summaries_use_the_same_seeds() {
    let batch = common::mc(&scenarios(&["free_road"]), &settings(1), faulty);
    let summary = summarize(&batch).expect("summary");
    let s = &summary.scenarios[0];
    let phantom_c_minus_a = s
        .paired
        .iter()
        .find(|p| p.plan == Policy::C && p.baseline == Policy::A && !p.suspect_real)
        .expect("C - A");
    // Phantom runs are 0..4 (stand-in truth); both plans finished all five. Per seed,
    // max_decel of C - A = (2 + i/4) - (0 + i/4) = 2 exactly: mean 2, zero-width interval.
    assert_eq!(phantom_c_minus_a.pairs, 5);
    let d = *phantom_c_minus_a
        .means
        .get(Metric::MaxDecel)
        .expect("estimated");
    assert_eq!(d.mean, Some(2.0));
    let ci = d.ci.expect("n >= 2");
    assert!((ci.lo - 2.0).abs() < 1e-12 && (ci.hi - 2.0).abs() < 1e-12);
    // Collisions: A collides at runs 1 (phantom) and 5, 9 (real), C never. Phantom table:
    // one pair with only A (the baseline): diff = -1/5, McNemar p = 2·(1/2) = 1.
    let col = *phantom_c_minus_a
        .rates
        .get(Metric::Collision)
        .expect("estimated");
    assert_eq!((col.table.first_only, col.table.second_only), (0, 1));
    assert_eq!(col.diff, Some(-0.2));
    assert_eq!(col.mcnemar_p, 1.0);
    // Real runs 5..9; C's run 7 failed, so C - A pairs 5, 6, 8, 9: A collides at 5 and 9.
    let real = s
        .paired
        .iter()
        .find(|p| p.plan == Policy::C && p.baseline == Policy::A && p.suspect_real)
        .expect("C - A real");
    assert_eq!(real.pairs, 4);
    let collision = real.rates.get(Metric::Collision).expect("estimated");
    assert_eq!(collision.table.second_only, 2);
    assert_eq!(collision.diff, Some(-0.5));
    // McNemar on 0 vs 2 discordant pairs: 2·(1/4) = 0.5.
    assert_eq!(collision.mcnemar_p, 0.5);
    // min_gap is finite at odd runs only: the real pairs 5, 9 (and not the failed 7).
    let gap = real.means.get(Metric::MinGap).expect("estimated");
    assert_eq!(gap.n, 2);
    assert_eq!(gap.mean, Some(0.0));
    // Group means over finite values: plan A phantom min_gap at runs 1, 3: mean 2, n 2.
    let a_phantom = s
        .groups
        .iter()
        .find(|g| g.plan == Policy::A && !g.suspect_real)
        .expect("A phantom");
    let gap = a_phantom.means.get(Metric::MinGap).expect("estimated");
    assert_eq!(gap.n, 2);
    assert_eq!(gap.mean, Some(2.0));
}

#[test]
fn stopping_keeps_what_finished_and_marks_the_batch() {
    let set = scenarios(&["free_road"]);
    let stop = AtomicBool::new(false);
    let tick = StopAfter::new(&stop, 5);
    let settings = settings(1);
    let work = Work::mc(&set, &settings);
    let batch = run_mc(
        &work,
        Selection::default(),
        &[&tick],
        &stop,
        common::stand_in_run,
    )
    .expect("batch");
    assert!(batch.interrupted);
    // One worker: it finishes the run that set the flag and takes no other.
    assert_eq!(batch.rows.len(), 5);
    assert_eq!(batch.planned, 3 * RUNS);
    let dir = tempfile::tempdir().expect("tmp");
    let summary = summarize(&batch).expect("summary");
    assert!(summary.interrupted);
    assert_eq!(summary.runs_finished, 5);
    write_tables(&batch, dir.path(), common::VERSION).expect("written");
    let md = std::fs::read_to_string(dir.path().join("summary.md")).expect("summary.md");
    assert!(md.contains("**Interrupted:**"));
    let csv = std::fs::read_to_string(dir.path().join("runs.csv")).expect("runs.csv");
    assert_eq!(csv.lines().count(), 1 + 5);
}

#[test]
fn worst_runs_rank_collisions_then_deceleration_then_index() {
    let batch = common::mc(&scenarios(&["free_road"]), &settings(2), |job, _| {
        let mut m = stand_in(job.plan, job.run_index);
        // Runs 3 and 6 collide; runs 8 and 9 brake equally hard, the hardest.
        m.collision = matches!(job.run_index, 3 | 6);
        m.max_decel = match job.run_index {
            8 | 9 => 9.0,
            i => i as f64 / 10.0,
        };
        Ok(m)
    });
    let ranked: Vec<u64> = worst_runs(&batch, "free_road", Policy::B, 5)
        .expect("rows")
        .iter()
        .map(|r| r.run_index)
        .collect();
    // Collisions by deceleration (6: 0.6 before 3: 0.3), then 8 and 9 tied at 9.0 by
    // index, then the hardest remaining brake, run 7 (0.7).
    assert_eq!(ranked, vec![6, 3, 8, 9, 7]);
    let row = RunRow {
        seed: 42,
        ..batch.rows.to_vec().expect("rows")[0].clone()
    };
    assert_eq!((row.scenario.as_str(), row.plan), ("free_road", Policy::A));
    assert_eq!(log_name(&row), "free_road_A_seed42.mcap");
}

#[test]
fn the_collision_rate_is_split_by_avoidable() {
    // The stand-in: real runs 5..9, avoidable where i % 3 == 0 (6, 9), A collides where
    // i % 4 == 1 (5, 9): among the avoidable 1 of 2, among the others (5, 7, 8) 1 of 3.
    let batch = common::mc(
        &scenarios(&["free_road"]),
        &settings(1),
        common::stand_in_run,
    );
    let summary = summarize(&batch).expect("summary");
    let group = |plan, real| {
        summary.scenarios[0]
            .groups
            .iter()
            .find(|g| g.plan == plan && g.suspect_real == real)
            .expect("group")
    };
    let split = group(Policy::A, true)
        .splits
        .get(Metric::Collision)
        .expect("split");
    assert_eq!(split.by, "avoidable");
    assert_eq!((split.yes.count, split.yes.n), (1, 2));
    assert_eq!((split.no.count, split.no.n), (1, 3));
    // Phantom runs have no avoidable: neither side counts them.
    let phantom = group(Policy::A, false)
        .splits
        .get(Metric::Collision)
        .expect("split");
    assert_eq!((phantom.yes.n, phantom.no.n), (0, 0));
    let dir = tempfile::tempdir().expect("tmp");
    write_tables(&batch, dir.path(), common::VERSION).expect("written");
    let md = std::fs::read_to_string(dir.path().join("summary.md")).expect("summary.md");
    // The split is a table of the real-suspect runs only, a column per plan (A first).
    let (phantom_part, real_part) = md
        .split_once("### Runs: real suspect")
        .expect("a section of real-suspect runs");
    assert!(!phantom_part.contains("by avoidable"), "{md}");
    assert!(real_part.contains("Collision by avoidable:\n"), "{md}");
    assert!(
        real_part.contains("\n| collision when avoidable | 50.00 % [9.45, 90.55] (1/2) |"),
        "{md}"
    );
    assert!(
        real_part.contains("\n| collision when not avoidable | 33.33 % [6.15, 79.23] (1/3) |"),
        "{md}"
    );
}

/// A sink that breaks after `limit` rows, as a journal on a disk that filled up.
struct BreaksAfter {
    limit: usize,
    done: std::sync::atomic::AtomicUsize,
}

impl phantasis_batch::sink::Sink for BreaksAfter {
    fn finished(&self, _cell: usize, _row: &RunRow) {
        self.done.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    }

    fn finish(&self) -> Result<(), phantasis_batch::BatchError> {
        Err(phantasis_batch::BatchError::io(
            std::path::Path::new("runs.partial.csv"),
            std::io::Error::from_raw_os_error(28),
        ))
    }

    fn broken(&self) -> bool {
        self.done.load(std::sync::atomic::Ordering::SeqCst) >= self.limit
    }
}

#[test]
fn a_broken_sink_stops_the_batch_taking_runs_and_fails_it() {
    let set = scenarios(&["free_road"]);
    let stop = AtomicBool::new(false);
    let broken = BreaksAfter {
        limit: 4,
        done: Default::default(),
    };
    let settings = settings(1);
    let work = Work::mc(&set, &settings);
    let err = run_mc(
        &work,
        Selection::default(),
        &[&broken],
        &stop,
        common::stand_in_run,
    )
    .expect_err("the write failure ends the batch");
    assert!(err.to_string().contains("runs.partial.csv"), "{err}");
    // One worker: after the fourth row the sink is broken and no other run starts (of the
    // 3 × RUNS of the batch).
    assert_eq!(broken.done.load(std::sync::atomic::Ordering::SeqCst), 4);
}
