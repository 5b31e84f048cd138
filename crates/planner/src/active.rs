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
//! with P's banded Cholesky factorization ([`crate::band`]), `H⁻¹` by the Woodbury identity
//! (the cones' curvature is of rank one each), and the multipliers from the Schur complement
//! `S = E H⁻¹ Eᵀ` of the k equality rows E, every row of E sparse (a row's terms, a cone's
//! `∇G`); with only rows H = P and it is one exact solve. `P⁻¹` of every row's and cone
//! part's gradient is solved once per solve, when it enters the working set, and kept: a
//! step costs the Schur complement, not new factorizations. Every row is a linear function of at most four variables,
//! whatever it expresses: the solve knows rows only by their terms and bounds.
//!
//! The outer loop drops the member with the most negative multiplier, else adds the most
//! violated rows and cones (the worse half of the violated ones, at most [`BATCH`] at once; a
//! batch that makes the working set dependent is cut back to its most violated member). A
//! point is returned only when the KKT conditions of the full problem hold: every row and
//! cone satisfied to a thousandth of the acceptance tolerance, every multiplier nonnegative,
//! the members of the working set active, and the stationarity residual `Px + q + Σ λ_r a_r +
//! Σ μ_c ∇G_c(x)` below [`STAT_TOL`] relative to the gradient's terms. The problem is convex,
//! so that point is its optimum. Anything else (dependent rows, Newton not converging, no
//! certificate within [`MAX_STEPS`] changes) is a [`NoCertificate`] and the interior-point
//! solve takes over.
//!
//! **Warm start.** The loop may start from a guessed working set: the previous plan's, each
//! member found again by what it expresses and where (its kind, branch and support index,
//! shifted by the pinned steps). A guess that is right costs one solve; a wrong one is
//! corrected by the same loop (or dropped, when it is dependent). The answer does not depend
//! on the guess: the working set is kept sorted, a working set with rows only has one exact
//! solve, and the final working set with cones is solved once more by Newton's method from
//! the unconstrained minimizer with zero multipliers (during the search Newton continues from
//! the current point), so the returned point is a function of the final working set alone,
//! which the certificate makes the optimal one.

use crate::band::Band;
use crate::constraints::{Constraints, Kind};
use crate::grid::Lin;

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
    Row { kind: Kind, branch: usize, index: usize },
    Cone { kind: Kind, index: usize },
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
    /// The working set, sorted.
    work: Vec<Member>,
    /// Whether each row or cone is in the working set.
    in_rows: Vec<bool>,
    in_cones: Vec<bool>,
    /// Multipliers of the working set, in its order.
    mult: Vec<f64>,
    /// The members added by the last batch, most violated first.
    batch: Vec<Member>,
    /// The guessed working set of a warm start.
    guess: Vec<Member>,
    /// The equality rows of the current Newton step, in the working set's order.
    eq: Vec<Sparse>,
    rhs: Vec<f64>,
    /// `H⁻¹ e` of each equality row (`k × nvar`).
    z: Vec<f64>,
    /// The Schur complement and its Cholesky factor (`k × k`), and the multipliers.
    schur: Vec<f64>,
    nu: Vec<f64>,
    /// `P⁻¹ ∇f` of the rows and cone parts met so far in this solve: the slot of each
    /// (rows, then three per cone) and the data.
    cache_slot: Vec<u32>,
    cache: Vec<f64>,
    /// The working cones with μ > 0 and their `2μ`, the Woodbury matrix `M` (factored) and
    /// its right-hand side.
    curved: Vec<(usize, f64)>,
    woodbury: Vec<f64>,
    t: Vec<f64>,
    xh: Vec<f64>,
    grad: Vec<f64>,
    /// The point and multipliers before the final Newton solve.
    last_x: Vec<f64>,
    last_mult: Vec<f64>,
    /// The violated rows and cones of a step, with their relative excess.
    candidates: Vec<(Member, f64)>,
    /// Remembered working sets.
    memories: Vec<Memory>,
    clock: u64,
}

