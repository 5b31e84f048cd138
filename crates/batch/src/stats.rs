//! Interval estimates for the Monte Carlo summaries (world.md, "Metrics of one run").
//!
//! All intervals are two-sided at the 95 % level:
//!
//! - a **rate** `k / n` gets the Wilson score interval
//!   `(p̂ + z²/2n ± z·√(p̂(1-p̂)/n + z²/4n²)) / (1 + z²/n)`, which stays inside [0, 1] and is
//!   not degenerate at `k = 0` (a collision rate of 0 of 2000 is not "exactly 0": its upper
//!   end is above 0); its lower end at `k = 0` is exactly 0 and its upper end at `k = n`
//!   exactly 1, as in exact arithmetic;
//! - a **mean** of `n` values gets `x̄ ± t(0.975, n-1) · s/√n` with the sample standard
//!   deviation `s` (denominator `n - 1`) and Student's t quantile;
//! - a **paired mean difference** is the mean of the per-seed differences, with the same
//!   interval;
//! - a **paired rate difference** `(b - c)/n` from the 2×2 table of `n` pairs (a: both,
//!   b: only the first plan, c: only the second, d: neither) gets Newcombe's hybrid score
//!   interval (Newcombe 1998, method 10): with Wilson intervals `(l₁, u₁)`, `(l₂, u₂)` of the
//!   two marginal rates `p₁ = (a+b)/n`, `p₂ = (a+c)/n` and
//!   `φ = (ad - bc)/√((a+b)(c+d)(a+c)(b+d))` (0 when a margin is empty),
//!   `L = θ̂ - √((p₁-l₁)² - 2φ(p₁-l₁)(u₂-p₂) + (u₂-p₂)²)` and
//!   `U = θ̂ + √((u₁-p₁)² - 2φ(u₁-p₁)(p₂-l₂) + (p₂-l₂)²)`;
//! - and its test is McNemar's exact two-sided test on the `m = b + c` discordant pairs:
//!   `p = min(1, 2 · Σ_{i ≤ min(b,c)} C(m, i) / 2^m)`, summed in log space so that thousands
//!   of discordant pairs do not underflow.
//!
//! Every function is pure and returns `None` where the estimate does not exist (no values,
//! or one value for an interval), so nothing non-finite reaches a result file.

use std::cell::RefCell;
use std::collections::HashMap;

use serde::Serialize;

/// The standard normal 0.975 quantile, `Φ⁻¹(0.975)`.
pub const Z_95: f64 = 1.959_963_984_540_054;

/// A closed interval `[lo, hi]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// Wilson score interval of the rate `k / n` at normal quantile `z`; `None` when `n = 0`.
pub fn wilson(k: u64, n: u64, z: f64) -> Option<Interval> {
    if n == 0 || k > n {
        return None;
    }
    let (none, all) = (k == 0, k == n);
    let n = n as f64;
    let p = k as f64 / n;
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let center = (p + z2 / (2.0 * n)) / denom;
    let half = z / denom * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    // At k = 0 (k = n) the lower (upper) end is exactly 0 (1): `center - half` is that in
    // exact arithmetic, and round-off would leave 1e-17 of it.
    Some(Interval {
        lo: if none { 0.0 } else { (center - half).max(0.0) },
        hi: if all { 1.0 } else { (center + half).min(1.0) },
    })
}

/// A rate with its Wilson 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rate {
    /// Runs where the outcome held.
    pub count: u64,
    /// Runs counted.
    pub n: u64,
    /// `count / n` (`None` when `n = 0`).
    pub rate: Option<f64>,
    /// Wilson 95 % interval (`None` when `n = 0`).
    pub ci: Option<Interval>,
}

impl Rate {
    /// The rate of `true` among `outcomes`.
    pub fn of(outcomes: impl IntoIterator<Item = bool>) -> Rate {
        let (count, n) = outcomes
            .into_iter()
            .fold((0u64, 0u64), |(k, n), o| (k + u64::from(o), n + 1));
        Rate::from_counts(count, n)
    }

