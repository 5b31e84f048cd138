//! The intention of a vehicle on a crossing lane: a binary Bayes filter over {go, yield}
//! from its measured deceleration.
//!
//! For a track on a [`CrossingLane`] (its centre within half the lane width of the lane's
//! line, on the approach side), `u` is its tracked speed toward the ego path. Every
//! `window_s` the filter measures the deceleration over the window,
//! `a = (u_now - u_then) / Δt`, and updates the log-odds of "go":
//!
//! ```text
//! L_go(a)    = N(a; 0, σ²)                                    a driver who goes holds speed
//! L_yield(a) = (1 - q) · N(a; 0, σ²) + q · N(a; -b_y, σ²)     a yielding driver brakes, or not yet
//! logit(p_go) += ln L_go(a) - ln L_yield(a)
//! ```
//!
//! with `σ = sigma_mps2`, `b_y = yield_decel_mps2`, `q = p_braking_if_yield`, from
//! `logit(prior_go)` when the track is first seen on the lane at an age of at least
//! `window_s` (a younger track's velocity is its first noisy measurements). Holding speed is weak evidence
//! for "go" (the ratio is at most `1/(1-q)` per window), braking is strong evidence for
//! "yield". A vehicle slower than [`STANDING_MPS`] gives no evidence (it stands at its stop
//! line, and the planner's prediction no longer puts it on the ego path). Tracks that leave
//! the lane or the tracker are forgotten. Deterministic: the state is a map by track id.

use std::collections::BTreeMap;

use phantasis_model::time::micros_to_secs;
use phantasis_model::{CrossingLane, IntentionSettings, Micros, PathFrame, Track};

/// Below this speed toward the path a crossing vehicle gives no evidence, m/s.
pub const STANDING_MPS: f64 = 0.5;

#[derive(Debug, Clone, Copy, PartialEq)]
struct State {
    log_odds_go: f64,
    anchor_us: Micros,
    anchor_speed_mps: f64,
}

/// The filter: one log-odds per crossing track.
#[derive(Debug, Clone)]
pub struct IntentionFilter {
    settings: IntentionSettings,
    states: BTreeMap<u64, State>,
}

fn normal_log_density(x: f64, mean: f64, sigma: f64) -> f64 {
    let z = (x - mean) / sigma;
    -0.5 * z * z - sigma.ln() - 0.5 * (2.0 * std::f64::consts::PI).ln()
}

/// `ln L_go(a) - ln L_yield(a)` for a measured deceleration `a` (m/s², negative when
/// braking), by the module's likelihoods.
pub fn log_likelihood_ratio(a: f64, s: &IntentionSettings) -> f64 {
    let go = normal_log_density(a, 0.0, s.sigma_mps2);
    let brake = normal_log_density(a, -s.yield_decel_mps2, s.sigma_mps2);
    let q = s.p_braking_if_yield;
    // ln((1-q) e^go + q e^brake), stably.
    let m = go.max(brake);
    let yield_ = m + ((1.0 - q) * (go - m).exp() + q * (brake - m).exp()).ln();
    go - yield_
}

/// Speed toward the ego path of a track on `lane` and whether it is on the lane: its centre
/// within half the lane's width of the lane's line, on the approach side beyond `r_zone`.
pub fn crossing_speed(
    track: &Track,
    lane: &CrossingLane,
    path: &dyn PathFrame,
    r_zone: f64,
) -> Option<f64> {
    let (s_c, d_c) = path.to_path(track.x, track.y);
    let side = lane.from.sign();
    if (s_c - lane.s_m).abs() > 0.5 * lane.width_m || side * d_c <= r_zone {
        return None;
    }
    let (sin_t, cos_t) = path.heading_at(s_c).sin_cos();
    let w = -sin_t * track.vx + cos_t * track.vy;
    Some(-side * w)
}

