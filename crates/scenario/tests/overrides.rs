//! Overrides (`--set PATH=VALUE`): validated exactly as the file, problems named by their
//! override, every field reachable (strings and tables included), a drawn field fixed without
//! moving the other draws, and an effective text (and hash) that names them.

mod common;

use common::{line_of, valid, BASE};
use phantasis_model::Weighting;
use phantasis_scenario::{Override, Overrides, Scenario};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn set(assignments: &[&str]) -> Overrides {
    let list = assignments
        .iter()
        .map(|a| Override::assign(a).expect("PATH=VALUE"))
        .collect();
    Overrides::new(list).expect("distinct paths")
}

fn with(text: &str, assignments: &[&str]) -> Result<Scenario, Vec<String>> {
    Scenario::parse_with(text, "x.toml", &set(assignments))
        .map_err(|e| e.problems.iter().map(|p| p.to_string()).collect())
}

#[test]
fn a_bad_value_is_named_by_its_override() {
    assert_eq!(
        with(BASE, &["sensor.tp=1.3"]).expect_err("invalid"),
        ["--set sensor.tp=1.3: sensor.tp = 1.3 is outside [0, 1]"]
    );
    assert_eq!(
        with(BASE, &["sensor.tp=\"high\""]).expect_err("invalid"),
        ["--set sensor.tp=\"high\": sensor.tp has the wrong type: expected f64, found string \"high\""]
    );
    let unknown = with(BASE, &["sensor.tpp=0.5"]).expect_err("invalid");
    assert_eq!(unknown.len(), 1);
    assert!(
        unknown[0].starts_with("--set sensor.tpp=0.5: sensor.tpp is unknown"),
        "{unknown:?}"
    );
    assert_eq!(
        with(BASE, &["planner.weighting=sometimes"]).expect_err("invalid")[0]
            .split(", expected")
            .next(),
        Some("--set planner.weighting=\"sometimes\": planner.weighting = \"sometimes\" is unknown")
    );
    assert_eq!(
        with(BASE, &["objects[0].s_m=3"]).expect_err("no objects"),
        ["--set objects[0].s_m=3: objects has no element [0] (it has 0)"]
    );
}

#[test]
fn a_problem_the_override_causes_elsewhere_keeps_its_line_and_names_the_override() {
    let text = BASE.replace("[sensor]", "[ego]\ndesired_speed_mps = 12.0\n\n[sensor]");
    let problems = with(&text, &["planner.v_max=5"]).expect_err("invalid");
    let line = line_of(&text, "desired_speed_mps");
    assert_eq!(
        problems,
        [format!(
            "x.toml:{line}:1: ego.desired_speed_mps = 12 is above planner.v_max = 5 \
             (with --set planner.v_max=5)"
        )]
    );
    // A file invalid as written is reported as written, whatever the overrides.
    let broken = BASE.replace("tp = 0.9", "tp = 1.9");
    assert_eq!(
        with(&broken, &["sensor.tp=0.5"]).expect_err("invalid as written"),
        [format!(
            "x.toml:{}:1: sensor.tp = 1.9 is outside [0, 1]",
            line_of(&broken, "tp = 1.9")
        )]
    );
}

#[test]
fn any_field_is_reachable_and_reaches_the_instance() {
    let s = with(
        BASE,
        &[
            "planner.weighting=existence",
            "planner.p_confirm=0.8",
            "tracker.motion_model=cv",
            "suspect.speed={ kind = \"constant\", speed_mps = 4.0 }",
            "sensor.clutter_mean=2",
        ],
    )
    .expect("valid");
    let n = s.nominal();
    assert_eq!(n.planner.weighting, Weighting::Existence);
    assert_eq!(n.planner.p_confirm, 0.8);
    assert_eq!(n.tracker.motion_model, phantasis_model::MotionModel::Cv);
    assert_eq!(n.sensor.clutter_mean, 2.0);
    assert_eq!(
        n.objects.last().map(|o| o.speed.clone()),
        Some(phantasis_model::SpeedProfile::Constant { speed_mps: 4.0 })
    );
    // The file leaves [tracker.assumed_rates] out: it is created with the sensor's rates.
    let assumed = with(BASE, &["tracker.assumed_rates.fp=0.2", "sensor.tp=0.7"])
        .expect("valid")
        .nominal();
    assert_eq!(
        assumed.tracker.assumed_rates,
        Some(phantasis_model::DetectorRates::new(0.7, 0.2))
    );
    // The uninformative pair is refused, as in a file.
    assert_eq!(
        with(
            BASE,
            &["tracker.assumed_rates.tp=0", "tracker.assumed_rates.fp=0"]
        )
        .expect_err("uninformative"),
        [
            "--set tracker.assumed_rates.fp=0: tracker.assumed_rates.fp = 0 with \
          tracker.assumed_rates.tp = 0: a detection is impossible under both hypotheses, so \
          the existence filter cannot update"
        ]
    );
}

