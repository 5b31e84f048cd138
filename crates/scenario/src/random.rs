//! The distributions of `[random]`, the check that a distribution's whole support is valid
//! for its field, and sampling with `rand_distr`.

use std::fmt;

use rand::Rng;
use rand_distr::{Bernoulli, Distribution as _, Normal, Uniform};
use serde::Deserialize;

use phantasis_model::prob::normal_cdf;

use crate::fields::{fmt_num, Kind, Rule};

/// A distribution of one number of the file, written `{ dist = "uniform", min = 20, max = 60 }`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "dist", rename_all = "snake_case", deny_unknown_fields)]
pub enum Distribution {
    /// Uniform on `[min, max]`.
    Uniform {
        /// Lower end of the support.
        min: f64,
        /// Upper end of the support.
        max: f64,
    },
    /// Normal with `mean` and `std`, clipped to `[min, max]` by rejection: a draw outside is
    /// discarded and drawn again, so the values follow the truncated normal.
    Normal {
        /// Mean of the untruncated normal.
        mean: f64,
        /// Standard deviation of the untruncated normal (> 0).
        std: f64,
        /// Lower clip bound.
        min: f64,
        /// Upper clip bound.
        max: f64,
    },
    /// 1 with probability `p`, else 0.
    Bernoulli {
        /// Probability of drawing 1.
        p: f64,
    },
    /// One of `values`, each with the same probability.
    Choice {
        /// The values (at least one).
        values: Vec<f64>,
    },
}

/// Smallest probability mass a clipped normal may keep inside its bounds, so that rejection
/// sampling needs at most 1000 tries on average.
pub const MIN_NORMAL_MASS: f64 = 1e-3;

impl fmt::Display for Distribution {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Distribution::Uniform { min, max } => {
                write!(f, "uniform [{}, {}]", fmt_num(*min), fmt_num(*max))
            }
            Distribution::Normal {
                mean,
                std,
                min,
                max,
            } => write!(
                f,
                "normal (mean {}, std {}) clipped to [{}, {}]",
                fmt_num(*mean),
                fmt_num(*std),
                fmt_num(*min),
                fmt_num(*max)
            ),
            Distribution::Bernoulli { p } => write!(f, "bernoulli (p {})", fmt_num(*p)),
            Distribution::Choice { values } => {
                let shown: Vec<String> = values.iter().map(|v| fmt_num(*v)).collect();
                write!(f, "choice [{}]", shown.join(", "))
            }
        }
    }
}

impl Distribution {
    /// The problem of the distribution on its own (before its field is considered).
    pub(crate) fn own_problem(&self) -> Option<String> {
        let all_finite = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
        match self {
            Distribution::Uniform { min, max } => {
                if !all_finite(&[*min, *max]) {
                    Some("has a bound that is not a finite number".into())
                } else if min > max {
                    Some(format!(
                        "has min = {} above max = {}",
                        fmt_num(*min),
                        fmt_num(*max)
                    ))
                } else {
                    None
                }
            }
            Distribution::Normal {
                mean,
                std,
                min,
                max,
            } => {
                if !all_finite(&[*mean, *std, *min, *max]) {
                    Some("has a parameter that is not a finite number".into())
                } else if *std <= 0.0 {
                    Some(format!("has std = {}; it must be positive", fmt_num(*std)))
                } else if min >= max {
                    Some(format!(
                        "has min = {} not below max = {}",
                        fmt_num(*min),
                        fmt_num(*max)
                    ))
                } else {
                    let mass = normal_mass(*mean, *std, *min, *max);
                    (mass < MIN_NORMAL_MASS).then(|| {
                        format!(
                            "keeps only {} of its probability inside [{}, {}] (at least {} is needed)",
                            format_args!("{mass:.3e}"),
                            fmt_num(*min),
                            fmt_num(*max),
                            MIN_NORMAL_MASS
                        )
                    })
                }
            }
            Distribution::Bernoulli { p } => (!(p.is_finite() && (0.0..=1.0).contains(p)))
                .then(|| format!("has p = {}, outside [0, 1]", fmt_num(*p))),
            Distribution::Choice { values } => {
                if values.is_empty() {
                    Some("has no values to choose from".into())
                } else if !all_finite(values) {
                    Some("has a value that is not a finite number".into())
                } else {
                    None
                }
            }
        }
    }

    /// The smallest and largest value a draw can take.
    pub fn support(&self) -> (f64, f64) {
        match self {
            Distribution::Uniform { min, max } | Distribution::Normal { min, max, .. } => {
                (*min, *max)
            }
            Distribution::Bernoulli { .. } => (0.0, 1.0),
            Distribution::Choice { values } => values
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(*v), hi.max(*v))
                }),
        }
    }

    /// The problem of drawing this (valid) distribution into a field with `rule`: a value of
    /// its support that the field does not accept.
    pub(crate) fn support_problem(&self, rule: &Rule, field: &str) -> Option<String> {
        let range = rule.range;
        if rule.kind == Kind::Integer {
            let whole = match self {
                Distribution::Uniform { .. } | Distribution::Normal { .. } => false,
                Distribution::Bernoulli { .. } => true,
                Distribution::Choice { values } => values.iter().all(|v| v.fract() == 0.0),
            };
            if !whole {
                return Some(format!(
                    "can draw a fraction, but {field} is a whole number (use choice of whole numbers or bernoulli)"
                ));
            }
        }
        // Every support here is an interval or a finite set; a range is an interval, so
        // checking the ends (or every value) covers the whole support.
        let outside = match self {
            Distribution::Choice { values } => values.iter().copied().find(|v| !range.contains(*v)),
            _ => {
                let (lo, hi) = self.support();
                [lo, hi].into_iter().find(|v| !range.contains(*v))
            }
        };
        outside.map(|v| {
            format!(
                "can draw {}, outside {range}, the range of {field}",
                fmt_num(v)
            )
        })
    }
}

