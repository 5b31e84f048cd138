//! Scenario files of phantasis: the TOML format, its validation and its randomized draws.
//!
//! A scenario file (`scenarios/*.toml`) describes one traffic situation around one
//! *suspect*: an object that the detector reports and that is real in some runs and a
//! phantom in others. [`Scenario::load`] reads and validates a file once; every run then
//! asks for an [`Instance`], either [`Scenario::nominal`] (the numbers as written) or
//! [`Scenario::draw`] (the `[random]` numbers drawn from a seeded RNG, and the suspect drawn
//! real with probability `p_real`). An instance is plain data: the settings of every stage,
//! the real objects and the phantom sources, and the time grid in integer microseconds.
//!
//! # Key design decision: validate the whole support, once
//!
//! A Monte Carlo run must never meet an invalid instance halfway through a sweep. So a file
//! is checked as a whole when it is loaded, and a `[random]` entry is checked over *every*
//! value its distribution can produce: a uniform's `[min, max]`, a normal's clip bounds,
//! both outcomes of a bernoulli, every value of a choice. Checks between two numbers
//! (`ego.initial_speed_mps <= planner.v_max`) compare whole intervals. Numbers that must
//! satisfy an equality or a divisibility (the time grid, `tn`/`fn`, `planner.v_ref`, ids,
//! polyline points) cannot be drawn at all. Hence [`Scenario::draw`] is infallible. One registry walks every
//! number of the file with its range and whether it may be drawn; range checks, `[random]`
//! key lookup, support checks and applying a draw all go through it, so a field's rule is
//! written once.
//!
//! Every problem of a file is reported, not only the first, each on one line naming the
//! file, the line and column of the field's key, and the dotted field path:
//!
//! ```text
//! scenarios/x.toml:14:1: sensor.tp = 1.3 is outside [0, 1]
//! ```
//!
//! The text is parsed once into a spanned `toml_edit` document; each top-level table is
//! deserialized by serde (`deny_unknown_fields`) on its own, so a table with an unknown field
//! or a wrong type is reported while the others are still checked.
//!
//! # The format
//!
//! Every table except `name` and `[suspect]` may be omitted; every field with a default
//! (in brackets) may be omitted. Units are in the field names.
//!
//! | table | fields |
//! |---|---|
//! | top level | `name` (letters, digits, `_`, `-`; seeds runs), `description` (free text) |
//! | `[episode]` | `duration_s` [12], `dt_s` [0.01] |
//! | `[road]` | `lane_width_m` [3.5], `path` = `{ kind = "straight", length_m }` [500 m] or `{ kind = "arc", curvature_1pm, length_m }` or `{ kind = "polyline", points = [[x, y], ...] }` |
//! | `[ego]` | `desired_speed_mps` [13.9] (the planner's `v_ref`), `initial_speed_mps` [= desired] |
//! | `[ego.vehicle]` | `wheelbase_m` [2.7], `length_m` [4.5], `width_m` [1.8], `rear_axle_to_front_m` [3.6], `accel_lag_s` [0.2], `accel_min_mps2` [-9], `accel_max_mps2` [3], `steer_max_rad` [0.6], `steer_rate_max_radps` [0.4] |
//! | `[controller]` | `k_speed` [1.5], `k_position` [0.8], `lookahead_min_m` [5], `lookahead_time_s` [0.8], `full_brake` [true] (a plan Z is followed as a full brake: its deceleration or harder, see `phantasis_sim::controller`; false: tracked like any plan) |
//! | `[sensor]` | `cycle_s` [0.1], `range_m` [80], `half_angle_deg` [60], `tp` [0.9], `fp` [0.6], `tn`, `fn` (optional; must equal `1 - fp`, `1 - tp`), `clutter_mean` [0], `pos_noise_m` [0.3], `vel_noise_mps` [0.5] |
//! | `[tracker]` | `p_survive` [0.99], `birth_prior` [0.5], `p_delete` [0.02], `gate_chi2` [9.21]; the motion filter: `motion_model` = `"imm"` (two constant-velocity models, steady and maneuvering) / `"cv"` (one) [`"imm"`], `accel_noise_mps2` [3] (the maneuvering model's, the only one under `"cv"`), `steady_accel_noise_mps2` [0.3] (at most `accel_noise_mps2` under `"imm"`), `mode_switch_p` [0.05] (per sensor cycle, in (0, 1)); the prediction: `prediction` = `"significant"` / `"extrapolate"` [`"significant"`], `motion_z` [3], `speed_std_mps` [0.5], `presence_z` [0.5] (lateral position stds by which a track may lie outside the lane and still be present on the path; 0: its mean alone); the publication rule: `publish_hits` M [2] of `publish_cycles` N [3] (`1 <= M <= N <= 32`; see `phantasis_sensor::publish`); `delete_misses` [5] (a published track is deleted only after that many missed cycles in a row, besides existence below `p_delete`; 0: existence alone; at most 32); `[tracker.assumed_rates]` `tp`, `fp`, `tn`, `fn` (the rates the existence filter assumes; default: the sensor's) |
//! | `[planner]` | `planner.md`'s `params`: `ts`, `n`, `pin`, `v_max`, `a_min`, `a_max`, `w_v`, `w_a`, `w_j`, `d0`, `time_gap`, `t_react`, `b_safe`, `b_z`, `b_comfort`, `b_obj`, `truncation_k`, `p_confirm`, `p_release`, `weighting`, `risk_weight`, `d_comfort`, `trust_region`, `risk_iterations`, `j_z`, `reinit_tolerance`, `noise_tol`, `standstill_hold` (bool), `b_hypothetical` (optional; the reserve of hypothetical objects, default `b_safe`), `conflict_margin`; `v_ref` comes from `ego.desired_speed_mps` (written here it must agree) |
//! | `[[objects]]` | real objects: `id`, `s_m`, `d_m`, `length_m`, `width_m`, `speed` = `{ kind = "stopped" }` / `{ kind = "constant", speed_mps }` / `{ kind = "brake", speed_mps, at_s, decel_mps2 }` (a negative speed is oncoming; `at_s` is absolute time), `lateral` = `{ kind = "keep" }` / `{ kind = "change", at_s, duration_s, to_d_m }` / `{ kind = "cross", at_s, speed_mps, stop_d_m, decel_mps2 }` (a vehicle on a crossing lane driving toward and across the path; it yields at `stop_d_m` when `decel_mps2 > 0`, drives on when it is 0), `appear_s` [0] |
//! | `[[phantoms]]` | phantom sources: `id`, `s_m`, `d_m`, `length_m`, `width_m`, `speed_mps`, `start_s`, `duration_s` |
//! | `[suspect]` | the uncertain object: `id`, `p_real`, `ghost_duration_s`, and the fields of an object (`s_m`, `d_m`, `length_m`, `width_m`, `speed`, `lateral`, `appear_s`) |
//! | `[[occluders]]` | boxes that block the sensor's line of sight (buildings, hedges), aligned with the path: `s_m`, `d_m` (centre), `length_m`, `width_m` |
//! | `[[crossings]]` | lanes that cross the ego path at right angles: `id`, `s_m` (the lane's centre line on the ego path), `width_m` (the conflict zone is `s_m ± width_m/2`), `from` = `"left"` / `"right"` (where its traffic comes from), `speed_limit_mps` |
//! | `[occlusion]` | hypothetical objects on hidden crossing lanes and along the ego path: `b_comfort_mps2` [3], `release` = `"deceleration"` (the paper's rule, the default: the car has braked and can stop) / `"capability"` (it can stop), `release_window_s` \[1\], `release_decel_mps2` \[1\], `along_path` [false] (a hypothetical stopped vehicle at the end of the visible path), `a_clear_mps2` [1], `detect_latency_s` [0.5], `lane_step_m` [0.5], `length_m` [4.5] (see `phantasis_sensor::hypothetical`) |
//! | `[intention]` | present to estimate crossing vehicles' intentions and plan with the selection rule at the crossing conflict (see `phantasis_sensor::intention`, `phantasis_planner::postpones`): `prior_go` [0.5], `window_s` [0.5], `sigma_mps2` [1], `yield_decel_mps2` [2], `p_braking_if_yield` [0.5], `h_max_nats` [0.5] |
//! | `[random]` | `"<field path>" = <distribution>` |
//!
//! Positions are in the ego path's coordinates: arc length `s_m` of the object's centre
//! (the ego's rear axle starts at s = 0, its front bumper at `rear_axle_to_front_m`) and
//! lateral offset `d_m`, positive to the left.
//!
//! **The suspect.** In a run it is drawn real with probability `p_real` (after the `[random]`
//! draws, so `p_real` may itself be drawn). Real, it is one more [`ObjectScript`] with its
//! script. A ghost, it is one more [`PhantomSource`] at its initial place (`s_m`, `d_m`,
//! size), moving at the speed its `speed` profile has at `appear_s`, active from `appear_s`
//! for `ghost_duration_s`; its lateral motion does not apply. [`Scenario::nominal`] takes it real
//! when `p_real >= 0.5`.
//!
//! **`[random]`.** Each key is the dotted path of a number of the file
//! (`"suspect.s_m"`, `"objects[0].speed.at_s"`, `"sensor.clutter_mean"`; a field left to its
//! default counts), written quoted, dotted or as a sub-table. Distributions:
//! `{ dist = "uniform", min, max }` (min <= max), `{ dist = "normal", mean, std, min, max }`
//! (clip bounds required, sampled by rejection, at least 0.1 % of the mass inside),
//! `{ dist = "bernoulli", p }` (draws 0 or 1), `{ dist = "choice", values = [...] }`
//! (uniform over a non-empty list; the only draw for whole numbers besides bernoulli). The
//! draws happen in the sorted order of the keys, so an instance depends only on the file and
//! the RNG's seed.
//!
//! **Overrides.** [`Scenario::load_with`] and [`Scenario::parse_with`] take [`Overrides`]
//! (the command line's `--set PATH=VALUE`, a sweep's cells): each value is written into the
//! parsed document at its path (any field, `[random]` entries and whole tables included;
//! see the `overrides` module), and the effective document is validated as a file is. A
//! problem of an overridden field is named by its override, any other keeps its place in
//! the file. An override of a field `[random]` draws fixes it, and its draw is made and
//! discarded, so the other draws of a run do not move. The effective text ends with a
//! comment naming every override; it is what [`Scenario::source_text`] returns and
//! [`Scenario::content_hash`] hashes.
//!
//! **Time.** `dt_s`, `sensor.cycle_s` and `planner.ts` are whole microseconds; `dt` divides
//! the cycle, the cycle divides the replanning period `pin · ts`, the duration is a whole
//! number of replanning periods, and `n >= 2·pin + 4`.
//!
//! **Checks between fields**, besides the time grid and the rates: `planner.v_ref` equals
//! `ego.desired_speed_mps` when written; the initial and desired speeds are at most
//! `planner.v_max`; `tracker.publish_hits <= tracker.publish_cycles`;
//! `tracker.steady_accel_noise_mps2 <= tracker.accel_noise_mps2` under `motion_model = "imm"`;
//! the rates the existence filter uses (`[tracker.assumed_rates]`, else the sensor's) are
//! not `tp = fp = 0` nor `tp = fp = 1` (no detection, or no miss, could move it);
//! `wheelbase_m <= rear_axle_to_front_m <= length_m`; the planner asks for
//! no more than the vehicle can do (`a_min >= accel_min_mps2`, `a_max <= accel_max_mps2`,
//! `b_safe <= -accel_min_mps2`); the road is at least `v_max · duration_s` long; a polyline
//! has two or more points and no repeated consecutive point; ids are unique over objects,
//! phantoms and the suspect.
//!
//! **What a run needs** (the `geometry` module), so that `validate` refuses what every run
//! would: an arc turns less than a full circle; the path's curvature (an arc's, a polyline
//! vertex's) is at most `tan(steer_max_rad) / wheelbase_m`; a polyline turns by less than
//! 90° at each point (no cusp); no real object present at t = 0 overlaps the ego's box.
//!
//! **The budget** (the `limits` module, from `phantasis_model::limits`): the vehicle steps
//! and object steps of an episode, the number of objects, phantoms, occluders, crossings and
//! polyline points, the magnitude of positions and speeds, the planner's `ts` and `n`.
//!
//! **Shapes** (the `shape` module): tables are written with their field names; an array
//! where a table or a value is expected (`episode = [2.0, 0.01]`) is refused.