#[test]
fn the_effective_text_is_hashed_and_names_the_overrides() {
    let plain = valid(BASE);
    let a = with(BASE, &["sensor.tp=0.8", "planner.b_safe=4"]).expect("valid");
    let b = with(BASE, &["planner.b_safe=4", "sensor.tp=0.80"]).expect("valid");
    assert_ne!(a.content_hash(), plain.content_hash());
    // The same overrides in another order or spelling are the same scenario.
    assert_eq!(a.content_hash(), b.content_hash());
    assert_eq!(a.source_text(), b.source_text());
    assert!(a
        .source_text()
        .ends_with("# --set planner.b_safe=4\n# --set sensor.tp=0.8\n"));
    assert_eq!(
        a.overrides().assignments(),
        ["planner.b_safe=4", "sensor.tp=0.8"]
    );
    assert_eq!(a.nominal().planner.b_safe, 4.0);
    // The text reads back as a file of its own with the same instance.
    let again = valid(a.source_text());
    assert_eq!(again.nominal(), a.nominal());
    // More overrides on top of a scenario's own.
    let c = a.with(&[Override::assign("sensor.fp=0.3").expect("valid")]);
    assert_eq!(c.expect("valid").nominal().sensor.rates.fp, 0.3);
    let twice = a.with(&[Override::assign("sensor.tp=0.7").expect("valid")]);
    assert_eq!(
        twice.expect_err("overlap").to_string(),
        "--set sensor.tp=0.8: sets sensor.tp, as --set sensor.tp=0.7 does"
    );
}

#[test]
fn an_override_of_a_drawn_field_fixes_it_and_leaves_the_other_draws() {
    let text = format!(
        "{BASE}\n[random]\n\"sensor.clutter_mean\" = {{ dist = \"uniform\", min = 0.5, max = 2.0 }}\n\
         \"suspect.s_m\" = {{ dist = \"normal\", mean = 40.0, std = 5.0, min = 30.0, max = 50.0 }}\n\
         \"ego.desired_speed_mps\" = {{ dist = \"uniform\", min = 10.0, max = 12.0 }}\n"
    );
    let free = valid(&text);
    let fixed = with(&text, &["sensor.clutter_mean=1.7"]).expect("valid");
    for seed in 0..50 {
        let draw = |s: &Scenario| s.draw(&mut ChaCha8Rng::seed_from_u64(seed));
        let (f, x) = (draw(&free), draw(&fixed));
        assert_eq!(x.sensor.clutter_mean, 1.7);
        assert_eq!(
            x.objects.len(),
            f.objects.len(),
            "seed {seed}: the suspect's draw"
        );
        for ((key, a), (key_b, b)) in f.drawn.iter().zip(&x.drawn) {
            assert_eq!(key, key_b);
            let want = if key == "sensor.clutter_mean" {
                1.7
            } else {
                *a
            };
            assert_eq!(b.to_bits(), want.to_bits(), "seed {seed} {key}");
        }
        assert_eq!(f.drawn.len(), x.drawn.len());
        assert_eq!(x.initial_speed_mps, f.initial_speed_mps);
    }
    // The fixed value is checked against the other fields as a value, not as the draw.
    assert_eq!(
        with(&text, &["sensor.clutter_mean=-1"]).expect_err("invalid"),
        ["--set sensor.clutter_mean=-1: sensor.clutter_mean = -1 is outside [0, inf)"]
    );
}