/// Probability mass of N(mean, std²) inside [min, max].
fn normal_mass(mean: f64, std: f64, min: f64, max: f64) -> f64 {
    normal_cdf((max - mean) / std) - normal_cdf((min - mean) / std)
}

/// A validated distribution, ready to draw from.
#[derive(Debug, Clone)]
pub(crate) enum Sampler {
    Uniform {
        dist: Uniform<f64>,
        min: f64,
        max: f64,
    },
    Normal {
        dist: Normal<f64>,
        min: f64,
        max: f64,
    },
    Bernoulli(Bernoulli),
    Choice {
        values: Vec<f64>,
        index: Uniform<usize>,
    },
}

impl Sampler {
    /// The sampler of a distribution that passed [`Distribution::own_problem`]; `None`
    /// otherwise.
    pub fn new(d: &Distribution) -> Option<Sampler> {
        match d {
            Distribution::Uniform { min, max } => {
                Uniform::new_inclusive(*min, *max)
                    .ok()
                    .map(|dist| Sampler::Uniform {
                        dist,
                        min: *min,
                        max: *max,
                    })
            }
            Distribution::Normal {
                mean,
                std,
                min,
                max,
            } => Normal::new(*mean, *std).ok().map(|dist| Sampler::Normal {
                dist,
                min: *min,
                max: *max,
            }),
            Distribution::Bernoulli { p } => Bernoulli::new(*p).ok().map(Sampler::Bernoulli),
            Distribution::Choice { values } => {
                Uniform::new(0, values.len())
                    .ok()
                    .map(|index| Sampler::Choice {
                        values: values.clone(),
                        index,
                    })
            }
        }
    }

    /// One draw.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        match self {
            // Clamped against rounding at the ends, so the draw stays inside the support.
            Sampler::Uniform { dist, min, max } => dist.sample(rng).clamp(*min, *max),
            Sampler::Normal { dist, min, max } => loop {
                let x = dist.sample(rng);
                if (*min..=*max).contains(&x) {
                    break x;
                }
            },
            Sampler::Bernoulli(b) => {
                if b.sample(rng) {
                    1.0
                } else {
                    0.0
                }
            }
            Sampler::Choice { values, index } => values[index.sample(rng)],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::Range;

    #[test]
    fn normal_mass_matches_known_values() {
        // Φ(1.959964) - Φ(-1.959964) = 0.95; Φ(1) - Φ(0) = 0.341344746.
        assert!((normal_mass(0.0, 1.0, -1.959_964, 1.959_964) - 0.95).abs() < 2e-6);
        assert!((normal_mass(10.0, 2.0, 10.0, 12.0) - 0.341_344_746).abs() < 1e-6);
    }

    #[test]
    fn own_problems_are_found() {
        assert!(Distribution::Uniform { min: 2.0, max: 2.0 }
            .own_problem()
            .is_none());
        assert_eq!(
            Distribution::Uniform { min: 3.0, max: 2.0 }
                .own_problem()
                .as_deref(),
            Some("has min = 3 above max = 2")
        );
        let far = Distribution::Normal {
            mean: 0.0,
            std: 1.0,
            min: 4.0,
            max: 5.0,
        };
        // Φ(5) - Φ(4) = 3.1384e-5 < 1e-3.
        assert!(far
            .own_problem()
            .unwrap()
            .starts_with("keeps only 3.138e-5 "));
        let near = Distribution::Normal {
            mean: 0.0,
            std: 1.0,
            min: 3.0,
            max: 5.0,
        };
        // Φ(5) - Φ(3) = 1.3496e-3.
        assert!(near.own_problem().is_none());
        assert!(Distribution::Choice { values: vec![] }
            .own_problem()
            .is_some());
        assert!(Distribution::Bernoulli { p: 1.5 }.own_problem().is_some());
    }

    #[test]
    fn supports_are_checked_against_open_and_integer_ranges() {
        let positive = Rule {
            range: Range::POSITIVE,
            kind: Kind::Real,
            fixed: None,
        };
        let u = Distribution::Uniform { min: 0.0, max: 1.0 };
        assert_eq!(
            u.support_problem(&positive, "x").as_deref(),
            Some("can draw 0, outside (0, inf), the range of x")
        );
        let b = Distribution::Bernoulli { p: 0.5 };
        let prob = Rule {
            range: Range::PROBABILITY,
            kind: Kind::Real,
            fixed: None,
        };
        assert!(b.support_problem(&prob, "x").is_none());
        let count = Rule {
            range: Range::POSITIVE,
            kind: Kind::Integer,
            fixed: None,
        };
        assert!(Distribution::Choice {
            values: vec![1.0, 3.0]
        }
        .support_problem(&count, "n")
        .is_none());
        assert!(Distribution::Choice { values: vec![1.5] }
            .support_problem(&count, "n")
            .is_some());
        assert!(Distribution::Uniform { min: 1.0, max: 3.0 }
            .support_problem(&count, "n")
            .is_some());
    }
}
