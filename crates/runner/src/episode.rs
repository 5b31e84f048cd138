//! One closed-loop episode: the one visible loop of the project.
//!
//! ```text
//! for every dt (integer µs):
//!     every sensor cycle:      detect (per-cycle sensor stream; occluders hide), track;
//!                              crossing tracks' intention and braking, the visible path's end
//!     every replanning period: plan k from the object list at t0 = k·P·ts
//!                              (tracks, a hypothetical object per hidden crossing lane and at
//!                              the end of the visible path, the crossing conflict),
//!                              active on (t0 + P·ts, t0 + 2P·ts],
//!                              pinned to plan k-1's points P..2P (rebuilt from the measured
//!                              state when the ego deviates by more than the tolerance)
//!     controller follows the active plan; vehicle steps; collision check
//! ```
//!
//! The loop yields frames; metrics are computed from them afterwards (`metrics`). The
//! planner consumes no randomness, so plans A, B and C on one seed see the same world and the
//! same detector draws.

use phantasis_model::time::{micros_to_secs, secs_to_micros};
use phantasis_model::trig::sin_cos;
use phantasis_model::{
    EgoState, Micros, ObjectScript, OrientedBox, Origin, PhantomSource, PlanRequest, PlannerParams,
    Policy, SensorPose, Track, TruthObject,
};
use phantasis_planner::{initial_pins, SolvePath, Workspace};
use phantasis_scenario::Instance;
use phantasis_sensor::{
    hypothetical_objects, lane_state, nearest_conflict, path_sight_end, predict_objects,
    ConflictScene, Detector, EgoOnPath, IntentionFilter, Scene, SightHistory, Tracker,
    YieldEvidence,
};
use phantasis_sim::{
    boxes_overlap, ego_box, front_bumper, front_s, object_plane_state, phantom_plane_state,
    ConstantSpeedReference, Controller, PlanReference, ReferencePath,
};

use crate::error::RunError;
use crate::frame::{Collision, Episode, Frame, ObjectFrame, PlanRecord, SensorRecord};
use crate::seeds::{rng, Stream};

/// Who drives the ego.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Driver {
    /// No planner: the ego holds its desired speed (the `sim` and `sense` commands).
    Free,
    /// The planner with this policy, in closed loop.
    Planner(Policy),
}

/// The reference the controller follows, and from when.
struct Active {
    from_us: Micros,
    reference: PlanReference,
    /// The full deceleration (m/s²) of an emergency plan ([`emergency`]): the reference is
    /// followed as an emergency brake (`phantasis_sim::controller`'s full brake); `None`:
    /// tracked.
    full_brake_mps2: Option<f64>,
}

/// Whether a plan is an emergency stop, followed as a full brake: plan Z, or a hold whose
/// pins stand inside an object's bound by more than `noise_tol` (`standstill_hold`: the
/// ego stopped closer than `d0` allows, where the plan used to be plan Z; a hold within the
/// noise is tracked like any plan).
fn emergency(record: &PlanRecord, params: &PlannerParams) -> bool {
    record.result.policy == Policy::Z
        || (record.solve.path == SolvePath::Hold && record.result.relaxed_m > params.noise_tol)
}

