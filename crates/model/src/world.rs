//! The simulated world's settings and states: ego vehicle, controller, sensor, tracker, and
//! the scripted motion of real objects and phantom sources.
//!
//! Objects are scripted in the path coordinates of the ego's reference path: arc length `s`
//! (m, along the path) and lateral offset `d` (m, positive to the left). The simulator maps
//! them to the plane.

use serde::{Deserialize, Serialize};

use crate::params::DetectorRates;

/// The ego vehicle's kinematic single-track model and actuator limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VehicleParams {
    /// Wheelbase `l_wb`, m.
    pub wheelbase_m: f64,
    /// Body length, m.
    pub length_m: f64,
    /// Body width, m.
    pub width_m: f64,
    /// Distance from the rear axle (the reference point of the model) to the front bumper, m.
    pub rear_axle_to_front_m: f64,
    /// Time constant of the first-order lag from commanded to actual acceleration, s.
    pub accel_lag_s: f64,
    /// Lowest actual acceleration, m/s².
    pub accel_min_mps2: f64,
    /// Highest actual acceleration, m/s².
    pub accel_max_mps2: f64,
    /// Largest steering angle magnitude, rad.
    pub steer_max_rad: f64,
    /// Largest steering rate magnitude, rad/s.
    pub steer_rate_max_radps: f64,
}

impl Default for VehicleParams {
    fn default() -> Self {
        Self {
            wheelbase_m: 2.7,
            length_m: 4.5,
            width_m: 1.8,
            rear_axle_to_front_m: 3.6,
            accel_lag_s: 0.2,
            accel_min_mps2: -9.0,
            accel_max_mps2: 3.0,
            steer_max_rad: 0.6,
            steer_rate_max_radps: 0.4,
        }
    }
}

/// Gains of the trajectory-following controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerParams {
    /// Feedback gain on the speed error, 1/s.
    pub k_speed: f64,
    /// Feedback gain on the position error, 1/s².
    pub k_position: f64,
    /// Smallest pure-pursuit look-ahead distance, m.
    pub lookahead_min_m: f64,
    /// Look-ahead time; the look-ahead distance is `max(min, v · time)`, s.
    pub lookahead_time_s: f64,
    /// Whether a plan Z is followed as a full brake (its own deceleration or harder, the
    /// feedback never softening it; `phantasis_sim::controller`), or tracked like any plan.
    pub full_brake: bool,
}

impl Default for ControllerParams {
    fn default() -> Self {
        Self {
            k_speed: 1.5,
            k_position: 0.8,
            lookahead_min_m: 5.0,
            lookahead_time_s: 0.8,
            full_brake: true,
        }
    }
}

/// The phantom-injecting detector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorSettings {
    /// Sensor cycle, s.
    pub cycle_s: f64,
    /// Detection range from the ego's front bumper, m.
    pub range_m: f64,
    /// Half opening angle of the field of view, degrees.
    pub half_angle_deg: f64,
    /// True detection rates per cycle and source.
    pub rates: DetectorRates,
    /// Mean number of one-cycle clutter detections per cycle (Poisson).
    pub clutter_mean: f64,
    /// Standard deviation of the position noise per axis, m.
    pub pos_noise_m: f64,
    /// Standard deviation of the velocity noise per axis, m/s.
    pub vel_noise_mps: f64,
}

impl Default for SensorSettings {
    fn default() -> Self {
        Self {
            cycle_s: 0.1,
            range_m: 80.0,
            half_angle_deg: 60.0,
            rates: DetectorRates::default(),
            clutter_mean: 0.0,
            pos_noise_m: 0.3,
            vel_noise_mps: 0.5,
        }
    }
}

/// The motion model of a track's Kalman filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum MotionModel {
    /// An interacting multiple model of two constant-velocity filters, *steady*
    /// (`steady_accel_noise_mps2`) and *maneuvering* (`accel_noise_mps2`), switching with
    /// `mode_switch_p` per sensor cycle.
    #[default]
    Imm,
    /// One constant-velocity filter with `accel_noise_mps2`.
    Cv,
}

/// How a track's motion is carried over the planner's horizon.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum PredictionModel {
    /// Along-path and lateral speeds extrapolated only where they differ significantly from
    /// zero (`motion_z` standard deviations), the std from the track's covariance.
    #[default]
    Significant,
    /// Both speeds always extrapolated, the std growing with `max(σ_u, speed_std_mps) · t`.
    Extrapolate,
}

