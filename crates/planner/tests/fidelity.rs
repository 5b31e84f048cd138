//! The planner in the closed loop's terms: a reserve the pins are a little inside is graded,
//! not a fallback; rows a standing ego cannot meet are relaxed to the hold; the
//! plans of a noisy approach stay feasible from replan to replan; confirmation keeps its
//! status between `p_release` and `p_confirm`, and crossing `p_confirm` does not demand a
//! harder brake than the comfortable tails prepared.

mod common;

use phantasis_model::{
    DetectorRates, ObjectKind, ObjectPrediction, PlanRequest, PlannerParams, Policy,
};
use phantasis_planner::{initial_pins, plan, SolvePath, Workspace};

/// A stationary object whose nearest face is at `face` (m) with position std `std` (m).
fn wall(id: u64, existence: f64, face: f64, std: f64, params: &PlannerParams) -> ObjectPrediction {
    let n = params.n;
    ObjectPrediction {
        id,
        existence,
        mean: vec![face; n],
        std: vec![std; n],
        speed: vec![0.0; n],
        present: None,
        kind: ObjectKind::Tracked,
    }
}

fn request(policy: Policy, pinned: Vec<f64>, objects: Vec<ObjectPrediction>) -> PlanRequest {
    PlanRequest {
        params: PlannerParams::default(),
        detector: DetectorRates::new(0.9, 0.6),
        policy,
        pinned,
        objects,
        confirmed: Vec::new(),
        crossing: None,
    }
}

/// The next plan's pins from a plan's points P..=2P, made monotone as the closed loop makes
/// them (the solver meets `v >= 0` to round-off).
fn carried(s: &[f64], params: &PlannerParams) -> Vec<f64> {
    let mut pins = s[params.pin..=2 * params.pin].to_vec();
    for i in 1..pins.len() {
        pins[i] = pins[i].max(pins[i - 1]);
    }
    pins
}

/// Pins at constant speed `v` (m/s) ending at `s_p` (m).
fn pins_at(s_p: f64, v: f64, params: &PlannerParams) -> Vec<f64> {
    (0..=params.pin)
        .map(|i| s_p - v * (params.pin - i) as f64 * params.ts)
        .collect()
}

#[test]
fn a_reserve_the_pins_are_a_little_inside_is_graded_by_the_closed_form() {
    // 10 m/s at s_P = 0: stopping point at b_safe 0.3·10 + 100/12 = 11.333 m. The object's
    // bound Z_P - d0 = (12.5 - 3·0.1) - 2 = 10.2 m is 1.133 m closer: the reserve is graded to
    // b = 10² / (2 (10.2 - 3)) = 6.944 m/s², within b_z = 8.
    let params = PlannerParams::default();
    let pinned = pins_at(0.0, 10.0, &params);
    let mut r = request(Policy::B, pinned, vec![wall(3, 1.0, 12.5, 0.1, &params)]);
    r.params.time_gap = 0.0; // the reserve alone binds
    let mut ws = Workspace::new();
    let result = plan(&r, &mut ws).unwrap();
    assert_eq!(result.policy, Policy::B, "{:?}", result.fallback);
    let stats = ws.last_stats().unwrap();
    assert!(stats.reserve_graded);
    common::check(&r, &result).unwrap();
    // The graded cone holds at the next plan's first pinned state (index 2P, backward speed)
    // with b = 6.944 and fails with b_safe: the plan used the extra deceleration.
    let s = &result.branches[0].s;
    let (p, ts) = (params.pin, params.ts);
    let v = (s[2 * p] - s[2 * p - 1]) / ts;
    let b: f64 = 100.0 / (2.0 * (10.2 - 3.0));
    assert!((b - 6.944_444).abs() < 1e-5);
    let stop = |b: f64| s[2 * p] + 0.3 * v + v * v / (2.0 * b);
    assert!(stop(b) <= 10.2 + 1e-6, "{}", stop(b));
    // Beyond b_z and the noise tolerance: 10 m/s with the bound 6 m ahead cannot stop
    // (0.3·10 + 100/16 = 9.25 m): plan Z, whose reason names the full brake.
    r.objects = vec![wall(3, 1.0, 8.3, 0.1, &params)];
    let result = plan(&r, &mut ws).unwrap();
    assert_eq!(result.policy, Policy::Z);
    let reason = result.fallback.unwrap();
    assert!(
        reason.starts_with(
            "object 3 is inside the pinned stopping distance: stopping point 9.250 m at 8 m/s²"
        ),
        "{reason}"
    );
    // Without a noise tolerance there is no grading: the first case is plan Z.
    r.params.noise_tol = 0.0;
    r.objects = vec![wall(3, 1.0, 12.5, 0.1, &params)];
    assert_eq!(plan(&r, &mut ws).unwrap().policy, Policy::Z);
}