/// Runs one episode of `instance` with `driver`; the sensor's draws come from `seed`.
/// `workspace` is the planner's reusable scratch (it only caches).
pub fn episode(
    instance: &Instance,
    driver: Driver,
    seed: u64,
    workspace: &mut Workspace,
) -> Result<Episode, RunError> {
    let path = ReferencePath::new(&instance.path)?;
    // The episode's plans depend on this episode alone.
    workspace.forget_working_sets();
    let vehicle = &instance.vehicle;
    let timing = instance.timing;
    let params = &instance.planner;
    let controller = Controller::new(instance.controller.clone(), vehicle.clone())?;
    let occluders = instance
        .occluders
        .iter()
        .map(|o| occluder_box(o, &path))
        .collect();
    let detector = Detector::new(&instance.sensor)?.with_occluders(occluders)?;
    let mut tracker = Tracker::new(&instance.tracker, &instance.sensor)?;
    let mut intentions = instance
        .intention
        .as_ref()
        .map(IntentionFilter::new)
        .transpose()?;
    let mut evidence = YieldEvidence::new(&instance.occlusion)?;
    let mut sight = instance
        .occlusion
        .along_path
        .then(|| SightHistory::new(secs_to_micros(instance.occlusion.detect_latency_s)));
    let dt_s = micros_to_secs(timing.dt_us);

    let mut ego = initial_state(instance, &path);
    let free_reference = ConstantSpeedReference {
        t0_s: 0.0,
        s0_m: 0.0,
        v_mps: instance.desired_speed_mps,
    };
    let mut pending: Vec<Active> = Vec::new();
    let mut active: Option<Active> = None;
    let mut last_plan: Option<Vec<f64>> = None;

    let mut frames = Vec::with_capacity((timing.duration_us / timing.dt_us + 1) as usize);
    let mut sensor_records = Vec::new();
    let mut plans = Vec::new();
    let mut collision = None;

    let mut t_us: Micros = 0;
    loop {
        let t_s = micros_to_secs(t_us);
        let ego_s = front_s(&ego, vehicle, &path);
        let objects = real_objects(&instance.objects, t_s, &path, instance.lane_width_m);

        if let Some(hit) = first_overlap(&ego, vehicle, &instance.objects, t_s, &path) {
            collision = Some(Collision {
                t_us,
                object_id: hit.0,
                relative_speed_mps: hit.1,
            });
        }

        if t_us % timing.sensor_cycle_us == 0 {
            let pose = sensor_pose(&ego, vehicle);
            let truths = truths(instance, t_s, &path);
            let cycle = (t_us / timing.sensor_cycle_us) as u64;
            let detections = detector.observe(pose, &truths, &mut rng(seed, Stream::Sensor, cycle));
            let view = detector.view(pose);
            tracker.update(t_us, &detections, &|x, y| view.sees(x, y))?;
            let r_zone = 0.5 * instance.lane_width_m;
            if let Some(filter) = intentions.as_mut() {
                filter.update(t_us, tracker.tracks(), &instance.crossings, &path, r_zone);
            }
            evidence.update(t_us, tracker.tracks(), &instance.crossings, &path, r_zone);
            if let Some(history) = sight.as_mut() {
                let visible = |x: f64, y: f64| view.sees(x, y);
                let end = path_sight_end(
                    &path,
                    ego_s,
                    &visible,
                    instance.sensor.range_m,
                    instance.occlusion.lane_step_m,
                );
                history.observe(t_us, end);
            }
            sensor_records.push(SensorRecord {
                t_us,
                pose,
                detections,
                tracks: tracker.tracks().to_vec(),
            });
        }

        if let (Driver::Planner(policy), true) = (
            driver,
            t_us % timing.replan_us == 0 && t_us < timing.duration_us,
        ) {
            let record = replan(ReplanInput {
                instance,
                policy,
                t_us,
                ego: &ego,
                ego_s,
                tracks: tracker.tracks(),
                previous: last_plan.as_deref(),
                confirmed: plans
                    .last()
                    .map_or(&[], |p: &PlanRecord| &p.result.confirmed),
                path: &path,
                assumed: *tracker.assumed_rates(),
                detector: &detector,
                intentions: intentions.as_ref(),
                evidence: &evidence,
                sight_end_s_m: sight.as_ref().and_then(SightHistory::end_s_m),
                workspace,
            })?;
            let s = record.result.branches[0].s.clone();
            if active.is_none() {
                // Until the first plan takes over, the ego follows its pins.
                let pins = record.result.branches[0].s[..=params.pin].to_vec();
                active = Some(Active {
                    from_us: 0,
                    reference: PlanReference::new(t_s, params.ts, pins)?,
                    full_brake_mps2: None,
                });
            }
            pending.push(Active {
                from_us: record.active_from_us,
                reference: PlanReference::new(t_s, params.ts, s.clone())?,
                full_brake_mps2: (instance.controller.full_brake && emergency(&record, params))
                    .then_some(params.b_z),
            });
            last_plan = Some(s);
            plans.push(record);
        }
        while pending.first().is_some_and(|p| p.from_us <= t_us) {
            active = Some(pending.remove(0));
        }

        frames.push(Frame {
            t_us,
            ego,
            ego_front_s: ego_s,
            accel_cmd_mps2: 0.0,
            objects,
        });
        if collision.is_some() || t_us >= timing.duration_us {
            break;
        }

        let control = match &active {
            Some(Active {
                reference,
                full_brake_mps2: Some(b),
                ..
            }) => controller.brake_command(&ego, &path, reference, t_s, *b)?,
            Some(a) => controller.command(&ego, &path, &a.reference, t_s)?,
            None => controller.command(&ego, &path, &free_reference, t_s)?,
        };
        if let Some(last) = frames.last_mut() {
            last.accel_cmd_mps2 = control.accel_cmd_mps2;
        }
        ego = phantasis_sim::step(&ego, &control, vehicle, dt_s)?;
        t_us += timing.dt_us;
    }

    Ok(Episode {
        policy: match driver {
            Driver::Free => None,
            Driver::Planner(p) => Some(p),
        },
        dt_s,
        v_ref_mps: instance.desired_speed_mps,
        wheelbase_m: vehicle.wheelbase_m,
        suspect_real: instance.suspect.real,
        suspect_origin: if instance.suspect.real {
            Origin::Real(instance.suspect.id)
        } else {
            Origin::Phantom(instance.suspect.id)
        },
        frames,
        sensor: sensor_records,
        plans,
        collision,
        crossing_end_s: instance
            .crossings
            .iter()
            .map(|c| c.zone_end_m())
            .reduce(f64::max),
        ego_length_m: vehicle.length_m,
    })
}

