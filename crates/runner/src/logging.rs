//! An episode's records as an MCAP log (crate `log`): what a person opens in Foxglove.
//!
//! The log starts with the instance's static scene ([`crate::log_scene`]: the ego lane, the
//! occluders, the crossing lanes with their conflict zones, the field of view). Every frame
//! of the episode (each `dt`) becomes one log frame at its simulation time. The tracks are
//! those of the latest sensor cycle, plans are drawn when they are made (with the state of
//! each crossing lane and its hypothetical car), events are written at their time
//! ([`crate::events`]), and the scalars are the ego's speed, acceleration and jerk, the
//! suspect's existence (found by its ground-truth origin, for display only), plan C's
//! weights, P(go) where intentions are estimated, and the policy, reason and relaxation of
//! the latest plan. Wall-clock solve times are left out so that one seed always gives one
//! file.

use std::path::{Path, PathBuf};

use phantasis_log::{
    keys, EpisodeLog, LabeledBox, LogFrame, LogMetadata, PlanLog, Scalars, TrackBox,
};
use phantasis_model::time::micros_to_secs;
use phantasis_model::Micros;
use phantasis_model::OrientedBox;
use phantasis_scenario::{Instance, Scenario};
use phantasis_sim::{ego_box, phantom_box, ReferencePath};

use crate::episode::suspect_track;
use crate::error::RunError;
use crate::events::{events, plan_reason};
use crate::frame::{Episode, PlanRecord};
use crate::log_scene;

/// What identifies a logged run.
#[derive(Debug, Clone, Copy)]
pub struct RunId<'a> {
    /// The scenario it ran.
    pub scenario: &'a Scenario,
    /// The run's seed.
    pub seed: u64,
    /// The code version of the program (`git describe` of its build), written to the
    /// metadata.
    pub code_version: &'a str,
}

/// The metadata record that reproduces a run.
pub fn metadata(id: RunId<'_>, instance: &Instance, episode: &Episode) -> LogMetadata {
    let policy = episode.policy.map_or("none".to_string(), |p| p.to_string());
    LogMetadata::default()
        .with(keys::SCENARIO, id.scenario.name())
        .with(keys::SCENARIO_HASH, id.scenario.content_hash())
        .with(keys::SEED, id.seed.to_string())
        .with(keys::CODE_VERSION, id.code_version)
        .with(keys::PLAN, policy.clone())
        .with(
            keys::PLANNER_SETTINGS,
            serde_json::to_string(&instance.planner).unwrap_or_default(),
        )
        .with(
            keys::SENSOR_SETTINGS,
            serde_json::to_string(&instance.sensor).unwrap_or_default(),
        )
        .with("suspect_real", instance.suspect.real.to_string())
        .with(
            "reproduce",
            format!(
                "phantasis run {} --plan {policy} --seed {}{}",
                id.scenario.origin(),
                id.seed,
                match id.scenario.overrides().flags() {
                    flags if flags.is_empty() => flags,
                    flags => format!(" {flags}"),
                }
            ),
        )
}

/// Writes `episode` of `instance` to `path` (under a temporary name until complete).
pub fn write_mcap(
    path: &Path,
    id: RunId<'_>,
    instance: &Instance,
    episode: &Episode,
) -> Result<PathBuf, RunError> {
    let path_frame = ReferencePath::new(&instance.path)?;
    let ts_us = phantasis_model::time::secs_to_micros(instance.planner.ts);
    let mut log = EpisodeLog::create(path, &metadata(id, instance, episode))?;
    log.write_map(&log_scene::map(instance, &path_frame))?;
    let pin = instance.planner.pin;
    let mut events = events(episode, pin).into_iter().peekable();
    let mut sensor = 0usize;
    let mut plan = 0usize;
    let mut latest: Option<&PlanRecord> = None;
    let mut previous_accel: Option<f64> = None;
    for frame in &episode.frames {
        while sensor + 1 < episode.sensor.len() && episode.sensor[sensor + 1].t_us <= frame.t_us {
            sensor += 1;
        }
        let record = episode.sensor.get(sensor).filter(|r| r.t_us <= frame.t_us);
        let mut new_plan = None;
        if let Some(p) = episode.plans.get(plan).filter(|p| p.t0_us == frame.t_us) {
            let to_plane = |s: f64| path_frame.point(s);
            let mut drawn = PlanLog::from_result(&p.result, p.t0_us, ts_us, pin, to_plane);
            drawn.lanes = log_scene::lanes(&p.lanes, instance, &path_frame);
            new_plan = Some(drawn);
            latest = Some(p);
            plan += 1;
        }
        let t_s = micros_to_secs(frame.t_us);
        let jerk = previous_accel.map(|a| (frame.ego.a - a) / episode.dt_s);
        previous_accel = Some(frame.ego.a);
        let result = latest.map(|p| &p.result);
        let weights = result.and_then(|r| r.weights);
        log.write_frame(&LogFrame {
            time_us: frame.t_us,
            ego: frame.ego,
            ego_box: ego_box(&frame.ego, &instance.vehicle),
            objects: frame
                .objects
                .iter()
                .map(|o| LabeledBox {
                    id: u64::from(o.id),
                    bbox: o.bbox,
                })
                .collect(),
            phantoms: instance
                .phantoms
                .iter()
                .filter_map(|g| {
                    phantom_box(g, t_s, &path_frame).map(|bbox: OrientedBox| LabeledBox {
                        id: u64::from(g.id),
                        bbox,
                    })
                })
                .collect(),
            tracks: record.map_or_else(Vec::new, |r| {
                r.tracks
                    .iter()
                    .map(|t| TrackBox {
                        id: t.id,
                        bbox: OrientedBox {
                            x: t.x,
                            y: t.y,
                            yaw: t.heading,
                            length: t.length,
                            width: t.width,
                        },
                        existence: t.existence,
                    })
                    .collect()
            }),
            plan: new_plan,
            scalars: Scalars {
                speed_mps: Some(frame.ego.v),
                accel_mps2: Some(frame.ego.a),
                jerk_mps3: jerk,
                existence: record
                    .and_then(|r| suspect_track(r, episode.suspect_origin))
                    .map(|t| t.existence),
                w_a: weights.map(|w| w.a),
                w_b: weights.map(|w| w.b),
                solve_time_us: None,
                policy: result.map(|r| r.policy),
                reason: result.map(|r| plan_reason(r, pin)),
                relaxed_m: result.map(|r| r.relaxed_m),
                p_go: latest.and_then(|p| p.p_go),
            },
            events: take_until(&mut events, frame.t_us),
        })?;
    }
    Ok(log.finish()?)
}

/// The events of `events` (in time order) at or before `t_us`.
fn take_until<I: Iterator<Item = (Micros, phantasis_log::LogEvent)>>(
    events: &mut std::iter::Peekable<I>,
    t_us: Micros,
) -> Vec<phantasis_log::LogEvent> {
    let mut out = Vec::new();
    while let Some((_, e)) = events.next_if(|(t, _)| *t <= t_us) {
        out.push(e);
    }
    out
}
