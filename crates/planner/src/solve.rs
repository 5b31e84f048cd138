//! One replan: build the problem of a policy, certify infeasibility with the full brake,
//! solve it with the certified active-set solve or else clarabel (the sequential convex loop
//! when the risk term is on), check the solution, and fall back to plan Z when needed.
//!
//! clarabel solves `min ½ xᵀPx + qᵀx` s.t. `Ax + s = b`, `s ∈ K`, with K the nonnegative
//! orthant of the linear rows followed by one `SecondOrderConeT(3)` per Plan-Z row. The
//! [`Workspace`] keeps one solver per problem structure (layout, row counts and the sparsity
//! of A); a later request with the same structure only overwrites the values with
//! `update_P`, `update_q`, `update_A` and `update_b`, which presolve and dropped zeros would
//! forbid (both off). A solver holds no state between solves that changes its answer
//! (clarabel starts every solve from its default point), so a reused workspace returns the
//! same plan as a fresh one.
//!
//! The fast solve screens the linear rows, an exact outer loop: the first problem holds
//! every cone and the rows whose slack at the unconstrained minimizer of the objective is
//! below a margin; the rows the solution violates are added and the problem solved again.
//! The problem is convex, so an optimum of the screened problem that satisfies every dropped
//! row is an optimum of the full one; the screening depends on the request only, so a reused
//! workspace still returns the same plan as a fresh one.

use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::qdldl::QDLDLFactorisation;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use phantasis_model::{PlanRequest, PlanResult, Policy};

use crate::active::{ActiveSet, Objective};
use crate::constraints::{Constraints, Kind};
use crate::cost::{self, branch_cost, Pattern, Residual};
use crate::grid::{derivatives, Frame, Layout};
use crate::policies::{self, plan_z, Setup};
use crate::risk::{self, RiskTerm};
use crate::validate::{validate, PlanError};

/// Most problem structures a workspace keeps a solver for (least recently used goes first).
const CACHE_SIZE: usize = 16;

/// The sequential convex loop stops when no point moved more than this, m.
const STEP_TOL: f64 = 1e-3;

/// Screening rounds before the full problem is solved instead.
const SCREEN_ROUNDS: usize = 4;

/// A dropped row counts as satisfied when it exceeds its bound by at most this, relative to
/// the magnitude of its terms (a thousandth of the acceptance tolerance).
const SCREEN_TOL: f64 = 1e-9;

/// Regularization of the unconstrained reference solve, relative to P's largest diagonal.
const REFERENCE_REG: f64 = 1e-9;

/// Slack below which a row joins the screened problem, in the row's units.
fn screen_margin(kind: Kind) -> f64 {
    match kind {
        Kind::SpeedMax | Kind::SpeedMin => 1.0,
        Kind::AccelMax | Kind::AccelMin => 1.0,
        Kind::Gap(_) => 1.0,
        Kind::PlanZ(_) | Kind::Trust => 0.5,
    }
}

/// Which clarabel settings a solve uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SettingsKind {
    /// Iterative refinement and equilibration off, persistent solver (`planner.md`'s facts).
    Fast,
    /// clarabel's defaults, fresh solver: the one re-solve before plan Z.
    Default,
}

/// Test hooks: forced clarabel settings and forced plan-C weights.
#[cfg(test)]
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Overrides {
    /// Iteration limit of every solve.
    pub max_iter: Option<u32>,
    /// Iteration limit of the fast solves only.
    pub fast_max_iter: Option<u32>,
    /// Solve with clarabel's defaults only.
    pub default_only: bool,
    /// Plan C's branch weights `(w_A, w_B)`.
    pub weights: Option<(f64, f64)>,
    /// Solve every fast problem with all its rows.
    pub no_screening: bool,
}

/// The structure a cached solver was built for.
struct Key {
    layout: Layout,
    rows: usize,
    cones: usize,
    a_colptr: Vec<usize>,
    a_rowval: Vec<usize>,
}

struct Cached {
    key: Key,
    solver: DefaultSolver<f64>,
    used: u64,
}

/// Reusable buffers of one problem.
#[derive(Default)]
struct Scratch {
    pattern: Option<Pattern>,
    residuals: Vec<Residual>,
    cons: Constraints,
    risk: Vec<RiskTerm>,
    p_nz: Vec<f64>,
    q: Vec<f64>,
    a_colptr: Vec<usize>,
    a_rowval: Vec<usize>,
    a_nz: Vec<f64>,
    b: Vec<f64>,
    cursor: Vec<usize>,
    x: Vec<f64>,
    /// Which rows of `cons.rows` the assembled problem holds.
    selected: Vec<bool>,
    /// Number of selected rows.
    nrows: usize,
    /// The unconstrained minimizer of the objective (the first screening reference).
    reference: Vec<f64>,
    /// `P + εI` (values in the pattern) and its factorization, per layout.
    p_reg: Vec<f64>,
    p_all: Vec<usize>,
    ldl: Option<(Layout, QDLDLFactorisation<f64>)>,
    /// Buffers of the active-set solve.
    active: ActiveSet,
}