mod check;
mod error;
mod fields;
mod geometry;
mod limits;
mod locate;
mod numbers;
mod overrides;
mod parse;
mod random;
mod shape;
mod spec;

use std::path::Path;

use phantasis_model::time::{secs_to_micros, Micros};
use phantasis_model::{
    ControllerParams, CrossingLane, IntentionSettings, ObjectScript, Occluder, OcclusionSettings,
    PathSpec, PhantomSource, PlannerParams, SensorSettings, TrackerSettings, VehicleParams,
};
use rand::Rng;
use serde::Serialize;

pub use error::{Problem, ScenarioError};
pub use overrides::{canonical_path, paths_overlap, set_flags, split_list, Override, Overrides};
pub use random::{Distribution, MIN_NORMAL_MASS};

use crate::random::Sampler;
use crate::spec::FileSpec;

/// A validated scenario file (with its overrides), ready to produce instances.
#[derive(Debug, Clone)]
pub struct Scenario {
    origin: String,
    written: String,
    text: String,
    overrides: Overrides,
    file: FileSpec,
    random: Vec<(String, Distribution)>,
    samplers: Vec<Sampler>,
    draws: Vec<Draw>,
}

/// What one `[random]` entry does in a run.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Draw {
    /// Its draw is the field's value.
    Drawn,
    /// An override fixed the field (to this value; `None` when the field is gone): the draw
    /// is made and discarded, so the other draws of the run stay as they are.
    Fixed(Option<f64>),
}

