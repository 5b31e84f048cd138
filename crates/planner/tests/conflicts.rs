//! Pass and yield at a crossing conflict (Taş, Hauser & Stiller 2018): each maneuver's rows
//! against hand-computed deadlines and windows, the selection rule of plan C, plan B's
//! yielding, the committed ego that clears, the JSON of the conflict, and the certified
//! solve against clarabel alone on these problems.

use phantasis_model::{
    CrossingConflict, DetectorRates, Maneuver, ObjectKind, ObjectPrediction, PlanRequest,
    PlanResult, PlannerParams, Policy,
};
use phantasis_planner::{plan, validate, PlanError, SolvePath, Workspace};

/// A conflict zone [`start`, `start` + 3.5] m; the vehicle `distance` m from the ego lane at
/// `speed` m/s toward it, known exactly (standard deviations 0); ego 4.5 m long.
fn conflict(start: f64, distance: f64, speed: f64, p_go: f64) -> CrossingConflict {
    CrossingConflict {
        object: 7,
        zone_start: start,
        zone_end: start + 3.5,
        ego_length: 4.5,
        distance,
        distance_std: 0.0,
        exit_distance: 8.0,
        speed,
        speed_std: 0.0,
        p_go,
        h_max_nats: 0.5,
        yield_decel: 3.0,
    }
}

/// The ego at 10 m/s, pins 0, 1, 2 m (`s_P = 2` m at `t_P = 0.2` s), the default grid
/// (`ts` 0.1 s, `n` 60, `P` 2, `a_max` 3 m/s², `v_max` 16.7 m/s, margin 1 s), no objects.
fn request(policy: Policy, crossing: Option<CrossingConflict>) -> PlanRequest {
    PlanRequest {
        params: PlannerParams::default(),
        detector: DetectorRates::new(0.9, 0.1),
        policy,
        pinned: vec![0.0, 1.0, 2.0],
        objects: Vec::new(),
        confirmed: Vec::new(),
        crossing,
    }
}

fn solve(request: &PlanRequest) -> PlanResult {
    plan(request, &mut Workspace::new()).expect("valid request")
}

/// Positions of the fastest motion from the pins at `a_max` 3 m/s² up to `v_max` 16.7 m/s:
/// `v_k = min(10 + 0.3 (k - 1), 16.7)` for `k >= 2` (the pinned `v_0 = v_1 = 10`), so
/// `s_i = 2 + 0.1 Σ_{k=2}^{i-1} v_k`.
fn fastest(i: usize) -> f64 {
    2.0 + (2..i)
        .map(|k| (10.0 + 0.3 * (k as f64 - 1.0)).min(16.7) * 0.1)
        .sum::<f64>()
}

#[test]
fn a_pass_plan_that_cannot_clear_the_zone_in_time_is_infeasible() {
    // Zone [9, 12.5]: the rear is past at s = 17 m. The fastest motion gets there at index
    // 15 (t = 1.5 s): 10·13 + 0.3·91 = 157.3 ≥ 150 dm of travel, and not at 14 (143.4).
    assert!(fastest(15) >= 17.0 && fastest(14) < 17.0);
    // Yielding is out too: even the full brake at 8 m/s² stops at 2 + 10²/16 = 8.25 m,
    // beyond the stop point 9 - d0 = 7 m by more than noise_tol; but the ego is not
    // committed (8.25 <= 9), so nothing excuses a missed deadline.
    // A vehicle 24.5 m out at 10 m/s arrives at 2.45 s: the deadline 2.45 - 1 = 1.45 s is
    // index 14, one short of 15. No maneuver: plan Z, its reason naming both.
    let late = solve(&request(Policy::C, Some(conflict(9.0, 24.5, 10.0, 1.0))));
    assert_eq!(late.policy, Policy::Z);
    let reason = late.fallback.expect("a reason");
    assert!(
        reason.contains("cannot clear the conflict zone in time")
            && reason.contains("Pass(7) at index 14"),
        "{reason}"
    );
    assert!(reason.contains("yield: infeasible"), "{reason}");
    // 26.5 m out, 2.65 s: the deadline 1.65 s is index 16; it passes and is clear there.
    let early = solve(&request(Policy::C, Some(conflict(9.0, 26.5, 10.0, 1.0))));
    assert_eq!(early.maneuver, Some(Maneuver::Pass));
    assert_eq!(early.branches.len(), 1);
    assert!(
        early.branches[0].s[16] >= 17.0 - 1e-6,
        "{}",
        early.branches[0].s[16]
    );
    // Plan B passes too where it cannot yield.
    let b = solve(&request(Policy::B, Some(conflict(9.0, 26.5, 10.0, 1.0))));
    assert_eq!(b.maneuver, Some(Maneuver::Pass));
}