/// Reusable scratch of the planner: one persistent clarabel solver per problem structure
/// and the buffers the problem is built in. It only caches: [`plan`] returns the same
/// result with a fresh or a reused workspace. It is `Send`; keep one per thread.
#[derive(Default)]
pub struct Workspace {
    cache: Vec<Cached>,
    clock: u64,
    s: Scratch,
    interior_point_only: bool,
    #[cfg(test)]
    pub(crate) overrides: Overrides,
    #[cfg(test)]
    pub(crate) scp_trace: Vec<Vec<f64>>,
    /// Screened solves since the workspace was made.
    #[cfg(test)]
    pub(crate) screened_solves: usize,
    /// Plans solved by the certified active-set solve since the workspace was made.
    #[cfg(test)]
    pub(crate) active_set_solves: usize,
    /// The working-set changes of each certified active-set solve.
    #[cfg(test)]
    pub(crate) active_set_steps: Vec<usize>,
    /// The active cones of each certified active-set solve.
    #[cfg(test)]
    pub(crate) active_set_cones: Vec<usize>,
}

// A workspace moves to the thread that runs an episode.
const _: fn() = || {
    fn assert_send<T: Send>() {}
    assert_send::<Workspace>();
};

impl std::fmt::Debug for Workspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Workspace")
            .field("cached_solvers", &self.cache.len())
            .finish()
    }
}

impl Workspace {
    /// An empty workspace.
    pub fn new() -> Self {
        Self::default()
    }

    /// A workspace that always solves with clarabel's interior-point method, never with the
    /// certified active-set solve: for benchmarks and cross-checks. Its plans equal the
    /// default workspace's to the solver's accuracy.
    pub fn interior_point_only() -> Self {
        Self {
            interior_point_only: true,
            ..Self::default()
        }
    }

    /// Number of solvers currently cached.
    pub fn cached_solvers(&self) -> usize {
        self.cache.len()
    }

    fn settings(&self, kind: SettingsKind) -> DefaultSettings<f64> {
        let mut settings = DefaultSettings::<f64> {
            verbose: false,
            ..DefaultSettings::default()
        };
        if kind == SettingsKind::Fast {
            settings.presolve_enable = false;
            settings.input_sparse_dropzeros = false;
            settings.iterative_refinement_enable = false;
            settings.equilibrate_enable = false;
        }
        #[cfg(test)]
        if let Some(max_iter) = self.overrides.max_iter {
            settings.max_iter = max_iter;
        }
        #[cfg(test)]
        if let (Some(max_iter), SettingsKind::Fast) = (self.overrides.fast_max_iter, kind) {
            settings.max_iter = max_iter;
        }
        settings
    }

    /// Fills the residuals, rows, cones and risk terms of a setup.
    fn build(&mut self, request: &PlanRequest, setup: &Setup, layout: Layout, frame: &Frame) {
        let params = &request.params;
        let s = &mut self.s;
        s.residuals.clear();
        s.cons.clear();
        s.risk.clear();
        for (branch, spec) in setup.branches.iter().enumerate() {
            cost::residuals(layout, frame, branch, params, spec.weight, &mut s.residuals);
            s.cons.kinematic(layout, frame, branch, params);
        }
        for (branch, spec) in setup.branches.iter().enumerate() {
            for &(k, from) in &spec.real {
                s.cons
                    .gap(layout, frame, branch, params, &request.objects[k], from);
            }
        }
        for &k in &setup.considered {
            s.cons.plan_z(layout, frame, params, &request.objects[k]);
        }
        risk::terms(request, setup, layout, frame, &mut s.risk);
        if s.pattern.as_ref().is_none_or(|p| p.layout != layout) {
            s.pattern = Some(Pattern::new(layout));
        }
    }

    /// Fills P and q from the residuals (and the convexified risk around `center`).
    fn assemble_objective(&mut self, center: Option<&[f64]>) {
        let s = &mut self.s;
        let Some(pattern) = s.pattern.as_ref() else {
            return;
        };
        cost::assemble(pattern, &s.residuals, &mut s.p_nz, &mut s.q);
        if let Some(center) = center {
            risk::convexify(&s.risk, center, pattern, &mut s.p_nz, &mut s.q);
        }
    }

    /// Fills A (CSC, rows in order) and b from the rows and cones: a row `lin <= upper` is
    /// `lin.coefs · x + s = upper - lin.constant`; a cone part p is `s = p(x)`.
    fn assemble_constraints(&mut self, nvar: usize) {
        let s = &mut self.s;
        let rows = &s.cons.rows;
        let cones = &s.cons.cones;
        s.a_colptr.clear();
        s.a_colptr.resize(nvar + 1, 0);
        let selected = &s.selected;
        for lin in rows
            .iter()
            .zip(selected)
            .filter(|(_, &on)| on)
            .map(|(r, _)| &r.lin)
            .chain(cones.iter().flat_map(|c| c.parts.iter()))
        {
            for (col, _) in lin.terms() {
                s.a_colptr[col + 1] += 1;
            }
        }
        for c in 0..nvar {
            s.a_colptr[c + 1] += s.a_colptr[c];
        }
        let nnz = s.a_colptr[nvar];
        s.a_rowval.clear();
        s.a_rowval.resize(nnz, 0);
        s.a_nz.clear();
        s.a_nz.resize(nnz, 0.0);
        s.cursor.clear();
        s.cursor.extend_from_slice(&s.a_colptr[..nvar]);
        s.b.clear();
        let mut place = |row: usize, lin: &crate::grid::Lin, sign: f64| {
            for (col, c) in lin.terms() {
                let k = s.cursor[col];
                s.a_rowval[k] = row;
                s.a_nz[k] = sign * c;
                s.cursor[col] += 1;
            }
        };
        let mut row = 0;
        for r in rows
            .iter()
            .zip(selected)
            .filter(|(_, &on)| on)
            .map(|(r, _)| r)
        {
            place(row, &r.lin, 1.0);
            s.b.push(r.upper - r.lin.constant);
            row += 1;
        }
        for cone in cones {
            for part in &cone.parts {
                place(row, part, -1.0);
                s.b.push(part.constant);
                row += 1;
            }
        }
        s.nrows = row - 3 * cones.len();
    }