    /// The rate of `count` in `n`.
    pub fn from_counts(count: u64, n: u64) -> Rate {
        Rate {
            count,
            n,
            rate: (n > 0).then(|| count as f64 / n as f64),
            ci: wilson(count, n, Z_95),
        }
    }
}

/// A mean with its 95 % Student t interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Mean {
    /// Values averaged.
    pub n: u64,
    /// Their mean (`None` when `n = 0`).
    pub mean: Option<f64>,
    /// `mean ± t(0.975, n-1)·s/√n` (`None` when `n < 2`).
    pub ci: Option<Interval>,
    /// The sample standard deviation `s`, denominator `n - 1` (`None` when `n < 2`; not part
    /// of `summary.json`, the regression gate's baseline records it).
    #[serde(skip)]
    pub sd: Option<f64>,
}

impl Mean {
    /// The mean of `values` (which must be finite) with its interval.
    pub fn of(values: &[f64]) -> Mean {
        let mut two = TwoPass::default();
        for &v in values {
            two.first(v);
        }
        for &v in values {
            two.second(v);
        }
        two.mean()
    }
}

/// The sum that `Iterator::sum` of no `f64` gives: where every sum of [`TwoPass`] starts,
/// so that its sums are those of `values.iter().sum()`, bit for bit.
fn empty_sum() -> f64 {
    std::iter::empty::<f64>().sum()
}

/// [`Mean::of`] of values that are streamed twice instead of held: the first pass sums
/// them, the second their squared deviations from the mean, each in the order given (the
/// same order in both passes gives the same bits as [`Mean::of`] of the values in that
/// order).
#[derive(Debug, Clone, Copy)]
pub struct TwoPass {
    n: usize,
    sum: f64,
    mean: Option<f64>,
    ss: f64,
}

impl Default for TwoPass {
    fn default() -> TwoPass {
        TwoPass {
            n: 0,
            sum: empty_sum(),
            mean: None,
            ss: empty_sum(),
        }
    }
}

impl TwoPass {
    /// First pass: `v` (finite).
    pub fn first(&mut self, v: f64) {
        self.n += 1;
        self.sum += v;
    }

    /// Second pass: `v`, the same values in the same order.
    pub fn second(&mut self, v: f64) {
        let mean = *self.mean.get_or_insert(self.sum / self.n as f64);
        self.ss += (v - mean) * (v - mean);
    }

    /// The mean with its interval.
    pub fn mean(&self) -> Mean {
        let n = self.n;
        if n == 0 {
            return Mean {
                n: 0,
                mean: None,
                ci: None,
                sd: None,
            };
        }
        let mean = self.sum / n as f64;
        let sd = (n >= 2).then(|| (self.ss / (n - 1) as f64).sqrt());
        let ci = sd.map(|sd| {
            let half = t_975(n - 1) * sd / (n as f64).sqrt();
            Interval {
                lo: mean - half,
                hi: mean + half,
            }
        });
        Mean {
            n: n as u64,
            mean: Some(mean),
            ci,
            sd,
        }
    }
}

/// The 2×2 table of a binary outcome over pairs of runs on the same seeds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct PairTable {
    /// Pairs where both plans had the outcome (a).
    pub both: u64,
    /// Pairs where only the first plan had it (b).
    pub first_only: u64,
    /// Pairs where only the second plan had it (c).
    pub second_only: u64,
    /// Pairs where neither had it (d).
    pub neither: u64,
}

impl PairTable {
    /// Counts the table from `(first, second)` outcome pairs.
    pub fn of(pairs: impl IntoIterator<Item = (bool, bool)>) -> PairTable {
        let mut t = PairTable::default();
        for pair in pairs {
            t.add(pair);
        }
        t
    }

    /// Counts one `(first, second)` outcome pair.
    pub fn add(&mut self, pair: (bool, bool)) {
        match pair {
            (true, true) => self.both += 1,
            (true, false) => self.first_only += 1,
            (false, true) => self.second_only += 1,
            (false, false) => self.neither += 1,
        }
    }

