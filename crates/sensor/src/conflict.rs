//! The crossing conflict of a tracked vehicle of unknown intention, as the planner takes it
//! ([`CrossingConflict`]): where its lane meets the ego path, its course toward the ego path
//! from the track's estimate, and the intention estimate.
//!
//! For a published track on a [`CrossingLane`] (on the approach side, see
//! [`crossing_speed`]) with an intention estimate, projected onto the ego path as the
//! prediction projects it (`predict`: centre offset `d_c`, lateral speed `w`, their variances
//! `var_d`, `var_w`, half extent `h_d` across the path), `side` the sign of the lane's side and
//! `r_zone` half the ego lane's width:
//!
//! ```text
//! distance      = side · d_c - h_d - r_zone         its front to the ego lane's edge, m
//! distance_std  = √var_d
//! exit_distance = 2 r_zone + 2 h_d                  entering the ego lane until its rear is out
//! speed         = -side · w,  speed_std = √max(var_w, speed_std_mps²)    when |w| > motion_z · σ_w
//! speed         = speed_std = 0                                          otherwise (standing)
//! ```
//!
//! the lateral counterpart of the prediction's significance rule: a vehicle whose speed
//! toward the ego path is within `motion_z` standard deviations of 0 is predicted standing,
//! and never arrives. Of several such tracks the nearest one (smallest `distance`, then
//! smallest id) is the conflict: the planner takes one.

use phantasis_model::{CrossingConflict, CrossingLane, PathFrame, Track, TrackerSettings};

use crate::intention::{crossing_speed, IntentionFilter};
use crate::predict::Projection;

/// What the conflicts of one cycle depend on besides the tracks.
#[derive(Clone, Copy)]
pub struct ConflictScene<'a> {
    /// The lanes crossing the ego path.
    pub lanes: &'a [CrossingLane],
    /// The ego's reference path.
    pub path: &'a dyn PathFrame,
    /// The ego's length, m.
    pub ego_length_m: f64,
    /// The width of the ego's lane, m.
    pub lane_width_m: f64,
    /// The tracker's settings (`motion_z`, `speed_std_mps`).
    pub tracker: &'a TrackerSettings,
    /// Deceleration at which a vehicle that yields stops, m/s² (the conflict's `yield_decel`).
    pub yield_decel_mps2: f64,
}

/// The conflict of one track on one lane with the intention estimate `p_go` and the
/// selection rule's threshold `h_max_nats`; `None` when the track is not on the lane's
/// approach side.
pub fn track_conflict(
    track: &Track,
    lane: &CrossingLane,
    scene: &ConflictScene<'_>,
    (p_go, h_max_nats): (f64, f64),
) -> Option<CrossingConflict> {
    let r_zone = 0.5 * scene.lane_width_m;
    crossing_speed(track, lane, scene.path, r_zone)?;
    let g = Projection::of(track, scene.path);
    let side = lane.from.sign();
    let settings = scene.tracker;
    let (speed, speed_std) = if g.drifting(settings.motion_z) {
        let floor = settings.speed_std_mps * settings.speed_std_mps;
        (-side * g.w, g.var_w.max(floor).sqrt())
    } else {
        (0.0, 0.0)
    };
    Some(CrossingConflict {
        object: track.id,
        zone_start: lane.zone_start_m(),
        zone_end: lane.zone_end_m(),
        ego_length: scene.ego_length_m,
        distance: side * g.d_c - g.half_d - r_zone,
        distance_std: g.var_d.max(0.0).sqrt(),
        exit_distance: 2.0 * (r_zone + g.half_d),
        speed,
        speed_std,
        p_go,
        h_max_nats,
        yield_decel: scene.yield_decel_mps2,
    })
}

