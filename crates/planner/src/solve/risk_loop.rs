//! The sequential convex loop of the risk term (paper Sec. V-C, `planner.md`'s risk term).
//!
//! From the solution of the convex problem without the risk term, each iteration replaces
//! the risk by its convexification around the current iterate x̄ (see `crate::risk`), adds
//! the trust region `|x - x̄| <= Δ` and solves with the interior-point stage. A candidate
//! that lowers the true objective (eq. 1 plus the risk term itself) is kept; otherwise Δ
//! halves. The loop stops when no point moved more than [`STEP_TOL`], after the request's
//! `risk_iterations`, or when a solve fails (the last kept iterate stands).

use phantasis_model::PlanRequest;

use crate::cost;
use crate::grid::Layout;
use crate::risk;

use super::interior::Interior;
use super::problem::Problem;

/// The loop stops when no point moved more than this, m.
const STEP_TOL: f64 = 1e-3;

/// Runs the loop from the solution in `problem.x` and leaves the last kept iterate there;
/// returns the interior-point iterations of its solves.
pub(super) fn risk_loop(ip: &mut Interior<'_>, request: &PlanRequest, layout: Layout) -> u32 {
    let params = &request.params;
    let base_rows = ip.problem.cons.rows.len();
    let true_objective =
        |s: &Problem, x: &[f64]| cost::objective(&s.residuals.list, x) + risk::value(&s.risk, x);
    let mut x = ip.problem.x.clone();
    let mut objective = true_objective(ip.problem, &x);
    let mut delta = params.trust_region;
    let mut iterations = 0;
    for _ in 0..params.risk_iterations {
        ip.problem.assemble_objective(Some(&x));
        ip.problem.cons.rows.truncate(base_rows);
        ip.problem.cons.trust(&x, delta);
        ip.stats.risk_solves += 1;
        match ip.solve_with_retry(layout, &x) {
            Ok((it, _)) => iterations += it,
            Err((_, it)) => {
                iterations += it;
                break;
            }
        }
        let candidate = &ip.problem.x;
        let step = candidate
            .iter()
            .zip(&x)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let value = true_objective(ip.problem, candidate);
        if value < objective {
            objective = value;
            x.clone_from(candidate);
            ip.stats.risk_steps_accepted += 1;
        } else {
            delta *= 0.5;
        }
        if step < STEP_TOL {
            break;
        }
    }
    ip.problem.cons.rows.truncate(base_rows);
    ip.problem.x = x;
    iterations
}
