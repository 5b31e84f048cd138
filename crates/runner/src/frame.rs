//! What one episode records: a frame per dynamics step, a record per sensor cycle and per
//! replan. Metrics and logs read these; they never feed back into the loop.

use phantasis_model::{
    Detection, EgoState, Micros, ObjectPrediction, ObjectScript, OrientedBox, Origin, PlanResult,
    Policy, SensorPose, Track,
};
use phantasis_planner::SolveStats;
use phantasis_sensor::LaneState;
use phantasis_sim::{object_path_state, object_plane_state, ReferencePath};

/// A real object as it was at one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectFrame {
    /// Object id.
    pub id: u32,
    /// Its box in the plane.
    pub bbox: OrientedBox,
    /// Arc length of its rear face along the ego path, m.
    pub rear_s: f64,
    /// Its along-path speed, m/s.
    pub speed_along_mps: f64,
    /// Whether it overlaps the ego's lane.
    pub in_lane: bool,
}

/// Whether an object `width_m` wide whose centre is `d_m` beside the path overlaps the ego's
/// lane, `lane_width_m` wide: its offset is below half the lane width plus half its width.
pub fn in_lane(d_m: f64, width_m: f64, lane_width_m: f64) -> bool {
    d_m.abs() < 0.5 * (lane_width_m + width_m)
}

impl ObjectFrame {
    /// The object of `script` at `t_s` on `path` (`None` before it appears), in the lane of
    /// [`in_lane`].
    pub fn of(
        script: &ObjectScript,
        t_s: f64,
        path: &ReferencePath,
        lane_width_m: f64,
    ) -> Option<ObjectFrame> {
        let state = object_path_state(script, t_s)?;
        let plane = object_plane_state(script, t_s, path)?;
        Some(ObjectFrame {
            id: script.id,
            bbox: plane.bbox,
            rear_s: state.s_m - 0.5 * script.length_m,
            speed_along_mps: state.speed_along_mps,
            in_lane: in_lane(state.d_m, script.width_m, lane_width_m),
        })
    }
}

/// The state of the world after one dynamics step.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Simulation time, µs.
    pub t_us: Micros,
    /// The ego's state.
    pub ego: EgoState,
    /// Arc length of the ego's front bumper along its path, m.
    pub ego_front_s: f64,
    /// The commanded acceleration, m/s².
    pub accel_cmd_mps2: f64,
    /// The real objects in the world at this time.
    pub objects: Vec<ObjectFrame>,
}

/// The first overlap of the ego with a real object.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// Time of the first overlap, µs.
    pub t_us: Micros,
    /// The object hit.
    pub object_id: u32,
    /// Relative speed at the overlap, m/s.
    pub relative_speed_mps: f64,
}

/// One sensor cycle: what the detector reported and the tracks after the update.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorRecord {
    /// Time of the cycle, µs.
    pub t_us: Micros,
    /// The sensor's pose.
    pub pose: SensorPose,
    /// The detections (with their hidden origins, for the records only).
    pub detections: Vec<Detection>,
    /// The tracks after the update.
    pub tracks: Vec<Track>,
}

/// One replan: what the planner was asked and what it answered.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanRecord {
    /// The plan's t0 (the object list it saw), µs.
    pub t0_us: Micros,
    /// When it takes over control (t0 + P·ts), µs.
    pub active_from_us: Micros,
    /// Whether its pins were rebuilt from the measured state.
    pub pins_rebuilt: bool,
    /// The objects handed to the planner.
    pub objects: Vec<ObjectPrediction>,
    /// The plan.
    pub result: PlanResult,
    /// What the planner's stages did for it (which stage decided, the active-set solve's
    /// work or why it found no certificate): not part of the plan, for the timing records.
    pub solve: SolveStats,
    /// Each lane crossing the ego path (its id) and its state at this replan: where its
    /// hypothetical object stands, or why it has none (for logs).
    pub lanes: Vec<(u32, LaneState)>,
    /// The probability that the crossing vehicle goes, where intentions are estimated.
    pub p_go: Option<f64>,
}

/// Everything one closed-loop episode recorded.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    /// The policy that drove (`None`: no planner, the ego held its desired speed).
    pub policy: Option<Policy>,
    /// The dynamics step, s.
    pub dt_s: f64,
    /// The desired speed, m/s.
    pub v_ref_mps: f64,
    /// The ego's wheelbase, m.
    pub wheelbase_m: f64,
    /// Whether the suspect object was real.
    pub suspect_real: bool,
    /// The suspect's ground-truth origin (a real object or a phantom source).
    pub suspect_origin: Origin,
    /// A frame per dynamics step, from t = 0.
    pub frames: Vec<Frame>,
    /// A record per sensor cycle.
    pub sensor: Vec<SensorRecord>,
    /// A record per replan.
    pub plans: Vec<PlanRecord>,
    /// The first collision, which ends the episode.
    pub collision: Option<Collision>,
    /// The far edge of the scenario's last conflict zone on the ego path (arc length), m;
    /// `None` when no lane crosses the ego path.
    pub crossing_end_s: Option<f64>,
    /// The ego's body length, m.
    pub ego_length_m: f64,
}
