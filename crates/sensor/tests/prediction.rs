//! The planner's object list from tracks, against hand-computed arrays: the extrapolating
//! prediction (every speed carried over the horizon), the default prediction (only
//! significant speeds carried), and the publication filter.

mod common;

use common::StraightPath;
use phantasis_model::{
    ObjectPrediction, Origin, PathFrame, PlannerParams, PredictionModel, Track, TrackerSettings,
};
use phantasis_sensor::predict_objects;

const LANE_M: f64 = 3.5;

/// The extrapolating prediction with a speed std floor of 0.5 m/s, present where the mean
/// is in the lane (no lateral margin).
fn extrapolate() -> TrackerSettings {
    TrackerSettings {
        prediction: PredictionModel::Extrapolate,
        speed_std_mps: 0.5,
        presence_z: 0.0,
        ..TrackerSettings::default()
    }
}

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
        maneuver_p: Some(0.1),
        published_us: Some(0),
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
            &extrapolate(),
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
        &extrapolate(),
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
            &extrapolate(),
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
    let objects = predict_objects(&tracks, &path, 120.0, LANE_M, &params, &extrapolate());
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

/// A track on `path` at path coordinates `sd`, path-relative velocity `uw`, box along the
/// path, and covariance `p_path` in path axes (s, d, u, w), rotated into the plane.
fn track_with_covariance(
    path: &StraightPath,
    sd: (f64, f64),
    uw: (f64, f64),
    p_path: [[f64; 4]; 4],
) -> Track {
    let mut track = track_on(path, 1, sd, uw, 0.0, [1.0; 4]);
    let (s, c) = path.heading.sin_cos();
    // R4 = diag(R, R) with R the rotation by the path heading: P = R4 P_path R4ᵀ.
    let r = |i: usize, j: usize| -> f64 {
        match (i / 2 == j / 2, i % 2, j % 2) {
            (false, _, _) => 0.0,
            (true, 0, 0) | (true, 1, 1) => c,
            (true, 1, 0) => s,
            _ => -s,
        }
    };
    for i in 0..4 {
        for j in 0..4 {
            track.covariance[i][j] = (0..4)
                .flat_map(|k| (0..4).map(move |l| (k, l)))
                .map(|(k, l)| r(i, k) * p_path[k][l] * r(j, l))
                .sum();
        }
    }
    track
}

fn paths() -> [StraightPath; 2] {
    [
        StraightPath::along_x(),
        StraightPath {
            x0: -40.0,
            y0: 15.0,
            s0: 200.0,
            heading: -2.2,
        },
    ]
}

#[test]
fn a_standing_object_is_predicted_standing_and_its_lower_bound_does_not_recede() {
    let params = PlannerParams::default(); // n = 60, ts = 0.1 s
    for path in paths() {
        // Speed 0.2 m/s along the path with std 0.3: |u| < 3 σ_u, noise rather than motion.
        // The lateral speed 0.25 m/s with std 0.3 likewise.
        let p = [
            [0.16, 0.0, 0.01, 0.0],
            [0.0, 0.09, 0.0, 0.0],
            [0.01, 0.0, 0.09, 0.0],
            [0.0, 0.0, 0.0, 0.09],
        ];
        let track = track_with_covariance(&path, (path.s0 + 40.0, 1.0), (0.2, 0.25), p);
        let o = only(predict_objects(
            &[track],
            &path,
            path.s0,
            LANE_M,
            &params,
            &TrackerSettings::default(),
        ));
        // The face nearest to the ego: 40 - 2.25; std_s = 0.4 throughout; speed 0.
        assert_close("mean", &o.mean, &[path.s0 + 37.75; 60], 1e-9);
        assert_close("std", &o.std, &[0.4; 60], 1e-12);
        assert_close("speed", &o.speed, &[0.0; 60], 0.0);
        assert_eq!(o.present, Some(vec![true; 60]));
        // The extrapolation of the same track recedes: mean 37.75 + 0.2 t, std
        // √(0.16 + (0.5 t)²); at t = 5.9 s the lower bound is 38.93 - 3 · 2.9776 = 30.00.
        let e = only(predict_objects(
            &[track_with_covariance(
                &path,
                (path.s0 + 40.0, 1.0),
                (0.2, 0.25),
                p,
            )],
            &path,
            path.s0,
            LANE_M,
            &params,
            &extrapolate(),
        ));
        let lower_59 = e.mean[59] - 3.0 * e.std[59] - path.s0;
        let want = 37.75 + 0.2 * 5.9 - 3.0 * (0.16 + 2.95f64 * 2.95).sqrt();
        assert!((lower_59 - want).abs() < 1e-9, "{lower_59} vs {want}");
    }
}

