//! The rows' store ([`phantasis_batch::store`]) gives back every row it was given, bit for
//! bit, in record order (scenario in the batch's order, plan, run index), whatever the order
//! they arrived in (in order, scrambled, or in two sorted runs as from two shards, which the
//! store merges); and its side-by-side reading of the plans pairs exactly the rows a
//! brute-force index by run pairs.

mod common;

use std::collections::BTreeMap;

use phantasis_batch::row::{Outcome, RunRow, ScenarioInfo};
use phantasis_batch::store::Rows;
use phantasis_model::Policy;

const ABC: [Policy; 3] = [Policy::A, Policy::B, Policy::C];

/// Runs per scenario and plan: about 230 bytes a row, so a group spans several of the
/// store's 64 KiB extents.
const RUNS: u64 = 700;

fn info(name: &str) -> ScenarioInfo {
    ScenarioInfo {
        name: name.to_string(),
        file: format!("scenarios/{name}.toml"),
        content_hash: String::new(),
        kind: Default::default(),
        set: Vec::new(),
    }
}

/// The batch's scenarios, in its order (not the names' order).
fn infos() -> Vec<ScenarioInfo> {
    vec![info("zebra"), info("alpha")]
}

/// Every row of two scenarios × A, B, C: plan B lacks runs 3, 10, 17, ...; every 11th run
/// failed with a message of two lines; the numbers differ by scenario and include −0 and ∞.
fn all_rows() -> Vec<RunRow> {
    let mut rows = Vec::new();
    for (k, scenario) in ["zebra", "alpha"].into_iter().enumerate() {
        for plan in ABC {
            for run in 0..RUNS {
                if plan == Policy::B && run % 7 == 3 {
                    continue;
                }
                let mut m = common::stand_in(plan, run);
                m.max_decel += k as f64 / 3.0;
                m.time_lost = if run % 5 == 0 {
                    -0.0
                } else {
                    run as f64 * 1e-3
                };
                m.min_ttc = if run % 3 == 0 {
                    f64::INFINITY
                } else {
                    0.1 + run as f64
                };
                let failed = run % 11 == 4;
                rows.push(RunRow {
                    scenario: scenario.to_string(),
                    plan,
                    run_index: run,
                    seed: run * 1_000_003 + k as u64,
                    suspect_real: if failed && run % 2 == 0 {
                        None
                    } else {
                        Some(m.suspect_real)
                    },
                    drawn: vec![
                        ("sensor.tp".to_string(), run as f64 / 3.0),
                        ("suspect.s_m".to_string(), -0.0),
                    ],
                    outcome: if failed {
                        Outcome::Failed(format!("run {run}: line one\nline two, \"quoted\""))
                    } else {
                        Outcome::Ok(m)
                    },
                });
            }
        }
    }
    rows
}

/// The rows in record order, sorted here by the batch's scenario order, plan, run index.
fn in_record_order(mut rows: Vec<RunRow>) -> Vec<RunRow> {
    let order = infos();
    let rank = |name: &str| order.iter().position(|s| s.name == name);
    rows.sort_by_key(|r| (rank(&r.scenario), r.plan, r.run_index));
    rows
}

/// Every bit of a row (`Debug` tells −0 from 0).
fn bits(rows: &[RunRow]) -> Vec<String> {
    rows.iter().map(|r| format!("{r:?}")).collect()
}

/// The rows in a scrambled order: index `i` goes to `(i · 7919) mod n` (7919 is prime and
/// does not divide `n`).
fn scrambled(rows: &[RunRow]) -> Vec<RunRow> {
    let n = rows.len();
    assert_ne!(n % 7919, 0);
    (0..n).map(|i| rows[(i * 7919) % n].clone()).collect()
}

#[test]
fn rows_come_back_bit_for_bit_in_record_order_from_any_arrival_order() {
    let rows = all_rows();
    let draws = vec!["sensor.tp".to_string(), "suspect.s_m".to_string()];
    let expected = in_record_order(rows.clone());
    // As a merge gives them: the even run indices (one shard's file), then the odd ones.
    let (even, odd): (Vec<RunRow>, Vec<RunRow>) =
        rows.iter().cloned().partition(|r| r.run_index % 2 == 0);
    let shards: Vec<RunRow> = even.into_iter().chain(odd).collect();
    for given in [rows.clone(), scrambled(&rows), shards, expected.clone()] {
        let store = Rows::of(&given, draws.clone(), &infos()).expect("stored");
        assert_eq!(store.len(), expected.len());
        let back = store.to_vec().expect("read back");
        assert_eq!(bits(&back), bits(&expected));
        let failed: Vec<RunRow> = expected
            .iter()
            .filter(|r| r.metrics().is_none())
            .cloned()
            .collect();
        assert_eq!(store.failed_count(), failed.len());
        assert_eq!(bits(&store.failed().expect("read")), bits(&failed));
        for plan in ABC {
            let one: Vec<RunRow> = store
                .stream("alpha", plan)
                .collect::<Result<_, _>>()
                .expect("read");
            let want: Vec<RunRow> = expected
                .iter()
                .filter(|r| r.scenario == "alpha" && r.plan == plan)
                .cloned()
                .collect();
            assert_eq!(bits(&one), bits(&want));
        }
    }
}

#[test]
fn the_plans_side_by_side_are_the_rows_of_each_run_index() {
    let rows = all_rows();
    let draws = vec!["sensor.tp".to_string(), "suspect.s_m".to_string()];
    let store = Rows::of(&scrambled(&rows), draws, &infos()).expect("stored");
    for plans in [&ABC[..], &[Policy::C, Policy::B], &[Policy::B]] {
        // Brute force: every row of the scenario indexed by run, one slot per plan.
        let mut index: BTreeMap<u64, Vec<Option<String>>> = BTreeMap::new();
        for r in rows.iter().filter(|r| r.scenario == "zebra") {
            let Some(slot) = plans.iter().position(|&p| p == r.plan) else {
                continue;
            };
            let entry = index.entry(r.run_index).or_insert(vec![None; plans.len()]);
            entry[slot] = Some(format!("{} {} {:?}", r.plan, r.run_index, r.drawn));
        }
        let mut seen: Vec<(u64, Vec<Option<String>>)> = Vec::new();
        store
            .lockstep("zebra", plans, |at| {
                let run = at.iter().flatten().map(|r| r.run_index).next();
                let slots = at.iter().map(|r| {
                    r.as_ref()
                        .map(|r| format!("{} {} {:?}", r.plan, r.run_index, r.drawn))
                });
                seen.push((run.expect("a row"), slots.collect()));
            })
            .expect("read");
        let want: Vec<(u64, Vec<Option<String>>)> = index.into_iter().collect();
        assert_eq!(seen.len(), want.len(), "{plans:?}");
        for (got, want) in seen.iter().zip(&want) {
            assert_eq!(got, want, "{plans:?}");
        }
    }
}
