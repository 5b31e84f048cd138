//! The hard constraints of `planner.md` as rows `lin(x) <= upper` and second-order cones.
//!
//! - speed `0 <= v_i <= v_max`, `i = 0..n-2`; acceleration `a_min <= a_i <= a_max`,
//!   `i = 0..n-3` (only rows with a free point);
//! - gap `s_i + time_gap · v_i <= lo_i - d0` at a branch's free indices where the object is
//!   present (`v_{n-2}` at the last index);
//! - Plan Z, `i = P..2P-1`: with `y_i = Z_i - d0 - s_i - t_react · v_i`,
//!   `‖(√2 · v_i, y_i - b_safe)‖₂ <= y_i + b_safe`, i.e. `v_i² <= 2 · b_safe · y_i`,
//!   where the object's stopping bound is `Z_i = min_{j=0..=i} (lo_j + stop_j)`,
//!   `stop_j = max(u_j, 0)² / (2 · b_obj)` (see [`stop_bound`]); and also at the next plan's
//!   first pinned state, `s_2P` with the backward speed `(s_2P - s_2P-1)/ts`, which is what
//!   the next plan's pinned stopping-distance check reads: so the brake stays possible from
//!   plan to plan (recursive feasibility, the paper's Sec. V-B: after the part the next plan
//!   pins, a safe stop must remain; without this row the next plan's pins may sit one step's
//!   travel inside the bound and fall back to plan Z);
//! - at a crossing conflict (`crate::conflict`), the pass row `-s_i <= -(zone_end +
//!   ego_length)` at the deadline's index of the passing branch and the yield rows
//!   `s_i + time_gap · v_i <= zone_start - d0` over the vehicle's occupancy of the yielding
//!   branch;
//! - the trust region `|x_c - x̄_c| <= Δ` of the sequential convex loop.
//!
//! The same rows check a returned solution: a row violated by more than 1e-6 relative to
//! the magnitude of its terms makes the plan fall back to Z.
//!
//! Every row but the pass row grows with `s_i` and `v_i >= 0`: more motion can only violate
//! it. That monotonicity is what makes the full brake a feasibility certificate
//! ([`Constraints::infeasibility`]); the pass row shrinks with motion and has the fastest
//! motion as its certificate instead ([`Constraints::unreachable`]).

use phantasis_model::{ObjectPrediction, PlannerParams};

use crate::grid::{stencil, Frame, Layout, Lin};

/// Relative tolerance of the solution check.
pub(crate) const CHECK_TOL: f64 = 1e-6;

/// What a row or cone expresses, for fallback reasons.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Kind {
    /// `v_i <= v_max`.
    SpeedMax,
    /// `v_i >= 0`.
    SpeedMin,
    /// `a_i <= a_max`.
    AccelMax,
    /// `a_i >= a_min`.
    AccelMin,
    /// The gap to an object (its id).
    Gap(u64),
    /// The Plan-Z stopping point behind an object (its id).
    PlanZ(u64),
    /// Passing a crossing vehicle (its id): the ego's rear past the zone by the deadline.
    Pass(u64),
    /// Yielding to a crossing vehicle (its id): before the zone while it can be in it.
    Yield(u64),
    /// The trust region of the risk loop.
    Trust,
}

impl Kind {
    /// Whether rows of this kind grow with `s_i` and `v_i >= 0` (every kind but the pass row
    /// and the trust region; the speed and acceleration lower bounds are met by the full
    /// brake itself).
    pub fn grows_with_motion(self) -> bool {
        matches!(
            self,
            Kind::SpeedMax | Kind::Gap(_) | Kind::PlanZ(_) | Kind::Yield(_)
        )
    }
}

/// A linear row `lin(x) <= upper`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Row {
    /// The constrained function.
    pub lin: Lin,
    /// Its upper bound.
    pub upper: f64,
    /// What it expresses.
    pub kind: Kind,
    /// Branch and support index it belongs to.
    pub at: (usize, usize),
}

/// A second-order cone `t >= ‖(u1, u2)‖₂`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cone {
    /// The cone's components `(t, u1, u2)`.
    pub parts: [Lin; 3],
    /// What it expresses.
    pub kind: Kind,
    /// Support index it belongs to.
    pub index: usize,
}

