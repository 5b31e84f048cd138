//! The reference solve: the unconstrained minimizer of the objective, with P's banded
//! Cholesky factorization ([`crate::band`]) kept per layout.
//!
//! Its point is the first screening reference and the start of the certified active-set
//! solve, which reuses the factorization; its order and band are kept while the layout stays
//! the same, and its values are refreshed in place when P (or the regularization) changed
//! since the last factorization: P depends on the layout and the branch weights only, so
//! from one replan to the next it is most often the same matrix, bit for bit, and so is its
//! factor.

use crate::band::Band;
use crate::grid::Layout;

use super::problem::Problem;

/// Regularization of the unconstrained reference solve, relative to P's largest diagonal.
const REFERENCE_REG: f64 = 1e-9;

/// The reference point and the buffers of its solve.
#[derive(Default)]
pub(super) struct Reference {
    /// The unconstrained minimizer (deviation coordinates).
    pub point: Vec<f64>,
    /// The factorization of `P + εI`, of the layout it names; `None` before the first solve.
    pub band: Option<Band>,
    /// Whether `band` holds a valid factorization of the last solve.
    pub factored: bool,
    /// The values of P and the regularization that `band` is the factorization of, when it
    /// holds one.
    loaded: Option<(Vec<f64>, f64)>,
    /// Counts the factorizations: names the one `band` holds.
    pub factor: u64,
}

impl Reference {
    /// The unconstrained minimizer of `½ xᵀ(P + εI)x + qᵀx` into `point`: `ε = 0` when
    /// `exact` (every branch weight positive, P positive definite), else a [`REFERENCE_REG`]
    /// fraction of P's largest diagonal, so that a branch of weight 0 stays at its
    /// extrapolation. Falls back to the extrapolation `x = 0` if the factorization fails;
    /// false then.
    pub fn solve(&mut self, problem: &Problem, layout: Layout, exact: bool) -> bool {
        let s = self;
        let nvar = layout.nvar();
        s.point.clear();
        s.point.resize(nvar, 0.0);
        s.factored = false;
        let Some(pattern) = problem.pattern.as_ref() else {
            return false;
        };
        let diag = |c: usize| pattern.colptr[c + 1] - 1;
        let largest = (0..nvar).map(|c| problem.p_nz[diag(c)]).fold(0.0, f64::max);
        let eps = if exact {
            0.0
        } else {
            REFERENCE_REG * largest.max(1.0)
        };
        if s.band.as_ref().is_none_or(|b| b.layout != layout) {
            s.band = Some(Band::new(pattern));
            s.loaded = None;
        }
        let Some(band) = s.band.as_mut() else {
            return false;
        };
        let same = |(values, shift): &(Vec<f64>, f64)| {
            shift.to_bits() == eps.to_bits()
                && values.len() == problem.p_nz.len()
                && values
                    .iter()
                    .zip(&problem.p_nz)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
        };
        if !s.loaded.as_ref().is_some_and(same) {
            let mut kept = s.loaded.take().map(|(v, _)| v).unwrap_or_default();
            band.load(&problem.p_nz);
            if eps > 0.0 {
                band.shift_diagonal(eps);
            }
            s.factor += 1;
            if !band.factor() {
                return false;
            }
            kept.clear();
            kept.extend_from_slice(&problem.p_nz);
            s.loaded = Some((kept, eps));
        }
        s.factored = true;
        s.point
            .iter_mut()
            .zip(&problem.q)
            .for_each(|(r, q)| *r = -q);
        band.solve(&mut s.point);
        if s.point.iter().any(|r| !r.is_finite()) {
            s.point.fill(0.0);
            s.factored = false;
            return false;
        }
        true
    }
}
