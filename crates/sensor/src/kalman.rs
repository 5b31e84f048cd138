//! The constant-velocity Kalman filter of a track, on nalgebra's static matrices.
//!
//! State `x = (x, y, vx, vy)` (m, m, m/s, m/s). Over a step `dt`, s:
//!
//! ```text
//! x' = F x + Γ a,    F = [I  dt·I; 0  I],    Γ = [dt²/2 · I; dt · I],
//! a ~ N(0, σ_a² I)   (discrete white-noise acceleration, constant over the step)
//! Q  = σ_a² Γ Γᵀ     per axis: σ_a² [dt⁴/4  dt³/2; dt³/2  dt²]
//! ```
//!
//! The detector measures position *and* velocity, so the measurement matrix is the identity
//! and `R = diag(σ_p², σ_p², σ_v², σ_v²)` from the sensor's noise settings. The update uses
//! the Joseph form `P' = (I-KH) P (I-KH)ᵀ + K R Kᵀ`, which keeps `P` symmetric positive
//! definite in floating point. Gating uses the position part of the innovation only:
//! `d² = νᵀ S⁻¹ ν` with `ν = z_xy - x_xy` and `S = P_xy + R_xy` (2 degrees of freedom).
//! The likelihood of a measurement under a filter, which weighs the models of the
//! interacting multiple model ([`imm`](crate::imm)), uses the full 4-D innovation
//! `ν = z - x`, `S = P + R`: `ln N(ν; 0, S) = -(νᵀ S⁻¹ ν + ln det S + 4 ln 2π) / 2`.

use nalgebra::{Cholesky, Matrix2, Matrix4, Vector2, Vector4, U4};

/// Kalman state (x, y, vx, vy): m, m, m/s, m/s.
pub type State = Vector4<f64>;
/// Covariance of a [`State`].
pub type Covariance = Matrix4<f64>;

/// The transition matrix `F` over `dt_s`.
pub fn transition(dt_s: f64) -> Matrix4<f64> {
    let mut f = Matrix4::identity();
    f[(0, 2)] = dt_s;
    f[(1, 3)] = dt_s;
    f
}

/// The discrete white-noise-acceleration process noise `Q = σ_a² Γ Γᵀ` over `dt_s`, with
/// `accel_noise_mps2 = σ_a` per axis.
pub fn process_noise(dt_s: f64, accel_noise_mps2: f64) -> Matrix4<f64> {
    let q = accel_noise_mps2 * accel_noise_mps2;
    let (pp, pv, vv) = (
        dt_s.powi(4) / 4.0 * q,
        dt_s.powi(3) / 2.0 * q,
        dt_s * dt_s * q,
    );
    Matrix4::new(
        pp, 0.0, pv, 0.0, //
        0.0, pp, 0.0, pv, //
        pv, 0.0, vv, 0.0, //
        0.0, pv, 0.0, vv,
    )
}

/// The measurement noise `R = diag(σ_p², σ_p², σ_v², σ_v²)`.
pub fn measurement_noise(pos_noise_m: f64, vel_noise_mps: f64) -> Matrix4<f64> {
    let (p2, v2) = (pos_noise_m * pos_noise_m, vel_noise_mps * vel_noise_mps);
    Matrix4::from_diagonal(&Vector4::new(p2, p2, v2, v2))
}

/// Prediction over `dt_s`: `x' = F x`, `P' = F P Fᵀ + Q`.
pub fn predict(x: &State, p: &Covariance, dt_s: f64, accel_noise_mps2: f64) -> (State, Covariance) {
    let f = transition(dt_s);
    let p_pred = f * p * f.transpose() + process_noise(dt_s, accel_noise_mps2);
    (f * x, symmetrize(&p_pred))
}

/// Update with a full measurement `z` (position and velocity) of covariance `r`.
/// `None` when the innovation covariance is not positive definite.
pub fn update(x: &State, p: &Covariance, z: &State, r: &Covariance) -> Option<(State, Covariance)> {
    let chol = (p + r).cholesky()?;
    Some(update_with(&chol, x, p, z, r))
}

/// [`update`] and [`log_likelihood`] of one measurement, from one factorization of `P + R`
/// (the same numbers as each alone).
pub fn update_and_log_likelihood(
    x: &State,
    p: &Covariance,
    z: &State,
    r: &Covariance,
) -> Option<((State, Covariance), f64)> {
    let chol = (p + r).cholesky()?;
    Some((
        update_with(&chol, x, p, z, r),
        log_likelihood_with(&chol, x, z),
    ))
}

/// [`update`] with the factor of `S = P + R`.
fn update_with(
    chol: &Cholesky<f64, U4>,
    x: &State,
    p: &Covariance,
    z: &State,
    r: &Covariance,
) -> (State, Covariance) {
    // K = P S⁻¹ (H = I), computed as (S⁻¹ Pᵀ)ᵀ with P symmetric.
    let k = chol.solve(p).transpose();
    let x_new = x + k * (z - x);
    let i_k = Matrix4::identity() - k;
    let p_new = i_k * p * i_k.transpose() + k * r * k.transpose();
    (x_new, symmetrize(&p_new))
}

