//! `--set PATH=VALUE` on the real binary: a bad override exits 2 naming the flag and writes
//! nothing, on every command that takes it; `sweep --grid` over a planner field equals `mc
//! --set` of each value, byte for byte per cell; `phantasis run --seed --set` with the
//! `seed` and `set` columns of a row reproduces it; a `--set` batch killed and resumed,
//! sharded and merged, writes the files of the whole run, and a journal or a shard of other
//! overrides is refused.

mod common;

use std::path::Path;

use common::{assert_same, ok, path, phantasis, scenario, spawn_until_journaled};

#[test]
fn a_bad_override_exits_2_naming_the_flag_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("out");
    let log = dir.path().join("run.mcap");
    let file = scenario("phantom_ahead");
    let cases: [(&str, &str); 5] = [
        (
            "sensor.tp=1.3",
            "--set sensor.tp=1.3: sensor.tp = 1.3 is outside [0, 1]",
        ),
        (
            "sensor.tp",
            "--set sensor.tp: `sensor.tp` is not PATH=VALUE",
        ),
        (
            "objects[4].s_m=1",
            "--set objects[4].s_m=1: objects has no element [4]",
        ),
        (
            "planner.b_safe=9.5",
            "--set planner.b_safe=9.5: planner.b_safe = 9.5 is above",
        ),
        ("name=other", "--set name=other: `name` seeds the runs"),
    ];
    for (set, message) in cases {
        let commands: [Vec<&str>; 5] = [
            vec!["run", &file, "--plan", "C", "--mcap", path(&log)],
            vec!["mc", &file, "--runs", "1", "--out", path(&out)],
            vec![
                "sweep",
                &file,
                "--tp",
                "0.8",
                "--runs",
                "1",
                "--out",
                path(&out),
            ],
            vec!["sim", &file],
            vec!["sense", &file],
        ];
        for mut args in commands {
            args.extend(["--set", set]);
            let o = phantasis(&args);
            let stderr = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
            assert!(
                stderr.contains(message),
                "{args:?}: `{message}` not in {stderr}"
            );
            assert!(o.stdout.is_empty(), "{args:?}");
            assert!(!out.exists() && !log.exists(), "{args:?} wrote a file");
        }
    }
}

#[test]
fn a_sweep_over_a_planner_field_is_mc_with_set_byte_for_byte_per_cell() {
    let root = tempfile::tempdir().expect("tmp");
    let file = scenario("lead_vehicle_clutter");
    let common = ["--runs", "3", "--seed", "4", "--threads", "2"];
    let sweep = root.path().join("sweep");
    let mut args = vec!["sweep", &file, "--grid", "planner.p_confirm=0.8,0.6"];
    args.extend(common);
    args.extend(["--set", "planner.b_safe=5", "--out", path(&sweep)]);
    ok(&args);
    let sweep_runs = std::fs::read_to_string(sweep.join("runs.csv")).expect("runs.csv");
    let sweep_csv = std::fs::read_to_string(sweep.join("sweep.csv")).expect("sweep.csv");
    for (cell, value) in ["0.6", "0.8"].into_iter().enumerate() {
        let mc = root.path().join(format!("mc{cell}"));
        let set = format!("planner.p_confirm={value}");
        let mut args = vec!["mc", &file, "--log-worst", "0"];
        args.extend(common);
        args.extend([
            "--set",
            &set,
            "--set",
            "planner.b_safe=5",
            "--out",
            path(&mc),
        ]);
        ok(&args);
        let mc_runs = std::fs::read_to_string(mc.join("runs.csv")).expect("runs.csv");
        let prefix = format!("{cell},{value},");
        let cell_rows: Vec<&str> = sweep_runs
            .lines()
            .filter_map(|l| l.strip_prefix(&prefix))
            .collect();
        let mc_rows: Vec<&str> = mc_runs.lines().skip(1).collect();
        assert_eq!(cell_rows.len(), 9);
        assert_eq!(cell_rows, mc_rows, "cell {cell}");
        // The cell's collision counts of sweep.csv are those of mc's summary.
        let summary = std::fs::read_to_string(mc.join("summary.json")).expect("summary");
        let json: serde_json::Value = serde_json::from_str(&summary).expect("json");
        for plan in ["A", "B", "C"] {
            let count: u64 = json["scenarios"][0]["groups"]
                .as_array()
                .expect("groups")
                .iter()
                .filter(|g| g["plan"] == plan)
                .map(|g| g["rates"]["collision"]["count"].as_u64().expect("count"))
                .sum();
            let row = sweep_csv
                .lines()
                .find(|l| l.starts_with(&format!("lead_vehicle_clutter,{plan},{value},")))
                .expect("row");
            let header: Vec<&str> = sweep_csv
                .lines()
                .next()
                .expect("header")
                .split(',')
                .collect();
            let at = header
                .iter()
                .position(|c| *c == "all_collision_count")
                .expect("column");
            assert_eq!(row.split(',').nth(at), Some(count.to_string().as_str()));
        }
    }
}

/// The `set` column of a runs.csv row as flags: `--set 'a=1' --set 'b=2'` to `[--set, a=1,
/// --set, b=2]` (the values here hold no quote).
fn flags(set: &str) -> Vec<String> {
    set.split("--set ")
        .map(|s| s.trim().trim_matches('\''))
        .filter(|s| !s.is_empty())
        .flat_map(|s| ["--set".to_string(), s.to_string()])
        .collect()
}

