//! The log of every shipped scenario shows its whole scene, and the shipped Foxglove layout
//! refers only to topics and message paths those logs have: the map, the crossing lanes and
//! their hypothetical cars, P(go) where intentions are estimated, and the events (collision,
//! plan Z by reason) at the times the episode records them.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use foxglove::schemas::{Log, SceneUpdate};
use foxglove::Decode;
use phantasis_runner::events::plan_reason;
use phantasis_runner::frame::Episode;
use phantasis_runner::logging::{write_mcap, RunId};
use phantasis_runner::model::{PlanRequest, Policy};
use phantasis_runner::planner::Workspace;
use phantasis_runner::{draw_instance, episode, Driver};
use serde_json::Value;

const SHIPPED: [&str; 7] = [
    "crosswalk",
    "cut_in",
    "free_road",
    "lead_vehicle_clutter",
    "occluded_intersection",
    "phantom_ahead",
    "unprotected_crossing",
];

/// One logged run: its episode and the log's messages by topic.
struct Logged {
    episode: Episode,
    topics: BTreeMap<String, Vec<(u64, Vec<u8>)>>,
}

fn logged(name: &str, plan: Policy, seed: u64) -> Logged {
    let scenario = common::scenario(name);
    let instance = draw_instance(&scenario, seed);
    let record = episode(
        &instance,
        Driver::Planner(plan),
        seed,
        &mut Workspace::default(),
    )
    .expect("runs");
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.mcap");
    let id = RunId {
        scenario: &scenario,
        seed,
        code_version: "test",
    };
    write_mcap(&path, id, &instance, &record).expect("log");
    let bytes = std::fs::read(&path).expect("read");
    let mut topics: BTreeMap<String, Vec<(u64, Vec<u8>)>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).expect("mcap") {
        let m = m.expect("message");
        topics
            .entry(m.channel.topic.clone())
            .or_default()
            .push((m.log_time, m.data.into_owned()));
    }
    // A channel with no message still exists in the summary.
    let summary = mcap::Summary::read(&bytes).expect("summary").expect("one");
    for c in summary.channels.values() {
        topics.entry(c.topic.clone()).or_default();
    }
    Logged {
        episode: record,
        topics,
    }
}

fn layout() -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../log/foxglove-layout.json");
    serde_json::from_str(&std::fs::read_to_string(path).expect("layout")).expect("JSON")
}

/// The topics and the `/metrics` fields the layout reads.
fn layout_needs(l: &Value) -> (BTreeSet<String>, BTreeSet<String>) {
    let mut topics = BTreeSet::new();
    let mut fields = BTreeSet::new();
    for (id, config) in l["configById"].as_object().expect("panels") {
        if let Some(t) = config.get("topics").and_then(Value::as_object) {
            topics.extend(t.keys().cloned());
        }
        if let Some(t) = config.get("topicToRender").and_then(Value::as_str) {
            topics.insert(t.to_owned());
        }
        if id.starts_with("Plot!") {
            let mut paths: Vec<&str> = config["paths"]
                .as_array()
                .expect("paths")
                .iter()
                .map(|p| p["value"].as_str().expect("value"))
                .collect();
            if let Some(x) = config.get("xAxisPath") {
                paths.push(x["value"].as_str().expect("x"));
            }
            for p in paths {
                let (topic, field) = p.split_once('.').expect("topic.field");
                topics.insert(topic.to_owned());
                if topic == "/metrics" {
                    fields.insert(field.to_owned());
                }
            }
        }
    }
    (topics, fields)
}

