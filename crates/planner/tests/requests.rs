//! The plan request at the edge: malformed inputs are errors naming their field, the JSON is
//! planner.md's, fallbacks are plan Z with a reason, and the workspace only caches.

mod common;

use phantasis_model::{
    DetectorRates, ObjectPrediction, PlanRequest, PlanResult, PlannerParams, Policy, Weighting,
};
use phantasis_planner::{
    initial_pins, parse_request, plan, validate, weights, PlanError, Workspace,
};

fn object(
    id: u64,
    existence: f64,
    ahead_m: f64,
    speed_mps: f64,
    params: &PlannerParams,
    origin: f64,
) -> ObjectPrediction {
    let n = params.n;
    ObjectPrediction {
        id,
        existence,
        mean: (0..n)
            .map(|i| {
                origin + ahead_m + speed_mps * (i as f64 - params.pin as f64).max(0.0) * params.ts
            })
            .collect(),
        std: vec![0.5; n],
        speed: vec![speed_mps; n],
        present: None,
        kind: phantasis_model::ObjectKind::Tracked,
    }
}

/// The ego at 12 m/s from s = 100 m; a confirmed lead 40 m ahead at 9 m/s and an uncertain
/// stationary object 70 m ahead.
fn scene(policy: Policy) -> PlanRequest {
    let params = PlannerParams::default();
    let pinned = initial_pins(100.0, 12.0, 0.0, &params);
    let origin = pinned[params.pin];
    let objects = vec![
        object(1, 0.98, 40.0, 9.0, &params, origin),
        object(2, 0.3, 70.0, 0.0, &params, origin),
    ];
    PlanRequest {
        params,
        detector: DetectorRates::new(0.9, 0.1),
        policy,
        pinned,
        objects,
        confirmed: Vec::new(),
        crossing: None,
    }
}

fn error_of(mutate: impl FnOnce(&mut PlanRequest)) -> PlanError {
    let mut request = scene(Policy::C);
    mutate(&mut request);
    let err = validate(&request).expect_err("the request is malformed");
    // plan answers the same error and no plan.
    assert_eq!(
        plan(&request, &mut Workspace::new()).expect_err("malformed"),
        err
    );
    err
}

#[test]
fn each_class_of_bad_input_is_an_error_naming_its_field() {
    let cases: Vec<(PlanError, &str, &str)> = vec![
        (
            error_of(|r| r.objects[0].std[3] = -1.0),
            "objects[0].std[3]",
            "objects[0].std[3] = -1 is negative",
        ),
        (
            error_of(|r| r.objects[1].std[0] = 0.0),
            "objects[1].std[0]",
            "objects[1].std[0] = 0 is zero (must be positive)",
        ),
        (
            error_of(|r| r.objects[0].mean[5] = f64::NAN),
            "objects[0].mean[5]",
            "objects[0].mean[5] = NaN is not a number",
        ),
        (
            error_of(|r| r.objects[1].speed[7] = f64::INFINITY),
            "objects[1].speed[7]",
            "objects[1].speed[7] = inf is infinite",
        ),
        (
            error_of(|r| r.pinned[1] = f64::NEG_INFINITY),
            "pinned[1]",
            "pinned[1] = -inf is infinite",
        ),
        (
            error_of(|r| r.params.ts = f64::NAN),
            "params.ts",
            "params.ts = NaN is not a number",
        ),
        (
            error_of(|r| r.pinned.push(200.0)),
            "pinned",
            "pinned has 4 entries, expected pin + 1 = 3",
        ),
        (
            error_of(|r| {
                r.objects[0].mean.pop();
            }),
            "objects[0].mean",
            "objects[0].mean has 59 entries, expected n = 60",
        ),
        (
            error_of(|r| r.objects[1].present = Some(vec![true; 61])),
            "objects[1].present",
            "objects[1].present has 61 entries, expected n = 60",
        ),
        (
            error_of(|r| r.pinned[2] = r.pinned[1] - 0.5),
            "pinned[2]",
            "",
        ),
        (
            error_of(|r| r.objects[1].existence = 1.5),
            "objects[1].existence",
            "objects[1].existence = 1.5 is outside [0, 1]",
        ),
        (
            error_of(|r| r.detector.tp = -0.1),
            "detector.tp",
            "detector.tp = -0.1 is outside [0, 1]",
        ),
        (error_of(|r| r.detector.tn = Some(0.5)), "detector.tn", ""),
        (
            error_of(|r| r.params.p_confirm = 2.0),
            "params.p_confirm",
            "params.p_confirm = 2 is outside [0, 1]",
        ),
        (
            error_of(|r| r.params.n = 7),
            "params.n",
            "params.n = 7 is below 2·pin + 4 = 8",
        ),
        (
            error_of(|r| r.params.pin = 0),
            "params.pin",
            "params.pin = 0 is below 1",
        ),
        (error_of(|r| r.params.b_safe = 0.0), "params.b_safe", ""),
        (error_of(|r| r.params.a_min = 1.0), "params.a_min", ""),
        (
            error_of(|r| r.objects[1].id = 1),
            "objects[1].id",
            "objects[1].id = 1 repeats objects[0].id",
        ),
    ];
    for (err, field, message) in cases {
        assert_eq!(err.field(), field, "{err}");
        if !message.is_empty() {
            assert_eq!(err.to_string(), message);
        }
    }
}

