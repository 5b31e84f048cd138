//! The certified active-set solve: the optimum of the problem without an interior-point
//! method, with a Karush-Kuhn-Tucker certificate, or the reason why there is none.
//!
//! With the risk term off the problem is `min ½ xᵀPx + qᵀx` s.t. `a_rᵀx <= b_r` for every
//! linear row r and the Plan-Z cones `t_c(x) >= ‖(u_c(x), w_c(x))‖`, with P positive definite
//! when every branch weight is positive. A Plan-Z cone's `t` and `w` share their variable
//! part (`y ± b_safe`), so the cone is the convex quadratic inequality
//!
//! ```text
//! G_c(x) = u_c(x)² + w_c(x)² - t_c(x)² = 2 (v_i² - 2 b_safe y_i) <= 0,   ∇²G_c = 2 ∇u ∇uᵀ
//! ```
//!
//! (`t >= 0` follows from `G_c <= 0` there). For a working set of rows and cones held as
//! equalities, sequential quadratic programming (Newton's method on the equality-constrained
//! KKT system) solves
//!
//! ```text
//! min ½ xᵀHx + q̃ᵀx   s.t.  a_rᵀx = b_r,   ∇G_c(x̄)ᵀx = ∇G_c(x̄)ᵀx̄ - G_c(x̄),
//! H = P + Σ_c 2 μ_c ∇u_c ∇u_cᵀ,   q̃ = q - Σ_c 2 μ_c (∇u_cᵀx̄) ∇u_c
//! ```
//!
//! with P's banded Cholesky factorization ([`crate::band`]) and the multipliers from the
//! Schur complement `E P⁻¹ Eᵀ` of the working rows, whose Cholesky factor is kept across
//! steps: a row that enters appends one row to it, a row that leaves is removed by a
//! rank-one update. With only rows that is one exact solve. With cones every Newton
//! iteration borders that factor by the cones' linearized rows and, for a cone with
//! `μ > 0`, a row whose curvature `2μ ξ²` enters as `1/(2μ)` on the border's diagonal (the
//! Woodbury identity in bordered form: the cones' curvature is of rank one each). `P⁻¹` of
//! every row's and cone part's gradient is solved once per solve, when it is first needed
//! (a guess's and a batch's side by side), and kept, across the solves of one factorization
//! of P too ([`crate::memo`]): a step costs small dense updates, not
//! new factorizations (without cones, a step whose multipliers drop a member computes no
//! point). Every row is a linear function of at most four variables, whatever it
//! expresses: the solve knows rows only by their terms and bounds.
//!
//! The outer loop drops every member with a negative multiplier, else adds the most
//! violated rows and cones (at most [`BATCH`] at once; a batch that makes the working set
//! dependent is cut back to its most violated member). Of a run of violated rows of one kind
//! and branch at consecutive support points only the peaks are added: a smooth plan that
//! crosses a bound over a run usually touches it at one point, and a whole run held as
//! equalities has most of it dropped again (a run that is active throughout, as when the
//! plan follows a lead at its gap, is filled from its peaks in a few steps). A
//! point is returned only when the KKT conditions of the full problem hold: every row and
//! cone satisfied to a thousandth of the acceptance tolerance, every multiplier nonnegative,
//! the members of the working set active, and the stationarity residual `Px + q + Σ λ_r a_r +
//! Σ μ_c ∇G_c(x)` below [`STAT_TOL`] relative to the gradient's terms (the rows and cones
//! outside the working set are those the last step's scan found satisfied at the same
//! point, by the same test). The problem is convex, so that point is its optimum. Anything else (dependent rows, Newton not converging, no
//! certificate within [`MAX_STEPS`] changes) is a [`NoCertificate`] and the interior-point
//! solve takes over.
//!
//! **Warm start.** The loop may start from a guessed working set: the previous plan's, each
//! member found again by what it expresses and where (its kind, branch and support index,
//! shifted by the pinned steps). A guess that is right costs one solve; a wrong one is
//! corrected by the same loop (or dropped, when it is dependent). The answer does not depend
//! on the guess: unless the factor of the final working set was built by adding its rows in
//! sorted order only and there is no cone, the final working set is factored once more in
//! sorted order and solved (with cones, by Newton's method from the unconstrained minimizer
//! with zero multipliers; during the search Newton continues from the current point), so
//! the returned point is a function of the final working set alone, which the certificate
//! makes the optimal one. A guess that certifies as it is, its rows in sorted order, was
//! solved exactly so (the first solve starts from the unconstrained minimizer with zero
//! multipliers) and is not solved again.

use crate::band::Band;
use crate::constraints::{Cone, Constraints, Kind, Row};
use crate::grid::Lin;
use crate::memo::Memo;

/// Working-set changes before the interior-point solve takes over.
pub(crate) const MAX_STEPS: usize = 60;

/// Most rows or cones added to the working set in one step.
const BATCH: usize = 8;

/// Newton iterations per working set.
const NEWTON_STEPS: usize = 12;

/// Newton's method has converged when its step is below this, relative to the point's size
/// (with every working cone active).
const NEWTON_TOL: f64 = 1e-7;

/// A row or cone counts as satisfied when it exceeds its bound by at most this, relative to
/// the magnitude of its terms (a thousandth of the acceptance tolerance).
const FEAS_TOL: f64 = 1e-9;

/// A multiplier counts as nonnegative above `-DUAL_TOL · max(1, max |λ|)`.
const DUAL_TOL: f64 = 1e-10;

/// Largest stationarity residual, relative to the largest term of the gradient,
/// `1 + max |q| + max |Px| + max |λ a|` (the accuracy of the factorization of P).
pub(crate) const STAT_TOL: f64 = 1e-8;

/// Most terms of one equality row: a row's four, or a cone's `∇G` over the union of its
/// parts' terms.
const TERMS: usize = 12;

/// Why the active-set solve returned no certificate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoCertificate {
    /// It does not apply: the risk term is on, a branch weight is 0 (P is singular), a cone
    /// is not of the Plan-Z shape, or P's factorization failed.
    NotApplicable,
    /// The working set became linearly dependent (its Schur complement is not positive
    /// definite) and no smaller batch was left to try.
    Dependent,
    /// Newton's method on a working set with cones did not converge.
    Newton,
    /// More than `MAX_STEPS` working-set changes.
    Steps,
    /// Every row and cone holds, but a member of the working set is not active or the
    /// stationarity residual is above its tolerance.
    Kkt,
}