fn metrics_keys(run: &Logged) -> BTreeSet<String> {
    run.topics["/metrics"]
        .iter()
        .flat_map(|(_, data)| {
            let v: Value = serde_json::from_slice(data).expect("JSON");
            v.as_object()
                .expect("object")
                .keys()
                .cloned()
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn the_layout_reads_topics_and_fields_that_the_shipped_scenarios_log() {
    let (topics, fields) = layout_needs(&layout());
    let mut present: BTreeSet<String> = BTreeSet::new();
    let mut per_scenario = BTreeMap::new();
    for name in SHIPPED {
        let run = logged(name, Policy::C, 3);
        for t in &topics {
            assert!(run.topics.contains_key(t), "{name}: the log has no {t}");
        }
        let keys = metrics_keys(&run);
        present.extend(keys.iter().cloned());
        per_scenario.insert(name, keys);
    }
    for f in &fields {
        assert!(present.contains(f), "no shipped scenario logs /metrics.{f}");
    }
    // P(go) exactly where intentions are estimated.
    for (name, keys) in &per_scenario {
        assert_eq!(
            keys.contains("p_go"),
            *name == "unprotected_crossing",
            "{name}: p_go"
        );
        assert!(
            keys.contains("reason") && keys.contains("reason_code"),
            "{name}"
        );
    }
}

#[test]
fn an_occluded_intersection_shows_its_occluder_its_crossing_and_the_hidden_car() {
    let run = logged("occluded_intersection", Policy::C, 3);
    let decode =
        |topic: &str, k: usize| SceneUpdate::decode(&run.topics[topic][k].1[..]).expect("decode");
    assert_eq!(decode("/map/occluders", 0).entities.len(), 1);
    let crossing = decode("/map/crossings", 0);
    assert_eq!(crossing.entities[0].id, "crossing/1");
    assert_eq!(crossing.entities[0].triangles.len(), 1, "its conflict zone");
    assert_eq!(decode("/map/lanes", 0).entities[0].lines.len(), 3);
    // One lane state per replan, as the episode recorded it.
    let plans = &run.episode.plans;
    assert_eq!(run.topics["/scene/hypothetical"].len(), plans.len());
    let mut states = BTreeSet::new();
    for (k, plan) in plans.iter().enumerate() {
        let update = decode("/scene/hypothetical", k);
        assert_eq!(update.entities.len(), plan.lanes.len());
        let e = &update.entities[0];
        let state = &e.metadata[0].value;
        let active = matches!(
            plan.lanes[0].1,
            phantasis_runner::sensor::LaneState::Hypothetical { .. }
        );
        assert_eq!(state == "active", active, "plan {k}");
        assert_eq!(e.cubes.len(), usize::from(active), "plan {k}: the car");
        states.insert(state.clone());
    }
    // The ego starts far from the hidden corner: the first plan has the hidden car, and the
    // run ends past the zone, so some later plan has none.
    assert_eq!(
        decode("/scene/hypothetical", 0).entities[0].metadata[0].value,
        "active"
    );
    assert!(states.len() >= 2, "{states:?}");
}

#[test]
fn events_are_logged_when_the_episode_records_them() {
    // Plan A on the occluded intersection collides in some runs; find one in a few seeds.
    let run = (0..40)
        .map(|seed| logged("occluded_intersection", Policy::A, seed))
        .find(|r| r.episode.collision.is_some())
        .expect("a collision of plan A within 40 seeds");
    let events: Vec<(u64, Log)> = run.topics["/events"]
        .iter()
        .map(|(t, d)| (*t, Log::decode(&d[..]).expect("decode")))
        .collect();
    let collision = run.episode.collision.as_ref().expect("collision");
    let hits: Vec<&(u64, Log)> = events
        .iter()
        .filter(|(_, e)| e.name == "collision")
        .collect();
    assert_eq!(hits.len(), 1);
    assert_eq!(hits[0].0, collision.t_us as u64 * 1000);
    assert!(hits[0]
        .1
        .message
        .contains(&format!("object {}", collision.object_id)));

    // Plan Z events: one per run of consecutive fallbacks of one reason, at its first replan.
    let run = logged("occluded_intersection", Policy::C, 3);
    let pin = draw_instance(&common::scenario("occluded_intersection"), 3)
        .planner
        .pin;
    let mut expected = Vec::new();
    let mut previous = None;
    for p in &run.episode.plans {
        let reason = p
            .result
            .fallback
            .as_ref()
            .map(|_| plan_reason(&p.result, pin));
        if reason.is_some() && reason != previous {
            expected.push(p.t0_us as u64 * 1000);
        }
        previous = reason;
    }
    assert!(!expected.is_empty(), "plan C falls back to Z on this run");
    let plan_z: Vec<u64> = run.topics["/events"]
        .iter()
        .map(|(t, d)| (*t, Log::decode(&d[..]).expect("decode")))
        .filter(|(_, e)| e.name == "plan_z")
        .map(|(t, _)| t)
        .collect();
    assert_eq!(plan_z, expected);
    // The hidden car that forces plan Z here is named by its lane.
    let texts: Vec<String> = run.topics["/events"]
        .iter()
        .map(|(_, d)| Log::decode(&d[..]).expect("decode"))
        .filter(|e| e.name == "plan_z")
        .map(|e| e.message)
        .collect();
    assert!(
        texts
            .iter()
            .any(|t| t.ends_with("is the hypothetical car of lane 1)")),
        "{texts:?}"
    );
}

/// A request of plan C at 10 m/s (pins 1 m apart at ts = 0.1 s) with one confirmed object
/// `gap_m` ahead of the last pin.
fn request(speed_mps: f64, gap_m: f64) -> PlanRequest {
    let text = format!(
        r#"{{"detector": {{"tp": 0.9, "fp": 0.1}}, "policy": "C",
            "pinned": [0.0, {a}, {b}], "objects": []}}"#,
        a = speed_mps * 0.1,
        b = speed_mps * 0.2
    );
    let mut r: PlanRequest = serde_json::from_str(&text).expect("request");
    let n = r.params.n;
    let front = r.pinned[2] + gap_m;
    r.objects.push(
        serde_json::from_value(serde_json::json!({
            "id": 7, "existence": 1.0, "mean": vec![front; n], "std": vec![0.1; n],
            "speed": vec![0.0; n]
        }))
        .expect("object"),
    );
    r
}

#[test]
fn plan_reasons_follow_the_planner_outcome() {
    let mut ws = Workspace::default();
    let pin = 2;
    let plan =
        |r: &PlanRequest, ws: &mut Workspace| phantasis_runner::planner::plan(r, ws).expect("plan");
    // Far ahead: solved.
    let far = plan(&request(10.0, 80.0), &mut ws);
    assert_eq!(plan_reason(&far, pin).as_str(), "solved");
    // 3 m ahead at 10 m/s: no brake stops in time, the pins are inside its stopping distance.
    let near = plan(&request(10.0, 3.0), &mut ws);
    assert!(near.fallback.is_some());
    assert_eq!(plan_reason(&near, pin).as_str(), "infeasible");
    // Standing still 0.5 m behind it (inside d0 = 2 m): the hold, its rows relaxed to it;
    // without the standstill hold, plan Z while the pins stand still.
    let standing = plan(&request(0.0, 0.5), &mut ws);
    assert!(standing.fallback.is_none());
    assert_eq!(plan_reason(&standing, pin).as_str(), "relaxed");
    let mut no_hold = request(0.0, 0.5);
    no_hold.params.standstill_hold = false;
    let standing = plan(&no_hold, &mut ws);
    assert!(standing.fallback.is_some());
    assert_eq!(plan_reason(&standing, pin).as_str(), "standstill");
    // The solver's reasons (no request here makes clarabel fail on purpose): by their text.
    let mut failed = near.clone();
    failed.fallback =
        Some("solver status MaxIterations (with default settings: NumericalError)".into());
    assert_eq!(plan_reason(&failed, pin).as_str(), "solver");
    failed.fallback = Some("solution violates Gap at index 5 by 1.2e-3".into());
    assert_eq!(plan_reason(&failed, pin).as_str(), "solver");
    let mut relaxed = far.clone();
    relaxed.relaxed_m = 0.01;
    assert_eq!(plan_reason(&relaxed, pin).as_str(), "relaxed");
}

#[test]
fn each_shipped_scenario_has_the_kind_readme_gives_it() {
    use phantasis_runner::meaning::ScenarioKind;
    for name in SHIPPED {
        let kind = ScenarioKind::of(&common::scenario(name).nominal());
        let expected = match name {
            "occluded_intersection" => ScenarioKind::Occlusion,
            "unprotected_crossing" => ScenarioKind::Intention,
            _ => ScenarioKind::Existence,
        };
        assert_eq!(kind, expected, "{name}");
    }
    // README's table of the letters, in the words of the legends.
    let o = ScenarioKind::Occlusion;
    assert_eq!(o.plan_label(Policy::A), "A (ignores the occlusion)");
    assert_eq!(o.plan_label(Policy::B), "B (hidden car treated as real)");
    let i = ScenarioKind::Intention;
    assert_eq!(i.plan_label(Policy::A), "A (assumes the driver yields)");
    assert_eq!(i.plan_label(Policy::B), "B (always yields)");
    assert_eq!(i.plan_label(Policy::C), "C (pass or yield by P(go))");
    assert_eq!(
        ScenarioKind::Existence.suspect_label(false),
        "phantom suspect"
    );
    assert_eq!(o.suspect_label(true), "a car on the cross street");
}
