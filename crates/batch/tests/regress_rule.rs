//! The regression rule against hand-computed statistics, the comparison's verdicts, the
//! invariants on constructed batches, and the baseline file's round trip.

mod common;

use std::collections::BTreeMap;

use phantasis_batch::baseline::{
    self, Baseline, Config, GroupStat, MeanStat, RateStat, ScenarioStat,
};
use phantasis_batch::batch::Batch;
use phantasis_batch::regress::{self, Verdict, Z_99};
use phantasis_batch::row::{Outcome, RunRow, ScenarioInfo};
use phantasis_model::Policy;
use phantasis_runner::metrics::Metrics;

#[test]
fn two_proportion_z_matches_the_hand_computation() {
    // Baseline 10/200, new 25/200: p1 = 0.05, p2 = 0.125, pooled p = 35/400 = 0.0875,
    // se = √(0.0875 · 0.9125 · (1/200 + 1/200)) = √0.0007984375 = 0.0282566364,
    // z = 0.075 / 0.0282566364 = 2.6542437: beyond 2.5758, a regression.
    let z = regress::two_proportion_z(10, 200, 25, 200).expect("defined");
    assert!((z - 2.654_243_7).abs() < 1e-6, "z = {z}");
    assert!(z > Z_99);
    // Baseline 10/200, new 22/200: p2 = 0.11, pooled p = 32/400 = 0.08,
    // se = √(0.08 · 0.92 · 0.01) = √0.000736 = 0.0271293199, z = 0.06 / 0.0271293199 = 2.2116293:
    // within tolerance.
    let z = regress::two_proportion_z(10, 200, 22, 200).expect("defined");
    assert!((z - 2.211_629_3).abs() < 1e-6, "z = {z}");
    assert!(z < Z_99);
    // Unequal n: 3/50 against 0/60: p1 = 0.06, p2 = 0, pooled p = 3/110 = 0.0272727,
    // se = √(0.0272727 · 0.9727273 · (1/50 + 1/60)) = 0.0311885760, z = -0.06 / 0.0311885760 = -1.9237813.
    let z = regress::two_proportion_z(3, 50, 0, 60).expect("defined");
    assert!((z + 1.923_781_3).abs() < 1e-6, "z = {z}");
    // Pooled rate 0 (no event on either side): no difference.
    assert_eq!(regress::two_proportion_z(0, 40, 0, 70), Some(0.0));
    assert_eq!(regress::two_proportion_z(0, 0, 1, 10), None);
}

#[test]
fn mean_difference_z_matches_the_hand_computation() {
    let old = MeanStat {
        n: 100,
        mean: Some(2.0),
        sd: Some(1.0),
    };
    // se = √(1.0²/100 + 1.2²/100) = √0.0244 = 0.1562050; z = 0.4 / 0.1562050 = 2.5607376.
    let near = MeanStat {
        n: 100,
        mean: Some(2.4),
        sd: Some(1.2),
    };
    let z = regress::mean_difference_z(&old, &near).expect("defined");
    assert!((z - 2.560_737_6).abs() < 1e-6, "z = {z}");
    // z = 0.45 / 0.1562050 = 2.8808298.
    let far = MeanStat {
        mean: Some(2.45),
        ..near
    };
    let z = regress::mean_difference_z(&old, &far).expect("defined");
    assert!((z - 2.880_829_8).abs() < 1e-6, "z = {z}");
}

fn group(plan: Policy, collisions: u64, comfort: u64, decel: f64, failed: u64) -> GroupStat {
    let n = 200;
    let rates: BTreeMap<String, RateStat> = [
        ("collision", collisions),
        ("comfort_ok", comfort),
        ("harsh_brake", 0),
    ]
    .iter()
    .map(|(k, c)| (k.to_string(), RateStat { count: *c, n }))
    .collect();
    let means = [(
        "max_decel".to_string(),
        MeanStat {
            n,
            mean: Some(decel),
            sd: Some(1.0),
        },
    )]
    .into_iter()
    .collect();
    GroupStat {
        plan,
        suspect_real: true,
        runs: n,
        failed,
        rates,
        means,
    }
}

fn stats(groups: Vec<GroupStat>) -> Vec<ScenarioStat> {
    vec![ScenarioStat {
        scenario: "s".into(),
        groups,
    }]
}