/// The objective's data: P (upper triangle, CSC), q, and the unconstrained minimizer.
pub(crate) struct Objective<'a> {
    /// CSC column pointers of P's upper triangle.
    pub colptr: &'a [usize],
    /// CSC row indices.
    pub rowval: &'a [usize],
    /// Values.
    pub values: &'a [f64],
    /// Linear term.
    pub q: &'a [f64],
    /// `-P⁻¹q`.
    pub x0: &'a [f64],
}

impl Objective<'_> {
    /// `P x` into `out`.
    fn p_times(&self, x: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for c in 0..x.len() {
            for k in self.colptr[c]..self.colptr[c + 1] {
                let (r, v) = (self.rowval[k], self.values[k]);
                out[r] += v * x[c];
                if r != c {
                    out[c] += v * x[r];
                }
            }
        }
    }
}

/// A member of the working set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Member {
    /// A linear row, by index.
    Row(usize),
    /// A cone, by index.
    Cone(usize),
}

/// What a member of a working set expresses, to find it again in the next problem.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Key {
    Row {
        kind: Kind,
        branch: usize,
        index: usize,
    },
    Cone {
        kind: Kind,
        index: usize,
    },
}

/// A remembered working set: the problem family it belongs to, the shared points of the plan
/// it solved (absolute, `s_P..=s_2P`) and its members.
#[derive(Debug, Default)]
struct Memory {
    family: u64,
    used: u64,
    shared: Vec<f64>,
    keys: Vec<Key>,
}

/// Working sets remembered for warm starts, one per problem family.
const MEMORIES: usize = 4;

/// A sparse equality row: its terms and right-hand side.
#[derive(Debug, Clone, Copy)]
struct Sparse {
    len: usize,
    cols: [usize; TERMS],
    coefs: [f64; TERMS],
}

impl Sparse {
    const EMPTY: Sparse = Sparse {
        len: 0,
        cols: [0; TERMS],
        coefs: [0.0; TERMS],
    };

    fn of(lin: &Lin) -> Sparse {
        let mut s = Sparse::EMPTY;
        s.add(lin, 1.0);
        s
    }

    /// Adds `scale` times the variable part of `lin`.
    fn add(&mut self, lin: &Lin, scale: f64) {
        for (c, a) in lin.terms() {
            match self.cols[..self.len].iter().position(|&k| k == c) {
                Some(k) => self.coefs[k] += scale * a,
                None => {
                    self.cols[self.len] = c;
                    self.coefs[self.len] = scale * a;
                    self.len += 1;
                }
            }
        }
    }

    fn dot(&self, v: &[f64]) -> f64 {
        self.cols[..self.len]
            .iter()
            .zip(&self.coefs[..self.len])
            .map(|(&c, &a)| a * v[c])
            .sum()
    }
}

/// `Σ a_c v_c` over the terms of `lin` (its variable part at `v`): the same number as
/// [`Sparse::dot`] of [`Sparse::of`] `lin`, whose columns are distinct, without the copy.
fn terms_dot(lin: &Lin, v: &[f64]) -> f64 {
    lin.terms().map(|(c, a)| a * v[c]).sum()
}

/// The multiplier below which a member of the working set leaves it (and above which the
/// certificate counts it nonnegative): `-DUAL_TOL · max(1, max |λ|)` over `mult`, the
/// multipliers of one working set in any order.
fn dual_floor(mult: &[f64]) -> f64 {
    -DUAL_TOL * mult.iter().fold(1.0_f64, |m, l| m.max(l.abs()))
}

/// Whether the violated row `r` (relative excess `e`) is a peak of its run: no row of its
/// kind and branch at the support point before or after it (emitted at most two rows away),
/// outside the working set, exceeds its bound by more; a tie goes to the lower row index.
fn peak(cons: &Constraints, in_rows: &[bool], x: &[f64], r: usize, e: f64) -> bool {
    let row = &cons.rows[r];
    let (branch, index) = row.at;
    (r.saturating_sub(2)..cons.rows.len().min(r + 3)).all(|n| {
        let other = &cons.rows[n];
        let neighbour = n != r
            && !in_rows[n]
            && other.kind == row.kind
            && other.at.0 == branch
            && other.at.1.abs_diff(index) == 1;
        if !neighbour {
            return true;
        }
        let (excess, scale) = other.excess(x);
        let f = excess / scale;
        !(f > e || (f == e && n < r))
    })
}

/// A row's excess over its bound at `x` relative to the scale of [`Row::excess`] when it is
/// beyond the bound; else its (non-positive) excess, whose scale does not matter.
fn row_excess(row: &Row, x: &[f64]) -> f64 {
    let over = row.lin.eval(x) - row.upper;
    if over <= 0.0 {
        return over;
    }
    let (excess, scale) = row.excess(x);
    excess / scale
}

/// A cone's relative excess `G / (1 + t² + u² + w²)` at `x`; 1 when `t < 0` (`G <= 0` with
/// `t >= 0`: a point with `t < 0` violates the cone outright).
fn cone_excess(parts: &[Lin; 3], x: &[f64]) -> f64 {
    let (g, scale) = cone_value(parts, x);
    if parts[0].eval(x) < 0.0 {
        1.0
    } else {
        g / (1.0 + scale)
    }
}

/// Whether a row or cone of relative excess `e` counts as satisfied ([`FEAS_TOL`]; never
/// when `e` is not a number).
fn holds(e: f64) -> bool {
    e <= FEAS_TOL
}

/// `G(x) = u² + w² - t²` of a cone and its scale `t² + u² + w²`.
fn cone_value(parts: &[Lin; 3], x: &[f64]) -> (f64, f64) {
    let [t, u, w] = parts.map(|p| p.eval(x));
    (u * u + w * w - t * t, t * t + u * u + w * w)
}

/// True when a cone's `t` and `w` have the same variable part (`∇²G = 2 ∇u ∇uᵀ`).
fn plan_z_shaped(parts: &[Lin; 3]) -> bool {
    let (t, w) = (&parts[0], &parts[2]);
    t.len == w.len && t.terms().zip(w.terms()).all(|(a, b)| a == b)
}

