//! `[random]` draws: reproducible by seed, independent of the order of the entries, and
//! distributed as written (Kolmogorov-Smirnov and chi-square bounds at alpha = 0.001, at
//! fixed seeds).

mod common;

use common::{valid, BASE};
use phantasis_scenario::{Instance, Scenario};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const N: usize = 2000;

fn with_random(entries: &str) -> Scenario {
    valid(&format!("{BASE}\n[random]\n{entries}"))
}

fn value(instance: &Instance, key: &str) -> f64 {
    instance
        .drawn
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| *v)
        .expect("key drawn")
}

fn samples(scenario: &Scenario, key: &str, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..N)
        .map(|_| value(&scenario.draw(&mut rng), key))
        .collect()
}

/// Kolmogorov-Smirnov statistic of `xs` against the cdf `f`.
fn ks(mut xs: Vec<f64>, f: impl Fn(f64) -> f64) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len() as f64;
    xs.iter()
        .enumerate()
        .map(|(i, &x)| {
            let c = f(x);
            (c - i as f64 / n).abs().max(((i + 1) as f64 / n - c).abs())
        })
        .fold(0.0, f64::max)
}

/// Critical value of the KS statistic at alpha = 0.001 for n samples (asymptotic):
/// sqrt(-ln(alpha/2)/2) / sqrt(n).
fn ks_critical(n: usize) -> f64 {
    (-(0.0005f64).ln() / 2.0).sqrt() / (n as f64).sqrt()
}

/// Pearson's chi-square statistic of counts against expected probabilities.
fn chi_square(counts: &[usize], probs: &[f64]) -> f64 {
    let n: usize = counts.iter().sum();
    counts
        .iter()
        .zip(probs)
        .map(|(&c, &p)| {
            let e = n as f64 * p;
            (c as f64 - e).powi(2) / e
        })
        .sum()
}

/// Standard normal cdf through Abramowitz & Stegun 7.1.26 (|error| < 1.5e-7), a different
/// approximation from the one the crate uses.
fn phi(z: f64) -> f64 {
    let x = z.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * x);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erf = 1.0 - poly * (-x * x).exp();
    if z >= 0.0 {
        0.5 * (1.0 + erf)
    } else {
        0.5 * (1.0 - erf)
    }
}

const ENTRIES: &str = r#"
"suspect.s_m" = { dist = "uniform", min = 20.0, max = 60.0 }
"suspect.d_m" = { dist = "normal", mean = 0.0, std = 1.0, min = -1.0, max = 2.0 }
"sensor.clutter_mean" = { dist = "bernoulli", p = 0.3 }
"suspect.length_m" = { dist = "choice", values = [1.0, 2.0, 4.0, 8.0] }
"#;

#[test]
fn same_seed_same_instance_different_seeds_differ() {
    let s = with_random(ENTRIES);
    let a = s.draw(&mut ChaCha8Rng::seed_from_u64(42));
    let b = s.draw(&mut ChaCha8Rng::seed_from_u64(42));
    let c = s.draw(&mut ChaCha8Rng::seed_from_u64(43));
    assert_eq!(a, b);
    assert_ne!(value(&a, "suspect.s_m"), value(&c, "suspect.s_m"));
    // Draws are recorded sorted by key.
    let keys: Vec<&str> = a.drawn.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(
        keys,
        [
            "sensor.clutter_mean",
            "suspect.d_m",
            "suspect.length_m",
            "suspect.s_m"
        ]
    );
}

#[test]
fn the_order_of_the_entries_does_not_change_the_draws() {
    let reversed: Vec<&str> = ENTRIES.lines().rev().collect();
    let a = with_random(ENTRIES);
    let b = with_random(&reversed.join("\n"));
    // Written as a sub-table the keys are the same numbers.
    let c = valid(&format!(
        "{BASE}\n[random.sensor]\nclutter_mean = {{ dist = \"bernoulli\", p = 0.3 }}\n\n[random.suspect]\n\
         length_m = {{ dist = \"choice\", values = [1.0, 2.0, 4.0, 8.0] }}\n\
         s_m = {{ dist = \"uniform\", min = 20.0, max = 60.0 }}\n\
         d_m = {{ dist = \"normal\", mean = 0.0, std = 1.0, min = -1.0, max = 2.0 }}\n"
    ));
    for seed in 0..20 {
        let x = a.draw(&mut ChaCha8Rng::seed_from_u64(seed));
        assert_eq!(x, b.draw(&mut ChaCha8Rng::seed_from_u64(seed)));
        assert_eq!(x.drawn, c.draw(&mut ChaCha8Rng::seed_from_u64(seed)).drawn);
    }
}

#[test]
fn draws_land_in_the_instance() {
    let s = with_random(ENTRIES);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..50 {
        let i = s.draw(&mut rng);
        let (s_m, d_m, length) = match i.suspect.real {
            true => {
                let o = i.objects.last().unwrap();
                (o.s_m, o.d_m, o.length_m)
            }
            false => {
                let g = i.phantoms.last().unwrap();
                (g.s_m, g.d_m, g.length_m)
            }
        };
        assert_eq!(s_m, value(&i, "suspect.s_m"));
        assert_eq!(d_m, value(&i, "suspect.d_m"));
        assert_eq!(length, value(&i, "suspect.length_m"));
        assert_eq!(i.sensor.clutter_mean, value(&i, "sensor.clutter_mean"));
    }
}

#[test]
fn uniform_follows_its_cdf() {
    let xs = samples(&with_random(ENTRIES), "suspect.s_m", 1);
    assert!(xs.iter().all(|x| (20.0..=60.0).contains(x)));
    let d = ks(xs, |x| (x - 20.0) / 40.0);
    assert!(d < ks_critical(N), "KS {d} >= {}", ks_critical(N));
}

