//! The binary Bayes existence filter of `world.md`, with the *assumed* detector rates.
//!
//! With `p` the probability that a track's object exists:
//!
//! ```text
//! predict:           p <- p_survive · p
//! detected:          p <- p·tp / (p·tp + (1-p)·fp)
//! in view, missed:   p <- p·(1-tp) / (p·(1-tp) + (1-p)·(1-fp))
//! ```
//!
//! In odds `o = p / (1-p)` the two updates are multiplications by the likelihood ratios
//! `tp/fp` and `(1-tp)/(1-fp)`, which is how the tests check them. When the assumed rates
//! make an observation impossible under both hypotheses (a zero denominator, e.g. a
//! detection with `tp = fp = 0`), the observation carries no usable evidence and `p` is
//! left unchanged.

use phantasis_model::DetectorRates;

/// The existence filter's model: survival per cycle and the assumed rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExistenceModel {
    /// Probability that an existing object still exists one cycle later.
    pub p_survive: f64,
    /// Assumed probability that an existing object in view is detected.
    pub tp: f64,
    /// Assumed probability that a non-existing object (a phantom) is reported.
    pub fp: f64,
}

impl ExistenceModel {
    /// The model from a survival probability and (validated) assumed rates.
    pub fn new(p_survive: f64, rates: &DetectorRates) -> Self {
        Self {
            p_survive,
            tp: rates.tp,
            fp: rates.fp,
        }
    }

    /// Prediction over one cycle: `p_survive · p`.
    pub fn predict(&self, p: f64) -> f64 {
        self.p_survive * p
    }

    /// Update on an associated detection: `p·tp / (p·tp + (1-p)·fp)`.
    pub fn detected(&self, p: f64) -> f64 {
        bayes(p, self.tp, self.fp)
    }

    /// Update on a miss while in view: `p·(1-tp) / (p·(1-tp) + (1-p)·(1-fp))`.
    pub fn missed(&self, p: f64) -> f64 {
        bayes(p, 1.0 - self.tp, 1.0 - self.fp)
    }
}

/// Posterior of "exists" from prior `p` and the likelihoods of the observation under
/// "exists" (`l_exists`) and "does not exist" (`l_not`).
fn bayes(p: f64, l_exists: f64, l_not: f64) -> f64 {
    let num = p * l_exists;
    let den = num + (1.0 - p) * l_not;
    if den > 0.0 {
        num / den
    } else {
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Posterior by enumerating the joint table of (exists, observation).
    fn posterior_from_joint(p: f64, tp: f64, fp: f64, detected: bool) -> f64 {
        let joint = [
            // (exists, P(exists) · P(observation | exists))
            (true, p * if detected { tp } else { 1.0 - tp }),
            (false, (1.0 - p) * if detected { fp } else { 1.0 - fp }),
        ];
        let total: f64 = joint.iter().map(|(_, w)| w).sum();
        joint
            .iter()
            .filter(|(e, _)| *e)
            .map(|(_, w)| w)
            .sum::<f64>()
            / total
    }

    #[test]
    fn updates_equal_the_joint_table_posterior() {
        for (tp, fp) in [(0.9, 0.6), (0.9, 0.1), (0.55, 0.45), (0.99, 0.01)] {
            let m = ExistenceModel::new(0.99, &DetectorRates::new(tp, fp));
            for p in [0.02, 0.2, 0.5, 0.8, 0.97] {
                assert!((m.detected(p) - posterior_from_joint(p, tp, fp, true)).abs() < 1e-14);
                assert!((m.missed(p) - posterior_from_joint(p, tp, fp, false)).abs() < 1e-14);
            }
            assert!((m.predict(0.5) - 0.495).abs() < 1e-15);
        }
    }

    #[test]
    fn impossible_observations_leave_p_unchanged() {
        // tp = fp = 0: a detection cannot happen under either hypothesis.
        let m = ExistenceModel::new(1.0, &DetectorRates::new(0.0, 0.0));
        assert_eq!(m.detected(0.3), 0.3);
        // fp = 0: one detection proves existence; then tp = 1 makes a miss impossible.
        let m = ExistenceModel::new(1.0, &DetectorRates::new(1.0, 0.0));
        assert_eq!(m.detected(0.3), 1.0);
        assert_eq!(m.missed(1.0), 1.0);
        assert_eq!(m.missed(0.3), 0.0);
    }
}