/// Reusable buffers of the active-set solve; after the first solves of a layout none of its
/// calls allocates.
#[derive(Default)]
pub(crate) struct ActiveSet {
    /// The working set, sorted, and the multipliers in its order (after each solve).
    work: Vec<Member>,
    mult: Vec<f64>,
    /// Whether each row or cone is in the working set.
    in_rows: Vec<bool>,
    in_cones: Vec<bool>,
    /// The working rows in the order of the factor `lead_l`, and their multipliers.
    lead: Vec<usize>,
    lead_nu: Vec<f64>,
    /// The Cholesky factor of `E P⁻¹ Eᵀ` of the working rows (row-major, stride `stride`).
    lead_l: Vec<f64>,
    stride: usize,
    /// Whether `lead_l` was built by appending rows in sorted order only.
    lead_sorted: bool,
    /// The working cones, sorted, and their multipliers.
    cones: Vec<usize>,
    cone_mu: Vec<f64>,
    /// The rows and cones added by the last batch, most violated first.
    batch: Vec<Member>,
    /// The guessed working set of a warm start.
    guess: Vec<Member>,
    /// The bordering rows of a Newton iteration with cones: sparse rows, `P⁻¹` of each
    /// (`m × nvar`), the extra diagonal (`1/(2μ)` of a curvature row), right-hand sides.
    border: Vec<Sparse>,
    border_z: Vec<f64>,
    border_d: Vec<f64>,
    border_f: Vec<f64>,
    /// `L⁻¹ S_lead,border` (`m × k`) and the factor of the border's Schur block (`m × m`).
    border_b: Vec<f64>,
    border_l: Vec<f64>,
    /// Right-hand sides and solutions.
    g: Vec<f64>,
    h: Vec<f64>,
    /// `P⁻¹ ∇f` of the rows and cone parts met so far in this solve: the slot of each
    /// (rows, then three per cone) and the data.
    cache_slot: Vec<u32>,
    cache: Vec<f64>,
    /// `P⁻¹ ∇f` kept across the solves of one factorization of P.
    memo: Memo,
    /// `x_q`, the point before an update, scratch rows.
    xq: Vec<f64>,
    grad: Vec<f64>,
    row: Vec<f64>,
    /// The point and multipliers before the final solve.
    last_x: Vec<f64>,
    last_work: Vec<Member>,
    last_mult: Vec<f64>,
    /// The violated rows and cones of a step, with their relative excess.
    candidates: Vec<(Member, f64)>,
    /// Remembered working sets.
    memories: Vec<Memory>,
    clock: u64,
}

/// What is known of a point's feasibility before [`ActiveSet::certified`] checks it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scanned {
    /// Nothing: every row and cone is checked.
    None,
    /// A step's scan for violated rows and cones found none outside the working set at this
    /// very point.
    Others,
}

/// Where Newton's method on a working set with cones starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Start {
    /// From the current point and multipliers (0 for new members): the search.
    Path,
    /// From the unconstrained minimizer with zero multipliers: the returned point, a
    /// function of the working set alone.
    Canonical,
}

/// The gradient cache's key of part `part` (`t`, `u`, `w`) of cone `c`: the rows' keys are
/// their indices, the cones' parts follow them, three per cone.
fn part_key(cons: &Constraints, c: usize, part: usize) -> usize {
    cons.rows.len() + 3 * c + part
}

/// No cached `P⁻¹ a_r`.
const UNCACHED: u32 = u32::MAX;

/// A new row whose pivot in the factor of `E P⁻¹ Eᵀ` is below this fraction of its diagonal
/// entry is linearly dependent on the working rows.
const DEPENDENT: f64 = 1e-12;

impl ActiveSet {
    /// The optimum into `x` and the number of working-set changes, or why there is no
    /// certificate (see the module docs). `p` is P's factorization (exact, no
    /// regularization), `factor` a number that names it (a new one for every new
    /// factorization: the solved gradients of the last solves are kept while it stays); the
    /// solve starts from the working set [`ActiveSet::recall`] guessed.
    pub fn solve(
        &mut self,
        (p, factor): (&mut Band, u64),
        obj: &Objective<'_>,
        cons: &Constraints,
        x: &mut Vec<f64>,
    ) -> Result<usize, NoCertificate> {
        if !cons.cones.iter().all(|c| plan_z_shaped(&c.parts)) {
            return Err(NoCertificate::NotApplicable);
        }
        let nvar = obj.x0.len();
        x.clear();
        x.extend_from_slice(obj.x0);
        // The previous solve's members index its own problem: forget them first.
        self.lead.clear();
        self.cones.clear();
        self.in_rows.clear();
        self.in_rows.resize(cons.rows.len(), false);
        self.in_cones.clear();
        self.in_cones.resize(cons.cones.len(), false);
        self.cache_slot.clear();
        self.cache_slot
            .resize(cons.rows.len() + 3 * cons.cones.len(), UNCACHED);
        self.cache.clear();
        self.memo.keep_for(factor, nvar);
        self.stride = nvar + 3 * cons.cones.len() + 1;
        self.clear_work();
        let mut warm = !self.guess.is_empty();
        // The guess's gradients are solved side by side first.
        let guess = std::mem::take(&mut self.guess);
        self.prefetch(p, cons, &guess, nvar);
        self.guess = guess;
        for k in 0..self.guess.len() {
            let m = self.guess[k];
            self.add(p, cons, m, nvar);
        }
        self.guess.clear();
        for step in 0..=MAX_STEPS {
            if let Err(fail) = self.solve_working(p, obj, cons, x, Start::Path) {
                if warm {
                    // A guess that does not solve: start cold.
                    warm = false;
                    self.clear_work();
                    x.copy_from_slice(obj.x0);
                    continue;
                }
                // A batch that made the working set dependent: keep its most violated member.
                if fail != NoCertificate::Dependent || self.batch.len() <= 1 {
                    return Err(fail);
                }
                for k in 1..self.batch.len() {
                    let m = self.batch[k];
                    self.drop_member(m);
                }
                self.batch.truncate(1);
                continue;
            }
            warm = false;
            // Every member with a negative multiplier leaves at once.
            let floor = dual_floor(&self.mult);
            let mut dropped = false;
            for j in 0..self.work.len() {
                if self.mult[j] < floor {
                    let m = self.work[j];
                    self.drop_member(m);
                    dropped = true;
                }
            }
            if dropped {
                self.batch.clear();
                continue;
            }
            self.candidates.clear();
            for (r, row) in cons.rows.iter().enumerate() {
                if self.in_rows[r] {
                    continue;
                }
                let e = row_excess(row, x);
                if !holds(e) {
                    self.candidates.push((Member::Row(r), e));
                }
            }
            for (c, cone) in cons.cones.iter().enumerate() {
                if self.in_cones[c] {
                    continue;
                }
                let e = cone_excess(&cone.parts, x);
                if !holds(e) {
                    self.candidates.push((Member::Cone(c), e));
                }
            }
            if self.candidates.is_empty() {
                // The scan above found every other row and cone satisfied at x; the
                // canonical point, if there is one, is certified in full.
                return if self.canonical(p, obj, cons, x, nvar, step == 0)
                    || self.certified(obj, cons, x, Scanned::Others)
                {
                    Ok(step)
                } else {
                    Err(NoCertificate::Kkt)
                };
            }
            if step == MAX_STEPS {
                return Err(NoCertificate::Steps);
            }
            // A run of violated rows of one kind and branch at consecutive support points
            // sends only its peaks (see the module docs).
            let in_rows = &self.in_rows;
            self.candidates.retain(|&(m, e)| match m {
                Member::Row(r) => peak(cons, in_rows, x, r, e),
                Member::Cone(_) => true,
            });
            // The most violated peaks and cones (at most BATCH), most violated first; a row
            // dependent on the working rows waits (the first of a batch that is dependent
            // ends the solve).
            self.candidates
                .sort_unstable_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
            let wanted = self.candidates.len().min(BATCH);
            // Their gradients are solved side by side first.
            let mut batch = std::mem::take(&mut self.batch);
            batch.clear();
            batch.extend(self.candidates[..wanted].iter().map(|c| c.0));
            self.prefetch(p, cons, &batch, nvar);
            batch.clear();
            self.batch = batch;
            for k in 0..wanted {
                let m = self.candidates[k].0;
                if self.add(p, cons, m, nvar) {
                    self.batch.push(m);
                } else if k == 0 {
                    return Err(NoCertificate::Dependent);
                }
            }
        }
        Err(NoCertificate::Steps)
    }