#[test]
fn comparison_verdicts_follow_the_rule() {
    let base = stats(vec![group(Policy::C, 10, 150, 3.0, 0)]);
    assert!(regress::compare(&base, &base, true).is_empty());
    // A baseline better than the code: one collision fewer recorded is a regression on the
    // same platform, and the metric is named.
    let better_baseline = stats(vec![group(Policy::C, 9, 150, 3.0, 0)]);
    let changes = regress::compare(&better_baseline, &base, true);
    assert_eq!(changes.len(), 1);
    assert_eq!(changes[0].metric, "collision");
    assert_eq!(changes[0].verdict, Verdict::Regression);
    // The other way round it is an improvement.
    let changes = regress::compare(&base, &better_baseline, true);
    assert_eq!(changes[0].verdict, Verdict::Better);
    // Across platforms 10/200 -> 22/200 (z = 2.21) is within tolerance, 25/200 (z = 2.65) is not.
    let within = regress::compare(
        &base,
        &stats(vec![group(Policy::C, 22, 150, 3.0, 0)]),
        false,
    );
    assert_eq!(within[0].verdict, Verdict::WorseWithinTolerance);
    let beyond = regress::compare(
        &base,
        &stats(vec![group(Policy::C, 25, 150, 3.0, 0)]),
        false,
    );
    assert_eq!(beyond[0].verdict, Verdict::Regression);
    assert!((beyond[0].z.expect("z") - 2.654_243_7).abs() < 1e-6);
    // comfort_ok: lower is worse.
    let less_comfort =
        regress::compare(&base, &stats(vec![group(Policy::C, 10, 149, 3.0, 0)]), true);
    assert_eq!(less_comfort[0].metric, "comfort_ok");
    assert_eq!(less_comfort[0].verdict, Verdict::Regression);
    // A mean: se = √(1/200 + 1/200) = 0.1, so +0.25 (z = 2.5) is within, +0.3 (z = 3) is not.
    let m = |d| regress::compare(&base, &stats(vec![group(Policy::C, 10, 150, d, 0)]), false);
    assert_eq!(m(3.25)[0].verdict, Verdict::WorseWithinTolerance);
    assert_eq!(m(3.3)[0].verdict, Verdict::Regression);
    assert_eq!(m(2.0)[0].verdict, Verdict::Better);
    // More failed runs regress on any platform; a missing group too.
    let failing = regress::compare(
        &base,
        &stats(vec![group(Policy::C, 10, 150, 3.0, 1)]),
        false,
    );
    assert_eq!(failing[0].metric, "failed");
    assert_eq!(failing[0].verdict, Verdict::Regression);
    let missing = regress::compare(&base, &stats(vec![group(Policy::B, 10, 150, 3.0, 0)]), true);
    assert!(missing
        .iter()
        .any(|c| c.metric == "group" && c.plan == Policy::C && c.verdict == Verdict::Regression));
}

fn metrics(real: bool, collision: bool, harsh: bool) -> Metrics {
    Metrics {
        collision,
        impact_speed: 0.0,
        min_gap: f64::INFINITY,
        min_ttc: f64::INFINITY,
        max_decel: if harsh { 5.0 } else { 1.0 },
        max_jerk: 0.0,
        rms_jerk: 0.0,
        harsh_brake: harsh,
        comfort_ok: !harsh,
        time_lost: 0.0,
        plan_z_count: 0,
        solve_us_p50: 0,
        solve_us_max: 0,
        suspect_real: real,
        time_to_cross: None,
        ..Metrics::default()
    }
}

/// A batch of `n` seeds of scenario `s` where `outcome(plan, i)` gives (real, collision, harsh).
fn batch(n: u64, outcome: impl Fn(Policy, u64) -> (bool, bool, bool)) -> Batch {
    let mut rows = Vec::new();
    for plan in [Policy::B, Policy::C] {
        for i in 0..n {
            let (real, collision, harsh) = outcome(plan, i);
            rows.push(RunRow {
                scenario: "s".into(),
                plan,
                run_index: i,
                seed: i,
                suspect_real: Some(real),
                drawn: Vec::new(),
                outcome: Outcome::Ok(metrics(real, collision, harsh)),
            });
        }
    }
    let scenarios = vec![ScenarioInfo {
        name: "s".into(),
        file: "s.toml".into(),
        content_hash: "0".into(),
        kind: Default::default(),
        set: Vec::new(),
    }];
    let settings = common::settings(n, &[Policy::B, Policy::C], 1, 0, 0);
    Batch::new(settings, scenarios, Vec::new(), rows, 2 * n, false).expect("rows")
}