#[test]
fn a_yield_plan_stops_before_the_zone_while_the_vehicle_can_be_in_it() {
    // Zone [30, 33.5]; the vehicle 20 m out at 10 m/s arrives at 2 s and has left after
    // (20 + 8)/10 = 2.8 s; with the 1 s margin the ego stays before 30 - d0 = 28 m from
    // index 20 to index 38, and its gap rows keep s_i + 1 s · v_i <= 28 m there.
    let b = solve(&request(Policy::B, Some(conflict(30.0, 20.0, 10.0, 0.5))));
    assert_eq!((b.policy, b.maneuver), (Policy::B, Some(Maneuver::Yield)));
    let s = &b.branches[0].s;
    for i in 20..=38 {
        let v = (s[i + 1] - s[i]) / 0.1;
        assert!(s[i] + v <= 28.0 + 1e-6, "index {i}: {} + {v}", s[i]);
    }
    // It is before the zone until the vehicle's exit, and goes on afterwards.
    assert!(s[38] <= 28.0 + 1e-6, "{}", s[38]);
    assert!(s[59] > 30.0, "{}", s[59]);
    // Without the conflict (plan A ignores the vehicle) the ego would be in the zone then.
    let a = solve(&request(Policy::A, Some(conflict(30.0, 20.0, 10.0, 0.5))));
    assert_eq!(a.maneuver, None);
    assert!(a.branches[0].s[28] > 30.0, "{}", a.branches[0].s[28]);
    // A vehicle predicted standing (speed 0, std 0) never arrives: nothing to yield to.
    let standing = solve(&request(Policy::B, Some(conflict(30.0, 20.0, 0.0, 0.5))));
    let free = solve(&request(Policy::B, None));
    assert_eq!(standing.branches[0].s, free.branches[0].s);
}

#[test]
fn plan_c_postpones_while_uncertain_and_then_follows_the_likely_intention() {
    // Zone [30, 33.5], clear at 38 m: the fastest motion is there at index 28
    // (295.9 + 4·16.7 = 362.7 ≥ 360 dm; 346 at index 27).
    assert!(fastest(28) >= 38.0 && fastest(27) < 38.0);
    // 50 m out at 10 m/s: arrival 5 s, deadline 4 s (index 40), exit 5.8 s, window from
    // index 50 to the horizon's end (6.8 s is beyond it). Both maneuvers are possible from
    // one shared segment.
    let undecided = solve(&request(Policy::C, Some(conflict(30.0, 50.0, 10.0, 0.5))));
    assert_eq!(undecided.maneuver, Some(Maneuver::Undecided));
    let names: Vec<&str> = undecided.branches.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["A", "B"]);
    let w = undecided.weights.expect("weights");
    assert_eq!((w.a, w.b), (0.5, 0.5));
    let (pass, yield_) = (&undecided.branches[0].s, &undecided.branches[1].s);
    assert_eq!(pass[..=4], yield_[..=4], "one shared segment");
    assert!(pass[40] >= 38.0 - 1e-6, "{}", pass[40]);
    assert!(yield_[50..].iter().all(|&s| s <= 28.0 + 1e-6));
    // p_go = 0.1 (H = 0.325 nats < 0.5): it likely yields, and at 10 m/s it can stop within
    // 10²/6 = 16.7 m < 50 m: it never arrives, the ego passes freely (the plan without it).
    let yields = solve(&request(Policy::C, Some(conflict(30.0, 50.0, 10.0, 0.1))));
    let free = solve(&request(Policy::C, None));
    assert_eq!(yields.maneuver, Some(Maneuver::Pass));
    assert_eq!(yields.branches[0].s, free.branches[0].s);
    // p_go = 0.9 and 40 m out: it likely goes, arriving at 4 s; passing before it is the
    // cheaper maneuver, its deadline 3 s (index 30) binding: without it the ego would be at
    // 35 m there.
    let goes = solve(&request(Policy::C, Some(conflict(30.0, 40.0, 10.0, 0.9))));
    assert_eq!(goes.maneuver, Some(Maneuver::Pass));
    assert!(free.branches[0].s[30] < 36.0, "{}", free.branches[0].s[30]);
    assert!(
        (goes.branches[0].s[30] - 38.0).abs() < 1e-6,
        "{}",
        goes.branches[0].s[30]
    );
    // 20 m out, arriving at 2 s: passing is out of reach, so the decision is forced even
    // while uncertain: plan C yields, as plan B does.
    let forced = solve(&request(Policy::C, Some(conflict(30.0, 20.0, 10.0, 0.5))));
    let b = solve(&request(Policy::B, Some(conflict(30.0, 20.0, 10.0, 0.5))));
    assert_eq!(forced.maneuver, Some(Maneuver::Yield));
    assert_eq!(forced.branches[0].s, b.branches[0].s);
}

