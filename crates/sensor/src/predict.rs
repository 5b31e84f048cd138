//! Prediction of tracks into the planner's object list (`planner.md`, "Objects and their
//! position distribution").
//!
//! Only *published* tracks are predicted (those that met the M-of-N rule of
//! [`publish`](crate::publish), [`Track::published_us`]). Each is projected onto the ego's
//! reference path at its centre: `(s_c, d_c)`, the path tangent `t = (cos θ, sin θ)` and
//! normal `n = (-sin θ, cos θ)` with `θ` the path heading at `s_c`. Then, with `P` the
//! track's covariance (`P_xy` its position block, `P_v` its velocity block, `P_xv` their
//! cross block) and `ψ` its box heading:
//!
//! ```text
//! u      = tᵀ (vx, vy)                      along-path speed, m/s (negative when oncoming)
//! w      = nᵀ (vx, vy)                      lateral speed, m/s
//! var_s  = tᵀ P_xy t,  std_s = √var_s       along-path position variance, m²
//! var_u  = tᵀ P_v t,   var_w = nᵀ P_v n     along-path and lateral speed variances, (m/s)²
//! cov_su = tᵀ P_xv t                        along-path position-speed covariance, m²/s
//! h_s    = L/2 |cos(ψ-θ)| + W/2 |sin(ψ-θ)|  half extent of the box along the path, m
//! h_d    = L/2 |sin(ψ-θ)| + W/2 |cos(ψ-θ)|  half extent across the path, m
//! face_0 = s_c - h_s                        the face nearest to the ego, m
//! t_i    = i · ts,  i = 0..n-1               from the tracks' time (the plan's t0)
//! σ_d    = √(nᵀ P_xy n)                     lateral position std, m
//! present_i = |d_i| <= lane_width / 2 + h_d + presence_z · σ_d
//! ```
//!
//! `presence_z` (default 0.5) counts an object whose lateral estimate lies just outside the
//! lane, within its own uncertainty of the edge, as on the path: a pedestrian measured at
//! the kerb with noise is not left out of the planner's rows by its mean.
//!
//! How the motion is carried over the horizon is `TrackerSettings::prediction`:
//!
//! **`"significant"` (default): a speed is extrapolated only where it differs significantly
//! from zero.** With `z = motion_z` (default 3):
//!
//! ```text
//! |u| > z·√var_u:  mean_i = face_0 + u·t_i,  speed_i = u,
//!                  std_i = √(var_s + 2 t_i cov_su + t_i² max(var_u, speed_std_mps²))
//! otherwise:       mean_i = face_0,          speed_i = 0,  std_i = std_s
//! |w| > z·√var_w:  d_i = d_c + w·t_i,   otherwise d_i = d_c
//! ```
//!
//! Why: the estimated speed of a standing object is the filter's noise, not motion. Carried
//! over 6 s, that noise moves the mean and, with a speed std floored at 0.5 m/s, makes the
//! lower bound `mean_i - k·std_i` recede 6-9 m over the horizon: the planner's plans then
//! stop far behind a stopped car, and a van parked beside the path is predicted drifting
//! into the lane. A standing object (its speed within `z` standard deviations of 0) is
//! predicted standing: its lower bound does not recede. A moving one is extrapolated with
//! the std of the linear extrapolation `s_c + u·t` from the track's own covariance
//! (position, speed and their correlation), the speed variance floored by `speed_std_mps`
//! (a setting: 0 turns the floor off).
//!
//! **`"extrapolate"`: every track moves at its estimated speeds.**
//!
//! ```text
//! std_u  = max(√var_u, speed_std_mps)
//! mean_i = face_0 + u·t_i,  speed_i = u,  std_i = √(std_s² + (t_i · std_u)²),  d_i = d_c + w·t_i
//! ```
//!
//! For a box aligned with the path `h_s` is half its length and `h_d` half its width, as
//! `planner.md` states; the projected extents generalize that to a box at an angle (a car
//! mid lane change, a pedestrian crossing). Motion is constant in path coordinates, which is
//! exact on a straight path and a first-order approximation on a curved one. Nothing is
//! clamped: an oncoming object's mean decreases through the horizon, and its negative speed
//! is handed on as is.
//!
//! Left out: unpublished tracks, objects whose nearest face is behind the ego's front
//! bumper at t0 (`face_0 < ego_front_s`), objects present at no index, and tracks that
//! cannot be described to the planner (a non-finite number, or `std_0` not positive).

