//! The banded Cholesky factorization of the objective's Hessian, in the order of its tree.
//!
//! Every residual of the cost spans four consecutive points of one branch, so P couples each
//! point with the three before and after it in its branch: one branch is a chain, plan C's
//! two branches are a tree whose root is the shared segment. Ordered as the chain
//!
//! ```text
//! tail of branch B from its last point back to its first, the shared points, tail of branch A
//! ```
//!
//! the matrix is banded with half-bandwidth `w = max |pos(r) - pos(c)|` over its entries (5
//! for P = 2, 3 for one branch), and its Cholesky factor `L Lᵀ` has no fill outside the band:
//! factoring costs `O(n w²)` and a solve `O(n w)`, with no symbolic analysis beyond the order.
//! The bandwidth is computed from the sparsity pattern, so any pattern is factored correctly
//! (a wider one only costs more).
//!
//! The factorization is refreshed in place (numeric only): the order, the band and the map
//! from the pattern's entries to band slots are kept while the layout stays the same, and no
//! call allocates after the first.

use crate::cost::Pattern;
use crate::grid::Layout;

/// Right-hand sides [`Band::solve_many`] runs side by side.
const MANY: usize = 4;

/// A pivot below this fraction of its diagonal entry counts as a singular matrix.
const PIVOT_TOL: f64 = 1e-13;

/// A symmetric matrix of one layout in band storage, and its Cholesky factor after
/// [`Band::factor`].
#[derive(Debug, Clone)]
pub(crate) struct Band {
    /// The layout the order was built for.
    pub layout: Layout,
    /// Number of variables.
    n: usize,
    /// Half-bandwidth.
    w: usize,
    /// Position of each variable in the band order.
    pos: Vec<usize>,
    /// Row j holds columns `j - w ..= j` at `j·(w + 1) + (i + w - j)`: the matrix, then its
    /// factor L.
    l: Vec<f64>,
    /// The band slot of every stored entry of the pattern (CSC upper triangle).
    slots: Vec<usize>,
    /// The diagonal before factoring (the scale of the pivot test).
    diag: Vec<f64>,
    /// A vector in band order.
    tmp: Vec<f64>,
}

/// The band order of a layout: position → column.
fn order(layout: Layout) -> Vec<usize> {
    let (pin, tail) = (layout.pin, layout.tail_len());
    let first_tail = |b: usize| pin + b * tail;
    let mut order = Vec::with_capacity(layout.nvar());
    for b in (1..layout.branches).rev() {
        order.extend((first_tail(b)..first_tail(b) + tail).rev());
    }
    order.extend(0..pin);
    order.extend(first_tail(0)..first_tail(0) + tail);
    order
}

impl Band {
    /// The band of `pattern`'s layout, all zero.
    pub fn new(pattern: &Pattern) -> Self {
        let layout = pattern.layout;
        let n = layout.nvar();
        let mut pos = vec![0; n];
        for (p, c) in order(layout).into_iter().enumerate() {
            pos[c] = p;
        }
        let mut w = 0;
        for c in 0..n {
            for &r in &pattern.rowval[pattern.colptr[c]..pattern.colptr[c + 1]] {
                w = w.max(pos[r].abs_diff(pos[c]));
            }
        }
        let mut band = Band {
            layout,
            n,
            w,
            pos,
            l: vec![0.0; n * (w + 1)],
            slots: Vec::with_capacity(pattern.nnz()),
            diag: vec![0.0; n],
            tmp: vec![0.0; n],
        };
        for c in 0..n {
            for &r in &pattern.rowval[pattern.colptr[c]..pattern.colptr[c + 1]] {
                let slot = band.slot(r, c).unwrap_or(0);
                band.slots.push(slot);
            }
        }
        band
    }

    /// The slot of entry (r, c) (either order), `None` outside the band.
    fn slot(&self, r: usize, c: usize) -> Option<usize> {
        let (a, b) = (self.pos[r], self.pos[c]);
        let (j, i) = (a.max(b), a.min(b));
        (j - i <= self.w).then_some(j * (self.w + 1) + (i + self.w - j))
    }

    /// Loads the matrix whose upper triangle has `values` in the pattern's order.
    pub fn load(&mut self, values: &[f64]) {
        self.l.fill(0.0);
        for (&slot, &v) in self.slots.iter().zip(values) {
            self.l[slot] += v;
        }
    }