#[test]
fn unknown_fields_are_rejected_by_serde_with_their_name() {
    let good = serde_json::to_value(scene(Policy::A)).unwrap();
    assert!(serde_json::from_value::<PlanRequest>(good.clone()).is_ok());
    for (path, key) in [
        ("", "objekts"),
        ("params", "tss"),
        ("objects/0", "mena"),
        ("detector", "tpp"),
    ] {
        let mut bad = good.clone();
        let target = if path.is_empty() {
            &mut bad
        } else {
            bad.pointer_mut(&format!("/{path}")).unwrap()
        };
        target
            .as_object_mut()
            .unwrap()
            .insert(key.into(), serde_json::json!(1));
        let err = serde_json::from_value::<PlanRequest>(bad)
            .expect_err("unknown field")
            .to_string();
        assert!(err.contains(&format!("unknown field `{key}`")), "{err}");
    }
}

#[test]
fn the_json_is_planner_mds() {
    let text = r#"{
      "params": {"ts": 0.1, "n": 8, "pin": 2, "v_ref": 13.9, "v_max": 16.7,
                 "a_min": -8.0, "a_max": 3.0, "w_v": 1.0, "w_a": 2.0, "w_j": 0.5,
                 "d0": 2.0, "time_gap": 1.0, "t_react": 0.3, "b_safe": 6.0, "b_obj": 8.0,
                 "truncation_k": 3.0, "p_confirm": 0.9, "weighting": "paper",
                 "risk_weight": 0.0, "d_comfort": 10.0},
      "detector": {"tp": 0.9, "fp": 0.1},
      "policy": "C",
      "pinned": [0.0, 1.39, 2.78],
      "objects": [{"id": 7, "existence": 0.3, "mean": [40, 40, 40, 40, 40, 40, 40, 40],
                   "std": [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5],
                   "speed": [0, 0, 0, 0, 0, 0, 0, 0],
                   "present": [true, true, true, true, true, true, true, true]}]
    }"#;
    let request: PlanRequest = serde_json::from_str(text).unwrap();
    let result = plan(&request, &mut Workspace::new()).unwrap();
    let json = serde_json::to_value(&result).unwrap();
    let keys: Vec<&str> = json
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    let mut expect = vec![
        "policy",
        "fallback",
        "status",
        "iterations",
        "weights",
        "cost",
        "branches",
        "solve_time_us",
    ];
    expect.sort_unstable();
    let mut keys_sorted = keys.clone();
    keys_sorted.sort_unstable();
    assert_eq!(keys_sorted, expect);
    assert_eq!(json["policy"], "C");
    assert_eq!(json["status"], "solved");
    assert!(json["fallback"].is_null());
    // Paper eq. (5) with p = 0.3, tp = 0.9, fp = 0.1: w_A = 0.66, w_B = 0.34.
    assert!((json["weights"]["a"].as_f64().unwrap() - 0.66).abs() < 1e-12);
    assert!((json["weights"]["b"].as_f64().unwrap() - 0.34).abs() < 1e-12);
    let branches = json["branches"].as_array().unwrap();
    assert_eq!(branches.len(), 2);
    for (b, name) in branches.iter().zip(["A", "B"]) {
        let keys: Vec<&str> = b.as_object().unwrap().keys().map(String::as_str).collect();
        assert_eq!(keys.len(), 6);
        assert_eq!(b["name"], name);
        assert_eq!(b["s"].as_array().unwrap().len(), 8);
        assert_eq!(b["v"].as_array().unwrap().len(), 7);
        assert_eq!(b["a"].as_array().unwrap().len(), 6);
        assert_eq!(b["j"].as_array().unwrap().len(), 5);
    }
    // Every params field may be omitted; the defaults are planner.md's.
    let minimal = r#"{"detector": {"tp": 0.9, "fp": 0.1}, "policy": "A", "pinned": [0, 1, 2]}"#;
    let request: PlanRequest = serde_json::from_str(minimal).unwrap();
    assert_eq!(request.params, PlannerParams::default());
    assert_eq!(
        plan(&request, &mut Workspace::new()).unwrap().branches[0]
            .s
            .len(),
        60
    );
}

