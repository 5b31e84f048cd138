//! Policies A, B, C and Z: which objects each branch treats as real, which the plan
//! considers for Plan Z, plan C's weights (paper eq. 5), and the Plan Z brake profile.
//!
//! | policy | branches | treats as real (gap rows) | considers (Plan-Z rows) |
//! |---|---|---|---|
//! | A | one | confirmed | confirmed |
//! | B | one | every object | every object |
//! | C | A and B | A: confirmed; B: confirmed + the most critical uncertain (B tail only) | every object |
//! | Z | none | — | — |
//!
//! A *hypothetical* object ([`ObjectKind::Hypothetical`]: a vehicle that may come out of a
//! hidden part of a crossing lane, Taş & Stiller 2018) is never confirmed nor uncertain:
//! A ignores it, B treats it as real (gap and Plan-Z rows), and C considers it for Plan Z
//! only (the 2018 method: the ego keeps a full brake before the conflict zone possible),
//! whatever its existence.
//!
//! An object is confirmed when `p >= p_confirm`, and stays confirmed while `p >= p_release`
//! when the previous plan confirmed it (the request's `confirmed` ids: hysteresis, so that a
//! missed detection or two of a real object do not switch it back to uncertain). The most
//! critical uncertain object has the smallest `lo_i` at the first index `i >= P` where it is
//! present (ties: the smaller id). Objects present at no free index are ignored by every
//! policy.
//!
//! Every branch's tail brakes at most `b_comfort` while a plan that does exists
//! ([`Setup::tail_decel`]); and the reserve of an object whose stopping distance the pins are
//! already inside is graded up to `b_z` ([`reserve`]; a hypothetical object's reserve is
//! `b_hypothetical` when set).
//!
//! At a crossing conflict ([`setup`]) the vehicle's own object gets no gap rows: A leaves it
//! out (the vehicle is taken to yield), B yields to it, and C's branches are the maneuvers it
//! is given (pass "A", yield "B", or both, undecided, weighted `1 - p_go` and `p_go`), their
//! rows placed by [`ConflictRows`] from the vehicle's occupancy under the hypothesis the rule
//! assumes.

use phantasis_model::{
    Branch, CrossingConflict, DetectorRates, Maneuver, ObjectKind, ObjectPrediction, PlanRequest,
    PlannerParams, Policy, Weighting, Weights,
};
use smallvec::{smallvec, SmallVec};

use crate::conflict::{clear_s, stop_s, Deadline, Intention, Occupancy};
use crate::grid::derivatives;

/// A short list of object indices (or one number per object): inline up to 8 entries, so
/// that a replan's setup allocates nothing for the object lists of an ordinary scene.
pub(crate) type Indices<T> = SmallVec<[T; 8]>;

/// Plan C's normalized branch weights for an uncertain object of existence `p`.
///
/// Paper eq. (5): `w_A = (1 - p)·p_TN + p·p_FP`, `w_B = p·p_TP + (1 - p)·p_FN`; with
/// `Weighting::Existence`, `w_A = 1 - p`, `w_B = p`. Both are divided by `w_A + w_B`. When
/// that sum is 0 (only for rates at 0 or 1 that carry no information), both get 1/2.
pub fn weights(p: f64, rates: &DetectorRates, weighting: Weighting) -> Weights {
    let (a, b) = match weighting {
        Weighting::Paper => (
            (1.0 - p) * rates.p_tn() + p * rates.fp,
            p * rates.tp + (1.0 - p) * rates.p_fn(),
        ),
        Weighting::Existence => (1.0 - p, p),
    };
    let sum = a + b;
    if sum > 0.0 && sum.is_finite() {
        Weights {
            a: a / sum,
            b: b / sum,
        }
    } else {
        Weights { a: 0.5, b: 0.5 }
    }
}

/// The pinned state at `t_P`: position (m), speed `v_pin = (s_P - s_{P-1})/ts` (m/s) and
/// acceleration `(s_P - 2 s_{P-1} + s_{P-2})/ts²` (m/s², 0 with a single interval of pins).
fn pinned_state(pinned: &[f64], ts: f64) -> (f64, f64, f64) {
    let p = pinned.len() - 1;
    let v = (pinned[p] - pinned[p - 1]) / ts;
    let a = if p >= 2 {
        (pinned[p] - 2.0 * pinned[p - 1] + pinned[p - 2]) / (ts * ts)
    } else {
        0.0
    };
    (pinned[p], v, a)
}

