//! Line of sight: what an occluder box hides from the sensor.
//!
//! A point is **visible** from a sensor when it is in the field of view (range and
//! half-angle, [`Detector::in_view`](crate::Detector::in_view)) and the segment from the
//! sensor to it passes through the *interior* of no occluder box. The boundary of a box does
//! not block:
//!
//! - a point on an occluder's boundary (its near face, exactly at a corner) is visible: the
//!   sensor sees the wall;
//! - a ray that only grazes a corner or runs along a face is not blocked, so a point on the
//!   line from the sensor through a corner, beyond it, is visible (the corner convention);
//! - a point a little inside the shadow is hidden.
//!
//! The segment test is Liang–Barsky clipping against the open box in the box's own frame:
//! with `p(t) = a + t (b - a)`, `t ∈ [0, 1]`, the segment meets the open box
//! `|x| < L/2, |y| < W/2` iff the open interval `(T_lo, T_hi)` of the two slabs is not empty
//! and overlaps `[0, 1]`: `T_lo < T_hi`, `T_lo < 1` and `T_hi > 0`.
//!
//! An **object** (a real object or a phantom source) is detectable when its centre is in the
//! field of view (as without occluders) and at least one of its nine test points — the
//! centre, the four corners and the four edge midpoints of its box — has a clear line of
//! sight. Without occluders this is exactly the field-of-view test of the centre.

use phantasis_model::{OrientedBox, SensorPose};

/// Whether the segment from `a` to `b` (m) passes through the interior of `bbox`.
pub fn segment_blocked(a: (f64, f64), b: (f64, f64), bbox: &OrientedBox) -> bool {
    Occluder::new(*bbox).blocks(a, b)
}

/// Whether the segment from the sensor at `pose` to the point `(x, y)` (m) passes through
/// the interior of none of the `occluders`.
pub fn line_of_sight(pose: SensorPose, x: f64, y: f64, occluders: &[OrientedBox]) -> bool {
    occluders
        .iter()
        .all(|o| !segment_blocked((pose.x, pose.y), (x, y), o))
}

/// An occluder box with the sine and cosine of its yaw, computed once for the many segment
/// tests of an episode (the same numbers as computing them in every test).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Occluder {
    bbox: OrientedBox,
    sin_h: f64,
    cos_h: f64,
}

impl Occluder {
    /// The occluder `bbox`.
    pub fn new(bbox: OrientedBox) -> Occluder {
        let (sin_h, cos_h) = bbox.yaw.sin_cos();
        Occluder { bbox, sin_h, cos_h }
    }

    /// Whether the segment from `a` to `b` (m) passes through the box's interior.
    pub fn blocks(&self, a: (f64, f64), b: (f64, f64)) -> bool {
        let (bbox, sin_h, cos_h) = (&self.bbox, self.sin_h, self.cos_h);
        let local = |p: (f64, f64)| {
            let (dx, dy) = (p.0 - bbox.x, p.1 - bbox.y);
            (cos_h * dx + sin_h * dy, -sin_h * dx + cos_h * dy)
        };
        let (pa, pb) = (local(a), local(b));
        let mut lo = f64::NEG_INFINITY;
        let mut hi = f64::INFINITY;
        for (p0, p1, half) in [
            (pa.0, pb.0, 0.5 * bbox.length),
            (pa.1, pb.1, 0.5 * bbox.width),
        ] {
            let d = p1 - p0;
            if d == 0.0 {
                if p0.abs() >= half {
                    return false;
                }
                continue;
            }
            let (t1, t2) = ((-half - p0) / d, (half - p0) / d);
            lo = lo.max(t1.min(t2));
            hi = hi.min(t1.max(t2));
        }
        lo < hi && lo < 1.0 && hi > 0.0
    }
}

/// The nine test points of a box: centre, four corners, four edge midpoints (m).
pub fn test_points(bbox: &OrientedBox) -> [(f64, f64); 9] {
    let (sin_h, cos_h) = bbox.yaw.sin_cos();
    let (hl, hw) = (0.5 * bbox.length, 0.5 * bbox.width);
    let at = |u: f64, v: f64| {
        (
            bbox.x + u * hl * cos_h - v * hw * sin_h,
            bbox.y + u * hl * sin_h + v * hw * cos_h,
        )
    };
    [
        at(0.0, 0.0),
        at(1.0, 1.0),
        at(1.0, -1.0),
        at(-1.0, 1.0),
        at(-1.0, -1.0),
        at(1.0, 0.0),
        at(-1.0, 0.0),
        at(0.0, 1.0),
        at(0.0, -1.0),
    ]
}

