//! Hypothetical objects at the border of the field of view (Taş & Stiller 2018, "Limited
//! Visibility and Uncertainty Aware Motion Planning for Automated Driving").
//!
//! A vehicle may come out of the hidden part of a crossing lane at any time. For each
//! [`CrossingLane`] the ego has not yet committed to, one *hypothetical* vehicle is assumed
//! at the nearest place where it could be unseen, driving toward the conflict zone at the
//! lane's speed limit and not yielding. Along the lane, `r` is the distance from the ego
//! path's centre line (the lane point `(s_lane, side · r)` in path coordinates):
//!
//! ```text
//! r_zone = lane_width_ego / 2                      the crossing vehicle's front enters the ego lane
//! r_vis  = visible_extent(r_zone .. r_max)         farthest r up to which the lane is seen (visibility)
//! r_hyp  = max(r_zone, r_vis - v_lim · latency)    its front: a vehicle that left the hidden
//!                                                   part up to `detect_latency_s` ago may be untracked
//! t_enter = (r_hyp - r_zone) / v_lim               when it may enter the ego lane, s
//! ```
//!
//! (`r_max` is the sensor range plus the distance from the sensor to the lane, beyond which
//! nothing is in view.) The ego *clears* first when, accelerating at `a_clear_mps2` from its
//! speed `v` (capped at `v_max`), its rear passes the zone's far edge, a distance
//! `X = zone_end + ego_length - s_front`, before `t_enter`. The hypothetical object is
//! handed to the planner unless
//!
//! 1. **committed**: even the physical full brake from the plan's pinned state,
//!    `s_P + v_P²/(2 |a_min|)`, no longer stops before `zone_start` (a stop would only leave
//!    it standing in the zone). This is deliberately weaker than the planner's Plan-Z bound
//!    (`b_safe`, `t_react`, `d0`): the ego may drift past that bound without having decided
//!    to go — pins rebuilt from a measured state that lags a hard brake, one step of the
//!    pinned segment — and must then brake (the planner falls back to plan Z), not be
//!    released into the zone; or
//! 2. **clears first**: `t_clear(X) < t_enter`, or
//! 3. **released**: a track on that lane with existence `>= p_confirm` has shown its yield
//!    intention and stands between the ego and the hidden part. By the paper's rule
//!    ([`ReleaseRule::Deceleration`], the default) its yield intention "becomes clear by
//!    reducing its speed so that it can come to full stop before colliding": it *has braked*
//!    (a deceleration of at least `release_decel_mps2` over `release_window_s`, observed
//!    by [`YieldEvidence`]) and it can stop before the zone at a comfortable deceleration,
//!    `u² / (2 b_comfort) < D`, where `u` is its speed toward the ego path and `D` the
//!    distance from its front to the ego lane (`D > 0`; a vehicle that stands or moves away
//!    can stop when `D > 0`). A vehicle that holds its speed is never released, however
//!    far it is; one that brakes to a stop is released from the first sensor cycle at which
//!    its braking shows over a full window while it can stop. [`ReleaseRule::Capability`]
//!    keeps the capability alone (the rule before the paper's, for comparison). While no
//!    such track exists, the hypothetical object stays, and the track constrains the ego as
//!    a crossing object through the ordinary prediction.
//!
//! To the planner it is an [`ObjectPrediction`] of kind [`ObjectKind::Hypothetical`], id
//! [`HYPOTHETICAL_ID_BASE`] + lane id, existence 1, a crossing object on the ego path:
//! `mean_i = zone_start` with `std_i = 0.01 m` (so `lo_i` is 3 cm before the zone), speed 0
//! along the path (`stop_o,i = 0`), present at every index (it may be in the zone whenever
//! the ego gets there: only clearing first, above, lifts that). Policy C keeps its Plan-Z
//! rows (a full brake before the zone stays possible), B its gap rows, A ignores it.
//!
//! **Along the ego's own path** (`along_path`): a hypothetical *stopped* vehicle stands at
//! the end of the visible part of the path ([`crate::sight`]: its smallest end over the
//! last `detect_latency_s`), id [`HYPOTHETICAL_PATH_ID`], existence 1, its rear at
//! `mean_i = s_vis` with `std_i = 0.01 m`, speed 0, present at every index. Policy C's
//! Plan-Z rows then limit the speed to what can stop within the visible distance: with `r`
//! the view's reach ahead of the front bumper, `d = r - d0 - 3 · 0.01 m`, and in steady state
//! the object `detect_latency_s` behind the view and the next plan's first pinned state `2P`
//! steps after it,
//!
//! ```text
//! v t + v² / (2 b) <= d,   v = -b t + √((b t)² + 2 b d),   t = t_react + 2P·ts + detect_latency_s
//! ```
//!
//! (`b` the reserve deceleration of hypothetical objects), the closed form `v = √(2 b d)`
//! with the reaction and the latencies included.