    /// Adds `value` to every diagonal entry.
    pub fn shift_diagonal(&mut self, value: f64) {
        let w = self.w;
        for j in 0..self.n {
            self.l[j * (w + 1) + w] += value;
        }
    }

    /// Factors the loaded matrix in place, `L Lᵀ`; false when it is not numerically
    /// positive definite (a pivot below [`PIVOT_TOL`] of its diagonal entry).
    pub fn factor(&mut self) -> bool {
        let (n, w) = (self.n, self.w);
        let stride = w + 1;
        for j in 0..n {
            self.diag[j] = self.l[j * stride + w];
        }
        for j in 0..n {
            let lo_j = j.saturating_sub(w);
            // Row j holds column k at offset k + w - j of its stride.
            let (done, rest) = self.l.split_at_mut(j * stride);
            let row_j = &mut rest[..stride];
            for i in lo_j..j {
                let lo = lo_j.max(i.saturating_sub(w));
                let row_i = &done[i * stride..(i + 1) * stride];
                let a = &row_j[lo + w - j..i + w - j];
                let b = &row_i[lo + w - i..w];
                let dot: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
                row_j[i + w - j] = (row_j[i + w - j] - dot) / row_i[w];
            }
            let off = &row_j[lo_j + w - j..w];
            let d = row_j[w] - off.iter().map(|x| x * x).sum::<f64>();
            if !d.is_finite() || d <= PIVOT_TOL * self.diag[j].abs() {
                return false;
            }
            row_j[w] = d.sqrt();
        }
        true
    }

    /// Solves `L Lᵀ y = x` in place (after a successful [`Band::factor`]).
    pub fn solve(&mut self, x: &mut [f64]) {
        self.solve_many(x);
    }

    /// Solves `L Lᵀ y = x` in place for every right-hand side of `xs`, the vectors one after
    /// another. Each gets the operations of a solve of its own, in the same order, so the
    /// results are bit for bit those of one [`Band::solve`] each; the substitutions are
    /// chains of dependent operations, and running several side by side overlaps them.
    pub fn solve_many(&mut self, xs: &mut [f64]) {
        let (n, w) = (self.n, self.w);
        let stride = w + 1;
        if n == 0 {
            return;
        }
        let count = xs.len() / n;
        if self.tmp.len() < count * n {
            self.tmp.resize(count * n, 0.0);
        }
        let mut first = [0_usize; MANY];
        for (from, to) in xs.chunks_exact(n).zip(self.tmp.chunks_exact_mut(n)) {
            for (&p, &v) in self.pos.iter().zip(from) {
                to[p] = v;
            }
        }
        for group in 0..count.div_ceil(MANY) {
            let rhs = group * MANY..(group * MANY + MANY).min(count);
            // Leading +0 entries stay +0 in the forward solve (the pivots are positive):
            // each right-hand side starts at its first other one (a sparse one skips most
            // of the pass).
            for (f, r) in first.iter_mut().zip(rhs.clone()) {
                let y = &self.tmp[r * n..(r + 1) * n];
                *f = y.iter().position(|v| v.to_bits() != 0).unwrap_or(n);
            }
            let start = first[..rhs.len()].iter().copied().min().unwrap_or(n);
            for j in start..n {
                let lo = j.saturating_sub(w);
                let row = &self.l[j * stride..(j + 1) * stride];
                for (&f, r) in first.iter().zip(rhs.clone()) {
                    if j < f {
                        continue;
                    }
                    let y = &mut self.tmp[r * n..(r + 1) * n];
                    let dot: f64 = row[lo + w - j..w]
                        .iter()
                        .zip(&y[lo..j])
                        .map(|(a, b)| a * b)
                        .sum();
                    y[j] = (y[j] - dot) / row[w];
                }
            }
            for j in (0..n).rev() {
                let hi = (j + w + 1).min(n);
                for r in rhs.clone() {
                    let y = &mut self.tmp[r * n..(r + 1) * n];
                    // L[i][j] for i = j+1..hi sits at i·stride + w - i + j = j + w + i·w.
                    let mut s = y[j];
                    for (i, &yi) in (j + 1..hi).zip(&y[j + 1..hi]) {
                        s -= self.l[j + w + i * w] * yi;
                    }
                    y[j] = s / self.l[j * stride + w];
                }
            }
        }
        for (from, to) in self.tmp.chunks_exact(n).zip(xs.chunks_exact_mut(n)) {
            for (&p, v) in self.pos.iter().zip(to) {
                *v = from[p];
            }
        }
    }

