//! The planner's reusable scratch: the buffers of every stage, the solver cache, the options
//! and the last replan's statistics.

use crate::active::ActiveSet;

use super::cache::SolverCache;
use super::options::SolverOptions;
use super::pool::Pool;
use super::problem::Problem;
use super::reference::Reference;
use super::stats::SolveStats;

/// Reusable scratch of the planner: one persistent clarabel solver per problem structure
/// and the buffers the problem is built and solved in. It only caches: [`plan`] returns the
/// same result with a fresh or a reused workspace of the same [`SolverOptions`]. It is
/// `Send`; keep one per thread.
///
/// [`plan`]: crate::plan
#[derive(Default)]
pub struct Workspace {
    /// The problem and its assembled data.
    pub(super) problem: Problem,
    /// The unconstrained minimizer and P's factorization.
    pub(super) reference: Reference,
    /// Buffers of the certified active-set solve.
    pub(super) active: ActiveSet,
    /// The persistent clarabel solvers.
    pub(super) cache: SolverCache,
    /// Which stages run, with which limits.
    pub(super) options: SolverOptions,
    /// The statistics of the last successful call.
    pub(super) stats: Option<SolveStats>,
    /// The shared points of the last certified plan (absolute), for the warm start.
    pub(super) shared: Vec<f64>,
    pub(super) brake: Vec<f64>,
    pub(super) pool: Pool,
}

// A workspace moves to the thread that runs an episode.
const _: fn() = || {
    fn assert_send<T: Send>() {}
    assert_send::<Workspace>();
};

impl std::fmt::Debug for Workspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Workspace")
            .field("cached_solvers", &self.cache.solvers())
            .field("options", &self.options)
            .finish()
    }
}

impl Workspace {
    /// An empty workspace with the default [`SolverOptions`].
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty workspace that solves as `options` say.
    pub fn with_options(options: SolverOptions) -> Self {
        Self {
            options,
            ..Self::default()
        }
    }

    /// A workspace that always solves with clarabel's interior-point method, never with the
    /// certified active-set solve nor the full-brake feasibility check
    /// ([`SolverOptions::interior_point_only`]): for benchmarks and cross-checks. Its plans
    /// equal the default workspace's to the solver's accuracy.
    pub fn interior_point_only() -> Self {
        Self::with_options(SolverOptions::interior_point_only())
    }

    /// The options this workspace solves with.
    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// Number of solvers currently cached.
    pub fn cached_solvers(&self) -> usize {
        self.cache.solvers()
    }

    /// Forgets the working sets remembered for warm starts: the next plan starts its
    /// active-set solve cold. A warm start changes only how fast the optimum is found, not
    /// which point is returned (see `crate::active`); an episode that forgets them when it
    /// starts depends on nothing an earlier episode left behind.
    pub fn forget_working_sets(&mut self) {
        self.active.forget();
    }

    /// The statistics of the last [`plan`](crate::plan) call: `None` before the first call
    /// and after a call that rejected a malformed request.
    pub fn last_stats(&self) -> Option<&SolveStats> {
        self.stats.as_ref()
    }
}