/// The smallest `τ` in `(0, len]` where `v0 + a0 τ + jerk τ²/2` reaches 0 from `v0 > 0`.
fn first_stop(v0: f64, a0: f64, jerk: f64, len: f64) -> Option<f64> {
    let roots: [f64; 2] = if jerk == 0.0 {
        [
            if a0 < 0.0 { -v0 / a0 } else { f64::INFINITY },
            f64::INFINITY,
        ]
    } else {
        let disc = a0 * a0 - 2.0 * jerk * v0;
        if disc < 0.0 {
            return None;
        }
        let sq = disc.sqrt();
        [(-a0 - sq) / jerk, (-a0 + sq) / jerk]
    };
    roots
        .into_iter()
        .filter(|&t| t > 0.0 && t <= len)
        .reduce(f64::min)
}

/// Plan Z: from the pinned state, brake fully, at `b_z`, with the acceleration moving toward
/// `-b_z` at jerk at most `j_z` until standstill, then hold. `s_0..=s_P` are the pins.
pub fn plan_z(pinned: &[f64], params: &PlannerParams) -> Branch {
    let ts = params.ts;
    let p = pinned.len() - 1;
    let (s0, v0, a0) = pinned_state(pinned, ts);
    // Piecewise-constant jerk: ramp toward -b_z, then constant deceleration.
    let target = -params.b_z;
    let ramp_jerk = if a0 > target { -params.j_z } else { params.j_z };
    let ramp_len = (a0 - target).abs() / params.j_z;
    let mut segments: Vec<(f64, f64, f64, f64, f64)> = Vec::with_capacity(3); // (t_start, s, v, a, jerk)
    let mut stop: Option<(f64, f64)> = None; // (time, position)
    let (mut t, mut s, mut v, mut a) = (0.0, s0, v0, a0);
    for (jerk, len) in [(ramp_jerk, ramp_len), (0.0, f64::INFINITY)] {
        if v <= 0.0 && a <= 0.0 {
            stop = Some((t, s));
            break;
        }
        segments.push((t, s, v, a, jerk));
        if let Some(tau) = first_stop(v, a, jerk, len) {
            let pos = s + v * tau + a * tau * tau / 2.0 + jerk * tau.powi(3) / 6.0;
            stop = Some((t + tau, pos));
            break;
        }
        s += v * len + a * len * len / 2.0 + jerk * len.powi(3) / 6.0;
        v += a * len + jerk * len * len / 2.0;
        a += jerk * len;
        t += len;
    }
    let mut seq: Vec<f64> = pinned.to_vec();
    for i in p + 1..params.n {
        let time = (i - p) as f64 * ts;
        let value = match stop {
            Some((t_stop, pos)) if time >= t_stop => pos,
            _ => match segments.iter().rev().find(|seg| seg.0 <= time) {
                Some(&(t0, s0, v0, a0, jerk)) => {
                    let tau = time - t0;
                    s0 + v0 * tau + a0 * tau * tau / 2.0 + jerk * tau.powi(3) / 6.0
                }
                None => s0,
            },
        };
        seq.push(value);
    }
    let (v, a, j) = derivatives(&seq, ts);
    Branch {
        name: "Z".into(),
        weight: 1.0,
        s: seq,
        v,
        a,
        j,
    }
}

/// One branch of a policy: which objects are real for it and from which index.
#[derive(Debug, Clone)]
pub(crate) struct BranchSpec {
    /// "A" or "B".
    pub name: &'static str,
    /// Its normalized weight.
    pub weight: f64,
    /// `(object index, first index of its gap rows)` of every object it treats as real.
    pub real: Indices<(usize, usize)>,
    /// Its maneuver at the request's crossing conflict: the pass row or the yield rows.
    pub maneuver: Option<Maneuver>,
}

/// What a policy asks of the optimization.
#[derive(Debug, Clone)]
pub(crate) struct Setup {
    /// The branches, in output order.
    pub branches: SmallVec<[BranchSpec; 2]>,
    /// Indices of the objects the plan considers (Plan-Z rows).
    pub considered: Indices<usize>,
    /// Plan C's normalized weights when it has two branches.
    pub weights: Option<Weights>,
    /// Largest deceleration of every branch's tail, m/s² (positive): `b_comfort` (at most
    /// `-a_min`), or `-a_min` when the bound is off or no plan keeps to it.
    pub tail_decel: f64,
    /// The rows of the request's crossing conflict, when a branch has a maneuver.
    pub conflict: Option<ConflictRows>,
}