    /// Empties the working set.
    fn clear_work(&mut self) {
        for &r in &self.lead {
            self.in_rows[r] = false;
        }
        for &c in &self.cones {
            self.in_cones[c] = false;
        }
        self.lead.clear();
        self.lead_nu.clear();
        self.lead_l.clear();
        self.lead_sorted = true;
        self.cones.clear();
        self.cone_mu.clear();
        self.work.clear();
        self.mult.clear();
        self.batch.clear();
    }

    /// The point of the final working set alone: the factor of its rows built again in
    /// sorted order and, with cones, Newton's method from the unconstrained minimizer
    /// (see the module docs); true when that point is certified, else the search's point
    /// (and working set and multipliers) stays. Nothing to do when the factor was built in
    /// sorted order and there is no cone, or the working set is the `first` one solved (the
    /// guess, from the unconstrained minimizer with zero multipliers, as the canonical solve
    /// would start).
    fn canonical(
        &mut self,
        p: &mut Band,
        obj: &Objective<'_>,
        cons: &Constraints,
        x: &mut [f64],
        nvar: usize,
        first: bool,
    ) -> bool {
        if self.lead_sorted && (self.cones.is_empty() || first) {
            return false;
        }
        self.last_x.clear();
        self.last_x.extend_from_slice(x);
        self.last_work.clear();
        self.last_work.extend_from_slice(&self.work);
        self.last_mult.clear();
        self.last_mult.extend_from_slice(&self.mult);
        // The working set, sorted: its rows first, then its cones.
        self.clear_work();
        let mut ok = true;
        for k in 0..self.last_work.len() {
            let m = self.last_work[k];
            ok &= self.add(p, cons, m, nvar);
        }
        if ok
            && self
                .solve_working(p, obj, cons, x, Start::Canonical)
                .is_ok()
            && self.certified(obj, cons, x, Scanned::None)
        {
            return true;
        }
        x.copy_from_slice(&self.last_x);
        self.work.clear();
        self.work.extend_from_slice(&self.last_work);
        self.mult.clear();
        self.mult.extend_from_slice(&self.last_mult);
        false
    }

    /// Adds a row or cone to the working set; for a row, extends the factor of
    /// `E P⁻¹ Eᵀ` by its row. False (nothing added) when the row is linearly dependent on
    /// the working rows.
    fn add(&mut self, p: &mut Band, cons: &Constraints, m: Member, nvar: usize) -> bool {
        match m {
            Member::Cone(c) => {
                if !self.in_cones[c] {
                    let at = self.cones.partition_point(|&k| k < c);
                    self.cones.insert(at, c);
                    self.cone_mu.insert(at, 0.0);
                    self.in_cones[c] = true;
                    for (part, lin) in cons.cones[c].parts.iter().enumerate() {
                        self.gradient_slot(p, part_key(cons, c, part), lin, nvar);
                    }
                }
                true
            }
            Member::Row(r) => {
                if self.in_rows[r] {
                    return true;
                }
                let slot = self.gradient_slot(p, r, &cons.rows[r].lin, nvar);
                let k = self.lead.len();
                let st = self.stride;
                // The new row of S: e_jᵀ P⁻¹ e_r for the working rows j, and its diagonal.
                let z = &self.cache[slot * nvar..(slot + 1) * nvar];
                let diag = terms_dot(&cons.rows[r].lin, z);
                self.row.clear();
                for j in 0..k {
                    self.row.push(terms_dot(&cons.rows[self.lead[j]].lin, z));
                }
                // Forward substitution with the factor.
                for j in 0..k {
                    let l_j = &self.lead_l[j * st..j * st + j];
                    let v = l_j
                        .iter()
                        .zip(&self.row[..j])
                        .fold(self.row[j], |v, (l, r)| v - l * r);
                    self.row[j] = v / self.lead_l[j * st + j];
                }
                let pivot = diag - self.row.iter().map(|v| v * v).sum::<f64>();
                if !pivot.is_finite() || pivot <= DEPENDENT * diag.abs() {
                    return false;
                }
                if self.lead_l.len() < (k + 1) * st {
                    self.lead_l.resize((k + 1) * st, 0.0);
                }
                self.lead_l[k * st..k * st + k].copy_from_slice(&self.row);
                self.lead_l[k * st + k] = pivot.sqrt();
                if self.lead.last().is_some_and(|&last| last > r) {
                    self.lead_sorted = false;
                }
                self.lead.push(r);
                self.lead_nu.push(0.0);
                self.in_rows[r] = true;
                true
            }
        }
    }

