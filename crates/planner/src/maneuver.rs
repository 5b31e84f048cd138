//! The selection rule of decision-time postponing (Taş, Hauser & Stiller 2018) at a crossing
//! conflict: when to keep both maneuvers open, and which one to execute once decided.
//!
//! With `H(p) = -p ln p - (1-p) ln(1-p)` (nats) of the probability `p_go` that the vehicle
//! goes:
//!
//! - while `H(p_go) >= h_max_nats` the decision is **postponed**: the ego executes the
//!   undecided combined plan, the pass and the yield branch with weights `1 - p_go` and
//!   `p_go` over one shared segment, as long as that plan is feasible (a shared segment that
//!   leaves both maneuvers possible exists);
//! - below the threshold, or when postponing is no longer feasible (the decision time has
//!   come), the ego executes the **cheaper feasible** of the two single-maneuver plans (a tie
//!   goes to yielding); with neither feasible, plan Z.
//!
//! Both maneuvers keep clear of the vehicle whatever its intention at its predicted speed:
//! passing clears the zone before its earliest arrival, yielding waits until its latest exit
//! (`crate::conflict`). So both are consistent with either intention, and the estimate does
//! not pick one: it decides how long the decision is postponed and how the combined motion
//! weighs the two futures, and the costs decide between them. (Passing before a vehicle that
//! goes is not a collision course here: a pass that cannot clear in time is infeasible.)

use phantasis_model::Maneuver;

/// Binary entropy of an intention probability, nats: `H(p) = -p ln p - (1-p) ln(1-p)`
/// (`H(0) = H(1) = 0`, `H(1/2) = ln 2`). NaN for `p` outside [0, 1].
pub fn binary_entropy(p: f64) -> f64 {
    if !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    let term = |x: f64| if x > 0.0 { -x * x.ln() } else { 0.0 };
    term(p) + term(1.0 - p)
}

/// Whether the decision is postponed: `H(p_go) >= h_max_nats` (also for a `p_go` whose
/// entropy is not a number).
pub fn postpones(p_go: f64, h_max_nats: f64) -> bool {
    let h = binary_entropy(p_go);
    h.is_nan() || h >= h_max_nats
}

/// The decided maneuver from the costs of the single-maneuver plans (`None`: that maneuver
/// is infeasible): the cheaper feasible one, a tie going to [`Maneuver::Yield`]; `None` when
/// neither is feasible.
pub fn decide(cost_pass: Option<f64>, cost_yield: Option<f64>) -> Option<Maneuver> {
    match (cost_pass, cost_yield) {
        (Some(p), Some(y)) if p < y => Some(Maneuver::Pass),
        (_, Some(_)) => Some(Maneuver::Yield),
        (Some(_), None) => Some(Maneuver::Pass),
        (None, None) => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_entropy_matches_hand_computed_values() {
        assert_eq!(binary_entropy(0.0), 0.0);
        assert_eq!(binary_entropy(1.0), 0.0);
        assert!((binary_entropy(0.5) - std::f64::consts::LN_2).abs() < 1e-15);
        // p = 0.1: -0.1 ln 0.1 - 0.9 ln 0.9 = 0.230259 + 0.094824 = 0.325083 nats.
        assert!((binary_entropy(0.1) - 0.325_082_973_391_448_2).abs() < 1e-12);
        assert!((binary_entropy(0.9) - binary_entropy(0.1)).abs() < 1e-15);
        assert!(binary_entropy(1.2).is_nan());
    }

    #[test]
    fn the_decision_is_postponed_exactly_at_and_above_the_entropy_threshold() {
        // H(0.2) = 0.5004 nats, H(0.19) = 0.4862, H(0.81) = 0.4862.
        assert!(postpones(0.2, 0.5));
        assert!(postpones(0.8, 0.5));
        assert!(!postpones(0.19, 0.5));
        assert!(!postpones(0.81, 0.5));
        assert!(postpones(0.5, std::f64::consts::LN_2));
        assert!(postpones(f64::NAN, 0.5));
    }

    #[test]
    fn the_cheaper_feasible_maneuver_is_decided_and_a_tie_yields() {
        assert_eq!(decide(Some(1.0), Some(5.0)), Some(Maneuver::Pass));
        assert_eq!(decide(Some(6.0), Some(5.0)), Some(Maneuver::Yield));
        assert_eq!(decide(Some(2.0), Some(2.0)), Some(Maneuver::Yield));
        assert_eq!(decide(None, Some(5.0)), Some(Maneuver::Yield));
        assert_eq!(decide(Some(9.0), None), Some(Maneuver::Pass));
        assert_eq!(decide(None, None), None);
    }
}
