//! The metrics of one run (world.md, "Metrics of one run"), each a function of the recorded
//! frames, with the diagnostics of [`crate::diagnostics`]. Nothing here feeds back into the
//! loop.

use phantasis_scenario::Instance;
use serde::{Deserialize, Serialize};

use crate::diagnostics::{self, Diagnostics};
use crate::frame::{Episode, Frame};
use crate::replan_times::ReplanTimes;

/// nuPlan's comfort bounds, as world.md quotes them.
pub mod comfort {
    /// Largest deceleration before a brake counts as harsh, m/s².
    pub const MAX_DECEL_MPS2: f64 = 4.05;
    /// Largest longitudinal acceleration, m/s².
    pub const MAX_ACCEL_MPS2: f64 = 2.40;
    /// Largest absolute lateral acceleration, m/s².
    pub const MAX_LAT_ACCEL_MPS2: f64 = 4.89;
    /// Largest absolute yaw rate, rad/s.
    pub const MAX_YAW_RATE_RADPS: f64 = 0.95;
    /// Largest absolute longitudinal jerk, m/s³.
    pub const MAX_JERK_MPS3: f64 = 4.13;
}

/// Every metric of one run (`Default`: all zero, false or none, a blank to fill).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// The ego box overlapped a real object's box.
    pub collision: bool,
    /// Relative speed at the first overlap, m/s (0 if none).
    pub impact_speed: f64,
    /// Smallest bumper-to-bumper distance to a real object ahead in the path, m (inf if none).
    pub min_gap: f64,
    /// Smallest time to collision at constant velocities, s (inf if never closing).
    pub min_ttc: f64,
    /// Largest deceleration of the ego, m/s² (positive number).
    pub max_decel: f64,
    /// Largest absolute longitudinal jerk, m/s³.
    pub max_jerk: f64,
    /// Root mean square longitudinal jerk over the run, m/s³.
    pub rms_jerk: f64,
    /// Any deceleration beyond 4.05 m/s².
    pub harsh_brake: bool,
    /// All nuPlan comfort bounds hold.
    pub comfort_ok: bool,
    /// (distance an unobstructed ego covers at v_ref - distance covered) / v_ref, s.
    pub time_lost: f64,
    /// Replans that fell back to plan Z.
    pub plan_z_count: u32,
    /// Median planner solve time, µs (wall clock: not deterministic).
    pub solve_us_p50: u64,
    /// Largest planner solve time, µs (wall clock: not deterministic).
    pub solve_us_max: u64,
    /// The run's replans: solve-time histogram (its largest time is `solve_us_max`) and
    /// counts per deciding stage (wall clock: not deterministic; not serialized with the
    /// metrics, the batch records write it to `timing.csv`).
    #[serde(skip)]
    pub replans: ReplanTimes,
    /// Ground truth of the run's suspect object.
    pub suspect_real: bool,
    /// Time at which the ego's rear passed the far edge of the last conflict zone, s
    /// (`inf` if it never did; `None` in a scenario without crossing lanes).
    pub time_to_cross: Option<f64>,
    /// Why the run went as it did: the suspect's detection, listing and confirmation,
    /// plan-Z fallbacks by reason, whether a collision was avoidable.
    #[serde(flatten)]
    pub diagnostics: Diagnostics,
}

/// Computes every metric from the records of `episode`, a run of `instance`.
pub fn compute(instance: &Instance, episode: &Episode) -> Metrics {
    let frames = &episode.frames;
    let dt = episode.dt_s;
    let jerks = jerks(frames, dt);
    let (p50, max) = solve_times(episode);
    let max_decel = max_decel(frames);
    Metrics {
        collision: episode.collision.is_some(),
        impact_speed: episode
            .collision
            .as_ref()
            .map_or(0.0, |c| c.relative_speed_mps),
        min_gap: min_gap(frames),
        min_ttc: min_ttc(frames),
        max_decel,
        max_jerk: jerks.iter().fold(0.0, |m: f64, j| m.max(j.abs())),
        rms_jerk: rms(&jerks),
        harsh_brake: max_decel > comfort::MAX_DECEL_MPS2,
        comfort_ok: comfort_ok(frames, &jerks, episode.wheelbase_m),
        time_lost: time_lost(frames, episode.v_ref_mps),
        plan_z_count: episode
            .plans
            .iter()
            .filter(|p| p.result.fallback.is_some())
            .count() as u32,
        solve_us_p50: p50,
        solve_us_max: max,
        replans: ReplanTimes::of(&episode.plans),
        suspect_real: episode.suspect_real,
        time_to_cross: episode
            .crossing_end_s
            .map(|end| time_to_cross(frames, end, episode.ego_length_m)),
        diagnostics: diagnostics::compute(instance, episode),
    }
}

