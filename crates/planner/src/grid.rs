//! The time grid: pinned, shared and tail indices, forward differences, and the deviation
//! coordinates the solver works in.
//!
//! A branch's sequence `s_0..s_{n-1}` is stored relative to the origin `s_P` (the last pin),
//! `d_i = s_i - s_P`, and the free points are solved as deviations from the constant-speed
//! extrapolation of the pins,
//!
//! ```text
//! x_i = d_i - v_pin · (t_i - t_P),     v_pin = (s_P - s_{P-1}) / ts,
//! ```
//!
//! which keeps clarabel's data of order one instead of absolute arc lengths (`planner.md`'s
//! measured facts). Every difference stencil is then affine in x with a small constant.

use phantasis_model::PlannerParams;
use smallvec::SmallVec;

/// The first pins `s_i = s + v·t_i + a·t_i²/2`, `t_i = i·ts`, `i = 0..=pin`, m.
///
/// The speed never goes below 0: a negative `v` counts as 0, and a braking `a < 0` holds
/// the position from the time the speed reaches 0 (`planner.md`, timing).
pub fn initial_pins(s: f64, v: f64, a: f64, params: &PlannerParams) -> Vec<f64> {
    let v = v.max(0.0);
    let stop_time = if a < 0.0 { v / -a } else { f64::INFINITY };
    (0..=params.pin)
        .map(|i| {
            let t = (i as f64 * params.ts).min(stop_time);
            s + v * t + 0.5 * a * t * t
        })
        .collect()
}

/// Forward differences of a sequence `s` at step `ts`: speeds `v_i` (m/s, `len - 1`),
/// accelerations `a_i` (m/s², `len - 2`) and jerks `j_i` (m/s³, `len - 3`).
///
/// ```text
/// v_i = (s_{i+1} - s_i)/ts,  a_i = (s_{i+2} - 2 s_{i+1} + s_i)/ts²,
/// j_i = (s_{i+3} - 3 s_{i+2} + 3 s_{i+1} - s_i)/ts³
/// ```
pub fn derivatives(s: &[f64], ts: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (mut v, mut a, mut j) = (Vec::new(), Vec::new(), Vec::new());
    derivatives_into(s, ts, (&mut v, &mut a, &mut j));
    (v, a, j)
}

/// [`derivatives`] into the given vectors (cleared first; no allocation when their
/// capacity suffices).
pub(crate) fn derivatives_into(
    s: &[f64],
    ts: f64,
    (v, a, j): (&mut Vec<f64>, &mut Vec<f64>, &mut Vec<f64>),
) {
    v.clear();
    v.extend(s.windows(2).map(|w| (w[1] - w[0]) / ts));
    a.clear();
    a.extend(s.windows(3).map(|w| (w[2] - 2.0 * w[1] + w[0]) / (ts * ts)));
    j.clear();
    j.extend(
        s.windows(4)
            .map(|w| (w[3] - 3.0 * w[2] + 3.0 * w[1] - w[0]) / (ts * ts * ts)),
    );
}

/// The terms `(point, coefficient)` of the finite difference of `order` (1 speed,
/// 2 acceleration, 3 jerk) at support index `i`, and how many there are.
pub(crate) fn stencil(order: usize, i: usize, ts: f64) -> ([(usize, f64); 4], usize) {
    let (k1, k2, k3) = (1.0 / ts, 1.0 / (ts * ts), 1.0 / (ts * ts * ts));
    match order {
        1 => ([(i + 1, k1), (i, -k1), (0, 0.0), (0, 0.0)], 2),
        2 => ([(i + 2, k2), (i + 1, -2.0 * k2), (i, k2), (0, 0.0)], 3),
        _ => (
            [(i + 3, k3), (i + 2, -3.0 * k3), (i + 1, 3.0 * k3), (i, -k3)],
            4,
        ),
    }
}

/// Where each point of each branch lives among the solver's variables.
///
/// Columns `0..pin` are the shared points `P+1..=2P`; then each branch's tail
/// `2P+1..=n-1`, branch after branch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Layout {
    /// Support points per branch.
    pub n: usize,
    /// Pin index P.
    pub pin: usize,
    /// Number of branches (1, or 2 for plan C).
    pub branches: usize,
}

impl Layout {
    /// Points of one tail, `n - 1 - 2P`.
    pub fn tail_len(self) -> usize {
        self.n - 1 - 2 * self.pin
    }

    /// Number of variables, `P + branches · (n - 1 - 2P)`.
    pub fn nvar(self) -> usize {
        self.pin + self.branches * self.tail_len()
    }

    /// The column of point i of a branch, `None` for a pinned point.
    #[inline]
    pub fn col(self, branch: usize, i: usize) -> Option<usize> {
        if i <= self.pin {
            None
        } else if i <= 2 * self.pin {
            Some(i - self.pin - 1)
        } else {
            Some(self.pin + branch * self.tail_len() + (i - 2 * self.pin - 1))
        }
    }
}