/// Every row and cone of one problem.
#[derive(Debug, Clone, Default)]
pub(crate) struct Constraints {
    /// Linear rows, in emission order.
    pub rows: Vec<Row>,
    /// Cones, in emission order.
    pub cones: Vec<Cone>,
    /// What the kinematic rows at the start of `rows` were built for, if they are.
    kinematics: Option<Kinematics>,
}

/// The kinematic rows of every branch as [`Constraints::start`] built them: the layout and
/// parameters (bits) they are a function of, and how many rows they are. Of the pins they
/// depend on through their constants only.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Kinematics {
    layout: Layout,
    /// `ts`, `v_max`, `a_max`, `a_min` and the tail's deceleration, bits.
    params: [u64; 5],
    rows: usize,
}

impl Kinematics {
    fn of(layout: Layout, params: &PlannerParams, tail_decel: f64, rows: usize) -> Kinematics {
        let p = [
            params.ts,
            params.v_max,
            params.a_max,
            params.a_min,
            tail_decel,
        ];
        Kinematics {
            layout,
            params: p.map(f64::to_bits),
            rows,
        }
    }
}

/// The lower bound `lo_i = mean_i - k · std_i` of an object relative to the origin, m.
pub(crate) fn lower_bound(
    object: &ObjectPrediction,
    i: usize,
    params: &PlannerParams,
    frame: &Frame,
) -> f64 {
    object.mean[i] - params.truncation_k * object.std[i] - frame.origin
}

/// The point an object stops at, at the earliest, as seen from index i: `Z_i = min_{j=0..=i}
/// (lo_j + max(u_j, 0)²/(2 b_obj))`, m (absolute).
///
/// `planner.md` writes `lo_i + stop_i`: the object's position predicted for `t_i` plus its
/// braking distance from there. The prediction extrapolates the object's speed from the
/// observation at `t_0`, so that bound assumes the object does not brake before `t_i`; an
/// object that brakes at `b_obj` from `t_0` on stops `u·(t_i - t_0)` earlier. Its earliest
/// stopping point from any `t_j` is `lo_j + stop_j` (braking from `t_0` or later ends no
/// earlier than braking from `t_0` does), so the minimum over `j <= i` is the bound that holds
/// whatever the object does after the observation (Shalev-Shwartz et al.'s responsibility
/// rule). For a stationary object (`u = 0`) it is `min_j lo_j = lo_i`, as written.
pub(crate) fn stop_bound(object: &ObjectPrediction, i: usize, params: &PlannerParams) -> f64 {
    (0..=i)
        .map(|j| {
            let u = object.speed[j].max(0.0);
            object.mean[j] - params.truncation_k * object.std[j] + u * u / (2.0 * params.b_obj)
        })
        .fold(f64::INFINITY, f64::min)
}

/// How far a row's bound must move for `x` to meet it, m (its units), when `x` violates it
/// by more than [`CHECK_TOL`] relative to the magnitude of its terms.
fn row_relaxation(row: &Row, x: &[f64]) -> Option<f64> {
    let (excess, scale) = row.excess(x);
    (excess.is_nan() || excess > CHECK_TOL * scale).then_some(excess)
}

/// How far a Plan-Z cone's bound must move for `x` to meet it, m, when `x` violates it.
/// The parts are `(y + b, √2·v, y - b)`: `v² <= 2 b y` needs `y >= u1² / (4 b)`.
fn cone_relaxation(cone: &Cone, x: &[f64]) -> Option<f64> {
    let [t, u1, u2] = cone.parts.map(|p| p.eval(x));
    let excess = u1.hypot(u2) - t;
    if !(excess.is_nan() || excess > CHECK_TOL * (1.0 + t.abs() + u1.hypot(u2))) {
        return None;
    }
    let (y, b) = (0.5 * (t + u2), 0.5 * (t - u2));
    Some(u1 * u1 / (4.0 * b) - y)
}

/// `s_i + time_gap · v_i` of one branch, `v_i` the forward difference (`v_{n-2}` at the last
/// index, where none exists).
fn gap_lin(layout: Layout, frame: &Frame, branch: usize, params: &PlannerParams, i: usize) -> Lin {
    let g = params.time_gap / params.ts;
    let terms = if i + 1 < layout.n {
        [(i, 1.0 - g), (i + 1, g)]
    } else {
        [(i, 1.0 + g), (i - 1, -g)]
    };
    Lin::new(layout, frame, branch, &terms)
}