/// Where the rows of a crossing conflict go (see [`crate::conflict`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ConflictRows {
    /// The vehicle's track id.
    pub vehicle: u64,
    /// The pass row: the ego's front at least here (m, absolute) at this support point;
    /// `None` when the vehicle arrives beyond the horizon (or never).
    pub pass: Option<(f64, usize)>,
    /// The yield rows: the ego's front before this (m, absolute) at the support points from
    /// the first to the last; `None` when the vehicle arrives beyond the horizon.
    pub yield_rows: Option<(f64, usize, usize)>,
}

impl ConflictRows {
    /// The rows of a request's conflict for a vehicle that goes or yields; a deadline before
    /// `t_0` becomes a row at index 0.
    pub fn of(conflict: &CrossingConflict, params: &PlannerParams, intention: Intention) -> Self {
        let occupancy = Occupancy::of(conflict, params.truncation_k, intention);
        let pass = match occupancy.deadline(params) {
            Deadline::None => None,
            Deadline::Past => Some((clear_s(conflict), 0)),
            Deadline::At(i) => Some((clear_s(conflict), i)),
        };
        let yield_rows = occupancy
            .yield_window(params)
            .map(|(first, last)| (stop_s(conflict, params), first, last));
        ConflictRows {
            vehicle: conflict.object,
            pass,
            yield_rows,
        }
    }

    /// Whether the vehicle arrives beyond the horizon (or never): no rows at all.
    pub fn is_empty(&self) -> bool {
        self.pass.is_none() && self.yield_rows.is_none()
    }
}

/// Whether tracked object `k` of a request counts as confirmed: its existence is at least
/// `p_confirm`, or at least `p_release` and the previous plan confirmed it.
pub(crate) fn is_confirmed(request: &PlanRequest, k: usize) -> bool {
    let o = &request.objects[k];
    let p = &request.params;
    o.kind == ObjectKind::Tracked
        && (o.existence >= p.p_confirm
            || (o.existence >= p.p_release && request.confirmed.contains(&o.id)))
}

/// The ids of the tracked objects a request treats as confirmed, ascending, into `ids`
/// (cleared first; no allocation when its capacity suffices).
pub(crate) fn confirmed_ids_into(request: &PlanRequest, ids: &mut Vec<u64>) {
    ids.clear();
    ids.extend(
        (0..request.objects.len())
            .filter(|&k| is_confirmed(request, k))
            .map(|k| request.objects[k].id),
    );
    ids.sort_unstable();
}

/// The lower bound `mean_i - k·std_i` (m, absolute).
fn lo(object: &ObjectPrediction, i: usize, params: &PlannerParams) -> f64 {
    object.mean[i] - params.truncation_k * object.std[i]
}

/// The most critical uncertain object among `candidates` (indices into `objects`).
pub(crate) fn most_critical(
    objects: &[ObjectPrediction],
    candidates: &[usize],
    params: &PlannerParams,
) -> Option<usize> {
    let key = |k: usize| {
        let o = &objects[k];
        let first = (params.pin..params.n)
            .find(|&i| o.is_present(i))
            .unwrap_or(params.pin);
        (lo(o, first, params), o.id)
    };
    candidates.iter().copied().min_by(|&x, &y| {
        let (kx, ky) = (key(x), key(y));
        kx.0.total_cmp(&ky.0).then(kx.1.cmp(&ky.1))
    })
}

