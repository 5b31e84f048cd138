//! The solve's stages against each other, through the public options and statistics: the
//! fast settings against clarabel's defaults, screened against full solves, the certified
//! active-set optimum against clarabel alone, the re-solve rules, plan C's weights, and the
//! risk term's sequential convex loop against its true objective.

use phantasis_model::{
    DetectorRates, ObjectPrediction, PlanRequest, PlanResult, PlannerParams, Policy, Weighting,
};
use phantasis_planner::{initial_pins, plan, SolvePath, SolveStats, SolverOptions, Workspace};

/// clarabel with its default settings only, on every row at once (no active-set solve).
fn default_settings_only() -> SolverOptions {
    SolverOptions {
        active_set: false,
        fast_settings: false,
        screening_rounds: 0,
        ..SolverOptions::default()
    }
}

/// The statistics of the workspace's last plan.
fn stats(ws: &Workspace) -> SolveStats {
    *ws.last_stats().expect("the workspace made a plan")
}

/// A tracked object on the path throughout, at positions `mean` (m) with a constant std (m)
/// and speed (m/s).
fn object(id: u64, existence: f64, mean: Vec<f64>, std_m: f64, speed_mps: f64) -> ObjectPrediction {
    let n = mean.len();
    ObjectPrediction {
        id,
        existence,
        mean,
        std: vec![std_m; n],
        speed: vec![speed_mps; n],
        present: None,
        kind: phantasis_model::ObjectKind::Tracked,
    }
}

