//! Each kind of problem, with its exact message and position.

mod common;

use common::{edit, line_of, problems, valid, BASE};

#[test]
fn the_base_file_is_valid() {
    assert!(problems(BASE).is_empty());
}

#[test]
fn unknown_field_names_the_field_at_its_key() {
    let text = edit("fp = 0.6\n", "fp = 0.6\ntpp = 1.0\n");
    let line = line_of(&text, "tpp");
    assert_eq!(
        problems(&text),
        [format!(
            "x.toml:{line}:1: sensor.tpp is unknown, expected one of `cycle_s`, `range_m`, \
             `half_angle_deg`, `tp`, `fp`, `tn`, `fn`, `clutter_mean`, `pos_noise_m`, `vel_noise_mps`"
        )]
    );
}

#[test]
fn unknown_field_inside_a_tagged_enum_points_at_the_key() {
    let text = edit(
        r#"speed = { kind = "stopped" }"#,
        r#"speed = { kind = "brake", speed_mps = 3.0, at_s = 1.0, decel = 2.0 }"#,
    );
    let line = line_of(&text, "decel = 2.0");
    let col = text.lines().nth(line - 1).unwrap().find("decel").unwrap() + 1;
    assert_eq!(
        problems(&text),
        [format!(
            "x.toml:{line}:{col}: suspect.speed.decel is unknown, expected one of `speed_mps`, `at_s`, `decel_mps2`"
        )]
    );
}

#[test]
fn unknown_variant_names_the_kind() {
    let text = edit(
        r#"speed = { kind = "stopped" }"#,
        r#"speed = { kind = "crawl" }"#,
    );
    let line = line_of(&text, "crawl");
    let col = text
        .lines()
        .nth(line - 1)
        .unwrap()
        .find("\"crawl\"")
        .unwrap()
        + 1;
    assert_eq!(
        problems(&text),
        [format!(
            "x.toml:{line}:{col}: suspect.speed.kind = \"crawl\" is unknown, expected one of `stopped`, `constant`, `brake`"
        )]
    );
}

#[test]
fn unknown_table_is_reported() {
    let text = format!("{BASE}\n[sensors]\ntp = 1.0\n");
    let line = line_of(&text, "[sensors]");
    let got = problems(&text);
    assert_eq!(got.len(), 1);
    assert!(
        got[0].starts_with(&format!(
            "x.toml:{line}:1: sensors is unknown, expected one of `name`, "
        )),
        "{got:?}"
    );
}

#[test]
fn wrong_type_names_the_field_at_its_value() {
    let text = edit("tp = 0.9", "tp = \"high\"");
    let line = line_of(&text, "high");
    assert_eq!(
        problems(&text),
        [format!(
            "x.toml:{line}:6: sensor.tp has the wrong type: expected f64, found string \"high\""
        )]
    );
}

#[test]
fn missing_field_and_missing_suspect() {
    let text = edit("width_m = 1.8\n", "");
    let line = line_of(&text, "[suspect]");
    assert_eq!(
        problems(&text),
        [format!("x.toml:{line}:1: suspect.width_m is missing")]
    );

    let cut = BASE.find("[suspect]").unwrap();
    assert_eq!(
        problems(&BASE[..cut]),
        ["x.toml: suspect is missing: every scenario names its one uncertain object in [suspect]"]
    );
}

#[test]
fn out_of_range_in_the_documented_form() {
    let text = edit("tp = 0.9", "tp = 1.3");
    let line = line_of(&text, "tp = 1.3");
    assert_eq!(
        problems(&text),
        [format!(
            "x.toml:{line}:1: sensor.tp = 1.3 is outside [0, 1]"
        )]
    );

    let text = edit("length_m = 4.5", "length_m = -4.5");
    let line = line_of(&text, "length_m = -4.5");
    assert_eq!(
        problems(&text),
        [format!(
            "x.toml:{line}:1: suspect.length_m = -4.5 is outside (0, inf)"
        )]
    );

    let text = edit("s_m = 40.0", "s_m = nan");
    let line = line_of(&text, "s_m = nan");
    assert_eq!(
        problems(&text),
        [format!(
            "x.toml:{line}:1: suspect.s_m = NaN is not a finite number"
        )]
    );
}