/// The pins of one request in relative form and the extrapolation speed.
#[derive(Debug, Clone)]
pub(crate) struct Frame {
    /// The origin `s_P`, m (absolute).
    pub origin: f64,
    /// The extrapolation speed `v_pin = (s_P - s_{P-1})/ts`, m/s.
    pub v_pin: f64,
    /// Step, s.
    pub ts: f64,
    /// Pin index P.
    pub pin: usize,
    /// `s_i - s_P` for `i = 0..=P`, m (inline for up to 8 pins).
    pub pinned_rel: SmallVec<[f64; 8]>,
}

impl Frame {
    /// The frame of pins `s_0..=s_P` at step `ts`.
    pub fn new(pinned: &[f64], ts: f64) -> Self {
        let pin = pinned.len() - 1;
        let origin = pinned[pin];
        Self {
            origin,
            v_pin: (pinned[pin] - pinned[pin - 1]) / ts,
            ts,
            pin,
            pinned_rel: pinned.iter().map(|s| s - origin).collect(),
        }
    }

    /// The extrapolation `v_pin · (t_i - t_P)` of a free point, m (relative).
    #[inline]
    pub fn base(&self, i: usize) -> f64 {
        self.v_pin * (i - self.pin) as f64 * self.ts
    }

    /// The full brake from the pins in the variables of a layout: every branch follows
    ///
    /// ```text
    /// d_i = max(2 d_{i-1} - d_{i-2} + a_min ts², d_{i-1}),   i = P+1..n-1,
    /// ```
    ///
    /// the pointwise smallest positions and speeds that `a_i >= a_min` and `v_i >= 0` allow
    /// (by induction, `v_i >= max(v_{i-1} + a_min ts, 0)`); in a branch's tail (`i > 2P`,
    /// reached by the accelerations `a_{i-2}` with `i - 2 >= 2P - 1`) `-tail_decel`
    /// (m/s², positive, at most `-a_min`) takes the place of `a_min`.
    /// It is written into `x` (resized to the layout; no allocation when its capacity
    /// suffices).
    pub fn full_brake(&self, layout: Layout, a_min: f64, tail_decel: f64, x: &mut Vec<f64>) {
        x.clear();
        x.resize(layout.nvar(), 0.0);
        for branch in 0..layout.branches {
            let (mut prev2, mut prev) = (self.pinned_rel[self.pin - 1], self.pinned_rel[self.pin]);
            for i in self.pin + 1..layout.n {
                let a = if i > 2 * self.pin { -tail_decel } else { a_min };
                let d = (2.0 * prev - prev2 + a * self.ts * self.ts).max(prev);
                if let Some(c) = layout.col(branch, i) {
                    x[c] = d - self.base(i);
                }
                (prev2, prev) = (prev, d);
            }
        }
    }

    /// The fastest motion from the pins in the variables of a layout: every branch follows
    ///
    /// ```text
    /// d_i = min(2 d_{i-1} - d_{i-2} + a_max ts², d_{i-1} + v_max ts),   i = P+1..n-1,
    /// ```
    ///
    /// an upper bound of every position that `a_i <= a_max` and `v_i <= v_max` allow (by
    /// induction, `v_i <= min(v_{i-1} + a_max ts, v_max)`): no motion is farther at any index.
    pub fn fastest(&self, layout: Layout, a_max: f64, v_max: f64) -> Vec<f64> {
        let mut x = vec![0.0; layout.nvar()];
        for branch in 0..layout.branches {
            let (mut prev2, mut prev) = (self.pinned_rel[self.pin - 1], self.pinned_rel[self.pin]);
            for i in self.pin + 1..layout.n {
                let d =
                    (2.0 * prev - prev2 + a_max * self.ts * self.ts).min(prev + v_max * self.ts);
                if let Some(c) = layout.col(branch, i) {
                    x[c] = d - self.base(i);
                }
                (prev2, prev) = (prev, d);
            }
        }
        x
    }

    /// Whether the full brake `brake` ([`Frame::full_brake`]) is the hold: the pins stand
    /// still, and every branch stays at `s_P`.
    pub fn holds(&self, layout: Layout, brake: &[f64]) -> bool {
        let s_p = self.pinned_rel[self.pin];
        (0..layout.branches).all(|b| {
            (self.pin + 1..layout.n).all(|i| {
                layout
                    .col(b, i)
                    .is_some_and(|c| (self.base(i) + brake[c] - s_p).abs() <= 1e-9)
            })
        })
    }

    /// [`Frame::sequence_into`] as a new vector.
    #[cfg(test)]
    pub fn sequence(&self, layout: Layout, branch: usize, x: &[f64]) -> Vec<f64> {
        let mut d = Vec::new();
        self.sequence_into(layout, branch, x, &mut d);
        d
    }

