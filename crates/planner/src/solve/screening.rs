//! Screening: which linear rows the interior-point solve sees, an exact outer loop.
//!
//! The first problem holds every cone and the rows whose slack at a reference point (the
//! unconstrained minimizer of the objective, or the risk loop's current iterate) is below a
//! margin; the dropped rows that the solution violates are added, with the dropped rows
//! within their margin of it, and the problem is solved again. The problem is convex, so an
//! optimum of the screened problem that satisfies every dropped row is an optimum of the
//! full one. The selection depends on the request only, so a reused workspace still returns
//! the same plan as a fresh one.

use crate::constraints::Kind;

use super::problem::Problem;

/// A dropped row counts as satisfied when it exceeds its bound by at most this, relative to
/// the magnitude of its terms (a thousandth of the acceptance tolerance).
const SCREEN_TOL: f64 = 1e-9;

/// Slack below which a row joins the screened problem, in the row's units.
fn screen_margin(kind: Kind) -> f64 {
    match kind {
        Kind::SpeedMax | Kind::SpeedMin => 1.0,
        Kind::AccelMax | Kind::AccelMin => 1.0,
        Kind::Gap(_) | Kind::Yield(_) | Kind::Pass(_) => 1.0,
        Kind::PlanZ(_) | Kind::Trust => 0.5,
    }
}

/// Selects the rows whose slack at `reference` is below their margin.
pub(super) fn select_near(problem: &mut Problem, reference: &[f64]) {
    let s = problem;
    s.selected.clear();
    s.selected.extend(
        s.cons
            .rows
            .iter()
            .map(|row| -row.excess(reference).0 < screen_margin(row.kind)),
    );
}

/// Adds the dropped rows that the solution in `problem.x` violates, with the dropped rows
/// within their margin of it; false when no dropped row is violated.
pub(super) fn select_violated(problem: &mut Problem) -> bool {
    let s = problem;
    let mut violated = false;
    for (row, on) in s.cons.rows.iter().zip(&mut s.selected) {
        if *on {
            continue;
        }
        let (excess, scale) = row.excess(&s.x);
        if excess.is_nan() || excess > SCREEN_TOL * scale {
            violated = true;
            *on = true;
        }
    }
    if violated {
        for (row, on) in s.cons.rows.iter().zip(&mut s.selected) {
            if !*on && -row.excess(&s.x).0 < screen_margin(row.kind) {
                *on = true;
            }
        }
    }
    violated
}