#[test]
fn a_committed_ego_clears_the_zone_and_a_passed_zone_is_no_conflict() {
    // Zone [5, 8.5]: the full brake stops at 8.25 m, inside it (committed). The vehicle 5 m
    // out arrives at 0.5 s: the deadline is past and the ego is not clear; yielding is
    // impossible. Stopping would leave it in the zone: it clears it.
    let r = solve(&request(Policy::C, Some(conflict(5.0, 5.0, 10.0, 0.5))));
    assert_eq!((r.policy, r.maneuver), (Policy::C, Some(Maneuver::Pass)));
    assert!(r.fallback.is_none());
    // The ego's rear already past the zone at t_0 (pinned[0] = 0 >= -10 + 4.5): the request
    // is planned as one without the conflict.
    let past = solve(&request(Policy::C, Some(conflict(-10.0, 5.0, 10.0, 0.5))));
    let free = solve(&request(Policy::C, None));
    assert_eq!(past.maneuver, None);
    assert_eq!(past.branches, free.branches);
}

#[test]
fn the_vehicles_own_object_gives_way_to_the_conflict() {
    // The vehicle as a confirmed object on the ego path from index 20 at the zone's start:
    // without the conflict, gap rows keep every plan behind it; with it, plan C passes
    // before (p_go 0.9, 50 m out) and plan A leaves it out altogether.
    let n = 60;
    let vehicle = ObjectPrediction {
        id: 7,
        existence: 0.99,
        mean: vec![30.0; n],
        std: vec![0.1; n],
        speed: vec![0.0; n],
        present: Some((0..n).map(|i| i >= 50).collect()),
        kind: ObjectKind::Tracked,
    };
    let with = |policy, crossing| PlanRequest {
        objects: vec![vehicle.clone()],
        ..request(policy, crossing)
    };
    let c = solve(&with(Policy::C, Some(conflict(30.0, 50.0, 10.0, 0.9))));
    assert_eq!(c.maneuver, Some(Maneuver::Pass));
    assert!(c.branches[0].s[59] > 33.5);
    let a = solve(&with(Policy::A, Some(conflict(30.0, 50.0, 10.0, 0.9))));
    assert!(a.branches[0].s[59] > 33.5);
    let plain = solve(&with(Policy::A, None));
    assert!(plain.branches[0].s[59] < 30.0);
}

