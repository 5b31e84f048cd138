//! A crossing conflict with a vehicle of unknown intention: when the vehicle can be in the
//! conflict zone, and the two homotopy classes of the ego's motion around it (Taş, Hauser &
//! Stiller 2018), pass and yield, as rows of the optimization.
//!
//! With the request's truncation `k`, the vehicle's distance `D ± σ_D` to the ego lane, its
//! speed `u ± σ_u` toward the ego path and its travel `X` from entering the ego lane until its
//! rear has left it (all at `t_0`, [`CrossingConflict`]):
//!
//! ```text
//! t_in  = (D - k σ_D) / (u + k σ_u)        earliest arrival (0 when D - k σ_D <= 0)
//! t_out = (D + X + k σ_D) / (u - k σ_u)    latest exit
//! ```
//!
//! each infinite where its speed bound is not positive (a vehicle predicted standing,
//! `u = σ_u = 0`, never arrives; one that may stand still never leaves). That is the
//! occupancy of a vehicle that **goes**. One taken to **yield** stops before the ego lane when
//! it can, at the deceleration `b_y = yield_decel` of a yielding driver,
//!
//! ```text
//! max(u, 0)² / (2 b_y) < D        then it never arrives (t_in = t_out = ∞)
//! ```
//!
//! (the stop capability of the release rule of hidden lanes, on the estimate's means: a
//! braking track's speed lags its true speed, and the capability is a statement of intent,
//! not a bound); one that cannot stop in time arrives as if it went. One that **waits** lets
//! an ego that has committed to the zone clear it: no occupancy (`crate::solve`'s last
//! resort for an ego that can no longer stop before the zone, where stopping would leave
//! it standing in the vehicle's way). With the margin
//! `m = conflict_margin` (a post-encroachment time) and `t_i = i · ts`:
//!
//! - **pass**: the ego's rear is past the zone's far edge by `t_in - m`,
//!   `s_i >= zone_end + ego_length` at `i = ⌊(t_in - m)/ts⌋`, the last support point not after
//!   the deadline (positions never decrease, so every later point is past too). A deadline
//!   beyond the horizon needs no row; one at a pinned point (or before `t_0`) is met or not by
//!   the pins alone: met, no row; not met, the alternative is infeasible.
//! - **yield**: the ego stays before the zone while the vehicle can be in it,
//!   `s_i + time_gap · v_i <= zone_start - d0` (a gap row to a standing obstacle at the zone's
//!   start) at every `i` from `⌊t_in/ts⌋` to `⌈(t_out + m)/ts⌉` (the last index when that is
//!   beyond the horizon).
//!
//! Both discretizations are conservative: the pass row holds at a point no later than the
//! deadline, the yield rows at points covering `[t_in, t_out + m]`.
//!
//! A pass row is a *lower* bound on progress: unlike every other row it grows with *less*
//! motion, so the full brake, which has the smallest position and speed at every index, is no
//! certificate for it (see `constraints::Constraints::infeasibility`). Its own certificate is
//! the fastest motion from the pins ([`crate::grid::Frame::fastest`]): it has the largest
//! position at every index, so a pass row it violates is violated by every motion.

use phantasis_model::{CrossingConflict, PlanRequest, PlannerParams};

/// What the vehicle is taken to do: the occupancy's hypothesis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Intention {
    /// It goes: it holds its speed through the zone.
    Goes,
    /// It yields: it stops before the ego lane when it can.
    Yields,
    /// It waits until a committed ego has cleared the zone.
    Waits,
}

/// When the conflict's vehicle can be in the zone, s after `t_0` (infinite: never within any
/// horizon).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Occupancy {
    /// Earliest arrival at the ego lane, s.
    pub t_in: f64,
    /// Latest exit from the ego lane, s.
    pub t_out: f64,
}

/// Where the pass alternative's deadline falls on the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Deadline {
    /// Beyond the horizon (or never): no row.
    None,
    /// At support point i (`s_i >= clear`).
    At(usize),
    /// Before `t_0`: the ego must be past the zone already.
    Past,
}

