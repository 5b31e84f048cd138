//! Orchestration: the request validated, one setup solved (`single`) or, at a crossing
//! conflict under plan C, the selection rule over its maneuvers (`alternatives`), and the
//! result's common fields.

use std::time::Instant;

use phantasis_model::{Maneuver, PlanRequest, PlanResult, Policy};

use crate::conflict::{active, Intention};
use crate::policies;
use crate::validate::{validate, PlanError};

use super::alternatives::plan_conflict;
use super::pool::empty_result;
use super::single::plan_policy;
use super::stats::SolveStats;
use super::workspace::Workspace;

/// Answers one plan request (`planner.md`): validates it, builds the policy's problem,
/// solves it, and returns the plan, or plan Z with the reason of the fallback.
///
/// Errors are malformed requests only; infeasible problems and failed solves are plan Z.
/// Fallback rules, in order: an object the policy considers already inside the pinned
/// stopping distance; the full brake at `a_min` violating a row that grows with motion, or
/// the fastest motion missing a pass row (the problem is then infeasible); a solve that does
/// not end `Solved` with the fast settings nor once more with clarabel's defaults; a
/// solution that violates a row by more than 1e-6 (relative). At a crossing conflict plan C
/// solves the maneuvers the selection rule asks for ([`postpones`](crate::postpones),
/// [`decide`](crate::decide)) and returns the
/// chosen one, with `maneuver` saying which; plan Z when none is feasible. A requested plan
/// Z is the brake profile with `fallback: None`, status "solved" and 0 iterations.
/// `solve_time_us` is the wall-clock time of the whole call, the only non-deterministic
/// field of the result. What the stages did for the returned plan is left in the workspace
/// ([`Workspace::last_stats`]).
pub fn plan(request: &PlanRequest, workspace: &mut Workspace) -> Result<PlanResult, PlanError> {
    let start = Instant::now();
    workspace.stats = None;
    validate(request)?;
    let mut stats = SolveStats::default();
    let mut result = match (active(request), request.policy) {
        (Some(conflict), Policy::B | Policy::C) => {
            plan_conflict(request, conflict, workspace, &mut stats)
        }
        _ => plan_policy(
            request,
            (Maneuver::Undecided, Intention::Goes),
            workspace,
            &mut stats,
        ),
    };
    policies::confirmed_ids_into(request, &mut result.confirmed);
    workspace.stats = Some(stats);
    result.solve_time_us = u64::try_from(start.elapsed().as_micros()).unwrap_or(u64::MAX);
    Ok(result)
}

/// [`plan`] into `out`, reusing its vectors and strings: the previous result's buffers go
/// back to the workspace and the new result is built in them. A stream of replans that are
/// certified or holds, A, B or C, then allocates nothing after its first few
/// (`tests/allocations.rs`); plan Z fallbacks and clarabel solves still allocate. On an
/// error `out` holds an empty result (no branches).
pub fn plan_into(
    request: &PlanRequest,
    workspace: &mut Workspace,
    out: &mut PlanResult,
) -> Result<(), PlanError> {
    let previous = std::mem::replace(out, empty_result(request.policy));
    workspace.pool.recycle(previous);
    *out = plan(request, workspace)?;
    Ok(())
}
