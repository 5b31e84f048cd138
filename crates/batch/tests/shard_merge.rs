//! Shards and their merge: three `mc` shards merge into files byte-identical to the
//! unsharded batch (records, plots, worst-run logs), two sweep shards into the unsharded
//! sweep's files; shards given twice, of different N, of another configuration or code
//! version, missing or incomplete are refused with a message naming them, and nothing is
//! written.

mod common;

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use common::{assert_same_files, scenarios, stand_in_run};
use phantasis_batch::config::RunConfig;
use phantasis_batch::engine::{run_batch, run_mc, simulate, Selection};
use phantasis_batch::grid::AxisSpec;
use phantasis_batch::manifest::Manifest;
use phantasis_batch::merge::{merge, Merged};
use phantasis_batch::output::{write_results, write_sweep, write_sweep_runs};
use phantasis_batch::partition::Shard;
use phantasis_batch::records::WALL_CLOCK_FILES;
use phantasis_batch::row::{Outcome, RunRow, ScenarioSet};
use phantasis_batch::settings::Settings;
use phantasis_batch::sweep::{assemble, Swept};
use phantasis_batch::work::Work;
use phantasis_model::Policy;
use phantasis_runner::replan_times::ReplanTimes;

const VERSION: &str = "test 1 (abc)";

fn settings(runs: u64, log_worst: usize) -> Settings {
    common::settings(runs, &[Policy::C, Policy::A, Policy::B], 2, 17, log_worst)
}

/// Runs shard `shard` of the batch with the real per-run function (or the stand-in) and
/// writes its directory as `mc --shard` does.
fn write_shard(set: &ScenarioSet, settings: &Settings, shard: Shard, dir: &Path, real: bool) {
    let never = AtomicBool::new(false);
    let work = Work::mc(set, settings);
    let selection = Selection {
        shard,
        ..Selection::default()
    };
    let batch = if real {
        run_mc(&work, selection, &[], &never, simulate)
    } else {
        run_mc(&work, selection, &[], &never, stand_in_run)
    }
    .expect("batch");
    assert!(!batch.interrupted);
    write_results(&batch, set, dir, VERSION).expect("written");
    Manifest::new(RunConfig::of(&work), shard, VERSION, true)
        .write(dir)
        .expect("manifest");
}

#[test]
fn three_mc_shards_merge_into_the_unsharded_files() {
    let set = scenarios(&["cut_in", "phantom_ahead"]);
    // 8 runs: shards of 3, 3 and 2 run indices; one worst log per plan per scenario.
    let s = settings(8, 1);
    let root = tempfile::tempdir().expect("tmp");
    let whole = root.path().join("whole");
    let batch = common::mc(&set, &s, simulate);
    write_results(&batch, &set, &whole, VERSION).expect("written");
    let dirs: Vec<PathBuf> = (1..=3).map(|k| root.path().join(format!("s{k}"))).collect();
    // Shards in another order than K: the merge does not depend on it.
    for (k, dir) in [(2, &dirs[1]), (3, &dirs[2]), (1, &dirs[0])] {
        write_shard(&set, &s, Shard { k, n: 3 }, dir, true);
    }
    let merged = root.path().join("merged");
    let given = [dirs[2].clone(), dirs[0].clone(), dirs[1].clone()];
    let (result, _) = merge(&given, &merged, VERSION).expect("merges");
    let Merged::Mc(b) = result else {
        panic!("an mc merge")
    };
    // The rows, but for the wall-clock solve times read from the shards.
    let deterministic = |rows: &[RunRow]| -> Vec<RunRow> {
        rows.iter()
            .map(|r| {
                let mut r = r.clone();
                if let Outcome::Ok(m) = &mut r.outcome {
                    m.solve_us_p50 = 0;
                    m.solve_us_max = 0;
                    m.replans = ReplanTimes::default();
                }
                r
            })
            .collect()
    };
    let rows = |b: &phantasis_batch::batch::Batch| b.rows.to_vec().expect("rows");
    assert_eq!(deterministic(&rows(&b)), deterministic(&rows(&batch)));
    // Everything but the wall-clock timing.csv, byte for byte; 6 logs among them.
    assert_same_files(&whole, &merged, &WALL_CLOCK_FILES);
    let logs = std::fs::read_dir(merged.join("logs"))
        .expect("logs")
        .count();
    assert_eq!(logs, 2 * 3);
    // timing.csv lists the same runs in the same order.
    let keys = |dir: &Path| -> Vec<String> {
        std::fs::read_to_string(dir.join("timing.csv"))
            .expect("timing")
            .lines()
            .map(|l| l.splitn(5, ',').take(4).collect::<Vec<_>>().join(","))
            .collect()
    };
    assert_eq!(keys(&whole), keys(&merged));
}