use phantasis_model::{
    CrossingLane, ObjectKind, ObjectPrediction, OcclusionSettings, PathFrame, PlannerParams,
    ReleaseRule, Track,
};

use crate::release::YieldEvidence;

/// Hypothetical objects are numbered from this id up (plus the lane id); tracks count from
/// 1 and never get near it.
pub const HYPOTHETICAL_ID_BASE: u64 = 1 << 48;

/// The id of the hypothetical stopped vehicle at the end of the visible path: above every
/// lane's (`HYPOTHETICAL_ID_BASE` + a 32-bit lane id).
pub const HYPOTHETICAL_PATH_ID: u64 = HYPOTHETICAL_ID_BASE + (1 << 32);

/// Standard deviation of a hypothetical object's position, m.
pub const HYPOTHETICAL_STD_M: f64 = 0.01;

/// The ego as the hypothetical objects need it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EgoOnPath {
    /// Arc length of the front bumper, m.
    pub front_s_m: f64,
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Body length, m.
    pub length_m: f64,
    /// Width of the ego's lane, m.
    pub lane_width_m: f64,
    /// Where the physical full brake from the plan's pinned state ends,
    /// `s_P + v_P² / (2 |a_min|)`, m ([`EgoOnPath::stopping_point`]).
    pub stop_s_m: f64,
}

impl EgoOnPath {
    /// The stopping point of the physical full brake (`planner.md`'s `a_min`, -8 m/s²) from
    /// pinned position `s_p_m` (m) and speed `v_p_mps` (m/s): `s_P + v_P² / (2 |a_min|)`.
    pub fn stopping_point(s_p_m: f64, v_p_mps: f64, params: &PlannerParams) -> f64 {
        let v = v_p_mps.max(0.0);
        s_p_m + v * v / (2.0 * params.a_min.abs())
    }
}

/// Why a lane has no hypothetical object this cycle, or where it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LaneState {
    /// The ego cannot stop before the zone any more.
    Committed,
    /// A confirmed track on the lane can stop comfortably before the zone (its id).
    Released(u64),
    /// The ego clears the zone before a hidden vehicle could arrive: `t_enter`, s.
    ClearsFirst(f64),
    /// The hypothetical object stands with its front at `r_hyp_m` and may enter the ego
    /// lane at `t_enter_s`.
    Hypothetical {
        /// Farthest visible distance along the lane, m.
        r_vis_m: f64,
        /// Distance of its front from the ego path's centre line, m.
        r_hyp_m: f64,
        /// Time it may enter the ego lane, s.
        t_enter_s: f64,
    },
}

