//! The existence-aware motion planner of `planner.md` on clarabel: plans A, B, C and Z.
//!
//! The planner plans the ego's longitudinal motion `s(t)` (arc length of the front bumper,
//! m) at support points `t_i = t0 + i·ts`, `i = 0..n-1`. Points `0..=P` are **pinned**
//! (copied from the previous plan), `P+1..=2P` are **shared** (executed next, common to
//! all branches), `2P+1..n-1` are a branch's **tail**. With forward differences `v_i`,
//! `a_i`, `j_i` a branch costs (paper eq. 1)
//!
//! ```text
//! J(s) = Σ_{i=0}^{n-4} [ w_v (v_i - v_ref)² + w_a a_i² + w_j j_i² ]   (+ risk)
//! ```
//!
//! subject to, at the rows that contain a free point,
//!
//! ```text
//! 0 <= v_i <= v_max,   a_min <= a_i <= a_max,
//! s_i <= lo_i - d0 - time_gap · v_i          (gap to every object the branch treats as real)
//! ‖(√2 v_i, y_i - b_safe)‖₂ <= y_i + b_safe,  i = P..2P-1   (Plan Z: a full brake stays possible)
//! y_i = lo_i + u_i²/(2 b_obj) - d0 - s_i - t_react · v_i,    lo_i = mean_i - k · std_i
//! ```
//!
//! The Plan-Z rows are the exact second-order cones `v_i² <= 2 b_safe y_i`
//! (`SecondOrderConeT(3)`), not a linearization. Policy A treats only confirmed objects
//! (`p >= p_confirm`) as real, B every object, and C — the paper's — optimizes the shared
//! points and both tails in one problem (paper eq. 3),
//!
//! ```text
//! min (w_A J(s^A) + w_B J(s^B)) / (w_A + w_B),
//! w_A = (1 - p)·p_TN + p·p_FP,   w_B = p·p_TP + (1 - p)·p_FN     (paper eq. 5)
//! ```
//!
//! where branch B also keeps the gap to the most critical uncertain object (on its tail) and
//! Plan-Z rows cover every object on the shared points, so the executed motion is fit for
//! both futures. Plan Z brakes from the pinned state at `b_safe` with jerk at most `j_z`.
//! The optional risk term `w_r Σ F_i(s_i + d_comfort)` (F the truncated normal's cdf) is
//! handled by sequential convex programming with a trust region.
//!
//! Key design decision: *one problem, built from the mathematics, solved exactly, in
//! deviation coordinates, by a cached solver.* The rows and cones are generated from
//! `planner.md`'s formulas; the variables are deviations from the constant-speed
//! extrapolation of the pins (absolute positions are badly conditioned); a [`Workspace`]
//! keeps one clarabel solver per problem structure and only overwrites its data between
//! replans; the solver only sees the rows that can matter (rows near or beyond their bound
//! at the unconstrained optimum, every cone), and every dropped row is checked on the
//! solution and added back when violated, which keeps the optimum exact; and solver outcomes are data, not errors: anything but `SolverStatus::Solved`
//! (after one re-solve with clarabel's default settings) or a solution that violates a row by
//! more than 1e-6 becomes plan Z with its reason. Malformed requests are [`PlanError`]s
//! naming the field.
//!
//! Modules follow the mathematics: `grid` (indices, differences, deviation coordinates),
//! `cost` (eq. 1 and its quadratic form), `constraints` (speed, acceleration, gap, Plan-Z
//! cones, trust region, the solution check), `policies` (A, B, C, Z, the most critical
//! object, eq. 5, the brake profile), `risk` (the risk term and its convexification),
//! `solve` (clarabel, the workspace, the fallback rules) and `validate` (the request).

mod constraints;
mod cost;
mod grid;
mod policies;
mod risk;
mod solve;
mod validate;

pub use cost::branch_cost;
pub use grid::{derivatives, initial_pins};
pub use policies::{binary_entropy, plan_z, select_alternative, weights, Alternative, Selection};
pub use solve::{plan, Workspace};
pub use validate::{validate, PlanError};