/// First time the ego's rear, `ego_front_s - ego_length_m`, is at or beyond `end_s` (m), s;
/// `inf` if never.
pub fn time_to_cross(frames: &[Frame], end_s: f64, ego_length_m: f64) -> f64 {
    frames
        .iter()
        .find(|f| f.ego_front_s - ego_length_m >= end_s)
        .map_or(f64::INFINITY, |f| f.t_us as f64 * 1e-6)
}

/// Largest deceleration (positive), m/s², from the actual acceleration of each frame.
pub fn max_decel(frames: &[Frame]) -> f64 {
    frames.iter().fold(0.0, |m: f64, f| m.max(-f.ego.a))
}

/// Longitudinal jerk between consecutive frames while the ego moves, m/s³:
/// `(a_{k+1} - a_k) / dt` for every pair of frames with positive speed at both ends.
///
/// A step that starts or ends at standstill is left out: the vehicle model's speed clamp sets
/// the acceleration to zero within one `dt` when the ego comes to rest, an artefact of the
/// model (nuPlan smooths its signals for the same reason) that would otherwise dominate the
/// jerk of every run that stops.
pub fn jerks(frames: &[Frame], dt_s: f64) -> Vec<f64> {
    frames
        .windows(2)
        .filter(|w| w[0].ego.v > 0.0 && w[1].ego.v > 0.0)
        .map(|w| (w[1].ego.a - w[0].ego.a) / dt_s)
        .collect()
}

