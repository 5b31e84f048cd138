//! The metrics of one run (world.md, "Metrics of one run"), each a function of the recorded
//! frames. Nothing here feeds back into the loop.

use serde::{Deserialize, Serialize};

use crate::frame::{Episode, Frame};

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

/// Every metric of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    /// Ground truth of the run's suspect object.
    pub suspect_real: bool,
}

/// Computes every metric from an episode's records.
pub fn compute(episode: &Episode) -> Metrics {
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
        suspect_real: episode.suspect_real,
    }
}

/// Largest deceleration (positive), m/s², from the actual acceleration of each frame.
pub fn max_decel(frames: &[Frame]) -> f64 {
    frames.iter().fold(0.0, |m: f64, f| m.max(-f.ego.a))
}

/// Longitudinal jerk between consecutive frames, m/s³: `(a_{k+1} - a_k) / dt`.
pub fn jerks(frames: &[Frame], dt_s: f64) -> Vec<f64> {
    frames
        .windows(2)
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
