//! The risk term of paper Sec. V-C and its convexification.
//!
//! ```text
//! risk(s) = w_r · Σ_i F_i(s_i + d_comfort)
//! ```
//!
//! over a branch's free indices for every object it treats as real, and over the shared
//! indices for every other object the plan considers; `F_i` is the cdf of the object's
//! truncated normal at index i. Around an iterate x̄ each term is replaced by
//! `F(x̄) + f(x̄)(x - x̄) + ½ max(f'(x̄), 0)(x - x̄)²` (f the pdf): a convex quadratic that
//! adds `w · max(f', 0)` to P's diagonal and `w · (f - max(f', 0) · x̄)` to q.

use phantasis_model::prob::TruncatedNormal;
use phantasis_model::PlanRequest;

use crate::cost::Pattern;
use crate::grid::{Frame, Layout};
use crate::policies::Setup;

/// One `weight · F(x[col] + offset)` term.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RiskTerm {
    /// The variable.
    pub col: usize,
    /// `v_pin (t_i - t_P) + d_comfort`, m: the argument is the relative position plus d_comfort.
    pub offset: f64,
    /// The object's position distribution at the index, relative to the origin.
    pub dist: TruncatedNormal,
    /// `w_r` times the branch weight.
    pub weight: f64,
}

/// Appends the risk terms of every branch of a setup (nothing when `w_r = 0`).
pub(crate) fn terms(
    request: &PlanRequest,
    setup: &Setup,
    layout: Layout,
    frame: &Frame,
    out: &mut Vec<RiskTerm>,
) {
    let params = &request.params;
    if params.risk_weight == 0.0 {
        return;
    }
    let pin = params.pin;
    for (branch, spec) in setup.branches.iter().enumerate() {
        let weight = params.risk_weight * spec.weight;
        let real = spec.real.iter().map(|&(k, _)| (k, pin + 1..layout.n));
        let others = setup
            .considered
            .iter()
            .filter(|k| !spec.real.iter().any(|(r, _)| r == *k))
            .map(|&k| (k, pin + 1..2 * pin + 1));
        for (k, range) in real.chain(others) {
            let o = &request.objects[k];
            for i in range.filter(|&i| o.is_present(i)) {
                if let Some(col) = layout.col(branch, i) {
                    out.push(RiskTerm {
                        col,
                        offset: frame.base(i) + params.d_comfort,
                        dist: TruncatedNormal::new(
                            o.mean[i] - frame.origin,
                            o.std[i],
                            params.truncation_k,
                        ),
                        weight,
                    });
                }
            }
        }
    }
}

/// `Σ weight · F(x[col] + offset)`.
pub(crate) fn value(terms: &[RiskTerm], x: &[f64]) -> f64 {
    terms
        .iter()
        .map(|t| t.weight * t.dist.cdf(x[t.col] + t.offset))
        .sum()
}

/// Adds the convexified terms around `center` to P (upper triangle values) and q.
pub(crate) fn convexify(
    terms: &[RiskTerm],
    center: &[f64],
    pattern: &Pattern,
    nzval: &mut [f64],
    q: &mut [f64],
) {
    for t in terms {
        let xc = center[t.col];
        let z = xc + t.offset;
        let slope = t.dist.pdf(z);
        let curvature = t.dist.pdf_derivative(z).max(0.0);
        nzval[pattern.index(t.col, t.col)] += t.weight * curvature;
        q[t.col] += t.weight * (slope - curvature * xc);
    }
}