/// The farthest distance `r` in `[r_from, r_max]` (m) up to which every point of a line
/// `point(r)` is visible (`visible(x, y)`), searched in steps of `step` m from `r_from` and
/// then bisected to 1 cm between the last visible and the first hidden sample (the result is
/// a visible distance). `r_from` when the line is hidden already there; `r_max` when it is
/// visible throughout.
pub fn visible_extent(
    point: &dyn Fn(f64) -> (f64, f64),
    visible: &dyn Fn(f64, f64) -> bool,
    r_from: f64,
    r_max: f64,
    step: f64,
) -> f64 {
    let seen = |r: f64| {
        let (x, y) = point(r);
        visible(x, y)
    };
    if !seen(r_from) {
        return r_from;
    }
    let mut last = r_from;
    loop {
        let next = (last + step).min(r_max);
        if !seen(next) {
            let (mut a, mut b) = (last, next);
            while b - a > 0.01 {
                let mid = 0.5 * (a + b);
                if seen(mid) {
                    a = mid;
                } else {
                    b = mid;
                }
            }
            return a;
        }
        if next >= r_max {
            return r_max;
        }
        last = next;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 10 m × 4 m building with corners (10, 2), (20, 2), (10, 6), (20, 6).
    fn building() -> OrientedBox {
        OrientedBox {
            x: 15.0,
            y: 4.0,
            yaw: 0.0,
            length: 10.0,
            width: 4.0,
        }
    }

    fn origin() -> SensorPose {
        SensorPose {
            x: 0.0,
            y: 0.0,
            heading: 0.0,
        }
    }

    #[test]
    fn points_behind_a_corner_are_hidden_and_beside_it_visible() {
        let occ = [building()];
        // Toward x = 30 the silhouette is the bottom-far corner (20, 2): the ray through it
        // reaches x = 30 at y = 3. At y = 3.1 the ray crosses the bottom face y = 2 at
        // x = 19.35, inside; at y = 2.9 it crosses y = 2 at x = 20.69, beyond the building.
        assert!(!line_of_sight(origin(), 30.0, 3.1, &occ));
        assert!(line_of_sight(origin(), 30.0, 2.9, &occ));
        // Exactly on the grazing line, beyond the corner: the ray touches only the corner.
        assert!(line_of_sight(origin(), 30.0, 3.0, &occ));
        // Exactly at the corner, and on the near face: visible (the sensor sees the wall).
        assert!(line_of_sight(origin(), 10.0, 2.0, &occ));
        assert!(line_of_sight(origin(), 10.0, 4.0, &occ));
        // Inside the building, and straight behind it.
        assert!(!line_of_sight(origin(), 12.0, 4.0, &occ));
        assert!(!line_of_sight(origin(), 40.0, 16.0, &occ));
        // The far corner (20, 6) is hidden: the ray enters the interior at x = 10, y = 3.
        assert!(!line_of_sight(origin(), 20.0, 6.0, &occ));
        // A ray along the building's bottom face (y = 2 from a sensor at y = 2) grazes it.
        let low = SensorPose {
            x: 0.0,
            y: 2.0,
            heading: 0.0,
        };
        assert!(line_of_sight(low, 30.0, 2.0, &occ));
        assert!(!line_of_sight(low, 30.0, 2.01, &occ));
    }

    #[test]
    fn a_rotated_occluder_blocks_by_its_own_frame() {
        // The building turned by 90° about its centre: x in [13, 17], y in [-1, 9].
        let turned = OrientedBox {
            yaw: std::f64::consts::FRAC_PI_2,
            ..building()
        };
        assert!(!line_of_sight(origin(), 30.0, 0.0, &[turned]));
        assert!(line_of_sight(origin(), 30.0, -2.5, &[turned]));
        // The segment stops short of it.
        assert!(line_of_sight(origin(), 12.9, 0.0, &[turned]));
    }

    #[test]
    fn the_visible_extent_of_a_lane_matches_the_shadow_line() {
        // A lane along x = 30 toward +y; the shadow of the corner (20, 2) starts at y = 3.
        let occ = [building()];
        let point = |r: f64| (30.0, r);
        let visible = |x: f64, y: f64| line_of_sight(origin(), x, y, &occ);
        let r = visible_extent(&point, &visible, 0.0, 80.0, 0.5);
        assert!(r <= 3.0 && r > 2.99, "{r}");
        // No occluder: visible to r_max; hidden from the start: r_from.
        assert_eq!(visible_extent(&point, &|_, _| true, 1.0, 80.0, 0.5), 80.0);
        assert_eq!(visible_extent(&point, &|_, _| false, 1.0, 80.0, 0.5), 1.0);
    }

    #[test]
    fn test_points_are_the_centre_corners_and_edge_midpoints() {
        let b = OrientedBox {
            x: 1.0,
            y: 2.0,
            yaw: std::f64::consts::FRAC_PI_2,
            length: 4.0,
            width: 2.0,
        };
        let pts = test_points(&b);
        // Heading +y: the front corners are at y = 4, x = 1 ∓ 1.
        let expected = [
            (1.0, 2.0),
            (0.0, 4.0),
            (2.0, 4.0),
            (0.0, 0.0),
            (2.0, 0.0),
            (1.0, 4.0),
            (1.0, 0.0),
            (0.0, 2.0),
            (2.0, 2.0),
        ];
        for (p, e) in pts.iter().zip(expected) {
            assert!(
                (p.0 - e.0).abs() < 1e-12 && (p.1 - e.1).abs() < 1e-12,
                "{p:?} {e:?}"
            );
        }
    }
}
