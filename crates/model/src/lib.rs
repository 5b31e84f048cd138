//! Plain data shared by every crate of phantasis.
//!
//! This crate is the vocabulary of the closed loop: simulation time, the settings of each
//! stage (vehicle, controller, sensor, tracker, planner), the scripted motion of real objects
//! and phantom sources, the request a planner answers and the plan it returns.
//!
//! Key design decision: *data only, and every number carries its unit*. Nothing here runs the
//! loop; the types are the contracts between `scenario` (which fills them from files),
//! `sensor`, `planner`, `sim` (which consume them) and `runner`/`log` (which record them).
//! Settings are plain structs with `Default` and serde, one doc line per field with its unit,
//! and they are validated once, at the edge where they enter (the scenario file or the plan
//! request), never deep inside a hot loop. Simulation time is kept in integer microseconds
//! ([`time::Micros`]) so that step sizes divide exactly and results never drift with
//! floating-point accumulation.

pub mod limits;
pub mod params;
pub mod perception;
pub mod plan;
pub mod prob;
pub mod time;
pub mod trig;
pub mod world;

pub use params::{DetectorRates, PlannerParams, Policy, RatesError, Weighting};
pub use perception::{Detection, Origin, SensorPose, Track, TruthObject};
pub use plan::{
    Branch, CrossingConflict, Maneuver, ObjectKind, ObjectPrediction, PlanRequest, PlanResult,
    Weights,
};
pub use time::Micros;
pub use world::{
    ControllerParams, CrossingLane, EgoState, IntentionSettings, LateralMotion, MotionModel,
    ObjectScript, Occluder, OcclusionSettings, OrientedBox, PathFrame, PathSpec, PhantomSource,
    PredictionModel, ReleaseRule, SensorSettings, Side, SpeedProfile, TrackerSettings,
    VehicleParams,
};