/// The log-likelihood `ln N(z - x; 0, P + R)` of a full measurement `z` (position and
/// velocity) of covariance `r` under the predicted state `(x, p)`. `None` when `P + R` is
/// not positive definite.
pub fn log_likelihood(x: &State, p: &Covariance, z: &State, r: &Covariance) -> Option<f64> {
    let chol = (p + r).cholesky()?;
    Some(log_likelihood_with(&chol, x, z))
}

/// [`log_likelihood`] with the factor of `P + R`.
fn log_likelihood_with(chol: &Cholesky<f64, U4>, x: &State, z: &State) -> f64 {
    let nu = z - x;
    let d2 = nu.dot(&chol.solve(&nu));
    let ln_det: f64 = chol.l_dirty().diagonal().iter().map(|v| 2.0 * v.ln()).sum();
    -0.5 * (d2 + ln_det + 4.0 * std::f64::consts::TAU.ln())
}

/// The squared Mahalanobis distance of a measured position `(zx, zy)` from the predicted
/// state, on the position innovation covariance `P_xy + R_xy` (2 dof). `None` when that
/// covariance is not positive definite.
pub fn position_distance2(
    x: &State,
    p: &Covariance,
    zx: f64,
    zy: f64,
    pos_noise_m: f64,
) -> Option<f64> {
    let r2 = pos_noise_m * pos_noise_m;
    let s = Matrix2::new(p[(0, 0)] + r2, p[(0, 1)], p[(1, 0)], p[(1, 1)] + r2);
    let nu = Vector2::new(zx - x[0], zy - x[1]);
    let chol = s.cholesky()?;
    Some(nu.dot(&chol.solve(&nu)))
}

fn symmetrize(m: &Matrix4<f64>) -> Matrix4<f64> {
    (m + m.transpose()) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn process_noise_is_the_covariance_of_gamma_a() {
        // Γ a with a ~ N(0, σ² I₂): build Γ explicitly and compare σ² Γ Γᵀ.
        let (dt, sigma) = (0.1, 1.7);
        let gamma = nalgebra::SMatrix::<f64, 4, 2>::new(
            dt * dt / 2.0,
            0.0,
            0.0,
            dt * dt / 2.0,
            dt,
            0.0,
            0.0,
            dt,
        );
        let expected = gamma * gamma.transpose() * sigma * sigma;
        assert!((process_noise(dt, sigma) - expected).abs().max() < 1e-15);
    }

    /// A predicted state, its correlated covariance, `R` and a measurement.
    fn example() -> (State, Covariance, Covariance, State) {
        let p = Matrix4::new(
            0.5, 0.1, 0.05, 0.0, //
            0.1, 0.4, 0.0, 0.02, //
            0.05, 0.0, 0.3, 0.01, //
            0.0, 0.02, 0.01, 0.2,
        );
        (
            Vector4::new(1.0, 2.0, 3.0, -1.0),
            p,
            measurement_noise(0.3, 0.5),
            Vector4::new(1.4, 1.7, 2.5, -0.6),
        )
    }

    #[test]
    fn update_is_the_information_weighted_mean() {
        // With H = I the posterior is the information-weighted mean of two Gaussians:
        // P' = (P⁻¹ + R⁻¹)⁻¹, x' = P' (P⁻¹ x + R⁻¹ z).
        let (x, p, r, z) = example();
        let (xu, pu) = update(&x, &p, &z, &r).unwrap();
        let pi = p.try_inverse().unwrap();
        let ri = r.try_inverse().unwrap();
        let p_post = (pi + ri).try_inverse().unwrap();
        let x_post = p_post * (pi * x + ri * z);
        assert!((pu - p_post).abs().max() < 1e-12);
        assert!((xu - x_post).abs().max() < 1e-12);
    }

    #[test]
    fn log_likelihood_is_the_log_of_the_normal_density() {
        // The density from the explicit inverse and determinant of S = P + R.
        let (x, p, r, z) = example();
        let s = p + r;
        let nu = z - x;
        let d2 = nu.dot(&(s.try_inverse().unwrap() * nu));
        let tau = std::f64::consts::TAU;
        let density = (-0.5 * d2).exp() / (tau.powi(4) * s.determinant()).sqrt();
        let got = log_likelihood(&x, &p, &z, &r).unwrap();
        assert!(
            (got - density.ln()).abs() < 1e-12,
            "{got} vs {}",
            density.ln()
        );
    }

    #[test]
    fn gate_distance_matches_the_explicit_inverse() {
        let x = Vector4::new(10.0, 0.0, 0.0, 0.0);
        let p = Matrix4::from_diagonal(&Vector4::new(0.16, 0.25, 1.0, 1.0));
        // S = diag(0.16 + 0.09, 0.25 + 0.09) = diag(0.25, 0.34).
        let d2 = position_distance2(&x, &p, 10.5, 0.34, 0.3).unwrap();
        assert!((d2 - (0.25 / 0.25 + 0.34 * 0.34 / 0.34)).abs() < 1e-12);
    }
}
