//! The interacting multiple model (IMM) of a track: two constant-velocity Kalman filters,
//! *steady* and *maneuvering*, that differ only in their white-acceleration noise, and a
//! Markov chain that switches between them (Bar-Shalom, Li & Kirubarajan, "Estimation with
//! Applications to Tracking and Navigation", 2001, 11.6).
//!
//! Why two models: one constant-velocity filter must choose its process noise once. Large
//! (3 m/s²), it follows a lead braking at 8 m/s² inside its gate, but its velocity estimate
//! of a stopped car stays as noisy as the detector's and the planner's prediction
//! extrapolates that noise. Small (0.3 m/s²), it averages the noise away but a braking lead
//! leaves its gate. The IMM runs both and weighs them by how well each predicted the latest
//! measurement, so a steady object gets the small model's estimate and a maneuver switches
//! to the large one within a few cycles.
//!
//! One sensor cycle, with `μ_i` the mode probabilities, `π_ij` the probability of switching
//! from mode `i` to mode `j` (`mode_switch_p` for `i ≠ j`, both ways), and `(x_i, P_i)` the
//! mode-matched estimates:
//!
//! ```text
//! 1. mixing:      c̄_j = Σ_i π_ij μ_i                        predicted mode probability
//!                 μ_i|j = π_ij μ_i / c̄_j
//!                 x0_j = Σ_i μ_i|j x_i
//!                 P0_j = Σ_i μ_i|j (P_i + (x_i - x0_j)(x_i - x0_j)ᵀ)
//! 2. prediction:  (x_j⁻, P_j⁻) = Kalman prediction of (x0_j, P0_j) with mode j's noise
//! 3. update:      (x_j, P_j) = Kalman update of (x_j⁻, P_j⁻) with z (Joseph form)
//!                 Λ_j = N(z - x_j⁻; 0, P_j⁻ + R)               full 4-D innovation
//!                 μ_j = Λ_j c̄_j / Σ_l Λ_l c̄_l
//! 4. combination: x = Σ_j μ_j x_j,  P = Σ_j μ_j (P_j + (x_j - x)(x_j - x)ᵀ)
//! ```
//!
//! A track without a detection skips step 3: it keeps the mode-matched predictions and the
//! predicted probabilities `c̄_j`. Gating and association use the combination (step 4) of
//! the predictions, `x⁻ = Σ c̄_j x_j⁻` and its covariance with the spread of the means. A new
//! track starts both modes from the measurement with covariance `R`, with the chain's
//! stationary distribution as mode probabilities (1/2 each for a symmetric switch).
//!
//! The likelihoods are compared in logarithms (the maximum subtracted before `exp`), so a
//! measurement far from both predictions does not make both weights underflow to 0.

use crate::kalman::{self, Covariance, State};

/// A Gaussian estimate of a track's state (x, y, vx, vy).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gaussian {
    /// Mean: m, m, m/s, m/s.
    pub x: State,
    /// Covariance: m², m²/s, (m/s)².
    pub p: Covariance,
}

/// Index of the steady model in [`Imm::modes`].
pub const STEADY: usize = 0;
/// Index of the maneuvering model in [`Imm::modes`].
pub const MANEUVERING: usize = 1;

/// The two models and their switching.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelSet {
    /// White-acceleration standard deviation per axis of each model, m/s²:
    /// `[steady, maneuvering]`.
    pub accel_noise_mps2: [f64; 2],
    /// Probability per sensor cycle of switching from one model to the other (both ways).
    pub switch_p: f64,
}

impl ModelSet {
    /// `π_ij`, the probability of mode `j` in a cycle given mode `i` in the one before.
    pub fn transition(&self, i: usize, j: usize) -> f64 {
        if i == j {
            1.0 - self.switch_p
        } else {
            self.switch_p
        }
    }

    /// The stationary distribution of the chain, `π_10 / (π_01 + π_10)` and
    /// `π_01 / (π_01 + π_10)`: 1/2 each for a symmetric switch.
    pub fn stationary(&self) -> [f64; 2] {
        let (p01, p10) = (self.transition(0, 1), self.transition(1, 0));
        [p10 / (p01 + p10), p01 / (p01 + p10)]
    }
}

/// The IMM state of one track: the mode-matched estimates and the mode probabilities.
/// After [`Imm::predict`] it holds the mode-matched predictions and the predicted
/// probabilities `c̄_j`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Imm {
    /// The mode-matched estimates, `[steady, maneuvering]`.
    pub modes: [Gaussian; 2],
    /// The mode probabilities, summing to 1.
    pub mu: [f64; 2],
}

