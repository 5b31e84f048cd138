//! The branch cost, paper eq. (1), and its quadratic form for clarabel.
//!
//! ```text
//! J(s) = Σ_{i=0}^{n-4} [ w_v (v_i - v_ref)² + w_a a_i² + w_j j_i² ]
//! ```
//!
//! Each residual `r = g·x + e` is affine in the variables (see `grid`), so a weighted sum
//! `Σ w r²` is `½ xᵀ P x + qᵀ x + const` with `P = 2 Σ w g gᵀ` and `q = 2 Σ w e g`.
//! The sparsity of P only depends on the layout: a residual spans four consecutive points,
//! so P has the entries of every pair of points at most three apart within a branch.

use phantasis_model::PlannerParams;

use crate::grid::{stencil, Frame, Layout, Lin};

/// The branch cost `J(s)` of paper eq. (1) over a full sequence `s_0..s_{n-1}` (m), in the
/// units of the weights (dimensionless with the defaults' units).
pub fn branch_cost(s: &[f64], params: &PlannerParams) -> f64 {
    let ts = params.ts;
    let n = s.len();
    (0..n.saturating_sub(3))
        .map(|i| {
            let v = (s[i + 1] - s[i]) / ts;
            let a = (s[i + 2] - 2.0 * s[i + 1] + s[i]) / (ts * ts);
            let j = (s[i + 3] - 3.0 * s[i + 2] + 3.0 * s[i + 1] - s[i]) / (ts * ts * ts);
            params.w_v * (v - params.v_ref).powi(2) + params.w_a * a * a + params.w_j * j * j
        })
        .sum()
}

/// One weighted squared residual `weight · lin(x)²` of the objective.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Residual {
    /// Its weight (the cost weight times the branch weight).
    pub weight: f64,
    /// The residual, affine in the variables.
    pub lin: Lin,
    /// Its branch, support index and derivative (1 speed, 2 acceleration, 3 jerk).
    at: (usize, usize, usize),
}

/// The residual of `order` at support index `i` of a branch, `v_i - v_ref`, `a_i` or `j_i`.
fn residual_lin(
    layout: Layout,
    frame: &Frame,
    branch: usize,
    order: usize,
    i: usize,
    params: &PlannerParams,
) -> Lin {
    let (terms, len) = stencil(order, i, params.ts);
    let lin = Lin::new(layout, frame, branch, &terms[..len]);
    if order == 1 {
        lin.plus(-params.v_ref)
    } else {
        lin
    }
}

/// Appends the residuals of one branch's cost, scaled by `branch_weight`; residuals of
/// pinned points only (constants) are left out.
pub(crate) fn residuals(
    layout: Layout,
    frame: &Frame,
    branch: usize,
    params: &PlannerParams,
    branch_weight: f64,
    out: &mut Vec<Residual>,
) {
    for i in 0..=layout.n - 4 {
        for (order, w) in [(1, params.w_v), (2, params.w_a), (3, params.w_j)] {
            let lin = residual_lin(layout, frame, branch, order, i, params);
            if lin.len > 0 {
                out.push(Residual {
                    weight: w * branch_weight,
                    lin,
                    at: (branch, i, order),
                });
            }
        }
    }
}

/// The residuals of every branch of a problem, and what they were built for.
#[derive(Debug, Clone, Default)]
pub(crate) struct Residuals {
    /// The residuals, branch after branch.
    pub list: Vec<Residual>,
    /// The layout, the cost's parameters (`ts`, `w_v`, `w_a`, `w_j`, `v_ref`) and the branch
    /// weights (bits) of `list`.
    built: Option<(Layout, [u64; 5], [u64; 2])>,
}

