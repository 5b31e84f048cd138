//! The planner's object list from tracks, against hand-computed arrays.

mod common;

use common::StraightPath;
use phantasis_model::{ObjectPrediction, Origin, PathFrame, PlannerParams, Track};
use phantasis_sensor::predict_objects;

const LANE_M: f64 = 3.5;
const SPEED_FLOOR_MPS: f64 = 0.5;

/// A track at path coordinates (s, d) of `path`, with path-relative velocity (u, w),
/// path-relative box heading, and a covariance diagonal in path axes
/// (var along, var across, speed var along, speed var across), rotated into the plane.
fn track_on(
    path: &StraightPath,
    id: u64,
    sd: (f64, f64),
    uw: (f64, f64),
    heading_rel: f64,
    var: [f64; 4],
) -> Track {
    let (x, y) = path.to_plane(sd.0, sd.1);
    let (s, c) = path.heading.sin_cos();
    // R diag(a, b) Rᵀ for R the rotation by the path heading.
    let rot = |a: f64, b: f64| {
        [
            [c * c * a + s * s * b, c * s * (a - b)],
            [c * s * (a - b), s * s * a + c * c * b],
        ]
    };
    let (pp, vv) = (rot(var[0], var[1]), rot(var[2], var[3]));
    let mut cov = [[0.0; 4]; 4];
    for i in 0..2 {
        for j in 0..2 {
            cov[i][j] = pp[i][j];
            cov[i + 2][j + 2] = vv[i][j];
        }
    }
    Track {
        id,
        existence: 0.4,
        x,
        y,
        vx: c * uw.0 - s * uw.1,
        vy: s * uw.0 + c * uw.1,
        covariance: cov,
        length: 4.5,
        width: 1.8,
        heading: path.heading + heading_rel,
        t_us: 0,
        born_us: 0,
        last_detected_us: 0,
        detections: 5,
        origin: Origin::Phantom(9),
    }
}

fn assert_close(name: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{name}: length");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= tol, "{name}[{i}]: {g} vs {w}");
    }
}

fn only(mut objects: Vec<ObjectPrediction>) -> ObjectPrediction {
    assert_eq!(objects.len(), 1);
    objects.pop().unwrap()
}

#[test]
fn stationary_object_40_m_ahead_matches_the_hand_computed_arrays() {
    let params = PlannerParams {
        n: 6,
        ts: 0.5,
        ..PlannerParams::default()
    };
    // std_s = 0.4 m; speed std 0.6 m/s from the covariance (above the 0.5 floor).
    // std_i = √(0.16 + (0.6 t)²) at t = 0, 0.5, ..., 2.5: √0.16, √0.25, √0.52, √0.97, √1.6, √2.41.
    let std = [
        0.4,
        0.5,
        0.721_110_255_093,
        0.984_885_780_180,
        1.264_911_064_067,
        1.552_417_469_626,
    ];
    let lo = [
        48.8,
        48.5,
        47.836_669_234_722,
        47.045_342_659_461,
        46.205_266_807_798,
        45.342_747_591_122,
    ];
    // The same scene on a path along +x from the origin, and on a rotated, shifted path.
    for (path, s_offset) in [
        (
            StraightPath {
                x0: 0.0,
                y0: 0.0,
                s0: 0.0,
                heading: 0.0,
            },
            0.0,
        ),
        (
            StraightPath {
                x0: 100.0,
                y0: -20.0,
                s0: 500.0,
                heading: 0.6,
            },
            500.0,
        ),
    ] {
        let ego_front_s = 10.0 + s_offset;
        // Rear face 40 m ahead of the front bumper: centre at 10 + 40 + 4.5/2.
        let track = track_on(
            &path,
            3,
            (52.25 + s_offset, 0.3),
            (0.0, 0.0),
            0.0,
            [0.16, 0.25, 0.36, 0.09],
        );
        let o = only(predict_objects(
            &[track],
            &path,
            ego_front_s,
            LANE_M,
            &params,
            SPEED_FLOOR_MPS,
        ));
        assert_eq!(o.id, 3);
        assert_eq!(o.existence, 0.4);
        assert_close("mean", &o.mean, &[50.0 + s_offset; 6], 1e-9);
        assert_close("std", &o.std, &std, 1e-9);
        assert_close("speed", &o.speed, &[0.0; 6], 1e-12);
        let lower: Vec<f64> = o
            .mean
            .iter()
            .zip(&o.std)
            .map(|(m, s)| m - 3.0 * s - s_offset)
            .collect();
        assert_close("lower bound (k = 3)", &lower, &lo, 1e-9);
        assert_eq!(o.present, Some(vec![true; 6]));
    }
}