use phantasis_model::{
    ObjectKind, ObjectPrediction, PathFrame, PlannerParams, PredictionModel, Track, TrackerSettings,
};

/// The planner's object list from the tracks: one [`ObjectPrediction`] per published track
/// that is ahead of `ego_front_s` (m, arc length of the ego's front bumper at t0) and
/// present in the lane (`lane_width_m`, m) at some index of the grid `t_i = i · params.ts`,
/// `i = 0..params.n`, counted from the tracks' time. `settings` gives the prediction
/// model, `motion_z` and the speed std floor `speed_std_mps`. Sorted by id.
pub fn predict_objects(
    tracks: &[Track],
    path: &dyn PathFrame,
    ego_front_s: f64,
    lane_width_m: f64,
    params: &PlannerParams,
    settings: &TrackerSettings,
) -> Vec<ObjectPrediction> {
    let mut out: Vec<ObjectPrediction> = tracks
        .iter()
        .filter(|t| t.published_us.is_some())
        .filter_map(|t| predict_one(t, path, ego_front_s, lane_width_m, params, settings))
        .collect();
    out.sort_by_key(|o| o.id);
    out
}

/// A track in the path's coordinates at its centre (the quantities of the module docs).
pub(crate) struct Projection {
    /// Arc length of the centre, m.
    pub s_c: f64,
    /// Lateral offset of the centre, m (positive left).
    pub d_c: f64,
    /// Along-path speed, m/s.
    pub u: f64,
    /// Lateral speed, m/s.
    pub w: f64,
    /// Along-path position variance, m².
    pub var_s: f64,
    /// Lateral position variance `nᵀ P_xy n`, m².
    pub var_d: f64,
    /// Along-path speed variance, (m/s)².
    pub var_u: f64,
    /// Lateral speed variance, (m/s)².
    pub var_w: f64,
    /// Along-path position-speed covariance, m²/s.
    pub cov_su: f64,
    /// Half extent of the box along the path, m.
    pub half_s: f64,
    /// Half extent of the box across the path, m.
    pub half_d: f64,
}

/// `aᵀ M a` for `a = (a0, a1)` and `M = [m00 m01; m10 m11]`.
fn quadratic(a: (f64, f64), m00: f64, m01: f64, m10: f64, m11: f64) -> f64 {
    a.0 * a.0 * m00 + a.0 * a.1 * (m01 + m10) + a.1 * a.1 * m11
}

impl Projection {
    /// The projection of a track onto the path at its centre.
    pub(crate) fn of(track: &Track, path: &dyn PathFrame) -> Projection {
        let (s_c, d_c) = path.to_path(track.x, track.y);
        let theta = path.heading_at(s_c);
        let (sin_t, cos_t) = theta.sin_cos();
        let (t, n) = ((cos_t, sin_t), (-sin_t, cos_t));
        let c = &track.covariance;
        let (sin_r, cos_r) = (track.heading - theta).sin_cos();
        Projection {
            s_c,
            d_c,
            u: cos_t * track.vx + sin_t * track.vy,
            w: -sin_t * track.vx + cos_t * track.vy,
            var_s: quadratic(t, c[0][0], c[0][1], c[1][0], c[1][1]),
            var_d: quadratic(n, c[0][0], c[0][1], c[1][0], c[1][1]),
            var_u: quadratic(t, c[2][2], c[2][3], c[3][2], c[3][3]),
            var_w: quadratic(n, c[2][2], c[2][3], c[3][2], c[3][3]),
            cov_su: quadratic(t, c[0][2], c[0][3], c[1][2], c[1][3]),
            half_s: 0.5 * track.length * cos_r.abs() + 0.5 * track.width * sin_r.abs(),
            half_d: 0.5 * track.length * sin_r.abs() + 0.5 * track.width * cos_r.abs(),
        }
    }

