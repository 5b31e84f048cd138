//! Consistency of the tracker's Kalman filter: the normalized estimation error squared
//! (NEES) of a constant-velocity target, averaged over seeded runs, against its chi-square
//! band.

use nalgebra::{Matrix4, Vector4};
use phantasis_model::{
    DetectorRates, Origin, SensorPose, SensorSettings, TrackerSettings, TruthObject,
};
use phantasis_sensor::{Detector, Tracker};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

const RUNS: usize = 1000;
const STEPS: usize = 50;
const DT_S: f64 = 0.1;
const ACCEL_STD_MPS2: f64 = 2.0;

/// The NEES of one run at its last step.
fn nees_of_run(seed: u64, detector: &Detector, tracker_settings: &TrackerSettings) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut tracker = Tracker::new(tracker_settings, detector.settings()).unwrap();
    let pose = SensorPose::default();
    let mut truth = TruthObject {
        origin: Origin::Real(1),
        x: 20.0,
        y: 4.0,
        vx: 6.0,
        vy: -0.5,
        length: 4.5,
        width: 1.8,
        heading: 0.0,
    };
    for k in 0..STEPS {
        if k > 0 {
            // The filter's process model, exactly: a constant acceleration per step and axis,
            // a ~ N(0, σ_a²), integrated over the step (discrete white-noise acceleration).
            let ax = ACCEL_STD_MPS2 * rng.sample::<f64, _>(StandardNormal);
            let ay = ACCEL_STD_MPS2 * rng.sample::<f64, _>(StandardNormal);
            truth.x += truth.vx * DT_S + 0.5 * ax * DT_S * DT_S;
            truth.y += truth.vy * DT_S + 0.5 * ay * DT_S * DT_S;
            truth.vx += ax * DT_S;
            truth.vy += ay * DT_S;
        }
        let dets = detector.observe(pose, &[truth], &mut rng);
        assert_eq!(dets.len(), 1, "tp = 1 and the target stays in view");
        tracker
            .update(k as i64 * 100_000, &dets, &|x, y| {
                detector.in_view(pose, x, y)
            })
            .unwrap();
    }
    let tracks = tracker.tracks();
    assert_eq!(tracks.len(), 1, "run {seed}: one target, one track");
    let t = &tracks[0];
    let err = Vector4::new(
        t.x - truth.x,
        t.y - truth.y,
        t.vx - truth.vx,
        t.vy - truth.vy,
    );
    let p = Matrix4::from_fn(|i, j| t.covariance[i][j]);
    err.dot(&(p.try_inverse().unwrap() * err))
}

#[test]
fn nees_averaged_over_1000_runs_lies_in_the_chi_square_band() {
    let sensor = SensorSettings {
        rates: DetectorRates::new(1.0, 0.5),
        pos_noise_m: 0.3,
        vel_noise_mps: 0.5,
        ..SensorSettings::default()
    };
    let detector = Detector::new(&sensor).unwrap();
    // An unbounded gate: a consistent filter still sees 1 % of its measurements outside the
    // 99 % gate, which would split the track and is not what this test measures.
    let settings = TrackerSettings {
        accel_noise_mps2: ACCEL_STD_MPS2,
        gate_chi2: 1e12,
        ..TrackerSettings::default()
    };
    let mean = (0..RUNS as u64)
        .map(|seed| nees_of_run(seed, &detector, &settings))
        .sum::<f64>()
        / RUNS as f64;
    // Each NEES is chi²(4): mean 4, variance 8; the average of N has std √(8/N).
    let half = 1.96 * (8.0 / RUNS as f64).sqrt();
    assert!(
        (mean - 4.0).abs() <= half,
        "average NEES {mean} outside 4 ± {half}"
    );
}
