//! What one replan did: which stage decided the plan and how much work each stage did.
//!
//! The counters are plain integers in one `Copy` struct that [`plan`](crate::plan) fills as
//! the stages run and leaves in the [`Workspace`](crate::Workspace): reading them costs
//! nothing and keeping them allocates nothing. They describe the work, not the answer: the
//! plan is the same whether or not anyone reads them.

pub use crate::active::NoCertificate;

/// The stage that produced a plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolvePath {
    /// The certified active-set solve: its optimum carries a Karush-Kuhn-Tucker certificate
    /// and no interior-point iteration ran.
    Certificate,
    /// clarabel with the fast settings (iterative refinement and equilibration off, a
    /// cached solver) ended `Solved`.
    ClarabelFast,
    /// clarabel with its default settings ended `Solved`: the one re-solve after a fast
    /// solve that did not, or every solve when [`SolverOptions::fast_settings`] is off.
    ///
    /// [`SolverOptions::fast_settings`]: crate::SolverOptions::fast_settings
    ClarabelDefault,
    /// The pins stand still and the relaxed rows (within `noise_tol`, or any violation with
    /// `standstill_hold`) admit only the hold: the plan is the hold, with no solve.
    Hold,
    /// The plan is plan Z: requested, or a fallback whose reason is the result's
    /// `fallback` (an object inside the pinned stopping distance, the full brake proving
    /// the problem infeasible, both clarabel solves failing, or a violated row).
    #[default]
    PlanZ,
}

/// The statistics of one [`plan`](crate::plan) call (read them with
/// [`Workspace::last_stats`](crate::Workspace::last_stats)).
///
/// With the risk term on, `path` is the stage that solved the convex problem the sequential
/// convex loop starts from; the loop's own clarabel solves are counted in `fast_solves`,
/// `default_solves`, `screening_rounds` and `risk_solves`. The interior-point iterations
/// of all solves are the result's `iterations`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SolveStats {
    /// The stage that produced the plan.
    pub path: SolvePath,
    /// Linear rows of the policy's problem (trust-region rows of the risk loop excluded); 0
    /// when no problem was built (plan Z requested or an object inside the pinned stopping
    /// distance).
    pub rows: usize,
    /// Plan-Z second-order cones of the problem.
    pub cones: usize,
    /// Working-set changes of the certified active-set solve when it found a certificate,
    /// else 0.
    pub active_set_steps: u32,
    /// Plan-Z cones active at the certified optimum when there is one, else 0.
    pub active_cones: u32,
    /// Members of the working set guessed from the previous plan of the same family (0 for
    /// a cold start).
    pub warm_members: u32,
    /// Why the active-set solve found no certificate, when it ran and found none (or did
    /// not apply); `None` when it certified the plan or the plan needed no solve.
    pub uncertified: Option<NoCertificate>,
    /// clarabel solves in screening rounds (the rows far from their bound at the reference
    /// point left out), every round counted.
    pub screening_rounds: u32,
    /// clarabel solves with the fast settings, screened or with every row.
    pub fast_solves: u32,
    /// clarabel solves with its default settings.
    pub default_solves: u32,
    /// Convex solves of the sequential convex loop of the risk term (at most the request's
    /// `risk_iterations`).
    pub risk_solves: u32,
    /// Steps of that loop that lowered the true objective and were kept.
    pub risk_steps_accepted: u32,
    /// Whether a reserve was graded above `b_safe` (the pins inside an object's `b_safe`
    /// stopping distance).
    pub reserve_graded: bool,
    /// Whether the tails kept to `b_comfort` (false when the bound is off or no plan
    /// keeps to it).
    pub tails_comfortable: bool,
}