impl Residuals {
    /// The residuals of every branch with its weight in `weights` (one per branch of
    /// `layout`, at most two). When the last ones were built for the same layout, parameters
    /// and weights, they are kept and only their constants written again for the pins of
    /// `frame` (the same numbers as building them anew): true then, and P is the same.
    pub fn build(
        &mut self,
        layout: Layout,
        frame: &Frame,
        params: &PlannerParams,
        weights: &[f64],
    ) -> bool {
        let p = [params.ts, params.w_v, params.w_a, params.w_j, params.v_ref].map(f64::to_bits);
        let mut w = [0; 2];
        for (k, weight) in w.iter_mut().zip(weights) {
            *k = weight.to_bits();
        }
        let key = Some((layout, p, w));
        if self.built == key && weights.len() <= 2 {
            for r in &mut self.list {
                let (_, i, order) = r.at;
                let (terms, len) = stencil(order, i, params.ts);
                let constant = Lin::constant_of(layout, frame, &terms[..len]);
                r.lin.constant = if order == 1 {
                    constant + -params.v_ref
                } else {
                    constant
                };
            }
            return true;
        }
        self.list.clear();
        for (branch, &weight) in weights.iter().enumerate() {
            residuals(layout, frame, branch, params, weight, &mut self.list);
        }
        self.built = (weights.len() <= 2).then_some((layout, p, w));
        false
    }
}

/// `Σ weight · lin(x)²`.
pub(crate) fn objective(residuals: &[Residual], x: &[f64]) -> f64 {
    residuals
        .iter()
        .map(|r| r.weight * r.lin.eval(x).powi(2))
        .sum()
}

/// The upper-triangular CSC sparsity of P for a layout.
#[derive(Debug, Clone)]
pub(crate) struct Pattern {
    /// The layout it belongs to.
    pub layout: Layout,
    /// CSC column pointers.
    pub colptr: Vec<usize>,
    /// CSC row indices, sorted within each column.
    pub rowval: Vec<usize>,
}

impl Pattern {
    /// Every pair of free points at most three apart in some branch (rows <= columns).
    pub fn new(layout: Layout) -> Self {
        let nvar = layout.nvar();
        let mut rows_of: Vec<Vec<usize>> = vec![Vec::new(); nvar];
        for branch in 0..layout.branches {
            for i in layout.pin + 1..layout.n {
                for j in i..(i + 4).min(layout.n) {
                    if let (Some(ci), Some(cj)) = (layout.col(branch, i), layout.col(branch, j)) {
                        let (r, c) = (ci.min(cj), ci.max(cj));
                        rows_of[c].push(r);
                    }
                }
            }
        }
        let mut colptr = Vec::with_capacity(nvar + 1);
        let mut rowval = Vec::new();
        colptr.push(0);
        for rows in &mut rows_of {
            rows.sort_unstable();
            rows.dedup();
            rowval.extend_from_slice(rows);
            colptr.push(rowval.len());
        }
        Self {
            layout,
            colptr,
            rowval,
        }
    }

    /// The position of entry (row, col), row <= col, in `nzval`.
    pub fn index(&self, row: usize, col: usize) -> usize {
        let (start, end) = (self.colptr[col], self.colptr[col + 1]);
        match self.rowval[start..end].binary_search(&row) {
            Ok(k) => start + k,
            Err(_) => unreachable!("P entry ({row}, {col}) outside its layout's pattern"),
        }
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.rowval.len()
    }
}

/// Where each residual's products land in P's values: per residual, the slot of every pair
/// `(a, b)`, `a <= b`, of its terms, in the order of [`assemble`]'s loops. Residuals are a
/// function of the layout (`residuals` emits the same stencils in the same order for every
/// replan of one layout), so the slots are computed once per layout and residual count.
#[derive(Debug, Clone, Default)]
pub(crate) struct Slots {
    layout: Option<Layout>,
    count: usize,
    slots: Vec<[u32; 10]>,
}