#[test]
fn an_object_inside_the_pinned_stopping_distance_gives_plan_z_with_its_reason() {
    // 12 m/s stops in 0.3·12 + 12²/12 = 15.6 m; a confirmed object 12 m ahead has its bound
    // (12 - 1.5 - 2 m) well inside.
    let mut request = scene(Policy::A);
    let origin = request.pinned[2];
    request.objects = vec![object(5, 0.95, 12.0, 0.0, &request.params, origin)];
    let result = plan(&request, &mut Workspace::new()).unwrap();
    assert_eq!(result.policy, Policy::Z);
    let reason = result.fallback.clone().unwrap();
    assert!(
        reason.starts_with("object 5 is inside the pinned stopping distance"),
        "{reason}"
    );
    assert_eq!(result.status, reason);
    assert_eq!(result.iterations, 0);
    common::check(&request, &result).unwrap();
    // The Z branch brakes fully to a standstill: from 12 m/s, ramp at 30 m/s³ to -8 m/s²
    // (τ = 8/30 s, 12τ - 30τ³/6 m, leaving 12 - 15τ² m/s), then v²/16 m.
    let tau: f64 = 8.0 / 30.0;
    let v_end = 12.0 - 15.0 * tau * tau;
    let stop = origin + 12.0 * tau - 5.0 * tau.powi(3) + v_end * v_end / 16.0;
    assert!((result.branches[0].s.last().unwrap() - stop).abs() < 1e-9);
    // Policy A ignores the same object when it is uncertain: a solved plan.
    request.objects[0].existence = 0.3;
    let result = plan(&request, &mut Workspace::new()).unwrap();
    assert_eq!(result.status, "solved");
    common::check(&request, &result).unwrap();
}

#[test]
fn an_infeasible_problem_gives_plan_z_with_its_reason() {
    // The object appears on the path only from index P+1, 9 m ahead: the pre-check (at t_P)
    // does not see it, the Plan-Z rows cannot be met: infeasible.
    let mut request = scene(Policy::B);
    let origin = request.pinned[2];
    let mut o = object(6, 0.5, 9.0, 0.0, &request.params, origin);
    o.present = Some(
        (0..request.params.n)
            .map(|i| i > request.params.pin)
            .collect(),
    );
    request.objects = vec![o];
    // clarabel alone reports it; the default solve certifies it with the full brake first.
    let result = plan(&request, &mut Workspace::interior_point_only()).unwrap();
    assert_eq!(result.policy, Policy::Z);
    let reason = result.fallback.clone().unwrap();
    assert!(reason.contains("PrimalInfeasible"), "{reason}");
    assert!(result.iterations > 0);
    common::check(&request, &result).unwrap();
    let result = plan(&request, &mut Workspace::new()).unwrap();
    assert_eq!(result.policy, Policy::Z);
    // By hand: the scene's pins run at 12 m/s (d_1 = -1.2 m, d_2 = 0); a full brake at
    // -8 m/s² gives d_3 = 1.2 - 0.08 = 1.12 m, d_4 = 2.16 m, v_3 = 10.4 m/s; the object's
    // lower bound is 9 - 3·0.5 = 7.5 m, so the gap row s_3 <= 7.5 - 2 - 1.0·10.4 = -4.9 m
    // is exceeded by 6.02 m even then.
    let reason = result.fallback.clone().unwrap();
    let prefix =
        "infeasible: even a full brake at a_min violates Gap(6) at index 3 of branch B by ";
    assert!(reason.starts_with(prefix), "{reason}");
    let excess: f64 = reason[prefix.len()..].parse().unwrap();
    assert!((excess - 6.02).abs() < 1e-3, "{reason}");
    assert_eq!(result.iterations, 0);
    common::check(&request, &result).unwrap();
}

