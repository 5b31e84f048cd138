//! The detector's rates, clutter and noise against their distributions, at a fixed seed.

use phantasis_model::{Detection, DetectorRates, Origin, SensorPose, SensorSettings, TruthObject};
use phantasis_sensor::Detector;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Two-sided 99.9 % standard normal quantile.
const Z999: f64 = 3.290_526_731_491_926;
const CYCLES: usize = 100_000;

fn truth_at(origin: Origin, pose: SensorPose, range: f64, bearing_deg: f64) -> TruthObject {
    let b = pose.heading + bearing_deg.to_radians();
    TruthObject {
        origin,
        x: pose.x + range * b.cos(),
        y: pose.y + range * b.sin(),
        vx: 3.0,
        vy: -1.0,
        length: 4.5,
        width: 1.8,
        heading: 0.2,
    }
}

/// |frequency - rate| within the 99.9 % normal-approximation binomial interval.
fn assert_binomial(name: &str, hits: usize, n: usize, rate: f64) {
    let freq = hits as f64 / n as f64;
    let half = Z999 * (rate * (1.0 - rate) / n as f64).sqrt();
    assert!(
        (freq - rate).abs() <= half,
        "{name}: frequency {freq} vs rate {rate} ± {half}"
    );
}

#[test]
fn rates_clutter_and_noise_match_their_distributions_over_100k_cycles() {
    let (tp, fp, clutter_mean) = (0.85, 0.35, 2.5);
    let settings = SensorSettings {
        rates: DetectorRates::new(tp, fp),
        clutter_mean,
        ..SensorSettings::default()
    };
    let (range, half_angle_deg) = (settings.range_m, settings.half_angle_deg);
    let (sigma_p, sigma_v) = (settings.pos_noise_m, settings.vel_noise_mps);
    let detector = Detector::new(&settings).unwrap();
    let pose = SensorPose {
        x: 5.0,
        y: -3.0,
        heading: 0.4,
    };
    let truths = [
        truth_at(Origin::Real(1), pose, 30.0, 10.0),
        truth_at(Origin::Real(2), pose, range - 0.5, half_angle_deg - 1.0),
        truth_at(Origin::Real(3), pose, range + 0.5, 0.0),
        truth_at(Origin::Real(4), pose, 20.0, half_angle_deg + 1.0),
        truth_at(Origin::Real(5), pose, 20.0, -150.0),
        truth_at(Origin::Phantom(10), pose, 40.0, -30.0),
        truth_at(Origin::Phantom(11), pose, range + 10.0, 5.0),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(20_260_101);
    let count = |o: Origin, dets: &[Detection]| dets.iter().filter(|d| d.origin == o).count();
    let (mut real1, mut real2, mut phantom10, mut outside) = (0, 0, 0, 0);
    let mut clutter_counts = Vec::with_capacity(CYCLES);
    let (mut clutter_total, mut clutter_inner, mut clutter_left, mut clutter_out_of_view) =
        (0, 0, 0, 0);
    let mut residuals = Vec::new();
    for _ in 0..CYCLES {
        let dets = detector.observe(pose, &truths, &mut rng);
        real1 += count(Origin::Real(1), &dets);
        real2 += count(Origin::Real(2), &dets);
        phantom10 += count(Origin::Phantom(10), &dets);
        outside += [
            Origin::Real(3),
            Origin::Real(4),
            Origin::Real(5),
            Origin::Phantom(11),
        ]
        .iter()
        .map(|&o| count(o, &dets))
        .sum::<usize>();
        let clutter: Vec<_> = dets
            .iter()
            .filter(|d| d.origin == Origin::Clutter)
            .collect();
        clutter_counts.push(clutter.len() as f64);
        for c in &clutter {
            clutter_total += 1;
            let (dx, dy) = (c.x - pose.x, c.y - pose.y);
            if !detector.in_view(pose, c.x, c.y) {
                clutter_out_of_view += 1;
            }
            // Area-uniform: half the sector's area lies within range / √2.
            if dx.hypot(dy) < range / 2f64.sqrt() {
                clutter_inner += 1;
            }
            if -pose.heading.sin() * dx + pose.heading.cos() * dy > 0.0 {
                clutter_left += 1;
            }
        }
        if let Some(d) = dets.iter().find(|d| d.origin == Origin::Real(1)) {
            let t = &truths[0];
            residuals.push([d.x - t.x, d.y - t.y, d.vx - t.vx, d.vy - t.vy]);
            assert_eq!(
                (d.length, d.width, d.heading),
                (t.length, t.width, t.heading)
            );
        }
    }

    assert_binomial("tp (object at 30 m, 10 degrees)", real1, CYCLES, tp);
    assert_binomial("tp (object at the corner of the view)", real2, CYCLES, tp);
    assert_binomial("fp (phantom at 40 m, -30 degrees)", phantom10, CYCLES, fp);
    assert_eq!(outside, 0, "a source outside range or angle was reported");

    // Clutter count ~ Poisson(λ): mean λ with variance λ/N; the sample variance has mean λ
    // and variance ≈ (μ₄ - σ⁴)/N = (λ + 3λ² - λ²)/N for the Poisson's central moments.
    let n = CYCLES as f64;
    let mean = clutter_counts.iter().sum::<f64>() / n;
    let var = clutter_counts
        .iter()
        .map(|c| (c - mean).powi(2))
        .sum::<f64>()
        / (n - 1.0);
    let lambda = clutter_mean;
    assert!(
        (mean - lambda).abs() <= Z999 * (lambda / n).sqrt(),
        "clutter mean {mean}"
    );
    assert!(
        (var - lambda).abs() <= Z999 * ((lambda + 2.0 * lambda * lambda) / n).sqrt(),
        "clutter variance {var}"
    );
    assert_eq!(clutter_out_of_view, 0);
    assert_binomial("clutter within range/√2", clutter_inner, clutter_total, 0.5);
    assert_binomial(
        "clutter left of the heading",
        clutter_left,
        clutter_total,
        0.5,
    );

    // Noise: each axis has mean 0 and the configured std (sample variance of a normal has
    // variance 2σ⁴/(N-1)).
    let m = residuals.len() as f64;
    for (axis, sigma) in [(0, sigma_p), (1, sigma_p), (2, sigma_v), (3, sigma_v)] {
        let mu = residuals.iter().map(|r| r[axis]).sum::<f64>() / m;
        let v = residuals
            .iter()
            .map(|r| (r[axis] - mu).powi(2))
            .sum::<f64>()
            / (m - 1.0);
        assert!(
            mu.abs() <= Z999 * sigma / m.sqrt(),
            "axis {axis}: noise mean {mu}"
        );
        let s2 = sigma * sigma;
        assert!(
            (v - s2).abs() <= Z999 * s2 * (2.0 / (m - 1.0)).sqrt(),
            "axis {axis}: variance {v}"
        );
    }
}

#[test]
fn the_same_seed_gives_the_same_detections_whatever_is_in_view() {
    // Common random numbers: moving an object out of view must not shift the draws of the
    // objects after it.
    let settings = SensorSettings {
        clutter_mean: 1.5,
        ..SensorSettings::default()
    };
    let detector = Detector::new(&settings).unwrap();
    let pose = SensorPose::default();
    let near = truth_at(Origin::Real(1), pose, 20.0, 0.0);
    let far = truth_at(Origin::Real(1), pose, 200.0, 0.0);
    let other = truth_at(Origin::Real(2), pose, 30.0, 20.0);
    let mut a = ChaCha8Rng::seed_from_u64(7);
    let mut b = ChaCha8Rng::seed_from_u64(7);
    let mut matched = 0;
    for _ in 0..2000 {
        let da = detector.observe(pose, &[near, other], &mut a);
        let db = detector.observe(pose, &[far, other], &mut b);
        assert!(db.iter().all(|d| d.origin != Origin::Real(1)));
        let rest_a: Vec<_> = da
            .into_iter()
            .filter(|d| d.origin != Origin::Real(1))
            .collect();
        assert_eq!(rest_a, db);
        matched += rest_a.len();
    }
    assert!(matched > 2000, "too few detections to compare: {matched}");
}