    /// Selects every row.
    fn select_all(&mut self) {
        let s = &mut self.s;
        s.selected.clear();
        s.selected.resize(s.cons.rows.len(), true);
    }

    /// Selects the rows whose slack at `reference` is below their margin.
    fn select_near(&mut self, reference: &[f64]) {
        let s = &mut self.s;
        s.selected.clear();
        s.selected.extend(
            s.cons
                .rows
                .iter()
                .map(|row| -row.excess(reference).0 < screen_margin(row.kind)),
        );
    }

    /// Adds the dropped rows that the solution in `s.x` violates, with the dropped rows
    /// within their margin of it; false when no dropped row is violated.
    fn select_violated(&mut self) -> bool {
        let s = &mut self.s;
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

    /// The unconstrained minimizer of `½ xᵀ(P + εI)x + qᵀx` into `s.reference`: `ε = 0` when
    /// `exact` (every branch weight positive, P positive definite), else a [`REFERENCE_REG`]
    /// fraction of P's largest diagonal, so that a branch of weight 0 stays at its
    /// extrapolation. Falls back to the extrapolation `x = 0` if the factorization fails;
    /// false then.
    fn unconstrained_reference(&mut self, layout: Layout, exact: bool) -> bool {
        let s = &mut self.s;
        let nvar = layout.nvar();
        s.reference.clear();
        s.reference.resize(nvar, 0.0);
        let Some(pattern) = s.pattern.as_ref() else {
            return false;
        };
        let diag = |c: usize| pattern.colptr[c + 1] - 1;
        let largest = (0..nvar).map(|c| s.p_nz[diag(c)]).fold(0.0, f64::max);
        let eps = if exact {
            0.0
        } else {
            REFERENCE_REG * largest.max(1.0)
        };
        s.p_reg.clone_from(&s.p_nz);
        for c in 0..nvar {
            s.p_reg[diag(c)] += eps;
        }
        if s.ldl.as_ref().is_none_or(|(l, _)| *l != layout) {
            let p = CscMatrix::new(
                nvar,
                nvar,
                pattern.colptr.clone(),
                pattern.rowval.clone(),
                s.p_reg.clone(),
            );
            s.ldl = QDLDLFactorisation::new(&p, None).ok().map(|f| (layout, f));
        } else if let Some((_, f)) = s.ldl.as_mut() {
            s.p_all.clear();
            s.p_all.extend(0..s.p_reg.len());
            f.update_values(&s.p_all, &s.p_reg);
            if f.refactor().is_err() {
                s.ldl = None;
            }
        }
        if let Some((_, f)) = s.ldl.as_mut() {
            s.reference.iter_mut().zip(&s.q).for_each(|(r, q)| *r = -q);
            f.solve(&mut s.reference);
            if s.reference.iter().any(|r| !r.is_finite()) {
                s.reference.fill(0.0);
                return false;
            }
            return true;
        }
        false
    }

    /// The certified active-set solve into `s.x` (see [`crate::active`]); false when it
    /// found no certificate or does not apply (the reference not exact, the risk term on).
    fn solve_active_set(&mut self, exact_reference: bool) -> bool {
        #[cfg(test)]
        if self.overrides.default_only || self.overrides.no_screening {
            return false;
        }
        if self.interior_point_only || !exact_reference || !self.s.risk.is_empty() {
            return false;
        }
        let s = &mut self.s;
        let (Some((_, ldl)), Some(pattern)) = (s.ldl.as_mut(), s.pattern.as_ref()) else {
            return false;
        };
        let objective = Objective {
            colptr: &pattern.colptr,
            rowval: &pattern.rowval,
            values: &s.p_nz,
            q: &s.q,
            x0: &s.reference,
        };
        let steps = s.active.solve(ldl, &objective, &s.cons, &mut s.x);
        #[cfg(test)]
        if let Some(steps) = steps {
            self.active_set_steps.push(steps);
            self.active_set_cones.push(self.s.active.active_cones());
        }
        steps.is_some()
    }

    /// One clarabel solve of the assembled problem; the solution is left in `s.x`.
    fn solve(&mut self, layout: Layout, kind: SettingsKind) -> Result<(SolverStatus, u32), String> {
        #[cfg(test)]
        let kind = if self.overrides.default_only {
            SettingsKind::Default
        } else {
            kind
        };
        let settings = self.settings(kind);
        let s = &self.s;
        let nvar = layout.nvar();
        let (rows, cones) = (s.nrows, s.cons.cones.len());
        let Some(pattern) = s.pattern.as_ref() else {
            return Err("no objective pattern".into());
        };
        let fresh = |settings: DefaultSettings<f64>| {
            let p = CscMatrix::new(
                nvar,
                nvar,
                pattern.colptr.clone(),
                pattern.rowval.clone(),
                s.p_nz.clone(),
            );
            let a = CscMatrix::new(
                rows + 3 * cones,
                nvar,
                s.a_colptr.clone(),
                s.a_rowval.clone(),
                s.a_nz.clone(),
            );
            let mut spec = vec![SupportedConeT::NonnegativeConeT(rows)];
            spec.extend(std::iter::repeat_n(
                SupportedConeT::SecondOrderConeT(3),
                cones,
            ));
            DefaultSolver::new(&p, &s.q, &a, &s.b, &spec, settings)
                .map_err(|e| format!("solver setup failed: {e}"))
        };
        let mut own;
        let solver = match kind {
            SettingsKind::Default => {
                own = fresh(settings)?;
                &mut own
            }
            SettingsKind::Fast => {
                self.clock += 1;
                let found = self.cache.iter().position(|c| {
                    c.key.layout == layout
                        && c.key.rows == rows
                        && c.key.cones == cones
                        && c.key.a_colptr == s.a_colptr
                        && c.key.a_rowval == s.a_rowval
                });
                let index = match found {
                    Some(i) => {
                        let solver = &mut self.cache[i].solver;
                        let fail = |e: clarabel::solver::DataUpdateError| {
                            format!("solver update failed: {e}")
                        };
                        solver.update_P(&s.p_nz).map_err(fail)?;
                        solver.update_q(&s.q).map_err(fail)?;
                        solver.update_A(&s.a_nz).map_err(fail)?;
                        solver.update_b(&s.b).map_err(fail)?;
                        i
                    }
                    None => {
                        let solver = fresh(settings)?;
                        let key = Key {
                            layout,
                            rows,
                            cones,
                            a_colptr: s.a_colptr.clone(),
                            a_rowval: s.a_rowval.clone(),
                        };
                        if self.cache.len() >= CACHE_SIZE {
                            if let Some(oldest) =
                                (0..self.cache.len()).min_by_key(|&i| self.cache[i].used)
                            {
                                self.cache.swap_remove(oldest);
                            }
                        }
                        self.cache.push(Cached {
                            key,
                            solver,
                            used: 0,
                        });
                        self.cache.len() - 1
                    }
                };
                let entry = &mut self.cache[index];
                entry.used = self.clock;
                &mut entry.solver
            }
        };
        solver.solve();
        let solution = &solver.solution;
        self.s.x.clear();
        self.s.x.extend_from_slice(&solution.x);
        Ok((solution.status, solution.iterations))
    }

    /// A solve with the fast settings, then once more with clarabel's defaults when the
    /// first did not end `Solved`. Only `SolverStatus::Solved` counts as success.
    ///
    /// The fast solve screens the rows (an exact outer loop): it solves with the rows whose
    /// slack at `reference` is below their margin (every cone always), adds the dropped rows
    /// the solution violates and solves again, at most [`SCREEN_ROUNDS`] times before it
    /// solves with every row. The problem is convex, so an optimum of the screened problem
    /// that satisfies every dropped row is an optimum of the full one. The default-settings
    /// re-solve holds every row.
    fn solve_with_retry(
        &mut self,
        layout: Layout,
        reference: &[f64],
    ) -> Result<u32, (String, u32)> {
        let (first, it1) = self.solve_screened(layout, reference).map_err(|e| (e, 0))?;
        if first == SolverStatus::Solved {
            return Ok(it1);
        }
        self.select_all();
        self.assemble_constraints(layout.nvar());
        let (second, it2) = self
            .solve(layout, SettingsKind::Default)
            .map_err(|e| (e, it1))?;
        if second == SolverStatus::Solved {
            return Ok(it1 + it2);
        }
        Err((
            format!("solver status {first:?} (with default settings: {second:?})"),
            it1 + it2,
        ))
    }

    /// The fast solve with screened rows (see [`Self::solve_with_retry`]): its status and
    /// the iterations of every round.
    fn solve_screened(
        &mut self,
        layout: Layout,
        reference: &[f64],
    ) -> Result<(SolverStatus, u32), String> {
        self.select_near(reference);
        let mut iterations = 0;
        for _ in 0..self.screen_rounds() {
            self.assemble_constraints(layout.nvar());
            let (status, it) = self.solve(layout, SettingsKind::Fast)?;
            #[cfg(test)]
            {
                self.screened_solves += 1;
            }
            iterations += it;
            if status != SolverStatus::Solved || !self.select_violated() {
                return Ok((status, iterations));
            }
        }
        self.select_all();
        self.assemble_constraints(layout.nvar());
        let (status, it) = self.solve(layout, SettingsKind::Fast)?;
        Ok((status, iterations + it))
    }

    /// Screening rounds of a fast solve (none in the tests that compare with full solves).
    fn screen_rounds(&self) -> usize {
        #[cfg(test)]
        if self.overrides.default_only || self.overrides.no_screening {
            return 0;
        }
        SCREEN_ROUNDS
    }

    /// The sequential convex loop of the risk term, from the solution in `s.x`: accepted
    /// steps lower the true objective; a rejected step halves the trust region.
    fn risk_loop(&mut self, request: &PlanRequest, layout: Layout) -> u32 {
        let params = &request.params;
        let base_rows = self.s.cons.rows.len();
        let true_objective =
            |s: &Scratch, x: &[f64]| cost::objective(&s.residuals, x) + risk::value(&s.risk, x);
        let mut x = self.s.x.clone();
        let mut objective = true_objective(&self.s, &x);
        let mut delta = params.trust_region;
        let mut iterations = 0;
        #[cfg(test)]
        self.scp_trace.push(x.clone());
        for _ in 0..params.risk_iterations {
            self.assemble_objective(Some(&x));
            self.s.cons.rows.truncate(base_rows);
            self.s.cons.trust(&x, delta);
            match self.solve_with_retry(layout, &x) {
                Ok(it) => iterations += it,
                Err((_, it)) => {
                    iterations += it;
                    break;
                }
            }
            let candidate = &self.s.x;
            let step = candidate
                .iter()
                .zip(&x)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            let value = true_objective(&self.s, candidate);
            if value < objective {
                objective = value;
                x.clone_from(candidate);
                #[cfg(test)]
                self.scp_trace.push(x.clone());
            } else {
                delta *= 0.5;
            }
            if step < STEP_TOL {
                break;
            }
        }
        self.s.cons.rows.truncate(base_rows);
        self.s.x = x;
        iterations
    }
}

/// Plan Z as a result: `fallback` says why (`None` when plan Z was requested).
fn plan_z_result(request: &PlanRequest, fallback: Option<String>, iterations: u32) -> PlanResult {
    let branch = plan_z(&request.pinned, &request.params);
    let origin = request.pinned[request.params.pin];
    let relative: Vec<f64> = branch.s.iter().map(|s| s - origin).collect();
    PlanResult {
        policy: Policy::Z,
        status: fallback.clone().unwrap_or_else(|| "solved".into()),
        fallback,
        iterations,
        weights: None,
        cost: branch_cost(&relative, &request.params),
        branches: vec![branch],
        solve_time_us: 0,
    }
}

fn plan_valid(request: &PlanRequest, ws: &mut Workspace) -> PlanResult {
    let params = &request.params;
    #[cfg(test)]
    ws.scp_trace.clear();
    #[cfg_attr(not(test), allow(unused_mut))]
    let Some(mut setup) = policies::setup(request) else {
        return plan_z_result(request, None, 0);
    };
    #[cfg(test)]
    if let (Some((a, b)), [first, second]) = (ws.overrides.weights, setup.branches.as_mut_slice()) {
        first.weight = a;
        second.weight = b;
        setup.weights = Some(phantasis_model::Weights { a, b });
    }
    if let Some(reason) = policies::inside_stopping_distance(request, &setup.considered) {
        return plan_z_result(request, Some(reason), 0);
    }
    let layout = Layout {
        n: params.n,
        pin: params.pin,
        branches: setup.branches.len(),
    };
    let frame = Frame::new(&request.pinned, params.ts);
    ws.build(request, &setup, layout, &frame);
    let names: Vec<&str> = setup.branches.iter().map(|b| b.name).collect();
    if !ws.interior_point_only {
        let brake = frame.full_brake(layout, params.a_min);
        if let Some(reason) = ws.s.cons.infeasibility(&brake, &names) {
            return plan_z_result(request, Some(reason), 0);
        }
    }
    ws.assemble_objective(None);
    let exact = setup.branches.iter().all(|b| b.weight > 0.0);
    let exact = ws.unconstrained_reference(layout, exact) && exact;
    let mut iterations = if ws.solve_active_set(exact) {
        #[cfg(test)]
        {
            ws.active_set_solves += 1;
        }
        0
    } else {
        let reference = std::mem::take(&mut ws.s.reference);
        let solved = ws.solve_with_retry(layout, &reference);
        ws.s.reference = reference;
        match solved {
            Ok(it) => it,
            Err((reason, it)) => return plan_z_result(request, Some(reason), it),
        }
    };
    if !ws.s.risk.is_empty() {
        iterations += ws.risk_loop(request, layout);
    }
    if let Some(reason) = ws.s.cons.violation(&ws.s.x, &names) {
        return plan_z_result(request, Some(reason), iterations);
    }
    let x = &ws.s.x;
    let mut total = risk::value(&ws.s.risk, x);
    let branches = setup
        .branches
        .iter()
        .enumerate()
        .map(|(b, spec)| {
            let d = frame.sequence(layout, b, x);
            total += spec.weight * branch_cost(&d, params);
            let (v, a, j) = derivatives(&d, params.ts);
            phantasis_model::Branch {
                name: spec.name.into(),
                weight: spec.weight,
                s: d.iter().map(|d| frame.origin + d).collect(),
                v,
                a,
                j,
            }
        })
        .collect();
    PlanResult {
        policy: request.policy,
        fallback: None,
        status: "solved".into(),
        iterations,
        weights: setup.weights,
        cost: total,
        branches,
        solve_time_us: 0,
    }
}

/// Answers one plan request (`planner.md`): validates it, builds the policy's problem,
/// solves it, and returns the plan, or plan Z with the reason of the fallback.
///
/// Errors are malformed requests only; infeasible problems and failed solves are plan Z.
/// Fallback rules, in order: an object the policy considers already inside the pinned
/// stopping distance; a solve that does not end `Solved` with the fast settings nor once
/// more with clarabel's defaults; a solution that violates a row by more than 1e-6
/// (relative). A requested plan Z is the brake profile with `fallback: None`, status
/// "solved" and 0 iterations. `solve_time_us` is the wall-clock time of the whole call, the
/// only non-deterministic field of the result.
pub fn plan(request: &PlanRequest, workspace: &mut Workspace) -> Result<PlanResult, PlanError> {
    let start = Instant::now();
    validate(request)?;
    let mut result = plan_valid(request, workspace);
    result.solve_time_us = u64::try_from(start.elapsed().as_micros()).unwrap_or(u64::MAX);
    Ok(result)
}

#[cfg(test)]
mod tests {
    use super::*;
    use phantasis_model::{DetectorRates, ObjectPrediction, PlannerParams, Weighting};

