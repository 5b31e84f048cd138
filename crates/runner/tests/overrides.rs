//! An override reaches the episode: `--set sensor.tp=0.3` on a file that says `tp = 1` makes
//! the detector report a car that is always in view in 30 % of the cycles (a binomial bound
//! at about 4 standard deviations), where the file as written reports it every cycle; and a
//! planner override changes what the planner is asked.

mod common;

use phantasis_runner::model::{Origin, Policy};
use phantasis_runner::planner::Workspace;
use phantasis_runner::scenario::{Override, Overrides, Scenario};
use phantasis_runner::{drive, Driver};

fn with(assignments: &[&str]) -> Scenario {
    let list = assignments
        .iter()
        .map(|a| Override::assign(a).expect("PATH=VALUE"))
        .collect();
    let overrides = Overrides::new(list).expect("distinct");
    // The car's rear is 54.4 m ahead of the ego's front at t = 0; at 10 m/s the ego stays
    // 14 m short of it through the 4 s, so it is in range and in view at every cycle.
    let text = common::stopped_car(60.0, 1.0, 1.0, "");
    Scenario::parse_with(&text, "in_view.toml", &overrides).expect("valid")
}

/// Detections of the car over the cycles of `seeds` free drives: (detected, cycles).
fn measured(s: &Scenario, seeds: u64) -> (u64, u64) {
    let (mut hits, mut cycles) = (0, 0);
    for seed in 0..seeds {
        let (_, record) = drive(s, Driver::Free, seed, &mut Workspace::new()).expect("runs");
        for r in &record.sensor {
            cycles += 1;
            hits += u64::from(r.detections.iter().any(|d| d.origin == Origin::Real(1)));
        }
    }
    (hits, cycles)
}

#[test]
fn an_overridden_true_positive_rate_is_the_detectors_measured_rate() {
    let (hits, cycles) = measured(&with(&[]), 20);
    assert_eq!((hits, cycles), (20 * 41, 20 * 41));
    let (hits, cycles) = measured(&with(&["sensor.tp=0.3"]), 60);
    let n = cycles as f64;
    let rate = hits as f64 / n;
    let sd = (0.3 * 0.7 / n).sqrt();
    assert!(
        (rate - 0.3).abs() < 4.0 * sd,
        "measured {rate} over {cycles} cycles"
    );
}

#[test]
fn a_planner_override_reaches_the_plan_requests() {
    let s = with(&["planner.b_safe=4.5", "planner.weighting=existence"]);
    let (instance, record) =
        drive(&s, Driver::Planner(Policy::C), 1, &mut Workspace::new()).expect("runs");
    assert_eq!(instance.planner.b_safe, 4.5);
    assert_eq!(
        instance.planner.weighting,
        phantasis_runner::model::Weighting::Existence
    );
    // Plan C's weights are the plain existence weights w_B = p of the car's track.
    let weighted: Vec<_> = record
        .plans
        .iter()
        .filter_map(|p| Some((p.result.weights?, p.objects.first()?.existence)))
        .collect();
    assert!(!weighted.is_empty());
    for (w, p) in weighted {
        assert!((w.b - p).abs() < 1e-12, "w_B {} vs existence {p}", w.b);
    }
}

#[test]
fn a_log_names_the_effective_scenario_and_the_flags_that_reproduce_it() {
    let plain = with(&[]);
    let s = with(&["planner.b_safe=4.5", "sensor.fp=0.4"]);
    let (instance, record) =
        drive(&s, Driver::Planner(Policy::B), 2, &mut Workspace::new()).expect("runs");
    let meta = phantasis_runner::logging::metadata(
        phantasis_runner::logging::RunId {
            scenario: &s,
            seed: 2,
            code_version: "0.0.0 (test)",
        },
        &instance,
        &record,
    );
    let get = |key: &str| meta.entries.get(key).cloned().unwrap_or_default();
    assert_eq!(get("scenario_hash"), s.content_hash());
    assert_ne!(get("scenario_hash"), plain.content_hash());
    assert_eq!(
        get("reproduce"),
        "phantasis run in_view.toml --plan B --seed 2 --set 'planner.b_safe=4.5' --set \
         'sensor.fp=0.4'"
    );
    assert!(get("planner_settings").contains("\"b_safe\":4.5"));
    assert_eq!(get("code_version"), "0.0.0 (test)");
}