    /// Number of pairs.
    pub fn n(&self) -> u64 {
        self.both + self.first_only + self.second_only + self.neither
    }
}

/// A paired difference of rates, first plan minus second, on the same seeds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairedRate {
    /// The 2×2 table.
    pub table: PairTable,
    /// `(b - c) / n`, the first plan's rate minus the second's (`None` when `n = 0`).
    pub diff: Option<f64>,
    /// Newcombe's hybrid score 95 % interval (`None` when `n = 0`).
    pub ci: Option<Interval>,
    /// McNemar's exact two-sided p-value on the discordant pairs (1 when there are none).
    pub mcnemar_p: f64,
}

impl PairedRate {
    /// The paired difference from `(first, second)` outcome pairs.
    pub fn of(pairs: impl IntoIterator<Item = (bool, bool)>) -> PairedRate {
        PairedRate::from_table(PairTable::of(pairs))
    }

    /// The paired difference of the outcome pairs counted in `table`.
    pub fn from_table(table: PairTable) -> PairedRate {
        let n = table.n();
        PairedRate {
            table,
            diff: (n > 0).then(|| (table.first_only as f64 - table.second_only as f64) / n as f64),
            ci: newcombe_paired(&table, Z_95),
            mcnemar_p: mcnemar_exact(table.first_only, table.second_only),
        }
    }
}

/// Newcombe's hybrid score interval (method 10, no continuity correction) for the
/// difference of two paired rates `p₁ - p₂`; `None` when the table is empty.
pub fn newcombe_paired(t: &PairTable, z: f64) -> Option<Interval> {
    let n = t.n();
    let k1 = t.both + t.first_only;
    let k2 = t.both + t.second_only;
    let w1 = wilson(k1, n, z)?;
    let w2 = wilson(k2, n, z)?;
    let p1 = k1 as f64 / n as f64;
    let p2 = k2 as f64 / n as f64;
    let (a, b, c, d) = (
        t.both as f64,
        t.first_only as f64,
        t.second_only as f64,
        t.neither as f64,
    );
    let margins = (a + b) * (c + d) * (a + c) * (b + d);
    let phi = if margins > 0.0 {
        (a * d - b * c) / margins.sqrt()
    } else {
        0.0
    };
    let theta = p1 - p2;
    let (dl1, du1, dl2, du2) = (p1 - w1.lo, w1.hi - p1, p2 - w2.lo, w2.hi - p2);
    let delta = (dl1 * dl1 - 2.0 * phi * dl1 * du2 + du2 * du2)
        .max(0.0)
        .sqrt();
    let epsilon = (du1 * du1 - 2.0 * phi * du1 * dl2 + dl2 * dl2)
        .max(0.0)
        .sqrt();
    Some(Interval {
        lo: (theta - delta).max(-1.0),
        hi: (theta + epsilon).min(1.0),
    })
}

/// McNemar's exact two-sided p-value for `b` and `c` discordant pairs:
/// `min(1, 2 · P[X ≤ min(b, c)])` with `X ~ Binomial(b + c, ½)`.
pub fn mcnemar_exact(b: u64, c: u64) -> f64 {
    let m = b + c;
    if m == 0 {
        return 1.0;
    }
    let k = b.min(c);
    let ln_half_m = m as f64 * std::f64::consts::LN_2;
    // ln C(m, i) built up term by term; the tail summed as exp(ln C - m ln 2).
    let mut ln_choose = 0.0;
    let mut tail = 0.0;
    for i in 0..=k {
        if i > 0 {
            ln_choose += ((m - i + 1) as f64).ln() - (i as f64).ln();
        }
        tail += (ln_choose - ln_half_m).exp();
    }
    (2.0 * tail).min(1.0)
}

/// `student_t_quantile(0.975, df)`, each `df` computed once per thread (a summary asks for
/// the same few thousands of times, and each costs a bisection over the incomplete beta
/// function).
fn t_975(df: usize) -> f64 {
    thread_local! {
        static KNOWN: RefCell<HashMap<usize, f64>> = RefCell::new(HashMap::new());
    }
    KNOWN.with(|known| {
        *known
            .borrow_mut()
            .entry(df)
            .or_insert_with(|| student_t_quantile(0.975, df as f64))
    })
}