#[test]
fn clipped_normal_follows_the_truncated_cdf() {
    let xs = samples(&with_random(ENTRIES), "suspect.d_m", 2);
    assert!(xs.iter().all(|x| (-1.0..=2.0).contains(x)));
    let (lo, hi) = (phi(-1.0), phi(2.0));
    let d = ks(xs.clone(), |x| (phi(x) - lo) / (hi - lo));
    assert!(d < ks_critical(N), "KS {d} >= {}", ks_critical(N));
    // The untruncated normal is rejected by the same test: clipping matters.
    let d_plain = ks(xs, phi);
    assert!(
        d_plain > ks_critical(N),
        "KS against the plain normal {d_plain}"
    );
}

#[test]
fn bernoulli_and_choice_follow_their_probabilities() {
    let s = with_random(ENTRIES);
    let ones = samples(&s, "sensor.clutter_mean", 3);
    assert!(ones.iter().all(|x| *x == 0.0 || *x == 1.0));
    let k = ones.iter().filter(|x| **x == 1.0).count();
    // Chi-square, 1 degree of freedom, alpha = 0.001: 10.828.
    let chi = chi_square(&[k, N - k], &[0.3, 0.7]);
    assert!(chi < 10.828, "bernoulli chi-square {chi}");

    let picks = samples(&s, "suspect.length_m", 4);
    let counts: Vec<usize> = [1.0, 2.0, 4.0, 8.0]
        .iter()
        .map(|v| picks.iter().filter(|x| *x == v).count())
        .collect();
    assert_eq!(counts.iter().sum::<usize>(), N);
    // Chi-square, 3 degrees of freedom, alpha = 0.001: 16.266.
    let chi = chi_square(&counts, &[0.25; 4]);
    assert!(chi < 16.266, "choice chi-square {chi}");
}

#[test]
fn the_suspect_is_real_with_probability_p_real() {
    for (p, seed) in [(0.3, 6), (0.0, 7), (1.0, 8)] {
        let s = valid(&BASE.replace("p_real = 0.5", &format!("p_real = {p}")));
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let real = (0..N).filter(|_| s.draw(&mut rng).suspect.real).count();
        match p {
            0.0 => assert_eq!(real, 0),
            1.0 => assert_eq!(real, N),
            _ => {
                let chi = chi_square(&[real, N - real], &[p, 1.0 - p]);
                assert!(chi < 10.828, "p_real {p}: {real} real of {N}");
            }
        }
    }
}

#[test]
fn a_drawn_p_real_decides_the_suspect() {
    // p_real drawn 0 or 1: the suspect is real exactly when the draw is 1.
    let s = with_random("\"suspect.p_real\" = { dist = \"bernoulli\", p = 0.5 }\n");
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..200 {
        let i = s.draw(&mut rng);
        assert_eq!(i.suspect.p_real, value(&i, "suspect.p_real"));
        assert_eq!(i.suspect.real, i.suspect.p_real == 1.0);
    }
}

#[test]
fn real_or_ghost_the_suspect_is_the_same_object() {
    let text = BASE
        .replace(
            r#"speed = { kind = "stopped" }"#,
            r#"speed = { kind = "brake", speed_mps = 7.0, at_s = 3.0, decel_mps2 = 4.0 }"#,
        )
        .replace(
            "lateral = { kind = \"keep\" }",
            "lateral = { kind = \"keep\" }\nappear_s = 1.5",
        );
    let s = valid(&text);
    let real = s.nominal();
    assert!(real.suspect.real && real.phantoms.is_empty());
    let o = &real.objects[0];
    assert_eq!((o.id, o.s_m, o.appear_s), (1, 40.0, 1.5));

    let ghost = valid(&text.replace("p_real = 0.5", "p_real = 0.2")).nominal();
    assert!(!ghost.suspect.real && ghost.objects.is_empty());
    let g = &ghost.phantoms[0];
    assert_eq!(
        (g.id, g.s_m, g.d_m, g.length_m, g.width_m),
        (1, 40.0, 0.0, 4.5, 1.8)
    );
    // Its speed at its appear time, from then for ghost_duration_s.
    assert_eq!((g.speed_mps, g.start_s, g.duration_s), (7.0, 1.5, 0.5));
    // Appearing 1 s into its braking at 4 m/s², it moves at 7 - 4 = 3 m/s.
    let late = valid(
        &text
            .replace("p_real = 0.5", "p_real = 0.2")
            .replace("appear_s = 1.5", "appear_s = 4.0"),
    )
    .nominal();
    assert_eq!(late.phantoms[0].speed_mps, 3.0);
}

#[test]
fn nominal_instance_fills_defaults_and_timing() {
    let text = format!("{BASE}\n[episode]\ndt_s = 0.02\nduration_s = 12.0\n\n[planner]\npin = 3\n\n[ego]\ndesired_speed_mps = 12.0\n");
    let i = valid(&text).nominal();
    assert_eq!(i.initial_speed_mps, 12.0);
    assert_eq!(i.planner.v_ref, 12.0);
    assert_eq!(i.timing.dt_us, 20_000);
    assert_eq!(i.timing.sensor_cycle_us, 100_000);
    assert_eq!(i.timing.replan_us, 300_000);
    assert_eq!(i.timing.duration_us, 12_000_000);
    assert!(i.drawn.is_empty());
    let i = valid(&format!(
        "{BASE}\n[ego]\ndesired_speed_mps = 12.0\ninitial_speed_mps = 5.0\n"
    ))
    .nominal();
    assert_eq!((i.initial_speed_mps, i.desired_speed_mps), (5.0, 12.0));
}