/// The tracks on a crossing lane's approach side with their speed toward the ego path
/// ([`crossing_speed`], the first lane that has the track), in track order.
pub fn crossing_tracks<'a>(
    tracks: &'a [Track],
    lanes: &'a [CrossingLane],
    path: &'a dyn PathFrame,
    r_zone: f64,
) -> impl Iterator<Item = (&'a Track, f64)> + 'a {
    tracks.iter().filter_map(move |track| {
        lanes
            .iter()
            .find_map(|lane| crossing_speed(track, lane, path, r_zone))
            .map(|u| (track, u))
    })
}

impl IntentionFilter {
    /// A filter with validated settings: probabilities in (0, 1), positive window, σ and
    /// yield deceleration, and `h_max_nats` in (0, ln 2].
    pub fn new(settings: &IntentionSettings) -> Result<IntentionFilter, crate::SensorError> {
        let open = |field, value: f64| {
            if value.is_finite() && value > 0.0 && value < 1.0 {
                Ok(())
            } else {
                Err(crate::SensorError::Setting {
                    field,
                    value,
                    reason: "is outside (0, 1)",
                })
            }
        };
        open("intention.prior_go", settings.prior_go)?;
        open("intention.p_braking_if_yield", settings.p_braking_if_yield)?;
        crate::error::check_positive("intention.window_s", settings.window_s)?;
        crate::error::check_positive("intention.sigma_mps2", settings.sigma_mps2)?;
        crate::error::check_positive("intention.yield_decel_mps2", settings.yield_decel_mps2)?;
        crate::error::check_range(
            "intention.h_max_nats",
            settings.h_max_nats,
            f64::MIN_POSITIVE,
            std::f64::consts::LN_2,
            "is outside (0, ln 2]",
        )?;
        Ok(IntentionFilter {
            settings: settings.clone(),
            states: BTreeMap::new(),
        })
    }

    /// One sensor cycle at `t_us`: the tracks on a crossing lane update their estimate.
    pub fn update(
        &mut self,
        t_us: Micros,
        tracks: &[Track],
        lanes: &[CrossingLane],
        path: &dyn PathFrame,
        r_zone: f64,
    ) {
        let s = &self.settings;
        let mut next = BTreeMap::new();
        for (track, u) in crossing_tracks(tracks, lanes, path, r_zone) {
            let state = match self.states.get(&track.id) {
                // A young track's velocity is its first noisy measurements: no anchor yet.
                None if micros_to_secs(t_us - track.born_us) + 1e-9 < s.window_s => continue,
                None => State {
                    log_odds_go: (s.prior_go / (1.0 - s.prior_go)).ln(),
                    anchor_us: t_us,
                    anchor_speed_mps: u,
                },
                Some(&old) => {
                    let dt = micros_to_secs(t_us - old.anchor_us);
                    if dt + 1e-9 < s.window_s {
                        old
                    } else {
                        let evidence = if u.max(old.anchor_speed_mps) < STANDING_MPS {
                            0.0
                        } else {
                            log_likelihood_ratio((u - old.anchor_speed_mps) / dt, s)
                        };
                        State {
                            log_odds_go: old.log_odds_go + evidence,
                            anchor_us: t_us,
                            anchor_speed_mps: u,
                        }
                    }
                }
            };
            next.insert(track.id, state);
        }
        self.states = next;
    }

    /// The settings it was built with.
    pub fn settings(&self) -> &IntentionSettings {
        &self.settings
    }

    /// The probability that track `id` goes, if it is on a crossing lane.
    pub fn p_go(&self, id: u64) -> Option<f64> {
        self.states
            .get(&id)
            .map(|s| 1.0 / (1.0 + (-s.log_odds_go).exp()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use phantasis_model::Side;

    use crate::test_support::{crossing_car, Straight};

    fn track(y: f64, toward: f64) -> Track {
        Track {
            born_us: -500_000,
            detections: 1,
            ..crossing_car(3, 0.95, y, toward)
        }
    }

    #[test]
    fn the_likelihood_ratio_is_the_mixture_of_its_normals() {
        let s = IntentionSettings {
            sigma_mps2: 0.5,
            ..IntentionSettings::default()
        };
        // a = 0: ln N(0;0,σ) - ln(0.5 N(0;0,σ) + 0.5 N(0;-2,σ)); with σ = 0.5 the second
        // density is e^-8 times the first: -ln(0.5 + 0.5 e^-8).
        let want = -(0.5 + 0.5 * (-8.0f64).exp()).ln();
        assert!((log_likelihood_ratio(0.0, &s) - want).abs() < 1e-12);
        // a = -2: the go density is e^-8 of the braking one: -8 - ln(0.5 e^-8 + 0.5).
        let want = -8.0 - (0.5 * (-8.0f64).exp() + 0.5).ln();
        assert!((log_likelihood_ratio(-2.0, &s) - want).abs() < 1e-12);
        // σ = 1 (the default): e^-2 instead of e^-8.
        let s = IntentionSettings::default();
        let want = -2.0 - (0.5 * (-2.0f64).exp() + 0.5).ln();
        assert!((log_likelihood_ratio(-2.0, &s) - want).abs() < 1e-12);
    }

    #[test]
    fn braking_drives_p_go_down_and_holding_speed_slowly_up() {
        let s = IntentionSettings {
            sigma_mps2: 0.5,
            ..IntentionSettings::default()
        };
        let lane = CrossingLane {
            id: 1,
            s_m: 61.75,
            width_m: 3.5,
            from: Side::Left,
            speed_limit_mps: 13.9,
        };
        let lanes = [lane];
        let mut f = IntentionFilter::new(&s).unwrap();
        f.update(0, &[track(40.0, 10.0)], &lanes, &Straight, 1.75);
        assert_eq!(f.p_go(3), Some(0.5));
        // 0.3 s later: inside the window, no update.
        f.update(300_000, &[track(37.0, 10.0)], &lanes, &Straight, 1.75);
        assert_eq!(f.p_go(3), Some(0.5));
        // After 0.5 s at constant speed: logit = -ln(0.5 + 0.5 e^-8).
        f.update(500_000, &[track(35.0, 10.0)], &lanes, &Straight, 1.75);
        let logit = -(0.5 + 0.5 * (-8.0f64).exp()).ln();
        let p = 1.0 / (1.0 + (-logit).exp());
        assert!((f.p_go(3).unwrap() - p).abs() < 1e-12, "{:?}", f.p_go(3));
        // Then 1 m/s lost in 0.5 s (a = -2): logit += -8 - ln(0.5 e^-8 + 0.5).
        f.update(1_000_000, &[track(30.5, 9.0)], &lanes, &Straight, 1.75);
        let logit = logit - 8.0 - (0.5 * (-8.0f64).exp() + 0.5).ln();
        let p = 1.0 / (1.0 + (-logit).exp());
        assert!((f.p_go(3).unwrap() - p).abs() < 1e-12);
        assert!(p < 0.01);
        // A track born 0.2 s ago is not yet anchored.
        let mut young = track(40.0, 10.0);
        young.id = 9;
        young.born_us = 1_300_000;
        f.update(1_500_000, &[young], &lanes, &Straight, 1.75);
        assert_eq!(f.p_go(9), None);
        // Off the lane (past the ego lane edge): forgotten.
        f.update(1_500_000, &[track(1.0, 9.0)], &lanes, &Straight, 1.75);
        assert_eq!(f.p_go(3), None);
        assert!(IntentionFilter::new(&IntentionSettings {
            h_max_nats: 0.8,
            ..s
        })
        .is_err());
    }
}