/// Where Newton's method on a working set starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Start {
    /// From the current point and multipliers (0 for new members): the search.
    Path,
    /// From the unconstrained minimizer with zero multipliers: the returned point, a
    /// function of the working set alone.
    Canonical,
}

/// No cached `P⁻¹ a_r`.
const UNCACHED: u32 = u32::MAX;

impl ActiveSet {
    /// The optimum into `x` and the number of working-set changes, or why there is no
    /// certificate (see the module docs). `p` is P's factorization (exact, no
    /// regularization); the solve starts from the working set [`ActiveSet::recall`] guessed.
    pub fn solve(
        &mut self,
        p: &mut Band,
        obj: &Objective<'_>,
        cons: &Constraints,
        x: &mut Vec<f64>,
    ) -> Result<usize, NoCertificate> {
        if !cons.cones.iter().all(|c| plan_z_shaped(&c.parts)) {
            return Err(NoCertificate::NotApplicable);
        }
        x.clear();
        x.extend_from_slice(obj.x0);
        self.in_rows.clear();
        self.in_rows.resize(cons.rows.len(), false);
        self.in_cones.clear();
        self.in_cones.resize(cons.cones.len(), false);
        self.cache_slot.clear();
        self.cache_slot
            .resize(cons.rows.len() + 3 * cons.cones.len(), UNCACHED);
        self.cache.clear();
        self.work.clear();
        self.mult.clear();
        self.batch.clear();
        let mut warm = !self.guess.is_empty();
        for k in 0..self.guess.len() {
            let m = self.guess[k];
            self.insert(m);
        }
        self.guess.clear();
        for step in 0..=MAX_STEPS {
            if let Err(fail) = self.newton(p, obj, cons, x, Start::Path) {
                if warm {
                    // A guess that does not solve: start cold.
                    warm = false;
                    while let Some(m) = self.work.pop() {
                        self.mark(m, false);
                    }
                    self.mult.clear();
                    x.copy_from_slice(obj.x0);
                    continue;
                }
                // A batch that made the working set dependent: keep its most violated member.
                if fail != NoCertificate::Dependent || self.batch.len() <= 1 {
                    return Err(fail);
                }
                for k in 1..self.batch.len() {
                    let m = self.batch[k];
                    self.remove(m);
                }
                self.batch.truncate(1);
                continue;
            }
            warm = false;
            // Every member with a negative multiplier leaves at once.
            let largest = self.mult.iter().fold(1.0_f64, |m, l| m.max(l.abs()));
            let before = self.work.len();
            let mut j = 0;
            while j < self.work.len() {
                if self.mult[j] < -DUAL_TOL * largest {
                    let m = self.work[j];
                    self.remove(m);
                } else {
                    j += 1;
                }
            }
            if self.work.len() < before {
                self.batch.clear();
                continue;
            }
            self.candidates.clear();
            for (r, row) in cons.rows.iter().enumerate() {
                if self.in_rows[r] {
                    continue;
                }
                // The scale only matters for a row beyond its bound.
                let over = row.lin.eval(x) - row.upper;
                if over <= 0.0 {
                    continue;
                }
                let (excess, scale) = row.excess(x);
                let e = excess / scale;
                if e > FEAS_TOL || e.is_nan() {
                    self.candidates.push((Member::Row(r), e));
                }
            }
            for (c, cone) in cons.cones.iter().enumerate() {
                if self.in_cones[c] {
                    continue;
                }
                let (g, scale) = cone_value(&cone.parts, x);
                // G <= 0 with t >= 0; a point with t < 0 violates the cone outright.
                let t = cone.parts[0].eval(x);
                let e = if t < 0.0 { 1.0 } else { g / (1.0 + scale) };
                if e > FEAS_TOL || e.is_nan() {
                    self.candidates.push((Member::Cone(c), e));
                }
            }
            if self.candidates.is_empty() {
                // The point of the final working set alone: with cones, Newton once more from
                // the unconstrained minimizer (with rows only the last solve was that point).
                if self.active_cones() > 0 {
                    self.last_x.clear();
                    self.last_x.extend_from_slice(x);
                    self.last_mult.clear();
                    self.last_mult.extend_from_slice(&self.mult);
                    if self.newton(p, obj, cons, x, Start::Canonical).is_err()
                        || !self.certified(obj, cons, x)
                    {
                        x.copy_from_slice(&self.last_x);
                        self.mult.clear();
                        self.mult.extend_from_slice(&self.last_mult);
                    }
                }
                return if self.certified(obj, cons, x) {
                    Ok(step)
                } else {
                    Err(NoCertificate::Kkt)
                };
            }
            if step == MAX_STEPS {
                return Err(NoCertificate::Steps);
            }
            // The most violated half of the violated rows and cones (at most BATCH), most
            // violated first.
            self.candidates
                .sort_unstable_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
            let added = self.candidates.len().div_ceil(2).min(BATCH);
            self.batch.clear();
            for k in 0..added {
                let m = self.candidates[k].0;
                self.batch.push(m);
                self.insert(m);
            }
        }
        Err(NoCertificate::Steps)
    }