#[test]
fn a_moving_object_is_extrapolated_with_its_own_covariance() {
    let params = PlannerParams {
        n: 3,
        ts: 1.0,
        ..PlannerParams::default()
    };
    // var_s = 0.09, cov_su = 0.02, var_u = 0.04 (σ_u 0.2 m/s); u = 10 m/s is significant.
    let p = [
        [0.09, 0.0, 0.02, 0.0],
        [0.0, 0.09, 0.0, 0.0],
        [0.02, 0.0, 0.04, 0.0],
        [0.0, 0.0, 0.0, 0.04],
    ];
    for path in paths() {
        let track = track_with_covariance(&path, (path.s0 + 30.0, 0.0), (10.0, 0.0), p);
        for (floor, std) in [
            // std² = 0.09 + 0.04 t + 0.25 t² (floor 0.5 m/s): 0.09, 0.38, 1.17.
            (0.5, [0.3, 0.616_441_400_297, 1.081_665_382_639]),
            // std² = 0.09 + 0.04 t + 0.04 t² (no floor): 0.09, 0.17, 0.33.
            (0.0, [0.3, 0.412_310_562_562, 0.574_456_264_654]),
        ] {
            let settings = TrackerSettings {
                speed_std_mps: floor,
                ..TrackerSettings::default()
            };
            let o = only(predict_objects(
                std::slice::from_ref(&track),
                &path,
                path.s0,
                LANE_M,
                &params,
                &settings,
            ));
            let face = path.s0 + 27.75;
            assert_close("mean", &o.mean, &[face, face + 10.0, face + 20.0], 1e-9);
            assert_close("std", &o.std, &std, 1e-9);
            assert_close("speed", &o.speed, &[10.0; 3], 1e-9);
        }
    }
}

#[test]
fn speeds_are_significant_beyond_motion_z_standard_deviations() {
    let params = PlannerParams {
        n: 2,
        ts: 1.0,
        ..PlannerParams::default()
    };
    let path = &paths()[1];
    let p = [
        [0.09, 0.0, 0.0, 0.0],
        [0.0, 0.09, 0.0, 0.0],
        [0.0, 0.0, 0.04, 0.0],
        [0.0, 0.0, 0.0, 0.04],
    ];
    // σ_u = 0.2 m/s: with z = 3 the threshold is 0.6 m/s, with z = 2 it is 0.4 m/s.
    for (u, z, moving) in [
        (0.61, 3.0, true),
        (0.59, 3.0, false),
        (-0.61, 3.0, true),
        (0.59, 2.0, true),
        (0.39, 2.0, false),
    ] {
        let settings = TrackerSettings {
            motion_z: z,
            ..TrackerSettings::default()
        };
        let track = track_with_covariance(path, (path.s0 + 30.0, 0.0), (u, 0.0), p);
        let o = only(predict_objects(
            &[track],
            path,
            path.s0,
            LANE_M,
            &params,
            &settings,
        ));
        let speed = if moving { u } else { 0.0 };
        assert!((o.speed[1] - speed).abs() < 1e-9, "u {u}, z {z}");
        assert!((o.mean[1] - o.mean[0] - speed).abs() < 1e-9, "u {u}, z {z}");
    }
}