/// The bound of the row `-a_i <= decel`: the tail's deceleration for an acceleration that
/// reaches into a branch's tail (`i >= 2P - 1`), else `-a_min`.
fn accel_min_bound(layout: Layout, i: usize, params: &PlannerParams, tail_decel: f64) -> f64 {
    if i + 1 >= 2 * layout.pin {
        tail_decel
    } else {
        -params.a_min
    }
}

impl Row {
    /// `lin(x) - upper` (positive when violated) and the scale of its relative tolerance,
    /// `1 + |terms of lin at x| + |upper|`.
    #[inline]
    pub fn excess(&self, x: &[f64]) -> (f64, f64) {
        let (value, size) = self.lin.value_and_magnitude(x);
        (value - self.upper, 1.0 + size + self.upper.abs())
    }
}

impl Constraints {
    /// Starts the rows of a new problem with the kinematic rows of every branch
    /// ([`Constraints::kinematic`]). When the last problem started with the same layout and
    /// parameters, its rows are kept and only their constants and bounds written again: the
    /// same numbers as building them anew.
    pub fn start(
        &mut self,
        layout: Layout,
        frame: &Frame,
        params: &PlannerParams,
        tail_decel: f64,
    ) {
        self.cones.clear();
        if let Some(k) = self.kinematics {
            if k == Kinematics::of(layout, params, tail_decel, k.rows) && self.rows.len() >= k.rows
            {
                self.rows.truncate(k.rows);
                self.refresh_kinematic(layout, frame, params, tail_decel);
                return;
            }
        }
        self.rows.clear();
        for branch in 0..layout.branches {
            self.kinematic(layout, frame, branch, params, tail_decel);
        }
        self.kinematics = Some(Kinematics::of(layout, params, tail_decel, self.rows.len()));
    }

    /// The constants and bounds of the kinematic rows [`Constraints::start`] kept, for the
    /// pins of `frame`.
    fn refresh_kinematic(
        &mut self,
        layout: Layout,
        frame: &Frame,
        params: &PlannerParams,
        tail_decel: f64,
    ) {
        for row in &mut self.rows {
            let i = row.at.1;
            let constant = |order: usize| {
                let (terms, len) = stencil(order, i, params.ts);
                Lin::constant_of(layout, frame, &terms[..len])
            };
            let (speed, accel) = (|| constant(1), || constant(2));
            (row.lin.constant, row.upper) = match row.kind {
                Kind::SpeedMax => (speed(), params.v_max),
                Kind::SpeedMin => (0.0 - speed(), 0.0),
                Kind::AccelMax => (accel(), params.a_max),
                Kind::AccelMin => (
                    0.0 - accel(),
                    accel_min_bound(layout, i, params, tail_decel),
                ),
                _ => continue,
            };
        }
    }

    /// Adds a row with at least one free point; a later branch's row on shared points only
    /// is left out, as branch 0 already has the identical row (every branch has its
    /// kinematic rows and the gap rows of the objects all branches treat as real).
    fn push(&mut self, layout: Layout, lin: Lin, upper: f64, kind: Kind, at: (usize, usize)) {
        let first_own_col = if at.0 == 0 { 0 } else { layout.pin };
        if lin.touches_from(first_own_col) {
            self.push_own(lin, upper, kind, at);
        }
    }

    /// Adds a row of one branch's own (no other branch has it) with at least one free point,
    /// shared points included.
    fn push_own(&mut self, lin: Lin, upper: f64, kind: Kind, at: (usize, usize)) {
        if lin.len > 0 {
            self.rows.push(Row {
                lin,
                upper,
                kind,
                at,
            });
        }
    }

    /// Speed and acceleration rows of one branch; the accelerations that reach into its tail
    /// (`a_i`, `i >= 2P - 1`) brake at most `tail_decel` (m/s², positive, at most `-a_min`).
    pub fn kinematic(
        &mut self,
        layout: Layout,
        frame: &Frame,
        branch: usize,
        params: &PlannerParams,
        tail_decel: f64,
    ) {
        let difference = |order: usize, i: usize| {
            let (terms, len) = stencil(order, i, params.ts);
            Lin::new(layout, frame, branch, &terms[..len])
        };
        for i in layout.pin..=layout.n - 2 {
            let v = difference(1, i);
            self.push(layout, v, params.v_max, Kind::SpeedMax, (branch, i));
            self.push(layout, v.negated(), 0.0, Kind::SpeedMin, (branch, i));
        }
        for i in layout.pin - 1..=layout.n - 3 {
            let a = difference(2, i);
            self.push(layout, a, params.a_max, Kind::AccelMax, (branch, i));
            let decel = accel_min_bound(layout, i, params, tail_decel);
            self.push(layout, a.negated(), decel, Kind::AccelMin, (branch, i));
        }
    }