    /// Half-bandwidth of the order.
    #[cfg(test)]
    pub fn bandwidth(&self) -> usize {
        self.w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dense symmetric positive definite matrix in a layout's pattern: the banded solve
    /// against Gaussian elimination on the dense matrix.
    #[test]
    fn the_band_solve_equals_dense_elimination_for_one_and_two_branches() {
        for (branches, pin) in [(1, 2), (2, 2), (2, 3), (2, 1)] {
            let layout = Layout {
                n: 14,
                pin,
                branches,
            };
            let pattern = Pattern::new(layout);
            let m = layout.nvar();
            // Values: a diagonally dominant matrix in the pattern.
            let mut values = Vec::new();
            let mut dense = vec![0.0; m * m];
            for c in 0..m {
                for &r in &pattern.rowval[pattern.colptr[c]..pattern.colptr[c + 1]] {
                    let v = if r == c {
                        10.0 + c as f64
                    } else {
                        ((r * 7 + c * 3) % 5) as f64 * 0.3 - 0.6
                    };
                    values.push(v);
                    dense[r * m + c] = v;
                    dense[c * m + r] = v;
                }
            }
            let mut band = Band::new(&pattern);
            let expect_w = if branches == 1 { 3 } else { pin + 3 };
            assert!(band.bandwidth() <= expect_w, "{}", band.bandwidth());
            band.load(&values);
            assert!(band.factor());
            let rhs: Vec<f64> = (0..m).map(|i| (i as f64 * 0.37).sin()).collect();
            let mut x = rhs.clone();
            band.solve(&mut x);
            // Dense Gaussian elimination with partial pivoting.
            let mut a = dense.clone();
            let mut b = rhs.clone();
            for k in 0..m {
                let p = (k..m)
                    .max_by(|&i, &j| a[i * m + k].abs().total_cmp(&a[j * m + k].abs()))
                    .unwrap();
                for c in 0..m {
                    a.swap(k * m + c, p * m + c);
                }
                b.swap(k, p);
                for i in k + 1..m {
                    let f = a[i * m + k] / a[k * m + k];
                    for c in k..m {
                        a[i * m + c] -= f * a[k * m + c];
                    }
                    b[i] -= f * b[k];
                }
            }
            let mut y = vec![0.0; m];
            for k in (0..m).rev() {
                let s: f64 = (k + 1..m).map(|c| a[k * m + c] * y[c]).sum();
                y[k] = (b[k] - s) / a[k * m + k];
            }
            for (u, v) in x.iter().zip(&y) {
                assert!((u - v).abs() < 1e-12, "{u} vs {v}");
            }
            // Six right-hand sides at once (a full group and part of one, some sparse with
            // leading zeros): each the elimination's solution of its own, bit for bit the
            // one-at-a-time solve.
            let many: Vec<Vec<f64>> = (0..6)
                .map(|k| {
                    (0..m)
                        .map(|i| {
                            if i < 3 * k {
                                0.0
                            } else {
                                ((i * (k + 2)) as f64 * 0.21).cos()
                            }
                        })
                        .collect()
                })
                .collect();
            let mut all: Vec<f64> = many.concat();
            band.solve_many(&mut all);
            for (k, rhs) in many.iter().enumerate() {
                let mut one = rhs.clone();
                band.solve(&mut one);
                let got = &all[k * m..(k + 1) * m];
                assert!(
                    got.iter()
                        .zip(&one)
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                    "{k}"
                );
                // L Lᵀ got = rhs against the dense matrix.
                for i in 0..m {
                    let back: f64 = (0..m).map(|c| dense[i * m + c] * got[c]).sum();
                    assert!(
                        (back - rhs[i]).abs() < 1e-10,
                        "{k} {i}: {back} vs {}",
                        rhs[i]
                    );
                }
            }
        }
    }

    #[test]
    fn an_indefinite_matrix_is_refused() {
        let layout = Layout {
            n: 10,
            pin: 2,
            branches: 1,
        };
        let pattern = Pattern::new(layout);
        let mut values = Vec::new();
        for c in 0..layout.nvar() {
            for &r in &pattern.rowval[pattern.colptr[c]..pattern.colptr[c + 1]] {
                values.push(if r == c { 1.0 } else { 2.0 });
            }
        }
        let mut band = Band::new(&pattern);
        band.load(&values);
        assert!(!band.factor());
    }
}
