//! Planner settings (`planner.md`'s `params`), detector rates and policies.

use serde::{Deserialize, Serialize};

/// How plan C weighs its two branches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Weighting {
    /// The paper's eq. (5): `w_A = (1-p)·p_TN + p·p_FP`, `w_B = p·p_TP + (1-p)·p_FN`.
    #[default]
    Paper,
    /// The plain alternative `w_A = 1 - p`, `w_B = p`.
    Existence,
}

/// Which planner policy answers a request.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Policy {
    /// "Ignore": only confirmed objects are real.
    A,
    /// "Treat as real": every object is real.
    B,
    /// "Existence-aware": branches A and B combined, weighted by existence (the paper).
    C,
    /// "Full brake": the safe fallback maneuver.
    Z,
}

impl Policy {
    /// The one-letter name used in files and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Policy::A => "A",
            Policy::B => "B",
            Policy::C => "C",
            Policy::Z => "Z",
        }
    }
}

impl std::fmt::Display for Policy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Policy {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "A" | "a" => Ok(Policy::A),
            "B" | "b" => Ok(Policy::B),
            "C" | "c" => Ok(Policy::C),
            "Z" | "z" => Ok(Policy::Z),
            other => Err(format!("unknown plan `{other}` (expected A, B, C or Z)")),
        }
    }
}

/// Settings of the optimization of `planner.md`; every field may be omitted in a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerParams {
    /// Step between support points, s.
    pub ts: f64,
    /// Support points per branch.
    pub n: usize,
    /// Pin index P; the replanning period is `pin · ts`.
    pub pin: usize,
    /// Reference (desired) speed, m/s.
    pub v_ref: f64,
    /// Speed limit, m/s.
    pub v_max: f64,
    /// Lowest acceleration (full brake), m/s².
    pub a_min: f64,
    /// Highest acceleration, m/s².
    pub a_max: f64,
    /// Weight of the squared speed residual, 1/(m/s)².
    pub w_v: f64,
    /// Weight of the squared acceleration, 1/(m/s²)².
    pub w_a: f64,
    /// Weight of the squared jerk, 1/(m/s³)².
    pub w_j: f64,
    /// Standstill distance kept to an object, m.
    pub d0: f64,
    /// Time gap kept to an object, s.
    pub time_gap: f64,
    /// Reaction time before plan Z brakes, s.
    pub t_react: f64,
    /// Deceleration the Plan-Z reserve assumes, m/s² (positive): every plan keeps a stop at
    /// this deceleration possible behind every object it considers.
    pub b_safe: f64,
    /// Deceleration plan Z executes, m/s² (positive): the full brake, between `b_safe` and
    /// `-a_min`. It is also how far a reserve is graded before the fallback (`noise_tol`).
    pub b_z: f64,
    /// Largest deceleration of every branch's tail (after the shared segment), m/s²
    /// (positive), while a plan that keeps to it exists; else the tails may brake at
    /// `-a_min`. A plan so never postpones braking into a hard brake it could have avoided,
    /// and plan C's branch B, which confirmation turns into the plan, stays comfortable.
    /// 0 turns the bound off.
    pub b_comfort: f64,
    /// Deceleration assumed for an object braking ahead, m/s² (positive).
    pub b_obj: f64,
    /// Truncation of an object's position distribution, in standard deviations.
    pub truncation_k: f64,
    /// Existence at or above which an object is confirmed.
    pub p_confirm: f64,
    /// Existence below which a confirmed object is no longer confirmed, at most
    /// `p_confirm` (hysteresis: between the two an object keeps the status the previous
    /// plan gave it, `PlanRequest::confirmed`).
    pub p_release: f64,
    /// Weighting of plan C's branches.
    pub weighting: Weighting,
    /// Weight `w_r` of the risk term (0 disables it).
    pub risk_weight: f64,
    /// Comfort distance `d_comfort` added in the risk term, m.
    pub d_comfort: f64,
    /// Trust region `Δ` of the sequential convex loop, m.
    pub trust_region: f64,
    /// Largest number of sequential convex iterations of the risk term.
    pub risk_iterations: usize,
    /// Jerk limit of the plan-Z brake profile, m/s³.
    pub j_z: f64,
    /// Deviation from the pinned plan beyond which pins are rebuilt from the measured state, m.
    pub reinit_tolerance: f64,
    /// Largest violation of a gap or Plan-Z row, m, that the pinned state may force on a
    /// plan without a fallback (a new measurement moved an object's bound, or the pins were
    /// rebuilt from the measured state): such a row is relaxed just enough for the full
    /// brake to meet it, and a reserve the pins are inside is graded up to `b_z`. 0 turns
    /// both off: every such plan is plan Z.
    pub noise_tol: f64,
    /// Whether pins standing still inside an object's bound hold: when no motion meets the
    /// gap rows and Plan-Z rows of a standing ego (it stopped closer than `d0`), the plan is
    /// the hold (those rows relaxed to it, whatever the violation) instead of plan Z. false:
    /// only violations within `noise_tol` are relaxed, and the rest is plan Z.
    pub standstill_hold: bool,
    /// Reserve deceleration of hypothetical objects, m/s² (positive, at most `b_z`): every
    /// plan that considers a hypothetical object keeps a stop at this deceleration possible
    /// before it (graded up to `b_z` like any reserve). `None`: `b_safe`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub b_hypothetical: Option<f64>,
    /// Post-encroachment time kept at a crossing conflict, s: passing, the ego's rear leaves
    /// the conflict zone this long before the other vehicle's earliest arrival; yielding, the
    /// ego stays before the zone until this long after the vehicle's latest exit.
    pub conflict_margin: f64,
}