/// Ground truth about the run's suspect object.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SuspectInfo {
    /// Its id (among `objects` when real, among `phantoms` when a ghost).
    pub id: u32,
    /// Whether it is real in this instance.
    pub real: bool,
    /// The probability with which it was drawn real.
    pub p_real: f64,
}

/// The time grid of an instance, in integer microseconds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Timing {
    /// Vehicle dynamics step, µs.
    pub dt_us: Micros,
    /// Sensor cycle, µs (a multiple of `dt_us`).
    pub sensor_cycle_us: Micros,
    /// Replanning period `pin · ts`, µs (a multiple of `sensor_cycle_us`).
    pub replan_us: Micros,
    /// Episode duration, µs (a multiple of `replan_us`).
    pub duration_us: Micros,
}

/// One concrete world to run: every number fixed, the suspect real or a ghost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Instance {
    /// Scenario name.
    pub name: String,
    /// The ego's reference path.
    pub path: PathSpec,
    /// Lane width, m.
    pub lane_width_m: f64,
    /// Ego speed at t = 0, m/s.
    pub initial_speed_mps: f64,
    /// Ego desired speed, m/s (equal to `planner.v_ref`).
    pub desired_speed_mps: f64,
    /// Ego dimensions and actuator limits.
    pub vehicle: VehicleParams,
    /// Controller gains.
    pub controller: ControllerParams,
    /// The detector's settings and true rates.
    pub sensor: SensorSettings,
    /// The tracker's settings.
    pub tracker: TrackerSettings,
    /// The planner's parameters, `v_ref` filled from the desired speed.
    pub planner: PlannerParams,
    /// Real objects; the suspect last when it is real.
    pub objects: Vec<ObjectScript>,
    /// Phantom sources; the suspect last when it is a ghost.
    pub phantoms: Vec<PhantomSource>,
    /// The suspect's ground truth.
    pub suspect: SuspectInfo,
    /// The time grid.
    pub timing: Timing,
    /// Boxes that block the sensor's line of sight (`[[occluders]]`).
    pub occluders: Vec<Occluder>,
    /// Lanes that cross the ego path (`[[crossings]]`).
    pub crossings: Vec<CrossingLane>,
    /// Settings of hypothetical objects on hidden crossing lanes (`[occlusion]`).
    pub occlusion: OcclusionSettings,
    /// Intention estimate of crossing vehicles and the selection rule (`[intention]`;
    /// `None`: a crossing vehicle is an ordinary track).
    pub intention: Option<IntentionSettings>,
    /// The `[random]` draws of this instance, `(field path, value)` sorted by path (a field
    /// an override fixed with its fixed value); empty for the nominal instance.
    pub drawn: Vec<(String, f64)>,
}

