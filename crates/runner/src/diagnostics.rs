//! Why a run went as it did: what the records of one run say about its suspect, its plan-Z
//! fallbacks and whether its collision could have been avoided (world.md, "Metrics of one
//! run"). Like the metrics, these are functions of the recorded run (with the instance it
//! ran: the suspect's script, the planner's settings and the time grid) and never feed back
//! into the loop; the suspect's track is found by its ground-truth origin, for the records
//! only.
//!
//! - The suspect's **first detection** (the first sensor cycle with a detection of its
//!   origin) and its **entry into the object list** (the first cycle at which a published
//!   track carries its origin, [`phantasis_model::Track::published_us`]): the time, the
//!   distance of its rear ahead of the ego's front bumper along the path (ground truth), and
//!   the time to collision there (distance over closing speed; `inf` when not closing or
//!   already overlapping).
//! - The time its existence first reached `planner.p_confirm`, and how many times its track
//!   was lost and born again (a new track id with its origin after the previous one was
//!   deleted).
//! - Plan-Z fallbacks by reason ([`plan_z_reason`]) and the replans whose rows the planner
//!   relaxed within `noise_tol` (`PlanResult::relaxed_m > 0`).
//! - **Avoidable** (a real suspect only): from the ego's state (front `s₀`, speed `v₀`,
//!   acceleration `a₀`) at the suspect's entry into the object list `t_L`, the ego keeps
//!   `a₀` through the loop's latency `λ = (t_R − t_L) + P·ts + accel_lag_s` (the wait until
//!   the next replan `t_R`, the pinned segment before that plan acts, the vehicle's
//!   acceleration lag), then brakes: its acceleration moves to `−b_z` at jerk `j_z` and
//!   stays there until standstill. The run is avoidable when, at every step from `t_L` to
//!   the end of the episode at which the suspect (ground truth, from its script) is in the
//!   ego lane and not wholly behind the ego, that front stays behind the suspect's rear. A
//!   real suspect that never entered the object list is not avoidable (the planner never
//!   knew of it).

use phantasis_model::time::micros_to_secs;
use phantasis_model::{Micros, ObjectScript, Origin, PhantomSource, PlanResult};
use phantasis_scenario::Instance;
use phantasis_sim::{object_path_state, phantom_path_state, ReferencePath};
use serde::{Deserialize, Serialize};

use crate::frame::{in_lane, Episode, Frame, ObjectFrame, SensorRecord};

/// Pins closer together than this, m, stand still.
pub const STANDSTILL_M: f64 = 1e-6;

/// Why a replan fell back to plan Z.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanZReason {
    /// The request was infeasible: the pinned state inside an object's stopping distance
    /// (`object ... is inside the pinned stopping distance`), or even the full brake
    /// violating rows beyond the noise tolerance (`infeasible: ...`).
    Infeasible,
    /// The solver failed (`solver status ...`) or its solution violated a row (`solution
    /// violates ...`).
    Solver,
    /// Any fallback whose pins stand still: the ego holds at standstill.
    Standstill,
}

/// The reason of `result`'s fallback to plan Z (`None` when it did not fall back): a
/// fallback whose pins `s_0..=s_P` (`pin` = P, the first points of plan Z) span at most
/// [`STANDSTILL_M`] holds at standstill whatever its reason; else the reason's text decides.
pub fn plan_z_reason(result: &PlanResult, pin: usize) -> Option<PlanZReason> {
    let reason = result.fallback.as_deref()?;
    let still = result.branches.first().is_some_and(|z| {
        let pins = &z.s[..=pin.min(z.s.len().saturating_sub(1))];
        pins.iter().fold(f64::NEG_INFINITY, |m, &s| m.max(s))
            - pins.iter().fold(f64::INFINITY, |m, &s| m.min(s))
            <= STANDSTILL_M
    });
    Some(if still {
        PlanZReason::Standstill
    } else if reason.starts_with("infeasible")
        || reason.contains("inside the pinned stopping distance")
    {
        PlanZReason::Infeasible
    } else {
        PlanZReason::Solver
    })
}