fn rms(values: &[f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    (values.iter().map(|v| v * v).sum::<f64>() / values.len() as f64).sqrt()
}

/// Whether every nuPlan comfort bound holds over the run.
pub fn comfort_ok(frames: &[Frame], jerks: &[f64], wheelbase_m: f64) -> bool {
    let accel_ok = frames.iter().all(|f| {
        let yaw_rate = f.ego.v * f.ego.steer.tan() / wheelbase_m;
        f.ego.a >= -comfort::MAX_DECEL_MPS2
            && f.ego.a <= comfort::MAX_ACCEL_MPS2
            && (f.ego.v * yaw_rate).abs() <= comfort::MAX_LAT_ACCEL_MPS2
            && yaw_rate.abs() <= comfort::MAX_YAW_RATE_RADPS
    });
    accel_ok && jerks.iter().all(|j| j.abs() <= comfort::MAX_JERK_MPS3)
}

/// Smallest bumper-to-bumper gap to a real object ahead in the ego's lane, m.
pub fn min_gap(frames: &[Frame]) -> f64 {
    frames
        .iter()
        .flat_map(|f| {
            f.objects
                .iter()
                .filter(|o| o.in_lane)
                .map(move |o| o.rear_s - f.ego_front_s)
        })
        .filter(|gap| *gap >= 0.0)
        .fold(f64::INFINITY, f64::min)
}

/// Smallest time to collision at constant velocities with a real object ahead in the lane, s.
pub fn min_ttc(frames: &[Frame]) -> f64 {
    frames
        .iter()
        .flat_map(|f| {
            f.objects.iter().filter(|o| o.in_lane).filter_map(move |o| {
                let gap = o.rear_s - f.ego_front_s;
                let closing = f.ego.v - o.speed_along_mps;
                (gap >= 0.0 && closing > 0.0).then(|| gap / closing)
            })
        })
        .fold(f64::INFINITY, f64::min)
}

/// Time lost against an unobstructed ego driving at `v_ref` from the first to the last frame, s.
pub fn time_lost(frames: &[Frame], v_ref_mps: f64) -> f64 {
    match (frames.first(), frames.last()) {
        (Some(first), Some(last)) if v_ref_mps > 0.0 => {
            let elapsed = (last.t_us - first.t_us) as f64 * 1e-6;
            let covered = last.ego_front_s - first.ego_front_s;
            (v_ref_mps * elapsed - covered) / v_ref_mps
        }
        _ => 0.0,
    }
}

/// Median and largest solve time over the episode's plans, µs.
fn solve_times(episode: &Episode) -> (u64, u64) {
    let mut times: Vec<u64> = episode
        .plans
        .iter()
        .map(|p| p.result.solve_time_us)
        .collect();
    if times.is_empty() {
        return (0, 0);
    }
    times.sort_unstable();
    (times[times.len() / 2], times[times.len() - 1])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::ObjectFrame;
    use phantasis_model::{EgoState, OrientedBox};

    fn frame(t_us: i64, s: f64, v: f64, a: f64, objects: Vec<ObjectFrame>) -> Frame {
        let ego = EgoState {
            x: s,
            y: 0.0,
            yaw: 0.0,
            v,
            a,
            steer: 0.0,
        };
        Frame {
            t_us,
            ego,
            ego_front_s: s,
            accel_cmd_mps2: a,
            objects,
        }
    }

    fn object(rear_s: f64, speed: f64, in_lane: bool) -> ObjectFrame {
        let bbox = OrientedBox {
            x: rear_s + 2.0,
            y: 0.0,
            yaw: 0.0,
            length: 4.0,
            width: 1.8,
        };
        ObjectFrame {
            id: 1,
            bbox,
            rear_s,
            speed_along_mps: speed,
            in_lane,
        }
    }

    #[test]
    fn jerk_and_decel_from_a_hand_made_profile() {
        // a = 0, -1, -3, -3 (m/s²) every 0.1 s: jerks -10, -20, 0 m/s³; rms = sqrt(500/3).
        let f: Vec<Frame> = [0.0, -1.0, -3.0, -3.0]
            .iter()
            .enumerate()
            .map(|(i, a)| frame(i as i64 * 100_000, 0.0, 5.0, *a, vec![]))
            .collect();
        let j = jerks(&f, 0.1);
        assert_eq!(j.len(), 3);
        for (got, want) in j.iter().zip([-10.0, -20.0, 0.0]) {
            assert!((got - want).abs() < 1e-12);
        }
        assert!((rms(&j) - (500.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(max_decel(&f), 3.0);
    }

    #[test]
    fn the_stop_clamp_is_not_jerk() {
        // Braking at -2 until rest, where the clamp sets a = 0 within one step.
        let f = vec![
            frame(0, 0.0, 0.02, -2.0, vec![]),
            frame(10_000, 0.0, 0.0, 0.0, vec![]),
        ];
        assert!(jerks(&f, 0.01).is_empty());
    }

    #[test]
    fn gap_and_ttc_against_hand_computed_values() {
        // Ego at 10 m doing 8 m/s; in-lane object's rear at 30 m doing 3 m/s: gap 20, ttc 4.
        // Later ego at 20 m, object rear at 26 m: gap 6, ttc 6 / 5 = 1.2. Out-of-lane ignored.
        let f = vec![
            frame(
                0,
                10.0,
                8.0,
                0.0,
                vec![object(30.0, 3.0, true), object(12.0, 0.0, false)],
            ),
            frame(100_000, 20.0, 8.0, 0.0, vec![object(26.0, 3.0, true)]),
        ];
        assert!((min_gap(&f) - 6.0).abs() < 1e-12);
        assert!((min_ttc(&f) - 1.2).abs() < 1e-12);
        // An object pulling away never closes: ttc stays infinite.
        let away = vec![frame(0, 10.0, 8.0, 0.0, vec![object(30.0, 9.0, true)])];
        assert!(min_ttc(&away).is_infinite());
    }

    #[test]
    fn time_lost_against_hand_computed_values() {
        // 10 s at v_ref 10 m/s would cover 100 m; the ego covered 70 m: 3 s lost.
        let f = vec![
            frame(0, 5.0, 10.0, 0.0, vec![]),
            frame(10_000_000, 75.0, 10.0, 0.0, vec![]),
        ];
        assert!((time_lost(&f, 10.0) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn time_to_cross_is_when_the_rear_passes_the_far_edge() {
        // Zone end 63.5 m, ego 4.5 m long: the rear passes once the front is at 68 m.
        let f = vec![
            frame(0, 60.0, 5.0, 0.0, vec![]),
            frame(1_000_000, 67.9, 5.0, 0.0, vec![]),
            frame(1_100_000, 68.0, 5.0, 0.0, vec![]),
            frame(1_200_000, 69.0, 5.0, 0.0, vec![]),
        ];
        assert!((time_to_cross(&f, 63.5, 4.5) - 1.1).abs() < 1e-12);
        assert!(time_to_cross(&f[..2], 63.5, 4.5).is_infinite());
    }

    #[test]
    fn comfort_bounds_are_nuplans() {
        let ok = vec![
            frame(0, 0.0, 5.0, -4.0, vec![]),
            frame(10_000, 0.0, 5.0, -4.04, vec![]),
        ];
        assert!(comfort_ok(&ok, &jerks(&ok, 0.01), 2.7));
        let harsh = vec![frame(0, 0.0, 5.0, -4.1, vec![])];
        assert!(!comfort_ok(&harsh, &[], 2.7));
        // 5 m/s with tan(δ) = 0.6 on a 2.7 m wheelbase: yaw rate 1.11 rad/s > 0.95.
        let mut turning = frame(0, 0.0, 5.0, 0.0, vec![]);
        turning.ego.steer = 0.6f64.atan();
        assert!(!comfort_ok(&[turning], &[], 2.7));
    }
}
