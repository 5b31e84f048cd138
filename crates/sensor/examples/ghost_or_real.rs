//! A stopped car and a persistent ghost 30 m ahead, seen by the same detector: how their
//! tracks' existence probabilities build up over two seconds.
//!
//! Run with `cargo run --release -p phantasis-sensor --example ghost_or_real`.

use phantasis_model::{Origin, SensorPose, SensorSettings, TrackerSettings, TruthObject};
use phantasis_sensor::{Detector, SensorError, Tracker};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn main() -> Result<(), SensorError> {
    let sensor = SensorSettings::default(); // tp 0.9, fp 0.6, no clutter
    let detector = Detector::new(&sensor)?;
    let mut tracker = Tracker::new(&TrackerSettings::default(), &sensor)?;
    let pose = SensorPose::default();
    let object = |origin, y| TruthObject {
        origin,
        x: 30.0,
        y,
        vx: 0.0,
        vy: 0.0,
        length: 4.5,
        width: 1.8,
        heading: 0.0,
    };
    let truths = [
        object(Origin::Real(1), 0.0),
        object(Origin::Phantom(1), 8.0),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    println!("t [s]  track  existence  (ground truth of its latest detection)");
    for k in 0..=20 {
        let detections = detector.observe(pose, &truths, &mut rng);
        tracker.update(k * 100_000, &detections, &|x, y| {
            detector.in_view(pose, x, y)
        })?;
        if k % 5 == 0 {
            for t in tracker.tracks() {
                println!(
                    "{:5.1}  {:5}  {:9.3}  {:?}",
                    k as f64 * 0.1,
                    t.id,
                    t.existence,
                    t.origin
                );
            }
        }
    }
    Ok(())
}