    /// Gap rows of one branch to one object, at free indices `i >= from` where it is present.
    pub fn gap(
        &mut self,
        layout: Layout,
        frame: &Frame,
        branch: usize,
        params: &PlannerParams,
        object: &ObjectPrediction,
        from: usize,
    ) {
        for i in from.max(layout.pin + 1)..layout.n {
            if !object.is_present(i) {
                continue;
            }
            let lin = gap_lin(layout, frame, branch, params, i);
            let upper = lower_bound(object, i, params, frame) - params.d0;
            self.push(layout, lin, upper, Kind::Gap(object.id), (branch, i));
        }
    }

    /// The pass row of one branch: `s_i >= clear` (m, absolute) at support point `i`, as
    /// `-s_i <= -clear` (kept even at a pinned point when the pins miss it).
    pub fn pass(
        &mut self,
        layout: Layout,
        frame: &Frame,
        branch: usize,
        (clear, i): (f64, usize),
        vehicle: u64,
    ) {
        let row = Row {
            lin: Lin::new(layout, frame, branch, &[(i, -1.0)]),
            upper: frame.origin - clear,
            kind: Kind::Pass(vehicle),
            at: (branch, i),
        };
        // A deadline at a pinned point is met or missed by the pins alone: a met one needs
        // no row, a missed one stays for the fastest-motion certificate to report.
        if row.lin.len > 0 || row_relaxation(&row, &[]).is_some() {
            self.rows.push(row);
        }
    }

    /// The yield rows of one branch: the gap row `s_i + time_gap · v_i <= stop` (m,
    /// absolute) at every free support point `i` in `first..=last`.
    pub fn yield_rows(
        &mut self,
        layout: Layout,
        frame: &Frame,
        branch: usize,
        params: &PlannerParams,
        (stop, first, last): (f64, usize, usize),
        vehicle: u64,
    ) {
        for i in first.max(layout.pin + 1)..=last.min(layout.n - 1) {
            let lin = gap_lin(layout, frame, branch, params, i);
            self.push_own(lin, stop - frame.origin, Kind::Yield(vehicle), (branch, i));
        }
    }

    /// Plan-Z cones to one object where it is present: at `i = P..2P-1` with the forward
    /// speed `v_i`, and at the next plan's first pinned state `i = 2P` with the backward
    /// speed `(s_2P - s_2P-1)/ts`; `b` is the object's reserve deceleration (m/s², `b_safe`
    /// unless graded, see [`crate::policies::reserve`]).
    pub fn plan_z(
        &mut self,
        layout: Layout,
        frame: &Frame,
        params: &PlannerParams,
        object: &ObjectPrediction,
        b: f64,
    ) {
        let ts = params.ts;
        let r = params.t_react / ts;
        for i in layout.pin..2 * layout.pin {
            if !object.is_present(i) {
                continue;
            }
            let bound = stop_bound(object, i, params) - frame.origin - params.d0;
            // y = bound - s_i - t_react (s_{i+1} - s_i)/ts
            let y = Lin::new(layout, frame, 0, &[(i, r - 1.0), (i + 1, -r)]).plus(bound);
            let v = Lin::new(
                layout,
                frame,
                0,
                &[
                    (i + 1, std::f64::consts::SQRT_2 / ts),
                    (i, -std::f64::consts::SQRT_2 / ts),
                ],
            );
            self.cones.push(Cone {
                parts: [y.plus(b), v, y.plus(-b)],
                kind: Kind::PlanZ(object.id),
                index: i,
            });
        }
        let last = 2 * layout.pin;
        if object.is_present(last) {
            // The next plan's first pinned state: s_2P at the backward speed
            // (s_2P - s_2P-1)/ts, as the pinned stopping-distance check reads it.
            let bound = stop_bound(object, last, params) - frame.origin - params.d0;
            let y = Lin::new(layout, frame, 0, &[(last, -1.0 - r), (last - 1, r)]).plus(bound);
            let v = Lin::new(
                layout,
                frame,
                0,
                &[
                    (last, std::f64::consts::SQRT_2 / ts),
                    (last - 1, -std::f64::consts::SQRT_2 / ts),
                ],
            );
            self.cones.push(Cone {
                parts: [y.plus(b), v, y.plus(-b)],
                kind: Kind::PlanZ(object.id),
                index: last,
            });
        }
    }

