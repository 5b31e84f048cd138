//! The error function, the standard normal distribution and the truncated normal
//! distribution of an object's along-path position (`planner.md`, paper Sec. IV).
//!
//! `erfc` is the Chebyshev approximation `erfcc` of Numerical Recipes,
//!
//! ```text
//! t = 1 / (1 + |x|/2),
//! erfc(x) ≈ t · exp(-x² - 1.26551223 + t·(1.00002368 + t·(0.37409196 + … + t·0.17087277)))
//! ```
//!
//! (fractional error below 1.2e-7 everywhere), used for `|x| >= X_SWITCH`. Near zero the
//! Chebyshev form loses *relative* accuracy for `erf` (and its two halves `x >= 0` and
//! `x < 0` meet with a jump of 6e-8 at 0), so for `|x| < X_SWITCH` both functions come from
//! the Maclaurin series `erf(x) = 2/√π Σ_k (-1)^k x^(2k+1) / (k! (2k+1))`, exact to
//! rounding there. `X_SWITCH` is the point where the Chebyshev form's error changes sign,
//! so the two pieces meet continuously (to rounding) and `erfc` stays monotone.

use std::f64::consts::{FRAC_1_SQRT_2, PI, SQRT_2};

/// Where `erf`/`erfc` switch from the Maclaurin series (below) to `erfcc` (at and above):
/// the root of `erfcc(x) - erfc(x)` near 1.087, so the switch is continuous to rounding.
pub const X_SWITCH: f64 = 1.087_044_611_424_462_3;

/// 2/√π.
const TWO_OVER_SQRT_PI: f64 = std::f64::consts::FRAC_2_SQRT_PI;

/// Numerical Recipes' `erfcc` for `x >= 0`: the Chebyshev fit of `erfc`.
fn erfcc_nonneg(z: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    t * (-z * z + poly).exp()
}

/// Maclaurin series of `erf` for `|x| < X_SWITCH` (converges to rounding in < 30 terms).
fn erf_series(x: f64) -> f64 {
    let x2 = x * x;
    let mut power = x; // (-1)^k x^(2k+1) / k!
    let mut sum = 0.0;
    for k in 0..60u32 {
        let term = power / f64::from(2 * k + 1);
        sum += term;
        if term.abs() <= 1e-17 * sum.abs() {
            break;
        }
        power *= -x2 / f64::from(k + 1);
    }
    TWO_OVER_SQRT_PI * sum
}

/// The error function `erf(x) = 2/√π ∫_0^x e^(-t²) dt` (relative error below 1.2e-7).
pub fn erf(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x.abs() < X_SWITCH {
        erf_series(x)
    } else if x > 0.0 {
        1.0 - erfcc_nonneg(x)
    } else {
        erfcc_nonneg(-x) - 1.0
    }
}

/// The complementary error function `erfc(x) = 1 - erf(x)` (relative error below 1.2e-7,
/// also deep in the upper tail).
pub fn erfc(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x.abs() < X_SWITCH {
        1.0 - erf_series(x)
    } else if x > 0.0 {
        erfcc_nonneg(x)
    } else {
        2.0 - erfcc_nonneg(-x)
    }
}

/// Standard normal density `φ(z) = e^(-z²/2) / √(2π)`.
pub fn normal_pdf(z: f64) -> f64 {
    (-0.5 * z * z).exp() / (2.0 * PI).sqrt()
}

/// Standard normal distribution function `Φ(z) = erfc(-z/√2) / 2` (accurate in the lower tail).
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * erfc(-z * FRAC_1_SQRT_2)
}

/// A normal distribution `N(mean, std²)` truncated to `[mean - k·std, mean + k·std]`.
///
/// With `z = (x - mean)/std` and `Z = Φ(k) - Φ(-k) = erf(k/√2)`:
/// `pdf(x) = φ(z) / (std·Z)`, `cdf(x) = (Φ(z) - Φ(-k)) / Z` inside the bounds, and
/// `variance = std² · (1 - 2k·φ(k)/Z)`. The fields are not checked here: callers validate
/// `std > 0`, `k > 0` and finiteness at their edge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruncatedNormal {
    /// Mean of the untruncated normal (and of the truncated one, by symmetry), in the unit of x.
    pub mean: f64,
    /// Standard deviation of the untruncated normal, in the unit of x (> 0).
    pub std: f64,
    /// Truncation half-width in standard deviations (> 0).
    pub k: f64,
}

impl TruncatedNormal {
    /// The distribution truncated to `[mean - k·std, mean + k·std]`.
    pub fn new(mean: f64, std: f64, k: f64) -> Self {
        Self { mean, std, k }
    }

    /// Lower bound `mean - k·std`.
    pub fn lower(&self) -> f64 {
        self.mean - self.k * self.std
    }

