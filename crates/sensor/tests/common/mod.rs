//! What several tests share: a straight reference path, the motion of a braking object,
//! a busy scene, and one sensor cycle of a detector and a tracker.

#![allow(dead_code)]

use phantasis_model::{
    Detection, DetectorRates, MotionModel, Origin, PathFrame, PredictionModel, SensorPose,
    SensorSettings, TrackerSettings, TruthObject,
};
use phantasis_sensor::{Detector, Tracker};
use rand::Rng;

/// The sensor cycle of the tests, µs.
pub const CYCLE_US: i64 = 100_000;

/// A straight line through `(x0, y0)` along `heading` (rad); arc length `s0` at `(x0, y0)`.
pub struct StraightPath {
    pub x0: f64,
    pub y0: f64,
    pub s0: f64,
    pub heading: f64,
}

impl StraightPath {
    /// The path along +x from the origin: path and plane coordinates coincide.
    pub fn along_x() -> StraightPath {
        StraightPath {
            x0: 0.0,
            y0: 0.0,
            s0: 0.0,
            heading: 0.0,
        }
    }
}

impl PathFrame for StraightPath {
    fn to_path(&self, x: f64, y: f64) -> (f64, f64) {
        let (sin_h, cos_h) = self.heading.sin_cos();
        let (dx, dy) = (x - self.x0, y - self.y0);
        (self.s0 + cos_h * dx + sin_h * dy, -sin_h * dx + cos_h * dy)
    }

    fn heading_at(&self, _s: f64) -> f64 {
        self.heading
    }

    fn to_plane(&self, s: f64, d: f64) -> (f64, f64) {
        let (sin_h, cos_h) = self.heading.sin_cos();
        let ds = s - self.s0;
        (
            self.x0 + cos_h * ds - sin_h * d,
            self.y0 + sin_h * ds + cos_h * d,
        )
    }
}

/// Distance travelled (m) and speed (m/s) at `t_s` of an object that drives at `v0_mps`
/// and from `at_s` brakes at `decel_mps2` to a standstill.
pub fn braking(t_s: f64, v0_mps: f64, at_s: f64, decel_mps2: f64) -> (f64, f64) {
    let t_stop = at_s + v0_mps / decel_mps2;
    let tau = t_s.min(t_stop);
    if tau <= at_s {
        (v0_mps * tau, v0_mps)
    } else {
        let b = tau - at_s;
        (
            v0_mps * at_s + v0_mps * b - 0.5 * decel_mps2 * b * b,
            v0_mps - decel_mps2 * b,
        )
    }
}

/// A vehicle or pedestrian truth moving at `(vx, vy)`, its box along its velocity.
pub fn mover(origin: Origin, x: f64, y: f64, v: (f64, f64), size: (f64, f64)) -> TruthObject {
    TruthObject {
        origin,
        x,
        y,
        vx: v.0,
        vy: v.1,
        length: size.0,
        width: size.1,
        heading: v.1.atan2(v.0.abs().max(1e-9)),
    }
}

/// A busy scene in front of a sensor at the origin looking along +x, at `t_s`: a stopped
/// car at 30 m, a lead at 12 m/s braking at 8 m/s² from 1.5 s, a pedestrian crossing at
/// 45 m, an oncoming car that leaves the field of view, and a phantom source active from
/// 0.5 s to 2.5 s.
pub fn busy_scene(t_s: f64) -> Vec<TruthObject> {
    let car = (4.5, 1.8);
    let (s, v) = braking(t_s, 12.0, 1.5, 8.0);
    let mut out = vec![
        mover(Origin::Real(1), 30.0, 0.4, (0.0, 0.0), car),
        mover(Origin::Real(2), 15.0 + s, -0.2, (v, 0.0), car),
        mover(
            Origin::Real(3),
            45.0,
            -6.0 + 1.5 * t_s,
            (0.0, 1.5),
            (0.5, 0.5),
        ),
        mover(Origin::Real(4), 70.0 - 10.0 * t_s, 3.5, (-10.0, 0.0), car),
    ];
    if (0.5..2.5).contains(&t_s) {
        out.push(mover(Origin::Phantom(9), 25.0, 3.0, (0.0, 0.0), car));
    }
    out
}

/// The sensor of the busy scene: tp 0.9, fp 0.6 and 4 clutter detections per cycle.
pub fn busy_sensor() -> SensorSettings {
    SensorSettings {
        rates: DetectorRates::new(0.9, 0.6),
        clutter_mean: 4.0,
        ..SensorSettings::default()
    }
}

/// `settings` with the tracker and prediction from before the interacting multiple model,
/// the significance test and the publication rule: one constant-velocity filter, every
/// speed extrapolated, every track published at its birth and deleted by existence alone,
/// present on the path by its lateral mean alone.
pub fn previous(settings: TrackerSettings) -> TrackerSettings {
    TrackerSettings {
        motion_model: MotionModel::Cv,
        prediction: PredictionModel::Extrapolate,
        publish_hits: 1,
        publish_cycles: 1,
        delete_misses: 0,
        presence_z: 0.0,
        ..settings
    }
}

/// A detector at the origin looking along +x.
pub struct Sensing {
    pub detector: Detector,
    pub pose: SensorPose,
}

impl Sensing {
    pub fn new(sensor: &SensorSettings) -> Sensing {
        Sensing {
            detector: Detector::new(sensor).unwrap(),
            pose: SensorPose::default(),
        }
    }

    /// Sensor cycle `k` (at `k · CYCLE_US`): the detections of `truths`, then the tracker's
    /// update with them. Returns the detections.
    pub fn cycle<R: Rng>(
        &self,
        tracker: &mut Tracker,
        k: i64,
        truths: &[TruthObject],
        rng: &mut R,
    ) -> Vec<Detection> {
        let dets = self.detector.observe(self.pose, truths, rng);
        let (detector, pose) = (&self.detector, self.pose);
        tracker
            .update(k * CYCLE_US, &dets, &|x, y| detector.in_view(pose, x, y))
            .unwrap();
        dets
    }
}
