//! The request a planner answers and the plan it returns, exactly as `planner.md` writes
//! them in JSON.

use serde::{Deserialize, Serialize};

use crate::params::{DetectorRates, PlannerParams, Policy};

/// One object as the planner sees it: its existence and, per support index, the truncated
/// normal distribution of the along-path position of its face nearest to the ego.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectPrediction {
    /// Track id.
    pub id: u64,
    /// Existence probability `p`, constant over the horizon.
    pub existence: f64,
    /// Mean along-path position of the nearest face per support index, m (absolute arc length).
    pub mean: Vec<f64>,
    /// Standard deviation of that position per support index, m (> 0).
    pub std: Vec<f64>,
    /// Along-path speed per support index, m/s.
    pub speed: Vec<f64>,
    /// Whether the object is on the ego's path at each support index (default: all true).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub present: Option<Vec<bool>>,
    /// What the object is: a track (default) or a hypothetical object at the border of the
    /// field of view.
    #[serde(default, skip_serializing_if = "ObjectKind::is_tracked")]
    pub kind: ObjectKind,
}

/// What an object handed to the planner stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ObjectKind {
    /// A track of the tracker (its existence is the tracker's).
    #[default]
    Tracked,
    /// A hypothetical object where a hidden lane meets the visible field (Taş & Stiller
    /// 2018): policy A ignores it, B treats it as real, C keeps only its Plan-Z rows.
    Hypothetical,
}

impl ObjectKind {
    /// Whether this is a track (the default, left out of JSON).
    pub fn is_tracked(&self) -> bool {
        *self == ObjectKind::Tracked
    }
}

impl ObjectPrediction {
    /// Presence at support index `i` (true when no flags were given).
    pub fn is_present(&self, i: usize) -> bool {
        self.present.as_ref().is_none_or(|p| p[i])
    }
}

/// Everything one replan needs (`phantasis plan --input request.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanRequest {
    /// Settings of the optimization.
    #[serde(default)]
    pub params: PlannerParams,
    /// The detector rates plan C's weights are computed from.
    pub detector: DetectorRates,
    /// The policy to plan with.
    pub policy: Policy,
    /// The pinned positions `s_0..=s_P`, m (absolute arc length of the front bumper).
    pub pinned: Vec<f64>,
    /// The objects handed to the planner.
    #[serde(default)]
    pub objects: Vec<ObjectPrediction>,
    /// Ids of the objects the previous plan treated as confirmed ([`PlanResult::confirmed`]):
    /// they stay confirmed while their existence is at least `p_release`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub confirmed: Vec<u64>,
    /// A crossing conflict with a vehicle of unknown intention, if there is one: the planner
    /// chooses between passing before it and yielding to it (Taş, Hauser & Stiller 2018).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crossing: Option<CrossingConflict>,
}

/// Where a vehicle of unknown intention on a crossing lane meets the ego path, how it
/// approaches, and the probability that it goes (does not yield).
///
/// Distances and speeds are along the vehicle's lane, at the request's `t_0`: `distance` from
/// its front to the ego lane's edge, `speed` toward the ego path (`speed = speed_std = 0`: it
/// is predicted standing). With the truncation `k` of the request's params its earliest arrival
/// at the ego lane is `(distance - k·distance_std) / (speed + k·speed_std)` and its latest exit
/// `(distance + exit_distance + k·distance_std) / (speed - k·speed_std)` (infinite where the
/// speed bound is not positive), and, taken to yield, it never arrives when it can stop before
/// the ego lane at `yield_decel`; `planner.md` states what the planner does with them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrossingConflict {
    /// Id of the vehicle's track. Its entry in `objects`, if it has one, is constrained through
    /// the conflict (pass or yield) instead of by its own gap rows.
    pub object: u64,
    /// Start of the conflict zone on the ego path, m (absolute arc length of the ego's front
    /// bumper, as `pinned`).
    pub zone_start: f64,
    /// End of the conflict zone on the ego path, m.
    pub zone_end: f64,
    /// Length of the ego, m: its rear is past the zone when its front is at
    /// `zone_end + ego_length`.
    pub ego_length: f64,
    /// Distance from the vehicle's front to the ego lane's edge along its lane, m (mean).
    pub distance: f64,
    /// Standard deviation of `distance`, m (`>= 0`).
    pub distance_std: f64,
    /// How far the vehicle travels from entering the ego lane until its rear has left it, m
    /// (the ego lane's width plus the vehicle's length).
    pub exit_distance: f64,
    /// Speed toward the ego path, m/s (mean).
    pub speed: f64,
    /// Standard deviation of `speed`, m/s (`>= 0`).
    pub speed_std: f64,
    /// Probability that the vehicle goes, in [0, 1].
    pub p_go: f64,
    /// Entropy threshold of the selection rule, nats, in (0, ln 2]: while `H(p_go)` is at least
    /// this the planner postpones the decision.
    #[serde(default = "default_h_max_nats")]
    pub h_max_nats: f64,
    /// Deceleration at which a vehicle that yields stops, m/s² (positive): once the vehicle
    /// is taken to yield, it never arrives when it can stop before the ego lane at this.
    #[serde(default = "default_yield_decel")]
    pub yield_decel: f64,
}