/// Everything the hypothetical objects of one cycle depend on.
pub struct Scene<'a> {
    /// The lanes crossing the ego path.
    pub lanes: &'a [CrossingLane],
    /// The ego's reference path.
    pub path: &'a dyn PathFrame,
    /// Whether a point (x, y), m, is visible to the sensor now (e.g. `Detector::sees`).
    pub visible: &'a dyn Fn(f64, f64) -> bool,
    /// Sensor range, m.
    pub range_m: f64,
    /// The tracks.
    pub tracks: &'a [Track],
    /// The ego.
    pub ego: EgoOnPath,
    /// The planner's settings (grid, `t_react`, `b_safe`, `d0`, `v_max`, `p_confirm`).
    pub params: &'a PlannerParams,
    /// The settings of this module.
    pub settings: &'a OcclusionSettings,
    /// Which crossing tracks have braked (the paper's release rule).
    pub evidence: &'a YieldEvidence,
    /// Where the hypothetical stopped vehicle on the ego path stands (its rear, m, arc
    /// length; [`crate::sight::SightHistory::end_s_m`]), `None` for none (`along_path` off).
    pub sight_end_s_m: Option<f64>,
}

/// Time to cover `x` m from speed `v` accelerating at `a` up to `v_max` (m/s, m/s²), s.
pub fn clearing_time(x: f64, v: f64, a: f64, v_max: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let v = v.clamp(0.0, v_max);
    let ramp = (v_max - v) / a;
    let ramp_dist = v * ramp + 0.5 * a * ramp * ramp;
    if x <= ramp_dist {
        (-v + (v * v + 2.0 * a * x).sqrt()) / a
    } else {
        ramp + (x - ramp_dist) / v_max
    }
}

/// The state of one lane this cycle (module docs).
pub fn lane_state(scene: &Scene<'_>, lane: &CrossingLane) -> LaneState {
    let p = scene.params;
    let ego = scene.ego;
    let zone_start = lane.zone_start_m();
    let v = ego.speed_mps.max(0.0);
    if ego.stop_s_m > zone_start {
        return LaneState::Committed;
    }
    let r_zone = 0.5 * ego.lane_width_m;
    if let Some(id) = releasing_track(scene, lane, r_zone) {
        return LaneState::Released(id);
    }
    let side = lane.from.sign();
    let point = |r: f64| scene.path.to_plane(lane.s_m, side * r);
    let (sx, sy) = scene.path.to_plane(ego.front_s_m, 0.0);
    let (lx, ly) = point(0.0);
    let r_max = scene.range_m + (lx - sx).hypot(ly - sy);
    let r_vis = crate::visibility::visible_extent(
        &point,
        scene.visible,
        r_zone,
        r_max,
        scene.settings.lane_step_m,
    );
    let v_lim = lane.speed_limit_mps;
    let r_hyp = (r_vis - v_lim * scene.settings.detect_latency_s).max(r_zone);
    let t_enter = (r_hyp - r_zone) / v_lim;
    let x = lane.zone_end_m() + ego.length_m - ego.front_s_m;
    if clearing_time(x, v, scene.settings.a_clear_mps2, p.v_max) < t_enter {
        return LaneState::ClearsFirst(t_enter);
    }
    LaneState::Hypothetical {
        r_vis_m: r_vis,
        r_hyp_m: r_hyp,
        t_enter_s: t_enter,
    }
}

/// A confirmed track on `lane` that has shown its yield intention (the smallest such id), by
/// the release rule of the module docs.
fn releasing_track(scene: &Scene<'_>, lane: &CrossingLane, r_zone: f64) -> Option<u64> {
    let side = lane.from.sign();
    let b = scene.settings.b_comfort_mps2;
    scene
        .tracks
        .iter()
        .filter(|t| t.existence >= scene.params.p_confirm)
        .filter_map(|t| {
            let (s_c, d_c) = scene.path.to_path(t.x, t.y);
            let on_lane = (s_c - lane.s_m).abs() <= 0.5 * lane.width_m && side * d_c > r_zone;
            if !on_lane {
                return None;
            }
            let theta = scene.path.heading_at(s_c);
            let (sin_t, cos_t) = theta.sin_cos();
            let w = -sin_t * t.vx + cos_t * t.vy;
            let (sin_r, cos_r) = (t.heading - theta).sin_cos();
            let half_d = 0.5 * t.length * sin_r.abs() + 0.5 * t.width * cos_r.abs();
            let distance = side * d_c - half_d - r_zone;
            let toward = (-side * w).max(0.0);
            let can_stop = distance > 0.0 && toward * toward / (2.0 * b) < distance;
            let shown = match scene.settings.release {
                ReleaseRule::Deceleration => scene.evidence.has_braked(t.id),
                ReleaseRule::Capability => true,
            };
            (can_stop && shown).then_some(t.id)
        })
        .min()
}