    /// Trust-region rows `x_c - x̄_c <= Δ` and `x̄_c - x_c <= Δ` for every variable.
    pub fn trust(&mut self, center: &[f64], delta: f64) {
        for (c, &xc) in center.iter().enumerate() {
            self.rows.push(Row {
                lin: Lin::variable(c, 1.0),
                upper: delta + xc,
                kind: Kind::Trust,
                at: (0, c),
            });
            self.rows.push(Row {
                lin: Lin::variable(c, -1.0),
                upper: delta - xc,
                kind: Kind::Trust,
                at: (0, c),
            });
        }
    }

    /// Why the rows cannot all hold, when the full brake `brake` ([`Frame::full_brake`])
    /// violates one that grows with motion: such a row is then violated by every point that
    /// keeps `a_i >= a_min` and `v_i >= 0`. Speed-limit, gap, yield and Plan-Z rows grow with
    /// `s_i` and `v_i >= 0`, and the full brake has the smallest of both at every index; it
    /// meets the other rows (`a_min <= a_i <= 0 <= a_max`, `v_i >= 0`) itself. So without
    /// pass rows the full brake is feasible exactly when the problem is (trust rows excepted:
    /// call this before the risk loop). A pass row shrinks with motion: the full brake
    /// violating it proves nothing, and with pass rows a full brake that meets every other
    /// row only says that they do not make the problem infeasible on their own (the solver
    /// decides; see [`Constraints::unreachable`] for the pass rows' own certificate).
    /// `None` when the full brake meets every row that grows with motion, and every cone, to
    /// [`CHECK_TOL`].
    ///
    /// [`Frame::full_brake`]: crate::grid::Frame::full_brake
    pub fn infeasibility(&self, brake: &[f64], names: &[&'static str]) -> Option<Infeasible> {
        self.exceeded(brake, names)
            .find(|&(kind, excess, _)| !excess.is_nan() && kind.is_none_or(Kind::grows_with_motion))
            .map(|(_, excess, place)| Infeasible { place, excess })
    }

    /// Why a pass row cannot hold, when the fastest motion `fastest` ([`Frame::fastest`])
    /// violates one: no motion with `a_i <= a_max` and `v_i <= v_max` is farther at any index,
    /// so every motion violates it. `None` when the fastest motion meets every pass row.
    ///
    /// [`Frame::fastest`]: crate::grid::Frame::fastest
    pub fn unreachable(&self, fastest: &[f64], names: &[&'static str]) -> Option<String> {
        self.exceeded(fastest, names)
            .find(|&(kind, excess, _)| excess.is_nan() || matches!(kind, Some(Kind::Pass(_))))
            .map(|(_, excess, what)| {
                format!(
                    "infeasible: even the fastest motion (a_max up to v_max) misses {what} by {excess:.3e} m: the ego cannot clear the conflict zone in time"
                )
            })
    }

    /// Whether any pass row is among the rows.
    pub fn has_pass_rows(&self) -> bool {
        self.rows.iter().any(|r| matches!(r.kind, Kind::Pass(_)))
    }

    /// Relaxes every gap or yield row and Plan-Z cone that the full brake `brake`
    /// ([`Frame::full_brake`]) violates by at most `tol` (m) just enough for the full brake
    /// to meet it, and returns the largest relaxation, m. `Err` with the reason when a row
    /// or cone needs more than `tol`, or another kind of row that grows with motion is
    /// violated: the problem stays infeasible. Only the pinned state can make the full brake
    /// violate such a row: it has the smallest position and speed at every index. Pass rows
    /// are left as they are (the full brake is no measure of them).
    ///
    /// [`Frame::full_brake`]: crate::grid::Frame::full_brake
    pub fn relax(
        &mut self,
        brake: &[f64],
        tol: f64,
        names: &[&'static str],
    ) -> Result<f64, String> {
        // First every shift is checked, then all are applied: a refusal changes nothing.
        let mut largest: f64 = 0.0;
        let measured = |row: &&Row| !matches!(row.kind, Kind::Pass(_));
        for row in self.rows.iter().filter(measured) {
            if let Some(excess) = row_relaxation(row, brake) {
                if !matches!(row.kind, Kind::Gap(_) | Kind::Yield(_))
                    || excess.is_nan()
                    || excess > tol
                {
                    let (branch, i) = row.at;
                    return Err(format!(
                        "infeasible: even a full brake at a_min violates {:?} at index {i} of branch {} by {excess:.3e}",
                        row.kind, names[branch]
                    ));
                }
                largest = largest.max(excess);
            }
        }
        for cone in &self.cones {
            if let Some(shift) = cone_relaxation(cone, brake) {
                if shift.is_nan() || shift > tol {
                    return Err(format!(
                        "infeasible: even a full brake at a_min violates {:?} at index {} by {shift:.3e} m",
                        cone.kind, cone.index
                    ));
                }
                largest = largest.max(shift);
            }
        }
        for row in self
            .rows
            .iter_mut()
            .filter(|r| !matches!(r.kind, Kind::Pass(_)))
        {
            if let Some(excess) = row_relaxation(row, brake) {
                row.upper += excess;
            }
        }
        for cone in &mut self.cones {
            if let Some(shift) = cone_relaxation(cone, brake) {
                cone.parts[0].constant += shift;
                cone.parts[2].constant += shift;
            }
        }
        Ok(largest)
    }

    /// The first row or cone violated at x by more than [`CHECK_TOL`] relative to the
    /// magnitude of its terms, described in words.
    pub fn violation(&self, x: &[f64], names: &[&'static str]) -> Option<String> {
        first_violation(self.exceeded(x, names))
    }

    /// [`Constraints::violation`] of a point the active-set certificate accepted, which
    /// holds every row to a thousandth of [`CHECK_TOL`] already: only its cones are checked
    /// (the certificate bounds a cone's `u² + w² - t²`, which lets a point within a few
    /// hundredths of a millimetre of the apex pass that this test does not).
    pub fn certified_violation(&self, x: &[f64]) -> Option<String> {
        first_violation(self.exceeded_cones(x))
    }

    /// Every row, then every cone, that `x` exceeds by more than [`CHECK_TOL`] relative to
    /// the magnitude of its terms (or where the excess is not a number), in order: the row's
    /// kind (`None` for a cone), the excess, and where it is in words.
    fn exceeded<'a>(
        &'a self,
        x: &'a [f64],
        names: &'a [&'static str],
    ) -> impl Iterator<Item = (Option<Kind>, f64, Place)> + 'a {
        let rows = self.rows.iter().filter_map(move |row| {
            // The scale only matters for a row beyond its bound.
            let over = row.lin.eval(x) - row.upper;
            if over <= 0.0 {
                return None;
            }
            let (excess, scale) = row.excess(x);
            (excess.is_nan() || excess > CHECK_TOL * scale).then(|| {
                let (branch, index) = row.at;
                let place = Place::Row {
                    kind: row.kind,
                    index,
                    branch: names[branch],
                };
                (Some(row.kind), excess, place)
            })
        });
        rows.chain(self.exceeded_cones(x))
    }

    /// The cones of [`Constraints::exceeded`].
    fn exceeded_cones<'a>(
        &'a self,
        x: &'a [f64],
    ) -> impl Iterator<Item = (Option<Kind>, f64, Place)> + 'a {
        self.cones.iter().filter_map(move |cone| {
            let [t, u1, u2] = cone.parts.map(|p| p.eval(x));
            let excess = u1.hypot(u2) - t;
            let scale = 1.0 + t.abs() + u1.hypot(u2);
            (excess.is_nan() || excess > CHECK_TOL * scale).then(|| {
                let place = Place::Cone {
                    kind: cone.kind,
                    index: cone.index,
                };
                (None, excess, place)
            })
        })
    }
}