/// The setup of policy A, B or C for a validated request (`None` for plan Z, which has no
/// optimization). With a crossing conflict, `maneuver` and `intention` are plan C's (the
/// selection rule's choice and the hypothesis its rows assume; A ignores them, B takes the
/// vehicle to go); without one they are ignored.
///
/// At a crossing conflict the vehicle's own object, if the request has it, gets no gap rows:
/// policy A takes the vehicle to yield and leaves it out altogether; B yields to it (its
/// single branch "B" has the yield rows; the pass row instead when `maneuver` is pass, for
/// an ego that can no longer yield) and keeps its Plan-Z rows; C plans the maneuver it
/// is given: pass (one branch "A" with the pass row), yield (one branch "B" with the yield
/// rows) or undecided (both, weighted `1 - p_go` and `p_go`), and keeps the vehicle's Plan-Z
/// rows. With a conflict plan C's branches are the maneuvers, so an uncertain object gets
/// Plan-Z rows only, like a hypothetical one.
pub(crate) fn setup(
    request: &PlanRequest,
    maneuver: Maneuver,
    intention: Intention,
) -> Option<Setup> {
    let params = &request.params;
    let pin = params.pin;
    let conflict = crate::conflict::active(request);
    let vehicle = conflict.and_then(|c| {
        request
            .objects
            .iter()
            .position(|o| o.id == c.object && o.kind == ObjectKind::Tracked)
    });
    let present: Indices<usize> = (0..request.objects.len())
        .filter(|&k| (pin + 1..params.n).any(|i| request.objects[k].is_present(i)))
        .collect();
    let (hypothetical, tracked): (Indices<usize>, Indices<usize>) = present
        .iter()
        .copied()
        .partition(|&k| request.objects[k].kind == ObjectKind::Hypothetical);
    let (confirmed, uncertain): (Indices<usize>, Indices<usize>) = tracked
        .iter()
        .copied()
        .filter(|&k| Some(k) != vehicle)
        .partition(|&k| is_confirmed(request, k));
    // Hypothetical objects: real for B, Plan-Z rows only for C, ignored by A.
    let considered_c: Indices<usize> = tracked.iter().chain(&hypothetical).copied().collect();
    let free = pin + 1;
    let real = |ks: &[usize]| ks.iter().map(|&k| (k, free)).collect::<Indices<_>>();
    let tail_decel = if params.b_comfort > 0.0 {
        params.b_comfort.min(-params.a_min)
    } else {
        -params.a_min
    };
    let branch = |name, weight, real, maneuver| BranchSpec {
        name,
        weight,
        real,
        maneuver,
    };
    let intention = match request.policy {
        Policy::C => intention,
        _ => Intention::Goes,
    };
    let rows = conflict.map(|c| ConflictRows::of(c, params, intention));
    let single = |name, real, maneuver: Option<Maneuver>| Setup {
        branches: smallvec![branch(name, 1.0, real, maneuver)],
        considered: Indices::new(),
        weights: None,
        tail_decel,
        conflict: maneuver.and(rows),
    };
    let not_vehicle = |ks: &[usize]| -> Indices<usize> {
        ks.iter().copied().filter(|&k| Some(k) != vehicle).collect()
    };
    Some(match (request.policy, conflict) {
        (Policy::Z, _) => return None,
        (Policy::A, _) => Setup {
            considered: confirmed.clone(),
            ..single("A", real(&confirmed), None)
        },
        (Policy::B, None) => Setup {
            considered: present.clone(),
            ..single("B", real(&present), None)
        },
        (Policy::B, Some(_)) => {
            let own = match maneuver {
                Maneuver::Pass => Maneuver::Pass,
                Maneuver::Yield | Maneuver::Undecided => Maneuver::Yield,
            };
            Setup {
                considered: present.clone(),
                ..single("B", real(&not_vehicle(&present)), Some(own))
            }
        }
        (Policy::C, Some(c)) => match maneuver {
            Maneuver::Pass => Setup {
                considered: considered_c,
                ..single("A", real(&confirmed), Some(Maneuver::Pass))
            },
            Maneuver::Yield => Setup {
                considered: considered_c,
                ..single("B", real(&confirmed), Some(Maneuver::Yield))
            },
            Maneuver::Undecided => {
                let w = Weights {
                    a: 1.0 - c.p_go,
                    b: c.p_go,
                };
                Setup {
                    branches: smallvec![
                        branch("A", w.a, real(&confirmed), Some(Maneuver::Pass)),
                        branch("B", w.b, real(&confirmed), Some(Maneuver::Yield)),
                    ],
                    considered: considered_c,
                    weights: Some(w),
                    tail_decel,
                    conflict: rows,
                }
            }
        },
        (Policy::C, None) => match most_critical(&request.objects, &uncertain, params) {
            None => Setup {
                considered: considered_c,
                ..single("A", real(&confirmed), None)
            },
            Some(critical) => {
                let w = weights(
                    request.objects[critical].existence,
                    &request.detector,
                    params.weighting,
                );
                let mut real_b = real(&confirmed);
                real_b.push((critical, 2 * pin + 1));
                Setup {
                    branches: smallvec![
                        branch("A", w.a, real(&confirmed), None),
                        branch("B", w.b, real_b, None),
                    ],
                    considered: considered_c,
                    weights: Some(w),
                    tail_decel,
                    conflict: None,
                }
            }
        },
    })
}