#[test]
fn sweep_shards_merge_into_the_unsharded_sweep() {
    let set = scenarios(&["phantom_ahead"]);
    let (grid, cell_scenarios) = common::grid_of(
        &set,
        vec![
            AxisSpec::numbers("--tp", "sensor.tp", &[0.9, 0.6]),
            AxisSpec::numbers("--fp", "sensor.fp", &[0.2]),
        ],
    );
    let settings = common::settings(5, &[Policy::A, Policy::B, Policy::C], 2, 4, 0);
    let work = Work::sweep(&set, &settings, &grid, &cell_scenarios);
    let swept = Swept {
        scenario: &set.infos()[0],
        settings: &settings,
        grid: &grid,
    };
    let never = AtomicBool::new(false);
    let root = tempfile::tempdir().expect("tmp");
    let whole = root.path().join("whole");
    let cells = run_batch(&work, Selection::default(), &[], &never, simulate).expect("sweep");
    write_sweep(&assemble(swept, cells, false).expect("rows"), &whole).expect("written");
    let mut dirs = Vec::new();
    for k in 1..=2 {
        let shard = Shard { k, n: 2 };
        let selection = Selection {
            shard,
            ..Selection::default()
        };
        let batches = run_batch(&work, selection, &[], &never, simulate).expect("shard");
        // Shard 1 of 2 holds runs 0, 2, 4 of each cell: 3 runs × 3 plans × 2 cells.
        let rows: usize = batches.iter().map(|b| b.rows.len()).sum();
        assert_eq!(rows as u64, shard.count(5) * 3 * 2);
        let dir = root.path().join(format!("s{k}"));
        write_sweep_runs(&batches, &dir).expect("runs");
        Manifest::new(RunConfig::of(&work), shard, VERSION, true)
            .write(&dir)
            .expect("manifest");
        dirs.push(dir);
    }
    let merged = root.path().join("merged");
    merge(&dirs, &merged, VERSION).expect("merges");
    assert_same_files(&whole, &merged, &[]);
    assert_eq!(
        common::files(&merged).len(),
        7,
        "sweep.csv, four figures (tp varies alone: a line plot), runs.csv, index.html"
    );
}

#[test]
fn merged_shards_keep_every_run_s_replan_times() {
    // The stand-in's replan times are a closed form of the run, so the merge must give the
    // unsharded batch's timing.csv and replans.csv byte for byte, histograms included.
    let root = tempfile::tempdir().expect("tmp");
    let dirs = stand_in_shards(root.path());
    let set = scenarios(&["free_road"]);
    let whole = root.path().join("whole");
    let batch = common::mc(&set, &settings(10, 0), stand_in_run);
    write_results(&batch, &set, &whole, VERSION).expect("written");
    let merged = root.path().join("merged");
    merge(&dirs, &merged, VERSION).expect("merges");
    assert_same_files(&whole, &merged, &[]);
    let timing = std::fs::read_to_string(merged.join("timing.csv")).expect("timing");
    assert_eq!(timing.lines().count(), 1 + 3 * 10);
    // Each row's histogram holds the run's replans (3 to 7).
    let replans = std::fs::read_to_string(merged.join("replans.csv")).expect("replans");
    let total: u64 = (0..10).map(|run| 3 + run % 5).sum();
    for plan in ["A", "B", "C"] {
        let row = format!("*,{plan},{total},");
        assert!(
            replans.lines().any(|l| l.starts_with(&row)),
            "{row} in {replans}"
        );
    }
}