/// The tracker and its existence filter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackerSettings {
    /// Survival probability per cycle in the existence prediction.
    pub p_survive: f64,
    /// Birth prior of a new track's existence, before its first detection.
    pub birth_prior: f64,
    /// Existence below which a track is deleted.
    pub p_delete: f64,
    /// Mahalanobis gate (chi-square, 2 dof; 9.21 is 99 %).
    pub gate_chi2: f64,
    /// The rates the existence filter assumes; `None` means the sensor's true rates.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub assumed_rates: Option<DetectorRates>,
    /// The motion model of a track's filter.
    pub motion_model: MotionModel,
    /// Standard deviation of the white-acceleration process noise per axis of the
    /// maneuvering model (the only model under `motion_model = "cv"`), m/s². The default, 3,
    /// lets a track follow a vehicle braking at 8 m/s² inside its gate (with 1 a
    /// hard-braking lead leaves the gate and its track coasts on at the old speed).
    pub accel_noise_mps2: f64,
    /// Standard deviation of the white-acceleration process noise per axis of the steady
    /// model of the interacting multiple model, m/s².
    pub steady_accel_noise_mps2: f64,
    /// Probability per sensor cycle that a track switches between the steady and the
    /// maneuvering model (both ways).
    pub mode_switch_p: f64,
    /// How tracks are predicted over the planner's horizon.
    pub prediction: PredictionModel,
    /// Number of standard deviations by which a predicted speed must differ from zero to be
    /// extrapolated (`prediction = "significant"`).
    pub motion_z: f64,
    /// Floor of the standard deviation of a track's along-path speed in the growth of its
    /// predicted position std, m/s.
    pub speed_std_mps: f64,
    /// Number of standard deviations of a track's lateral position by which its predicted
    /// lateral offset may lie outside the lane and still count as present on the ego's
    /// path (0: the mean alone decides).
    pub presence_z: f64,
    /// M of the M-of-N publication rule: a track enters the planner's object list once it
    /// was detected in at least this many of its last `publish_cycles` sensor cycles.
    pub publish_hits: usize,
    /// N of the M-of-N publication rule, sensor cycles (at most 32).
    pub publish_cycles: usize,
    /// A published track is deleted only once it was also missed in each of its last this
    /// many sensor cycles (at most 32), besides its existence falling below `p_delete`; 0
    /// deletes by existence alone. Unpublished tracks are deleted by existence alone.
    pub delete_misses: usize,
}

impl TrackerSettings {
    /// The largest `publish_cycles`: the hit history of a track is one 32-bit word.
    pub const MAX_PUBLISH_CYCLES: usize = 32;
}

impl Default for TrackerSettings {
    fn default() -> Self {
        Self {
            p_survive: 0.99,
            birth_prior: 0.5,
            p_delete: 0.02,
            gate_chi2: 9.21,
            assumed_rates: None,
            motion_model: MotionModel::Imm,
            accel_noise_mps2: 3.0,
            steady_accel_noise_mps2: 0.3,
            mode_switch_p: 0.05,
            prediction: PredictionModel::Significant,
            motion_z: 3.0,
            speed_std_mps: 0.5,
            presence_z: 0.5,
            publish_hits: 2,
            publish_cycles: 3,
            delete_misses: 5,
        }
    }
}

/// An object's along-path speed over time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SpeedProfile {
    /// Standing still.
    Stopped,
    /// Constant speed, m/s.
    Constant {
        /// Speed, m/s.
        speed_mps: f64,
    },
    /// Constant speed until `at_s`, then braking at `decel_mps2` to standstill.
    Brake {
        /// Initial speed, m/s.
        speed_mps: f64,
        /// Time the braking starts, s.
        at_s: f64,
        /// Deceleration, m/s² (positive).
        decel_mps2: f64,
    },
}

/// An object's lateral offset over time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum LateralMotion {
    /// Keeps its lateral offset.
    Keep,
    /// Moves from its initial offset to `to_d_m` between `at_s` and `at_s + duration_s`
    /// (a lane change, or a pedestrian crossing the road), with a smooth (cosine) profile.
    Change {
        /// Start time, s.
        at_s: f64,
        /// Duration, s (> 0).
        duration_s: f64,
        /// Final lateral offset, m.
        to_d_m: f64,
    },
    /// Drives across the ego path, as a vehicle on a crossing lane: standing until `at_s`,
    /// then moving from its initial offset toward the path (toward `d = 0` and beyond) at
    /// `speed_mps`. With `decel_mps2 > 0` it yields: it brakes at `decel_mps2` so as to stand
    /// with its centre at `stop_d_m` (its stop line), braking at once when it is already
    /// closer than its braking distance. With `decel_mps2 = 0` it does not yield and crosses
    /// at constant speed (`stop_d_m` is then unused).
    Cross {
        /// Time it starts moving, s.
        at_s: f64,
        /// Its speed toward and across the path, m/s (> 0).
        speed_mps: f64,
        /// Lateral offset of its centre where it stands when it yields, m.
        stop_d_m: f64,
        /// Its braking deceleration when it yields, m/s² (0: it does not yield).
        decel_mps2: f64,
    },
}

