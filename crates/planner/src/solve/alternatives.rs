//! Plans B and C at a crossing conflict, over the plans of the maneuvers, each solved as one
//! setup (`single`); a plan that falls back to plan Z is infeasible.
//!
//! Plan C follows the selection rule of `crate::maneuver`. While the decision is postponed
//! the rows take the vehicle to go (safe whatever it does): the undecided combined plan is
//! solved first and executed when it is feasible; once no shared segment leaves both
//! maneuvers possible the decision is forced, between the pass and the yield plan of a
//! vehicle that goes. Below the entropy threshold the decision follows the likely intention:
//! the rows take the vehicle to go (`p_go > 1/2`) or to yield, and a vehicle taken to yield
//! that can stop before the ego lane never arrives (`crate::conflict`): the ego passes with no
//! deadline, the one plan solved. Either way the cheaper feasible maneuver is executed.
//! Plan B takes the vehicle to go, yields, and passes only when it can no longer yield (it
//! cannot stop before the zone). With no maneuver feasible, an ego that has committed to the
//! zone (not even the full brake stops it before the zone) clears it, the vehicle taken to
//! wait: stopping would leave it standing in the vehicle's way; otherwise the result is plan
//! Z, its reason naming both maneuvers. The statistics left in the workspace are those of
//! the returned plan's solve.

use phantasis_model::{CrossingConflict, Maneuver, PlanRequest, PlanResult, Policy};

use crate::conflict::{committed, Intention};
use crate::maneuver::{decide, postpones};
use crate::policies::ConflictRows;

use super::single::{plan_policy, plan_z_result};
use super::stats::SolveStats;
use super::workspace::Workspace;

/// The plan of a validated request with policy B or C and a crossing conflict.
pub(super) fn plan_conflict(
    request: &PlanRequest,
    conflict: &CrossingConflict,
    ws: &mut Workspace,
    stats: &mut SolveStats,
) -> PlanResult {
    let postponed = postpones(conflict.p_go, conflict.h_max_nats);
    let intention = if request.policy == Policy::C && !postponed && conflict.p_go <= 0.5 {
        Intention::Yields
    } else {
        Intention::Goes
    };
    if request.policy == Policy::C && postponed {
        let mut undecided_stats = SolveStats::default();
        let undecided = plan_policy(
            request,
            (Maneuver::Undecided, intention),
            ws,
            &mut undecided_stats,
        );
        if undecided.fallback.is_none() {
            *stats = undecided_stats;
            return undecided;
        }
    }
    let mut pass_stats = SolveStats::default();
    let pass = plan_policy(request, (Maneuver::Pass, intention), ws, &mut pass_stats);
    if arrives_beyond_horizon(request, conflict, intention) {
        // No rows: the ego goes first.
        *stats = pass_stats;
        return pass;
    }
    let mut yield_stats = SolveStats::default();
    let yield_ = plan_policy(request, (Maneuver::Yield, intention), ws, &mut yield_stats);
    let cost = |r: &PlanResult| r.fallback.is_none().then_some(r.cost);
    let chosen = match request.policy {
        Policy::C => decide(cost(&pass), cost(&yield_)),
        _ => decide(None, cost(&yield_)).or(decide(cost(&pass), None)),
    };
    match chosen {
        Some(Maneuver::Pass) => {
            *stats = pass_stats;
            pass
        }
        Some(_) => {
            *stats = yield_stats;
            yield_
        }
        None if committed(request, conflict) => {
            // Stopping would leave the ego standing in the vehicle's way: it clears the zone.
            let clear = plan_policy(request, (Maneuver::Pass, Intention::Waits), ws, stats);
            if clear.fallback.is_none() {
                return clear;
            }
            no_maneuver(request, &pass, &yield_)
        }
        None => {
            *stats = yield_stats;
            no_maneuver(request, &pass, &yield_)
        }
    }
}

/// Plan Z when neither maneuver is feasible, its reason naming both.
fn no_maneuver(request: &PlanRequest, pass: &PlanResult, yield_: &PlanResult) -> PlanResult {
    let reason = format!(
        "no maneuver at the crossing conflict is feasible: pass: {}; yield: {}",
        pass.status, yield_.status
    );
    plan_z_result(request, Some(reason), pass.iterations + yield_.iterations)
}

/// Whether the vehicle, going or yielding, arrives so late (or never) that neither maneuver
/// has a row: they are then the same plan.
fn arrives_beyond_horizon(
    request: &PlanRequest,
    conflict: &CrossingConflict,
    intention: Intention,
) -> bool {
    ConflictRows::of(conflict, &request.params, intention).is_empty()
}