impl Imm {
    /// A new track from a measurement `z` of covariance `r`: both modes `(z, r)`, the
    /// chain's stationary mode probabilities.
    pub fn birth(z: &State, r: &Covariance, set: &ModelSet) -> Imm {
        let g = Gaussian { x: *z, p: *r };
        Imm {
            modes: [g, g],
            mu: set.stationary(),
        }
    }

    /// Mixing and mode-matched prediction over `dt_s` (steps 1 and 2).
    pub fn predict(&self, dt_s: f64, set: &ModelSet) -> Imm {
        let c_bar: [f64; 2] =
            std::array::from_fn(|j| (0..2).map(|i| set.transition(i, j) * self.mu[i]).sum());
        let modes = std::array::from_fn(|j| {
            let weights: [f64; 2] = std::array::from_fn(|i| {
                if c_bar[j] > 0.0 {
                    set.transition(i, j) * self.mu[i] / c_bar[j]
                } else {
                    0.5
                }
            });
            let mixed = moment_match(&weights, &self.modes);
            let (x, p) = kalman::predict(&mixed.x, &mixed.p, dt_s, set.accel_noise_mps2[j]);
            Gaussian { x, p }
        });
        Imm { modes, mu: c_bar }
    }

    /// Mode-matched update with the measurement `z` of covariance `r` and the new mode
    /// probabilities from the likelihoods (step 3). `self` is a prediction. A mode whose
    /// innovation covariance is not positive definite (not possible with `R` positive
    /// definite, but rounding is checked) keeps its prediction and gets weight 0; when no
    /// mode has a positive weight the predicted probabilities are kept.
    pub fn update(&self, z: &State, r: &Covariance) -> Imm {
        let mut modes = self.modes;
        let mut log_w = [f64::NEG_INFINITY; 2];
        for (j, g) in self.modes.iter().enumerate() {
            let Some(((x, p), ll)) = kalman::update_and_log_likelihood(&g.x, &g.p, z, r) else {
                continue;
            };
            modes[j] = Gaussian { x, p };
            if ll.is_finite() {
                log_w[j] = self.mu[j].ln() + ll;
            }
        }
        let top = log_w[0].max(log_w[1]);
        if top == f64::NEG_INFINITY {
            return Imm { modes, mu: self.mu };
        }
        let w = log_w.map(|l| (l - top).exp());
        let total = w[0] + w[1];
        Imm {
            modes,
            mu: w.map(|wj| wj / total),
        }
    }

    /// The combined estimate (step 4).
    pub fn combined(&self) -> Gaussian {
        moment_match(&self.mu, &self.modes)
    }

    /// The probability of the maneuvering model.
    pub fn maneuver_p(&self) -> f64 {
        self.mu[MANEUVERING]
    }
}