fn max_diff(a: &PlanResult, b: &PlanResult) -> f64 {
    a.branches
        .iter()
        .zip(&b.branches)
        .flat_map(|(x, y)| x.s.iter().zip(&y.s).map(|(p, q)| (p - q).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn a_reused_workspace_gives_the_same_plans_as_a_fresh_one() {
    let mut requests = Vec::new();
    for k in 0..4 {
        for policy in [Policy::C, Policy::A, Policy::B] {
            let mut r = scene(policy);
            for o in &mut r.objects {
                o.mean.iter_mut().for_each(|m| *m += 0.7 * k as f64);
            }
            if k == 2 {
                r.objects[0].present = Some((0..r.params.n).map(|i| i < 40).collect());
            }
            if k == 3 {
                r.params.risk_weight = 20.0;
            }
            requests.push(r);
        }
    }
    let mut reused = Workspace::new();
    for r in &requests {
        let a = plan(r, &mut reused).unwrap();
        let b = plan(r, &mut Workspace::new()).unwrap();
        assert_eq!(a.status, "solved");
        assert_eq!(
            (a.iterations, a.branches.len()),
            (b.iterations, b.branches.len())
        );
        assert!(max_diff(&a, &b) < 1e-9, "differs by {}", max_diff(&a, &b));
        assert!(a.cost == b.cost);
    }
    assert!(reused.cached_solvers() > 1);
}

#[test]
fn replans_that_keep_the_factor_and_solved_gradients_match_a_fresh_workspace_bit_for_bit() {
    // Consecutive replans of one policy keep P (the reference factor and the gradients
    // solved with it are reused); plan C's weights change with the suspect's existence
    // probability at k = 3 and back at k = 4 (a new P, a new factor).
    let mut reused = Workspace::new();
    for policy in [Policy::C, Policy::A, Policy::B] {
        for k in 0..6 {
            let mut r = scene(policy);
            for o in &mut r.objects {
                o.mean.iter_mut().for_each(|m| *m -= 0.9 * k as f64);
            }
            if k == 3 {
                r.objects[1].existence = 0.6;
            }
            let a = plan(&r, &mut reused).unwrap();
            let b = plan(&r, &mut Workspace::new()).unwrap();
            assert_eq!(a.status, "solved");
            assert_eq!(a.branches.len(), b.branches.len());
            for (x, y) in a.branches.iter().zip(&b.branches) {
                let bits = |s: &[f64]| s.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&x.s), bits(&y.s), "{policy:?} replan {k}");
            }
            assert_eq!(a.cost.to_bits(), b.cost.to_bits());
        }
    }
}

#[test]
fn plan_c_reduces_to_plan_a_without_an_uncertain_object_and_weighs_the_most_critical_one() {
    let mut request = scene(Policy::C);
    request.objects.truncate(1);
    let c = plan(&request, &mut Workspace::new()).unwrap();
    request.policy = Policy::A;
    let a = plan(&request, &mut Workspace::new()).unwrap();
    assert_eq!(
        (c.policy, c.branches.len(), c.branches[0].name.as_str()),
        (Policy::C, 1, "A")
    );
    assert!(c.weights.is_none());
    assert!(max_diff(&a, &c) < 1e-9);
    // Two uncertain objects: the weights follow the one with the smaller bound (id 3 here).
    let mut request = scene(Policy::C);
    let origin = request.pinned[2];
    request
        .objects
        .push(object(3, 0.6, 55.0, 0.0, &request.params, origin));
    let c = plan(&request, &mut Workspace::new()).unwrap();
    let expect = weights(0.6, &request.detector, Weighting::Paper);
    assert_eq!(c.weights, Some(expect));
    common::check(&request, &c).unwrap();
    // At equal bounds the smaller id is the critical one.
    request.objects[2] = object(3, 0.6, 70.0, 0.0, &request.params, origin);
    request.objects[1].id = 9;
    let c = plan(&request, &mut Workspace::new()).unwrap();
    assert_eq!(c.weights, Some(expect));
}

#[test]
fn plan_c_with_a_zero_existence_weight_is_plan_a_on_the_shared_points() {
    let pin = PlannerParams::default().pin;
    let mut request = scene(Policy::C);
    request.params.weighting = Weighting::Existence;
    request.objects[1].existence = 0.0;
    let c = plan(&request, &mut Workspace::new()).unwrap();
    assert_eq!(c.weights.map(|w| (w.a, w.b)), Some((1.0, 0.0)));
    request.policy = Policy::A;
    let a = plan(&request, &mut Workspace::new()).unwrap();
    request.policy = Policy::B;
    let b = plan(&request, &mut Workspace::new()).unwrap();
    let shared = |r: &PlanResult, k: usize| r.branches[k].s[pin + 1..=2 * pin].to_vec();
    let diff = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
    };
    assert!(
        diff(&shared(&a, 0), &shared(&b, 0)) > 1e-3,
        "A and B must differ for this test"
    );
    assert!(diff(&shared(&c, 0), &shared(&a, 0)) < 1e-6);
    // The A branch is plan A, the B branch still keeps the gap to the object.
    assert!(diff(&c.branches[0].s, &a.branches[0].s) < 1e-6);
    common::check(&request, &b).unwrap();
}

