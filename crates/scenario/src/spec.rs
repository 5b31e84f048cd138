//! The tables of a scenario file as serde reads them, before validation.
//!
//! Where a model settings struct is exactly a table (`[controller]`, `[tracker]`,
//! `[planner]`, `[ego.vehicle]`, `[[objects]]`, `[[phantoms]]`) the model type is used as is;
//! the other tables have their own structs here because the file lays them out flat
//! (`sensor.tp` rather than `sensor.rates.tp`) or adds fields (`suspect.p_real`).

use phantasis_model::{
    CrossingLane, DetectorRates, IntentionSettings, LateralMotion, ObjectScript, Occluder,
    OcclusionSettings, PathSpec, PhantomSource, SensorSettings, SpeedProfile,
};
use serde::Deserialize;

/// `[episode]`: how long a run lasts and the dynamics step.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EpisodeSpec {
    /// Episode duration, s.
    pub duration_s: f64,
    /// Vehicle dynamics step, s.
    pub dt_s: f64,
}

impl Default for EpisodeSpec {
    fn default() -> Self {
        Self {
            duration_s: 12.0,
            dt_s: 0.01,
        }
    }
}

/// `[road]`: the reference path and the lane.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RoadSpec {
    /// Lane width, m.
    pub lane_width_m: f64,
    /// The ego's reference path.
    pub path: PathSpec,
}

impl Default for RoadSpec {
    fn default() -> Self {
        Self {
            lane_width_m: 3.5,
            path: PathSpec::Straight { length_m: 500.0 },
        }
    }
}

/// `[ego]`: the ego vehicle's speeds and, in `[ego.vehicle]`, its dimensions and limits.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EgoSpec {
    /// Desired speed, m/s; the planner's `v_ref`.
    pub desired_speed_mps: f64,
    /// Initial speed, m/s; the desired speed when omitted.
    pub initial_speed_mps: Option<f64>,
    /// Dimensions and actuator limits.
    pub vehicle: phantasis_model::VehicleParams,
}

impl Default for EgoSpec {
    fn default() -> Self {
        Self {
            desired_speed_mps: phantasis_model::PlannerParams::default().v_ref,
            initial_speed_mps: None,
            vehicle: phantasis_model::VehicleParams::default(),
        }
    }
}

/// `[sensor]`: [`SensorSettings`] with the detector rates laid out flat.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorSpec {
    /// Sensor cycle, s.
    pub cycle_s: f64,
    /// Detection range, m.
    pub range_m: f64,
    /// Half opening angle of the field of view, degrees.
    pub half_angle_deg: f64,
    /// True-positive rate per cycle.
    pub tp: f64,
    /// False-positive rate per cycle and active phantom source.
    pub fp: f64,
    /// True-negative rate; must equal `1 - fp` when given.
    pub tn: Option<f64>,
    /// False-negative rate; must equal `1 - tp` when given.
    #[serde(rename = "fn")]
    pub fn_: Option<f64>,
    /// Mean number of clutter detections per cycle (Poisson).
    pub clutter_mean: f64,
    /// Position noise per axis, m.
    pub pos_noise_m: f64,
    /// Velocity noise per axis, m/s.
    pub vel_noise_mps: f64,
}

impl Default for SensorSpec {
    fn default() -> Self {
        let s = SensorSettings::default();
        Self {
            cycle_s: s.cycle_s,
            range_m: s.range_m,
            half_angle_deg: s.half_angle_deg,
            tp: s.rates.tp,
            fp: s.rates.fp,
            tn: s.rates.tn,
            fn_: s.rates.fn_,
            clutter_mean: s.clutter_mean,
            pos_noise_m: s.pos_noise_m,
            vel_noise_mps: s.vel_noise_mps,
        }
    }
}

impl SensorSpec {
    /// The detector rates of this table.
    pub fn rates(&self) -> DetectorRates {
        DetectorRates {
            tp: self.tp,
            fp: self.fp,
            tn: self.tn,
            fn_: self.fn_,
        }
    }

    /// The model's settings.
    pub fn settings(&self) -> SensorSettings {
        SensorSettings {
            cycle_s: self.cycle_s,
            range_m: self.range_m,
            half_angle_deg: self.half_angle_deg,
            rates: self.rates(),
            clutter_mean: self.clutter_mean,
            pos_noise_m: self.pos_noise_m,
            vel_noise_mps: self.vel_noise_mps,
        }
    }
}