#[test]
fn inconsistent_rates_tn_vs_fp_and_fn_vs_tp() {
    let text = edit("fp = 0.6\n", "fp = 0.6\ntn = 0.5\nfn = 0.2\n");
    let (tn, fn_) = (line_of(&text, "tn = 0.5"), line_of(&text, "fn = 0.2"));
    assert_eq!(
        problems(&text),
        [
            format!("x.toml:{tn}:1: sensor.tn = 0.5 disagrees with 1 - sensor.fp = 0.4"),
            format!("x.toml:{fn_}:1: sensor.fn = 0.2 disagrees with 1 - sensor.tp = 0.1"),
        ]
    );
    // Within 1e-9 they agree.
    let text = edit("fp = 0.6\n", "fp = 0.6\ntn = 0.4000000005\nfn = 0.1\n");
    assert!(problems(&text).is_empty());
    // The assumed rates of the tracker are checked the same way.
    let text = format!("{BASE}\n[tracker.assumed_rates]\ntp = 0.8\nfp = 0.3\ntn = 0.6\n");
    let tn = line_of(&text, "tn = 0.6");
    assert_eq!(
        problems(&text),
        [format!("x.toml:{tn}:1: tracker.assumed_rates.tn = 0.6 disagrees with 1 - tracker.assumed_rates.fp = 0.7")]
    );
}

#[test]
fn steps_that_do_not_divide() {
    // dt = 30 ms does not divide the 100 ms cycle.
    let text = format!("{BASE}\n[episode]\ndt_s = 0.03\n");
    let line = line_of(&text, "dt_s");
    assert_eq!(
        problems(&text),
        [format!(
            "x.toml:{line}:1: episode.dt_s = 0.03 does not divide sensor.cycle_s = 0.1"
        )]
    );

    // A 100 ms cycle does not divide the replanning period 3 · 50 ms = 150 ms (12 s is 80
    // such periods, so the duration is fine).
    let text =
        edit("fp = 0.6\n", "fp = 0.6\ncycle_s = 0.1\n") + "\n[planner]\nts = 0.05\npin = 3\n";
    let line = line_of(&text, "cycle_s");
    assert_eq!(
        problems(&text),
        [format!(
            "x.toml:{line}:1: sensor.cycle_s = 0.1 does not divide the replanning period planner.pin · planner.ts = 0.15 s"
        )]
    );

    // The duration must be a whole number of replanning periods (200 ms).
    let text = format!("{BASE}\n[episode]\nduration_s = 12.1\n");
    let line = line_of(&text, "duration_s = 12.1");
    assert_eq!(
        problems(&text),
        [format!("x.toml:{line}:1: episode.duration_s = 12.1 is not a multiple of the replanning period planner.pin · planner.ts = 0.2 s")]
    );

    // Steps are whole microseconds.
    let text = format!("{BASE}\n[episode]\ndt_s = 0.0000005\n");
    let line = line_of(&text, "dt_s");
    assert_eq!(
        problems(&text),
        [format!(
            "x.toml:{line}:1: episode.dt_s = 0.0000005 is not a whole number of microseconds"
        )]
    );

    // Steps of less than a microsecond, and a replanning period beyond the clock.
    let text = format!("{BASE}\n[episode]\ndt_s = 1e-12\n");
    let line = line_of(&text, "dt_s");
    assert_eq!(
        problems(&text),
        [format!(
            "x.toml:{line}:1: episode.dt_s = 0.000000000001 is shorter than one microsecond"
        )]
    );
    let text = format!("{BASE}\n[planner]\npin = 9223372036854775807\n");
    let (header, line) = (line_of(&text, "[planner]"), line_of(&text, "pin ="));
    assert_eq!(
        problems(&text),
        [
            // planner.n is left to its default: located at its table.
            format!("x.toml:{header}:1: planner.n = 60 is below 2 · planner.pin + 4 = 9223372036854775807"),
            format!("x.toml:{line}:1: planner.pin = 9223372036854775807 makes the replanning period planner.pin · planner.ts too long"),
        ]
    );

    // n >= 2P + 4.
    let text = format!("{BASE}\n[planner]\nn = 7\n");
    let line = line_of(&text, "n = 7");
    assert_eq!(
        problems(&text),
        [format!(
            "x.toml:{line}:1: planner.n = 7 is below 2 · planner.pin + 4 = 8"
        )]
    );
}

#[test]
fn v_ref_that_disagrees_names_both_fields() {
    let text = format!("{BASE}\n[ego]\ndesired_speed_mps = 10.0\n\n[planner]\nv_ref = 12.0\n");
    let line = line_of(&text, "v_ref");
    assert_eq!(
        problems(&text),
        [format!(
            "x.toml:{line}:1: planner.v_ref = 12 disagrees with ego.desired_speed_mps = 10 \
             (planner.v_ref follows the desired speed; leave it out)"
        )]
    );
    // An agreeing v_ref is accepted and the planner gets the desired speed.
    let s = valid(&format!(
        "{BASE}\n[ego]\ndesired_speed_mps = 10.0\n\n[planner]\nv_ref = 10.0\n"
    ));
    assert_eq!(s.nominal().planner.v_ref, 10.0);
}