    /// Removes a row (with a rank-one update of the factor) or a cone from the working set.
    fn drop_member(&mut self, m: Member) {
        match m {
            Member::Cone(c) => {
                if let Ok(at) = self.cones.binary_search(&c) {
                    self.cones.remove(at);
                    self.cone_mu.remove(at);
                    self.in_cones[c] = false;
                }
            }
            Member::Row(r) => {
                let Some(p) = self.lead.iter().position(|&l| l == r) else {
                    return;
                };
                let (k, st) = (self.lead.len(), self.stride);
                // Rows below p lose column p: L22 L22ᵀ + l lᵀ with l that column.
                self.row.clear();
                for i in p + 1..k {
                    self.row.push(self.lead_l[i * st + p]);
                }
                for i in p + 1..k {
                    // Row i moves up a row, without its column p.
                    self.lead_l.copy_within(i * st..i * st + p, (i - 1) * st);
                    self.lead_l
                        .copy_within(i * st + p + 1..=i * st + i, (i - 1) * st + p);
                }
                // Rank-one update of the trailing block (rows and columns p..k-1) by Givens
                // rotations. The factor after a drop guides the search; the answer is solved
                // from a factor built again (see `canonical`; the search's point is kept
                // only when that one does not certify). The rotations need no `hypot`'s
                // care for overflow, and divide once per column.
                for t in 0..k - 1 - p {
                    let d = p + t;
                    let (l, v) = (self.lead_l[d * st + d], self.row[t]);
                    let rr = (l * l + v * v).sqrt();
                    let (c, s, inv_c) = (rr / l, v / l, l / rr);
                    self.lead_l[d * st + d] = rr;
                    for u in t + 1..k - 1 - p {
                        let i = p + u;
                        let lid = (self.lead_l[i * st + d] + s * self.row[u]) * inv_c;
                        self.row[u] = c * self.row[u] - s * lid;
                        self.lead_l[i * st + d] = lid;
                    }
                }
                self.lead.remove(p);
                self.lead_nu.remove(p);
                self.lead_l.truncate((k - 1) * st);
                self.in_rows[r] = false;
                self.lead_sorted = false;
            }
        }
    }

    /// The working set, sorted, with its multipliers, from the rows and cones.
    fn sync(&mut self) {
        self.work.clear();
        self.mult.clear();
        for (j, &r) in self.lead.iter().enumerate() {
            self.work.push(Member::Row(r));
            self.mult.push(self.lead_nu[j]);
        }
        for (j, &c) in self.cones.iter().enumerate() {
            self.work.push(Member::Cone(c));
            self.mult.push(self.cone_mu[j]);
        }
        // Sort the pairs by member (rows first, by index; then cones).
        for i in 1..self.work.len() {
            let mut j = i;
            while j > 0 && self.work[j - 1] > self.work[j] {
                self.work.swap(j - 1, j);
                self.mult.swap(j - 1, j);
                j -= 1;
            }
        }
    }

    /// The KKT certificate at `x`: every row and cone satisfied, every multiplier
    /// nonnegative, every member active, stationarity.
    fn certified(
        &mut self,
        obj: &Objective<'_>,
        cons: &Constraints,
        x: &[f64],
        scanned: Scanned,
    ) -> bool {
        let floor = dual_floor(&self.mult);
        let row_holds = |row: &Row| holds(row_excess(row, x));
        let cone_holds = |cone: &Cone| holds(cone_excess(&cone.parts, x));
        let feasible = match scanned {
            Scanned::None => cons.rows.iter().all(row_holds) && cons.cones.iter().all(cone_holds),
            // A row or cone outside the working set that the step's scan let pass holds:
            // the scan's test at the same point is this one (`holds`).
            Scanned::Others => self.work.iter().all(|m| match *m {
                Member::Row(r) => row_holds(&cons.rows[r]),
                Member::Cone(c) => cone_holds(&cons.cones[c]),
            }),
        };
        feasible
            && self.mult.iter().all(|&l| l >= floor)
            && self.members_active(cons, x)
            && self.stationary(obj, cons, x)
    }

    /// Every member of the working set holds as an equality (to [`FEAS_TOL`]).
    fn members_active(&self, cons: &Constraints, x: &[f64]) -> bool {
        self.work.iter().all(|m| match *m {
            Member::Row(r) => {
                let (excess, scale) = cons.rows[r].excess(x);
                excess.abs() <= FEAS_TOL * scale
            }
            Member::Cone(c) => {
                let (g, scale) = cone_value(&cons.cones[c].parts, x);
                g.abs() <= FEAS_TOL * (1.0 + scale)
            }
        })
    }

    /// Cones in the working set of the last solve.
    pub fn active_cones(&self) -> usize {
        self.work
            .iter()
            .filter(|m| matches!(m, Member::Cone(_)))
            .count()
    }

    /// The cache slot of `P⁻¹ ∇f` for a row or a cone part, solved on first use (or taken
    /// from the memo): rows by index, a cone's parts `(t, u, w)` after every row.
    fn gradient_slot(&mut self, p: &mut Band, key: usize, lin: &Lin, nvar: usize) -> usize {
        if let Some(slot) = self.recalled(key, lin, nvar) {
            return slot;
        }
        let at = self.cache.len();
        let slot = self.stage(key, lin, nvar);
        if self.cache.len() > at {
            p.solve(&mut self.cache[at..]);
            self.memo.put(lin, &self.cache[at..]);
        }
        slot
    }