/// The conflict of the nearest published track on a crossing lane that `filter` estimates
/// an intention for (module docs); `None` when there is none.
pub fn nearest_conflict(
    filter: &IntentionFilter,
    tracks: &[Track],
    scene: &ConflictScene<'_>,
) -> Option<CrossingConflict> {
    let h_max = filter.settings().h_max_nats;
    tracks
        .iter()
        .filter(|t| t.published_us.is_some())
        .filter_map(|t| {
            let p_go = filter.p_go(t.id)?;
            scene
                .lanes
                .iter()
                .find_map(|lane| track_conflict(t, lane, scene, (p_go, h_max)))
        })
        .min_by(|a, b| {
            a.distance
                .total_cmp(&b.distance)
                .then(a.object.cmp(&b.object))
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use phantasis_model::{IntentionSettings, Side};

    use crate::test_support::{crossing_car, Straight};

    fn lane() -> CrossingLane {
        CrossingLane {
            id: 1,
            s_m: 61.75,
            width_m: 3.5,
            from: Side::Left,
            speed_limit_mps: 13.9,
        }
    }

    fn track(y: f64, toward: f64, var_v: f64) -> Track {
        let mut covariance = [[0.0; 4]; 4];
        covariance[1][1] = 0.09;
        covariance[0][0] = 0.04;
        covariance[2][2] = var_v;
        covariance[3][3] = var_v;
        Track {
            covariance,
            born_us: -1_000_000,
            published_us: Some(-900_000),
            ..crossing_car(3, 0.95, y, toward)
        }
    }

    fn scene<'a>(lanes: &'a [CrossingLane], tracker: &'a TrackerSettings) -> ConflictScene<'a> {
        ConflictScene {
            lanes,
            path: &Straight,
            ego_length_m: 4.5,
            lane_width_m: 3.5,
            tracker,
            yield_decel_mps2: 3.0,
        }
    }

    #[test]
    fn a_crossing_track_is_a_conflict_with_its_lateral_course() {
        // Centre 30 m out, 4.5 m long across the path: its front is 30 - 2.25 - 1.75 = 26 m
        // from the ego lane; it leaves the ego lane after 3.5 + 4.5 = 8 m; σ_d = 0.3 m
        // (var_y = 0.09). Speed 10 m/s with σ_w = 0.2 m/s, floored at 0.5 m/s.
        let settings = TrackerSettings::default();
        let lanes = [lane()];
        let scene = scene(&lanes, &settings);
        let c = track_conflict(&track(30.0, 10.0, 0.04), &lanes[0], &scene, (0.7, 0.5))
            .expect("on the lane");
        assert_eq!((c.object, c.zone_start, c.zone_end), (3, 60.0, 63.5));
        assert!((c.distance - 26.0).abs() < 1e-12);
        assert!((c.distance_std - 0.3).abs() < 1e-12);
        assert!((c.exit_distance - 8.0).abs() < 1e-12);
        assert!((c.speed - 10.0).abs() < 1e-12 && (c.speed_std - 0.5).abs() < 1e-12);
        assert_eq!(
            (c.p_go, c.h_max_nats, c.ego_length, c.yield_decel),
            (0.7, 0.5, 4.5, 3.0)
        );
        // 0.5 m/s with σ_w = 0.3 m/s is within 3 σ of 0: predicted standing.
        let c = track_conflict(&track(30.0, 0.5, 0.09), &lanes[0], &scene, (0.7, 0.5)).unwrap();
        assert_eq!((c.speed, c.speed_std), (0.0, 0.0));
        // Inside the ego lane: no conflict (it is an ordinary object there).
        assert!(track_conflict(&track(1.0, 10.0, 0.04), &lanes[0], &scene, (0.7, 0.5)).is_none());
    }

    #[test]
    fn the_nearest_published_track_with_an_estimate_is_the_conflict() {
        let s = IntentionSettings::default();
        let lanes = [lane()];
        let mut filter = IntentionFilter::new(&s).unwrap();
        let (near, mut far, mut young) = (
            track(20.0, 10.0, 0.04),
            track(40.0, 10.0, 0.04),
            track(10.0, 10.0, 0.04),
        );
        far.id = 4;
        young.id = 5;
        young.published_us = None;
        let tracks = [far.clone(), near.clone(), young];
        filter.update(0, &tracks, &lanes, &Straight, 1.75);
        let settings = TrackerSettings::default();
        let scene = scene(&lanes, &settings);
        let c = nearest_conflict(&filter, &tracks, &scene).unwrap();
        assert_eq!(c.object, 3);
        assert_eq!(c.p_go, 0.5);
        // Without an estimate (a filter that never saw them): none.
        let fresh = IntentionFilter::new(&s).unwrap();
        assert!(nearest_conflict(&fresh, &tracks, &scene).is_none());
    }
}