    fn mark(&mut self, m: Member, on: bool) {
        match m {
            Member::Row(r) => self.in_rows[r] = on,
            Member::Cone(c) => self.in_cones[c] = on,
        }
    }

    /// Adds a member at its place in the sorted working set (its multiplier comes from
    /// the next Newton solve).
    fn insert(&mut self, m: Member) {
        if let Err(at) = self.work.binary_search(&m) {
            self.work.insert(at, m);
            self.mult.insert(at.min(self.mult.len()), 0.0);
            self.mark(m, true);
        }
    }

    /// Removes a member from the working set.
    fn remove(&mut self, m: Member) {
        if let Ok(at) = self.work.binary_search(&m) {
            self.work.remove(at);
            if at < self.mult.len() {
                self.mult.remove(at);
            }
            self.mark(m, false);
        }
    }

    /// The KKT certificate at `x`: every row and cone satisfied, every multiplier
    /// nonnegative, every member active, stationarity.
    fn certified(&mut self, obj: &Objective<'_>, cons: &Constraints, x: &[f64]) -> bool {
        let largest = self.mult.iter().fold(1.0_f64, |m, l| m.max(l.abs()));
        let feasible = cons.rows.iter().all(|row| {
            let over = row.lin.eval(x) - row.upper;
            over <= 0.0 || {
                let (excess, scale) = row.excess(x);
                excess / scale <= FEAS_TOL
            }
        }) && cons.cones.iter().all(|cone| {
            let (g, scale) = cone_value(&cone.parts, x);
            cone.parts[0].eval(x) >= 0.0 && g / (1.0 + scale) <= FEAS_TOL
        });
        feasible
            && self.mult.iter().all(|&l| l >= -DUAL_TOL * largest)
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

    /// The cache slot of `P⁻¹ ∇f` for a row or a cone part, solved on first use: rows by
    /// index, a cone's parts `(t, u, w)` after every row.
    fn gradient_slot(&mut self, p: &mut Band, key: usize, lin: &Lin, nvar: usize) -> usize {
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
        p.solve(out);
        let slot = at / nvar;
        self.cache_slot[key] = u32::try_from(slot).unwrap_or(UNCACHED);
        slot
    }

    /// `P⁻¹` of the variable part of a row or cone part (see [`Self::gradient_slot`]).
    fn gradient(&self, slot: usize, nvar: usize) -> &[f64] {
        &self.cache[slot * nvar..(slot + 1) * nvar]
    }

    /// Newton's method on the working set (see the module docs); leaves the point in `x`
    /// and the multipliers in `self.mult`. `H⁻¹ = P⁻¹ - P⁻¹U (D⁻¹ + UᵀP⁻¹U)⁻¹ UᵀP⁻¹` by the
    /// Woodbury identity, U the `∇u` of the cones with `μ > 0` and `D = diag(2μ)`, so every
    /// solve is one with P of a row's or a cone part's gradient, kept for the whole solve.
    fn newton(
        &mut self,
        p: &mut Band,
        obj: &Objective<'_>,
        cons: &Constraints,
        x: &mut [f64],
        start: Start,
    ) -> Result<(), NoCertificate> {
        let nvar = x.len();
        let k = self.work.len();
        let rows = cons.rows.len();
        let linear = self.work.iter().all(|m| matches!(m, Member::Row(_)));
        if start == Start::Canonical || linear {
            self.mult.clear();
            x.copy_from_slice(obj.x0);
        }
        self.mult.resize(k, 0.0);
        self.z.resize(k * nvar, 0.0);
        self.xh.resize(nvar, 0.0);
        // The cached solves of every member's gradients.
        for j in 0..k {
            match self.work[j] {
                Member::Row(r) => {
                    self.gradient_slot(p, r, &cons.rows[r].lin, nvar);
                }
                Member::Cone(c) => {
                    for (part, lin) in cons.cones[c].parts.iter().enumerate() {
                        self.gradient_slot(p, rows + 3 * c + part, lin, nvar);
                    }
                }
            }
        }
        let mut z = std::mem::take(&mut self.z);
        let mut xh = std::mem::take(&mut self.xh);
        let result = (|| {
            for _ in 0..NEWTON_STEPS {
                // The curvature of the working cones with μ > 0, and M = D⁻¹ + UᵀP⁻¹U.
                self.curved.clear();
                for (m, &mu) in self.work.iter().zip(&self.mult) {
                    if let (Member::Cone(c), true) = (*m, mu > 0.0) {
                        self.curved.push((c, 2.0 * mu));
                    }
                }
                let r = self.curved.len();
                self.woodbury.clear();
                self.woodbury.resize(r * r, 0.0);
                for a in 0..r {
                    let (ca, coef) = self.curved[a];
                    let ua = &cons.cones[ca].parts[1];
                    for b in 0..r {
                        let cb = self.curved[b].0;
                        let pub_ = self.gradient(self.cache_slot[rows + 3 * cb + 1] as usize, nvar);
                        self.woodbury[a * r + b] = ua.eval(pub_) - ua.constant;
                    }
                    self.woodbury[a * r + a] += 1.0 / coef;
                }
                for a in 0..r {
                    for b in 0..a {
                        let m = 0.5 * (self.woodbury[a * r + b] + self.woodbury[b * r + a]);
                        self.woodbury[a * r + b] = m;
                        self.woodbury[b * r + a] = m;
                    }
                }
                if !cholesky_factor(&mut self.woodbury, r) {
                    return Err(NoCertificate::Newton);
                }
                // q̃ = q - Σ 2μ (∇uᵀx̄) ∇u, and x_H = -H⁻¹ q̃.
                xh.copy_from_slice(obj.q);
                for &(c, coef) in &self.curved {
                    let u = &cons.cones[c].parts[1];
                    let s = coef * (u.eval(x) - u.constant);
                    for (col, a) in u.terms() {
                        xh[col] -= s * a;
                    }
                }
                p.solve(&mut xh);
                self.correct(cons, rows, nvar, &mut xh);
                xh.iter_mut().for_each(|v| *v = -*v);
                // The equality rows and H⁻¹ e of each.
                self.eq.clear();
                self.rhs.clear();
                for j in 0..k {
                    let zj = &mut z[j * nvar..(j + 1) * nvar];
                    let (e, f) = match self.work[j] {
                        Member::Row(row) => {
                            let row_ = &cons.rows[row];
                            zj.copy_from_slice(self.gradient(self.cache_slot[row] as usize, nvar));
                            (Sparse::of(&row_.lin), row_.upper - row_.lin.constant)
                        }
                        Member::Cone(c) => {
                            let parts = &cons.cones[c].parts;
                            let mut e = Sparse::EMPTY;
                            zj.fill(0.0);
                            for (part, (lin, sign)) in parts.iter().zip([-2.0, 2.0, 2.0]).enumerate() {
                                let scale = sign * lin.eval(x);
                                e.add(lin, scale);
                                let g = self.gradient(self.cache_slot[rows + 3 * c + part] as usize, nvar);
                                zj.iter_mut().zip(g).for_each(|(z, g)| *z += scale * g);
                            }
                            let f = e.dot(x) - cone_value(parts, x).0;
                            (e, f)
                        }
                    };
                    self.correct(cons, rows, nvar, zj);
                    self.eq.push(e);
                    self.rhs.push(f);
                }
                // The Schur complement S ν = E x_H - f, by Cholesky.
                self.schur.clear();
                self.schur.resize(k * k, 0.0);
                self.nu.clear();
                for j in 0..k {
                    for l in 0..k {
                        let a = self.eq[j].dot(&z[l * nvar..(l + 1) * nvar]);
                        let b = self.eq[l].dot(&z[j * nvar..(j + 1) * nvar]);
                        self.schur[j * k + l] = 0.5 * (a + b);
                    }
                    self.nu.push(self.eq[j].dot(&xh) - self.rhs[j]);
                }
                if !cholesky_factor(&mut self.schur, k) {
                    return Err(NoCertificate::Dependent);
                }
                cholesky_solve(&self.schur, &mut self.nu, k);
                for (l, &nu) in self.nu.iter().enumerate() {
                    for (v, zl) in xh.iter_mut().zip(&z[l * nvar..(l + 1) * nvar]) {
                        *v -= nu * zl;
                    }
                }
                if xh.iter().any(|v| !v.is_finite()) {
                    return Err(NoCertificate::Newton);
                }
                let moved = xh
                    .iter()
                    .zip(x.iter())
                    .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
                let size = xh.iter().fold(1.0_f64, |m, a| m.max(a.abs()));
                x.copy_from_slice(&xh);
                self.mult.copy_from_slice(&self.nu);
                if linear {
                    return Ok(());
                }
                // Converged: the cones hold and the step is below the accuracy of the solve
                // (P's conditioning leaves steps of about 1e-9 of the size); the certificate
                // checks the point itself.
                if moved <= NEWTON_TOL * size {
                    let active_hold = self.work.iter().all(|m| match *m {
                        Member::Row(_) => true,
                        Member::Cone(c) => {
                            let (g, scale) = cone_value(&cons.cones[c].parts, x);
                            g.abs() <= FEAS_TOL * (1.0 + scale)
                        }
                    });
                    if active_hold {
                        return Ok(());
                    }
                }
            }
            Err(NoCertificate::Newton)
        })();
        self.z = z;
        self.xh = xh;
        result
    }

    /// `y ← y - P⁻¹U M⁻¹ Uᵀ y` with the factored `M` of the current Newton iteration: turns
    /// `P⁻¹ v` into `H⁻¹ v`.
    fn correct(&mut self, cons: &Constraints, rows: usize, nvar: usize, y: &mut [f64]) {
        let r = self.curved.len();
        if r == 0 {
            return;
        }
        self.t.clear();
        for &(c, _) in &self.curved {
            let u = &cons.cones[c].parts[1];
            self.t.push(u.eval(y) - u.constant);
        }
        cholesky_solve(&self.woodbury, &mut self.t, r);
        for (a, &(c, _)) in self.curved.iter().enumerate() {
            let g = &self.cache[self.cache_slot[rows + 3 * c + 1] as usize * nvar..][..nvar];
            let ta = self.t[a];
            y.iter_mut().zip(g).for_each(|(y, g)| *y -= ta * g);
        }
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
        for key in &memory.keys {
            let found = match *key {
                Key::Row {
                    kind,
                    branch,
                    index,
                } => index.checked_sub(shift).and_then(|i| {
                    cons.rows
                        .iter()
                        .position(|r| r.at == (branch, i) && r.kind == kind)
                        .map(Member::Row)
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

/// Factors a symmetric positive definite `k × k` matrix `s` (row-major) in place into its
/// Cholesky factor L (lower triangle); false when it is not numerically positive definite.
fn cholesky_factor(s: &mut [f64], k: usize) -> bool {
    for j in 0..k {
        for i in 0..=j {
            let mut sum = s[j * k + i];
            for l in 0..i {
                sum -= s[j * k + l] * s[i * k + l];
            }
            if i == j {
                if !(sum > 0.0) || !sum.is_finite() {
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

/// Solves `L Lᵀ y = b` in place with the factor of [`cholesky_factor`].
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
