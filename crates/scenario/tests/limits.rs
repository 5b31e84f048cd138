//! What every run would refuse or could not finish is refused when the file is checked:
//! the limits of the resource budget (`phantasis_model::limits`) and the geometry a run
//! needs (a path the ego can follow, a start that is not a collision), each naming its
//! field with its line.

mod common;

use common::{edit, line_of, problems};
use phantasis_model::limits::{MAX_ACTORS, MAX_EPISODE_STEPS, MAX_OBJECT_STEPS};

/// The one problem of `text`, which must contain `needle` at the line of `at`.
fn only_problem(text: &str, at: &str, needle: &str) -> String {
    let found = problems(text);
    assert_eq!(found.len(), 1, "{found:?}");
    let line = line_of(text, at);
    assert!(
        found[0].starts_with(&format!("x.toml:{line}:")),
        "{found:?} not at line {line}"
    );
    assert!(found[0].contains(needle), "{found:?}");
    found[0].clone()
}

#[test]
fn an_arc_of_more_than_a_full_turn_is_refused() {
    let text = edit(
        "[suspect]",
        "[road]\npath = { kind = \"arc\", curvature_1pm = 0.02, length_m = 400.0 }\n\n[suspect]",
    );
    let p = only_problem(&text, "curvature_1pm", "road.path.curvature_1pm = 0.02");
    assert!(p.contains("turns 8 rad"), "{p}");
    // Just below 2π over 400 m it is a valid arc (and steerable: 0.0157 1/m).
    let k = (std::f64::consts::TAU - 1e-6) / 400.0;
    let text = edit(
        "[suspect]",
        &format!("[road]\npath = {{ kind = \"arc\", curvature_1pm = {k}, length_m = 400.0 }}\n\n[suspect]"),
    );
    assert!(problems(&text).is_empty(), "{:?}", problems(&text));
}

#[test]
fn an_arc_tighter_than_the_vehicle_steers_is_refused() {
    // tan(0.6) / 2.7 = 0.2527 1/m with the default vehicle.
    let limit = 0.6f64.tan() / 2.7;
    let path = |k: f64| {
        edit(
            "[suspect]",
            &format!("[road]\npath = {{ kind = \"arc\", curvature_1pm = {k}, length_m = 20.0 }}\n[episode]\nduration_s = 1.0\n\n[suspect]"),
        )
    };
    let shorter = |t: &str| {
        problems(t)
            .into_iter()
            .filter(|p| !p.contains("shorter"))
            .collect::<Vec<_>>()
    };
    assert!(shorter(&path(limit * 0.999)).is_empty());
    let found = shorter(&path(limit * 1.001));
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        found[0].contains("above the curvature the vehicle can steer"),
        "{found:?}"
    );
}

#[test]
fn a_polyline_that_doubles_back_is_refused_at_its_point() {
    let text = edit(
        "[suspect]",
        "[road]\npath = { kind = \"polyline\", points = [[0,0],[60,0],[-200,0.001]] }\n\n[suspect]",
    );
    let found = problems(&text);
    assert!(
        found
            .iter()
            .any(|p| p.contains("road.path.points[1] turns the path by 180°")),
        "{found:?}"
    );
    // A corner of 89° is followed; one of 90° is a cusp (the turn at [60, 0] toward
    // (60 + cos θ, sin θ) · 600 m).
    for (deg, refused) in [(89.0f64, false), (90.0, true)] {
        let (x, y) = (
            60.0 + 600.0 * deg.to_radians().cos(),
            600.0 * deg.to_radians().sin(),
        );
        let text = edit(
            "[suspect]",
            &format!("[road]\npath = {{ kind = \"polyline\", points = [[0,0],[60,0],[{x},{y}]] }}\n\n[suspect]"),
        );
        let cusp = problems(&text).iter().any(|p| p.contains("(a cusp)"));
        assert_eq!(cusp, refused, "{deg}°: {:?}", problems(&text));
    }
}