/// The reserve deceleration of every considered object, in the order of `considered`, m/s²:
/// its base reserve `b` (`b_hypothetical`, when set, for a hypothetical object; `b_safe`
/// otherwise), unless the pins are already inside the object's stopping distance at `b`,
/// `s_P + t_react · v_pin + v_pin² / (2 b) > Z_P - d0` (beyond the solution check's
/// relative tolerance, 1e-6 of the terms' magnitude, so that a state kept exactly on its
/// bound by an active cone passes; `Z_P` is [`stop_bound`] at `P`). Such a reserve is
/// graded: `v_pin² / (2 (Z_P - d0 - s_P - t_react · v_pin))`, the deceleration with
/// which the pins are on the bound, when that is at most `b_z`; a new measurement that puts
/// an object a little closer than the previous plan assumed so costs a little more
/// deceleration, not the fallback. Beyond `b_z`, pins whose `b_z` stopping point is past the
/// bound by at most `noise_tol` get `b_z` (the rows are then relaxed where the problem is
/// built); pins standing still get `b_z` whatever the distance when `standstill_hold` is on
/// (the hold is then the plan); anything else is `Err` with the reason: plan Z. With
/// `noise_tol = 0` no reserve of moving pins is graded.
///
/// [`stop_bound`]: crate::constraints::stop_bound
pub(crate) fn reserve(request: &PlanRequest, considered: &[usize]) -> Result<Reserve, String> {
    let params = &request.params;
    let pin = params.pin;
    let (s, v, _) = pinned_state(&request.pinned, params.ts);
    let allowed = params.noise_tol > 0.0;
    let mut graded = false;
    let decel = considered
        .iter()
        .map(|&k| {
            let o = &request.objects[k];
            let base = match o.kind {
                ObjectKind::Hypothetical => params.b_hypothetical.unwrap_or(params.b_safe),
                ObjectKind::Tracked => params.b_safe,
            };
            if !o.is_present(pin) {
                return Ok(base);
            }
            let bound = crate::constraints::stop_bound(o, pin, params) - params.d0;
            let stop_at = |b: f64| s + params.t_react * v + v * v / (2.0 * b);
            // The tolerance of the solution check: a previous plan that kept this state
            // exactly on its Plan-Z bound (an active cone) must not fail here by round-off.
            let tol = crate::constraints::CHECK_TOL * (1.0 + stop_at(base).abs() + bound.abs());
            if stop_at(base) <= bound + tol {
                return Ok(base);
            }
            let room = bound - s - params.t_react * v;
            let needed = if room > 0.0 { v * v / (2.0 * room) } else { f64::INFINITY };
            graded = allowed;
            if params.standstill_hold && v <= 0.0 {
                // Standing inside the bound: the hold is the plan (the rows relaxed to it).
                graded = true;
                Ok(params.b_z)
            } else if allowed && needed <= params.b_z {
                Ok(needed)
            } else if allowed && stop_at(params.b_z) - bound <= params.noise_tol {
                Ok(params.b_z)
            } else {
                let b = if allowed { params.b_z } else { base };
                Err(format!(
                    "object {} is inside the pinned stopping distance: stopping point {:.3} m at {b} m/s² is beyond its bound {bound:.3} m",
                    o.id,
                    stop_at(b),
                ))
            }
        })
        .collect::<Result<Indices<f64>, String>>()?;
    Ok(Reserve { decel, graded })
}