fn default_h_max_nats() -> f64 {
    crate::world::IntentionSettings::default().h_max_nats
}

fn default_yield_decel() -> f64 {
    crate::world::OcclusionSettings::default().b_comfort_mps2
}

/// What the ego does at a crossing conflict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Maneuver {
    /// Its rear leaves the conflict zone before the vehicle's earliest arrival (branch "A").
    Pass,
    /// It stays before the conflict zone until the vehicle's latest exit (branch "B").
    Yield,
    /// Both, as the two branches of one combined plan weighted by `1 - p_go` and `p_go`: the
    /// decision is postponed.
    Undecided,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// The normalized weights of plan C's branches.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Weights {
    /// Weight of branch A (the object does not exist).
    pub a: f64,
    /// Weight of branch B (the object exists).
    pub b: f64,
}

/// One branch of a plan: its full sequence and forward-difference derivatives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Branch {
    /// "A", "B" or "Z".
    pub name: String,
    /// Weight of the branch in the plan's cost (1 for a single-branch plan).
    pub weight: f64,
    /// Positions `s_0..s_{n-1}`, m.
    pub s: Vec<f64>,
    /// Speeds `v_0..v_{n-2}`, m/s.
    pub v: Vec<f64>,
    /// Accelerations `a_0..a_{n-3}`, m/s².
    pub a: Vec<f64>,
    /// Jerks `j_0..j_{n-4}`, m/s³.
    pub j: Vec<f64>,
}

/// What the planner answers: the plan, which policy produced it and why a fallback happened.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanResult {
    /// The policy that produced the branches (Z after a fallback).
    pub policy: Policy,
    /// Why the requested policy fell back to plan Z, if it did.
    pub fallback: Option<String>,
    /// The solver outcome: "solved", or the reason the plan is a fallback.
    pub status: String,
    /// Interior-point iterations, summed over the solves of this plan.
    pub iterations: u32,
    /// Plan C's normalized weights (absent for single-branch plans).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<Weights>,
    /// Ids of the tracked objects the plan treated as confirmed, ascending; the next request
    /// hands them back ([`PlanRequest::confirmed`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub confirmed: Vec<u64>,
    /// The largest relaxation of a row that the pinned state forced on the plan, m (0 when
    /// none; at most `params.noise_tol`, except for the hold of pins standing still under
    /// `params.standstill_hold`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub relaxed_m: f64,
    /// The maneuver at the request's crossing conflict (absent without one, for policy A,
    /// which takes the vehicle to yield, and for plan Z).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub maneuver: Option<Maneuver>,
    /// The normalized total cost over the returned sequences (risk term included).
    pub cost: f64,
    /// The branches: one for A, B and Z, two ("A", "B") for C; at a crossing conflict "A"
    /// passes and "B" yields.
    pub branches: Vec<Branch>,
    /// Wall-clock time of the solve, µs (not deterministic: no log holds it, and of the result
    /// files only a batch's `timing.csv`, the one file that differs between two runs).
    pub solve_time_us: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn object_kind_defaults_to_tracked_and_is_left_out_of_json() {
        let text = r#"{"id": 1, "existence": 1.0, "mean": [5.0], "std": [0.1], "speed": [0.0]}"#;
        let o: ObjectPrediction = serde_json::from_str(text).unwrap();
        assert_eq!(o.kind, ObjectKind::Tracked);
        assert!(!serde_json::to_string(&o).unwrap().contains("kind"));
        let hypo = text.replace("}", r#", "kind": "hypothetical"}"#);
        let o: ObjectPrediction = serde_json::from_str(&hypo).unwrap();
        assert_eq!(o.kind, ObjectKind::Hypothetical);
        assert!(serde_json::to_string(&o)
            .unwrap()
            .contains(r#""kind":"hypothetical""#));
        assert!(serde_json::from_str::<ObjectPrediction>(
            &text.replace("}", r#", "kind": "ghost"}"#)
        )
        .is_err());
    }
}
