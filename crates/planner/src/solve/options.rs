//! Which stages a workspace runs and clarabel's iteration limits.
//!
//! The defaults are the planner's: the full-brake feasibility check, the certified
//! active-set solve, then clarabel with the fast settings on screened rows and once more
//! with its defaults. The other values exist to measure and cross-check the stages against
//! each other (clarabel alone, every row at once, a solve stopped early); every combination
//! is valid, and every one returns the optimum of the same problem or plan Z.

use clarabel::solver::DefaultSettings;

/// Screening rounds of a fast solve before it solves with every row (see `screening`).
const SCREEN_ROUNDS: usize = 4;

/// How a [`Workspace`](crate::Workspace) solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SolverOptions {
    /// Decide feasibility exactly with the full brake at `a_min` before any solve, plan Z
    /// when it violates a row (default on); off, clarabel finds out (`PrimalInfeasible`).
    pub full_brake_check: bool,
    /// Try the certified active-set solve before clarabel (default on).
    pub active_set: bool,
    /// Start the active-set solve from the working set of the last certified plan of the
    /// same problem family, shifted by the pinned steps (default on); off, every solve starts
    /// from the empty working set. The returned plan is the same either way.
    pub warm_start: bool,
    /// Solve with clarabel's fast settings and a cached solver first, with its defaults only
    /// when that does not end `Solved` (default on); off, every clarabel solve uses its
    /// defaults and a fresh solver.
    pub fast_settings: bool,
    /// Rounds of the screened solve (some rows left out, violated ones added back) before
    /// the first solve holds every row (default 4); 0 solves with every row at once.
    pub screening_rounds: usize,
    /// clarabel's iteration limit with the fast settings (default: clarabel's, 200).
    pub fast_max_iter: u32,
    /// clarabel's iteration limit with its default settings (default: clarabel's, 200).
    pub default_max_iter: u32,
}

impl Default for SolverOptions {
    fn default() -> Self {
        let clarabel_limit = DefaultSettings::<f64>::default().max_iter;
        Self {
            full_brake_check: true,
            active_set: true,
            warm_start: true,
            fast_settings: true,
            screening_rounds: SCREEN_ROUNDS,
            fast_max_iter: clarabel_limit,
            default_max_iter: clarabel_limit,
        }
    }
}

impl SolverOptions {
    /// clarabel's interior-point method alone: no full-brake check, no active-set solve.
    pub fn interior_point_only() -> Self {
        Self {
            full_brake_check: false,
            active_set: false,
            ..Self::default()
        }
    }
}