/// The `p` quantile of Student's t distribution with `df > 0` degrees of freedom, found by
/// bisection on its distribution function `F(t) = 1 - ½ I_{df/(df+t²)}(df/2, ½)` (t ≥ 0).
pub fn student_t_quantile(p: f64, df: f64) -> f64 {
    if !(p > 0.0 && p < 1.0 && df > 0.0) {
        return f64::NAN;
    }
    if p < 0.5 {
        return -student_t_quantile(1.0 - p, df);
    }
    let cdf = |t: f64| 1.0 - 0.5 * regularized_beta(df / (df + t * t), 0.5 * df, 0.5);
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    while cdf(hi) < p {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if cdf(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The regularized incomplete beta function `I_x(a, b)`, by its continued fraction
/// (modified Lentz), using the symmetry `I_x(a, b) = 1 - I_{1-x}(b, a)` where it converges
/// faster.
fn regularized_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_fraction(x, a, b) / a
    } else {
        1.0 - ln_front.exp() * beta_fraction(1.0 - x, b, a) / b
    }
}

fn beta_fraction(x: f64, a: f64, b: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let mut c = 1.0;
    let mut d = 1.0 - (a + b) * x / (a + 1.0);
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=300 {
        let m = m as f64;
        let m2 = 2.0 * m;
        for aa in [
            m * (b - m) * x / ((a + m2 - 1.0) * (a + m2)),
            -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0)),
        ] {
            d = 1.0 + aa * d;
            if d.abs() < TINY {
                d = TINY;
            }
            c = 1.0 + aa / c;
            if c.abs() < TINY {
                c = TINY;
            }
            d = 1.0 / d;
            h *= d * c;
        }
        if (d * c - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// `ln Γ(x)` for `x > 0` (Lanczos, g = 7, nine coefficients; relative error below 1e-13).
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const COEF: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x)Γ(1-x) = π / sin(πx).
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let t = x + G + 0.5;
    let sum = COEF[1..]
        .iter()
        .enumerate()
        .fold(COEF[0], |s, (i, c)| s + c / (x + i as f64 + 1.0));
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + sum.ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_ends_are_exact_at_zero_and_all() {
        for n in [1u64, 7, 20, 2000, 1_000_000] {
            let none = wilson(0, n, Z_95).expect("interval");
            assert_eq!(none.lo.to_bits(), 0.0f64.to_bits(), "0 of {n}");
            // Upper end at k = 0: z²/(n + z²) in closed form.
            let z2 = Z_95 * Z_95;
            assert!((none.hi - z2 / (n as f64 + z2)).abs() < 1e-15, "0 of {n}");
            let all = wilson(n, n, Z_95).expect("interval");
            assert_eq!(all.hi, 1.0, "{n} of {n}");
            assert!(
                (all.lo - n as f64 / (n as f64 + z2)).abs() < 1e-12,
                "{n} of {n}"
            );
        }
    }

    #[test]
    fn ln_gamma_matches_factorials_and_sqrt_pi() {
        // Γ(n) = (n-1)!, Γ(½) = √π.
        assert!((ln_gamma(1.0)).abs() < 1e-13);
        assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-12);
        assert!((ln_gamma(11.0) - 3_628_800f64.ln()).abs() < 1e-11);
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-13);
    }

    #[test]
    fn regularized_beta_matches_closed_forms() {
        // I_x(1, 1) = x; I_x(2, 1) = x²; I_x(½, ½) = (2/π) asin(√x).
        assert!((regularized_beta(0.3, 1.0, 1.0) - 0.3).abs() < 1e-13);
        assert!((regularized_beta(0.7, 2.0, 1.0) - 0.49).abs() < 1e-13);
        let x: f64 = 0.2;
        let expected = 2.0 / std::f64::consts::PI * x.sqrt().asin();
        assert!((regularized_beta(x, 0.5, 0.5) - expected).abs() < 1e-12);
    }
}
