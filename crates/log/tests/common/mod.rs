//! A small synthetic episode shared by the integration tests, and functions that read logs back.

// Each test binary uses a different part of this module.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::Path;

use phantasis_log::{
    keys, BranchLine, EpisodeLog, LabeledBox, LogFrame, LogMetadata, PlanLog, Scalars, TrackBox,
};
use phantasis_model::{EgoState, OrientedBox, Policy};

/// Frame step, µs.
pub const DT_US: i64 = 100_000;
/// Number of frames of the synthetic episode.
pub const FRAMES: usize = 40;
/// Pin index and support points of the synthetic plans.
pub const PIN: usize = 2;
pub const N: usize = 12;

/// The plane point of arc length `s` on the synthetic (gently bending) path.
pub fn path_point(s: f64) -> (f64, f64) {
    (s, 0.01 * s * s)
}

fn boxed(x: f64, y: f64, yaw: f64) -> OrientedBox {
    OrientedBox {
        x,
        y,
        yaw,
        length: 4.5,
        width: 1.8,
    }
}

/// Frame `k` of the synthetic episode: the ego drives at 10 m/s; a real object stands at
/// x = 60 m; a phantom is active in frames 10..25; its track lives in frames 12..30 with a
/// falling existence; a plan arrives every second frame (C with A and B, then Z from 24 on).
pub fn frame(k: usize) -> LogFrame {
    let t_us = k as i64 * DT_US;
    let t = t_us as f64 * 1e-6;
    let x = 10.0 * t;
    let ego = EgoState {
        x,
        y: 0.0,
        yaw: 0.02 * t,
        v: 10.0,
        a: -0.1 * t,
        steer: 0.0,
    };
    let objects = vec![LabeledBox {
        id: 3,
        bbox: boxed(60.0, 0.0, 0.0),
    }];
    let phantoms = if (10..25).contains(&k) {
        vec![LabeledBox {
            id: 9,
            bbox: boxed(40.0, 0.5, 0.1),
        }]
    } else {
        vec![]
    };
    let mut tracks = vec![TrackBox {
        id: 1,
        bbox: boxed(60.0 + 0.01 * k as f64, 0.05, 0.0),
        existence: (0.5 + 0.0125 * k as f64).min(1.0),
    }];
    if (12..30).contains(&k) {
        tracks.push(TrackBox {
            id: 2,
            bbox: boxed(40.2, 0.4, 0.1),
            existence: 0.6 - 0.03 * (k - 12) as f64,
        });
    }
    let existence = tracks.get(1).map(|tr| tr.existence);
    let plan = (k % 2 == 0).then(|| plan_at(k, t_us, x));
    let (w_a, w_b) = match existence {
        Some(p) if k < 24 => (Some(1.0 - p), Some(p)),
        _ => (None, None),
    };
    let policy = if k < 24 { Policy::C } else { Policy::Z };
    LogFrame {
        time_us: t_us,
        ego,
        ego_box: boxed(x + 0.9, 0.0, ego.yaw),
        objects,
        phantoms,
        tracks,
        plan,
        scalars: Scalars {
            speed_mps: Some(ego.v),
            accel_mps2: Some(ego.a),
            jerk_mps3: Some(-0.1),
            existence,
            w_a,
            w_b,
            solve_time_us: None,
            policy: Some(policy),
        },
    }
}

fn branch(name: &str, weight: f64, s0: f64, v: f64, decel: f64) -> BranchLine {
    let s_m: Vec<f64> = (0..N)
        .map(|i| {
            let t = i as f64 * 0.1;
            s0 + v * t - 0.5 * decel * t * t
        })
        .collect();
    let points = s_m.iter().map(|&s| path_point(s)).collect();
    BranchLine {
        name: name.to_owned(),
        weight,
        s_m,
        points,
    }
}

fn plan_at(k: usize, t_us: i64, s0: f64) -> PlanLog {
    let branches = if k < 24 {
        vec![
            branch("A", 0.7, s0, 10.0, 0.0),
            branch("B", 0.3, s0, 10.0, 2.0),
        ]
    } else {
        vec![branch("Z", 1.0, s0, 10.0, 6.0)]
    };
    let policy = if k < 24 { Policy::C } else { Policy::Z };
    let fallback = (k >= 24).then(|| "infeasible".to_owned());
    PlanLog {
        policy,
        fallback,
        t0_us: t_us,
        ts_us: 100_000,
        pin: PIN,
        branches,
    }
}

/// All frames of the synthetic episode.
pub fn episode() -> Vec<LogFrame> {
    (0..FRAMES).map(frame).collect()
}

/// The metadata the tests write.
pub fn metadata() -> LogMetadata {
    LogMetadata::default()
        .with(keys::SCENARIO, "ghost_at_crossing")
        .with(keys::SCENARIO_HASH, "9f2c0d1e")
        .with(keys::SEED, "42")
        .with(keys::PLAN, "C")
        .with(keys::PLANNER_SETTINGS, r#"{"ts":0.1,"n":12,"pin":2}"#)
        .with(keys::SENSOR_SETTINGS, r#"{"cycle_s":0.1}"#)
}

/// Writes `frames` to `path` and finishes the log.
pub fn write_log(path: &Path, frames: &[LogFrame]) {
    let mut log = EpisodeLog::create(path, &metadata()).expect("create");
    for f in frames {
        log.write_frame(f).expect("write_frame");
    }
    let out = log.finish().expect("finish");
    assert_eq!(out, path);
}

/// File names in `dir`, sorted.
pub fn dir_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("read_dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Messages of a log grouped by topic: (log time, publish time, data) in file order.
pub fn messages_by_topic(bytes: &[u8]) -> BTreeMap<String, Vec<(u64, u64, Vec<u8>)>> {
    let mut out: BTreeMap<String, Vec<(u64, u64, Vec<u8>)>> = BTreeMap::new();
    for m in mcap::MessageStream::new(bytes).expect("stream") {
        let m = m.expect("message");
        out.entry(m.channel.topic.clone()).or_default().push((
            m.log_time,
            m.publish_time,
            m.data.into_owned(),
        ));
    }
    out
}
