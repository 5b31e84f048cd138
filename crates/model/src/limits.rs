//! The resource budget of one command and the input limits derived from it.
//!
//! Every input is checked against these limits where it enters (the scenario file, a plan
//! request, the flags of a batch), so a command that starts also finishes within its budget
//! instead of running for hours or aborting when an allocation fails. A value beyond a limit is
//! an input fault (exit status 2, naming the field or flag), not a run that fails later.
//!
//! # The budget
//!
//! - **One episode**: at most [`EPISODE_BUDGET_BYTES`] (1 GiB) of memory and about a minute
//!   of one core. An episode keeps one frame per vehicle step, and each frame holds the
//!   ego, the real objects and the tracks; measured on the shipped scenarios and on scenarios
//!   with many objects, a step costs about [`STEP_BYTES`] plus [`OBJECT_STEP_BYTES`] per
//!   object. So the steps (`duration_s / dt_s`) times `1 + objects` (real objects, phantom
//!   sources and the suspect) may be at most [`MAX_OBJECT_STEPS`], and the steps alone at most
//!   [`MAX_EPISODE_STEPS`].
//! - **One plan**: the optimization has a few variables per horizon step and a few rows per
//!   object and step; [`MAX_HORIZON_STEPS`] steps and [`MAX_PLAN_OBJECTS`] objects keep one
//!   solve within milliseconds to a second and a few MiB.
//! - **One batch**: a batch keeps its rows in a temporary file (about 400 B a row on disk;
//!   its memory does not grow with them), but the rows of a journal it resumes are read into
//!   memory to be checked (about 1 KiB a row), and a merge keeps the keys of one shard's rows
//!   to refuse a run recorded twice (about 100 B a row), so one process (one shard) runs at
//!   most [`MAX_BATCH_JOBS`] jobs (runs × plans × scenarios × sweep cells): 2 GiB of rows to
//!   resume, 800 MB of temporary file. A bigger batch is split into shards (`--shard K/N`),
//!   each within the limit. A batch holds one episode per worker thread, at most
//!   [`MAX_THREADS`].
//!
//! The numeric ranges keep numbers where the arithmetic means something: a planner step
//! `ts` in [[`MIN_TS_S`], [`MAX_TS_S`]], positions within [`MAX_POSITION_M`] of the origin and
//! a plan request's within [`MAX_REACH_M`] of its first pinned position, speeds within
//! [`MAX_SPEED_MPS`].

/// Memory budget of one episode, bytes.
pub const EPISODE_BUDGET_BYTES: u64 = 1 << 30;

/// Memory of one recorded vehicle step without objects, bytes (measured: 231 B, 1e6 steps of
/// plan C in 226 MiB; rounded up).
pub const STEP_BYTES: u64 = 256;

/// Memory of one object in one recorded vehicle step, bytes (measured: 71 B, 256 objects over
/// 12 000 steps in 218 MiB; rounded up).
pub const OBJECT_STEP_BYTES: u64 = 256;

/// The most vehicle steps (`duration_s / dt_s`) of one episode: 1e6 steps, 10 000 s at the
/// default `dt_s` of 0.01 s.
pub const MAX_EPISODE_STEPS: u64 = 1_000_000;

/// The most `steps × (1 + objects)` of one episode: the budget over the cost of an object
/// step, [`EPISODE_BUDGET_BYTES`] / [`OBJECT_STEP_BYTES`] = 4 194 304.
pub const MAX_OBJECT_STEPS: u64 = EPISODE_BUDGET_BYTES / OBJECT_STEP_BYTES;

/// The most real objects, phantom sources, occluders or crossing lanes of a scenario, each.
pub const MAX_ACTORS: usize = 256;

/// The most points of a polyline path.
pub const MAX_POLYLINE_POINTS: usize = 10_000;

/// The most steps `n` of a planning horizon.
pub const MAX_HORIZON_STEPS: usize = 1_000;

/// The most objects of one plan request.
pub const MAX_PLAN_OBJECTS: usize = 256;

/// The shortest planner step `ts`, s.
pub const MIN_TS_S: f64 = 1e-3;

/// The longest planner step `ts`, s.
pub const MAX_TS_S: f64 = 10.0;

/// The largest magnitude of a position (a road length, an arc length, a coordinate), m.
pub const MAX_POSITION_M: f64 = 1e6;

/// The farthest a position of a plan request (an object's mean, a crossing's zone) may lie
/// from the request's first pinned position, m: ten times the longest sensor range that
/// means anything on a road.
pub const MAX_REACH_M: f64 = 10_000.0;

/// The largest magnitude of a speed, m/s (360 km/h).
pub const MAX_SPEED_MPS: f64 = 100.0;

/// The most worker threads of a batch (`--threads`): each holds one episode's memory.
pub const MAX_THREADS: usize = 256;

/// The most jobs (runs × plans × scenarios × sweep cells) of one batch process.
pub const MAX_BATCH_JOBS: u64 = 2_000_000;

// The step limit alone keeps an episode without objects within the budget.
const _: () = assert!(MAX_EPISODE_STEPS * STEP_BYTES <= EPISODE_BUDGET_BYTES);

/// The steps and object count of an episode within the budget: `None` when they are, else
/// the limit they break, for the message.
pub fn episode_fault(steps: u64, objects: u64) -> Option<String> {
    if steps > MAX_EPISODE_STEPS {
        return Some(format!(
            "makes {steps} vehicle steps, above the limit of {MAX_EPISODE_STEPS} per episode"
        ));
    }
    let load = steps.saturating_mul(objects.saturating_add(1));
    (load > MAX_OBJECT_STEPS).then(|| {
        format!(
            "makes {steps} vehicle steps with {objects} objects, {load} object steps, above \
             the limit of {MAX_OBJECT_STEPS} per episode (a memory budget of 1 GiB)"
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limits_follow_from_the_budget() {
        // The shipped scenarios: 16 s at 0.01 s with a handful of objects.
        assert_eq!(episode_fault(1_600, 10), None);
        // 1e6 s at 0.01 s: 1e8 steps.
        assert!(episode_fault(100_000_000, 0).is_some());
        // 10 000 objects over 12 s at 0.01 s.
        assert!(episode_fault(1_200, 10_000).is_some());
        assert_eq!(episode_fault(MAX_OBJECT_STEPS / 8, 7), None);
        assert!(episode_fault(MAX_OBJECT_STEPS / 8 + 1, 7).is_some());
    }
}