impl Occupancy {
    /// The occupancy of a conflict with the truncation `k` (standard deviations) for a
    /// vehicle that goes or yields (module docs).
    pub fn of(conflict: &CrossingConflict, k: f64, intention: Intention) -> Occupancy {
        let (d, u) = (conflict.distance, conflict.speed.max(0.0));
        let stops = d > 0.0 && u * u / (2.0 * conflict.yield_decel) < d;
        let never = match intention {
            Intention::Goes => false,
            Intention::Yields => stops,
            Intention::Waits => true,
        };
        if never {
            return Occupancy {
                t_in: f64::INFINITY,
                t_out: f64::INFINITY,
            };
        }
        let near = conflict.distance - k * conflict.distance_std;
        let fast = conflict.speed + k * conflict.speed_std;
        let slow = conflict.speed - k * conflict.speed_std;
        let far = conflict.distance + conflict.exit_distance + k * conflict.distance_std;
        Occupancy {
            t_in: travel_time(near, fast),
            t_out: travel_time(far, slow),
        }
    }

    /// The pass deadline `t_in - m` on the grid of `params`: the last support point not after it.
    pub fn deadline(&self, params: &PlannerParams) -> Deadline {
        let t = self.t_in - params.conflict_margin;
        if !t.is_finite() {
            return Deadline::None;
        }
        if t < 0.0 {
            return Deadline::Past;
        }
        let i = grid_floor(t, params.ts);
        if i >= params.n {
            Deadline::None
        } else {
            Deadline::At(i)
        }
    }

    /// The support points `first..=last` of the yield rows, `None` when the vehicle arrives
    /// beyond the horizon.
    pub fn yield_window(&self, params: &PlannerParams) -> Option<(usize, usize)> {
        if !self.t_in.is_finite() {
            return None;
        }
        let first = grid_floor(self.t_in, params.ts);
        if first >= params.n {
            return None;
        }
        let end = self.t_out + params.conflict_margin;
        let last = if end.is_finite() {
            let c = (end / params.ts - 1e-9).ceil();
            if c >= (params.n - 1) as f64 {
                params.n - 1
            } else {
                c.max(0.0) as usize
            }
        } else {
            params.n - 1
        };
        Some((first, last.max(first)))
    }
}

/// The time to cover `distance` m at `speed` m/s: 0 when there is nothing to cover, infinite
/// at a speed that is not positive.
fn travel_time(distance: f64, speed: f64) -> f64 {
    if distance <= 0.0 {
        0.0
    } else if speed > 0.0 {
        distance / speed
    } else {
        f64::INFINITY
    }
}

/// `⌊t/ts⌋` for `t >= 0`, with a grid point within 1e-9 steps of `t` counted as reached
/// (so `t = 0.3` at `ts = 0.1` is index 3, not 2 by round-off); saturates at `usize::MAX`.
fn grid_floor(t: f64, ts: f64) -> usize {
    let f = (t / ts + 1e-9).floor();
    if f >= usize::MAX as f64 {
        usize::MAX
    } else {
        f as usize
    }
}

/// The arc length of the ego's front at which its rear is past the zone, m (absolute).
pub(crate) fn clear_s(conflict: &CrossingConflict) -> f64 {
    conflict.zone_end + conflict.ego_length
}

/// The request's crossing conflict while it lasts: `None` once the ego's rear is past the
/// zone at `t_0` (`pinned[0] >= zone_end + ego_length`; positions never decrease, so it
/// stays past), and the request is then planned as one without a conflict.
pub(crate) fn active(request: &PlanRequest) -> Option<&CrossingConflict> {
    request
        .crossing
        .as_ref()
        .filter(|c| request.pinned.first().is_some_and(|&s0| s0 < clear_s(c)))
}

/// Where a yielding ego's front must stay, m (absolute): `d0` before the zone.
pub(crate) fn stop_s(conflict: &CrossingConflict, params: &PlannerParams) -> f64 {
    conflict.zone_start - params.d0
}

/// Whether the ego has committed to the zone: even the physical full brake at `a_min` from
/// the pinned state, `s_P + v_P² / (2 |a_min|)`, stops beyond its start (as a hidden lane's
/// `committed`).
pub(crate) fn committed(request: &PlanRequest, conflict: &CrossingConflict) -> bool {
    let p = &request.params;
    let s = &request.pinned;
    let v = ((s[p.pin] - s[p.pin - 1]) / p.ts).max(0.0);
    s[p.pin] + v * v / (2.0 * p.a_min.abs()) > conflict.zone_start
}

#[cfg(test)]
mod tests {
    use super::*;

