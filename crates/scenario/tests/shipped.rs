//! The scenario files that ship in `scenarios/`: each validates, and each models what
//! `world.md` says it models.

use std::path::PathBuf;

use phantasis_scenario::{Distribution, Scenario};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const NAMES: [&str; 8] = [
    "phantom_ahead",
    "cut_in",
    "crosswalk",
    "lead_vehicle_clutter",
    "free_road",
    "occluded_intersection",
    "unprotected_crossing",
    "blind_curve",
];

/// The scenarios about limited visibility and intentions rather than phantoms: the ego may
/// wait (a longer episode), and a car that comes into view is confirmed within two cycles
/// (tp 0.9, fp 0.2, prior 0.5), so that the release rule, the intention estimate and the
/// stop within sight can act on it.
const OCCLUSION: [&str; 3] = [
    "occluded_intersection",
    "unprotected_crossing",
    "blind_curve",
];

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn load(name: &str) -> Scenario {
    let path = dir().join(format!("{name}.toml"));
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn support(s: &Scenario, key: &str) -> (f64, f64) {
    let (_, d) = s
        .random()
        .iter()
        .find(|(k, _)| k == key)
        .unwrap_or_else(|| panic!("{key} is not drawn"));
    d.support()
}

#[test]
fn every_shipped_file_validates() {
    let mut found: Vec<String> = std::fs::read_dir(dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    found.sort();
    let mut expected = NAMES.map(String::from).to_vec();
    expected.sort();
    assert_eq!(found, expected);
    for name in NAMES {
        let s = load(name);
        assert_eq!(s.name(), name);
        // A comment header saying what the file models and what it draws.
        let text = s.source_text();
        assert!(text.starts_with(&format!("# {name}: ")), "{name}: header");
        assert!(text.contains("# The real situation:"), "{name}: situation");
        assert!(text.contains("# Random draws of each run"), "{name}: draws");
        // world.md's defaults for the time grid.
        let i = s.nominal();
        assert_eq!(
            (
                i.timing.dt_us,
                i.timing.sensor_cycle_us,
                i.timing.duration_us
            ),
            (
                10_000,
                100_000,
                if OCCLUSION.contains(&name) {
                    16_000_000
                } else {
                    12_000_000
                }
            )
        );
        assert_eq!(
            i.planner,
            phantasis_model::PlannerParams {
                v_ref: i.desired_speed_mps,
                ..Default::default()
            }
        );
    }
}

/// Cycles of consecutive detections until a new track's existence reaches `p_confirm`, with
/// the filter of world.md: the birth prior updated by the first detection, then per cycle
/// `p <- p_survive · p` and `p <- p·tp / (p·tp + (1-p)·fp)`.
fn cycles_to_confirm(prior: f64, tp: f64, fp: f64, p_survive: f64, p_confirm: f64) -> usize {
    let update = |p: f64| p * tp / (p * tp + (1.0 - p) * fp);
    let mut p = update(prior);
    let mut k = 1;
    while p < p_confirm && k < 1000 {
        p = update(p_survive * p);
        k += 1;
    }
    k
}

#[test]
fn existence_crosses_p_confirm_after_half_a_second_to_one_and_a_half() {
    // world.md's example: tp 0.9, fp 0.6, prior 0.2 grows the odds 1.5-fold per detection
    // from 0.25 to 9: 1 + ceil(ln(9/0.375)/ln 1.5) = 9 cycles without the survival factor.
    assert_eq!(cycles_to_confirm(0.2, 0.9, 0.6, 1.0, 0.9), 9);
    for name in NAMES {
        let i = load(name).nominal();
        let rates = i.tracker.assumed_rates.unwrap_or(i.sensor.rates);
        let k = cycles_to_confirm(
            i.tracker.birth_prior,
            rates.tp,
            rates.fp,
            i.tracker.p_survive,
            i.planner.p_confirm,
        );
        let seconds = k as f64 * i.timing.sensor_cycle_us as f64 * 1e-6;
        let window = if OCCLUSION.contains(&name) {
            0.1..=0.3
        } else {
            0.5..=1.5
        };
        assert!(
            window.contains(&seconds),
            "{name}: existence confirmed after {seconds} s"
        );
    }
}

#[test]
fn draws_stay_inside_their_supports_and_p_real_holds() {
    for name in NAMES {
        let s = load(name);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let runs = 1000;
        let mut real = 0;
        for _ in 0..runs {
            let i = s.draw(&mut rng);
            real += usize::from(i.suspect.real);
            assert_eq!(i.drawn.len(), s.random().len());
            for ((key, value), (k2, dist)) in i.drawn.iter().zip(s.random()) {
                assert_eq!(key, k2);
                let (lo, hi) = dist.support();
                assert!((lo..=hi).contains(value), "{name}: {key} = {value}");
                if let Distribution::Choice { values } = dist {
                    assert!(values.contains(value));
                }
            }
            assert_eq!(i.planner.v_ref, i.desired_speed_mps);
        }
        // Binomial count of real suspects: within 4 standard deviations of runs · p_real.
        let p = s.p_real();
        let sd = (runs as f64 * p * (1.0 - p)).sqrt();
        assert!(
            (real as f64 - runs as f64 * p).abs() <= 4.0 * sd,
            "{name}: {real} real of {runs}"
        );
    }
}

#[test]
fn the_situations_of_world_md() {
    let front = phantasis_model::VehicleParams::default().rear_axle_to_front_m;
    // Gap from the ego's front bumper to the suspect's rear at t = 0, for a centre at s.
    let gap = |s: &Scenario, centre: f64| {
        centre - s.nominal().objects.last().map_or(0.0, |o| o.length_m) / 2.0 - front
    };

    let s = load("phantom_ahead");
    let (lo, hi) = support(&s, "suspect.s_m");
    assert!((gap(&s, lo) - 20.0).abs() < 0.5 && (gap(&s, hi) - 60.0).abs() < 0.5);
    let (v_lo, v_hi) = support(&s, "ego.desired_speed_mps");
    assert!((v_lo * 3.6 - 30.0).abs() < 0.1 && (v_hi * 3.6 - 50.0).abs() < 0.1);
    assert_eq!(support(&s, "suspect.ghost_duration_s"), (0.2, 1.5));
    let i = s.nominal();
    assert_eq!(
        i.objects.last().unwrap().speed,
        phantasis_model::SpeedProfile::Stopped
    );
    assert_eq!(
        (i.sensor.rates.tp, i.sensor.rates.fp, i.tracker.birth_prior),
        (0.9, 0.6, 0.2)
    );

    let s = load("cut_in");
    let (lo, hi) = support(&s, "suspect.s_m");
    assert!((gap(&s, lo) - 10.0).abs() < 0.5 && (gap(&s, hi) - 40.0).abs() < 0.5);
    let o = s.nominal().objects.last().cloned().unwrap();
    // Reported over the lane line, moving into the ego lane.
    assert!(o.d_m.abs() > 1.75 && o.d_m.abs() - o.width_m / 2.0 < 1.75);
    assert!(
        matches!(o.lateral, phantasis_model::LateralMotion::Change { to_d_m, .. } if to_d_m == 0.0)
    );

    let i = load("crosswalk").nominal();
    let p = i.objects.last().unwrap();
    assert!(p.length_m <= 1.0 && p.width_m <= 1.0 && p.appear_s > 0.0);
    assert!(
        matches!(p.lateral, phantasis_model::LateralMotion::Change { to_d_m, .. } if to_d_m * p.d_m < 0.0)
    );

    let s = load("lead_vehicle_clutter");
    let i = s.nominal();
    assert!(matches!(
        i.objects.last().unwrap().speed,
        phantasis_model::SpeedProfile::Brake { .. }
    ));
    assert!(support(&s, "suspect.speed.at_s").1 > support(&s, "suspect.speed.at_s").0);
    assert!(support(&s, "sensor.clutter_mean").0 > 0.0);

    // The building hides the cross street's car at its start; the car drives toward the
    // path on the crossing lane, at most at its speed limit, yielding or not.
    let s = load("occluded_intersection");
    let i = s.nominal();
    let lane = &i.crossings[0];
    let car = i.objects.last().unwrap();
    assert_eq!(
        (car.s_m, lane.from),
        (lane.s_m, phantasis_model::Side::Left)
    );
    assert!(car.d_m > 0.0);
    assert!(support(&s, "suspect.lateral.speed_mps").1 <= lane.speed_limit_mps);
    assert!(matches!(
        s.random().iter().find(|(k, _)| k == "suspect.lateral.decel_mps2"),
        Some((_, Distribution::Choice { values })) if values == &vec![0.0, 3.0]
    ));
    let o = &i.occluders[0];
    assert!(o.s_m + o.length_m / 2.0 < lane.s_m - lane.width_m / 2.0);
    assert!(o.d_m - o.width_m / 2.0 < car.d_m && car.d_m < o.d_m + o.width_m / 2.0);

    // The bend behind the building: the stopped car stands beyond the part of the path the
    // building hides, on the path, and only a hypothetical object at the end of the visible
    // path (no crossing lane) stands for it.
    let s = load("blind_curve");
    let i = s.nominal();
    assert!(i.crossings.is_empty() && i.occlusion.along_path);
    let car = i.objects.last().unwrap();
    assert_eq!(
        (car.d_m, car.speed.clone()),
        (0.0, phantasis_model::SpeedProfile::Stopped)
    );
    let o = &i.occluders[0];
    let (lo, hi) = support(&s, "suspect.s_m");
    assert!(
        o.d_m - o.width_m / 2.0 > 1.75,
        "the building is beside the lane"
    );
    assert!(
        lo > o.s_m && hi < o.s_m + 30.0,
        "the car is beyond the building"
    );
    assert!(matches!(i.path, phantasis_model::PathSpec::Polyline { .. }));

    let s = load("free_road");
    assert_eq!(s.p_real(), 0.0);
    let i = s.nominal();
    assert!(i.objects.is_empty() && !i.suspect.real);
    assert!(support(&s, "sensor.clutter_mean").0 > 0.0);
    // The ghost is too brief to be confirmed.
    let k = cycles_to_confirm(
        i.tracker.birth_prior,
        0.9,
        0.6,
        i.tracker.p_survive,
        i.planner.p_confirm,
    );
    assert!(support(&s, "suspect.ghost_duration_s").1 < k as f64 * 0.1);
}

#[test]
fn content_hash_is_fnv1a_of_the_file_bytes() {
    let path = dir().join("phantom_ahead.toml");
    let bytes = std::fs::read(&path).unwrap();
    // An FNV-1a written again here, over the bytes read independently.
    let mut h: u64 = 0xcbf29ce484222325;
    for b in &bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x100000001b3);
    }
    assert_eq!(load("phantom_ahead").content_hash(), format!("{h:016x}"));
    assert_ne!(
        load("cut_in").content_hash(),
        load("phantom_ahead").content_hash()
    );
}