    /// The ego at 12 m/s behind an uncertain stationary object 60 m ahead, and a confirmed
    /// lead vehicle 30 m ahead at 10 m/s.
    fn scene(policy: Policy, with_lead: bool) -> PlanRequest {
        let params = PlannerParams::default();
        let n = params.n;
        let pinned = crate::initial_pins(50.0, 12.0, 0.0, &params);
        let mut objects = vec![ObjectPrediction {
            id: 3,
            existence: 0.4,
            mean: vec![110.0; n],
            std: vec![0.5; n],
            speed: vec![0.0; n],
            present: None,
            kind: phantasis_model::ObjectKind::Tracked,
        }];
        if with_lead {
            objects.push(ObjectPrediction {
                id: 8,
                existence: 0.97,
                mean: (0..n).map(|i| 80.0 + 10.0 * i as f64 * params.ts).collect(),
                std: vec![0.3; n],
                speed: vec![10.0; n],
                present: None,
                kind: phantasis_model::ObjectKind::Tracked,
            });
        }
        PlanRequest {
            params,
            detector: DetectorRates::new(0.9, 0.6),
            policy,
            pinned,
            objects,
        }
    }

    fn max_diff(a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn fast_settings_match_a_default_settings_solve() {
        // Plan C without the lead is left out: there clarabel's default equilibration stalls
        // at AlmostSolved (measured), which is why the fast settings are the primary ones.
        let cases = [
            (Policy::A, false),
            (Policy::B, false),
            (Policy::A, true),
            (Policy::B, true),
            (Policy::C, true),
        ];
        for (policy, with_lead) in cases {
            let request = scene(policy, with_lead);
            let fast = plan(&request, &mut Workspace::new()).unwrap();
            let mut ws = Workspace::new();
            ws.overrides.default_only = true;
            let reference = plan(&request, &mut ws).unwrap();
            assert_eq!(fast.status, "solved");
            assert_eq!(reference.status, "solved");
            assert_eq!(fast.branches.len(), reference.branches.len());
            for (f, r) in fast.branches.iter().zip(&reference.branches) {
                let d = max_diff(&f.s, &r.s);
                assert!(d < 1e-6, "{policy:?} lead {with_lead}: s differs by {d}");
            }
            assert!((fast.cost - reference.cost).abs() < 1e-6 * reference.cost.abs());
        }
    }

    #[test]
    fn screened_solves_equal_full_solves() {
        // Scenes from free driving to stopping from 15 m/s 12 m behind a stationary object,
        // with and without the risk term; the full problem is solved with every row. Both are
        // optima of one strictly convex problem: the costs agree to 1e-6 (relative), the
        // positions to 1e-4 m, the accuracy of the interior-point solves themselves (the full
        // fast solve and a default-settings solve differ by up to 3e-4 m in these scenes).
        let params = PlannerParams::default();
        let n = params.n;
        let (mut compared, mut multi_round, mut fallbacks) = (0, 0, 0);
        for (case, (&v0, &a0)) in [0.0, 6.0, 15.0]
            .iter()
            .flat_map(|v| [-2.0, 1.0].iter().map(move |a| (v, a)))
            .enumerate()
        {
            for ahead in [12.0, 30.0, 70.0] {
                for speed in [0.0, 8.0] {
                    for existence in [0.3, 0.95] {
                        for policy in [Policy::A, Policy::B, Policy::C] {
                            let mut request = scene(policy, case % 2 == 0);
                            request.params.risk_weight = if case == 3 { 20.0 } else { 0.0 };
                            request.pinned = crate::initial_pins(50.0, v0, a0, &params);
                            let origin = request.pinned[params.pin];
                            request.objects[0].existence = existence;
                            request.objects[0].speed = vec![speed; n];
                            request.objects[0].mean = (0..n)
                                .map(|i| origin + ahead + speed * i as f64 * params.ts)
                                .collect();
                            let mut ws = Workspace::interior_point_only();
                            let screened = plan(&request, &mut ws).unwrap();
                            if ws.screened_solves > 1 + usize::from(case == 3) {
                                multi_round += 1;
                            }
                            let mut full_ws = Workspace::new();
                            full_ws.overrides.no_screening = true;
                            let full = plan(&request, &mut full_ws).unwrap();
                            assert_eq!(full_ws.screened_solves, 0);
                            assert_eq!(screened.policy, full.policy, "{request:?}");
                            if full.policy == Policy::Z {
                                fallbacks += 1;
                                continue;
                            }
                            for (a, b) in screened.branches.iter().zip(&full.branches) {
                                let d = max_diff(&a.s, &b.s);
                                assert!(d < 1e-4, "s differs by {d} m: {request:?}");
                            }
                            let dc = (screened.cost - full.cost).abs() / full.cost.abs().max(1.0);
                            assert!(dc < 1e-6, "cost differs by {dc} (relative): {request:?}");
                            compared += 1;
                        }
                    }
                }
            }
        }
        // The grid holds solved plans, plans Z, and screened problems that needed rows added.
        assert!(compared > 150, "{compared}");
        assert!(
            fallbacks > 0 && multi_round > 0,
            "{fallbacks} {multi_round}"
        );
    }

    #[test]
    fn active_set_plans_equal_interior_point_plans() {
        // Scenes from free driving to hard stops, with leads and uncertain objects at several
        // distances and speeds: the certified active-set optimum against clarabel's
        // interior-point optimum of the same problem. Both optimize one strictly convex
        // problem; the interior-point solve is accurate to about 1e-8 in the cost.
        let params = PlannerParams::default();
        let n = params.n;
        let (mut certified, mut with_rows, mut interior, mut compared) = (0, 0, 0, 0);
        for (case, (&v0, &a0)) in [0.0, 6.0, 10.0, 15.0]
            .iter()
            .flat_map(|v| [-2.0, 0.0, 1.0].iter().map(move |a| (v, a)))
            .enumerate()
        {
            for ahead in [8.0, 20.0, 21.0, 22.0, 35.0, 50.0, 90.0] {
                for speed in [0.0, 5.0, 12.0] {
                    for policy in [Policy::A, Policy::B, Policy::C] {
                        let mut request = scene(policy, case % 2 == 0);
                        request.pinned = crate::initial_pins(50.0, v0, a0, &params);
                        let origin = request.pinned[params.pin];
                        request.objects[0].existence = if case % 3 == 0 { 0.95 } else { 0.3 };
                        request.objects[0].speed = vec![speed; n];
                        request.objects[0].mean = (0..n)
                            .map(|i| origin + ahead + speed * i as f64 * params.ts)
                            .collect();
                        let mut ws = Workspace::new();
                        let fast = plan(&request, &mut ws).unwrap();
                        let mut ip_ws = Workspace::interior_point_only();
                        let ip = plan(&request, &mut ip_ws).unwrap();
                        assert_eq!(ip_ws.active_set_solves, 0);
                        if fast.policy != Policy::Z && ip.policy == Policy::Z {
                            // clarabel stalled (AlmostSolved) on a problem the certificate
                            // solved: never an infeasible one.
                            let reason = ip.fallback.clone().unwrap_or_default();
                            assert!(reason.starts_with("solver status Almost"), "{reason}");
                            continue;
                        }
                        assert_eq!(
                            fast.policy, ip.policy,
                            "{:?} {:?}",
                            fast.fallback, ip.fallback
                        );
                        if ws.active_set_solves == 1 {
                            certified += 1;
                            assert_eq!(fast.iterations, 0);
                            if ws.active_set_steps.iter().any(|&s| s > 0) {
                                with_rows += 1;
                            }
                        } else {
                            interior += 1;
                        }
                        if ip.policy == Policy::Z {
                            continue;
                        }
                        // clarabel's positions are accurate to a few 1e-4 m here (its
                        // stopping criteria are on the cost and the residuals).
                        for (a, b) in fast.branches.iter().zip(&ip.branches) {
                            let d = max_diff(&a.s, &b.s);
                            assert!(d < 5e-4, "s differs by {d} m: {request:?}");
                        }
                        let dc = (fast.cost - ip.cost) / ip.cost.abs().max(1.0);
                        // The certified optimum is never worse than the interior-point one.
                        assert!(dc < 1e-8, "cost higher by {dc} (relative): {request:?}");
                        assert!(dc > -1e-6, "cost lower by {dc} (relative): {request:?}");
                        compared += 1;
                    }
                }
            }
        }
        // The grid exercises certificates with active rows and problems left to clarabel.
        assert!(compared > 400, "{compared}");
        // (Active cones: see the next test.)
        assert!(
            certified > 500 && with_rows > 400 && interior > 0,
            "{certified} {with_rows} {interior}"
        );
    }

    #[test]
    fn an_active_plan_z_cone_is_certified_and_matches_clarabel() {
        // Plan C at 12 m/s with an uncertain stationary object close ahead: the Plan-Z cone
        // of the shared segment binds (the stopping distance 0.3·12 + 12²/12 = 15.6 m plus
        // d0 = 2 m against lo = ahead - 1.5 m), and the active-set solve certifies it.
        let params = PlannerParams::default();
        let n = params.n;
        let mut hits = 0;
        for ahead in [19.2, 19.3, 19.4, 19.5, 19.6, 19.7, 19.8, 19.9] {
            // (By hand: the cone binds for lo - 2 - 15.6 below s_2..s_3, about ahead < 19.8.)
            let mut request = scene(Policy::C, false);
            request.pinned = crate::initial_pins(50.0, 12.0, 0.0, &params);
            let origin = request.pinned[params.pin];
            request.objects[0].mean = vec![origin + ahead; n];
            let mut ws = Workspace::new();
            let fast = plan(&request, &mut ws).unwrap();
            let ip = plan(&request, &mut Workspace::interior_point_only()).unwrap();
            if ws.active_set_cones.iter().any(|&c| c > 0) {
                hits += 1;
                let dc = (fast.cost - ip.cost) / ip.cost.abs().max(1.0);
                assert!(dc < 1e-8 && dc > -1e-6, "{dc}");
                for (a, b) in fast.branches.iter().zip(&ip.branches) {
                    assert!(max_diff(&a.s, &b.s) < 5e-4);
                }
            }
        }
        assert!(hits >= 3, "{hits}");
    }

    #[test]
    fn plan_c_with_one_weight_zero_is_the_other_plans_shared_segment() {
        let pin = PlannerParams::default().pin;
        let shared = |r: &PlanResult, b: usize| r.branches[b].s[pin + 1..=2 * pin].to_vec();
        for with_lead in [false, true] {
            let a = plan(&scene(Policy::A, with_lead), &mut Workspace::new()).unwrap();
            let b = plan(&scene(Policy::B, with_lead), &mut Workspace::new()).unwrap();
            // The two plans differ, so the comparison below can tell them apart.
            assert!(max_diff(&shared(&a, 0), &shared(&b, 0)) > 1e-3);
            for (weights, expect) in [((1.0, 0.0), &a), ((0.0, 1.0), &b)] {
                let mut ws = Workspace::new();
                ws.overrides.weights = Some(weights);
                let c = plan(&scene(Policy::C, with_lead), &mut ws).unwrap();
                assert_eq!(c.status, "solved");
                assert_eq!(c.branches.len(), 2);
                for branch in 0..2 {
                    let d = max_diff(&shared(&c, branch), &shared(expect, 0));
                    assert!(d < 1e-6, "weights {weights:?}: shared differs by {d}");
                }
            }
        }
    }

    #[test]
    fn a_solve_stopped_before_solved_is_retried_with_default_settings_and_never_accepted() {
        let request = scene(Policy::C, true);
        let normal = plan(&request, &mut Workspace::interior_point_only()).unwrap();
        let mut ws = Workspace::new();
        ws.overrides.default_only = true;
        let default_iterations = plan(&request, &mut ws).unwrap().iterations;
        // The fast solve stops at MaxIterations after 2 iterations; the default re-solve
        // finishes: the plan is the normal one.
        let mut ws = Workspace::interior_point_only();
        ws.overrides.fast_max_iter = Some(2);
        let retried = plan(&request, &mut ws).unwrap();
        assert_eq!(retried.status, "solved");
        assert_eq!(retried.iterations, 2 + default_iterations);
        for (r, n) in retried.branches.iter().zip(&normal.branches) {
            assert!(max_diff(&r.s, &n.s) < 1e-6);
        }
        // Both solves stopped: plan Z, with the statuses in the reason.
        let mut ws = Workspace::interior_point_only();
        ws.overrides.max_iter = Some(2);
        let capped = plan(&request, &mut ws).unwrap();
        assert_eq!(capped.policy, Policy::Z);
        let reason = capped.fallback.clone().unwrap_or_default();
        assert_eq!(
            reason,
            "solver status MaxIterations (with default settings: MaxIterations)"
        );
        assert_eq!(capped.status, reason);
        assert_eq!(capped.iterations, 4);
        assert_eq!(capped.branches[0].name, "Z");
    }

    #[test]
    fn existence_weighting_uses_the_plain_probabilities() {
        // p = 0.4: w_A = 0.6, w_B = 0.4.
        let mut request = scene(Policy::C, true);
        request.params.weighting = Weighting::Existence;
        let w = plan(&request, &mut Workspace::new())
            .unwrap()
            .weights
            .unwrap();
        assert!((w.a - 0.6).abs() < 1e-12 && (w.b - 0.4).abs() < 1e-12);
    }

    #[test]
    fn the_risk_loop_lowers_the_true_objective_at_every_accepted_step() {
        use phantasis_model::prob::TruncatedNormal;
        let mut params = PlannerParams {
            risk_weight: 200.0,
            risk_iterations: 6,
            ..PlannerParams::default()
        };
        params.v_ref = 13.9;
        let n = params.n;
        let pinned = crate::initial_pins(0.0, 12.0, 0.0, &params);
        // A confirmed stationary object 60 m ahead with a wide position distribution: the ego
        // ends near it, where F(s + d_comfort) is between 0 and 1.
        let object = ObjectPrediction {
            id: 1,
            existence: 1.0,
            mean: vec![60.0; n],
            std: vec![2.0; n],
            speed: vec![0.0; n],
            present: None,
            kind: phantasis_model::ObjectKind::Tracked,
        };
        let request = PlanRequest {
            params: params.clone(),
            detector: DetectorRates::new(0.9, 0.1),
            policy: Policy::A,
            pinned: pinned.clone(),
            objects: vec![object],
        };
        let mut ws = Workspace::new();
        let result = plan(&request, &mut ws).unwrap();
        assert_eq!(result.status, "solved");
        // The true objective, written out here: eq. (1) plus w_r Σ F over the free indices.
        let ts = params.ts;
        let objective = |s: &[f64]| {
            let mut total = 0.0;
            for i in 0..n - 3 {
                let v = (s[i + 1] - s[i]) / ts;
                let a = (s[i + 2] - 2.0 * s[i + 1] + s[i]) / (ts * ts);
                let j = (s[i + 3] - 3.0 * s[i + 2] + 3.0 * s[i + 1] - s[i]) / ts.powi(3);
                total += params.w_v * (v - params.v_ref).powi(2)
                    + params.w_a * a * a
                    + params.w_j * j * j;
            }
            for &si in &s[params.pin + 1..] {
                let d = TruncatedNormal {
                    mean: 60.0,
                    std: 2.0,
                    k: params.truncation_k,
                };
                total += params.risk_weight * d.cdf(si + params.d_comfort);
            }
            total
        };
        let layout = Layout {
            n,
            pin: params.pin,
            branches: 1,
        };
        let frame = Frame::new(&pinned, ts);
        let values: Vec<f64> = ws
            .scp_trace
            .iter()
            .map(|x| {
                objective(
                    &frame
                        .sequence(layout, 0, x)
                        .iter()
                        .map(|d| frame.origin + d)
                        .collect::<Vec<_>>(),
                )
            })
            .collect();
        assert!(values.len() >= 2, "no step was accepted: {values:?}");
        for w in values.windows(2) {
            assert!(
                w[1] < w[0],
                "an accepted step raised the objective: {values:?}"
            );
        }
        // The loop gained something over the convex solution without the risk term.
        let improvement = values[0] - objective(&result.branches[0].s);
        assert!(improvement > 1.0, "{values:?}");
        // The reported cost is the true objective of the returned plan.
        let last = *values.last().unwrap_or(&f64::NAN);
        assert!(
            (result.cost - last).abs() < 1e-6 * last.abs(),
            "{} vs {last}",
            result.cost
        );
        assert!((objective(&result.branches[0].s) - last).abs() < 1e-6 * last.abs());
    }
}
