//! What one frame of a log holds, as plain data the episode runner fills in.
//!
//! The types here do not depend on the perception or simulation crates: the runner copies
//! its truth, tracks and plan into them. A runner can keep one [`LogFrame`] and refill it each
//! step (clearing the vectors keeps their capacity).

use std::collections::BTreeMap;

use phantasis_model::{Branch, EgoState, Micros, OrientedBox, PlanResult, Policy};

use crate::events::LogEvent;
use crate::hypothetical::HypotheticalLog;

/// The metadata record of a log: key/value strings that reproduce the run.
///
/// Keys in [`keys`] are the ones the project writes; the version key is always filled in by
/// [`EpisodeLog::create`](crate::EpisodeLog::create) with this crate's version (which is the
/// workspace's, i.e. the project's, version).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct LogMetadata {
    /// Key/value pairs, written in key order.
    pub entries: BTreeMap<String, String>,
}

impl LogMetadata {
    /// Sets `key` to `value` (replacing an earlier value) and returns the metadata.
    pub fn with(mut self, key: &str, value: impl Into<String>) -> Self {
        self.entries.insert(key.to_owned(), value.into());
        self
    }
}

/// The keys of the metadata record that reproduce a run.
pub mod keys {
    /// Name of the MCAP metadata record.
    pub const RECORD_NAME: &str = "phantasis";
    /// The project's version (`CARGO_PKG_VERSION`); always written by the log itself.
    pub const VERSION: &str = "phantasis_version";
    /// The code version of the program that wrote the log: the package version and
    /// `git describe` of its build, as in a batch's `shard.json` and `summary.json`.
    pub const CODE_VERSION: &str = "code_version";
    /// Scenario name.
    pub const SCENARIO: &str = "scenario";
    /// Content hash of the scenario file.
    pub const SCENARIO_HASH: &str = "scenario_hash";
    /// Base seed of the episode's RNG.
    pub const SEED: &str = "seed";
    /// Run index within a Monte Carlo batch.
    pub const RUN: &str = "run";
    /// The plan (policy) the episode ran: "A", "B", "C" or "Z".
    pub const PLAN: &str = "plan";
    /// Planner settings as JSON.
    pub const PLANNER_SETTINGS: &str = "planner_settings";
    /// Sensor settings as JSON.
    pub const SENSOR_SETTINGS: &str = "sensor_settings";
}

/// A box with the id of what it stands for (a real object or a phantom source).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabeledBox {
    /// Object or phantom source id.
    pub id: u64,
    /// Its rectangle in the map plane, m and rad.
    pub bbox: OrientedBox,
}

/// A track as the tracker holds it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackBox {
    /// Track id.
    pub id: u64,
    /// Its estimated rectangle in the map plane, m and rad.
    pub bbox: OrientedBox,
    /// Existence probability, in [0, 1].
    pub existence: f64,
}

/// One branch of a plan drawn along the path.
///
/// `s_m[i]` and `points[i]` belong to support index `i` (time `t0 + i·ts`); both have the
/// plan's `n` entries.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchLine {
    /// "A", "B" or "Z".
    pub name: String,
    /// Weight of the branch in the plan's cost, in [0, 1] (1 for a single-branch plan).
    pub weight: f64,
    /// Arc length of the front bumper per support index, m.
    pub s_m: Vec<f64>,
    /// The plane point of the front bumper per support index, (x, y) in m.
    pub points: Vec<(f64, f64)>,
}

impl BranchLine {
    /// Draws `branch` along the path: `to_plane(s)` is the plane point at arc length `s`
    /// (for example `|s| path.to_plane(s, 0.0)` with a [`PathFrame`](phantasis_model::PathFrame)).
    pub fn from_branch(branch: &Branch, mut to_plane: impl FnMut(f64) -> (f64, f64)) -> Self {
        Self {
            name: branch.name.clone(),
            weight: branch.weight,
            s_m: branch.s.clone(),
            points: branch.s.iter().map(|&s| to_plane(s)).collect(),
        }
    }
}

/// A new plan: its policy, its time grid and its branches.
///
/// Indices `0..=pin` are pinned, `pin+1..=2·pin` shared (common to all branches; drawn from
/// the first branch), `2·pin+1..n-1` each branch's tail (`planner.md`).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanLog {
    /// The policy that produced the branches (Z after a fallback).
    pub policy: Policy,
    /// Why the requested policy fell back to plan Z, if it did.
    pub fallback: Option<String>,
    /// Time of support index 0, µs.
    pub t0_us: Micros,
    /// Step between support points, µs (> 0).
    pub ts_us: Micros,
    /// The pin index P (>= 1).
    pub pin: usize,
    /// The branches, at most one of each name.
    pub branches: Vec<BranchLine>,
    /// The lanes crossing the ego path and their hypothetical objects as the plan saw them
    /// (empty without crossing lanes).
    pub lanes: Vec<HypotheticalLog>,
}