/// A real object with scripted motion in the ego path's coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectScript {
    /// Object id (ground truth; never seen by the tracker).
    pub id: u32,
    /// Initial arc length of the object's centre along the ego path, m.
    pub s_m: f64,
    /// Initial lateral offset of its centre, m (positive left).
    pub d_m: f64,
    /// Body length, m.
    pub length_m: f64,
    /// Body width, m.
    pub width_m: f64,
    /// Along-path speed profile.
    pub speed: SpeedProfile,
    /// Lateral motion.
    pub lateral: LateralMotion,
    /// Time from which the object is in the world (before it, it is neither physical nor
    /// detectable: it pulls out of a driveway, steps out from behind a parked van), s.
    #[serde(default)]
    pub appear_s: f64,
}

/// A scripted place and time window where a ghost appears (a reflection, a shadow).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhantomSource {
    /// Source id.
    pub id: u32,
    /// Arc length of the ghost's centre along the ego path, m.
    pub s_m: f64,
    /// Lateral offset of its centre, m.
    pub d_m: f64,
    /// Apparent body length, m.
    pub length_m: f64,
    /// Apparent body width, m.
    pub width_m: f64,
    /// Apparent along-path speed, m/s.
    pub speed_mps: f64,
    /// Time the source becomes active, s.
    pub start_s: f64,
    /// How long it stays active, s.
    pub duration_s: f64,
}

/// The ego's state in the plane (rear-axle reference point).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EgoState {
    /// Rear-axle x, m.
    pub x: f64,
    /// Rear-axle y, m.
    pub y: f64,
    /// Heading, rad.
    pub yaw: f64,
    /// Speed, m/s (never negative).
    pub v: f64,
    /// Actual longitudinal acceleration, m/s².
    pub a: f64,
    /// Steering angle, rad.
    pub steer: f64,
}

/// A rectangle in the plane: centre, heading and size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OrientedBox {
    /// Centre x, m.
    pub x: f64,
    /// Centre y, m.
    pub y: f64,
    /// Heading of the length axis, rad.
    pub yaw: f64,
    /// Extent along the heading, m.
    pub length: f64,
    /// Extent across the heading, m.
    pub width: f64,
}

/// The ego reference path as the perception side sees it: a projection of plane points to
/// path coordinates. The simulator's reference path implements it; the tracker's prediction
/// uses it without depending on the simulator.
pub trait PathFrame {
    /// Projects the point (x, y), m, to (arc length s, lateral offset d positive left), m.
    fn to_path(&self, x: f64, y: f64) -> (f64, f64);
    /// Heading of the path's tangent at arc length `s`, rad.
    fn heading_at(&self, s: f64) -> f64;
    /// The point at arc length `s` and lateral offset `d`, m.
    fn to_plane(&self, s: f64, d: f64) -> (f64, f64);
}

/// The ego's reference path: where it starts (origin, heading +x) and how it bends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PathSpec {
    /// A straight road from the origin along +x.
    Straight {
        /// Length, m.
        length_m: f64,
    },
    /// A constant-curvature arc from the origin, initially heading +x.
    Arc {
        /// Signed curvature, 1/m (positive turns left).
        curvature_1pm: f64,
        /// Arc length, m.
        length_m: f64,
    },
    /// A polyline through the given (x, y) points, m.
    Polyline {
        /// At least two distinct points, m.
        points: Vec<[f64; 2]>,
    },
}

/// A box that blocks the sensor's line of sight (a building, a hedge, a parked truck): its
/// centre in the ego path's coordinates and its size, aligned with the path there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Occluder {
    /// Arc length of the centre along the ego path, m.
    pub s_m: f64,
    /// Lateral offset of the centre, m (positive left).
    pub d_m: f64,
    /// Extent along the path, m.
    pub length_m: f64,
    /// Extent across the path, m.
    pub width_m: f64,
}

/// The side of the ego path a crossing lane's traffic comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// From the left (positive lateral offsets), moving toward negative offsets.
    Left,
    /// From the right (negative lateral offsets), moving toward positive offsets.
    Right,
}