/// The Gaussian with the mean and covariance of the mixture `Σ w_i N(x_i, P_i)` (weights
/// summing to 1): `x = Σ w_i x_i`, `P = Σ w_i (P_i + (x_i - x)(x_i - x)ᵀ)`.
pub fn moment_match(weights: &[f64; 2], parts: &[Gaussian; 2]) -> Gaussian {
    let x: State = parts
        .iter()
        .zip(weights)
        .map(|(g, w)| g.x * *w)
        .sum::<State>();
    let p: Covariance = parts
        .iter()
        .zip(weights)
        .map(|(g, w)| {
            let d = g.x - x;
            (g.p + d * d.transpose()) * *w
        })
        .sum::<Covariance>();
    Gaussian {
        x,
        p: (p + p.transpose()) * 0.5,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix4, Vector4};

    fn set() -> ModelSet {
        ModelSet {
            accel_noise_mps2: [0.3, 3.0],
            switch_p: 0.05,
        }
    }

    fn gaussian(x: [f64; 4], var: [f64; 4]) -> Gaussian {
        Gaussian {
            x: Vector4::from(x),
            p: Matrix4::from_diagonal(&Vector4::from(var)),
        }
    }

    #[test]
    fn moment_matching_gives_the_mixture_mean_and_covariance() {
        // Mixture of two 1-D normals per axis: mean Σ w m, variance Σ w (v + m²) - mean².
        let (a, b) = (
            gaussian([1.0, 0.0, 2.0, -1.0], [0.5, 0.2, 0.1, 0.3]),
            gaussian([3.0, 1.0, 2.5, 0.0], [0.1, 0.4, 0.2, 0.1]),
        );
        let w = [0.3, 0.7];
        let m = moment_match(&w, &[a, b]);
        for i in 0..4 {
            let mean = w[0] * a.x[i] + w[1] * b.x[i];
            let second =
                w[0] * (a.p[(i, i)] + a.x[i] * a.x[i]) + w[1] * (b.p[(i, i)] + b.x[i] * b.x[i]);
            assert!((m.x[i] - mean).abs() < 1e-14);
            assert!((m.p[(i, i)] - (second - mean * mean)).abs() < 1e-14);
        }
        // Cross terms: E[x_i x_j] - E[x_i] E[x_j], the parts' own covariances diagonal.
        let (i, j) = (0, 2);
        let cross = w[0] * a.x[i] * a.x[j] + w[1] * b.x[i] * b.x[j] - m.x[i] * m.x[j];
        assert!((m.p[(i, j)] - cross).abs() < 1e-14);
    }

    #[test]
    fn the_stationary_distribution_is_a_fixed_point_of_the_chain() {
        for p in [0.01, 0.05, 0.3, 0.9] {
            let s = ModelSet {
                switch_p: p,
                ..set()
            };
            let mu = s.stationary();
            for j in 0..2 {
                let next: f64 = (0..2).map(|i| s.transition(i, j) * mu[i]).sum();
                assert!((next - mu[j]).abs() < 1e-15);
            }
            assert!((mu[0] + mu[1] - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn predicted_probabilities_follow_the_chain_and_the_update_follows_bayes() {
        let s = set();
        let imm = Imm {
            modes: [
                gaussian([10.0, 0.0, 0.0, 0.0], [0.05, 0.05, 0.02, 0.02]),
                gaussian([10.2, 0.1, 1.0, 0.0], [0.1, 0.1, 0.5, 0.5]),
            ],
            mu: [0.8, 0.2],
        };
        let pred = imm.predict(0.1, &s);
        // c̄ = (0.8·0.95 + 0.2·0.05, 0.8·0.05 + 0.2·0.95) = (0.77, 0.23).
        assert!((pred.mu[0] - 0.77).abs() < 1e-15 && (pred.mu[1] - 0.23).abs() < 1e-15);
        let r = kalman::measurement_noise(0.3, 0.5);
        let z = Vector4::new(10.1, 0.0, 0.4, 0.0);
        let upd = pred.update(&z, &r);
        // Bayes by direct densities: μ_j ∝ c̄_j N(z; x_j⁻, P_j⁻ + R).
        let density = |g: &Gaussian| {
            let s = g.p + r;
            let nu = z - g.x;
            let d2 = nu.dot(&(s.try_inverse().unwrap() * nu));
            (-0.5 * d2).exp() / s.determinant().sqrt()
        };
        let (l0, l1) = (density(&pred.modes[0]), density(&pred.modes[1]));
        let mu0 = 0.77 * l0 / (0.77 * l0 + 0.23 * l1);
        assert!((upd.mu[0] - mu0).abs() < 1e-12, "{} vs {mu0}", upd.mu[0]);
        assert!((upd.mu[0] + upd.mu[1] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn a_measurement_far_from_both_predictions_keeps_finite_weights() {
        let s = set();
        let imm = Imm::birth(&Vector4::zeros(), &kalman::measurement_noise(0.3, 0.5), &s);
        let pred = imm.predict(0.1, &s);
        // 1000 m and 50 m/s away: both densities underflow to 0 in linear form (their
        // exponents are about -3·10⁶), not in logarithms. The maneuvering model's wider
        // velocity covariance explains the velocity far better.
        let far = Vector4::new(1000.0, 0.0, 50.0, 0.0);
        let upd = pred.update(&far, &kalman::measurement_noise(0.3, 0.5));
        assert!(upd.mu.iter().all(|m| m.is_finite()));
        assert!(upd.maneuver_p() > 0.999, "{:?}", upd.mu);
    }

    #[test]
    fn equal_models_stay_equal_and_keep_their_probabilities() {
        let s = ModelSet {
            accel_noise_mps2: [2.0, 2.0],
            switch_p: 0.05,
        };
        let r = kalman::measurement_noise(0.3, 0.5);
        let mut imm = Imm::birth(&Vector4::new(5.0, 1.0, 2.0, 0.0), &r, &s);
        let (mut x, mut p) = (imm.modes[0].x, imm.modes[0].p);
        for k in 1..20 {
            let z = Vector4::new(5.0 + 0.2 * k as f64, 1.0, 2.0, 0.1);
            imm = imm.predict(0.1, &s).update(&z, &r);
            let pred = kalman::predict(&x, &p, 0.1, 2.0);
            (x, p) = kalman::update(&pred.0, &pred.1, &z, &r).unwrap();
            let c = imm.combined();
            assert!((c.x - x).abs().max() < 1e-12 && (c.p - p).abs().max() < 1e-12);
            assert!((imm.mu[0] - 0.5).abs() < 1e-12);
        }
    }
}