#[test]
fn an_object_overlapping_the_ego_at_the_start_is_refused() {
    // The ego spans [3.6 - 4.5, 3.6] m along the path; the suspect is 4.5 m long, so it
    // touches the ego's front bumper with its centre at 3.6 + 2.25 = 5.85 m.
    let at = |s: &str| edit("s_m = 40.0", &format!("s_m = {s}"));
    let p = only_problem(
        &at("5.85"),
        "s_m =",
        "suspect.s_m overlaps the ego at t = 0",
    );
    assert!(
        p.contains("3.6 to 8.1 m along the path and the ego -0.9 to 3.6 m"),
        "{p}"
    );
    assert!(problems(&at("5.86")).is_empty());
    // Behind the ego: its rear is at -0.9 m, the suspect's front at s + 2.25.
    assert_eq!(problems(&at("-3.15")).len(), 1);
    assert!(problems(&at("-3.16")).is_empty());
    // Beside the ego, touching: half widths 0.9 + 0.9.
    let beside = edit("d_m = 0.0", "d_m = 1.8").replacen("s_m = 40.0", "s_m = 2.0", 1);
    assert_eq!(problems(&beside).len(), 1);
    let apart = edit("d_m = 0.0", "d_m = 1.81").replacen("s_m = 40.0", "s_m = 2.0", 1);
    assert!(problems(&apart).is_empty());
    // One that appears later is not there at t = 0.
    let later = at("2.0").replacen("lateral", "appear_s = 0.5\nlateral", 1);
    assert!(problems(&later).is_empty(), "{:?}", problems(&later));
    // A drawn position counts with its whole support.
    let drawn = format!(
        "{}\n[random]\n\"suspect.s_m\" = {{ dist = \"uniform\", min = 5.0, max = 40.0 }}\n",
        common::BASE
    );
    let p = problems(&drawn);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(p[0].contains("suspect.s_m can overlap the ego"), "{p:?}");
}

#[test]
fn episodes_beyond_the_budget_are_refused_naming_the_duration() {
    // 1e6 s at 0.01 s is 1e8 steps, a hundred times the step limit.
    let text = edit("[sensor]", "[episode]\nduration_s = 1000000.0\n\n[road]\npath = { kind = \"straight\", length_m = 1e6 }\n\n[sensor]");
    let found = problems(&text);
    assert!(
        found.iter().any(|p| p.contains(
            "episode.duration_s = 1000000 s at episode.dt_s = 0.01 s makes 100000000 vehicle steps"
        )),
        "{found:?}"
    );
    // At the limit (1e6 steps = 10 000 s) with no object besides the suspect: 2e6 object
    // steps, within the budget.
    let steps_ok = edit("[sensor]", &format!("[episode]\nduration_s = {}\n\n[road]\npath = {{ kind = \"straight\", length_m = 1e6 }}\n\n[sensor]", MAX_EPISODE_STEPS as f64 / 100.0));
    assert!(
        problems(&steps_ok)
            .iter()
            .all(|p| !p.contains("vehicle steps")),
        "{:?}",
        problems(&steps_ok)
    );
    // The default 12 s (1200 steps) with 10 000 objects: refused for its object steps and
    // its object count.
    let mut many = common::BASE.to_string();
    for i in 0..10_000 {
        many.push_str(&format!("\n[[objects]]\nid = {}\ns_m = {}\nd_m = 8.0\nlength_m = 1.0\nwidth_m = 1.0\nspeed = {{ kind = \"stopped\" }}\nlateral = {{ kind = \"keep\" }}\n", i + 10, 100 + i));
    }
    let found = problems(&many);
    assert!(
        found.iter().any(|p| p.contains(&format!(
            "objects has 10000 entries, above the limit of {MAX_ACTORS}"
        ))),
        "{:?}",
        &found[..2.min(found.len())]
    );
    assert!(
        found.iter().any(|p| p.contains("episode.duration_s")
            && p.contains(&format!("above the limit of {MAX_OBJECT_STEPS}"))),
        "{:?}",
        &found[..2.min(found.len())]
    );
}

#[test]
fn positions_speeds_and_planner_steps_beyond_their_limits_are_refused() {
    let cases = [
        (
            "[sensor]",
            "[road]\npath = { kind = \"straight\", length_m = 1e8 }\n\n[sensor]",
            "road.path.length_m = 100000000 m, beyond the limit of 1000000 m",
        ),
        (
            "[sensor]",
            "[planner]\nts = 1e-300\n\n[sensor]",
            "planner.ts",
        ),
        (
            "[sensor]",
            "[planner]\nn = 100000\n\n[sensor]",
            "planner.n = 100000 is above the limit of 1000 horizon steps",
        ),
        (
            "speed = { kind = \"stopped\" }",
            "speed = { kind = \"constant\", speed_mps = 1e9 }",
            "suspect.speed.speed_mps = 1000000000 m/s, beyond the limit of 100 m/s",
        ),
    ];
    for (from, to, needle) in cases {
        let found = problems(&edit(from, to));
        assert!(
            found.iter().any(|p| p.contains(needle)),
            "{needle}: {found:?}"
        );
    }
}
