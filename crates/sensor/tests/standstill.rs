//! Standing objects in the planner's object list, with measurement noise: a stopped car's
//! lower bound does not recede over the horizon, and a van parked beside the lane is not
//! predicted drifting into it. The previous prediction fails both.
//!
//! Each run tracks one object with the default sensor (tp 0.9, noise 0.3 m and 0.5 m/s)
//! and looks at the planner's object list at one sensor cycle drawn uniformly from 2 s to
//! 6 s of tracking (an independent draw per run, from its own seed), so the runs give
//! independent Bernoulli samples of "a cycle in which the prediction fails" and a binomial
//! bound applies. With 1000 runs, at most 2 failures: if failures occurred in 1 % of the
//! cycles, 2 or fewer in 1000 samples would have probability 0.3 % (Poisson(10)). Measured
//! with the default tracker and prediction: 0 failures for the stopped car, 2 and 0 for the
//! van at 3.1 and 3.2 m (the lateral presence margin, half a std, lists it now and then;
//! 0 and 0 without it, 13 and 1 with a whole std); with the previous ones: 1000 of 1000,
//! 409 and 390 of 1000.

mod common;

use common::{mover, previous, Sensing, StraightPath};
use phantasis_model::{ObjectPrediction, Origin, PlannerParams, SensorSettings, TrackerSettings};
use phantasis_sensor::{predict_objects, Tracker};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const RUNS: u64 = 1000;
const LANE_M: f64 = 3.5;

/// Runs whose object list fails `fails` at the drawn cycle: a stopped object of `size`
/// (length, width) centred 30 m ahead of the sensor at lateral offset `d_m`.
fn failures(
    settings: &TrackerSettings,
    d_m: f64,
    size: (f64, f64),
    fails: &dyn Fn(&[ObjectPrediction]) -> bool,
) -> usize {
    let sensor = SensorSettings::default();
    let sensing = Sensing::new(&sensor);
    let truth = mover(Origin::Real(1), 30.0, d_m, (0.0, 0.0), size);
    let path = StraightPath::along_x();
    let params = PlannerParams::default(); // the planner's 6 s horizon, 0.1 s steps
    (0..RUNS)
        .filter(|&seed| {
            let at = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed).random_range(20..=60);
            let mut tracker = Tracker::new(settings, &sensor).unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            for k in 0..=at {
                sensing.cycle(&mut tracker, k, &[truth], &mut rng);
            }
            let objects = predict_objects(tracker.tracks(), &path, 0.0, LANE_M, &params, settings);
            fails(&objects)
        })
        .count()
}

/// The lower bound `mean_i - 3 std_i` of some object decreases along the horizon (by more
/// than rounding), or no object is handed on at all.
fn recedes(objects: &[ObjectPrediction]) -> bool {
    objects.is_empty()
        || objects.iter().any(|o| {
            let lower: Vec<f64> = o
                .mean
                .iter()
                .zip(&o.std)
                .map(|(m, s)| m - 3.0 * s)
                .collect();
            lower.windows(2).any(|w| w[1] < w[0] - 1e-9)
        })
}

#[test]
fn a_stopped_car_keeps_its_lower_bound_over_the_horizon() {
    let car = (4.5, 1.8);
    let got = failures(&TrackerSettings::default(), 0.0, car, &recedes);
    assert!(
        got <= 2,
        "the lower bound receded (or the car was missing) in {got} of {RUNS}"
    );
    // The previous prediction extrapolates the noisy speed with a std growing at 0.5 m/s:
    // its lower bound recedes in every cycle.
    let before = failures(&previous(TrackerSettings::default()), 0.0, car, &recedes);
    assert!(
        before > 990,
        "previously receded in only {before} of {RUNS}"
    );
}

#[test]
fn a_van_parked_beside_the_lane_is_not_predicted_in_it() {
    // The crosswalk's van: 5.5 m × 2 m at the right kerb. It reaches the ego lane when its
    // centre is within 1.75 + 1 = 2.75 m of the path.
    let van = (5.5, 2.0);
    let in_lane = |objects: &[ObjectPrediction]| !objects.is_empty();
    for d_m in [-3.1, -3.2] {
        let got = failures(&TrackerSettings::default(), d_m, van, &in_lane);
        assert!(
            got <= 2,
            "d = {d_m} m: predicted in the lane in {got} of {RUNS}"
        );
        // The previous prediction carries the noisy lateral speed over 6 s: the van
        // drifts into the lane in about 40 % of the cycles.
        let before = failures(&previous(TrackerSettings::default()), d_m, van, &in_lane);
        assert!(
            before > 200,
            "d = {d_m} m: previously in the lane in only {before} of {RUNS}"
        );
    }
}
