//! The end of the visible part of the ego's own path (Taş & Stiller 2018: hypothetical
//! objects "at the end of the visible field"), and its history over the detection latency.
//!
//! Along the path's centre line from the ego's front bumper `s_f`, the farthest arc length up
//! to which every point is visible (`visibility::visible_extent`: steps of `lane_step_m`,
//! bisected to 1 cm) is
//!
//! ```text
//! s_vis = s_f + r_vis,   r_vis = visible_extent(r ↦ path(s_f + r, 0), NEAR_M .. 2 · range)
//! ```
//!
//! searched from [`NEAR_M`] ahead: a point of the centre line right at the bumper falls
//! outside the field of view's cone as soon as the ego is a little off the centre line (or
//! a hair ahead of its projection), which would end the view at the bumper.
//!
//! whatever ends the view: an occluder beside a curve, a parked vehicle, the field of view's
//! range or angle. A stopped vehicle in the lane just beyond `s_vis` is unseen (its rear's
//! midpoint lies on the centre line). One that came into view less than `detect_latency_s`
//! ago may not be published yet (the M-of-N rule, missed detections), so the hypothetical
//! object stands at the *smallest* `s_vis` of the sensor cycles of the last
//! `detect_latency_s` ([`SightHistory`]): it lags the view where the view opens up quickly,
//! as it does past a curve's occluder. (Arc lengths beyond twice the range are not searched:
//! for a point there to be within range the path must turn by more than about 110° within
//! it, beyond the widest field of view a scenario uses.)

use std::collections::VecDeque;

use phantasis_model::{Micros, PathFrame};

use crate::visibility::visible_extent;

/// Where the search along the path starts, m ahead of the front bumper; a path hidden there
/// already ends the view there.
pub const NEAR_M: f64 = 2.0;

/// The end of the visible part of the path, `s_vis` (m, arc length), from the front bumper at
/// `front_s_m` (module docs); `visible(x, y)` is the sensor's visibility of a point now.
pub fn path_sight_end(
    path: &dyn PathFrame,
    front_s_m: f64,
    visible: &dyn Fn(f64, f64) -> bool,
    range_m: f64,
    step_m: f64,
) -> f64 {
    let point = |r: f64| path.to_plane(front_s_m + r, 0.0);
    front_s_m + visible_extent(&point, visible, NEAR_M, 2.0 * range_m, step_m)
}

/// The ends of the visible path of the sensor cycles within a latency window.
#[derive(Debug, Clone, PartialEq)]
pub struct SightHistory {
    window_us: Micros,
    ends: VecDeque<(Micros, f64)>,
}

impl SightHistory {
    /// An empty history keeping the cycles of the last `window_us` µs (`detect_latency_s`).
    pub fn new(window_us: Micros) -> SightHistory {
        SightHistory {
            window_us,
            ends: VecDeque::new(),
        }
    }

    /// Records the end of the visible path `end_s_m` (m) seen at `t_us`, forgetting the
    /// cycles older than the window.
    pub fn observe(&mut self, t_us: Micros, end_s_m: f64) {
        self.ends.push_back((t_us, end_s_m));
        while self
            .ends
            .front()
            .is_some_and(|&(t, _)| t_us - t > self.window_us)
        {
            self.ends.pop_front();
        }
    }

    /// Where the hypothetical object on the path stands: the smallest end within the window,
    /// m; `None` before the first cycle.
    pub fn end_s_m(&self) -> Option<f64> {
        self.ends.iter().map(|&(_, s)| s).reduce(f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::Straight;

    #[test]
    fn the_sight_end_is_the_range_or_an_occluder_and_lags_by_the_window() {
        // A straight path seen to 30 m: the end is 30 m ahead of the front.
        let within = |range: f64| move |x: f64, y: f64| (x - 10.0).hypot(y) <= range;
        let end = path_sight_end(&Straight, 10.0, &within(30.0), 30.0, 0.5);
        assert!(end <= 40.0 && end > 39.99, "{end}");
        // A wall across the path at x = 25.
        let wall = |x: f64, _: f64| x < 25.0;
        let end = path_sight_end(&Straight, 10.0, &wall, 30.0, 0.5);
        assert!(end < 25.0 && end > 24.98, "{end}");
        // Points behind the sensor are out of view; the search starts 2 m ahead.
        let ahead = |x: f64, _: f64| x > 10.0;
        assert!(path_sight_end(&Straight, 10.0, &ahead, 30.0, 0.5) > 49.0);
        let blind = |_: f64, _: f64| false;
        assert_eq!(path_sight_end(&Straight, 10.0, &blind, 30.0, 0.5), 12.0);
        // The history keeps the smallest end of the last 0.5 s.
        let mut h = SightHistory::new(500_000);
        assert_eq!(h.end_s_m(), None);
        h.observe(0, 40.0);
        h.observe(300_000, 60.0);
        assert_eq!(h.end_s_m(), Some(40.0));
        h.observe(500_000, 70.0);
        assert_eq!(h.end_s_m(), Some(40.0), "0.5 s old is still in the window");
        h.observe(600_000, 75.0);
        assert_eq!(h.end_s_m(), Some(60.0));
    }
}