    /// Upper bound `mean + k·std`.
    pub fn upper(&self) -> f64 {
        self.mean + self.k * self.std
    }

    /// Probability mass of the untruncated normal inside the bounds, `Z = erf(k/√2)`.
    fn mass(&self) -> f64 {
        erf(self.k / SQRT_2)
    }

    /// Density at x, per unit of x (0 outside the bounds).
    pub fn pdf(&self, x: f64) -> f64 {
        if x.is_nan() {
            return f64::NAN;
        }
        if x < self.lower() || x > self.upper() {
            return 0.0;
        }
        normal_pdf((x - self.mean) / self.std) / (self.std * self.mass())
    }

    /// Derivative of the density, `pdf'(x) = -(x - mean)/std² · pdf(x)` inside the bounds
    /// (0 outside; the density jumps at the bounds).
    pub fn pdf_derivative(&self, x: f64) -> f64 {
        -(x - self.mean) / (self.std * self.std) * self.pdf(x)
    }

    /// Distribution function at x: 0 at and below the lower bound, 1 at and above the upper.
    pub fn cdf(&self, x: f64) -> f64 {
        if x.is_nan() {
            return f64::NAN;
        }
        if x <= self.lower() {
            return 0.0;
        }
        if x >= self.upper() {
            return 1.0;
        }
        let z = (x - self.mean) / self.std;
        let value = (normal_cdf(z) - normal_cdf(-self.k)) / self.mass();
        value.clamp(0.0, 1.0)
    }

    /// The x with `cdf(x) = u` for u in [0, 1] (the bounds for u = 0 and 1; NaN otherwise).
    ///
    /// Solved by Newton's method on `cdf` itself, safeguarded by bisection, so that
    /// `quantile(cdf(x)) = x` to rounding.
    pub fn quantile(&self, u: f64) -> f64 {
        if !(0.0..=1.0).contains(&u) {
            return f64::NAN;
        }
        let (mut lo, mut hi) = (self.lower(), self.upper());
        if u == 0.0 {
            return lo;
        }
        if u == 1.0 {
            return hi;
        }
        let mut x = self.mean;
        for _ in 0..200 {
            let g = self.cdf(x) - u;
            if g > 0.0 {
                hi = x;
            } else {
                lo = x;
            }
            let slope = self.pdf(x);
            let newton = x - g / slope;
            let next = if slope > 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if (next - x).abs() <= 1e-15 * (1.0 + x.abs()) || hi - lo <= 1e-15 * (1.0 + x.abs()) {
                return next;
            }
            x = next;
        }
        x
    }

    /// Mean of the truncated distribution (equal to `mean`: the truncation is symmetric).
    pub fn mean(&self) -> f64 {
        self.mean
    }

    /// Variance of the truncated distribution, `std² · (1 - 2k·φ(k)/Z)`, in unit of x squared.
    pub fn variance(&self) -> f64 {
        self.std * self.std * (1.0 - 2.0 * self.k * normal_pdf(self.k) / self.mass())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// erf by the everywhere-positive series `2/√π e^(-x²) Σ 2^k x^(2k+1) / (2k+1)!!`
    /// (a different series from the one in the code; no cancellation).
    fn erf_reference(x: f64) -> f64 {
        let mut term = x; // 2^k x^(2k+1) / (1·3·…·(2k+1))
        let mut sum = x;
        let mut k = 0.0;
        while term.abs() > 1e-18 * sum.abs() {
            k += 1.0;
            term *= 2.0 * x * x / (2.0 * k + 1.0);
            sum += term;
        }
        2.0 / PI.sqrt() * (-x * x).exp() * sum
    }

    /// erfc for x >= 2 by its continued fraction
    /// `e^(-x²)/√π · 1/(x + (1/2)/(x + 1/(x + (3/2)/(x + …))))`, evaluated bottom-up.
    fn erfc_reference_cf(x: f64) -> f64 {
        let mut tail = x;
        for m in (1..=4000).rev() {
            tail = x + (m as f64 / 2.0) / tail;
        }
        (-x * x).exp() / PI.sqrt() / tail
    }

    fn erfc_reference(x: f64) -> f64 {
        if x >= 2.0 {
            erfc_reference_cf(x)
        } else if x <= -2.0 {
            2.0 - erfc_reference_cf(-x)
        } else {
            1.0 - erf_reference(x)
        }
    }

    const POINTS: [f64; 24] = [
        1e-6, 1e-3, 0.01, 0.1, 0.25, 0.4, 0.5, 0.75, 0.9, 1.0, 1.08, 1.1, 1.3, 1.5, 2.0, 2.5, 3.0,
        3.5, 4.0, 5.0, 6.0, 8.0, 10.0, 20.0,
    ];

    #[test]
    fn erf_and_erfc_match_independent_references() {
        for &x in &POINTS {
            for x in [x, -x] {
                let (e, r) = (erf(x), erf_reference(x.clamp(-6.0, 6.0)));
                if x.abs() <= 6.0 {
                    assert!(
                        ((e - r) / r).abs() < 1.2e-7,
                        "erf({x}) = {e}, reference {r}"
                    );
                }
                let (c, rc) = (erfc(x), erfc_reference(x));
                assert!(
                    ((c - rc) / rc).abs() < 1.2e-7,
                    "erfc({x}) = {c}, reference {rc}"
                );
            }
        }
        // The two reference methods agree where both are accurate.
        let cf = erfc_reference_cf(2.5);
        let series = 1.0 - erf_reference(2.5);
        assert!(((cf - series) / cf).abs() < 1e-10);
    }

    #[test]
    fn erfc_is_monotone_across_its_switch_points() {
        for centre in [-X_SWITCH, 0.0, X_SWITCH] {
            let mut prev = erfc(centre - 1e-6);
            for i in 1..=2000 {
                let x = centre - 1e-6 + f64::from(i) * 1e-9;
                let value = erfc(x);
                assert!(value <= prev, "erfc rises at {x}: {prev} -> {value}");
                prev = value;
            }
        }
    }

    fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, intervals: usize) -> f64 {
        let h = (b - a) / intervals as f64;
        let mut sum = f(a) + f(b);
        for i in 1..intervals {
            let weight = if i % 2 == 1 { 4.0 } else { 2.0 };
            sum += weight * f(a + h * i as f64);
        }
        sum * h / 3.0
    }