#[test]
fn invariants_use_mcnemar_for_collisions_and_strict_order_for_phantom_harsh_brakes() {
    // Real suspects, no harsh brake; C alone collides on the first k seeds.
    let collide = |k: u64| batch(40, move |plan, i| (true, plan == Policy::C && i < k, false));
    // 8 discordant pairs all against C: p = 2 · 2⁻⁸ = 0.0078 < 0.01, violated.
    assert_eq!(regress::invariants(&collide(8)).expect("rows").len(), 1);
    // 7: p = 2 · 2⁻⁷ = 0.0156, within tolerance.
    assert!(regress::invariants(&collide(7)).expect("rows").is_empty());
    // Phantom suspects: B brakes harshly on seeds < kb, C on seeds < kc.
    let harsh = |kb: u64, kc: u64| {
        batch(20, move |plan, i| {
            (
                false,
                false,
                if plan == Policy::B { i < kb } else { i < kc },
            )
        })
    };
    assert!(regress::invariants(&harsh(3, 2)).expect("rows").is_empty());
    assert_eq!(regress::invariants(&harsh(3, 3)).expect("rows").len(), 1);
    assert_eq!(regress::invariants(&harsh(0, 1)).expect("rows").len(), 1);
    assert!(regress::invariants(&harsh(0, 0)).expect("rows").is_empty());
}

#[test]
fn baseline_files_round_trip_and_are_written_atomically() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("sub/baseline.json");
    let measured = baseline::round_trip(
        &baseline::measure(&batch(5, |plan, i| {
            (i % 2 == 0, plan == Policy::B && i == 1, i == 3)
        }))
        .expect("rows"),
    );
    let recorded = Baseline {
        format: baseline::BASELINE_FORMAT.into(),
        platform: baseline::platform(),
        config: Config {
            scenarios: Vec::new(),
            runs: 5,
            plans: vec![Policy::B, Policy::C],
            base_seed: 0,
        },
        scenarios: measured,
    };
    baseline::write_baseline(&path, &recorded).expect("written");
    assert_eq!(baseline::read_baseline(&path).expect("read"), recorded);
    let names: Vec<_> = std::fs::read_dir(path.parent().expect("dir"))
        .expect("list")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("baseline.json")]);
    // measure: seeds 0, 2, 4 have a real suspect; B collided on seed 1 (phantom).
    let b_phantom = &recorded.scenarios[0].groups[0];
    assert_eq!((b_phantom.plan, b_phantom.suspect_real), (Policy::B, false));
    assert_eq!(b_phantom.rates["collision"], RateStat { count: 1, n: 2 });
    // Harsh brake on seed 3 only: max_decel values 1, 5 -> mean 3, sd √8.
    let decel = b_phantom.means["max_decel"];
    assert_eq!(decel.mean, Some(3.0));
    assert!((decel.sd.expect("sd") - 8f64.sqrt()).abs() < 1e-12);
    // min_gap is infinite in every run: no finite value to average.
    assert_eq!(b_phantom.means["min_gap"].n, 0);
    // The gated metrics of the table, as the shipped baseline records them.
    fn keys<T>(m: &BTreeMap<String, T>) -> Vec<String> {
        m.keys().cloned().collect()
    }
    assert_eq!(
        keys(&b_phantom.rates),
        ["collision", "comfort_ok", "harsh_brake"]
    );
    assert_eq!(
        keys(&b_phantom.means),
        [
            "impact_speed",
            "max_decel",
            "max_jerk",
            "min_gap",
            "min_ttc",
            "plan_z_count",
            "rms_jerk",
            "time_lost"
        ]
    );
    assert_eq!(baseline::platform(), baseline::platform());
    assert!(baseline::platform()
        .target
        .starts_with(std::env::consts::ARCH));
}