#[test]
fn random_key_naming_no_field() {
    let text = format!(
        "{BASE}\n[random]\n\"sensor.tpp\" = {{ dist = \"uniform\", min = 0.5, max = 0.9 }}\n"
    );
    let line = line_of(&text, "sensor.tpp");
    assert_eq!(
        problems(&text),
        [format!("x.toml:{line}:1: random.\"sensor.tpp\" names no number of the file (`sensor.tpp` is not a field)")]
    );
    // A number of an object that does not exist.
    let text = format!(
        "{BASE}\n[random]\n\"objects[0].s_m\" = {{ dist = \"uniform\", min = 1, max = 2 }}\n"
    );
    assert_eq!(problems(&text).len(), 1);
}

#[test]
fn random_entries_that_cannot_be_drawn() {
    let text = format!(
        "{BASE}\n[random]\n\"planner.ts\" = {{ dist = \"choice\", values = [0.1, 0.2] }}\n"
    );
    let line = line_of(&text, "planner.ts");
    assert_eq!(
        problems(&text),
        [format!("x.toml:{line}:1: random.\"planner.ts\" cannot be drawn: planner.ts fixes the time grid")]
    );
    let text = edit("fp = 0.6\n", "fp = 0.6\ntn = 0.4\n")
        + "\n[random]\n\"sensor.fp\" = { dist = \"uniform\", min = 0.5, max = 0.7 }\n";
    let line = line_of(&text, "\"sensor.fp\"");
    assert_eq!(
        problems(&text),
        [format!("x.toml:{line}:1: random.\"sensor.fp\" cannot be drawn: sensor.fp is tied to sensor.tn, which the file gives")]
    );
}

#[test]
fn bad_distribution_supports() {
    let text = format!(
        "{BASE}\n[random]\n\
         \"sensor.tp\" = {{ dist = \"uniform\", min = 0.5, max = 1.2 }}\n\
         \"suspect.length_m\" = {{ dist = \"bernoulli\", p = 0.5 }}\n\
         \"suspect.s_m\" = {{ dist = \"uniform\", min = 50, max = 40 }}\n\
         \"suspect.d_m\" = {{ dist = \"normal\", mean = 0, std = 1 }}\n\
         \"suspect.width_m\" = {{ dist = \"choice\", values = [] }}\n\
         \"planner.risk_iterations\" = {{ dist = \"uniform\", min = 1, max = 4 }}\n\
         \"suspect.appear_s\" = {{ dist = \"normal\", mean = 0, std = 1, min = 5, max = 6 }}\n"
    );
    let at = |needle: &str| line_of(&text, needle);
    assert_eq!(
        problems(&text),
        [
            format!("x.toml:{}:1: random.\"sensor.tp\" = uniform [0.5, 1.2] can draw 1.2, outside [0, 1], the range of sensor.tp", at("\"sensor.tp\"")),
            format!("x.toml:{}:1: random.\"suspect.length_m\" = bernoulli (p 0.5) can draw 0, outside (0, inf), the range of suspect.length_m", at("suspect.length_m")),
            format!("x.toml:{}:1: random.\"suspect.s_m\" = uniform [50, 40] has min = 50 above max = 40", at("suspect.s_m")),
            format!("x.toml:{}:1: random.\"suspect.d_m\" is not a valid distribution: missing field `min`", at("suspect.d_m")),
            format!("x.toml:{}:1: random.\"suspect.width_m\" = choice [] has no values to choose from", at("suspect.width_m")),
            format!(
                "x.toml:{}:1: random.\"planner.risk_iterations\" = uniform [1, 4] can draw a fraction, but \
                 planner.risk_iterations is a whole number (use choice of whole numbers or bernoulli)",
                at("risk_iterations")
            ),
            // Φ(6) - Φ(5) = 2.87e-7 of the mass is inside the clip bounds.
            format!(
                "x.toml:{}:1: random.\"suspect.appear_s\" = normal (mean 0, std 1) clipped to [5, 6] keeps only \
                 2.857e-7 of its probability inside [5, 6] (at least 0.001 is needed)",
                at("appear_s")
            ),
        ]
    );
}