/// The ego at 12 m/s behind an uncertain stationary object 60 m ahead, and a confirmed
/// lead vehicle 30 m ahead at 10 m/s.
fn scene(policy: Policy, with_lead: bool) -> PlanRequest {
    let params = PlannerParams::default();
    let n = params.n;
    let pinned = initial_pins(50.0, 12.0, 0.0, &params);
    let mut objects = vec![object(3, 0.4, vec![110.0; n], 0.5, 0.0)];
    if with_lead {
        let mean = (0..n).map(|i| 80.0 + 10.0 * i as f64 * params.ts).collect();
        objects.push(object(8, 0.97, mean, 0.3, 10.0));
    }
    PlanRequest {
        params,
        detector: DetectorRates::new(0.9, 0.6),
        policy,
        pinned,
        objects,
        confirmed: Vec::new(),
        crossing: None,
    }
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn fast_settings_match_a_default_settings_solve() {
    // Plan C without the lead is left out: there clarabel's default equilibration stalls
    // at AlmostSolved (measured), which is why the fast settings are the primary ones.
    let cases = [
        (Policy::A, false),
        (Policy::B, false),
        (Policy::A, true),
        (Policy::B, true),
        (Policy::C, true),
    ];
    for (policy, with_lead) in cases {
        let request = scene(policy, with_lead);
        let fast = plan(&request, &mut Workspace::new()).unwrap();
        let mut ws = Workspace::with_options(default_settings_only());
        let reference = plan(&request, &mut ws).unwrap();
        assert_eq!(stats(&ws).path, SolvePath::ClarabelDefault);
        assert_eq!((stats(&ws).fast_solves, stats(&ws).default_solves), (0, 1));
        assert_eq!(fast.status, "solved");
        assert_eq!(reference.status, "solved");
        assert_eq!(fast.branches.len(), reference.branches.len());
        for (f, r) in fast.branches.iter().zip(&reference.branches) {
            let d = max_diff(&f.s, &r.s);
            assert!(d < 1e-6, "{policy:?} lead {with_lead}: s differs by {d}");
        }
        assert!((fast.cost - reference.cost).abs() < 1e-6 * reference.cost.abs());
    }
}

#[test]
fn screened_solves_equal_full_solves() {
    // Scenes from free driving to stopping from 15 m/s 12 m behind a stationary object,
    // with and without the risk term; the full problem is solved with every row. Both are
    // optima of one strictly convex problem: the costs agree to 1e-6 (relative), the
    // positions to 1e-4 m, the accuracy of the interior-point solves themselves (the full
    // fast solve and a default-settings solve differ by up to 3e-4 m in these scenes).
    let params = PlannerParams::default();
    let n = params.n;
    let (mut compared, mut multi_round, mut fallbacks) = (0, 0, 0);
    for (case, (&v0, &a0)) in [0.0, 6.0, 15.0]
        .iter()
        .flat_map(|v| [-2.0, 1.0].iter().map(move |a| (v, a)))
        .enumerate()
    {
        for ahead in [12.0, 30.0, 70.0] {
            for speed in [0.0, 8.0] {
                for existence in [0.3, 0.95] {
                    for policy in [Policy::A, Policy::B, Policy::C] {
                        let mut request = scene(policy, case % 2 == 0);
                        request.params.risk_weight = if case == 3 { 20.0 } else { 0.0 };
                        request.pinned = initial_pins(50.0, v0, a0, &params);
                        let origin = request.pinned[params.pin];
                        request.objects[0].existence = existence;
                        request.objects[0].speed = vec![speed; n];
                        request.objects[0].mean = (0..n)
                            .map(|i| origin + ahead + speed * i as f64 * params.ts)
                            .collect();
                        let mut ws = Workspace::interior_point_only();
                        let screened = plan(&request, &mut ws).unwrap();
                        if stats(&ws).screening_rounds > 1 + u32::from(case == 3) {
                            multi_round += 1;
                        }
                        let mut full_ws = Workspace::with_options(SolverOptions {
                            active_set: false,
                            screening_rounds: 0,
                            ..SolverOptions::default()
                        });
                        let full = plan(&request, &mut full_ws).unwrap();
                        assert_eq!(stats(&full_ws).screening_rounds, 0);
                        assert_eq!(screened.policy, full.policy, "{request:?}");
                        if full.policy == Policy::Z {
                            fallbacks += 1;
                            continue;
                        }
                        for (a, b) in screened.branches.iter().zip(&full.branches) {
                            let d = max_diff(&a.s, &b.s);
                            assert!(d < 1e-4, "s differs by {d} m: {request:?}");
                        }
                        let dc = (screened.cost - full.cost).abs() / full.cost.abs().max(1.0);
                        assert!(dc < 1e-6, "cost differs by {dc} (relative): {request:?}");
                        compared += 1;
                    }
                }
            }
        }
    }
    // The grid holds solved plans, plans Z, and screened problems that needed rows added.
    assert!(compared > 150, "{compared}");
    assert!(
        fallbacks > 0 && multi_round > 0,
        "{fallbacks} {multi_round}"
    );
}

#[test]
fn active_set_plans_equal_interior_point_plans() {
    // Scenes from free driving to hard stops, with leads and uncertain objects at several
    // distances and speeds: the certified active-set optimum against clarabel's
    // interior-point optimum of the same problem. Both optimize one strictly convex
    // problem; the interior-point solve is accurate to about 1e-8 in the cost.
    let params = PlannerParams::default();
    let n = params.n;
    let (mut certified, mut with_rows, mut interior, mut compared) = (0, 0, 0, 0);
    for (case, (&v0, &a0)) in [0.0, 6.0, 10.0, 15.0]
        .iter()
        .flat_map(|v| [-2.0, 0.0, 1.0].iter().map(move |a| (v, a)))
        .enumerate()
    {
        for ahead in [8.0, 20.0, 21.0, 22.0, 35.0, 50.0, 90.0] {
            for speed in [0.0, 5.0, 12.0] {
                for policy in [Policy::A, Policy::B, Policy::C] {
                    let mut request = scene(policy, case % 2 == 0);
                    request.pinned = initial_pins(50.0, v0, a0, &params);
                    let origin = request.pinned[params.pin];
                    request.objects[0].existence = if case % 3 == 0 { 0.95 } else { 0.3 };
                    request.objects[0].speed = vec![speed; n];
                    request.objects[0].mean = (0..n)
                        .map(|i| origin + ahead + speed * i as f64 * params.ts)
                        .collect();
                    let mut ws = Workspace::new();
                    let fast = plan(&request, &mut ws).unwrap();
                    let mut ip_ws = Workspace::interior_point_only();
                    let ip = plan(&request, &mut ip_ws).unwrap();
                    assert_ne!(stats(&ip_ws).path, SolvePath::Certificate);
                    if fast.policy != Policy::Z && ip.policy == Policy::Z {
                        // clarabel stalled (AlmostSolved) on a problem the certificate
                        // solved: never an infeasible one.
                        let reason = ip.fallback.clone().unwrap_or_default();
                        assert!(reason.starts_with("solver status Almost"), "{reason}");
                        continue;
                    }
                    assert_eq!(
                        fast.policy, ip.policy,
                        "{:?} {:?}",
                        fast.fallback, ip.fallback
                    );
                    if stats(&ws).path == SolvePath::Certificate {
                        certified += 1;
                        assert_eq!(fast.iterations, 0);
                        if stats(&ws).active_set_steps > 0 {
                            with_rows += 1;
                        }
                    } else {
                        interior += 1;
                    }
                    if ip.policy == Policy::Z {
                        continue;
                    }
                    // clarabel's positions are accurate to a few 1e-4 m here (its
                    // stopping criteria are on the cost and the residuals).
                    for (a, b) in fast.branches.iter().zip(&ip.branches) {
                        let d = max_diff(&a.s, &b.s);
                        assert!(d < 5e-4, "s differs by {d} m: {request:?}");
                    }
                    let dc = (fast.cost - ip.cost) / ip.cost.abs().max(1.0);
                    // The certified optimum is never worse than the interior-point one.
                    assert!(dc < 1e-8, "cost higher by {dc} (relative): {request:?}");
                    assert!(dc > -1e-6, "cost lower by {dc} (relative): {request:?}");
                    compared += 1;
                }
            }
        }
    }
    // The grid exercises certificates with active rows and problems left to clarabel.
    assert!(compared > 400, "{compared}");
    // (Active cones: see the next test.)
    assert!(
        certified > 500 && with_rows > 400 && interior > 0,
        "{certified} {with_rows} {interior}"
    );
}

#[test]
fn an_active_plan_z_cone_is_certified_and_matches_clarabel() {
    // Plan C at 12 m/s with an uncertain stationary object close ahead: the Plan-Z cone
    // of the shared segment binds (the stopping distance 0.3·12 + 12²/12 = 15.6 m plus
    // d0 = 2 m against lo = ahead - 1.5 m), and the active-set solve certifies it.
    let params = PlannerParams::default();
    let n = params.n;
    let mut hits = 0;
    for ahead in [19.2, 19.3, 19.4, 19.5, 19.6, 19.7, 19.8, 19.9] {
        // (By hand: the cone binds for lo - 2 - 15.6 below s_2..s_3, about ahead < 19.8.)
        let mut request = scene(Policy::C, false);
        request.pinned = initial_pins(50.0, 12.0, 0.0, &params);
        let origin = request.pinned[params.pin];
        request.objects[0].mean = vec![origin + ahead; n];
        let mut ws = Workspace::new();
        let fast = plan(&request, &mut ws).unwrap();
        let ip = plan(&request, &mut Workspace::interior_point_only()).unwrap();
        if stats(&ws).active_cones > 0 {
            hits += 1;
            let dc = (fast.cost - ip.cost) / ip.cost.abs().max(1.0);
            assert!(dc < 1e-8 && dc > -1e-6, "{dc}");
            for (a, b) in fast.branches.iter().zip(&ip.branches) {
                assert!(max_diff(&a.s, &b.s) < 5e-4);
            }
        }
    }
    assert!(hits >= 3, "{hits}");
}

#[test]
fn plan_c_with_one_weight_zero_is_the_other_plans_shared_segment() {
    // The uncertain object at existence p = 0: the plain weights are (1 - p, p) = (1, 0); the
    // paper's with fp = 1 are w_A = (1 - p)·(1 - fp) + p·fp = 0 and w_B = p·tp + (1 - p)·(1 - tp)
    // = 0.1, normalized (0, 1). Plans A and B do not depend on an uncertain object's
    // existence nor on the weights.
    let pin = PlannerParams::default().pin;
    let shared = |r: &PlanResult, b: usize| r.branches[b].s[pin + 1..=2 * pin].to_vec();
    for with_lead in [false, true] {
        let mut request = scene(Policy::C, with_lead);
        request.objects[0].existence = 0.0;
        let single = |policy| PlanRequest {
            policy,
            ..request.clone()
        };
        let a = plan(&single(Policy::A), &mut Workspace::new()).unwrap();
        let b = plan(&single(Policy::B), &mut Workspace::new()).unwrap();
        // The two plans differ, so the comparison below can tell them apart.
        assert!(max_diff(&shared(&a, 0), &shared(&b, 0)) > 1e-3);
        let mut plain = request.clone();
        plain.params.weighting = Weighting::Existence;
        let mut certain_fp = request.clone();
        certain_fp.detector = DetectorRates::new(0.9, 1.0);
        for (request, weights, expect) in [(plain, (1.0, 0.0), &a), (certain_fp, (0.0, 1.0), &b)] {
            let c = plan(&request, &mut Workspace::new()).unwrap();
            assert_eq!(c.weights.map(|w| (w.a, w.b)), Some(weights));
            assert_eq!(c.status, "solved");
            assert_eq!(c.branches.len(), 2);
            for branch in 0..2 {
                let d = max_diff(&shared(&c, branch), &shared(expect, 0));
                assert!(d < 1e-6, "weights {weights:?}: shared differs by {d}");
            }
        }
    }
}

#[test]
fn a_solve_stopped_before_solved_is_retried_with_default_settings_and_never_accepted() {
    let request = scene(Policy::C, true);
    let normal = plan(&request, &mut Workspace::interior_point_only()).unwrap();
    let mut ws = Workspace::with_options(default_settings_only());
    let default_iterations = plan(&request, &mut ws).unwrap().iterations;
    // The fast solve stops at MaxIterations after 2 iterations; the default re-solve
    // finishes: the plan is the normal one.
    let mut ws = Workspace::with_options(SolverOptions {
        fast_max_iter: 2,
        ..SolverOptions::interior_point_only()
    });
    let retried = plan(&request, &mut ws).unwrap();
    assert_eq!(retried.status, "solved");
    assert_eq!(retried.iterations, 2 + default_iterations);
    let retry = stats(&ws);
    assert_eq!(retry.path, SolvePath::ClarabelDefault);
    assert_eq!((retry.fast_solves, retry.default_solves), (1, 1));
    for (r, n) in retried.branches.iter().zip(&normal.branches) {
        assert!(max_diff(&r.s, &n.s) < 1e-6);
    }
    // Both solves stopped: plan Z, with the statuses in the reason.
    let mut ws = Workspace::with_options(SolverOptions {
        fast_max_iter: 2,
        default_max_iter: 2,
        ..SolverOptions::interior_point_only()
    });
    let capped = plan(&request, &mut ws).unwrap();
    assert_eq!(stats(&ws).path, SolvePath::PlanZ);
    assert_eq!(capped.policy, Policy::Z);
    let reason = capped.fallback.clone().unwrap_or_default();
    assert_eq!(
        reason,
        "solver status MaxIterations (with default settings: MaxIterations)"
    );
    assert_eq!(capped.status, reason);
    assert_eq!(capped.iterations, 4);
    assert_eq!(capped.branches[0].name, "Z");
}

#[test]
fn existence_weighting_uses_the_plain_probabilities() {
    // p = 0.4: w_A = 0.6, w_B = 0.4.
    let mut request = scene(Policy::C, true);
    request.params.weighting = Weighting::Existence;
    let w = plan(&request, &mut Workspace::new())
        .unwrap()
        .weights
        .unwrap();
    assert!((w.a - 0.6).abs() < 1e-12 && (w.b - 0.4).abs() < 1e-12);
}

#[test]
fn the_risk_loop_lowers_the_true_objective_at_every_accepted_step() {
    use phantasis_model::prob::TruncatedNormal;
    let mut params = PlannerParams {
        risk_weight: 200.0,
        risk_iterations: 6,
        ..PlannerParams::default()
    };
    params.v_ref = 13.9;
    let n = params.n;
    let pinned = initial_pins(0.0, 12.0, 0.0, &params);
    // A confirmed stationary object 60 m ahead with a wide position distribution: the ego
    // ends near it, where F(s + d_comfort) is between 0 and 1.
    let request = PlanRequest {
        params: params.clone(),
        detector: DetectorRates::new(0.9, 0.1),
        policy: Policy::A,
        pinned,
        objects: vec![object(1, 1.0, vec![60.0; n], 2.0, 0.0)],
        confirmed: Vec::new(),
        crossing: None,
    };
    let mut ws = Workspace::new();
    let result = plan(&request, &mut ws).unwrap();
    assert_eq!(result.status, "solved");
    // The true objective, written out here: eq. (1) plus w_r Σ F over the free indices.
    let ts = params.ts;
    let objective = |s: &[f64]| {
        let mut total = 0.0;
        for i in 0..n - 3 {
            let v = (s[i + 1] - s[i]) / ts;
            let a = (s[i + 2] - 2.0 * s[i + 1] + s[i]) / (ts * ts);
            let j = (s[i + 3] - 3.0 * s[i + 2] + 3.0 * s[i + 1] - s[i]) / ts.powi(3);
            total +=
                params.w_v * (v - params.v_ref).powi(2) + params.w_a * a * a + params.w_j * j * j;
        }
        for &si in &s[params.pin + 1..] {
            let d = TruncatedNormal {
                mean: 60.0,
                std: 2.0,
                k: params.truncation_k,
            };
            total += params.risk_weight * d.cdf(si + params.d_comfort);
        }
        total
    };
    // The loop depends on the request only, so the same request capped at k iterations runs
    // the first k iterations of this one: its plan is the iterate kept after k of them. The
    // values of the true objective, from the convex solution on, at every accepted step.
    let accepted = stats(&ws).risk_steps_accepted;
    let mut values = Vec::new();
    let mut kept: Option<(Vec<f64>, u32)> = None;
    for k in 0..=params.risk_iterations {
        let mut capped = request.clone();
        capped.params.risk_iterations = k;
        let mut ws = Workspace::new();
        let step = plan(&capped, &mut ws).unwrap();
        assert_eq!(step.status, "solved");
        let (s, now) = (step.branches[0].s.clone(), stats(&ws).risk_steps_accepted);
        assert!(stats(&ws).risk_solves as usize <= k);
        match &kept {
            Some((before, count)) if now == *count => {
                assert_eq!(&s, before, "a rejected step changed the plan (k = {k})");
            }
            Some((_, count)) => {
                assert_eq!(now, count + 1, "k = {k}");
                values.push(objective(&s));
            }
            None => {
                assert_eq!(now, 0);
                values.push(objective(&s));
            }
        }
        kept = Some((s, now));
    }
    // The last cap is the request's own: the same plan and the same accepted steps.
    assert_eq!(kept, Some((result.branches[0].s.clone(), accepted)));
    assert!(values.len() >= 2, "no step was accepted: {values:?}");
    for w in values.windows(2) {
        assert!(
            w[1] < w[0],
            "an accepted step raised the objective: {values:?}"
        );
    }
    // The loop gained something over the convex solution without the risk term.
    let improvement = values[0] - objective(&result.branches[0].s);
    assert!(improvement > 1.0, "{values:?}");
    // The reported cost is the true objective of the returned plan.
    let last = *values.last().unwrap_or(&f64::NAN);
    assert!(
        (result.cost - last).abs() < 1e-6 * last.abs(),
        "{} vs {last}",
        result.cost
    );
    assert!((objective(&result.branches[0].s) - last).abs() < 1e-6 * last.abs());
}