    /// Solves `P⁻¹ ∇f` of every row and cone part of `members` that has none cached yet (nor
    /// in the memo), side by side: the values [`ActiveSet::gradient_slot`] would solve one at
    /// a time.
    fn prefetch(&mut self, p: &mut Band, cons: &Constraints, members: &[Member], nvar: usize) {
        // The memo's first, so that the gradients left to solve follow each other.
        self.each_gradient(cons, members, |s, key, lin| {
            s.recalled(key, lin, nvar);
        });
        let at = self.cache.len();
        self.each_gradient(cons, members, |s, key, lin| {
            s.stage(key, lin, nvar);
        });
        if self.cache.len() == at {
            return;
        }
        p.solve_many(&mut self.cache[at..]);
        let first = at / nvar;
        self.each_gradient(cons, members, |s, key, lin| {
            let slot = s.cache_slot[key] as usize;
            if slot >= first {
                s.memo.put(lin, &s.cache[slot * nvar..(slot + 1) * nvar]);
            }
        });
    }

    /// `f(self, key, gradient)` for every row and cone part of `members`.
    fn each_gradient(
        &mut self,
        cons: &Constraints,
        members: &[Member],
        mut f: impl FnMut(&mut Self, usize, &Lin),
    ) {
        for &m in members {
            match m {
                Member::Row(r) => f(self, r, &cons.rows[r].lin),
                Member::Cone(c) => {
                    for (part, lin) in cons.cones[c].parts.iter().enumerate() {
                        f(self, part_key(cons, c, part), lin);
                    }
                }
            }
        }
    }

    /// The slot of `key` if it has one or the memo holds its gradient's `P⁻¹ ∇f` (copied
    /// into a new slot).
    fn recalled(&mut self, key: usize, lin: &Lin, nvar: usize) -> Option<usize> {
        let slot = self.cache_slot[key];
        if slot != UNCACHED {
            return Some(slot as usize);
        }
        let solved = self.memo.get(lin)?;
        let at = self.cache.len();
        self.cache.extend_from_slice(solved);
        let slot = at / nvar;
        self.cache_slot[key] = u32::try_from(slot).unwrap_or(UNCACHED);
        Some(slot)
    }

    /// The slot of `key`: its cached one, or a new one holding `∇f` of `lin`, to be solved.
    fn stage(&mut self, key: usize, lin: &Lin, nvar: usize) -> usize {
        let slot = self.cache_slot[key];
        if slot != UNCACHED {
            return slot as usize;
        }
        let at = self.cache.len();
        self.cache.resize(at + nvar, 0.0);
        let out = &mut self.cache[at..at + nvar];
        for (c, a) in lin.terms() {
            out[c] += a;
        }
        let slot = at / nvar;
        self.cache_slot[key] = u32::try_from(slot).unwrap_or(UNCACHED);
        slot
    }