    fn std_s(&self) -> f64 {
        self.var_s.max(0.0).sqrt()
    }

    /// Whether the lateral speed is significant: `|w| > z · σ_w` (the `"significant"` rule).
    pub(crate) fn drifting(&self, z: f64) -> bool {
        self.w.abs() > z * self.var_w.max(0.0).sqrt()
    }

    fn face_0(&self) -> f64 {
        self.s_c - self.half_s
    }
}

/// The predicted course over the grid: per index the nearest face's mean and std, the
/// along-path speed, and the lateral offset of the centre.
struct Course {
    mean: Vec<f64>,
    std: Vec<f64>,
    speed: Vec<f64>,
    d: Vec<f64>,
}

/// `"extrapolate"`; `None` when a number it uses is not finite.
fn extrapolate(g: &Projection, times: &[f64], speed_std_mps: f64) -> Option<Course> {
    let std_s = g.std_s();
    let std_u = g.var_u.max(0.0).sqrt().max(speed_std_mps);
    let used = [g.s_c, g.d_c, g.u, g.w, std_s, std_u, g.half_s, g.half_d];
    if used.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let face_0 = g.face_0();
    Some(Course {
        mean: times.iter().map(|t| face_0 + g.u * t).collect(),
        std: times.iter().map(|t| std_s.hypot(t * std_u)).collect(),
        speed: vec![g.u; times.len()],
        d: times.iter().map(|t| g.d_c + g.w * t).collect(),
    })
}

/// `"significant"`; `None` when a number it uses is not finite.
fn significant(g: &Projection, times: &[f64], settings: &TrackerSettings) -> Option<Course> {
    let used = [
        g.s_c, g.d_c, g.u, g.w, g.var_s, g.var_u, g.var_w, g.cov_su, g.half_s, g.half_d,
    ];
    if used.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let z = settings.motion_z;
    let moving = g.u.abs() > z * g.var_u.max(0.0).sqrt();
    let drifting = g.drifting(z);
    let (face_0, std_s) = (g.face_0(), g.std_s());
    let var_u = g.var_u.max(settings.speed_std_mps * settings.speed_std_mps);
    let n = times.len();
    let (mean, std, speed) = if moving {
        (
            times.iter().map(|t| face_0 + g.u * t).collect(),
            times
                .iter()
                .map(|t| {
                    (g.var_s + 2.0 * t * g.cov_su + t * t * var_u)
                        .max(0.0)
                        .sqrt()
                })
                .collect(),
            vec![g.u; n],
        )
    } else {
        (vec![face_0; n], vec![std_s; n], vec![0.0; n])
    };
    let d = if drifting {
        times.iter().map(|t| g.d_c + g.w * t).collect()
    } else {
        vec![g.d_c; n]
    };
    Some(Course {
        mean,
        std,
        speed,
        d,
    })
}

fn predict_one(
    track: &Track,
    path: &dyn PathFrame,
    ego_front_s: f64,
    lane_width_m: f64,
    params: &PlannerParams,
    settings: &TrackerSettings,
) -> Option<ObjectPrediction> {
    let g = Projection::of(track, path);
    let times: Vec<f64> = (0..params.n).map(|i| i as f64 * params.ts).collect();
    let course = match settings.prediction {
        PredictionModel::Extrapolate => extrapolate(&g, &times, settings.speed_std_mps),
        PredictionModel::Significant => significant(&g, &times, settings),
    }?;
    if !track.existence.is_finite() || g.std_s() <= 0.0 || g.face_0() < ego_front_s {
        return None;
    }
    let reach = 0.5 * lane_width_m + g.half_d + settings.presence_z * g.var_d.max(0.0).sqrt();
    let present: Vec<bool> = course.d.iter().map(|d| d.abs() <= reach).collect();
    if !present.iter().any(|&p| p) {
        return None;
    }
    Some(ObjectPrediction {
        id: track.id,
        existence: track.existence,
        mean: course.mean,
        std: course.std,
        speed: course.speed,
        present: Some(present),
        kind: ObjectKind::Tracked,
    })
}