    /// The relative sequence `d_0..d_{n-1}` of one branch from the solution `x`, into `d`
    /// (cleared first; no allocation when its capacity suffices).
    pub fn sequence_into(&self, layout: Layout, branch: usize, x: &[f64], d: &mut Vec<f64>) {
        d.clear();
        d.extend((0..layout.n).map(|i| match layout.col(branch, i) {
            None => self.pinned_rel[i],
            Some(c) => self.base(i) + x[c],
        }));
    }
}

/// An affine function `constant + Σ coefs[k] · x[cols[k]]` of the variables (at most four
/// terms: every stencil of `planner.md` spans at most four consecutive points).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Lin {
    /// Number of terms in use.
    pub len: usize,
    /// Variable columns.
    pub cols: [usize; 4],
    /// Their coefficients (structural: kept even when zero).
    pub coefs: [f64; 4],
    /// The constant part.
    pub constant: f64,
}

impl Lin {
    /// `Σ c · d_i` over `terms = [(i, c)]` of one branch's relative sequence, expressed in
    /// the variables: pinned points and the extrapolation go to the constant.
    #[inline]
    pub fn new(layout: Layout, frame: &Frame, branch: usize, terms: &[(usize, f64)]) -> Self {
        let mut lin = Lin {
            len: 0,
            cols: [0; 4],
            coefs: [0.0; 4],
            constant: Lin::constant_of(layout, frame, terms),
        };
        for &(i, c) in terms {
            if let Some(col) = layout.col(branch, i) {
                lin.cols[lin.len] = col;
                lin.coefs[lin.len] = c;
                lin.len += 1;
            }
        }
        lin
    }

    /// The constant part of [`Lin::new`]'s function: the pinned points' terms and the
    /// extrapolation of the free ones, summed in the order of `terms`.
    #[inline]
    pub fn constant_of(layout: Layout, frame: &Frame, terms: &[(usize, f64)]) -> f64 {
        // Point i is pinned (it has no column in any branch) exactly when i <= P.
        terms.iter().fold(0.0, |constant, &(i, c)| {
            if i <= layout.pin {
                constant + c * frame.pinned_rel[i]
            } else {
                constant + c * frame.base(i)
            }
        })
    }

    /// A single variable with coefficient `c`.
    pub fn variable(col: usize, c: f64) -> Self {
        Lin {
            len: 1,
            cols: [col, 0, 0, 0],
            coefs: [c, 0.0, 0.0, 0.0],
            constant: 0.0,
        }
    }

    /// The function's negative: the same number as [`Lin::new`] of the negated terms
    /// (negation is exact, and `0 - c` keeps a zero constant `+0` as that sum would).
    pub fn negated(mut self) -> Self {
        for c in &mut self.coefs[..self.len] {
            *c = -*c;
        }
        self.constant = 0.0 - self.constant;
        self
    }

    /// The same function plus a constant.
    pub fn plus(mut self, c: f64) -> Self {
        self.constant += c;
        self
    }

    /// Its value at x.
    #[inline]
    pub fn eval(&self, x: &[f64]) -> f64 {
        self.terms()
            .fold(self.constant, |acc, (col, c)| acc + c * x[col])
    }

    /// Its value and the sum of the magnitudes of its parts at x, in one pass (the scale of a
    /// relative tolerance; the value is the same number as [`Lin::eval`]'s).
    #[inline]
    pub fn value_and_magnitude(&self, x: &[f64]) -> (f64, f64) {
        let (mut value, mut size) = (self.constant, self.constant.abs());
        for (&col, &c) in self.cols[..self.len].iter().zip(&self.coefs[..self.len]) {
            let term = c * x[col];
            value += term;
            size += term.abs();
        }
        (value, size)
    }

    /// Its (column, coefficient) terms.
    #[inline]
    pub fn terms(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.cols[..self.len]
            .iter()
            .copied()
            .zip(self.coefs[..self.len].iter().copied())
    }