    /// The working set's equality-constrained problem (see the module docs): with rows only
    /// one exact solve with the factor of `E P⁻¹ Eᵀ`; with cones Newton's method, each
    /// iteration bordering that factor by the cones' linearized rows and, for a cone with
    /// `μ > 0`, a row `ξ = ∇uᵀx` whose curvature `2μ ξ²` enters as `1/(2μ)` on the
    /// border's diagonal (the Woodbury identity in bordered form). Every solve is one with P
    /// of a gradient kept for the whole solve. Leaves the point in `x` and the multipliers
    /// in the working set's order.
    fn solve_working(
        &mut self,
        _p: &mut Band,
        obj: &Objective<'_>,
        cons: &Constraints,
        x: &mut [f64],
        start: Start,
    ) -> Result<(), NoCertificate> {
        let nvar = x.len();
        let (k, st) = (self.lead.len(), self.stride);
        if start == Start::Canonical || self.cones.is_empty() {
            self.cone_mu.iter_mut().for_each(|m| *m = 0.0);
            x.copy_from_slice(obj.x0);
        }
        self.xq.resize(nvar, 0.0);
        for _ in 0..NEWTON_STEPS {
            // x_q = -P⁻¹ q̃ = x0 + Σ 2μ (∇uᵀx̄) P⁻¹∇u; the border rows.
            self.xq.copy_from_slice(obj.x0);
            self.border.clear();
            self.border_d.clear();
            self.border_f.clear();
            self.border_z.clear();
            for j in 0..self.cones.len() {
                let (c, mu) = (self.cones[j], self.cone_mu[j]);
                if mu > 0.0 {
                    let u = &cons.cones[c].parts[1];
                    let s = 2.0 * mu * (u.eval(x) - u.constant);
                    let at = self.cache_slot[part_key(cons, c, 1)] as usize * nvar;
                    let g = &self.cache[at..at + nvar];
                    self.xq.iter_mut().zip(g).for_each(|(v, g)| *v += s * g);
                    self.border.push(Sparse::of(u));
                    self.border_d.push(1.0 / (2.0 * mu));
                    self.border_f.push(0.0);
                    self.border_z.extend_from_slice(g);
                }
            }
            for j in 0..self.cones.len() {
                let c = self.cones[j];
                let parts = &cons.cones[c].parts;
                let mut e = Sparse::EMPTY;
                let at = self.border_z.len();
                self.border_z.resize(at + nvar, 0.0);
                for (part, (lin, sign)) in parts.iter().zip([-2.0, 2.0, 2.0]).enumerate() {
                    let scale = sign * lin.eval(x);
                    e.add(lin, scale);
                    let from = self.cache_slot[part_key(cons, c, part)] as usize * nvar;
                    for (b, z) in self.border_z[at..at + nvar]
                        .iter_mut()
                        .zip(&self.cache[from..from + nvar])
                    {
                        *b += scale * z;
                    }
                }
                self.border_f.push(e.dot(x) - cone_value(parts, x).0);
                self.border_d.push(0.0);
                self.border.push(e);
            }
            let m = self.border.len();
            // Right-hand sides: E x_q - f.
            self.g.clear();
            for j in 0..k {
                let row = &cons.rows[self.lead[j]];
                self.g
                    .push(terms_dot(&row.lin, &self.xq) - (row.upper - row.lin.constant));
            }
            self.h.clear();
            for t in 0..m {
                self.h.push(self.border[t].dot(&self.xq) - self.border_f[t]);
            }
            // The bordered factor: B = L⁻¹ S_lead,border, then the border's block.
            self.border_b.clear();
            self.border_b.resize(m * k, 0.0);
            for t in 0..m {
                let zt = &self.border_z[t * nvar..(t + 1) * nvar];
                for j in 0..k {
                    let l_j = &self.lead_l[j * st..j * st + j];
                    let v = l_j
                        .iter()
                        .zip(&self.border_b[t * k..t * k + j])
                        .fold(terms_dot(&cons.rows[self.lead[j]].lin, zt), |v, (l, b)| {
                            v - l * b
                        });
                    self.border_b[t * k + j] = v / self.lead_l[j * st + j];
                }
            }
            self.border_l.clear();
            self.border_l.resize(m * m, 0.0);
            for t in 0..m {
                for u in 0..=t {
                    let zu = &self.border_z[u * nvar..(u + 1) * nvar];
                    let zt = &self.border_z[t * nvar..(t + 1) * nvar];
                    let a = 0.5 * (self.border[t].dot(zu) + self.border[u].dot(zt));
                    let b: f64 = (0..k)
                        .map(|j| self.border_b[t * k + j] * self.border_b[u * k + j])
                        .sum();
                    let d = if t == u { self.border_d[t] } else { 0.0 };
                    self.border_l[t * m + u] = a + d - b;
                }
            }
            if !cholesky_factor_lower(&mut self.border_l, m) {
                return Err(NoCertificate::Dependent);
            }
            // Solve [L 0; Bᵀ Lb] [y; w] = [g; h], then the transposed system.
            for j in 0..k {
                let l_j = &self.lead_l[j * st..j * st + j];
                let v = l_j
                    .iter()
                    .zip(&self.g[..j])
                    .fold(self.g[j], |v, (l, g)| v - l * g);
                self.g[j] = v / self.lead_l[j * st + j];
            }
            for t in 0..m {
                let bt: f64 = (0..k).map(|j| self.border_b[t * k + j] * self.g[j]).sum();
                self.h[t] -= bt;
            }
            cholesky_solve(&self.border_l, &mut self.h, m);
            for j in 0..k {
                let bt: f64 = (0..m).map(|t| self.border_b[t * k + j] * self.h[t]).sum();
                self.g[j] -= bt;
            }
            for j in (0..k).rev() {
                let mut v = self.g[j];
                for l in j + 1..k {
                    v -= self.lead_l[l * st + j] * self.g[l];
                }
                self.g[j] = v / self.lead_l[j * st + j];
            }
            // Without cones the point matters only once no multiplier is negative: a member
            // with one leaves, and the next solve starts from x0 again (as `x` is now).
            if self.cones.is_empty() {
                let floor = dual_floor(&self.g);
                if self.g.iter().any(|&l| l < floor) {
                    self.lead_nu.copy_from_slice(&self.g);
                    self.sync();
                    return Ok(());
                }
            }
            // x = x_q - Σ ν z.
            for j in 0..k {
                let at = self.cache_slot[self.lead[j]] as usize * nvar;
                let nu = self.g[j];
                for (v, z) in self.xq.iter_mut().zip(&self.cache[at..at + nvar]) {
                    *v -= nu * z;
                }
            }
            for t in 0..m {
                let nu = self.h[t];
                for (v, z) in self
                    .xq
                    .iter_mut()
                    .zip(&self.border_z[t * nvar..(t + 1) * nvar])
                {
                    *v -= nu * z;
                }
            }
            if self.xq.iter().any(|v| !v.is_finite()) {
                return Err(NoCertificate::Newton);
            }
            let moved = self
                .xq
                .iter()
                .zip(x.iter())
                .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
            let size = self.xq.iter().fold(1.0_f64, |m, a| m.max(a.abs()));
            x.copy_from_slice(&self.xq);
            self.lead_nu.copy_from_slice(&self.g);
            let curved = m - self.cones.len();
            for j in 0..self.cones.len() {
                self.cone_mu[j] = self.h[curved + j];
            }
            if self.cones.is_empty() {
                self.sync();
                return Ok(());
            }
            // Converged: the cones hold and the step is below the accuracy of the solve
            // (P's conditioning leaves steps of about 1e-9 of the size); the certificate
            // checks the point itself.
            if moved <= NEWTON_TOL * size {
                let active_hold = self.cones.iter().all(|&c| {
                    let (g, scale) = cone_value(&cons.cones[c].parts, x);
                    g.abs() <= FEAS_TOL * (1.0 + scale)
                });
                if active_hold {
                    self.sync();
                    return Ok(());
                }
            }
        }
        Err(NoCertificate::Newton)
    }

    /// The stationarity certificate at `x` with the working set's multipliers.
    fn stationary(&mut self, obj: &Objective<'_>, cons: &Constraints, x: &[f64]) -> bool {
        let nvar = x.len();
        self.grad.clear();
        self.grad.resize(nvar, 0.0);
        obj.p_times(x, &mut self.grad);
        let px = self.grad.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let qmax = obj.q.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        self.grad.iter_mut().zip(obj.q).for_each(|(g, q)| *g += q);
        let mut force = 0.0_f64;
        for (m, &l) in self.work.iter().zip(&self.mult) {
            match *m {
                Member::Row(k) => {
                    for (c, a) in cons.rows[k].lin.terms() {
                        self.grad[c] += l * a;
                        force = force.max((l * a).abs());
                    }
                }
                Member::Cone(c) => {
                    let parts = &cons.cones[c].parts;
                    for (part, sign) in parts.iter().zip([-2.0, 2.0, 2.0]) {
                        let value = part.eval(x);
                        for (col, a) in part.terms() {
                            let f = l * sign * value * a;
                            self.grad[col] += f;
                            force = force.max(f.abs());
                        }
                    }
                }
            }
        }
        let residual = self.grad.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        residual <= STAT_TOL * (1.0 + qmax + px + force)
    }