/// An occluder's box in the plane: centred at its path point, along the path's heading there.
pub(crate) fn occluder_box(o: &phantasis_model::Occluder, path: &ReferencePath) -> OrientedBox {
    let (x, y) = path.point_offset(o.s_m, o.d_m);
    OrientedBox {
        x,
        y,
        yaw: path.heading(o.s_m),
        length: o.length_m,
        width: o.width_m,
    }
}

/// The ego at t = 0: rear axle at the path's start (so the front bumper is at arc length
/// `rear_axle_to_front_m`, as the scenario format fixes), heading along the path, steering
/// for its curvature, at the initial speed.
fn initial_state(instance: &Instance, path: &ReferencePath) -> EgoState {
    let (x, y) = path.point(0.0);
    let steer = (instance.vehicle.wheelbase_m * path.curvature(0.0)).atan();
    EgoState {
        x,
        y,
        yaw: path.heading(0.0),
        v: instance.initial_speed_mps,
        a: 0.0,
        steer,
    }
}

fn sensor_pose(ego: &EgoState, vehicle: &phantasis_model::VehicleParams) -> SensorPose {
    let (x, y) = front_bumper(ego, vehicle);
    SensorPose {
        x,
        y,
        heading: ego.yaw,
    }
}

/// The real objects in the world at `t_s`, with what the metrics need.
fn real_objects(
    scripts: &[ObjectScript],
    t_s: f64,
    path: &ReferencePath,
    lane_width_m: f64,
) -> Vec<ObjectFrame> {
    scripts
        .iter()
        .filter_map(|script| ObjectFrame::of(script, t_s, path, lane_width_m))
        .collect()
}

/// The first real object the ego overlaps at `t_s`: (id, relative speed m/s).
fn first_overlap(
    ego: &EgoState,
    vehicle: &phantasis_model::VehicleParams,
    scripts: &[ObjectScript],
    t_s: f64,
    path: &ReferencePath,
) -> Option<(u32, f64)> {
    let ego_bbox = ego_box(ego, vehicle);
    scripts.iter().find_map(|script| {
        let plane = object_plane_state(script, t_s, path)?;
        boxes_overlap(&ego_bbox, &plane.bbox).then(|| {
            let (sin, cos) = sin_cos(ego.yaw);
            let (evx, evy) = (ego.v * cos, ego.v * sin);
            (script.id, (evx - plane.vx_mps).hypot(evy - plane.vy_mps))
        })
    })
}

