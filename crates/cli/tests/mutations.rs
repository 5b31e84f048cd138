//! Thousands of mutated inputs through every parser, in process: the shipped scenario files,
//! valid plan requests and a journal, each changed by bit flips, truncations, number swaps
//! and type swaps. Every input must end as a value or an error (exit 0 or 2): no panic (an
//! abort would end the test process), and
//!
//! - a scenario that validates builds its reference path (what `run` builds first), so
//!   `validate` passes nothing every run refuses;
//! - a plan request that validates plans to finite numbers (no `null` in the JSON);
//! - a journal that resumes gives back rows the batch wrote, a prefix of them (a torn last
//!   line is dropped), never a changed row.
//!
//! The mutations are drawn from a fixed-seed generator, so every run tries the same inputs.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use phantasis_batch::codec::Schema;
use phantasis_batch::config::Scope;
use phantasis_batch::journal::{Header, Journal, JOURNAL_FILE};
use phantasis_batch::partition::Shard;
use phantasis_batch::row::{Outcome, RunRow};
use phantasis_runner::metrics::Metrics;
use phantasis_runner::model::{
    DetectorRates, ObjectKind, ObjectPrediction, PlanRequest, PlannerParams, Policy,
};
use phantasis_runner::planner::{initial_pins, parse_request, plan, Workspace};
use phantasis_runner::scenario::Scenario;
use phantasis_runner::seeds::run_seed;
use phantasis_runner::sim::ReferencePath;

/// SplitMix64: a small generator with a fixed seed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// The byte ranges of the numbers of `text` (a digit run with its sign, point and exponent).
fn numbers(text: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < text.len() {
        if text[i].is_ascii_digit()
            && (i == 0 || !text[i - 1].is_ascii_alphanumeric() && text[i - 1] != b'_')
        {
            let start = if i > 0 && text[i - 1] == b'-' {
                i - 1
            } else {
                i
            };
            let mut end = i;
            while end < text.len() && (text[end].is_ascii_digit() || b".eE+-".contains(&text[end]))
            {
                end += 1;
            }
            out.push((start, end));
            i = end;
        } else {
            i += 1;
        }
    }
    out
}

/// One mutation of `text`; `numbers` and `types` are what a swap writes for a number.
fn mutate(text: &[u8], rng: &mut Rng, numbers_in: &[&str], types: &[&str]) -> Vec<u8> {
    let mut out = text.to_vec();
    match rng.below(4) {
        0 => {
            let at = rng.below(out.len());
            out[at] ^= 1 << rng.below(8);
        }
        1 => out.truncate(rng.below(out.len())),
        kind => {
            let found = numbers(text);
            if found.is_empty() {
                return out;
            }
            let (start, end) = found[rng.below(found.len())];
            let with = if kind == 2 {
                numbers_in[rng.below(numbers_in.len())]
            } else {
                types[rng.below(types.len())]
            };
            out.splice(start..end, with.bytes());
        }
    }
    out
}

const NUMBERS: [&str; 14] = [
    "0",
    "-1",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-300",
    "0.5",
    "1e6",
    "1e9",
    "4294967296",
    "18446744073709551615",
    "-9223372036854775808",
    "3.0000001",
    "1e100000",
];

fn shipped() -> Vec<(String, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("scenarios/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read_to_string(&p).expect("text"),
            )
        })
        .collect()
}

#[test]
fn mutated_scenario_files_validate_or_are_refused_and_what_validates_builds_its_path() {
    let types = [
        "\"x\"",
        "true",
        "[1, 2]",
        "{ a = 1 }",
        "[]",
        "{}",
        "nan",
        "inf",
        "-inf",
    ];
    let mut rng = Rng(0x5ce9_a710);
    let (mut valid, mut refused) = (0, 0);
    for (name, text) in shipped() {
        for _ in 0..400 {
            let bytes = mutate(text.as_bytes(), &mut rng, &NUMBERS, &types);
            let mutant = String::from_utf8_lossy(&bytes).into_owned();
            let outcome = catch_unwind(AssertUnwindSafe(|| Scenario::parse(&mutant, &name)));
            match outcome {
                Err(_) => panic!("parsing panicked on:\n{mutant}"),
                Ok(Err(e)) => {
                    refused += 1;
                    assert!(!e.problems.is_empty());
                }
                Ok(Ok(scenario)) => {
                    valid += 1;
                    let instance = scenario.nominal();
                    let path = catch_unwind(|| ReferencePath::new(&instance.path));
                    assert!(
                        matches!(path, Ok(Ok(_))),
                        "validated but its path is refused: {path:?}\n{mutant}"
                    );
                }
            }
        }
    }
    // The mutations reach both outcomes.
    assert!(
        valid > 100 && refused > 100,
        "{valid} valid, {refused} refused"
    );
}

fn request(policy: Policy, objects: usize) -> PlanRequest {
    let params = PlannerParams::default();
    let pinned = initial_pins(50.0, 12.0, 0.0, &params);
    let origin = pinned[params.pin];
    let objects = (0..objects)
        .map(|k| ObjectPrediction {
            id: k as u64 + 1,
            existence: 0.3 + 0.3 * k as f64,
            mean: (0..params.n)
                .map(|i| origin + 40.0 + 10.0 * k as f64 + 0.1 * i as f64)
                .collect(),
            std: vec![0.5; params.n],
            speed: vec![1.0; params.n],
            present: None,
            kind: ObjectKind::Tracked,
        })
        .collect();
    PlanRequest {
        params,
        detector: DetectorRates::new(0.9, 0.2),
        policy,
        pinned,
        objects,
        confirmed: Vec::new(),
        crossing: None,
    }
}