/// The first of `exceeded` in words, the reason of a solution that fails its check.
fn first_violation(
    mut exceeded: impl Iterator<Item = (Option<Kind>, f64, Place)>,
) -> Option<String> {
    exceeded
        .next()
        .map(|(_, excess, what)| format!("solution violates {what} by {excess:.3e}"))
}

/// Where a row or cone is, for a reason in words (formatted only when one is given).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Place {
    /// A linear row: its kind, support index and branch name.
    Row {
        kind: Kind,
        index: usize,
        branch: &'static str,
    },
    /// A Plan-Z cone: its kind and support index.
    Cone { kind: Kind, index: usize },
}

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Place::Row {
                kind,
                index,
                branch,
            } => write!(f, "{kind:?} at index {index} of branch {branch}"),
            Place::Cone { kind, index } => write!(f, "{kind:?} at index {index}"),
        }
    }
}

/// The full brake violating a row that grows with motion: the problem is infeasible.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Infeasible {
    /// The first such row (or cone).
    pub place: Place,
    /// By how much, in the row's unit.
    pub excess: f64,
}

impl std::fmt::Display for Infeasible {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "infeasible: even a full brake at a_min violates {} by {:.3e}",
            self.place, self.excess
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every number of a row, bit for bit.
    fn row_bits(r: &Row) -> (Vec<u64>, Vec<usize>, u64, u64, Kind, (usize, usize)) {
        let coefs = r.lin.coefs[..r.lin.len]
            .iter()
            .map(|c| c.to_bits())
            .collect();
        let cols = r.lin.cols[..r.lin.len].to_vec();
        (
            coefs,
            cols,
            r.lin.constant.to_bits(),
            r.upper.to_bits(),
            r.kind,
            r.at,
        )
    }