impl Side {
    /// The sign of the lateral offsets on this side: +1 left, -1 right.
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// A lane that crosses the ego path at right angles (the cross street of an intersection),
/// with traffic coming toward the ego path from one side. Its centre line is the path's
/// normal at `s_m`; the lane is the set of points `(s_m, side · r)` for distances `r >= 0`
/// from the ego path's centre line. Its *conflict zone* on the ego path is
/// `[s_m - width_m/2, s_m + width_m/2]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrossingLane {
    /// Lane id (hypothetical objects on it are named after it).
    pub id: u32,
    /// Arc length of the lane's centre line on the ego path, m.
    pub s_m: f64,
    /// Lane width, m; the conflict zone's extent along the ego path.
    pub width_m: f64,
    /// The side its traffic comes from.
    pub from: Side,
    /// Its speed limit: the speed of a hypothetical object on it, m/s.
    pub speed_limit_mps: f64,
}

impl CrossingLane {
    /// Start of the conflict zone on the ego path (arc length), m.
    pub fn zone_start_m(&self) -> f64 {
        self.s_m - 0.5 * self.width_m
    }

    /// End of the conflict zone on the ego path (arc length), m.
    pub fn zone_end_m(&self) -> f64 {
        self.s_m + 0.5 * self.width_m
    }
}

/// How a tracked vehicle on a crossing lane releases the lane's hypothetical object (it
/// stands between the ego and the hidden part of the lane and yields).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReleaseRule {
    /// Taş & Stiller 2018: its yield intention becomes clear by reducing its speed, a
    /// deceleration of at least `release_decel_mps2` over `release_window_s`, and it can stop
    /// before the ego lane at `b_comfort_mps2`.
    #[default]
    Deceleration,
    /// It can stop before the ego lane at `b_comfort_mps2`, whether it brakes or not (a
    /// capability only, kept for comparison).
    Capability,
}

/// Settings of the hypothetical objects at the border of the field of view and of their
/// release (Taş & Stiller 2018).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OcclusionSettings {
    /// Comfortable deceleration: a tracked vehicle that can stop before the conflict zone
    /// at it, `u²/(2 b_comfort) < distance`, can yield, m/s² (positive).
    pub b_comfort_mps2: f64,
    /// When a tracked vehicle on a crossing lane releases the lane.
    pub release: ReleaseRule,
    /// Window over which a tracked crossing vehicle's deceleration is observed for the
    /// release, s (long enough that the tracker's speed noise does not show as braking: over
    /// 0.5 s at 1 m/s², 26 of 200 cars that never brake did).
    pub release_window_s: f64,
    /// Deceleration over that window that shows a yield intention, m/s² (positive).
    pub release_decel_mps2: f64,
    /// Whether a hypothetical stopped vehicle stands at the end of the visible part of the
    /// ego's own path (behind a curve's occluder, a parked vehicle, the sensor's range).
    pub along_path: bool,
    /// Acceleration the ego is credited with when it checks whether it clears a conflict
    /// zone before a hypothetical object arrives, m/s² (positive).
    pub a_clear_mps2: f64,
    /// Time a vehicle that left the hidden part may stay untracked (missed detections and
    /// the tracker's confirmation); the hypothetical object stands that much travel closer
    /// than the visible border, s.
    pub detect_latency_s: f64,
    /// Step of the search for the visible border along a lane, m (then bisected to 1 cm).
    pub lane_step_m: f64,
    /// Body length of a hypothetical vehicle, m.
    pub length_m: f64,
}

impl Default for OcclusionSettings {
    fn default() -> Self {
        Self {
            b_comfort_mps2: 3.0,
            release: ReleaseRule::Deceleration,
            release_window_s: 1.0,
            release_decel_mps2: 1.0,
            along_path: false,
            a_clear_mps2: 1.0,
            detect_latency_s: 0.5,
            lane_step_m: 0.5,
            length_m: 4.5,
        }
    }
}

/// Settings of the intention estimate of a vehicle on a crossing lane and of the selection
/// rule between passing before it and yielding (Taş, Hauser & Stiller 2018).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IntentionSettings {
    /// Prior probability that a newly tracked crossing vehicle goes (does not yield).
    pub prior_go: f64,
    /// Window over which its deceleration is measured from the tracked speed, s.
    pub window_s: f64,
    /// Standard deviation of the measured deceleration, m/s².
    pub sigma_mps2: f64,
    /// Mean deceleration of a yielding driver that is braking, m/s² (positive).
    pub yield_decel_mps2: f64,
    /// Probability that a yielding driver is already braking in a window.
    pub p_braking_if_yield: f64,
    /// Entropy threshold of the selection rule, nats (at most ln 2).
    pub h_max_nats: f64,
}

impl Default for IntentionSettings {
    fn default() -> Self {
        Self {
            prior_go: 0.5,
            window_s: 0.5,
            sigma_mps2: 1.0,
            yield_decel_mps2: 2.0,
            p_braking_if_yield: 0.5,
            h_max_nats: 0.5,
        }
    }
}