#[test]
fn run_with_a_rows_seed_and_set_reproduces_the_row() {
    let root = tempfile::tempdir().expect("tmp");
    let file = scenario("phantom_ahead");
    let out = root.path().join("sweep");
    ok(&[
        "sweep",
        &file,
        "--grid",
        "planner.weighting=existence,paper",
        "--set",
        "sensor.tp=0.8",
        "--runs",
        "2",
        "--plans",
        "C",
        "--out",
        path(&out),
    ]);
    let runs = std::fs::read_to_string(out.join("runs.csv")).expect("runs.csv");
    let mut reader = csv::Reader::from_reader(runs.as_bytes());
    let header = reader.headers().expect("header").clone();
    let at = |name: &str| header.iter().position(|c| c == name).expect(name);
    let mut checked = 0;
    for record in reader.records() {
        let record = record.expect("row");
        let set = flags(&record[at("set")]);
        assert!(set.contains(&"sensor.tp=0.8".to_string()), "{set:?}");
        let mut args = vec![
            "run".to_string(),
            file.clone(),
            "--plan".to_string(),
            record[at("plan")].to_string(),
            "--seed".to_string(),
            record[at("seed")].to_string(),
            "--json".to_string(),
        ];
        args.extend(set);
        let text = ok(&args.iter().map(String::as_str).collect::<Vec<_>>());
        let json: serde_json::Value = serde_json::from_str(&text).expect("json");
        for name in ["max_decel", "time_lost", "detect_dist", "listed_t"] {
            let row: f64 = record[at(name)].parse().expect("number");
            let run = json[name].as_f64().expect("number");
            assert_eq!(row.to_bits(), run.to_bits(), "{name}");
        }
        assert_eq!(record[at("harsh_brake")], json["harsh_brake"].to_string());
        checked += 1;
    }
    assert_eq!(checked, 2 * 2);
}

#[test]
fn a_set_batch_resumed_sharded_and_merged_is_the_whole_run() {
    let root = tempfile::tempdir().expect("tmp");
    let (lead, ahead) = (scenario("lead_vehicle_clutter"), scenario("phantom_ahead"));
    // 2 scenarios × 40 runs × 3 plans = 240 runs; the journal flushes every 64 (or 2 s).
    // The clutter rate is drawn by lead_vehicle_clutter: fixed here, its draw discarded.
    let base = [
        "mc",
        lead.as_str(),
        ahead.as_str(),
        "--runs",
        "40",
        "--seed",
        "2",
        "--log-worst",
        "1",
        "--threads",
        "2",
        "--set",
        "sensor.clutter_mean=1.5",
        "--set",
        "planner.weighting=existence",
    ];
    let args = |out: &Path, extra: &[&'static str]| {
        let mut args: Vec<String> = base.iter().map(|s| s.to_string()).collect();
        args.extend(["--out".to_string(), path(out).to_string()]);
        args.extend(extra.iter().map(|s| s.to_string()));
        args
    };
    let run = |v: Vec<String>| phantasis(&v.iter().map(String::as_str).collect::<Vec<_>>());
    let whole = root.path().join("whole");
    assert!(run(args(&whole, &[])).status.success());
    let runs = std::fs::read_to_string(whole.join("runs.csv")).expect("runs.csv");
    let header: Vec<&str> = runs.lines().next().expect("header").split(',').collect();
    let clutter = header
        .iter()
        .position(|c| *c == "random.sensor.clutter_mean")
        .expect("the draw column");
    let lead_rows = runs
        .lines()
        .filter(|l| l.starts_with("lead_vehicle_clutter,"));
    assert!(lead_rows.clone().count() == 120);
    assert!(lead_rows
        .into_iter()
        .all(|l| l.split(',').nth(clutter) == Some("1.5")));
    let summary = std::fs::read_to_string(whole.join("summary.json")).expect("summary");
    assert!(
        summary.contains("\"planner.weighting=\\\"existence\\\"\""),
        "{summary}"
    );

    // Killed midway, then resumed: the files of the whole run.
    let killed = root.path().join("killed");
    let (mut child, _) = spawn_until_journaled(&args(&killed, &[]), &killed);
    child.kill().expect("SIGKILL");
    child.wait().expect("waits");
    assert!(!killed.join("runs.csv").exists());
    // A journal of other overrides is refused.
    let mut other = args(&killed, &["--resume"]);
    other[12] = "sensor.clutter_mean=1.0".to_string();
    let o = run(other);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("another configuration"), "{stderr}");
    assert!(run(args(&killed, &["--resume"])).status.success());
    assert_same(&whole, &killed);

    // Two shards, merged.
    let (s1, s2) = (root.path().join("s1"), root.path().join("s2"));
    assert!(run(args(&s1, &["--shard", "1/2"])).status.success());
    assert!(run(args(&s2, &["--shard", "2/2"])).status.success());
    let merged = root.path().join("merged");
    ok(&["merge", path(&s1), path(&s2), "--out", path(&merged)]);
    assert_same(&whole, &merged);

    // A shard of other overrides is refused, naming the field that differs.
    let other_dir = root.path().join("other");
    let mut other = args(&other_dir, &["--shard", "2/2"]);
    other[12] = "sensor.clutter_mean=1.0".to_string();
    assert!(run(other).status.success());
    let refused = root.path().join("refused");
    let o = phantasis(&[
        "merge",
        path(&s1),
        path(&other_dir),
        "--out",
        path(&refused),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("different configurations: scenarios"),
        "{stderr}"
    );
    assert!(!refused.exists());
}
