//! One replan, stage by stage, one file per stage in the order they run:
//!
//! 1. `problem`: the policy's residuals, rows, cones and risk terms, and their assembly into
//!    clarabel's `P`, `q`, `A`, `b`;
//! 2. the exact feasibility check: the full brake at `a_min` meets every row exactly when the
//!    problem is feasible (`crate::constraints`), else plan Z at once;
//! 3. `reference`: the unconstrained minimizer of the objective, with P's factorization;
//! 4. the certified active-set solve from it (`crate::active`), which returns the optimum
//!    only with a Karush-Kuhn-Tucker certificate;
//! 5. otherwise `interior`: clarabel on the rows that `screening` selects (an exact outer
//!    loop), with the fast settings and a solver from `cache`, then once with clarabel's
//!    defaults;
//! 6. `risk_loop`: the sequential convex loop when the risk term is on;
//! 7. `single`: the order of the above for one policy's setup, the solution check, the
//!    fallback to plan Z and the result;
//! 8. `alternatives`: plan C at a crossing conflict, the selection rule over the plans of
//!    its maneuvers (`crate::maneuver`), each one `single` solve;
//! 9. `pipeline`: the entry, validation and the result's common fields.
//!
//! A [`Workspace`] (`workspace`) holds every stage's buffers, the solver cache and the
//! [`SolverOptions`]; the stages borrow only what they use from it. Each call leaves its
//! [`SolveStats`] in the workspace: which stage decided ([`SolvePath`]) and how much each
//! stage did, counted as the stages run. The modules import only downward: `stats`,
//! `options` and `problem` at the bottom; `screening`, `reference` and `cache` on the
//! problem; `interior` on those; `risk_loop` on `interior`; `workspace` holds them all;
//! `single` runs them for one setup, `alternatives` runs `single` per maneuver, and
//! `pipeline` calls either.

mod alternatives;
mod cache;
mod interior;
mod options;
mod pipeline;
mod pool;
mod problem;
mod reference;
mod risk_loop;
mod screening;
mod single;
mod stats;
mod workspace;

pub use options::SolverOptions;
pub use pipeline::{plan, plan_into};
pub use stats::{NoCertificate, SolvePath, SolveStats};
pub use workspace::Workspace;
