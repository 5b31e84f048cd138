//! Problem assembly: the residuals, rows, cones and risk terms of a policy's setup, and the
//! solver's data built from them.
//!
//! clarabel solves `min ½ xᵀPx + qᵀx` s.t. `Ax + s = b`, `s ∈ K`, with K the nonnegative
//! orthant of the linear rows followed by one `SecondOrderConeT(3)` per Plan-Z row. P's
//! values fill the fixed sparsity pattern of the layout ([`Pattern`]); A holds the rows the
//! screening selected (`selected`) and every cone, in emission order.

use clarabel::algebra::CscMatrix;
use phantasis_model::{Maneuver, PlanRequest};
use smallvec::SmallVec;

use crate::constraints::Constraints;
use crate::cost::{self, Pattern, Residuals};
use crate::grid::{Frame, Layout, Lin};
use crate::policies::Setup;
use crate::risk::{self, RiskTerm};

/// P's upper triangle as a clarabel matrix: `values` in the sparsity of `pattern`.
pub(super) fn p_matrix(pattern: &Pattern, values: &[f64]) -> CscMatrix<f64> {
    let nvar = pattern.layout.nvar();
    CscMatrix::new(
        nvar,
        nvar,
        pattern.colptr.clone(),
        pattern.rowval.clone(),
        values.to_vec(),
    )
}

/// One replan's problem and the buffers its data is assembled in, reused between replans.
#[derive(Default)]
pub(super) struct Problem {
    /// The sparsity pattern of P (upper triangle), rebuilt when the layout changes.
    pub pattern: Option<Pattern>,
    /// The cost's residuals (eq. 1 of every branch, weighted).
    pub residuals: Residuals,
    /// Whether `p_nz` holds P of the residuals as [`cost::assemble`] fills it (their
    /// weights and coefficients are those of its last call, and nothing was added since).
    p_current: bool,
    /// Every row and cone.
    pub cons: Constraints,
    /// The risk terms (none when `w_r = 0`).
    pub risk: Vec<RiskTerm>,
    /// P's values in the pattern.
    pub p_nz: Vec<f64>,
    /// Where the residuals' products land in `p_nz`.
    slots: cost::Slots,
    /// q.
    pub q: Vec<f64>,
    /// A (CSC): column pointers, row indices and values.
    pub a_colptr: Vec<usize>,
    /// A's row indices.
    pub a_rowval: Vec<usize>,
    /// A's values.
    pub a_nz: Vec<f64>,
    /// b.
    pub b: Vec<f64>,
    /// Next free slot of each column while A is filled.
    cursor: Vec<usize>,
    /// The solution of the last solve (deviation coordinates).
    pub x: Vec<f64>,
    /// Which rows of `cons.rows` the assembled problem holds.
    pub selected: Vec<bool>,
    /// Number of selected rows.
    pub nrows: usize,
}

impl Problem {
    /// Fills the residuals, rows (the crossing conflict's pass and yield rows included),
    /// cones and risk terms of a setup; `reserve` is the reserve deceleration of each
    /// considered object (m/s², [`crate::policies::reserve`]).
    pub fn build(
        &mut self,
        request: &PlanRequest,
        setup: &Setup,
        reserve: &[f64],
        layout: Layout,
        frame: &Frame,
    ) {
        let params = &request.params;
        let s = self;
        s.risk.clear();
        let weights: SmallVec<[f64; 2]> = setup.branches.iter().map(|b| b.weight).collect();
        if !s.residuals.build(layout, frame, params, &weights) {
            s.p_current = false;
        }
        s.cons.start(layout, frame, params, setup.tail_decel);
        for (branch, spec) in setup.branches.iter().enumerate() {
            for &(k, from) in &spec.real {
                s.cons
                    .gap(layout, frame, branch, params, &request.objects[k], from);
            }
        }
        if let Some(c) = &setup.conflict {
            for (branch, spec) in setup.branches.iter().enumerate() {
                match (spec.maneuver, c.pass, c.yield_rows) {
                    (Some(Maneuver::Pass), Some(pass), _) => {
                        s.cons.pass(layout, frame, branch, pass, c.vehicle);
                    }
                    (Some(Maneuver::Yield), _, Some(rows)) => {
                        s.cons
                            .yield_rows(layout, frame, branch, params, rows, c.vehicle);
                    }
                    _ => {}
                }
            }
        }
        for (&k, &b) in setup.considered.iter().zip(reserve) {
            s.cons.plan_z(layout, frame, params, &request.objects[k], b);
        }
        risk::terms(request, setup, layout, frame, &mut s.risk);
        if s.pattern.as_ref().is_none_or(|p| p.layout != layout) {
            s.pattern = Some(Pattern::new(layout));
        }
    }

    /// Fills P and q from the residuals (and the convexified risk around `center`).
    pub fn assemble_objective(&mut self, center: Option<&[f64]>) {
        let s = self;
        let Some(pattern) = s.pattern.as_ref() else {
            return;
        };
        let residuals = &s.residuals.list;
        if s.p_current && s.p_nz.len() == pattern.nnz() {
            cost::assemble_q(pattern, residuals, &mut s.q);
        } else {
            cost::assemble(pattern, residuals, &mut s.slots, &mut s.p_nz, &mut s.q);
            s.p_current = true;
        }
        if let Some(center) = center {
            risk::convexify(&s.risk, center, pattern, &mut s.p_nz, &mut s.q);
            s.p_current = false;
        }
    }

    /// Fills A (CSC, rows in order) and b from the selected rows and every cone: a row
    /// `lin <= upper` is `lin.coefs · x + s = upper - lin.constant`; a cone part p is
    /// `s = p(x)`.
    pub fn assemble_constraints(&mut self, nvar: usize) {
        let s = self;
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
        let mut place = |row: usize, lin: &Lin, sign: f64| {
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
    pub fn select_all(&mut self) {
        self.selected.clear();
        self.selected.resize(self.cons.rows.len(), true);
    }
}