#[test]
fn a_standing_ego_inside_its_gap_holds_by_exactly_its_violation() {
    // Standing at s = 10 m behind an object whose bound lo - d0 = (12.2 - 0.3) - 2 = 9.9 m:
    // inside by 0.1 m. No plan can move back: the rows are relaxed by 0.1 m and the plan is
    // the hold.
    let params = PlannerParams::default();
    let pinned = vec![10.0; params.pin + 1];
    let r = request(Policy::B, pinned, vec![wall(4, 1.0, 12.2, 0.1, &params)]);
    let mut ws = Workspace::new();
    let result = plan(&r, &mut ws).unwrap();
    assert_eq!(result.policy, Policy::B, "{:?}", result.fallback);
    assert_eq!(ws.last_stats().unwrap().path, SolvePath::Hold);
    assert!(
        (result.relaxed_m - 0.1).abs() < 1e-9,
        "{}",
        result.relaxed_m
    );
    assert!(result.branches[0].s.iter().all(|&s| s == 10.0));
    common::check(&r, &result).unwrap();
    // 1.6 m inside (stopped 0.4 m from the object's lower bound), far beyond noise_tol =
    // 0.5 m: with `standstill_hold` still the hold, relaxed by exactly 1.6 m (no motion
    // meets the rows; plan Z would stand still too).
    let mut r = r;
    r.objects = vec![wall(4, 1.0, 10.7, 0.1, &params)];
    let result = plan(&r, &mut ws).unwrap();
    assert_eq!(result.policy, Policy::B, "{:?}", result.fallback);
    assert_eq!(ws.last_stats().unwrap().path, SolvePath::Hold);
    assert!(
        (result.relaxed_m - 1.6).abs() < 1e-9,
        "{}",
        result.relaxed_m
    );
    assert!(result
        .branches
        .iter()
        .all(|b| b.s.iter().all(|&s| s == 10.0)));
    // Plan C too: every branch holds.
    r.policy = Policy::C;
    r.objects[0].existence = 0.5;
    let result = plan(&r, &mut ws).unwrap();
    assert_eq!(result.policy, Policy::C, "{:?}", result.fallback);
    assert!(result
        .branches
        .iter()
        .all(|b| b.s.iter().all(|&s| s == 10.0)));
    // Without it, beyond noise_tol is plan Z, and within it still the hold.
    r.params.standstill_hold = false;
    let result = plan(&r, &mut ws).unwrap();
    assert_eq!(result.policy, Policy::Z);
    assert!(result.fallback.is_some());
    r.objects = vec![wall(4, 0.5, 12.2, 0.1, &params)];
    assert_eq!(plan(&r, &mut ws).unwrap().policy, Policy::C);
    // A moving ego far inside is plan Z whatever `standstill_hold` says.
    r.params.standstill_hold = true;
    r.pinned = pins_at(10.0, 5.0, &params);
    r.objects = vec![wall(4, 1.0, 12.0, 0.1, &params)];
    assert_eq!(plan(&r, &mut ws).unwrap().policy, Policy::Z);
}

