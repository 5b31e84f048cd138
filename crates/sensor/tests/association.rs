//! Association: crossing targets keep their ids through clutter and misses, and the tracker
//! never decides with the detections' hidden origin.

use phantasis_model::{
    Detection, DetectorRates, Origin, SensorPose, SensorSettings, TrackerSettings, TruthObject,
};
use phantasis_sensor::{Detector, Tracker};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const CYCLE_US: i64 = 100_000;

/// Target A crosses the road (+y at 4 m/s), target B drives along it (+x at 4 m/s); their
/// paths cross at (30, 0), and at t = 2.25 s they pass within √2 m of each other.
fn truths(t_s: f64) -> [TruthObject; 2] {
    let a = TruthObject {
        origin: Origin::Real(1),
        x: 30.0,
        y: -8.0 + 4.0 * t_s,
        vx: 0.0,
        vy: 4.0,
        length: 0.6,
        width: 0.6,
        heading: std::f64::consts::FRAC_PI_2,
    };
    let b = TruthObject {
        origin: Origin::Real(2),
        x: 20.0 + 4.0 * t_s,
        y: 0.0,
        vx: 4.0,
        vy: 0.0,
        length: 4.5,
        width: 1.8,
        heading: 0.0,
    };
    [a, b]
}

fn sensor() -> SensorSettings {
    SensorSettings {
        rates: DetectorRates::new(0.9, 0.2),
        clutter_mean: 25.0,
        ..SensorSettings::default()
    }
}

#[test]
fn crossing_targets_keep_their_ids_through_clutter() {
    let detector = Detector::new(&sensor()).unwrap();
    let mut tracker = Tracker::new(&TrackerSettings::default(), &sensor()).unwrap();
    let pose = SensorPose::default();
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let mut ids: Option<(u64, u64)> = None;
    let mut clutter_near_targets = 0;
    for k in 0..45 {
        let t_s = k as f64 * 0.1;
        let truth = truths(t_s);
        let dets = detector.observe(pose, &truth, &mut rng);
        clutter_near_targets += dets
            .iter()
            .filter(|d| d.origin == Origin::Clutter)
            .filter(|d| truth.iter().any(|t| (d.x - t.x).hypot(d.y - t.y) < 3.0))
            .count();
        tracker
            .update(k * CYCLE_US, &dets, &|x, y| detector.in_view(pose, x, y))
            .unwrap();
        // The track nearest to each target, by the truth (the test's view, not the tracker's).
        let nearest = |t: &TruthObject| {
            tracker
                .tracks()
                .iter()
                .min_by(|a, b| {
                    (a.x - t.x)
                        .hypot(a.y - t.y)
                        .total_cmp(&(b.x - t.x).hypot(b.y - t.y))
                })
                .map(|tr| (tr.id, (tr.x - t.x).hypot(tr.y - t.y)))
                .unwrap()
        };
        let ((id_a, err_a), (id_b, err_b)) = (nearest(&truth[0]), nearest(&truth[1]));
        assert!(
            err_a < 1.0 && err_b < 1.0,
            "cycle {k}: errors {err_a} {err_b}"
        );
        match ids {
            None => ids = Some((id_a, id_b)),
            Some(first) => assert_eq!((id_a, id_b), first, "cycle {k}: ids changed"),
        }
    }
    let (id_a, id_b) = ids.unwrap();
    assert_ne!(id_a, id_b);
    assert!(
        clutter_near_targets > 0,
        "the scene should put clutter near the targets"
    );
    // Clutter tracks come and go; the targets' tracks are confirmed at the end.
    for id in [id_a, id_b] {
        let track = tracker.tracks().iter().find(|t| t.id == id).unwrap();
        assert!(
            track.existence > 0.9,
            "track {id}: existence {}",
            track.existence
        );
    }
}

#[test]
fn tracker_output_does_not_depend_on_the_hidden_origin() {
    let detector = Detector::new(&sensor()).unwrap();
    let settings = TrackerSettings::default();
    let (mut honest, mut scrambled) = (
        Tracker::new(&settings, &sensor()).unwrap(),
        Tracker::new(&settings, &sensor()).unwrap(),
    );
    let pose = SensorPose::default();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let scramble = |i: usize| match i % 3 {
        0 => Origin::Clutter,
        1 => Origin::Phantom(i as u32),
        _ => Origin::Real(1000 + i as u32),
    };
    for k in 0..40 {
        let dets = detector.observe(pose, &truths(k as f64 * 0.1), &mut rng);
        let relabelled: Vec<Detection> = dets
            .iter()
            .enumerate()
            .map(|(i, d)| Detection {
                origin: scramble(i + k as usize),
                ..*d
            })
            .collect();
        let view = |x: f64, y: f64| detector.in_view(pose, x, y);
        honest.update(k * CYCLE_US, &dets, &view).unwrap();
        scrambled.update(k * CYCLE_US, &relabelled, &view).unwrap();
        assert_eq!(honest.tracks().len(), scrambled.tracks().len(), "cycle {k}");
        for (a, b) in honest.tracks().iter().zip(scrambled.tracks()) {
            let strip = |t: &phantasis_model::Track| phantasis_model::Track {
                origin: Origin::Clutter,
                ..t.clone()
            };
            assert_eq!(strip(a), strip(b), "cycle {k}");
        }
    }
    assert!(honest.tracks().len() >= 2);
}