/// What the detector may report at `t_s`: the real objects in the world and the active
/// phantom sources, in a fixed order (objects, then phantoms, each in file order).
fn truths(instance: &Instance, t_s: f64, path: &ReferencePath) -> Vec<TruthObject> {
    let real = instance.objects.iter().filter_map(|o| {
        object_plane_state(o, t_s, path)
            .map(|p| truth(Origin::Real(o.id), &p, o.length_m, o.width_m))
    });
    let ghosts = instance.phantoms.iter().filter_map(|g: &PhantomSource| {
        phantom_plane_state(g, t_s, path)
            .map(|p| truth(Origin::Phantom(g.id), &p, g.length_m, g.width_m))
    });
    real.chain(ghosts).collect()
}

fn truth(origin: Origin, p: &phantasis_sim::PlaneState, length: f64, width: f64) -> TruthObject {
    TruthObject {
        origin,
        x: p.bbox.x,
        y: p.bbox.y,
        vx: p.vx_mps,
        vy: p.vy_mps,
        length,
        width,
        heading: p.bbox.yaw,
    }
}

struct ReplanInput<'a> {
    instance: &'a Instance,
    policy: Policy,
    t_us: Micros,
    ego: &'a EgoState,
    ego_s: f64,
    tracks: &'a [Track],
    previous: Option<&'a [f64]>,
    path: &'a ReferencePath,
    assumed: phantasis_model::DetectorRates,
    detector: &'a Detector,
    intentions: Option<&'a IntentionFilter>,
    /// Which crossing tracks have braked (the release of hidden lanes).
    evidence: &'a YieldEvidence,
    /// Where the hypothetical stopped vehicle at the end of the visible path stands, m.
    sight_end_s_m: Option<f64>,
    /// The objects the previous plan confirmed (hysteresis of confirmation).
    confirmed: &'a [u64],
    workspace: &'a mut Workspace,
}

/// Plan k at t0 = `t_us`: pins from the previous plan's points P..2P, or from the measured
/// state for the first plan and whenever the ego deviates beyond `reinit_tolerance`.
fn replan(input: ReplanInput<'_>) -> Result<PlanRecord, RunError> {
    let params = &input.instance.planner;
    let p = params.pin;
    // The solver meets v >= 0 to round-off (1e-12 m); carried pins are made monotone so a
    // standstill plan never hands the next request pins that go backwards.
    let carried = input.previous.map(|s| {
        let mut pins = s[p..=2 * p].to_vec();
        for i in 1..pins.len() {
            pins[i] = pins[i].max(pins[i - 1]);
        }
        pins
    });
    let (pinned, pins_rebuilt) = match carried {
        Some(pins) if (pins[0] - input.ego_s).abs() <= params.reinit_tolerance => (pins, false),
        carried => (
            initial_pins(input.ego_s, input.ego.v, input.ego.a, params),
            carried.is_some(),
        ),
    };
    let mut objects = predict_objects(
        input.tracks,
        input.path,
        input.ego_s,
        input.instance.lane_width_m,
        params,
        &input.instance.tracker,
    );
    // Hidden crossing lanes: hypothetical objects (the planner's policy decides their rows).
    let pose = sensor_pose(input.ego, &input.instance.vehicle);
    let view = input.detector.view(pose);
    let visible = |x: f64, y: f64| view.sees(x, y);
    let scene = Scene {
        lanes: &input.instance.crossings,
        path: input.path,
        visible: &visible,
        range_m: input.instance.sensor.range_m,
        tracks: input.tracks,
        ego: EgoOnPath {
            front_s_m: input.ego_s,
            speed_mps: input.ego.v,
            length_m: input.instance.vehicle.length_m,
            lane_width_m: input.instance.lane_width_m,
            stop_s_m: EgoOnPath::stopping_point(
                pinned[p],
                (pinned[p] - pinned[p - 1]) / params.ts,
                params,
            ),
        },
        params,
        settings: &input.instance.occlusion,
        evidence: input.evidence,
        sight_end_s_m: input.sight_end_s_m,
    };
    objects.extend(hypothetical_objects(&scene));
    // The lanes' states once more, for the records (logs show them).
    let lanes = scene
        .lanes
        .iter()
        .map(|lane| (lane.id, lane_state(&scene, lane)))
        .collect();
    // A crossing vehicle of unknown intention: the planner chooses pass or yield.
    let crossing = input.intentions.and_then(|filter| {
        let scene = ConflictScene {
            lanes: &input.instance.crossings,
            path: input.path,
            ego_length_m: input.instance.vehicle.length_m,
            lane_width_m: input.instance.lane_width_m,
            tracker: &input.instance.tracker,
            yield_decel_mps2: input.instance.occlusion.b_comfort_mps2,
        };
        nearest_conflict(filter, input.tracks, &scene)
    });
    let request = PlanRequest {
        params: params.clone(),
        detector: input.assumed,
        policy: input.policy,
        pinned,
        objects,
        confirmed: input.confirmed.to_vec(),
        crossing,
    };
    let result = phantasis_planner::plan(&request, input.workspace)?;
    let solve = input.workspace.last_stats().copied().unwrap_or_default();
    Ok(PlanRecord {
        t0_us: input.t_us,
        active_from_us: input.t_us + input.instance.timing.replan_us,
        pins_rebuilt,
        objects: request.objects,
        result,
        solve,
        lanes,
        p_go: request.crossing.as_ref().map(|c| c.p_go),
    })
}