/// Replans of an approach to a stationary object whose measured face jitters from replan to
/// replan (normal, std `jitter` m, a seeded LCG), pins carried from each plan: the number of
/// fallbacks to plan Z before the ego stands.
fn noisy_approach(policy: Policy, existence: f64, params: PlannerParams, jitter: f64) -> usize {
    let mut pinned = initial_pins(0.0, 10.0, 0.0, &params);
    let mut ws = Workspace::new();
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut normal = || {
        // Box-Muller on a 64-bit LCG (Knuth's MMIX constants).
        let mut uniform = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (u1, u2) = (uniform(), uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    };
    let mut fallbacks = 0;
    let mut confirmed = Vec::new();
    for _ in 0..60 {
        let face = 40.0 + jitter * normal();
        let r = PlanRequest {
            params: params.clone(),
            detector: DetectorRates::new(0.9, 0.6),
            policy,
            pinned: pinned.clone(),
            objects: vec![wall(1, existence, face, 0.15, &params)],
            confirmed: confirmed.clone(),
            crossing: None,
        };
        let result = plan(&r, &mut ws).unwrap();
        if result.fallback.is_some() {
            fallbacks += 1;
        }
        confirmed = result.confirmed.clone();
        pinned = carried(&result.branches[0].s, &params);
    }
    fallbacks
}

#[test]
fn a_noisy_approach_keeps_its_plans_feasible_from_replan_to_replan() {
    // 10 m/s toward an object 40 m ahead whose face jitters by 0.1 m per replan. C rides its
    // Plan-Z reserve (the object stays uncertain) into a standstill on the bound, where the
    // jitter moves the bound back and forth; B approaches on its gap rows. With the graded
    // reserve and the noise tolerance no plan falls back; without them (noise_tol = 0) C's
    // plans become infeasible again and again.
    let params = PlannerParams::default();
    let strict = PlannerParams {
        noise_tol: 0.0,
        ..params.clone()
    };
    for policy in [Policy::C, Policy::B] {
        let tolerant = noisy_approach(policy, 0.3, params.clone(), 0.1);
        assert_eq!(tolerant, 0, "{policy}: {tolerant} fallbacks");
    }
    let without = noisy_approach(Policy::C, 0.3, strict, 0.1);
    assert!(
        without >= 5,
        "C: only {without} fallbacks without the tolerance"
    );
}

#[test]
fn confirmation_keeps_its_status_between_p_release_and_p_confirm() {
    // Existence 0.7 lies between p_release (0.2) and p_confirm (0.9): uncertain unless the
    // previous plan confirmed it.
    let params = PlannerParams::default();
    let pinned = initial_pins(0.0, 10.0, 0.0, &params);
    let mut r = request(Policy::C, pinned, vec![wall(9, 0.7, 60.0, 0.2, &params)]);
    let uncertain = plan(&r, &mut Workspace::new()).unwrap();
    assert_eq!(uncertain.branches.len(), 2);
    assert!(uncertain.confirmed.is_empty());
    common::check(&r, &uncertain).unwrap();
    r.confirmed = vec![9];
    let kept = plan(&r, &mut Workspace::new()).unwrap();
    assert_eq!(kept.branches.len(), 1, "confirmed: C reduces to one branch");
    assert_eq!(kept.confirmed, vec![9]);
    common::check(&r, &kept).unwrap();
    // Below p_release the previous status no longer counts.
    r.objects[0].existence = 0.15;
    let released = plan(&r, &mut Workspace::new()).unwrap();
    assert_eq!(released.branches.len(), 2);
    assert!(released.confirmed.is_empty());
    // A confirmed id that is no object of the request changes nothing.
    r.confirmed = vec![3];
    r.objects[0].existence = 0.7;
    let other = plan(&r, &mut Workspace::new()).unwrap();
    assert_eq!(other.branches, uncertain.branches);
    assert!(other.confirmed.is_empty());
}

/// Plan C through an approach whose object's existence rises across `p_confirm`, pins carried:
/// the largest deceleration of the executed (shared) segments after the threshold, m/s², and
/// whether every plan kept its tails within `b_comfort`.
fn across_confirmation(params: PlannerParams) -> (f64, bool) {
    let mut pinned = initial_pins(0.0, 12.0, 0.0, &params);
    let face = pinned[params.pin] + 30.0;
    let mut ws = Workspace::new();
    let (mut confirmed, mut after, mut comfortable) = (Vec::new(), 0.0f64, true);
    for p in [0.3, 0.5, 0.7, 0.85, 0.89, 0.91, 0.93, 0.95] {
        let r = PlanRequest {
            params: params.clone(),
            detector: DetectorRates::new(0.9, 0.6),
            policy: Policy::C,
            pinned: pinned.clone(),
            objects: vec![wall(1, p, face, 0.2, &params)],
            confirmed: confirmed.clone(),
            crossing: None,
        };
        let result = plan(&r, &mut ws).unwrap();
        assert_eq!(result.fallback, None);
        common::check(&r, &result).unwrap();
        comfortable &= ws.last_stats().unwrap().tails_comfortable;
        let b = &result.branches[0];
        if p >= params.p_confirm {
            after = after.max(
                -b.a[params.pin..2 * params.pin]
                    .iter()
                    .fold(0.0f64, |m, &a| m.min(a)),
            );
        }
        confirmed = result.confirmed.clone();
        pinned = carried(&b.s, &params);
    }
    (after, comfortable)
}

#[test]
fn crossing_p_confirm_demands_no_harder_brake_than_the_comfortable_tails_prepared() {
    // 12 m/s toward a stationary object 30 m ahead whose existence rises 0.3 → 0.95.
    // Confirmation moves the object's gap rows from branch B's tail onto every free index.
    // Branch B's tail kept them within b_comfort = 3 m/s², so the confirmed plan is feasible
    // with comfortable tails and its executed segment brakes at most b_comfort plus the
    // little more the shared points need to hold the tails there (0.5 m/s² here). Without
    // the comfortable tails (b_comfort = 0) the same approach brakes at more than 4 m/s² the
    // moment the object is confirmed.
    let params = PlannerParams::default();
    let (after, comfortable) = across_confirmation(params.clone());
    assert!(comfortable, "every plan kept its tails within b_comfort");
    assert!(
        after <= params.b_comfort + 0.5,
        "{after} m/s² after confirmation"
    );
    let (step, _) = across_confirmation(PlannerParams {
        b_comfort: 0.0,
        ..params.clone()
    });
    assert!(step > 4.0, "without comfortable tails: {step} m/s²");
}