/// Writes three stand-in shards of 1 scenario × 3 plans × 10 runs; returns their dirs.
fn stand_in_shards(root: &Path) -> Vec<PathBuf> {
    let set = scenarios(&["free_road"]);
    (1..=3)
        .map(|k| {
            let dir = root.join(format!("s{k}"));
            write_shard(&set, &settings(10, 0), Shard { k, n: 3 }, &dir, false);
            dir
        })
        .collect()
}

/// Expects the merge of `dirs` to be refused with `message` in its text and nothing written.
fn refused(dirs: &[PathBuf], message: &str) {
    let out = dirs[0].parent().expect("root").join("merged");
    let err = merge(dirs, &out, VERSION)
        .err()
        .unwrap_or_else(|| panic!("not refused: {message}"));
    let text = err.to_string();
    assert!(text.contains(message), "`{message}` not in: {text}");
    assert!(!out.exists(), "{text}: something was written");
}

#[test]
fn overlapping_shards_are_refused() {
    let root = tempfile::tempdir().expect("tmp");
    let dirs = stand_in_shards(root.path());
    // Sanity: the three merge.
    let ok = root.path().join("ok");
    merge(&dirs, &ok, VERSION).expect("merges");
    std::fs::remove_dir_all(&ok).expect("removed");
    let twice = vec![
        dirs[0].clone(),
        dirs[1].clone(),
        dirs[1].clone(),
        dirs[2].clone(),
    ];
    refused(&twice, "shard 2/3 is given twice");
    // A shard of another split: runs 0, 2, 4, ... overlap shard 1/3's 0, 3, 6, ...
    let half = root.path().join("half");
    write_shard(
        &scenarios(&["free_road"]),
        &settings(10, 0),
        Shard { k: 1, n: 2 },
        &half,
        false,
    );
    let mixed = vec![dirs[0].clone(), half, dirs[2].clone()];
    refused(
        &mixed,
        "split into different numbers of shards, so their run indices overlap",
    );
}

#[test]
fn mismatched_missing_and_incomplete_shards_are_refused() {
    let root = tempfile::tempdir().expect("tmp");
    let dirs = stand_in_shards(root.path());
    refused(&dirs[..2], "1 of 3 shards missing: 3/3");
    refused(&dirs[1..2], "2 of 3 shards missing: 1/3, 3/3");

    // Another base seed: another configuration.
    let other = root.path().join("other");
    let seeded = common::settings(10, &[Policy::C, Policy::A, Policy::B], 2, 18, 0);
    write_shard(
        &scenarios(&["free_road"]),
        &seeded,
        Shard { k: 3, n: 3 },
        &other,
        false,
    );
    refused(
        &[dirs[0].clone(), dirs[1].clone(), other],
        "different configurations: seed (17; 18)",
    );

    // Another code version in one manifest.
    let read = |dir: &Path| Manifest::read(dir).expect("manifest");
    let mut m = read(&dirs[2]);
    m.version = "test 2 (def)".to_string();
    m.write(&dirs[2]).expect("written");
    refused(&dirs, "written by different code versions");
    // ... and shards of another version than the merging program.
    let out = root.path().join("merged");
    let err = merge(&dirs[2..], &out, VERSION).expect_err("refused");
    assert!(
        err.to_string().contains("this program is `test 1 (abc)`"),
        "{err}"
    );
    m.version = VERSION.to_string();
    m.write(&dirs[2]).expect("written");

    // A shard stopped before the end.
    let mut stopped = read(&dirs[1]);
    stopped.complete = false;
    stopped.write(&dirs[1]).expect("written");
    refused(&dirs, "shard 2/3 is incomplete (stopped");
    stopped.complete = true;
    stopped.write(&dirs[1]).expect("written");

    // A row lost from runs.csv (and timing.csv): 3 plans × 3 run indices = 9, 8 left.
    for file in ["runs.csv", "timing.csv"] {
        let path = dirs[1].join(file);
        let text = std::fs::read_to_string(&path).expect("read");
        let kept: Vec<&str> = text.lines().filter(|l| !l.contains(",B,4,")).collect();
        std::fs::write(&path, kept.join("\n") + "\n").expect("written");
    }
    refused(&dirs, "shard 2/3 is incomplete: 8 of its 9 runs recorded");
    // No manifest at all.
    std::fs::remove_file(dirs[1].join("shard.json")).expect("removed");
    refused(&dirs, "no readable shard.json");
}
