//! The tracker's existence probability against closed forms and an independent
//! recomputation.

use phantasis_model::{Detection, DetectorRates, Origin, SensorSettings, TrackerSettings};
use phantasis_sensor::Tracker;

const CYCLE_US: i64 = 100_000;

/// A tracker whose existence filter assumes `tp`, `fp`, with survival `p_survive`, birth
/// prior `prior` and no deletion.
fn tracker(tp: f64, fp: f64, p_survive: f64, prior: f64) -> Tracker {
    let sensor = SensorSettings {
        rates: DetectorRates::new(tp, fp),
        ..SensorSettings::default()
    };
    let settings = TrackerSettings {
        p_survive,
        birth_prior: prior,
        p_delete: 0.0,
        ..TrackerSettings::default()
    };
    Tracker::new(&settings, &sensor).unwrap()
}

/// A stationary object at (25, 1) m, measured exactly.
fn detection() -> Detection {
    Detection {
        x: 25.0,
        y: 1.0,
        vx: 0.0,
        vy: 0.0,
        length: 4.5,
        width: 1.8,
        heading: 0.0,
        origin: Origin::Real(1),
    }
}

/// Runs the tracker over a pattern of hits (`true`) and in-view misses (`false`), the first
/// of which must be a hit (it creates the track); returns the existence after each cycle.
fn run(tracker: &mut Tracker, pattern: &[bool]) -> Vec<f64> {
    let det = [detection()];
    pattern
        .iter()
        .enumerate()
        .map(|(k, &hit)| {
            let dets: &[Detection] = if hit { &det } else { &[] };
            tracker
                .update(k as i64 * CYCLE_US, dets, &|_, _| true)
                .unwrap();
            assert_eq!(tracker.tracks().len(), 1, "cycle {k}");
            assert_eq!(tracker.tracks()[0].id, 1);
            tracker.tracks()[0].existence
        })
        .collect()
}

fn pattern(s: &str) -> Vec<bool> {
    s.chars().map(|c| c == 'H').collect()
}

#[test]
fn hits_and_misses_follow_the_odds_closed_form_without_decay() {
    let (tp, fp, prior): (f64, f64, f64) = (0.8, 0.3, 0.4);
    for seq in ["HHMHMMHHHM", "HMMMMHHHHH", "HHHHHHHHHH", "HMHMHMHMHM", "H"] {
        let pat = pattern(seq);
        let k = pat.iter().filter(|&&h| h).count() as i32;
        let m = pat.len() as i32 - k;
        let odds = prior / (1.0 - prior) * (tp / fp).powi(k) * ((1.0 - tp) / (1.0 - fp)).powi(m);
        let expected = odds / (1.0 + odds);
        let p = *run(&mut tracker(tp, fp, 1.0, prior), &pat).last().unwrap();
        assert!((p - expected).abs() < 1e-12, "{seq}: {p} vs {expected}");
    }
}

#[test]
fn decay_matches_a_step_by_step_recomputation_in_log_odds() {
    let (tp, fp, ps, prior) = (0.9, 0.6, 0.97, 0.2);
    let pat = pattern("HHMHHHMMHHHHMHHMMMHH");
    let got = run(&mut tracker(tp, fp, ps, prior), &pat);
    // Recomputed in log-odds: ℓ ← logit(ps · σ(ℓ)) then ℓ ← ℓ + ln LR; no predict at birth.
    let logit = |p: f64| (p / (1.0 - p)).ln();
    let sigma = |l: f64| 1.0 / (1.0 + (-l).exp());
    let (ln_hit, ln_miss) = ((tp / fp).ln(), ((1.0 - tp) / (1.0 - fp)).ln());
    let mut l = logit(prior);
    for (k, &hit) in pat.iter().enumerate() {
        if k > 0 {
            l = logit(ps * sigma(l));
        }
        l += if hit { ln_hit } else { ln_miss };
        assert!(
            (got[k] - sigma(l)).abs() < 1e-12,
            "cycle {k}: {} vs {}",
            got[k],
            sigma(l)
        );
    }
}