#[test]
fn lateral_motion_moves_into_the_lane_only_when_significant() {
    let params = PlannerParams::default(); // n = 60, ts = 0.1 s
    let path = &paths()[0];
    // A van parked beside the lane: centre 3.2 m right, 2 m wide; it reaches the lane when
    // |d| <= 1.75 + 1.0 = 2.75 m. σ_w = 0.2 m/s.
    let p = [
        [0.09, 0.0, 0.0, 0.0],
        [0.0, 0.09, 0.0, 0.0],
        [0.0, 0.0, 0.04, 0.0],
        [0.0, 0.0, 0.0, 0.04],
    ];
    let van = |w: f64| {
        let mut t = track_with_covariance(path, (30.0, -3.2), (0.0, w), p);
        t.length = 5.5;
        t.width = 2.0;
        t
    };
    let predict = |track: Track, settings: &TrackerSettings| {
        predict_objects(&[track], path, 0.0, LANE_M, &params, settings)
    };
    // 0.1 m/s toward the lane is noise (< 0.6): never present, left out. Extrapolated it
    // reaches the lane at t = 0.45 / 0.1 = 4.5 s: present from i = 46 (d = -2.74 m at 4.6 s;
    // -2.75 at 4.5 s rounds either way, so it is not asserted).
    assert!(predict(van(0.1), &TrackerSettings::default()).is_empty());
    let e = only(predict(van(0.1), &extrapolate()));
    let present = e.present.unwrap();
    assert!(present[46..].iter().all(|&p| p) && present[..45].iter().all(|&p| !p));
    // 1 m/s toward the lane is significant. Present where |d| <= 2.75 m plus the lateral
    // margin presence_z · σ_d, with presence_z = 1: 0.3 m, from t = 0.15 s, i = 2
    // (d = -3.0 m); without the margin from t = 0.45 s, i = 5 (d = -2.7 m).
    let one_std = TrackerSettings {
        presence_z: 1.0,
        ..TrackerSettings::default()
    };
    let o = only(predict(van(1.0), &one_std));
    let want: Vec<bool> = (0..60).map(|i| i >= 2).collect();
    assert_eq!(o.present, Some(want));
    let mean_only = TrackerSettings {
        presence_z: 0.0,
        ..TrackerSettings::default()
    };
    let o = only(predict(van(1.0), &mean_only));
    let want: Vec<bool> = (0..60).map(|i| i >= 5).collect();
    assert_eq!(o.present, Some(want));
}

#[test]
fn an_object_at_the_lane_edge_is_present_within_presence_z_lateral_deviations() {
    let params = PlannerParams::default();
    let path = &paths()[1];
    // A standing pedestrian (0.5 m box) right of the lane: it reaches the lane when
    // |d| <= 1.75 + 0.25 = 2.0 m. Lateral std 0.15 m; no speed to speak of.
    let p = [
        [0.04, 0.0, 0.0, 0.0],
        [0.0, 0.0225, 0.0, 0.0],
        [0.0, 0.0, 0.25, 0.0],
        [0.0, 0.0, 0.0, 0.25],
    ];
    let at = |d: f64| {
        let mut t = track_with_covariance(path, (230.0, d), (0.0, 0.0), p);
        t.length = 0.5;
        t.width = 0.5;
        t
    };
    let present = |d: f64, z: f64| {
        let settings = TrackerSettings {
            presence_z: z,
            ..TrackerSettings::default()
        };
        let objects = predict_objects(&[at(d)], path, 200.0, LANE_M, &params, &settings);
        match objects.as_slice() {
            [] => false,
            [o] => {
                let flags = o.present.clone().unwrap();
                assert!(flags.iter().all(|&f| f), "a standing object: all or none");
                true
            }
            _ => panic!("one track, one object"),
        }
    };
    // 4 cm outside: absent by its mean, present with one std (reach 2.15 m).
    assert!(!present(-2.04, 0.0));
    assert!(present(-2.04, 1.0));
    // 0.2 m outside: beyond one std (2.15), within two (2.3).
    assert!(!present(-2.2, 1.0));
    assert!(present(-2.2, 2.0));
    // The same on the other side, and inside the lane whatever the margin.
    assert!(present(2.14, 1.0) && !present(2.16, 1.0));
    assert!(present(-1.9, 0.0));
}

#[test]
fn unpublished_tracks_are_not_handed_to_the_planner() {
    let params = PlannerParams::default();
    let path = &paths()[0];
    let mut tentative = track_on(path, 8, (40.0, 0.0), (0.0, 0.0), 0.0, [0.09; 4]);
    tentative.published_us = None;
    let published = track_on(path, 3, (50.0, 0.0), (0.0, 0.0), 0.0, [0.09; 4]);
    for settings in [TrackerSettings::default(), extrapolate()] {
        let objects = predict_objects(
            &[tentative.clone(), published.clone()],
            path,
            0.0,
            LANE_M,
            &params,
            &settings,
        );
        let ids: Vec<u64> = objects.iter().map(|o| o.id).collect();
        assert_eq!(ids, vec![3]);
    }
}