/// The reserve decelerations of a setup's considered objects ([`reserve`]).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Reserve {
    /// Per considered object, m/s².
    pub decel: Indices<f64>,
    /// Whether any was graded above its base reserve.
    pub graded: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_are_the_papers_eq_5() {
        // p = 0.3, tp = 0.9, fp = 0.1: w_A = 0.7·0.9 + 0.3·0.1 = 0.66, w_B = 0.3·0.9 + 0.7·0.1 = 0.34.
        let w = weights(0.3, &DetectorRates::new(0.9, 0.1), Weighting::Paper);
        assert!((w.a - 0.66).abs() < 1e-12 && (w.b - 0.34).abs() < 1e-12);
        // p = 0.5, tp = 0.9, fp = 0.6: w_A = 0.5·0.4 + 0.5·0.6 = 0.5, w_B = 0.5·0.9 + 0.5·0.1 = 0.5;
        // p = 0.8: w_A = 0.2·0.4 + 0.8·0.6 = 0.56, w_B = 0.8·0.9 + 0.2·0.1 = 0.74, sum 1.3.
        let rates = DetectorRates::new(0.9, 0.6);
        let w = weights(0.5, &rates, Weighting::Paper);
        assert!((w.a - 0.5).abs() < 1e-12 && (w.b - 0.5).abs() < 1e-12);
        let w = weights(0.8, &rates, Weighting::Paper);
        assert!((w.a - 0.56 / 1.3).abs() < 1e-12 && (w.b - 0.74 / 1.3).abs() < 1e-12);
        let w = weights(0.8, &rates, Weighting::Existence);
        assert!((w.a - 0.2).abs() < 1e-12 && (w.b - 0.8).abs() < 1e-12);
        // Given tn and fn are used as given.
        let rates = DetectorRates {
            tp: 0.7,
            fp: 0.2,
            tn: Some(0.8),
            fn_: Some(0.3),
        };
        let w = weights(0.4, &rates, Weighting::Paper);
        let (a, b) = (0.6 * 0.8 + 0.4 * 0.2, 0.4 * 0.7 + 0.6 * 0.3);
        assert!((w.a - a / (a + b)).abs() < 1e-12 && (w.b - b / (a + b)).abs() < 1e-12);
    }

    #[test]
    fn plan_z_brakes_at_the_full_brake_with_limited_jerk_and_holds() {
        let params = PlannerParams {
            n: 60,
            pin: 2,
            ts: 0.1,
            ..PlannerParams::default()
        };
        assert_eq!(
            params.b_z, -params.a_min,
            "plan Z brakes at the plans' full brake"
        );
        // 10 m/s, no acceleration: ramp to -8 in τ = 8/30 s (jerk -30), then -8 until
        // standstill. Closed form: the ramp covers 10τ - 30τ³/6 and leaves 10 - 15τ² m/s,
        // then v²/16 m at -8 m/s².
        let pinned = [0.0, 1.0, 2.0];
        let z = plan_z(&pinned, &params);
        assert_eq!(&z.s[..3], &pinned);
        let tau: f64 = 8.0 / 30.0;
        let v_end = 10.0 - 15.0 * tau * tau;
        let stop = 2.0 + 10.0 * tau - 5.0 * tau.powi(3) + v_end * v_end / 16.0;
        assert!(
            (z.s.last().unwrap() - stop).abs() < 1e-9,
            "{} vs {stop}",
            z.s.last().unwrap()
        );
        // At t_P + 0.1 s: 10·0.1 - 30·0.1³/6.
        assert!((z.s[3] - (2.0 + 1.0 - 0.005)).abs() < 1e-12);
        assert!(z.v.iter().all(|&v| v >= -1e-12));
        assert!(z.a.iter().all(|&a| a >= -params.b_z - 1e-9));
        assert!(
            z.a.iter().any(|&a| a < -params.b_z + 1e-6),
            "it reaches the full brake"
        );
        // Braking sets in with jerk at most j_z (the stop itself is a jump of a to 0).
        assert!(z.j.iter().all(|&j| j >= -params.j_z - 1e-6));
        // Braking at 20 m/s² at 7 m/s: the deceleration eases to 8 m/s² at jerk +30 over
        // 12/30 s, leaving v = 7 - 20τ + 15τ², then stops at 8 m/s².
        let pinned = [0.0, 0.9, 1.6];
        let z = plan_z(&pinned, &params);
        let tau: f64 = 12.0 / 30.0;
        let v_end = 7.0 - 20.0 * tau + 15.0 * tau * tau;
        let stop = 1.6 + 7.0 * tau - 10.0 * tau * tau + 5.0 * tau.powi(3) + v_end * v_end / 16.0;
        assert!(
            (z.s.last().unwrap() - stop).abs() < 1e-9,
            "{} vs {stop}",
            z.s.last().unwrap()
        );
        assert!(z.v.iter().all(|&v| v >= -1e-12));
        // With b_z = b_safe = 6 it brakes at 6: ramp of 0.2 s, 1.96 m, then 9.4²/12 m.
        let soft = PlannerParams {
            b_z: 6.0,
            ..params.clone()
        };
        let z = plan_z(&[0.0, 1.0, 2.0], &soft);
        let stop = 2.0 + 1.96 + 9.4 * 9.4 / 12.0;
        assert!((z.s.last().unwrap() - stop).abs() < 1e-9);
        // Standing still: holds at s_P.
        let z = plan_z(&[5.0, 5.0, 5.0], &params);
        assert!(z.s.iter().all(|&s| s == 5.0));
    }

    fn object(id: u64, p: f64, mean: f64, first: usize, n: usize) -> ObjectPrediction {
        ObjectPrediction {
            id,
            existence: p,
            mean: vec![mean; n],
            std: vec![0.5; n],
            speed: vec![0.0; n],
            present: Some((0..n).map(|i| i >= first).collect()),
            kind: phantasis_model::ObjectKind::Tracked,
        }
    }

    #[test]
    fn hypothetical_objects_are_plan_z_rows_for_c_real_for_b_and_ignored_by_a() {
        let params = PlannerParams::default();
        let n = params.n;
        let mut hypo = object(1000, 1.0, 40.0, 0, n);
        hypo.kind = ObjectKind::Hypothetical;
        let objects = vec![
            object(3, 0.95, 60.0, 0, n),
            object(4, 0.3, 50.0, 0, n),
            hypo,
        ];
        let request = |policy| PlanRequest {
            params: params.clone(),
            detector: DetectorRates::new(0.9, 0.1),
            policy,
            pinned: vec![0.0, 1.0, 2.0],
            objects: objects.clone(),
            confirmed: Vec::new(),
            crossing: None,
        };
        let real_of =
            |s: &Setup, b: usize| s.branches[b].real.iter().map(|r| r.0).collect::<Vec<_>>();
        let a = setup(&request(Policy::A), Maneuver::Undecided, Intention::Goes).unwrap();
        assert_eq!((real_of(&a, 0), a.considered.to_vec()), (vec![0], vec![0]));
        let b = setup(&request(Policy::B), Maneuver::Undecided, Intention::Goes).unwrap();
        assert_eq!(
            (real_of(&b, 0), b.considered.to_vec()),
            (vec![0, 1, 2], vec![0, 1, 2])
        );
        // C: the hypothetical object (existence 1) is neither confirmed nor the critical
        // uncertain object (which is object 4, not the nearer hypothetical at 40 m).
        let c = setup(&request(Policy::C), Maneuver::Undecided, Intention::Goes).unwrap();
        assert_eq!(real_of(&c, 0), vec![0]);
        assert_eq!(real_of(&c, 1), vec![0, 1]);
        assert_eq!(c.considered.to_vec(), vec![0, 1, 2]);
        // With only the hypothetical object, C is one branch with its Plan-Z rows.
        let mut alone = request(Policy::C);
        alone.objects = vec![objects[2].clone()];
        let c = setup(&alone, Maneuver::Undecided, Intention::Goes).unwrap();
        assert_eq!(c.branches.len(), 1);
        assert!(c.branches[0].real.is_empty());
        assert_eq!(c.considered.to_vec(), vec![0]);
    }

    #[test]
    fn most_critical_uses_the_first_present_index_and_breaks_ties_by_id() {
        let params = PlannerParams::default();
        let n = params.n;
        let mut objects = vec![object(9, 0.3, 60.0, 0, n), object(4, 0.3, 40.0, 30, n)];
        // Object 4 is present only from index 30, but there its bound is the smallest.
        assert_eq!(most_critical(&objects, &[0, 1], &params), Some(1));
        objects[1].mean[30] = 80.0;
        assert_eq!(most_critical(&objects, &[0, 1], &params), Some(0));
        let objects = vec![object(9, 0.3, 50.0, 0, n), object(4, 0.6, 50.0, 0, n)];
        assert_eq!(most_critical(&objects, &[0, 1], &params), Some(1));
    }
}