impl Slots {
    /// The slots of `residuals` in `pattern`, recomputed when the layout or the number of
    /// residuals changed.
    fn of(&mut self, pattern: &Pattern, residuals: &[Residual]) -> &[[u32; 10]] {
        if self.layout != Some(pattern.layout) || self.count != residuals.len() {
            self.layout = Some(pattern.layout);
            self.count = residuals.len();
            self.slots.clear();
            for r in residuals {
                let lin = &r.lin;
                let mut slots = [0u32; 10];
                let mut k = 0;
                for a in 0..lin.len {
                    for b in a..lin.len {
                        let (ca, cb) = (lin.cols[a], lin.cols[b]);
                        let index = pattern.index(ca.min(cb), ca.max(cb));
                        slots[k] = u32::try_from(index).unwrap_or(u32::MAX);
                        k += 1;
                    }
                }
                self.slots.push(slots);
            }
        }
        &self.slots
    }
}

/// Fills `q` (resized) with `q = 2 Σ w e g`: the same numbers as [`assemble`]'s, when P is
/// known already.
pub(crate) fn assemble_q(pattern: &Pattern, residuals: &[Residual], q: &mut Vec<f64>) {
    q.clear();
    q.resize(pattern.layout.nvar(), 0.0);
    for r in residuals {
        let lin = &r.lin;
        let w2 = 2.0 * r.weight;
        for (ca, ga) in lin.terms() {
            q[ca] += w2 * lin.constant * ga;
        }
    }
}