#[test]
fn mutated_plan_requests_plan_to_finite_numbers_or_are_refused() {
    let types = ["\"x\"", "true", "null", "[1, 2]", "{\"a\": 1}", "[]", "{}"];
    let mut rng = Rng(0x91a7_0001);
    let sources: Vec<String> = [
        (Policy::A, 1),
        (Policy::B, 2),
        (Policy::C, 2),
        (Policy::C, 0),
    ]
    .into_iter()
    .map(|(p, k)| serde_json::to_string(&request(p, k)).expect("json"))
    .collect();
    let mut workspace = Workspace::new();
    let (mut planned, mut refused) = (0, 0);
    for source in &sources {
        for _ in 0..600 {
            let bytes = mutate(source.as_bytes(), &mut rng, &NUMBERS, &types);
            let mutant = String::from_utf8_lossy(&bytes).into_owned();
            let outcome = catch_unwind(AssertUnwindSafe(|| {
                parse_request(&mutant).map(|r| plan(&r, &mut workspace))
            }));
            match outcome {
                Err(_) => panic!("planning panicked on:\n{mutant}"),
                Ok(Err(_)) | Ok(Ok(Err(_))) => refused += 1,
                Ok(Ok(Ok(result))) => {
                    planned += 1;
                    let finite = result.cost.is_finite()
                        && result.branches.iter().all(|b| {
                            [&b.s, &b.v, &b.a, &b.j]
                                .iter()
                                .all(|xs| xs.iter().all(|x| x.is_finite()))
                        });
                    assert!(finite, "non-finite numbers in {result:?}\nfrom {mutant}");
                }
            }
        }
    }
    assert!(
        planned > 100 && refused > 100,
        "{planned} planned, {refused} refused"
    );
}

fn row(run_index: u64, x: f64) -> RunRow {
    RunRow {
        scenario: "s".to_string(),
        plan: Policy::C,
        run_index,
        seed: run_seed(1, "s", run_index),
        suspect_real: Some(run_index % 2 == 0),
        drawn: vec![("suspect.s_m".to_string(), 20.0 + x)],
        outcome: if run_index == 3 {
            Outcome::Failed("planner: a, \"quoted\"\nsecond line".to_string())
        } else {
            Outcome::Ok(Metrics {
                collision: run_index % 3 == 0,
                max_decel: x,
                min_gap: f64::INFINITY,
                time_lost: x / 3.0,
                plan_z_count: run_index as u32,
                ..Metrics::default()
            })
        },
    }
}

#[test]
fn mutated_journals_resume_to_a_prefix_of_their_rows_or_are_refused() {
    let dir = tempfile::tempdir().expect("tmp");
    let header = Header {
        config: "0123456789abcdef".to_string(),
        shard: Shard::WHOLE,
        version: "0.1.0 (test)".to_string(),
    };
    let schema = Schema {
        draws: vec!["suspect.s_m".to_string()],
        axes: Vec::new(),
    };
    let scope = Scope {
        scenarios: vec!["s".to_string()],
        plans: vec![Policy::C],
        runs: 10,
        base_seed: 1,
        cells: 1,
    };
    let written: Vec<(usize, RunRow)> = (0..8).map(|i| (0, row(i, 0.7 * i as f64 + 0.1))).collect();
    let journal = Journal::create(dir.path(), &header, &schema).expect("created");
    for (cell, r) in &written {
        journal.record(*cell, r);
    }
    journal.finish().expect("flushed");
    drop(journal);
    let path = dir.path().join(JOURNAL_FILE);
    let text = std::fs::read(&path).expect("read");
    // The rows as the untouched journal resumes them (a failed row reads back without the
    // metrics it never had): a prefix is taken of these.
    let (_, rows) = Journal::resume(dir.path(), &header, &schema, &scope)
        .expect("resumes")
        .expect("a journal");
    assert_eq!(rows.len(), 8);
    let types = ["true", "false", "NaN", "inf", "x", "\"", ",", "\n"];
    let mut rng = Rng(0x70c3_0002);
    let (mut resumed, mut refused) = (0, 0);
    for _ in 0..1500 {
        let mutant = mutate(&text, &mut rng, &NUMBERS, &types);
        std::fs::write(&path, &mutant).expect("write");
        let outcome = catch_unwind(|| Journal::resume(dir.path(), &header, &schema, &scope));
        match outcome {
            Err(_) => panic!(
                "resuming panicked on:\n{}",
                String::from_utf8_lossy(&mutant)
            ),
            Ok(Err(_)) => refused += 1,
            Ok(Ok(None)) => resumed += 1,
            Ok(Ok(Some((_, back)))) => {
                resumed += 1;
                assert!(
                    back.len() <= rows.len() && back[..] == rows[..back.len()],
                    "a changed journal resumed to other rows:\n{}",
                    String::from_utf8_lossy(&mutant)
                );
            }
        }
    }
    assert!(
        resumed > 50 && refused > 500,
        "{resumed} resumed, {refused} refused"
    );
}