    /// Whether a term's column is at or beyond `first`.
    pub fn touches_from(&self, first: usize) -> bool {
        self.cols[..self.len].iter().any(|&c| c >= first)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn initial_pins_follow_the_kinematics_and_never_reverse() {
        let params = PlannerParams {
            pin: 3,
            ts: 0.5,
            ..PlannerParams::default()
        };
        let pins = initial_pins(10.0, 2.0, 1.0, &params);
        let expect: Vec<f64> = (0..4)
            .map(|i| {
                let t = i as f64 * 0.5;
                10.0 + 2.0 * t + 0.5 * t * t
            })
            .collect();
        for (p, e) in pins.iter().zip(&expect) {
            assert!((p - e).abs() < 1e-12);
        }
        // 2 m/s braking at 4 m/s² stops after 0.5 s at 10 + 0.5 m and holds.
        let pins = initial_pins(10.0, 2.0, -4.0, &params);
        assert!((pins[1] - 10.5).abs() < 1e-12);
        assert!((pins[2] - 10.5).abs() < 1e-12 && (pins[3] - 10.5).abs() < 1e-12);
        let pins = initial_pins(3.0, -1.0, -1.0, &params);
        assert!(pins.iter().all(|&p| p == 3.0));
    }

    #[test]
    fn derivatives_of_a_cubic_are_its_exact_forward_differences() {
        // s = t³: v_0 = ts², a_0 = 6 ts (at step ts from t = 0), j = 6.
        let ts = 0.1;
        let s: Vec<f64> = (0..6).map(|i| (i as f64 * ts).powi(3)).collect();
        let (v, a, j) = derivatives(&s, ts);
        assert_eq!((v.len(), a.len(), j.len()), (5, 4, 3));
        assert!((v[0] - ts * ts).abs() < 1e-12);
        assert!((a[0] - 6.0 * ts).abs() < 1e-9);
        assert!(j.iter().all(|j| (j - 6.0).abs() < 1e-7));
    }

    #[test]
    fn layout_places_shared_points_once_and_tails_per_branch() {
        let layout = Layout {
            n: 10,
            pin: 2,
            branches: 2,
        };
        assert_eq!(layout.tail_len(), 5);
        assert_eq!(layout.nvar(), 12);
        assert_eq!(layout.col(0, 2), None);
        assert_eq!(layout.col(1, 3), Some(0));
        assert_eq!(layout.col(0, 4), layout.col(1, 4));
        assert_eq!(layout.col(0, 5), Some(2));
        assert_eq!(layout.col(1, 5), Some(7));
        assert_eq!(layout.col(1, 9), Some(11));
    }

    #[test]
    fn deviation_coordinates_reproduce_the_sequence() {
        let layout = Layout {
            n: 8,
            pin: 2,
            branches: 1,
        };
        let pinned = [100.0, 101.0, 102.5];
        let frame = Frame::new(&pinned, 0.1);
        let x = [0.1, -0.2, 0.3, 0.0, 0.5];
        let d = frame.sequence(layout, 0, &x);
        // d_i = s_i - s_P; the free ones are v_pin (t_i - t_P) + x.
        assert!((d[0] + 2.5).abs() < 1e-12 && d[2] == 0.0);
        assert!((d[3] - (15.0 * 0.1 + 0.1)).abs() < 1e-12);
        // A stencil in the variables evaluates to the same number as on d.
        let lin = Lin::new(
            layout,
            &frame,
            0,
            &[(4, 1.0), (3, -3.0), (2, 3.0), (1, -1.0)],
        );
        let direct = d[4] - 3.0 * d[3] + 3.0 * d[2] - d[1];
        assert!((lin.eval(&x) - direct).abs() < 1e-12);
    }

    #[test]
    fn a_negated_row_has_the_bits_of_the_row_built_negated() {
        let layout = Layout {
            n: 12,
            pin: 2,
            branches: 2,
        };
        let pinned = [99.7, 101.13, 102.9];
        let frame = Frame::new(&pinned, 0.1);
        let (k1, k2) = (1.0 / 0.1, 1.0 / (0.1 * 0.1));
        let bits = |l: &Lin| {
            let coefs: Vec<u64> = l.coefs[..l.len].iter().map(|c| c.to_bits()).collect();
            (l.len, l.cols, coefs, l.constant.to_bits())
        };
        for branch in 0..2 {
            for i in 0..layout.n - 2 {
                // Stencils over pinned points only, pinned and free, free only.
                let terms = [(i + 2, k2), (i + 1, -2.0 * k2), (i, k2)];
                let neg = terms.map(|(j, c)| (j, -c));
                let built = Lin::new(layout, &frame, branch, &neg);
                let negated = Lin::new(layout, &frame, branch, &terms).negated();
                assert_eq!(bits(&built), bits(&negated), "branch {branch} point {i}");
                let v = Lin::new(layout, &frame, branch, &[(i + 1, k1), (i, -k1)]).negated();
                let built = Lin::new(layout, &frame, branch, &[(i + 1, -k1), (i, k1)]);
                assert_eq!(bits(&built), bits(&v), "branch {branch} point {i}");
            }
        }
        // A zero constant (d_P = 0, a zero coefficient) stays +0, as the sum that builds it
        // starts from +0.
        let zero = Lin::new(layout, &frame, 0, &[(2, 1.0), (3, 0.0)]);
        assert_eq!(zero.constant.to_bits(), 0.0_f64.to_bits());
        let built = Lin::new(layout, &frame, 0, &[(2, -1.0), (3, -0.0)]);
        assert_eq!(bits(&built), bits(&zero.negated()));
    }
}