/// Everything [`compute`] finds (`None`: the run has no such moment).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// Whether a full brake from the state at the suspect's entry into the object list,
    /// the loop's latency included, keeps the ego behind it (real suspects only).
    pub avoidable: Option<bool>,
    /// Time of the suspect's first detection, s.
    pub detect_t: Option<f64>,
    /// The suspect's rear ahead of the ego's front bumper at its first detection, m.
    pub detect_dist: Option<f64>,
    /// Time to collision at its first detection, s (`inf` when not closing).
    pub detect_ttc: Option<f64>,
    /// Time the suspect entered the planner's object list, s.
    pub listed_t: Option<f64>,
    /// The suspect's rear ahead of the ego's front bumper at its entry into the list, m.
    pub listed_dist: Option<f64>,
    /// Time to collision at its entry into the list, s (`inf` when not closing).
    pub listed_ttc: Option<f64>,
    /// Time the suspect's existence first reached `planner.p_confirm`, s.
    pub confirm_t: Option<f64>,
    /// Times the suspect's track was lost and born again.
    pub track_rebirths: u32,
    /// Plan-Z fallbacks of an infeasible request.
    pub plan_z_infeasible: u32,
    /// Plan-Z fallbacks of a failed solve.
    pub plan_z_solver: u32,
    /// Plan-Z fallbacks while holding at standstill.
    pub plan_z_standstill: u32,
    /// Replans whose rows the planner relaxed within its noise tolerance.
    pub relaxed_count: u32,
}

/// The suspect's script: a real object or a phantom source.
#[derive(Clone, Copy)]
enum Script<'a> {
    Real(&'a ObjectScript),
    Phantom(&'a PhantomSource),
}

impl Script<'_> {
    /// The suspect's rear (m, arc length) and along-path speed (m/s) at `t_s`, when it is
    /// in the world (a real object) or active (a phantom).
    fn rear_and_speed(
        self,
        t_s: f64,
        path: &ReferencePath,
        lane_width_m: f64,
    ) -> Option<(f64, f64)> {
        match self {
            Script::Real(o) => {
                ObjectFrame::of(o, t_s, path, lane_width_m).map(|f| (f.rear_s, f.speed_along_mps))
            }
            Script::Phantom(g) => {
                phantom_path_state(g, t_s).map(|st| (st.s_m - 0.5 * g.length_m, st.speed_along_mps))
            }
        }
    }
}

fn script(instance: &Instance) -> Option<Script<'_>> {
    let id = instance.suspect.id;
    if instance.suspect.real {
        instance
            .objects
            .iter()
            .rev()
            .find(|o| o.id == id)
            .map(Script::Real)
    } else {
        instance
            .phantoms
            .iter()
            .rev()
            .find(|g| g.id == id)
            .map(Script::Phantom)
    }
}

/// The frame at `t_us` (frames are every `dt` from 0).
fn frame_at(frames: &[Frame], t_us: Micros) -> Option<&Frame> {
    let dt = frames.get(1).map_or(1, |f| f.t_us.max(1));
    frames
        .get(usize::try_from(t_us / dt).ok()?)
        .filter(|f| f.t_us == t_us)
}

/// Time (s), distance (m) and time to collision (s) of the suspect at `t_us`.
fn moment(
    t_us: Option<Micros>,
    frames: &[Frame],
    suspect: Option<Script<'_>>,
    path: Option<&ReferencePath>,
    lane_width_m: f64,
) -> (Option<f64>, Option<f64>, Option<f64>) {
    let Some(t_us) = t_us else {
        return (None, None, None);
    };
    let t_s = micros_to_secs(t_us);
    let place = frame_at(frames, t_us)
        .zip(suspect.zip(path))
        .and_then(|(f, (s, path))| {
            let (rear, speed) = s.rear_and_speed(t_s, path, lane_width_m)?;
            let dist = rear - f.ego_front_s;
            let closing = f.ego.v - speed;
            let ttc = if dist >= 0.0 && closing > 0.0 {
                dist / closing
            } else {
                f64::INFINITY
            };
            Some((dist, ttc))
        });
    (Some(t_s), place.map(|p| p.0), place.map(|p| p.1))
}

/// The ego's front under the latency and then the full brake: constant-jerk phases from
/// `(s, v, a)`, holding at the first standstill.
#[derive(Debug, Clone)]
pub struct FullBrake {
    /// `(start τ, s, v, a, jerk)` of every phase entered before standstill.
    phases: Vec<(f64, f64, f64, f64, f64)>,
    /// `(τ, s)` of the standstill, if reached.
    stop: Option<(f64, f64)>,
}