impl Default for PlannerParams {
    fn default() -> Self {
        Self {
            ts: 0.1,
            n: 60,
            pin: 2,
            v_ref: 13.9,
            v_max: 16.7,
            a_min: -8.0,
            a_max: 3.0,
            w_v: 1.0,
            w_a: 2.0,
            w_j: 0.5,
            d0: 2.0,
            time_gap: 1.0,
            t_react: 0.3,
            b_safe: 6.0,
            b_z: 8.0,
            b_comfort: 3.0,
            b_obj: 8.0,
            truncation_k: 3.0,
            p_confirm: 0.9,
            p_release: 0.2,
            weighting: Weighting::Paper,
            risk_weight: 0.0,
            d_comfort: 10.0,
            trust_region: 2.0,
            risk_iterations: 3,
            j_z: 30.0,
            reinit_tolerance: 0.5,
            noise_tol: 0.5,
            standstill_hold: true,
            b_hypothetical: None,
            conflict_margin: 1.0,
        }
    }
}

/// Per-cycle detection rates of a detector: true/false positive, optional true/false negative.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectorRates {
    /// Probability that a real object in view is reported (true positive).
    pub tp: f64,
    /// Probability that an active phantom source is reported (false positive).
    pub fp: f64,
    /// Probability that an active phantom source is not reported; must equal `1 - fp`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tn: Option<f64>,
    /// Probability that a real object in view is missed; must equal `1 - tp`.
    #[serde(default, rename = "fn", skip_serializing_if = "Option::is_none")]
    pub fn_: Option<f64>,
}

impl Default for DetectorRates {
    fn default() -> Self {
        Self {
            tp: 0.9,
            fp: 0.6,
            tn: None,
            fn_: None,
        }
    }
}

/// A detector's rates that do not form probabilities or disagree with each other.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {value} {reason}")]
pub struct RatesError {
    /// The offending field (`tp`, `fp`, `tn` or `fn`).
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// What is wrong with it.
    pub reason: String,
}

impl DetectorRates {
    /// Tolerance to which `tn = 1 - fp` and `fn = 1 - tp` must hold.
    pub const CONSISTENCY_TOL: f64 = 1e-9;

    /// Rates from tp and fp alone.
    pub fn new(tp: f64, fp: f64) -> Self {
        Self {
            tp,
            fp,
            tn: None,
            fn_: None,
        }
    }

    /// True-negative rate: `tn` when given, else `1 - fp`.
    pub fn p_tn(&self) -> f64 {
        self.tn.unwrap_or(1.0 - self.fp)
    }

    /// False-negative rate: `fn` when given, else `1 - tp`.
    pub fn p_fn(&self) -> f64 {
        self.fn_.unwrap_or(1.0 - self.tp)
    }

    /// Checks that every rate is a finite probability and the given pairs sum to one.
    pub fn validate(&self) -> Result<(), RatesError> {
        let fields = [
            ("tp", Some(self.tp)),
            ("fp", Some(self.fp)),
            ("tn", self.tn),
            ("fn", self.fn_),
        ];
        for (field, value) in fields {
            if let Some(value) = value {
                if !value.is_finite() || !(0.0..=1.0).contains(&value) {
                    return Err(RatesError {
                        field,
                        value,
                        reason: "is outside [0, 1]".into(),
                    });
                }
            }
        }
        if let Some(tn) = self.tn {
            if (tn - (1.0 - self.fp)).abs() > Self::CONSISTENCY_TOL {
                return Err(RatesError {
                    field: "tn",
                    value: tn,
                    reason: format!("disagrees with 1 - fp = {}", 1.0 - self.fp),
                });
            }
        }
        if let Some(fn_) = self.fn_ {
            if (fn_ - (1.0 - self.tp)).abs() > Self::CONSISTENCY_TOL {
                return Err(RatesError {
                    field: "fn",
                    value: fn_,
                    reason: format!("disagrees with 1 - tp = {}", 1.0 - self.tp),
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_consistency_is_checked_to_1e_9() {
        let mut r = DetectorRates::new(0.9, 0.1);
        r.tn = Some(0.9 + 5e-10);
        assert!(r.validate().is_ok());
        r.tn = Some(0.9 + 2e-9);
        assert_eq!(r.validate().unwrap_err().field, "tn");
        r.tn = None;
        r.fn_ = Some(0.2);
        assert_eq!(r.validate().unwrap_err().field, "fn");
        assert_eq!(
            DetectorRates::new(1.3, 0.1).validate().unwrap_err().field,
            "tp"
        );
        assert!((DetectorRates::new(0.9, 0.25).p_tn() - 0.75).abs() < 1e-15);
    }

    #[test]
    fn params_fill_defaults_and_reject_unknown_fields() {
        let p: PlannerParams = serde_json::from_str(r#"{"ts": 0.2}"#).unwrap();
        assert_eq!(p.ts, 0.2);
        assert_eq!(p.n, 60);
        assert!(serde_json::from_str::<PlannerParams>(r#"{"tss": 0.2}"#).is_err());
    }
}