    #[test]
    fn kept_kinematic_rows_refreshed_for_new_pins_are_the_rows_built_anew() {
        let params = PlannerParams::default();
        let (n, pin) = (params.n, params.pin);
        let layout = Layout {
            n,
            pin,
            branches: 2,
        };
        let frame = |v: f64, a: f64| {
            let pins: Vec<f64> = (0..=pin)
                .map(|k| 3.0 + v * k as f64 * params.ts + a * (k * k) as f64)
                .collect();
            Frame::new(&pins, params.ts)
        };
        let mut kept = Constraints::default();
        kept.start(layout, &frame(10.0, 0.01), &params, 3.0);
        kept.rows.push(kept.rows[0]);
        for (v, a) in [(12.5, -0.02), (0.0, 0.0), (7.0, 0.013)] {
            let f = frame(v, a);
            kept.start(layout, &f, &params, 3.0);
            let mut fresh = Constraints::default();
            for branch in 0..2 {
                fresh.kinematic(layout, &f, branch, &params, 3.0);
            }
            assert_eq!(kept.rows.len(), fresh.rows.len());
            for (a, b) in kept.rows.iter().zip(&fresh.rows) {
                assert_eq!(row_bits(a), row_bits(b));
            }
        }
        // Another tail deceleration builds them anew.
        kept.start(layout, &frame(9.0, 0.0), &params, 2.0);
        let last = kept.rows.last().unwrap();
        assert_eq!((last.kind, last.upper), (Kind::AccelMin, 2.0));
    }

    #[test]
    fn the_stop_bound_holds_when_a_lead_brakes_right_after_the_observation() {
        // A lead observed at 40 m with 10 m/s, predicted at constant speed (std 0.2 m): at
        // t_3 = 0.3 s the prediction is 43 m, and lo_3 + u²/(2 b_obj) = 42.4 + 100/16
        // = 48.65 m. Braking at 8 m/s² from t_0 it stops at 40 + 6.25 = 46.25 m, and
        // lo_0 + stop_0 = 39.4 + 6.25 = 45.65 m is the bound at every index.
        let params = PlannerParams::default();
        let n = params.n;
        let lead = ObjectPrediction {
            id: 1,
            existence: 1.0,
            mean: (0..n).map(|i| 40.0 + 10.0 * i as f64 * params.ts).collect(),
            std: vec![0.2; n],
            speed: vec![10.0; n],
            present: None,
            kind: phantasis_model::ObjectKind::Tracked,
        };
        for i in 0..4 {
            assert!((stop_bound(&lead, i, &params) - 45.65).abs() < 1e-12);
        }
        // A stationary object whose std grows: the bound is lo_i itself, 30 - 3·(0.1 + 0.1 i).
        let wall = ObjectPrediction {
            speed: vec![0.0; n],
            mean: vec![30.0; n],
            std: (0..n).map(|i| 0.1 + 0.1 * i as f64).collect(),
            ..lead
        };
        for i in 0..4 {
            let expect = 30.0 - 3.0 * (0.1 + 0.1 * i as f64);
            assert!((stop_bound(&wall, i, &params) - expect).abs() < 1e-12);
        }
    }
}