#[test]
fn speed_std_floor_applies_when_the_covariance_is_smaller() {
    let params = PlannerParams {
        n: 3,
        ts: 1.0,
        ..PlannerParams::default()
    };
    let path = StraightPath {
        x0: 0.0,
        y0: 0.0,
        s0: 0.0,
        heading: 0.0,
    };
    // Speed variance 0.01 (std 0.1) along the path: the 0.5 m/s floor wins;
    // std = √(0.09 + (0.5 t)²) = 0.3, √0.34, √1.09.
    let track = track_on(
        &path,
        1,
        (30.0, 0.0),
        (0.0, 0.0),
        0.0,
        [0.09, 0.09, 0.01, 0.01],
    );
    let o = only(predict_objects(
        &[track],
        &path,
        0.0,
        LANE_M,
        &params,
        SPEED_FLOOR_MPS,
    ));
    assert_close(
        "std",
        &o.std,
        &[0.3, 0.583_095_189_485, 1.044_030_650_891],
        1e-9,
    );
}

#[test]
fn a_car_changing_into_the_ego_lane_becomes_present_at_the_hand_computed_index() {
    let params = PlannerParams::default(); // n = 60, ts = 0.1 s
    let path = StraightPath {
        x0: 5.0,
        y0: 2.0,
        s0: 0.0,
        heading: -0.3,
    };
    // Left lane (d = 3.5 m), 10 m/s along the path, 1 m/s towards the ego lane.
    // Box aligned with the path: present when 3.5 - t <= 1.75 + 0.9, i.e. t >= 0.85 s: i = 9.
    // Box along its velocity (1 in 10): the extent across the path is
    // (2.25 · 0.1 + 0.9) / √1.01 = 1.119417 m, so t >= 0.630583 s: i = 7.
    for (heading_rel, switch) in [(0.0, 9), ((-0.1f64).atan(), 7)] {
        let track = track_on(
            &path,
            4,
            (32.25, 3.5),
            (10.0, -1.0),
            heading_rel,
            [0.09, 0.09, 0.25, 0.25],
        );
        let o = only(predict_objects(
            &[track],
            &path,
            10.0,
            LANE_M,
            &params,
            SPEED_FLOOR_MPS,
        ));
        let present = o.present.clone().unwrap();
        let expected: Vec<bool> = (0..60).map(|i| i >= switch).collect();
        assert_eq!(present, expected, "box heading {heading_rel}");
        // The face nearest to the ego: 32.25 - 2.25 for the aligned box,
        // 32.25 - (2.25 + 0.09) / √1.01 for the turned one; it moves at 10 m/s.
        let face = if switch == 9 {
            30.0
        } else {
            32.25 - 2.34 / 1.01f64.sqrt()
        };
        let want: Vec<f64> = (0..60).map(|i| face + i as f64).collect();
        assert_close("mean", &o.mean, &want, 1e-9);
        assert_close("speed", &o.speed, &[10.0; 60], 1e-9);
    }
}

#[test]
fn objects_behind_never_present_are_left_out_and_oncoming_ones_are_not_clamped() {
    let params = PlannerParams {
        n: 5,
        ts: 0.5,
        ..PlannerParams::default()
    };
    let path = StraightPath {
        x0: 0.0,
        y0: 0.0,
        s0: 100.0,
        heading: 1.0,
    };
    let var = [0.09, 0.09, 0.25, 0.25];
    let tracks = [
        // Oncoming at 8 m/s; its nearest face (its front) at 130 m.
        track_on(
            &path,
            9,
            (132.25, -0.5),
            (-8.0, 0.0),
            std::f64::consts::PI,
            var,
        ),
        // Nearest face exactly at the front bumper: kept.
        track_on(&path, 7, (122.25, 0.0), (0.0, 0.0), 0.0, var),
        // Nearest face 0.1 m behind the front bumper: left out.
        track_on(&path, 2, (122.15, 0.0), (5.0, 0.0), 0.0, var),
        // In the next lane, staying there: never present, left out.
        track_on(&path, 5, (150.0, 3.5), (3.0, 0.0), 0.0, var),
    ];
    let objects = predict_objects(&tracks, &path, 120.0, LANE_M, &params, SPEED_FLOOR_MPS);
    let ids: Vec<u64> = objects.iter().map(|o| o.id).collect();
    assert_eq!(ids, vec![7, 9]);
    let oncoming = &objects[1];
    assert_close(
        "oncoming mean",
        &oncoming.mean,
        &[130.0, 126.0, 122.0, 118.0, 114.0],
        1e-9,
    );
    assert_close("oncoming speed", &oncoming.speed, &[-8.0; 5], 1e-9);
}