impl FullBrake {
    /// From front `s_m`, speed `v_mps` and acceleration `a_mps2`: `a` held for
    /// `latency_s`, then moved to `-b_z_mps2` at jerk `j_z_mps3` and held.
    pub fn new(
        s_m: f64,
        v_mps: f64,
        a_mps2: f64,
        latency_s: f64,
        j_z_mps3: f64,
        b_z_mps2: f64,
    ) -> FullBrake {
        let ramp_jerk = if a_mps2 > -b_z_mps2 {
            -j_z_mps3
        } else {
            j_z_mps3
        };
        let ramp_s = (a_mps2 + b_z_mps2).abs() / j_z_mps3;
        let mut phases = Vec::new();
        let (mut t, mut s, mut v, mut a) = (0.0, s_m, v_mps.max(0.0), a_mps2);
        for (jerk, len) in [(0.0, latency_s), (ramp_jerk, ramp_s), (0.0, f64::INFINITY)] {
            if v <= 0.0 && a <= 0.0 {
                return FullBrake {
                    phases,
                    stop: Some((t, s)),
                };
            }
            phases.push((t, s, v, a, jerk));
            // The first τ in (0, len] at which v + a τ + jerk τ²/2 reaches 0.
            let roots = if jerk == 0.0 {
                [if a < 0.0 { -v / a } else { f64::INFINITY }, f64::INFINITY]
            } else {
                let disc = (a * a - 2.0 * jerk * v).max(0.0).sqrt();
                [(-a - disc) / jerk, (-a + disc) / jerk]
            };
            if let Some(tau) = roots
                .into_iter()
                .filter(|&r| r > 0.0 && r <= len)
                .reduce(f64::min)
            {
                let at = s + v * tau + a * tau * tau / 2.0 + jerk * tau.powi(3) / 6.0;
                return FullBrake {
                    phases,
                    stop: Some((t + tau, at)),
                };
            }
            s += v * len + a * len * len / 2.0 + jerk * len.powi(3) / 6.0;
            v += a * len + jerk * len * len / 2.0;
            a += jerk * len;
            t += len;
        }
        FullBrake { phases, stop: None }
    }

    /// The front at `tau_s` after the start, m.
    pub fn position(&self, tau_s: f64) -> f64 {
        if let Some((t_stop, s_stop)) = self.stop {
            if tau_s >= t_stop {
                return s_stop;
            }
        }
        match self.phases.iter().rev().find(|p| p.0 <= tau_s) {
            Some(&(t0, s, v, a, jerk)) => {
                let tau = tau_s - t0;
                s + v * tau + a * tau * tau / 2.0 + jerk * tau.powi(3) / 6.0
            }
            None => self.phases.first().map_or(f64::NAN, |p| p.1),
        }
    }

    /// Where the ego comes to rest, m (`None` if never).
    pub fn stop_m(&self) -> Option<f64> {
        self.stop.map(|s| s.1)
    }
}

/// Whether a full brake from the ego's state at `t_us` avoids the real suspect `o` (module
/// docs).
fn avoidable(instance: &Instance, episode: &Episode, o: &ObjectScript, t_us: Micros) -> bool {
    let Some(frame) = frame_at(&episode.frames, t_us) else {
        return false;
    };
    let timing = instance.timing;
    let params = &instance.planner;
    let replan = timing.replan_us.max(1);
    let next = (t_us + replan - 1) / replan * replan;
    let latency =
        micros_to_secs(next - t_us) + params.pin as f64 * params.ts + instance.vehicle.accel_lag_s;
    let brake = FullBrake::new(
        frame.ego_front_s,
        frame.ego.v,
        frame.ego.a,
        latency,
        params.j_z,
        params.b_z,
    );
    let dt = timing.dt_us.max(1);
    let mut t = t_us;
    while t <= timing.duration_us {
        let t_s = micros_to_secs(t);
        if let Some(st) = object_path_state(o, t_s) {
            let rear = st.s_m - 0.5 * o.length_m;
            let front = brake.position(micros_to_secs(t - t_us));
            let overlaps = front >= rear && front - episode.ego_length_m < rear + o.length_m;
            if in_lane(st.d_m, o.width_m, instance.lane_width_m) && overlaps {
                return false;
            }
        }
        t += dt;
    }
    true
}

/// How many times the track of `origin` was lost and born again over `records`: the
/// suspect's track ([`crate::episode::suspect_track`]) has a new id while the previous one
/// is no longer among the tracks (a second track beside a living one is no rebirth).
pub fn rebirths(records: &[SensorRecord], origin: Origin) -> u32 {
    let mut count = 0;
    let mut previous: Option<u64> = None;
    for record in records {
        let Some(track) = crate::episode::suspect_track(record, origin) else {
            continue;
        };
        if let Some(id) = previous.filter(|&id| id != track.id) {
            if record.tracks.iter().all(|t| t.id != id) {
                count += 1;
            }
        }
        previous = Some(track.id);
    }
    count
}