    #[test]
    fn truncated_normal_moments_match_numerical_integration() {
        for (mean, std, k) in [
            (40.0, 0.5, 3.0),
            (-3.0, 2.0, 1.0),
            (0.0, 1.0, 0.5),
            (12.0, 0.1, 5.0),
        ] {
            let d = TruncatedNormal::new(mean, std, k);
            let (a, b) = (d.lower(), d.upper());
            let mass = simpson(|x| d.pdf(x), a, b, 20_000);
            let m1 = simpson(|x| x * d.pdf(x), a, b, 20_000);
            let m2 = simpson(|x| (x - m1) * (x - m1) * d.pdf(x), a, b, 20_000);
            assert!((mass - 1.0).abs() < 1e-6, "mass {mass}");
            assert!((d.mean() - m1).abs() < 1e-6, "mean {m1}");
            assert!(
                (d.variance() - m2).abs() < 1e-6,
                "variance {} vs {m2}",
                d.variance()
            );
            // The cdf is the integral of the pdf.
            let x = mean + 0.3 * std;
            let integral = simpson(|t| d.pdf(t), a, x, 20_000);
            assert!((d.cdf(x) - integral).abs() < 1e-6);
        }
    }

    #[test]
    fn cdf_is_monotone_zero_and_one_at_the_bounds_and_inverted_by_quantile() {
        let d = TruncatedNormal::new(25.0, 1.5, 3.0);
        assert_eq!(d.cdf(d.lower()), 0.0);
        assert_eq!(d.cdf(d.upper()), 1.0);
        assert_eq!(d.cdf(d.lower() - 5.0), 0.0);
        assert_eq!(d.cdf(d.upper() + 5.0), 1.0);
        assert!(d.cdf(d.lower() + 1e-9) < 1e-9);
        assert!(d.cdf(d.upper() - 1e-9) > 1.0 - 1e-9);
        let mut prev = 0.0;
        for i in 0..=10_000 {
            let x = d.lower() - 0.5 + f64::from(i) * (d.upper() - d.lower() + 1.0) / 10_000.0;
            let c = d.cdf(x);
            assert!(c >= prev, "cdf falls at {x}");
            prev = c;
            if x > d.lower() && x < d.upper() {
                let back = d.quantile(c);
                assert!((back - x).abs() < 1e-9, "quantile(cdf({x})) = {back}");
            }
        }
        assert!((d.cdf(25.0) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn pdf_and_its_derivative_match_finite_differences() {
        let d = TruncatedNormal::new(10.0, 0.8, 3.0);
        let h = 1e-5;
        for i in 1..40 {
            let x = d.lower() + f64::from(i) * (d.upper() - d.lower()) / 40.0;
            let dcdf = (d.cdf(x + h) - d.cdf(x - h)) / (2.0 * h);
            assert!(
                (dcdf - d.pdf(x)).abs() < 1e-6 * (1.0 + d.pdf(x)),
                "pdf at {x}"
            );
            let dpdf = (d.pdf(x + h) - d.pdf(x - h)) / (2.0 * h);
            assert!((dpdf - d.pdf_derivative(x)).abs() < 1e-6, "pdf' at {x}");
        }
    }
}