/// `[suspect]`: the scenario's one uncertain object.
///
/// Its script has the fields of an [`ObjectScript`]; `p_real` is the probability that it is
/// real in a run, and `ghost_duration_s` how long it is reported when it is a phantom.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuspectSpec {
    /// Id of the object (as a real object or as a phantom source).
    pub id: u32,
    /// Probability that the suspect is real in a run.
    pub p_real: f64,
    /// How long the phantom source is active when the suspect is a ghost, s.
    pub ghost_duration_s: f64,
    /// Initial arc length of its centre along the ego path, m.
    pub s_m: f64,
    /// Initial lateral offset of its centre, m (positive left).
    pub d_m: f64,
    /// Body length, m.
    pub length_m: f64,
    /// Body width, m.
    pub width_m: f64,
    /// Along-path speed profile (when real).
    pub speed: SpeedProfile,
    /// Lateral motion (when real).
    pub lateral: LateralMotion,
    /// Time from which it is in the world (real) or reported (ghost), s.
    #[serde(default)]
    pub appear_s: f64,
}

impl SuspectSpec {
    /// The suspect as a real object.
    pub fn to_object(&self) -> ObjectScript {
        ObjectScript {
            id: self.id,
            s_m: self.s_m,
            d_m: self.d_m,
            length_m: self.length_m,
            width_m: self.width_m,
            speed: self.speed.clone(),
            lateral: self.lateral.clone(),
            appear_s: self.appear_s,
        }
    }

    /// The suspect as a ghost: a phantom source where the real object would enter (`s_m`,
    /// `d_m`, its size), moving at the speed its profile has at `appear_s`, active from
    /// `appear_s` for `ghost_duration_s`.
    pub fn to_phantom(&self) -> PhantomSource {
        let speed_mps = match self.speed {
            SpeedProfile::Stopped => 0.0,
            SpeedProfile::Constant { speed_mps } => speed_mps,
            SpeedProfile::Brake {
                speed_mps,
                at_s,
                decel_mps2,
            } => {
                let slowed =
                    (speed_mps.abs() - decel_mps2 * (self.appear_s - at_s).max(0.0)).max(0.0);
                speed_mps.signum() * slowed
            }
        };
        PhantomSource {
            id: self.id,
            s_m: self.s_m,
            d_m: self.d_m,
            length_m: self.length_m,
            width_m: self.width_m,
            speed_mps,
            start_s: self.appear_s,
            duration_s: self.ghost_duration_s,
        }
    }
}

/// A whole scenario file after serde, before validation.
#[derive(Debug, Clone, PartialEq)]
pub struct FileSpec {
    /// Scenario name.
    pub name: String,
    /// Free-text description.
    pub description: String,
    /// `[episode]`.
    pub episode: EpisodeSpec,
    /// `[road]`.
    pub road: RoadSpec,
    /// `[ego]`.
    pub ego: EgoSpec,
    /// `[controller]`.
    pub controller: phantasis_model::ControllerParams,
    /// `[sensor]`.
    pub sensor: SensorSpec,
    /// `[tracker]`.
    pub tracker: phantasis_model::TrackerSettings,
    /// `[planner]`.
    pub planner: phantasis_model::PlannerParams,
    /// `[[objects]]`.
    pub objects: Vec<ObjectScript>,
    /// `[[phantoms]]`.
    pub phantoms: Vec<PhantomSource>,
    /// `[suspect]`.
    pub suspect: SuspectSpec,
    /// `[[occluders]]`.
    pub occluders: Vec<Occluder>,
    /// `[[crossings]]`.
    pub crossings: Vec<CrossingLane>,
    /// `[occlusion]`.
    pub occlusion: OcclusionSettings,
    /// `[intention]`: present when crossing vehicles' intentions are estimated.
    pub intention: Option<IntentionSettings>,
    /// Whether the file writes `planner.v_ref` (it must then equal the desired speed).
    pub v_ref_given: bool,
}

impl FileSpec {
    /// The file a parse falls back to for a table that failed, so that the other tables can
    /// still be checked.
    pub fn placeholder() -> Self {
        Self {
            name: String::new(),
            description: String::new(),
            episode: EpisodeSpec::default(),
            road: RoadSpec::default(),
            ego: EgoSpec::default(),
            controller: Default::default(),
            sensor: SensorSpec::default(),
            tracker: Default::default(),
            planner: Default::default(),
            objects: Vec::new(),
            phantoms: Vec::new(),
            suspect: SuspectSpec {
                id: 0,
                p_real: 0.5,
                ghost_duration_s: 1.0,
                s_m: 0.0,
                d_m: 0.0,
                length_m: 1.0,
                width_m: 1.0,
                speed: SpeedProfile::Stopped,
                lateral: LateralMotion::Keep,
                appear_s: 0.0,
            },
            occluders: Vec::new(),
            crossings: Vec::new(),
            occlusion: OcclusionSettings::default(),
            intention: None,
            v_ref_given: false,
        }
    }
}