    /// Guesses the working set of the next [`ActiveSet::solve`] from the one remembered for
    /// `family`: shifted by `pin` steps when the problem's pins `pinned` (absolute) are that
    /// plan's shared points (the closed loop's next plan), else unshifted (the same instant
    /// solved again). Members that the problem does not have are left out.
    pub fn recall(&mut self, family: u64, pinned: &[f64], pin: usize, cons: &Constraints) {
        self.guess.clear();
        let Some(memory) = self.memories.iter().find(|m| m.family == family) else {
            return;
        };
        let carried = memory.shared.len() == pinned.len()
            && memory
                .shared
                .iter()
                .zip(pinned)
                .all(|(a, b)| (a - b).abs() <= 1e-6 * (1.0 + a.abs()));
        let shift = if carried { pin } else { 0 };
        // The keys are in the order of the rows they came from, which the next problem
        // emits in the same order: each search starts after the last row found.
        let mut hint = 0;
        for key in &memory.keys {
            let found = match *key {
                Key::Row {
                    kind,
                    branch,
                    index,
                } => index.checked_sub(shift).and_then(|i| {
                    let n = cons.rows.len();
                    let r = (hint.min(n)..n)
                        .chain(0..hint.min(n))
                        .find(|&r| cons.rows[r].at == (branch, i) && cons.rows[r].kind == kind)?;
                    hint = r + 1;
                    Some(Member::Row(r))
                }),
                Key::Cone { kind, index } => index.checked_sub(shift).and_then(|i| {
                    cons.cones
                        .iter()
                        .position(|c| c.index == i && c.kind == kind)
                        .map(Member::Cone)
                }),
            };
            if let Some(m) = found {
                self.guess.push(m);
            }
        }
    }

    /// Remembers the working set of the last certified solve for `family`, with the plan's
    /// shared points `shared` (absolute, `s_P..=s_2P`).
    pub fn remember(&mut self, family: u64, shared: &[f64], cons: &Constraints) {
        self.clock += 1;
        let slot = match self.memories.iter().position(|m| m.family == family) {
            Some(i) => i,
            None if self.memories.len() < MEMORIES => {
                self.memories.push(Memory::default());
                self.memories.len() - 1
            }
            None => (0..self.memories.len())
                .min_by_key(|&i| self.memories[i].used)
                .unwrap_or(0),
        };
        let memory = &mut self.memories[slot];
        memory.family = family;
        memory.used = self.clock;
        memory.shared.clear();
        memory.shared.extend_from_slice(shared);
        memory.keys.clear();
        memory.keys.extend(self.work.iter().map(|m| match *m {
            Member::Row(r) => Key::Row {
                kind: cons.rows[r].kind,
                branch: cons.rows[r].at.0,
                index: cons.rows[r].at.1,
            },
            Member::Cone(c) => Key::Cone {
                kind: cons.cones[c].kind,
                index: cons.cones[c].index,
            },
        }));
    }

    /// Forgets every remembered working set.
    pub fn forget(&mut self) {
        self.memories.clear();
        self.guess.clear();
    }

    /// The size of the guessed working set (for the statistics).
    pub fn guessed(&self) -> usize {
        self.guess.len()
    }
}

/// Factors a symmetric positive definite `k × k` matrix (row-major, its lower triangle
/// read) in place into its Cholesky factor L; false when it is not numerically positive
/// definite.
fn cholesky_factor_lower(s: &mut [f64], k: usize) -> bool {
    for j in 0..k {
        for i in 0..=j {
            let mut sum = s[j * k + i];
            for l in 0..i {
                sum -= s[j * k + l] * s[i * k + l];
            }
            if i == j {
                if !sum.is_finite() || sum <= 0.0 {
                    return false;
                }
                s[j * k + j] = sum.sqrt();
            } else {
                s[j * k + i] = sum / s[i * k + i];
            }
        }
    }
    true
}

/// Solves `L Lᵀ y = b` in place with the factor of [`cholesky_factor_lower`].
fn cholesky_solve(s: &[f64], b: &mut [f64], k: usize) {
    for j in 0..k {
        let mut sum = b[j];
        for l in 0..j {
            sum -= s[j * k + l] * b[l];
        }
        b[j] = sum / s[j * k + j];
    }
    for j in (0..k).rev() {
        let mut sum = b[j];
        for l in j + 1..k {
            sum -= s[l * k + j] * b[l];
        }
        b[j] = sum / s[j * k + j];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constraints::Row;

    /// The row `x_col <= upper`.
    fn row(col: usize, upper: f64, kind: Kind, index: usize) -> Row {
        Row {
            lin: Lin {
                len: 1,
                cols: [col, 0, 0, 0],
                coefs: [1.0, 0.0, 0.0, 0.0],
                constant: 0.0,
            },
            upper,
            kind,
            at: (0, index),
        }
    }

    /// A gap run over support points 0..12 with a speed row emitted between each two of its
    /// rows: the peaks are the violated gap rows that no gap neighbour outside the working
    /// set exceeds, found here by index from the excess profile itself.
    #[test]
    fn only_the_peaks_of_a_violated_run_are_sent() {
        let n = 12;
        // Two humps of violation (a tie at 8 and 9) and a satisfied stretch between them.
        let x: [f64; 12] = [0.0, 1.0, 3.0, 2.0, 0.0, -1.0, 0.0, 1.0, 2.0, 2.0, 1.0, 0.5];
        let mut rows = Vec::new();
        for i in 0..n {
            rows.push(row(i, 0.0, Kind::Gap(7), i));
            // A speed row far beyond its bound: another kind, never a gap row's neighbour.
            rows.push(row(i, -100.0, Kind::SpeedMax, i));
        }
        let mut cons = Constraints::default();
        cons.rows = rows;
        let excess = |i: usize| x[i] / (1.0 + x[i].abs());
        for working in [None, Some(2)] {
            let mut in_rows = vec![false; cons.rows.len()];
            if let Some(i) = working {
                in_rows[2 * i] = true;
            }
            let got: Vec<usize> = (0..n)
                .filter(|&i| excess(i) > 0.0 && !in_rows[2 * i])
                .filter(|&i| peak(&cons, &in_rows, &x, 2 * i, excess(i)))
                .collect();
            // Local maxima of the profile, the working row left out, ties to the lower index.
            let expect: Vec<usize> = (0..n)
                .filter(|&i| excess(i) > 0.0 && Some(i) != working)
                .filter(|&i| {
                    let beats = |j: usize| {
                        Some(j) != working
                            && (excess(j) > excess(i) || (excess(j) == excess(i) && j < i))
                    };
                    let left = i > 0 && beats(i - 1);
                    let right = i + 1 < n && beats(i + 1);
                    !left && !right
                })
                .collect();
            assert_eq!(got, expect);
            let wanted: &[usize] = if working.is_none() {
                &[2, 8]
            } else {
                &[1, 3, 8]
            };
            assert_eq!(got, wanted);
        }
    }
}