/// The track of the suspect in one sensor record (by ground-truth origin: for logs, teaching
/// displays and metrics only, never for the loop).
pub fn suspect_track(record: &SensorRecord, suspect: Origin) -> Option<&Track> {
    record
        .tracks
        .iter()
        .filter(|t| t.origin == suspect)
        .max_by(|a, b| a.existence.total_cmp(&b.existence))
}

#[cfg(test)]
mod tests {
    use super::*;
    use phantasis_model::{DetectorRates, ObjectKind, ObjectPrediction};

    /// The record of the plan of policy B for pins `pinned` behind a stationary object
    /// whose nearest face is at `face` (m, std 0.1).
    fn record(pinned: Vec<f64>, face: f64) -> PlanRecord {
        let params = PlannerParams::default();
        let n = params.n;
        let objects = vec![ObjectPrediction {
            id: 1,
            existence: 1.0,
            mean: vec![face; n],
            std: vec![0.1; n],
            speed: vec![0.0; n],
            present: None,
            kind: ObjectKind::Tracked,
        }];
        let request = PlanRequest {
            params,
            detector: DetectorRates::new(0.9, 0.6),
            policy: Policy::B,
            pinned,
            objects: objects.clone(),
            confirmed: Vec::new(),
            crossing: None,
        };
        let mut ws = Workspace::new();
        let result = phantasis_planner::plan(&request, &mut ws).unwrap();
        PlanRecord {
            t0_us: 0,
            active_from_us: 0,
            pins_rebuilt: false,
            objects,
            result,
            solve: *ws.last_stats().unwrap(),
            lanes: Vec::new(),
            p_go: None,
        }
    }

    #[test]
    fn plan_z_and_a_hold_far_inside_a_bound_are_emergencies_and_other_plans_are_not() {
        let params = PlannerParams::default();
        // Standing at 10 m; the bound is face - 3·0.1 - d0. 0.1 m inside: a hold within the
        // noise (0.5 m), tracked. 1.6 m inside: the hold that replaces plan Z, a full brake.
        let near = record(vec![10.0; 3], 12.2);
        assert_eq!(near.solve.path, SolvePath::Hold);
        assert!(!emergency(&near, &params));
        let far = record(vec![10.0; 3], 10.7);
        assert_eq!(far.solve.path, SolvePath::Hold);
        assert!((far.result.relaxed_m - 1.6).abs() < 1e-9);
        assert!(emergency(&far, &params));
        // 10 m/s with the object 8.3 m ahead cannot stop before it: plan Z.
        let fallback = record(vec![-2.0, -1.0, 0.0], 8.3);
        assert_eq!(fallback.result.policy, Policy::Z);
        assert!(emergency(&fallback, &params));
        // Far from the object: a solved plan, tracked.
        let free = record(vec![-2.0, -1.0, 0.0], 80.0);
        assert_eq!(free.result.policy, Policy::B);
        assert!(!emergency(&free, &params));
    }
}