impl Scenario {
    /// Reads and validates a scenario file. The path is named in every problem as given.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        Self::load_with(path, &Overrides::none())
    }

    /// Reads a scenario file, applies `overrides` and validates the result (see
    /// [`Scenario::parse_with`]).
    pub fn load_with(path: &Path, overrides: &Overrides) -> Result<Scenario, ScenarioError> {
        let origin = path.display().to_string();
        let bytes = std::fs::read(path)
            .map_err(|e| ScenarioError::whole_file(&origin, format!("cannot be read: {e}")))?;
        if bytes.contains(&0) {
            let message = "is not a text file (it contains NUL bytes)".to_string();
            return Err(ScenarioError::whole_file(&origin, message));
        }
        let text = String::from_utf8(bytes).map_err(|e| {
            let at = e.utf8_error().valid_up_to();
            ScenarioError::whole_file(
                &origin,
                format!("is not UTF-8 text (invalid byte at offset {at})"),
            )
        })?;
        Self::parse_with(&text, &origin, overrides)
    }

    /// Parses and validates the text of a scenario file; `origin` names it in problems.
    pub fn parse(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
        Self::parse_with(text, origin, &Overrides::none())
    }

    /// Parses and validates the text of a scenario file with `overrides` applied: the file
    /// is checked as written, then each override is written into the parsed document and
    /// the effective document is checked as a whole file is. A problem of an overridden
    /// field is named by its override (`--set sensor.tp=1.3: sensor.tp = 1.3 is outside
    /// [0, 1]`); a problem of another field that only the overrides cause keeps its place in
    /// the file and names the overrides (`... (with --set planner.v_max=5)`).
    ///
    /// An override of a field that `[random]` draws fixes the field: the draw is still made
    /// (and discarded), so every other draw of a run stays the one it is without the
    /// override, and the run's records show the fixed value as its draw.
    pub fn parse_with(
        text: &str,
        origin: &str,
        overrides: &Overrides,
    ) -> Result<Scenario, ScenarioError> {
        let written = Self::parse_effective(text, origin, &[])?;
        if overrides.is_empty() {
            return Ok(written);
        }
        let effective = overrides.apply(text).map_err(|problems| ScenarioError {
            problems: problems
                .into_iter()
                .map(|(o, message)| Problem {
                    file: o.label().to_string(),
                    line: None,
                    col: None,
                    field: String::new(),
                    message,
                })
                .collect(),
        })?;
        let pinned: Vec<String> = written
            .random
            .iter()
            .map(|(key, _)| key.clone())
            .filter(|key| {
                overrides.iter().any(|o| {
                    key.strip_prefix(o.path())
                        .is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
                })
            })
            .collect();
        let mut scenario = Self::parse_effective(&effective, origin, &pinned)
            .map_err(|e| overrides::relabel(e, text, overrides))?;
        scenario.written = text.to_string();
        scenario.overrides = overrides.clone();
        Ok(scenario)
    }

    /// The scenario of the same file with `more` overrides besides its own.
    pub fn with(&self, more: &[Override]) -> Result<Scenario, ScenarioError> {
        let all = self
            .overrides
            .with(more)
            .map_err(|p| ScenarioError { problems: vec![p] })?;
        Self::parse_with(&self.written, &self.origin, &all)
    }

    /// Parses and validates `text`, the effective text of a file; the `[random]` entries of
    /// `pinned` draw fields an override fixed.
    fn parse_effective(
        text: &str,
        origin: &str,
        pinned: &[String],
    ) -> Result<Scenario, ScenarioError> {
        let doc = toml_edit::ImDocument::parse(text.to_string()).map_err(|e| {
            let (line, col) = locate::line_col(text, e.span().map_or(0, |s| s.start));
            let message = e.message().trim().replace('\n', "; ");
            ScenarioError {
                problems: vec![Problem {
                    file: origin.to_string(),
                    line: Some(line),
                    col: Some(col),
                    field: String::new(),
                    message: format!("is not valid TOML: {message}"),
                }],
            }
        })?;
        let loc = locate::Locator::new(text, &doc);
        let mut report = parse::Report {
            origin,
            loc: &loc,
            failed: Default::default(),
            problems: Vec::new(),
        };
        shape::check_shapes(&doc, &mut report);
        let file = parse::read_tables(&doc, &mut report);
        let entries = parse::read_random(&doc, &mut report);
        check::check_file(&file, &entries, pinned, &mut report);

        let mut random = Vec::new();
        let mut samplers = Vec::new();
        let mut draws = Vec::new();
        for entry in entries {
            if let Some(dist) = entry.dist {
                draws.push(if pinned.contains(&entry.key) {
                    Draw::Fixed(fields::lookup(&file, &entry.key).and_then(|(_, v)| v))
                } else {
                    Draw::Drawn
                });
                match Sampler::new(&dist) {
                    Some(s) => samplers.push(s),
                    // Already reported as the distribution's own problem.
                    None if dist.own_problem().is_some() => {}
                    None => {
                        let shown = format!("random.\"{}\"", entry.key);
                        report.push_at(
                            entry.position,
                            &shown,
                            format!("= {dist} cannot be sampled"),
                        );
                    }
                }
                random.push((entry.key, dist));
            }
        }
        let mut problems = report.problems;
        if !problems.is_empty() {
            problems.sort_by_key(|p| (p.line.unwrap_or(usize::MAX), p.col.unwrap_or(usize::MAX)));
            return Err(ScenarioError { problems });
        }
        Ok(Scenario {
            origin: origin.to_string(),
            written: text.to_string(),
            text: text.to_string(),
            overrides: Overrides::none(),
            file,
            random,
            samplers,
            draws,
        })
    }

    /// The scenario's name (its `name` field).
    pub fn name(&self) -> &str {
        &self.file.name
    }

    /// The scenario's free-text description.
    pub fn description(&self) -> &str {
        &self.file.description
    }

    /// The file as the caller named it.
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// The effective text: the file as written, or with its overrides applied and named in
    /// a closing comment.
    pub fn source_text(&self) -> &str {
        &self.text
    }

    /// The overrides applied to the file (none for a file as written).
    pub fn overrides(&self) -> &Overrides {
        &self.overrides
    }

    /// A stable hash of the effective text's bytes (the file's, when nothing is
    /// overridden): 64-bit FNV-1a, 16 lowercase hex digits.
    pub fn content_hash(&self) -> String {
        format!("{:016x}", fnv1a64(self.text.as_bytes()))
    }

    /// The `[random]` entries, sorted by field path (the order of the draws).
    pub fn random(&self) -> &[(String, Distribution)] {
        &self.random
    }

    /// The probability that the suspect is real, as written (before any draw of it).
    pub fn p_real(&self) -> f64 {
        self.file.suspect.p_real
    }

    /// The instance with every number as written and the suspect real when `p_real >= 0.5`.
    pub fn nominal(&self) -> Instance {
        let real = self.file.suspect.p_real >= 0.5;
        build(&self.file, real, Vec::new())
    }

    /// A random instance: the `[random]` numbers drawn in key order, then the suspect drawn
    /// real with probability `p_real`. The same RNG state gives the same instance. A field an
    /// override fixed keeps its value (its draw is discarded) and is listed with it.
    pub fn draw<R: Rng + ?Sized>(&self, rng: &mut R) -> Instance {
        let mut file = self.file.clone();
        let mut drawn = Vec::with_capacity(self.random.len());
        for (((key, _), sampler), draw) in self.random.iter().zip(&self.samplers).zip(&self.draws) {
            let value = sampler.sample(rng);
            match draw {
                Draw::Drawn => {
                    fields::assign(&mut file, key, value);
                    drawn.push((key.clone(), value));
                }
                Draw::Fixed(Some(fixed)) => drawn.push((key.clone(), *fixed)),
                Draw::Fixed(None) => {}
            }
        }
        let real = rng.random::<f64>() < file.suspect.p_real;
        build(&file, real, drawn)
    }
}

