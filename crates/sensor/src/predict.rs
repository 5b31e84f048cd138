//! Prediction of tracks into the planner's object list (`planner.md`, "Objects and their
//! position distribution").
//!
//! Each track is projected onto the ego's reference path at its centre: `(s_c, d_c)`, the
//! path tangent `t = (cos θ, sin θ)` and normal `n = (-sin θ, cos θ)` with `θ` the path
//! heading at `s_c`. Then, with `P` the track's covariance and `ψ` its box heading:
//!
//! ```text
//! u      = tᵀ (vx, vy)                      along-path speed, m/s (negative when oncoming)
//! w      = nᵀ (vx, vy)                      lateral speed, m/s
//! std_s  = √(tᵀ P_xy t)                     along-path position std, m
//! std_u  = max(√(tᵀ P_v t), speed_std_mps)  along-path speed std, m/s
//! h_s    = L/2 |cos(ψ-θ)| + W/2 |sin(ψ-θ)|  half extent of the box along the path, m
//! h_d    = L/2 |sin(ψ-θ)| + W/2 |cos(ψ-θ)|  half extent across the path, m
//! t_i    = i · ts,  i = 0..n-1               from the tracks' time (the plan's t0)
//! mean_i = s_c - h_s + u · t_i              the face nearest to the ego
//! std_i  = √(std_s² + (t_i · std_u)²)
//! speed_i = u
//! present_i = |d_c + w · t_i| <= lane_width / 2 + h_d
//! ```
//!
//! For a box aligned with the path `h_s` is half its length and `h_d` half its width, as
//! `planner.md` states; the projected extents generalize that to a box at an angle (a car
//! mid lane change, a pedestrian crossing). Motion is constant in path coordinates, which is
//! exact on a straight path and a first-order approximation on a curved one. Nothing is
//! clamped: an oncoming object's mean decreases through the horizon, and its negative speed
//! is handed on as is.
//!
//! Left out: objects whose nearest face is behind the ego's front bumper at t0
//! (`mean_0 < ego_front_s`), objects present at no index, and tracks that cannot be described
//! to the planner (a non-finite number, or `std_0` not positive).

use phantasis_model::{ObjectPrediction, PathFrame, PlannerParams, Track};

/// The planner's object list from the tracks: one [`ObjectPrediction`] per track that is
/// ahead of `ego_front_s` (m, arc length of the ego's front bumper at t0) and present in the
/// lane (`lane_width_m`, m) at some index of the grid `t_i = i · params.ts`,
/// `i = 0..params.n`, counted from the tracks' time. `speed_std_mps` (m/s) is the floor of
/// the along-path speed std (`TrackerSettings::speed_std_mps`). Sorted by id.
pub fn predict_objects(
    tracks: &[Track],
    path: &dyn PathFrame,
    ego_front_s: f64,
    lane_width_m: f64,
    params: &PlannerParams,
    speed_std_mps: f64,
) -> Vec<ObjectPrediction> {
    let mut out: Vec<ObjectPrediction> = tracks
        .iter()
        .filter_map(|t| predict_one(t, path, ego_front_s, lane_width_m, params, speed_std_mps))
        .collect();
    out.sort_by_key(|o| o.id);
    out
}

fn predict_one(
    track: &Track,
    path: &dyn PathFrame,
    ego_front_s: f64,
    lane_width_m: f64,
    params: &PlannerParams,
    speed_std_mps: f64,
) -> Option<ObjectPrediction> {
    let (s_c, d_c) = path.to_path(track.x, track.y);
    let theta = path.heading_at(s_c);
    let (sin_t, cos_t) = theta.sin_cos();
    let c = &track.covariance;
    let u = cos_t * track.vx + sin_t * track.vy;
    let w = -sin_t * track.vx + cos_t * track.vy;
    let var_s =
        cos_t * cos_t * c[0][0] + cos_t * sin_t * (c[0][1] + c[1][0]) + sin_t * sin_t * c[1][1];
    let var_u =
        cos_t * cos_t * c[2][2] + cos_t * sin_t * (c[2][3] + c[3][2]) + sin_t * sin_t * c[3][3];
    let std_s = var_s.max(0.0).sqrt();
    let std_u = var_u.max(0.0).sqrt().max(speed_std_mps);
    let (sin_r, cos_r) = (track.heading - theta).sin_cos();
    let half_s = 0.5 * track.length * cos_r.abs() + 0.5 * track.width * sin_r.abs();
    let half_d = 0.5 * track.length * sin_r.abs() + 0.5 * track.width * cos_r.abs();
    let face_0 = s_c - half_s;
    let numbers = [
        s_c,
        d_c,
        u,
        w,
        std_s,
        std_u,
        half_s,
        half_d,
        track.existence,
    ];
    if numbers.iter().any(|v| !v.is_finite()) || std_s <= 0.0 || face_0 < ego_front_s {
        return None;
    }
    let reach = 0.5 * lane_width_m + half_d;
    let times = (0..params.n).map(|i| i as f64 * params.ts);
    let present: Vec<bool> = times
        .clone()
        .map(|t| (d_c + w * t).abs() <= reach)
        .collect();
    if !present.iter().any(|&p| p) {
        return None;
    }
    Some(ObjectPrediction {
        id: track.id,
        existence: track.existence,
        mean: times.clone().map(|t| face_0 + u * t).collect(),
        std: times.map(|t| std_s.hypot(t * std_u)).collect(),
        speed: vec![u; params.n],
        present: Some(present),
        kind: phantasis_model::ObjectKind::Tracked,
    })
}