/// Fills `nzval` and `q` (resized) with `P = 2 Σ w g gᵀ` (upper triangle) and `q = 2 Σ w e g`.
pub(crate) fn assemble(
    pattern: &Pattern,
    residuals: &[Residual],
    slots: &mut Slots,
    nzval: &mut Vec<f64>,
    q: &mut Vec<f64>,
) {
    nzval.clear();
    nzval.resize(pattern.nnz(), 0.0);
    q.clear();
    q.resize(pattern.layout.nvar(), 0.0);
    let slots = slots.of(pattern, residuals);
    for (r, slots) in residuals.iter().zip(slots) {
        let lin = &r.lin;
        let w2 = 2.0 * r.weight;
        let mut k = 0;
        for a in 0..lin.len {
            let (ca, ga) = (lin.cols[a], lin.coefs[a]);
            q[ca] += w2 * lin.constant * ga;
            let wa = w2 * ga;
            for b in a..lin.len {
                nzval[slots[k] as usize] += wa * lin.coefs[b];
                k += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn branch_cost_of_constant_speed_at_v_ref_is_zero_and_scales_quadratically() {
        let params = PlannerParams::default();
        let s: Vec<f64> = (0..params.n)
            .map(|i| 5.0 + params.v_ref * i as f64 * params.ts)
            .collect();
        assert!(branch_cost(&s, &params).abs() < 1e-12);
        // At speed v_ref + 1 every one of the n - 3 speed residuals is 1.
        let s: Vec<f64> = (0..params.n)
            .map(|i| (params.v_ref + 1.0) * i as f64 * params.ts)
            .collect();
        let expect = params.w_v * (params.n - 3) as f64;
        assert!((branch_cost(&s, &params) - expect).abs() < 1e-9);
    }

    #[test]
    fn kept_residuals_refreshed_for_new_pins_are_the_residuals_built_anew() {
        let params = PlannerParams::default();
        let layout = Layout {
            n: params.n,
            pin: params.pin,
            branches: 2,
        };
        let pins = |v: f64| -> Vec<f64> {
            (0..=params.pin)
                .map(|k| 1.0 + v * k as f64 * params.ts)
                .collect()
        };
        let bits = |r: &Residual| {
            let l = &r.lin;
            let c: Vec<u64> = l.coefs[..l.len].iter().map(|c| c.to_bits()).collect();
            (
                r.weight.to_bits(),
                l.cols[..l.len].to_vec(),
                c,
                l.constant.to_bits(),
            )
        };
        let mut kept = Residuals::default();
        assert!(!kept.build(
            layout,
            &Frame::new(&pins(10.0), params.ts),
            &params,
            &[0.3, 0.7]
        ));
        for v in [12.5, 0.0, 3.25] {
            let frame = Frame::new(&pins(v), params.ts);
            assert!(kept.build(layout, &frame, &params, &[0.3, 0.7]));
            let mut fresh = Vec::new();
            residuals(layout, &frame, 0, &params, 0.3, &mut fresh);
            residuals(layout, &frame, 1, &params, 0.7, &mut fresh);
            assert_eq!(kept.list.len(), fresh.len());
            for (a, b) in kept.list.iter().zip(&fresh) {
                assert_eq!(bits(a), bits(b));
            }
            // q alone is assemble's q.
            let pattern = Pattern::new(layout);
            let (mut nz, mut q, mut q_only) = (Vec::new(), Vec::new(), Vec::new());
            assemble(&pattern, &fresh, &mut Slots::default(), &mut nz, &mut q);
            assemble_q(&pattern, &kept.list, &mut q_only);
            assert_eq!(
                q.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                q_only.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
        }
        // Other weights: built anew.
        let frame = Frame::new(&pins(5.0), params.ts);
        assert!(!kept.build(layout, &frame, &params, &[0.4, 0.6]));
        let mut fresh = Vec::new();
        residuals(layout, &frame, 0, &params, 0.4, &mut fresh);
        residuals(layout, &frame, 1, &params, 0.6, &mut fresh);
        assert!(kept
            .list
            .iter()
            .zip(&fresh)
            .all(|(a, b)| bits(a) == bits(b)));
    }

    #[test]
    fn quadratic_form_reproduces_the_objective() {
        let params = PlannerParams {
            n: 9,
            pin: 2,
            ..PlannerParams::default()
        };
        let layout = Layout {
            n: 9,
            pin: 2,
            branches: 2,
        };
        let frame = Frame::new(&[0.0, 1.3, 2.7], params.ts);
        let mut res = Vec::new();
        residuals(layout, &frame, 0, &params, 0.3, &mut res);
        residuals(layout, &frame, 1, &params, 0.7, &mut res);
        let pattern = Pattern::new(layout);
        let (mut nz, mut q) = (Vec::new(), Vec::new());
        assemble(&pattern, &res, &mut Slots::default(), &mut nz, &mut q);
        // Dense symmetric P from the upper triangle.
        let m = layout.nvar();
        let mut dense = vec![0.0; m * m];
        for c in 0..m {
            let entries = pattern.colptr[c]..pattern.colptr[c + 1];
            for (&r, &value) in pattern.rowval[entries.clone()].iter().zip(&nz[entries]) {
                dense[r * m + c] = value;
                dense[c * m + r] = value;
            }
        }
        let x: Vec<f64> = (0..m).map(|i| 0.1 * (i as f64).sin()).collect();
        let quad: f64 = (0..m)
            .map(|r| {
                0.5 * x[r] * (0..m).map(|c| dense[r * m + c] * x[c]).sum::<f64>() + q[r] * x[r]
            })
            .sum();
        let zero = vec![0.0; m];
        let expect = objective(&res, &x) - objective(&res, &zero);
        assert!(
            (quad - expect).abs() < 1e-9 * expect.abs().max(1.0),
            "{quad} vs {expect}"
        );
        // And the objective equals the weighted branch costs up to pinned-only constants.
        let d0 = frame.sequence(layout, 0, &x);
        let d1 = frame.sequence(layout, 1, &x);
        let total = 0.3 * branch_cost(&d0, &params) + 0.7 * branch_cost(&d1, &params);
        let d0z = frame.sequence(layout, 0, &zero);
        let d1z = frame.sequence(layout, 1, &zero);
        let total_zero = 0.3 * branch_cost(&d0z, &params) + 0.7 * branch_cost(&d1z, &params);
        assert!(((total - total_zero) - expect).abs() < 1e-8 * expect.abs().max(1.0));
    }
}
