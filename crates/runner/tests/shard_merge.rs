//! Shards and their merge: three `mc` shards merge into files byte-identical to the
//! unsharded batch (records, plots, worst-run logs), two sweep shards into the unsharded
//! sweep's files; shards given twice, of different N, of another configuration or code
//! version, missing or incomplete are refused with a message naming them, and nothing is
//! written.

mod common;

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use common::{assert_same_files, scenario, stand_in};
use phantasis_runner::mc::{self, Control, McSettings, Outcome, RunRow, Selection};
use phantasis_runner::model::Policy;
use phantasis_runner::scenario::Scenario;
use phantasis_runner::shard::{self, Manifest, Merged, RunConfig, Shard};
use phantasis_runner::sweep::{self, Grid, SweepSelection, SweepSettings};

const VERSION: &str = "test 1 (abc)";

fn settings(runs: u64, log_worst: usize) -> McSettings {
    McSettings {
        runs,
        plans: vec![Policy::C, Policy::A, Policy::B],
        threads: 2,
        base_seed: 17,
        log_worst,
    }
}

/// Runs shard `shard` of the batch with the real per-run function (or the stand-in) and
/// writes its directory as `mc --shard` does.
fn write_shard(
    scenarios: &[Scenario],
    settings: &McSettings,
    shard: Shard,
    dir: &Path,
    real: bool,
) {
    let stop = AtomicBool::new(false);
    let control = Control {
        stop: &stop,
        progress: &|| {},
    };
    let selection = Selection {
        shard,
        ..Selection::default()
    };
    let batch = if real {
        mc::run_selected(scenarios, settings, selection, control, mc::simulate)
    } else {
        mc::run_selected(scenarios, settings, selection, control, |job, _| {
            Ok(stand_in(job.plan, job.run_index))
        })
    }
    .expect("batch");
    assert!(!batch.interrupted);
    mc::write_results(&batch, scenarios, dir).expect("written");
    let config = RunConfig::mc(mc::scenario_infos(scenarios).expect("infos"), settings);
    Manifest::new(config, shard, VERSION, true)
        .write(dir)
        .expect("manifest");
}

#[test]
fn three_mc_shards_merge_into_the_unsharded_files() {
    let scenarios = [scenario("cut_in"), scenario("phantom_ahead")];
    // 8 runs: shards of 3, 3 and 2 run indices; one worst log per plan per scenario.
    let s = settings(8, 1);
    let root = tempfile::tempdir().expect("tmp");
    let whole = root.path().join("whole");
    let stop = AtomicBool::new(false);
    let control = Control {
        stop: &stop,
        progress: &|| {},
    };
    let batch = mc::run_batch(&scenarios, &s, control, mc::simulate).expect("batch");
    mc::write_results(&batch, &scenarios, &whole).expect("written");
    let dirs: Vec<PathBuf> = (1..=3).map(|k| root.path().join(format!("s{k}"))).collect();
    // Shards in another order than K: the merge does not depend on it.
    for (k, dir) in [(2, &dirs[1]), (3, &dirs[2]), (1, &dirs[0])] {
        write_shard(&scenarios, &s, Shard { k, n: 3 }, dir, true);
    }
    let merged = root.path().join("merged");
    let given = [dirs[2].clone(), dirs[0].clone(), dirs[1].clone()];
    let (result, _) = shard::merge(&given, &merged, VERSION).expect("merges");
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
                }
                r
            })
            .collect()
    };
    assert_eq!(deterministic(&b.rows), deterministic(&batch.rows));
    // Everything but the wall-clock timing.csv, byte for byte; 6 logs among them.
    assert_same_files(&whole, &merged, &["timing.csv"]);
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
    let scenario = scenario("phantom_ahead");
    let settings = SweepSettings {
        grid: Grid {
            tp: vec![0.9, 0.6],
            fp: vec![0.2],
            prior: None,
            assumed_tp: None,
            assumed_fp: None,
        },
        runs: 5,
        plans: vec![Policy::A, Policy::B, Policy::C],
        threads: 2,
        base_seed: 4,
    };
    let stop = AtomicBool::new(false);
    let control = Control {
        stop: &stop,
        progress: &|| {},
    };
    let root = tempfile::tempdir().expect("tmp");
    let whole = root.path().join("whole");
    let full = sweep::run_sweep(&scenario, &settings, control).expect("sweep");
    sweep::write_sweep(&full, &whole).expect("written");
    let info = mc::scenario_infos(std::slice::from_ref(&scenario))
        .expect("info")
        .remove(0);
    let prior = scenario.nominal().tracker.birth_prior;
    let mut dirs = Vec::new();
    for k in 1..=2 {
        let shard = Shard { k, n: 2 };
        let selection = SweepSelection {
            shard,
            ..SweepSelection::default()
        };
        let (_, batches) =
            sweep::run_sweep_selected(&scenario, &settings, selection, control).expect("shard");
        // Shard 1 of 2 holds runs 0, 2, 4 of each cell: 3 runs × 3 plans × 2 cells.
        let rows: usize = batches.iter().map(|b| b.rows.len()).sum();
        assert_eq!(rows as u64, shard.count(5) * 3 * 2);
        let dir = root.path().join(format!("s{k}"));
        shard::write_sweep_runs(&batches, &dir).expect("runs");
        let config = RunConfig::sweep(info.clone(), prior, &settings);
        Manifest::new(config, shard, VERSION, true)
            .write(&dir)
            .expect("manifest");
        dirs.push(dir);
    }
    let merged = root.path().join("merged");
    shard::merge(&dirs, &merged, VERSION).expect("merges");
    assert_same_files(&whole, &merged, &[]);
    assert_eq!(common::files(&merged).len(), 4);
}

/// Writes three stand-in shards of 1 scenario × 3 plans × 10 runs; returns their dirs.
fn stand_in_shards(root: &Path) -> Vec<PathBuf> {
    let scenarios = [scenario("free_road")];
    (1..=3)
        .map(|k| {
            let dir = root.join(format!("s{k}"));
            write_shard(&scenarios, &settings(10, 0), Shard { k, n: 3 }, &dir, false);
            dir
        })
        .collect()
}

/// Expects the merge of `dirs` to be refused with `message` in its text and nothing written.
fn refused(dirs: &[PathBuf], message: &str) {
    let out = dirs[0].parent().expect("root").join("merged");
    let err = shard::merge(dirs, &out, VERSION)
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
    shard::merge(&dirs, &ok, VERSION).expect("merges");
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
        &[scenario("free_road")],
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
    let seeded = McSettings {
        base_seed: 18,
        ..settings(10, 0)
    };
    write_shard(
        &[scenario("free_road")],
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
    let err = shard::merge(&dirs[2..], &out, VERSION).expect_err("refused");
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