#[test]
fn the_certified_solve_and_clarabel_alone_agree_on_conflict_plans() {
    let cases = [
        (Policy::C, conflict(30.0, 50.0, 10.0, 0.5)),
        (Policy::C, conflict(30.0, 40.0, 10.0, 0.9)),
        (Policy::C, conflict(30.0, 20.0, 10.0, 0.5)),
        (Policy::B, conflict(30.0, 20.0, 10.0, 0.5)),
        (Policy::C, conflict(9.0, 26.5, 10.0, 1.0)),
    ];
    let mut certified = 0;
    for (policy, c) in cases {
        let r = request(policy, Some(c));
        let mut ws = Workspace::new();
        let fast = plan(&r, &mut ws).unwrap();
        certified += usize::from(ws.last_stats().unwrap().path == SolvePath::Certificate);
        let ip = plan(&r, &mut Workspace::interior_point_only()).unwrap();
        assert_eq!(ip.iterations > 0, fast.policy != Policy::Z);
        assert_eq!(fast.maneuver, ip.maneuver, "{policy} {:?}", r.crossing);
        for (a, b) in fast.branches.iter().zip(&ip.branches) {
            let diff =
                a.s.iter()
                    .zip(&b.s)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f64::max);
            assert!(diff < 1e-4, "{policy} {}: {diff}", a.name);
        }
    }
    // The active-set solve certified most of them, pass and yield rows in its working set.
    assert!(certified >= 3, "{certified} certified");
}

#[test]
fn the_json_request_carries_the_conflict_and_bad_fields_are_named() {
    let text = r#"{"detector": {"tp": 0.9, "fp": 0.1}, "policy": "C", "pinned": [0, 1, 2],
      "crossing": {"object": 7, "zone_start": 30.0, "zone_end": 33.5, "ego_length": 4.5,
                   "distance": 50.0, "distance_std": 0.0, "exit_distance": 8.0,
                   "speed": 10.0, "speed_std": 0.0, "p_go": 0.5}}"#;
    let parsed: PlanRequest = serde_json::from_str(text).unwrap();
    // h_max_nats and yield_decel default to the intention and occlusion settings' 0.5 and 3.
    assert_eq!(parsed.crossing, Some(conflict(30.0, 50.0, 10.0, 0.5)));
    let json = serde_json::to_value(solve(&parsed)).unwrap();
    assert_eq!(json["maneuver"], "undecided");
    // A request without one leaves the field out, and its result has no maneuver.
    let plain = serde_json::to_value(request(Policy::C, None)).unwrap();
    assert!(plain.get("crossing").is_none());
    assert!(serde_json::to_value(solve(&request(Policy::C, None)))
        .unwrap()
        .get("maneuver")
        .is_none());
    let unknown = text.replace("\"p_go\"", "\"p_goo\"");
    let err = serde_json::from_str::<PlanRequest>(&unknown).unwrap_err();
    assert!(err.to_string().contains("unknown field `p_goo`"), "{err}");
    let field_of = |mutate: &dyn Fn(&mut CrossingConflict)| {
        let mut r = parsed.clone();
        mutate(r.crossing.as_mut().unwrap());
        let err = validate(&r).expect_err("malformed");
        assert_eq!(plan(&r, &mut Workspace::new()).unwrap_err(), err);
        err.field().to_string()
    };
    assert_eq!(field_of(&|c| c.p_go = 1.5), "crossing.p_go");
    assert_eq!(field_of(&|c| c.zone_end = 29.0), "crossing.zone_end");
    assert_eq!(field_of(&|c| c.speed_std = -0.1), "crossing.speed_std");
    assert_eq!(field_of(&|c| c.distance = f64::NAN), "crossing.distance");
    assert_eq!(field_of(&|c| c.h_max_nats = 0.8), "crossing.h_max_nats");
    assert_eq!(field_of(&|c| c.yield_decel = 0.0), "crossing.yield_decel");
    assert_eq!(field_of(&|c| c.ego_length = 0.0), "crossing.ego_length");
    let mut hypothetical = parsed.clone();
    hypothetical.objects.push(ObjectPrediction {
        id: 7,
        existence: 1.0,
        mean: vec![30.0; 60],
        std: vec![0.01; 60],
        speed: vec![0.0; 60],
        present: None,
        kind: ObjectKind::Hypothetical,
    });
    match validate(&hypothetical) {
        Err(PlanError::Invalid { field, reason, .. }) => {
            assert_eq!(field, "crossing.object");
            assert!(reason.contains("hypothetical"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
}