/// A hypothetical object standing at `s_m` (m, arc length) for `n` support indices.
fn standing(id: u64, s_m: f64, n: usize) -> ObjectPrediction {
    ObjectPrediction {
        id,
        existence: 1.0,
        mean: vec![s_m; n],
        std: vec![HYPOTHETICAL_STD_M; n],
        speed: vec![0.0; n],
        present: Some(vec![true; n]),
        kind: ObjectKind::Hypothetical,
    }
}

/// The hypothetical objects of this cycle: one per lane in state
/// [`LaneState::Hypothetical`], in lane order, then the stopped vehicle at the end of the
/// visible path when there is one.
pub fn hypothetical_objects(scene: &Scene<'_>) -> Vec<ObjectPrediction> {
    let n = scene.params.n;
    let lanes = scene
        .lanes
        .iter()
        .filter(|lane| matches!(lane_state(scene, lane), LaneState::Hypothetical { .. }))
        .map(|lane| {
            standing(
                HYPOTHETICAL_ID_BASE + u64::from(lane.id),
                lane.zone_start_m(),
                n,
            )
        });
    let path = scene
        .sight_end_s_m
        .map(|s| standing(HYPOTHETICAL_PATH_ID, s, n));
    lanes.chain(path).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::visibility::line_of_sight;
    use phantasis_model::time::micros_to_secs;
    use phantasis_model::{Micros, OrientedBox, SensorPose, Side};

    use crate::test_support::{crossing_car as car, Straight};

    /// The cross street: centre line at s = 61.75 m, 3.5 m wide (zone [60, 63.5]), traffic
    /// from the left at 10 m/s. A building x in [40, 57], y in [4, 30] on the near left.
    fn lane(speed_limit_mps: f64) -> CrossingLane {
        CrossingLane {
            id: 1,
            s_m: 61.75,
            width_m: 3.5,
            from: Side::Left,
            speed_limit_mps,
        }
    }

    fn building() -> OrientedBox {
        OrientedBox {
            x: 48.5,
            y: 17.0,
            yaw: 0.0,
            length: 17.0,
            width: 26.0,
        }
    }

    /// The state of the lane for an ego (front bumper = sensor) at `front` m and `speed`, by
    /// the capability rule (the tracks' braking is the release tests' concern).
    fn state(front: f64, speed: f64, lane: &CrossingLane, tracks: &[Track]) -> LaneState {
        let settings = OcclusionSettings {
            release: ReleaseRule::Capability,
            ..OcclusionSettings::default()
        };
        let evidence = YieldEvidence::new(&settings).unwrap();
        state_with(front, speed, lane, tracks, (&settings, &evidence))
    }

    fn state_with(
        front: f64,
        speed: f64,
        lane: &CrossingLane,
        tracks: &[Track],
        (settings, evidence): (&OcclusionSettings, &YieldEvidence),
    ) -> LaneState {
        let params = PlannerParams::default();
        let occ = [building()];
        let pose = SensorPose {
            x: front,
            y: 0.0,
            heading: 0.0,
        };
        let visible = move |x: f64, y: f64| line_of_sight(pose, x, y, &occ);
        let scene = Scene {
            lanes: std::slice::from_ref(lane),
            path: &Straight,
            visible: &visible,
            range_m: 80.0,
            tracks,
            ego: EgoOnPath {
                front_s_m: front,
                speed_mps: speed,
                length_m: 4.5,
                lane_width_m: 3.5,
                stop_s_m: EgoOnPath::stopping_point(front, speed, &params),
            },
            params: &params,
            settings,
            evidence,
            sight_end_s_m: None,
        };
        lane_state(&scene, lane)
    }

    #[test]
    fn clearing_time_accelerates_up_to_the_speed_limit() {
        // 18 m from standstill at 1 m/s²: √36 = 6 s. Capped at 4 m/s: 4 s over 8 m, then
        // 10 m at 4 m/s.
        assert!((clearing_time(18.0, 0.0, 1.0, 16.7) - 6.0).abs() < 1e-12);
        assert!((clearing_time(18.0, 0.0, 1.0, 4.0) - 6.5).abs() < 1e-12);
        // From 2 m/s: 2t + t²/2 = 6 gives t = 2.
        assert!((clearing_time(6.0, 2.0, 1.0, 16.7) - 2.0).abs() < 1e-12);
        assert_eq!(clearing_time(-1.0, 0.0, 1.0, 16.7), 0.0);
    }

    #[test]
    fn the_hypothetical_object_stands_where_the_building_hides_the_lane() {
        // Ego front at 50 m: the ray to (61.75, r) crosses y = 4 at x = 50 + 47/r, hidden
        // when that is below 57: r_vis = 47/7 = 6.714 m; minus 10 m/s · 0.5 s it is at the
        // zone, r_hyp = r_zone = 1.75, t_enter = 0.
        match state(50.0, 0.0, &lane(10.0), &[]) {
            LaneState::Hypothetical {
                r_vis_m,
                r_hyp_m,
                t_enter_s,
            } => {
                assert!(
                    r_vis_m <= 47.0 / 7.0 && r_vis_m > 47.0 / 7.0 - 0.011,
                    "{r_vis_m}"
                );
                assert_eq!((r_hyp_m, t_enter_s), (1.75, 0.0));
            }
            other => panic!("{other:?}"),
        }
        // At 56.5 m: hidden beyond 5.25 · 4 / 0.5 = 42 m; r_hyp = 37, t_enter = 35.25/10.
        // Clearing 63.5 + 4.5 - 56.5 = 11.5 m from standstill at 1 m/s² takes √23 = 4.80 s.
        match state(56.5, 0.0, &lane(10.0), &[]) {
            LaneState::Hypothetical {
                r_hyp_m, t_enter_s, ..
            } => {
                assert!((r_hyp_m - 37.0).abs() < 0.011, "{r_hyp_m}");
                assert!((t_enter_s - 3.525).abs() < 0.0011, "{t_enter_s}");
            }
            other => panic!("{other:?}"),
        }
        // At 5 m/s on the lane a hidden car needs (42 - 2.5 - 1.75)/5 = 7.55 s > 4.80 s.
        match state(56.5, 0.0, &lane(5.0), &[]) {
            LaneState::ClearsFirst(t) => assert!((t - 7.55).abs() < 0.0021, "{t}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn the_ego_that_cannot_stop_before_the_zone_is_committed() {
        // Full-brake stopping point 55 + v²/16 against zone_start = 60: v = 9 gives 60.06
        // (committed), v = 8.9 gives 59.95 (not).
        assert_eq!(state(55.0, 9.0, &lane(10.0), &[]), LaneState::Committed);
        assert!(matches!(
            state(55.0, 8.9, &lane(10.0), &[]),
            LaneState::Hypothetical { .. }
        ));
    }

    #[test]
    fn a_confirmed_car_that_can_stop_comfortably_releases_the_lane() {
        // A car centred 30 m out, 4.5 m long across the path: its front is
        // 30 - 2.25 - 1.75 = 26 m from the ego lane. It can stop at 3 m/s² when
        // u²/6 < 26, i.e. u < 12.49 m/s.
        let l = lane(13.9);
        assert_eq!(
            state(50.0, 0.0, &l, &[car(7, 0.95, 30.0, 12.4)]),
            LaneState::Released(7)
        );
        assert!(matches!(
            state(50.0, 0.0, &l, &[car(7, 0.95, 30.0, 12.5)]),
            LaneState::Hypothetical { .. }
        ));
        // Not confirmed (p < 0.9), or not on the lane (centre 9 m past the lane's line).
        assert!(matches!(
            state(50.0, 0.0, &l, &[car(7, 0.89, 30.0, 0.0)]),
            LaneState::Hypothetical { .. }
        ));
        let mut off = car(7, 0.95, 30.0, 0.0);
        off.x = 70.75;
        assert!(matches!(
            state(50.0, 0.0, &l, &[off]),
            LaneState::Hypothetical { .. }
        ));
        // Standing at its stop line (front 0.5 m from the ego lane): released; with its
        // front in the ego lane it is not.
        assert_eq!(
            state(50.0, 0.0, &l, &[car(8, 0.95, 4.5, 0.0)]),
            LaneState::Released(8)
        );
        assert!(matches!(
            state(50.0, 0.0, &l, &[car(8, 0.95, 3.9, 0.0)]),
            LaneState::Hypothetical { .. }
        ));
    }

    #[test]
    fn the_hypothetical_object_is_a_crossing_object_at_the_zone_start() {
        let params = PlannerParams::default();
        let settings = OcclusionSettings::default();
        let l = lane(10.0);
        let hidden = |_: f64, _: f64| false;
        let scene = Scene {
            lanes: std::slice::from_ref(&l),
            path: &Straight,
            visible: &hidden,
            range_m: 80.0,
            tracks: &[],
            ego: EgoOnPath {
                front_s_m: 30.0,
                speed_mps: 8.0,
                length_m: 4.5,
                lane_width_m: 3.5,
                stop_s_m: EgoOnPath::stopping_point(30.0, 8.0, &params),
            },
            params: &params,
            settings: &settings,
            evidence: &YieldEvidence::new(&settings).unwrap(),
            sight_end_s_m: None,
        };
        let objects = hypothetical_objects(&scene);
        assert_eq!(objects.len(), 1);
        let o = &objects[0];
        assert_eq!(o.id, HYPOTHETICAL_ID_BASE + 1);
        assert_eq!(o.kind, ObjectKind::Hypothetical);
        assert_eq!(o.existence, 1.0);
        let lo = o.mean[10] - params.truncation_k * o.std[10];
        assert!((lo - 59.97).abs() < 1e-12, "{lo}");
        assert!(o.speed.iter().all(|&u| u == 0.0));
        assert!((0..params.n).all(|i| o.is_present(i)));
        // With the end of the visible path at 72 m: a stopped vehicle there, after the lane's.
        let scene = Scene {
            sight_end_s_m: Some(72.0),
            ..scene
        };
        let objects = hypothetical_objects(&scene);
        assert_eq!(objects.len(), 2);
        let p = &objects[1];
        assert_eq!(
            (p.id, p.kind),
            (HYPOTHETICAL_PATH_ID, ObjectKind::Hypothetical)
        );
        assert!(p.mean.iter().all(|&m| m == 72.0) && p.speed.iter().all(|&u| u == 0.0));
        assert!((0..params.n).all(|i| p.is_present(i)));
    }

    /// A car on the lane, centre `y` m out, moving toward the path at `u` m/s, as the tracker
    /// reports it at `t_us`.
    fn approaching(y: f64, u: f64, t_us: Micros) -> Track {
        Track {
            t_us,
            ..car(7, 0.95, y, u)
        }
    }

    #[test]
    fn a_car_that_holds_its_speed_is_never_released_by_the_papers_rule() {
        // 8 m/s from 60 m out, for 4 s: it could stop at 3 m/s² (8²/6 = 10.7 m) until its
        // front is that close to the ego lane, so the capability rule releases it at once;
        // the paper's rule, never.
        let settings = OcclusionSettings::default();
        assert_eq!(settings.release, ReleaseRule::Deceleration);
        let mut evidence = YieldEvidence::new(&settings).unwrap();
        let l = lane(13.9);
        for cycle in 0..=40 {
            let t_us = cycle * 100_000;
            let y = 60.0 - 8.0 * micros_to_secs(t_us);
            let tracks = [approaching(y, 8.0, t_us)];
            evidence.update(t_us, &tracks, std::slice::from_ref(&l), &Straight, 1.75);
            let s = state_with(50.0, 0.0, &l, &tracks, (&settings, &evidence));
            assert!(
                matches!(s, LaneState::Hypothetical { .. }),
                "t = {t_us} µs: {s:?}"
            );
        }
        assert_eq!(
            state(50.0, 0.0, &l, &[approaching(60.0, 8.0, 0)]),
            LaneState::Released(7)
        );
    }

    #[test]
    fn a_car_that_brakes_to_a_stop_is_released_when_its_braking_shows() {
        // 10 m/s from 60 m out, braking at 3 m/s² from t = 1 s to a stop. Over the 1 s
        // window it has lost 3 (t - 1) m/s at t <= 2 s, a deceleration of 3 (t - 1) m/s²:
        // at least 1 m/s² from t = 4/3 s, so from the 1.4 s cycle on (at 1.3 s it is 0.9).
        // Then at 8.8 m/s it can stop at 3 m/s² within 12.9 m, and its front is
        // 46.24 - 2.25 - 1.75 = 42.24 m from the ego lane: released at 1.4 s, and it stays
        // released while it stands (its centre 50 - 100/6 = 33.33 m out from 4.33 s on).
        let settings = OcclusionSettings::default();
        let mut evidence = YieldEvidence::new(&settings).unwrap();
        let l = lane(13.9);
        let course = |t: f64| {
            if t <= 1.0 {
                (60.0 - 10.0 * t, 10.0)
            } else {
                let tb = (t - 1.0).min(10.0 / 3.0);
                (50.0 - 10.0 * tb + 1.5 * tb * tb, 10.0 - 3.0 * tb)
            }
        };
        let mut first = None;
        for cycle in 0..60 {
            let t_us = cycle * 100_000;
            let (y, u) = course(micros_to_secs(t_us));
            let tracks = [approaching(y, u, t_us)];
            evidence.update(t_us, &tracks, std::slice::from_ref(&l), &Straight, 1.75);
            match state_with(50.0, 0.0, &l, &tracks, (&settings, &evidence)) {
                LaneState::Released(7) => {
                    first.get_or_insert(t_us);
                }
                other => assert!(first.is_none(), "released, then {other:?} at {t_us} µs"),
            }
        }
        assert_eq!(first, Some(1_400_000));
        // It speeds up again (1.5 m/s² over the window, from standstill): no longer released.
        let tracks = [approaching(33.33, 0.0, 6_000_000)];
        evidence.update(
            6_000_000,
            &tracks,
            std::slice::from_ref(&l),
            &Straight,
            1.75,
        );
        assert_eq!(
            state_with(50.0, 0.0, &l, &tracks, (&settings, &evidence)),
            LaneState::Released(7)
        );
        let tracks = [approaching(32.58, 1.5, 7_000_000)];
        evidence.update(
            7_000_000,
            &tracks,
            std::slice::from_ref(&l),
            &Straight,
            1.75,
        );
        assert!(matches!(
            state_with(50.0, 0.0, &l, &tracks, (&settings, &evidence)),
            LaneState::Hypothetical { .. }
        ));
    }
}