#[test]
fn a_requested_plan_z_is_the_brake_profile_without_a_fallback() {
    let request = scene(Policy::Z);
    let result = plan(&request, &mut Workspace::new()).unwrap();
    assert_eq!(
        (
            result.policy,
            result.fallback.clone(),
            result.status.as_str()
        ),
        (Policy::Z, None, "solved")
    );
    assert_eq!(
        result.branches[0],
        phantasis_planner::plan_z(&request.pinned, &request.params)
    );
    common::check(&request, &result).unwrap();
}

/// The request of the hostile-input matrix: `pin` at `u64::MAX`, no pins. `pin + 1` wraps to
/// 0 in release builds, so a length check that computes it passes an empty `pinned`.
#[test]
fn a_pin_count_at_the_integer_limit_is_refused_naming_it() {
    let text = r#"{"params":{"pin":18446744073709551615},"detector":{"tp":0.9,"fp":0.1},"policy":"C","pinned":[]}"#;
    let request: PlanRequest = serde_json::from_str(text).expect("parses");
    let err = plan(&request, &mut Workspace::new()).expect_err("refused");
    assert_eq!(err.field(), "params.pin");
    assert_eq!(
        err.to_string(),
        "params.pin = 18446744073709551615 is not below params.n"
    );
}

/// Numbers beyond the limits of `phantasis_model::limits` are refused before any row is
/// built, each naming its field.
#[test]
fn numbers_beyond_the_limits_are_refused_naming_their_field() {
    use phantasis_model::limits::{MAX_HORIZON_STEPS, MAX_REACH_M};
    let cases: Vec<(PlanError, &str)> = vec![
        (error_of(|r| r.params.n = usize::MAX), "params.n"),
        (error_of(|r| r.params.n = MAX_HORIZON_STEPS + 1), "params.n"),
        (error_of(|r| r.params.ts = 1e-300), "params.ts"),
        (error_of(|r| r.params.ts = 1e300), "params.ts"),
        (error_of(|r| r.params.v_max = 1e9), "params.v_max"),
        (
            error_of(|r| {
                let far = r.pinned[0] - 1e6;
                r.objects[1].mean.iter_mut().for_each(|m| *m = far);
            }),
            "objects[1].mean[0]",
        ),
        (
            error_of(|r| r.objects[0].speed[5] = 1e7),
            "objects[0].speed[5]",
        ),
        (error_of(|r| r.objects[0].std[2] = 1e9), "objects[0].std[2]"),
        (error_of(|r| r.pinned[0] = 1e12), "pinned[0]"),
    ];
    for (err, field) in cases {
        assert_eq!(err.field(), field, "{err}");
    }
    // Just inside the reach, the request is valid.
    let mut request = scene(Policy::C);
    let near = request.pinned[0] + MAX_REACH_M;
    request.objects[1].mean.iter_mut().for_each(|m| *m = near);
    assert_eq!(validate(&request), Ok(()));
}

/// Objects are written with their field names; serde alone would read the request
/// `[{}, {"tp":0.9,"fp":0.1}, "C", [0,1.39,2.78], []]` field by field.
#[test]
fn positional_arrays_for_objects_are_refused_naming_the_field() {
    let valid = serde_json::to_string(&scene(Policy::C)).expect("json");
    assert_eq!(parse_request(&valid).expect("parses"), scene(Policy::C));
    let cases = [
        (r#"[{}, {"tp":0.9,"fp":0.1}, "C", [0,1.39,2.78], []]"#.to_string(), "the request"),
        (
            valid.replacen(r#""detector":{"tp":0.9,"fp":0.1"#, r#""detector":[0.9,0.1],"x":{"tp":0.9,"fp":0.1"#, 1),
            "`detector`",
        ),
        (
            r#"{"detector":{"tp":0.9,"fp":0.1},"policy":"C","pinned":[0,1.39,2.78],"objects":[[1,0.5,[40],[1],[0]]]}"#.to_string(),
            "`objects[0]`",
        ),
        (
            r#"{"detector":{"tp":0.9,"fp":0.1},"policy":"C","pinned":[[0],1.39,2.78]}"#.to_string(),
            "`pinned[0]`",
        ),
    ];
    for (text, needle) in cases {
        let err = parse_request(&text).expect_err("refused").to_string();
        assert!(
            err.contains(&format!("{needle} is written as an array")),
            "{text}: {err}"
        );
    }
}