    fn conflict(distance: f64, speed: f64) -> CrossingConflict {
        CrossingConflict {
            object: 7,
            zone_start: 60.0,
            zone_end: 63.5,
            ego_length: 4.5,
            distance,
            distance_std: 0.5,
            exit_distance: 8.0,
            speed,
            speed_std: 0.5,
            p_go: 0.5,
            h_max_nats: 0.5,
            yield_decel: 3.0,
        }
    }

    #[test]
    fn the_occupancy_is_the_earliest_arrival_and_the_latest_exit() {
        // D = 31.5 ± 0.5, u = 10 ± 0.5, k = 3: t_in = 30/11.5, t_out = (31.5 + 8 + 1.5)/8.5.
        let o = Occupancy::of(&conflict(31.5, 10.0), 3.0, Intention::Goes);
        assert!((o.t_in - 30.0 / 11.5).abs() < 1e-12);
        assert!((o.t_out - 41.0 / 8.5).abs() < 1e-12);
        // u = 1 ± 0.5: it may stand, so it may never leave.
        let o = Occupancy::of(&conflict(31.5, 1.0), 3.0, Intention::Goes);
        assert!((o.t_in - 30.0 / 2.5).abs() < 1e-12);
        assert_eq!(o.t_out, f64::INFINITY);
        // Predicted standing (u = σ_u = 0): it never arrives.
        let standing = CrossingConflict {
            speed_std: 0.0,
            ..conflict(31.5, 0.0)
        };
        assert_eq!(
            Occupancy::of(&standing, 3.0, Intention::Goes).t_in,
            f64::INFINITY
        );
        // At the ego lane's edge already (1 - 3·0.5 < 0): it may be in the zone now; taken
        // to yield, standing 1 m before the ego lane, it stays there.
        assert_eq!(
            Occupancy::of(&conflict(1.0, 0.0), 3.0, Intention::Goes).t_in,
            0.0
        );
        assert_eq!(
            Occupancy::of(&conflict(1.0, 0.0), 3.0, Intention::Yields).t_in,
            f64::INFINITY
        );
        // Taken to yield, it stops before the ego lane when 10²/6 = 16.67 m < D.
        let yields = |d: f64| Occupancy::of(&conflict(d, 10.0), 3.0, Intention::Yields);
        assert_eq!(yields(16.7).t_in, f64::INFINITY);
        assert!((yields(16.6).t_in - 15.1 / 11.5).abs() < 1e-12);
        // Waiting, it never arrives.
        let waits = Occupancy::of(&conflict(1.0, 10.0), 3.0, Intention::Waits);
        assert_eq!((waits.t_in, waits.t_out), (f64::INFINITY, f64::INFINITY));
    }

    #[test]
    fn the_deadline_and_the_window_fall_on_the_grid_conservatively() {
        let params = PlannerParams::default(); // ts 0.1, n 60, margin 1 s
        let o = Occupancy {
            t_in: 3.05,
            t_out: 4.01,
        };
        // 3.05 - 1 = 2.05 s: index 20 (t = 2.0 <= 2.05).
        assert_eq!(o.deadline(&params), Deadline::At(20));
        // From ⌊30.5⌋ = 30 to ⌈50.1⌉ = 51.
        assert_eq!(o.yield_window(&params), Some((30, 51)));
        // Exactly on the grid: 3.0 - 1 = 2.0 s is index 20, and the window ends at 50.
        let o = Occupancy {
            t_in: 3.0,
            t_out: 4.0,
        };
        assert_eq!(o.deadline(&params), Deadline::At(20));
        assert_eq!(o.yield_window(&params), Some((30, 50)));
        // A deadline before t_0, beyond the horizon, or never.
        let soon = Occupancy {
            t_in: 0.5,
            t_out: f64::INFINITY,
        };
        assert_eq!(soon.deadline(&params), Deadline::Past);
        assert_eq!(soon.yield_window(&params), Some((5, 59)));
        let late = Occupancy {
            t_in: 7.2,
            t_out: 9.0,
        };
        assert_eq!(late.deadline(&params), Deadline::None);
        assert_eq!(late.yield_window(&params), None);
        let never = Occupancy {
            t_in: f64::INFINITY,
            t_out: f64::INFINITY,
        };
        assert_eq!(never.deadline(&params), Deadline::None);
        assert_eq!(never.yield_window(&params), None);
    }
}