/// The number of consecutive detections (the first one creates the track) after which the
/// existence first exceeds `target`, from the closed form of the recursion in inverse odds.
///
/// With `q = (1-p)/p`, one cycle (predict with `ps`, then a hit with ratio `L = tp/fp`) is
/// the affine map `q ← a q + b`, `a = 1/(L·ps)`, `b = (1-ps)/(L·ps)`, so
/// `q_n = q* + a^(n-1) (q_1 - q*)` with `q_1 = q_0 / L` and the fixed point `q* = b/(1-a)`.
/// The first `n` with `q_n < q_target` is `n = floor(ln r / ln a) + 2`,
/// `r = (q_target - q*)/(q_1 - q*)`, or 1 when already `q_1 < q_target`.
fn cycles_to_exceed(tp: f64, fp: f64, ps: f64, prior: f64, target: f64) -> usize {
    let l = tp / fp;
    let (a, b) = (1.0 / (l * ps), (1.0 - ps) / (l * ps));
    let q_star = b / (1.0 - a);
    let q1 = (1.0 - prior) / prior / l;
    let q_target = (1.0 - target) / target;
    assert!(a < 1.0 && q_star < q_target, "the target is never reached");
    if q1 < q_target {
        return 1;
    }
    let x = ((q_target - q_star) / (q1 - q_star)).ln() / a.ln();
    x.floor() as usize + 2
}

#[test]
fn a_real_object_passes_the_confirmation_threshold_when_the_formula_says() {
    let cases = [
        // The first detection lands exactly on 0.9 (odds 1 · 9); it exceeds 0.9 one cycle on.
        (0.9, 0.1, 0.99, 0.5, 0.9, 2),
        (0.9, 0.1, 0.99, 0.5, 0.99, 3),
        // world.md's example: odds ×1.5 per detection from 0.25; decay adds a cycle.
        (0.9, 0.6, 1.0, 0.2, 0.9, 9),
        (0.9, 0.6, 0.99, 0.2, 0.9, 10),
    ];
    for (tp, fp, ps, prior, target, hand) in cases {
        let n = cycles_to_exceed(tp, fp, ps, prior, target);
        assert_eq!(n, hand, "formula for {tp} {fp} {ps} {prior} {target}");
        let p = run(&mut tracker(tp, fp, ps, prior), &vec![true; n + 3]);
        let first = p.iter().position(|&p| p > target).map(|i| i + 1);
        assert_eq!(
            first,
            Some(n),
            "tracker for {tp} {fp} {ps} {prior} {target}: {p:?}"
        );
    }
}

#[test]
fn tracks_out_of_view_keep_their_predicted_existence_and_weak_ones_are_deleted() {
    let (tp, fp, ps) = (0.9, 0.6, 0.99);
    let sensor = SensorSettings {
        rates: DetectorRates::new(tp, fp),
        ..SensorSettings::default()
    };
    let mut t = Tracker::new(&TrackerSettings::default(), &sensor).unwrap();
    t.update(0, &[detection()], &|_, _| true).unwrap();
    let p1 = 0.5 * tp / (0.5 * tp + 0.5 * fp);
    assert!((t.tracks()[0].existence - p1).abs() < 1e-15);
    // Out of view: only the survival decay.
    t.update(CYCLE_US, &[], &|_, _| false).unwrap();
    assert!((t.tracks()[0].existence - ps * p1).abs() < 1e-15);
    // In view and missed: odds ×(0.1/0.4) per cycle; the default p_delete is 0.02.
    let mut p = ps * p1;
    let mut k = 2;
    loop {
        let pred = ps * p;
        p = pred * (1.0 - tp) / (pred * (1.0 - tp) + (1.0 - pred) * (1.0 - fp));
        t.update(k * CYCLE_US, &[], &|_, _| true).unwrap();
        if p < 0.02 {
            assert!(
                t.tracks().is_empty(),
                "cycle {k}: p = {p} should be deleted"
            );
            break;
        }
        assert!((t.tracks()[0].existence - p).abs() < 1e-15, "cycle {k}");
        k += 1;
    }
    // Ids are never reused: the next track is 2.
    t.update((k + 1) * CYCLE_US, &[detection()], &|_, _| true)
        .unwrap();
    assert_eq!(t.tracks()[0].id, 2);
}