/// The diagnostics of `episode`, a run of `instance` (module docs).
pub fn compute(instance: &Instance, episode: &Episode) -> Diagnostics {
    let origin = episode.suspect_origin;
    let path = ReferencePath::new(&instance.path).ok();
    let suspect = script(instance);
    // The first sensor cycle at which a track of the suspect's origin satisfies `holds`.
    let first = |holds: &dyn Fn(&phantasis_model::Track) -> bool| {
        episode
            .sensor
            .iter()
            .find(|r| r.tracks.iter().any(|t| t.origin == origin && holds(t)))
            .map(|r| r.t_us)
    };
    let detected_us = episode
        .sensor
        .iter()
        .find(|r| r.detections.iter().any(|d| d.origin == origin))
        .map(|r| r.t_us);
    let listed_us = first(&|t| t.published_us.is_some());
    let confirm_us = first(&|t| t.existence >= instance.planner.p_confirm);
    let lane = instance.lane_width_m;
    let (detect_t, detect_dist, detect_ttc) =
        moment(detected_us, &episode.frames, suspect, path.as_ref(), lane);
    let (listed_t, listed_dist, listed_ttc) =
        moment(listed_us, &episode.frames, suspect, path.as_ref(), lane);
    let mut d = Diagnostics {
        avoidable: None,
        detect_t,
        detect_dist,
        detect_ttc,
        listed_t,
        listed_dist,
        listed_ttc,
        confirm_t: confirm_us.map(micros_to_secs),
        track_rebirths: rebirths(&episode.sensor, origin),
        ..Diagnostics::default()
    };
    if let (true, Some(Script::Real(o))) = (instance.suspect.real, suspect) {
        d.avoidable = Some(listed_us.is_some_and(|t| avoidable(instance, episode, o, t)));
    }
    for plan in &episode.plans {
        match plan_z_reason(&plan.result, instance.planner.pin) {
            Some(PlanZReason::Infeasible) => d.plan_z_infeasible += 1,
            Some(PlanZReason::Solver) => d.plan_z_solver += 1,
            Some(PlanZReason::Standstill) => d.plan_z_standstill += 1,
            None => {}
        }
        if plan.result.relaxed_m > 0.0 {
            d.relaxed_count += 1;
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;
    use phantasis_model::{Branch, PlanRequest, PlannerParams, Policy};

    fn fallback(reason: &str, pins: [f64; 3]) -> PlanResult {
        let mut s = pins.to_vec();
        s.extend([pins[2]; 3]);
        PlanResult {
            policy: Policy::Z,
            fallback: Some(reason.to_string()),
            status: reason.to_string(),
            iterations: 0,
            weights: None,
            confirmed: Vec::new(),
            relaxed_m: 0.0,
            maneuver: None,
            cost: 0.0,
            branches: vec![Branch {
                name: "Z".into(),
                weight: 1.0,
                s,
                v: Vec::new(),
                a: Vec::new(),
                j: Vec::new(),
            }],
            solve_time_us: 0,
        }
    }

    #[test]
    fn plan_z_reasons_by_class() {
        let moving = [0.0, 1.0, 2.0];
        let still = [5.0, 5.0, 5.0];
        let at = |r: &str, p| plan_z_reason(&fallback(r, p), 2);
        // The planner's own texts (policies::reserve, Constraints::infeasibility and relax,
        // the interior-point stage and the solution check).
        let inside = "object 7 is inside the pinned stopping distance: stopping point 31.2 m \
                      at 8 m/s² is beyond its bound 30.0 m";
        assert_eq!(at(inside, moving), Some(PlanZReason::Infeasible));
        let brake = "infeasible: even a full brake at a_min violates Gap(7) at index 3 of branch B by 1.2e-1";
        assert_eq!(at(brake, moving), Some(PlanZReason::Infeasible));
        let status = "solver status MaxIterations (with default settings: NumericalError)";
        assert_eq!(at(status, moving), Some(PlanZReason::Solver));
        let violated = "solution violates PlanZ(3) at index 4 by 2.0e-5";
        assert_eq!(at(violated, moving), Some(PlanZReason::Solver));
        // Standing still, any reason is the hold.
        for r in [inside, brake, status, violated] {
            assert_eq!(at(r, still), Some(PlanZReason::Standstill), "{r}");
        }
        let mut solved = fallback(inside, moving);
        solved.fallback = None;
        assert_eq!(plan_z_reason(&solved, 2), None);
    }

    #[test]
    fn a_planner_fallback_is_classified_by_its_pins() {
        // A wall 5 m ahead of pins at 10 m/s: inside the stopping distance (infeasible);
        // the same wall ahead of pins at rest that are already past its bound: the hold.
        let params = PlannerParams::default();
        let n = params.n;
        let wall = |at: f64| phantasis_model::ObjectPrediction {
            id: 3,
            existence: 1.0,
            mean: vec![at; n],
            std: vec![0.1; n],
            speed: vec![0.0; n],
            present: None,
            kind: phantasis_model::ObjectKind::Tracked,
        };
        let request = |pinned: Vec<f64>, at: f64| PlanRequest {
            params: params.clone(),
            detector: phantasis_model::DetectorRates::new(0.9, 0.1),
            policy: Policy::B,
            pinned,
            objects: vec![wall(at)],
            confirmed: Vec::new(),
            crossing: None,
        };
        let mut ws = phantasis_planner::Workspace::new();
        let fast = phantasis_planner::plan(&request(vec![0.0, 1.0, 2.0], 7.0), &mut ws)
            .expect("valid request");
        assert_eq!(
            plan_z_reason(&fast, params.pin),
            Some(PlanZReason::Infeasible)
        );
        // Standing past the bound is the hold (`standstill_hold`), no fallback; without it,
        // plan Z classified as standstill.
        let held = phantasis_planner::plan(&request(vec![10.0, 10.0, 10.0], 10.5), &mut ws)
            .expect("valid request");
        assert_eq!(plan_z_reason(&held, params.pin), None);
        let mut r = request(vec![10.0, 10.0, 10.0], 10.5);
        r.params.standstill_hold = false;
        let held = phantasis_planner::plan(&r, &mut ws).expect("valid request");
        assert_eq!(
            plan_z_reason(&held, params.pin),
            Some(PlanZReason::Standstill)
        );
    }

    fn track(id: u64, origin: Origin) -> phantasis_model::Track {
        phantasis_model::Track {
            id,
            existence: 0.5,
            x: 0.0,
            y: 0.0,
            vx: 0.0,
            vy: 0.0,
            covariance: [[0.0; 4]; 4],
            length: 4.0,
            width: 1.8,
            heading: 0.0,
            t_us: 0,
            born_us: 0,
            last_detected_us: 0,
            detections: 1,
            maneuver_p: None,
            published_us: None,
            origin,
        }
    }

    #[test]
    fn a_rebirth_is_a_new_track_after_the_old_one_is_gone() {
        let suspect = Origin::Real(4);
        let record = |tracks: Vec<phantasis_model::Track>| SensorRecord {
            t_us: 0,
            pose: phantasis_model::SensorPose::default(),
            detections: Vec::new(),
            tracks,
        };
        let records = [
            record(vec![track(1, suspect)]),
            // A second track of the suspect beside the first: no rebirth.
            record(vec![
                track(1, suspect),
                track(2, suspect),
                track(9, Origin::Clutter),
            ]),
            record(vec![track(2, suspect)]),
            // Lost for a cycle, then born again as 5; then 5 gone and 6 born.
            record(vec![track(9, Origin::Clutter)]),
            record(vec![track(5, suspect)]),
            record(vec![track(6, suspect)]),
        ];
        assert_eq!(rebirths(&records, suspect), 2);
        assert_eq!(rebirths(&records, Origin::Real(3)), 0);
    }

    #[test]
    fn the_full_brake_against_closed_forms() {
        // 10 m/s, a = 0, latency 0.5 s, then to -8 m/s² at 40 m/s³ (0.2 s), then -8.
        let b = FullBrake::new(100.0, 10.0, 0.0, 0.5, 40.0, 8.0);
        assert!((b.position(0.5) - 105.0).abs() < 1e-12);
        // The ramp: 10·0.2 - 40·0.2³/6 = 1.946667 m, leaving 10 - 20·0.04 = 9.2 m/s.
        let ramp_end = 105.0 + 2.0 - 40.0 * 0.008 / 6.0;
        assert!((b.position(0.7) - ramp_end).abs() < 1e-12);
        // Then 9.2²/16 = 5.29 m to rest, after 1.15 s more.
        let rest = ramp_end + 9.2 * 9.2 / 16.0;
        assert!((b.stop_m().expect("stops") - rest).abs() < 1e-9);
        assert!((b.position(0.7 + 1.15) - rest).abs() < 1e-9);
        assert!((b.position(30.0) - rest).abs() < 1e-9);
        // Braking at -4 m/s² from 2 m/s stops inside the latency: after 0.5 m.
        let early = FullBrake::new(0.0, 2.0, -4.0, 1.0, 30.0, 8.0);
        assert!((early.stop_m().expect("stops") - 0.5).abs() < 1e-12);
        assert!((early.position(0.25) - (0.5 - 0.125)).abs() < 1e-12);
    }
}