impl PlanLog {
    /// The log's view of a planner result whose grid starts at `t0_us` with step `ts_us` and
    /// pin index `pin`; `to_plane(s)` maps an arc length to its plane point.
    pub fn from_result(
        result: &PlanResult,
        t0_us: Micros,
        ts_us: Micros,
        pin: usize,
        mut to_plane: impl FnMut(f64) -> (f64, f64),
    ) -> Self {
        Self {
            policy: result.policy,
            fallback: result.fallback.clone(),
            t0_us,
            ts_us,
            pin,
            branches: result
                .branches
                .iter()
                .map(|b| BranchLine::from_branch(b, &mut to_plane))
                .collect(),
            lanes: Vec::new(),
        }
    }
}

/// Plottable numbers of one frame; a `None` is simply not written (a gap in the plot).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Scalars {
    /// Ego speed, m/s.
    pub speed_mps: Option<f64>,
    /// Ego longitudinal acceleration, m/s².
    pub accel_mps2: Option<f64>,
    /// Ego longitudinal jerk, m/s³.
    pub jerk_mps3: Option<f64>,
    /// Existence probability of the suspect (the most critical uncertain object), in [0, 1].
    pub existence: Option<f64>,
    /// Plan C's weight of branch A.
    pub w_a: Option<f64>,
    /// Plan C's weight of branch B.
    pub w_b: Option<f64>,
    /// Wall-clock solve time of the plan, µs. Leave `None` for byte-identical logs.
    pub solve_time_us: Option<f64>,
    /// The policy of the plan being executed.
    pub policy: Option<Policy>,
    /// Why the latest plan is what it is ([`PlanReason`]).
    pub reason: Option<PlanReason>,
    /// The relaxation of a row the latest plan's pinned state forced, m (0 when none).
    pub relaxed_m: Option<f64>,
    /// The probability that the crossing vehicle goes, where intentions are estimated, in
    /// [0, 1].
    pub p_go: Option<f64>,
}

/// Why a plan is what it is: solved as asked (with a row relaxed within the planner's noise
/// tolerance or not), or plan Z by the class of its fallback.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanReason {
    /// The requested policy's problem was solved.
    Solved,
    /// Solved after relaxing a row by at most the planner's noise tolerance, or the hold of a
    /// standing ego whose rows were relaxed to it (the standstill hold).
    Relaxed,
    /// Plan Z: the pins are inside an object's stopping distance, or even a full brake
    /// violates a row beyond the noise tolerance.
    Infeasible,
    /// Plan Z: the solver did not report success, or its solution violates a row.
    Solver,
    /// Plan Z while the pins stand still.
    Standstill,
}

impl PlanReason {
    /// Its name on `/metrics.reason`: `solved`, `relaxed`, `infeasible`, `solver`,
    /// `standstill`.
    pub fn as_str(self) -> &'static str {
        match self {
            PlanReason::Solved => "solved",
            PlanReason::Relaxed => "relaxed",
            PlanReason::Infeasible => "infeasible",
            PlanReason::Solver => "solver",
            PlanReason::Standstill => "standstill",
        }
    }

    /// Its code on `/metrics.reason_code`: solved 0, relaxed 1, infeasible 2, solver 3,
    /// standstill 4.
    pub fn code(self) -> u8 {
        match self {
            PlanReason::Solved => 0,
            PlanReason::Relaxed => 1,
            PlanReason::Infeasible => 2,
            PlanReason::Solver => 3,
            PlanReason::Standstill => 4,
        }
    }
}

/// Everything the log records at one simulation time.
#[derive(Debug, Clone, PartialEq)]
pub struct LogFrame {
    /// Simulation time, µs (>= 0, non-decreasing from frame to frame).
    pub time_us: Micros,
    /// The ego's state (rear-axle reference point).
    pub ego: EgoState,
    /// The ego's body rectangle.
    pub ego_box: OrientedBox,
    /// Real objects (ground truth) present at this time.
    pub objects: Vec<LabeledBox>,
    /// Ground truth of the phantoms active at this time.
    pub phantoms: Vec<LabeledBox>,
    /// The tracker's tracks.
    pub tracks: Vec<TrackBox>,
    /// A plan computed at this time, if one was.
    pub plan: Option<PlanLog>,
    /// Plottable numbers.
    pub scalars: Scalars,
    /// What happened at this time (`/events`).
    pub events: Vec<LogEvent>,
}

/// The number code of a policy in `/metrics.policy_code`: A = 0, B = 1, C = 2, Z = 3.
pub fn policy_code(policy: Policy) -> u8 {
    match policy {
        Policy::A => 0,
        Policy::B => 1,
        Policy::C => 2,
        Policy::Z => 3,
    }
}