#[test]
fn interval_checks_use_the_whole_support() {
    // Initial speed may be drawn above the planner's speed limit (16.7 m/s).
    let text = format!("{BASE}\n[random]\n\"ego.initial_speed_mps\" = {{ dist = \"uniform\", min = 10, max = 18 }}\n");
    assert_eq!(
        problems(&text),
        ["x.toml: ego.initial_speed_mps can be drawn up to 18, above planner.v_max = 16.7"]
    );
    let text = format!("{BASE}\n[random]\n\"ego.initial_speed_mps\" = {{ dist = \"uniform\", min = 10, max = 16.7 }}\n");
    assert!(problems(&text).is_empty());
}

#[test]
fn duplicate_ids_and_short_roads() {
    let object = "\n[[objects]]\nid = 1\ns_m = 60.0\nd_m = 3.5\nlength_m = 4.5\nwidth_m = 1.8\n\
                  speed = { kind = \"stopped\" }\nlateral = { kind = \"keep\" }\n";
    let text =
        format!("{BASE}{object}\n[road]\npath = {{ kind = \"straight\", length_m = 150.0 }}\n");
    let (suspect_id, road) = (line_of(&text, "id = 1"), line_of(&text, "path = "));
    let col = text
        .lines()
        .nth(road - 1)
        .unwrap()
        .find("length_m")
        .unwrap()
        + 1;
    assert_eq!(
        problems(&text),
        [
            format!("x.toml:{suspect_id}:1: suspect.id = 1 is already used by objects[0].id"),
            format!(
                "x.toml:{road}:{col}: road.path.length_m = 150 m is shorter than planner.v_max · episode.duration_s = 200.4 m, \
                 the farthest the ego can drive"
            ),
        ]
    );
}

#[test]
fn a_file_with_two_problems_reports_both() {
    // A wrong type in one table does not hide a range problem in another.
    let text = edit("tp = 0.9", "tp = \"high\"") + "\n[planner]\np_confirm = 1.5\n";
    let (tp, pc) = (line_of(&text, "high"), line_of(&text, "p_confirm"));
    assert_eq!(
        problems(&text),
        [
            format!(
                "x.toml:{tp}:6: sensor.tp has the wrong type: expected f64, found string \"high\""
            ),
            format!("x.toml:{pc}:1: planner.p_confirm = 1.5 is outside (0, 1]"),
        ]
    );
    // Two range problems in one table.
    let text = edit("tp = 0.9\nfp = 0.6", "tp = -0.1\nfp = 2.0");
    assert_eq!(problems(&text).len(), 2);
}

#[test]
fn syntax_errors_give_a_position() {
    let text = edit("tp = 0.9", "tp = = 0.9");
    let line = line_of(&text, "tp = =");
    let got = problems(&text);
    assert_eq!(got.len(), 1);
    assert!(
        got[0].starts_with(&format!("x.toml:{line}:6: is not valid TOML: ")),
        "{got:?}"
    );
}

#[test]
fn a_random_key_given_twice() {
    let text = format!(
        "{BASE}\n[random]\n\"sensor.clutter_mean\" = {{ dist = \"uniform\", min = 0, max = 1 }}\n\
         sensor.clutter_mean = {{ dist = \"uniform\", min = 1, max = 2 }}\n"
    );
    let line = line_of(&text, "sensor.clutter_mean = ");
    assert_eq!(
        problems(&text),
        [format!(
            "x.toml:{line}:8: random.\"sensor.clutter_mean\" is given twice"
        )]
    );
}

#[test]
fn occluder_and_crossing_lane_numbers_are_checked_with_their_position() {
    let text = format!(
        "{BASE}\n[[occluders]]\ns_m = 40.0\nd_m = 8.0\nlength_m = -2.0\nwidth_m = 5.0\n\n\
         [[crossings]]\nid = 1\ns_m = 60.0\nwidth_m = 3.5\nfrom = \"up\"\nspeed_limit_mps = 13.9\n"
    );
    let length = line_of(&text, "length_m = -2.0");
    let from = line_of(&text, "from = \"up\"");
    let got = problems(&text);
    assert_eq!(got.len(), 2, "{got:?}");
    assert!(
        got.iter().any(|p| p.starts_with(&format!(
            "x.toml:{length}:1: occluders[0].length_m = -2 is outside"
        ))),
        "{got:?}"
    );
    assert!(
        got.iter().any(|p| p.starts_with(&format!("x.toml:{from}:"))
            && p.contains("crossings[0].from = \"up\" is unknown")),
        "{got:?}"
    );
}