fn build(file: &FileSpec, real: bool, drawn: Vec<(String, f64)>) -> Instance {
    let desired = file.ego.desired_speed_mps;
    let mut planner = file.planner.clone();
    planner.v_ref = desired;
    let mut objects = file.objects.clone();
    let mut phantoms = file.phantoms.clone();
    if real {
        objects.push(file.suspect.to_object());
    } else {
        phantoms.push(file.suspect.to_phantom());
    }
    let ts_us = secs_to_micros(planner.ts);
    Instance {
        name: file.name.clone(),
        path: file.road.path.clone(),
        lane_width_m: file.road.lane_width_m,
        initial_speed_mps: file.ego.initial_speed_mps.unwrap_or(desired),
        desired_speed_mps: desired,
        vehicle: file.ego.vehicle.clone(),
        controller: file.controller.clone(),
        sensor: file.sensor.settings(),
        tracker: file.tracker.clone(),
        planner,
        objects,
        phantoms,
        suspect: SuspectInfo {
            id: file.suspect.id,
            real,
            p_real: file.suspect.p_real,
        },
        timing: Timing {
            dt_us: secs_to_micros(file.episode.dt_s),
            sensor_cycle_us: secs_to_micros(file.sensor.cycle_s),
            replan_us: ts_us * file.planner.pin as Micros,
            duration_us: secs_to_micros(file.episode.duration_s),
        },
        occluders: file.occluders.clone(),
        crossings: file.crossings.clone(),
        occlusion: file.occlusion.clone(),
        intention: file.intention.clone(),
        drawn,
    }
}

/// 64-bit FNV-1a.
fn fnv1a64(bytes: &[u8]) -> u64 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    bytes
        .iter()
        .fold(OFFSET, |h, b| (h ^ u64::from(*b)).wrapping_mul(PRIME))
}

/// The outcome of checking several files, as `phantasis validate` reports it.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Validation {
    /// One line per valid file, for standard output: `<path>: ok`.
    pub ok: Vec<String>,
    /// Every problem of every invalid file, for standard error.
    pub problems: Vec<Problem>,
}

impl Validation {
    /// The process exit status: 0 when every file is valid, 2 otherwise.
    pub fn exit_code(&self) -> u8 {
        if self.problems.is_empty() {
            0
        } else {
            2
        }
    }
}

/// Loads and validates each file, in order.
pub fn validate_files<P: AsRef<Path>>(paths: &[P]) -> Validation {
    let mut out = Validation::default();
    for path in paths {
        let path = path.as_ref();
        match Scenario::load(path) {
            Ok(_) => out.ok.push(format!("{}: ok", path.display())),
            Err(e) => out.problems.extend(e.problems),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_reference_vectors() {
        // Test vectors of the FNV reference (Fowler, Noll, Vo).
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x85944171f73967e8);
    }
}
