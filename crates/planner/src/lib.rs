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
//! ‖(√2 v_i, y_i - b_safe)‖₂ <= y_i + b_safe,  i = P..2P   (Plan Z: a full brake stays possible)
//! y_i = Z_i - d0 - s_i - t_react · v_i,   Z_i = min_{j<=i} (lo_j + u_j²/(2 b_obj)),
//! lo_i = mean_i - k · std_i
//! ```
//!
//! (`planner.md` writes `Z_i = lo_i + u_i²/(2 b_obj)`; the minimum over `j <= i` makes the
//! bound hold when the object brakes before `t_i`, see `constraints::stop_bound`. Its rows
//! cover `i = P..2P-1`; the row at `i = 2P` is the next plan's first pinned state, with the
//! backward speed `v_2P = (s_2P - s_{2P-1})/ts` that the next plan's pinned stopping-distance
//! check reads, so that a full brake stays possible from plan to plan.)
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
//! both futures. Plan Z brakes fully from the pinned state, at `b_z` (the full brake, not
//! the reserve's `b_safe`) with jerk at most `j_z`. As built (`planner.md`): confirmation has
//! hysteresis (`p_release`, the request's `confirmed` ids); a reserve the pins are already
//! inside is graded up to `b_z`, and rows the pinned state violates by at most `noise_tol`
//! are relaxed just enough for the full brake to meet them (a standing ego then holds), so
//! that measurement noise alone makes no plan infeasible; and every branch's tail brakes at
//! most `b_comfort` while a plan that does exists.
//! The optional risk term `w_r Σ F_i(s_i + d_comfort)` (F the truncated normal's cdf) is
//! handled by sequential convex programming with a trust region.
//!
//! At a **crossing conflict** (the request's `crossing`: a vehicle of unknown intention on a
//! lane crossing the ego path, Taş, Hauser & Stiller 2018) the two homotopy classes of the
//! ego's motion are rows (`conflict`): *pass*, `s_i >= zone_end + ego_length` at the last
//! index before the vehicle's earliest arrival minus `conflict_margin`, and *yield*,
//! `s_i + time_gap · v_i <= zone_start - d0` while it can be in the zone. Plan B yields; plan
//! C follows the selection rule (`maneuver`): while the intention's entropy is at least
//! `h_max_nats` it executes the *undecided* plan, a pass branch and a yield branch over one
//! shared segment weighted `1 - p_go` and `p_go`, as long as that is feasible; otherwise the
//! cheaper feasible maneuver.
//!
//! Key design decision: *one problem, built from the mathematics, solved exactly, in
//! deviation coordinates, with a certificate.* The rows and cones are generated from
//! `planner.md`'s formulas; the variables are deviations from the constant-speed
//! extrapolation of the pins (absolute positions are badly conditioned). Each replan first
//! checks feasibility exactly: the full brake at `a_min` from the pins has the smallest
//! position and speed at every index, and every speed-limit, gap, yield and Plan-Z row grows
//! with both, so without pass rows the problem is feasible exactly when the full brake is;
//! otherwise its rows are relaxed within the noise tolerance, or it is plan Z at once. A pass
//! row shrinks with motion, so it is left out of that argument and has the fastest motion
//! from the pins as its own certificate: a pass row the fastest motion misses makes the
//! problem infeasible; between the two the solver decides.
//! Then an active-set solve (`active`: Newton steps on the rows and cones held as
//! equalities, with P's sparse factorization) returns the optimum when it can prove it — a
//! Karush-Kuhn-Tucker certificate: every row and cone met, every multiplier nonnegative,
//! stationarity to 1e-8. When it cannot (the risk term on, a branch weight of 0, too many
//! working-set changes), clarabel's interior-point method solves the problem: a
//! [`Workspace`] keeps one clarabel solver per problem structure and only overwrites its data
//! between replans, and the solver only sees the rows that can matter (rows near or beyond
//! their bound at the unconstrained optimum, every cone), every dropped row being checked on
//! the solution and added back when violated, which keeps the optimum exact. Solver outcomes
//! are data, not errors: anything but `SolverStatus::Solved` (after one re-solve with
//! clarabel's default settings) or a solution that violates a row by more than 1e-6 becomes
//! plan Z with its reason. A result's `iterations` counts clarabel's interior-point
//! iterations: 0 when the certificate decided. Malformed requests are [`PlanError`]s naming
//! the field.
//!
//! Modules follow the mathematics: `grid` (indices, differences, deviation coordinates, the
//! full brake and the fastest motion), `cost` (eq. 1 and its quadratic form), `constraints`
//! (speed, acceleration, gap, pass and yield rows, Plan-Z cones, trust region, the solution
//! check and the certificates), `conflict` (the crossing vehicle's occupancy and where pass
//! and yield rows go), `maneuver` (the selection rule), `policies` (A, B, C, Z, the most
//! critical object, eq. 5, the reserves, the brake profile), `risk` (the risk term and its
//! convexification), `active` (the certified active-set solve), `solve` (one replan in
//! stages, a file each: problem assembly, the reference solve, screening, clarabel and its
//! solver cache, the risk term's sequential convex loop, the workspace, one setup's solve with
//! the feasibility checks and the fallback rules, plan C's maneuvers at a conflict, the pool
//! of result buffers, and the entry) and `validate` (the request).
//!
//! [`plan_into`] answers into a result it reuses: a stream of certified replans (and holds)
//! then allocates nothing after its first few, for A, B and C (`tests/allocations.rs`
//! counts them with dhat); [`plan`] returns a new result each time.
//!
//! [`Workspace::last_stats`] tells which stage decided the last plan and how much each did
//! ([`SolveStats`]). [`SolverOptions`] switch stages off (the full-brake check, the
//! active-set solve, the fast settings, screening) or cap clarabel's iterations, to measure
//! the stages and cross-check them against each other; the defaults run every stage as
//! described above.

mod active;
mod band;
mod conflict;
mod constraints;
mod cost;
mod grid;
mod maneuver;
mod memo;
mod policies;
mod risk;
mod solve;
mod validate;

pub use cost::branch_cost;
pub use grid::{derivatives, initial_pins};
pub use maneuver::{binary_entropy, decide, postpones};
pub use policies::{plan_z, weights};
pub use solve::{plan, plan_into, NoCertificate, SolvePath, SolveStats, SolverOptions, Workspace};
pub use validate::{parse_request, validate, JsonError, PlanError};
