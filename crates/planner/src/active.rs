//! The certified active-set solve: the optimum of the QP when its cones are inactive,
//! without an interior-point method.
//!
//! With the risk term off the problem is `min ½ xᵀPx + qᵀx` s.t. `a_rᵀx <= b_r` for every
//! linear row r and the Plan-Z cones, P positive definite when every branch weight is
//! positive. For a working set W of rows held as equalities the optimum is, with
//! `x₀ = -P⁻¹q` the unconstrained minimizer and `z_r = P⁻¹a_r`,
//!
//! ```text
//! S λ = A_W x₀ - b_W,   S_jk = a_jᵀ z_k,   x = x₀ - Σ_k λ_k z_k,
//! ```
//!
//! which satisfies stationarity `Px + q + A_Wᵀλ = 0` by construction. The loop drops the
//! row with the most negative multiplier, else adds the most violated row, else checks the
//! cones. It returns a point only when the Karush-Kuhn-Tucker conditions of the full
//! problem hold: every row and cone satisfied (to a thousandth of the acceptance tolerance),
//! every multiplier nonnegative, the rows of W active. The problem is convex, so that point
//! is its optimum; the cones are inactive there, so their multipliers are 0. Anything else
//! (an active or violated cone, dependent rows, no certificate within [`MAX_STEPS`] steps)
//! returns `None` and the interior-point solve takes over. The working set starts empty and
//! depends on the request only, so the answer does not depend on earlier replans.

use clarabel::qdldl::QDLDLFactorisation;
use nalgebra::{DMatrix, DVector};

use crate::constraints::Constraints;

/// Working-set changes before the interior-point solve takes over.
pub(crate) const MAX_STEPS: usize = 24;

/// A row or cone counts as satisfied when it exceeds its bound by at most this, relative to
/// the magnitude of its terms (a thousandth of the acceptance tolerance).
const FEAS_TOL: f64 = 1e-9;

/// A multiplier counts as nonnegative above `-DUAL_TOL · max(1, max |λ|)`.
const DUAL_TOL: f64 = 1e-12;

/// Reusable buffers of the active-set solve.
#[derive(Default)]
pub(crate) struct ActiveSet {
    /// Rows held as equalities.
    work: Vec<usize>,
    /// `P⁻¹ a_r` of each working row, in the order of `work`.
    z: Vec<Vec<f64>>,
    /// Spare vectors for `z`.
    spare: Vec<Vec<f64>>,
}

impl ActiveSet {
    /// The optimum into `x` and the number of working-set changes, or `None` when no
    /// certificate was found (see the module docs). `ldl` factors P exactly (no
    /// regularization); `x0` is its unconstrained minimizer.
    pub fn solve(
        &mut self,
        ldl: &mut QDLDLFactorisation<f64>,
        x0: &[f64],
        cons: &Constraints,
        x: &mut Vec<f64>,
    ) -> Option<usize> {
        let nvar = x0.len();
        self.spare.append(&mut self.z);
        self.work.clear();
        for step in 0..=MAX_STEPS {
            let k = self.work.len();
            let mut lambda = DVector::<f64>::zeros(k);
            if k > 0 {
                let mut s = DMatrix::<f64>::zeros(k, k);
                let mut r = DVector::<f64>::zeros(k);
                for (j, &rj) in self.work.iter().enumerate() {
                    let row = &cons.rows[rj];
                    r[j] = row.lin.eval(x0) - row.upper;
                    for (l, z) in self.z.iter().enumerate() {
                        s[(j, l)] = row.lin.terms().map(|(c, a)| a * z[c]).sum::<f64>();
                    }
                }
                // S is symmetric positive definite for independent rows; symmetrize the
                // rounding.
                let s = (&s + s.transpose()) * 0.5;
                lambda = s.cholesky()?.solve(&r);
            }
            x.clear();
            x.extend_from_slice(x0);
            for (l, z) in lambda.iter().zip(&self.z) {
                x.iter_mut().zip(z).for_each(|(x, z)| *x -= l * z);
            }
            if x.iter().any(|v| !v.is_finite()) {
                return None;
            }
            let largest = lambda.iter().fold(1.0_f64, |m, l| m.max(l.abs()));
            let negative = lambda
                .iter()
                .enumerate()
                .filter(|(_, &l)| l < -DUAL_TOL * largest)
                .min_by(|a, b| a.1.total_cmp(b.1))
                .map(|(j, _)| j);
            if let Some(j) = negative {
                self.work.remove(j);
                self.spare.push(self.z.remove(j));
                continue;
            }
            let violated = cons
                .rows
                .iter()
                .enumerate()
                .filter(|(r, _)| !self.work.contains(r))
                .map(|(r, row)| {
                    let excess = row.lin.eval(x) - row.upper;
                    let scale = 1.0 + row.lin.magnitude(x) + row.upper.abs();
                    (r, excess / scale)
                })
                .filter(|&(_, e)| e > FEAS_TOL || e.is_nan())
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(r, _)| r);
            if let Some(r) = violated {
                if step == MAX_STEPS {
                    return None;
                }
                let mut z = self.spare.pop().unwrap_or_default();
                z.clear();
                z.resize(nvar, 0.0);
                for (c, a) in cons.rows[r].lin.terms() {
                    z[c] = a;
                }
                ldl.solve(&mut z);
                self.work.push(r);
                self.z.push(z);
                continue;
            }
            let cones_hold = cons.cones.iter().all(|cone| {
                let [t, u1, u2] = cone.parts.map(|p| p.eval(x));
                let norm = u1.hypot(u2);
                norm - t <= FEAS_TOL * (1.0 + t.abs() + norm)
            });
            return cones_hold.then_some(step);
        }
        None
    }
}
