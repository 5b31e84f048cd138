//! `replans.csv` against a brute-force computation: every replan time of the batch kept,
//! sorted, and read at its nearest rank; the counts per deciding stage counted one by one.
//! The replans are the stand-in's closed form, so the file is reproducible here; the merge
//! of shards and a resumed journal give the same bytes (`shard_merge.rs`,
//! `journal_resume.rs`).

mod common;

use std::collections::BTreeMap;

use common::{scenarios, settings, stand_in_replans, stand_in_run};
use phantasis_batch::replans::{write_replans, ALL_SCENARIOS, REPLANS_COLUMNS};
use phantasis_model::Policy;
use phantasis_planner::SolvePath;
use phantasis_runner::replan_times::{bin_of, bin_upper_us};

/// What a row of `replans.csv` must hold for `replans`, `(µs, stage)` each: replans, p50,
/// p99, max, certificate, clarabel, hold, plan Z.
fn brute_force(replans: &[(u64, SolvePath)]) -> Vec<String> {
    let mut times: Vec<u64> = replans.iter().map(|r| r.0).collect();
    times.sort_unstable();
    let n = times.len();
    let max = times[n - 1];
    let quantile = |q: f64| {
        // Nearest rank: the smallest time with at least q·n times at or below it.
        let exact = *times
            .iter()
            .find(|&&t| times.iter().filter(|&&u| u <= t).count() as f64 >= q * n as f64)
            .expect("a time");
        let reported = bin_upper_us(bin_of(exact)).min(max);
        // The bin's upper edge bounds the quantile from above, within 25 %.
        assert!(
            exact <= reported && reported * 4 <= exact * 5 + 4,
            "{exact} {reported}"
        );
        reported.to_string()
    };
    let count = |stages: &[SolvePath]| {
        let c = replans.iter().filter(|r| stages.contains(&r.1)).count();
        c.to_string()
    };
    vec![
        n.to_string(),
        quantile(0.5),
        quantile(0.99),
        max.to_string(),
        count(&[SolvePath::Certificate]),
        count(&[SolvePath::ClarabelFast, SolvePath::ClarabelDefault]),
        count(&[SolvePath::Hold]),
        count(&[SolvePath::PlanZ]),
    ]
}

#[test]
fn quantiles_and_counts_match_a_brute_force_count_of_every_replan() {
    let set = scenarios(&["free_road", "cut_in"]);
    let plans = [Policy::A, Policy::B, Policy::C];
    let runs = 40;
    let batch = common::mc(&set, &settings(runs, &plans, 2, 5, 0), stand_in_run);
    let dir = tempfile::tempdir().expect("tmp");
    let path = write_replans(&batch, dir.path()).expect("written");

    // Every replan of the batch, per (scenario, plan) and per plan, from the closed form.
    let mut groups: BTreeMap<(String, Policy), Vec<(u64, SolvePath)>> = BTreeMap::new();
    for name in ["cut_in", "free_road"] {
        for (p, plan) in plans.into_iter().enumerate() {
            for run in 0..runs {
                let replans = stand_in_replans(p as u64, run);
                for key in [name, ALL_SCENARIOS] {
                    let group = groups.entry((key.to_string(), plan)).or_default();
                    group.extend(replans.iter().copied());
                }
            }
        }
    }
    // Scenarios by name, then one row per plan over both.
    let mut expected = vec![REPLANS_COLUMNS.join(",")];
    for key in ["cut_in", "free_road", ALL_SCENARIOS] {
        for plan in plans {
            let mut fields = vec![key.to_string(), plan.to_string()];
            fields.extend(brute_force(&groups[&(key.to_string(), plan)]));
            expected.push(fields.join(","));
        }
    }
    let text = std::fs::read_to_string(&path).expect("readable");
    assert_eq!(text.lines().collect::<Vec<_>>(), expected);
    // The closed form reaches every stage and spreads over many bins.
    let all = &groups[&(ALL_SCENARIOS.to_string(), Policy::A)];
    let bins: std::collections::BTreeSet<usize> = all.iter().map(|r| bin_of(r.0)).collect();
    assert!(bins.len() > 20, "{} bins", bins.len());
    assert!(!text.contains(",0,") && !text.ends_with(",0\n"), "{text}");
}
