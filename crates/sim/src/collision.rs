//! Oriented-box collision by the separating-axis theorem.
//!
//! Two convex polygons are disjoint exactly when some edge normal of either separates their
//! projections; for two rectangles those are four axes, the two heading directions of each
//! box. On axis `n` a box with centre `c`, half length `h_l`, half width `h_w` and heading
//! `ψ` projects to `n·c ± (h_l |n·u| + h_w |n·w|)`, `u = (cos ψ, sin ψ)`, `w = (-sin ψ, cos ψ)`.
//!
//! [`separation`] is the largest gap over the four axes,
//! `max_n (|n·(c_b - c_a)| - r_a(n) - r_b(n))`. It is positive when the boxes are apart (a
//! lower bound on their distance), and otherwise minus the penetration depth (the shortest
//! translation along one of the axes that separates them). **Touching counts as overlap**:
//! [`boxes_overlap`] is `separation <= 0`, so boxes that share an edge or a corner collide.

use phantasis_model::trig::sin_cos;
use phantasis_model::OrientedBox;

/// Half extent of `b` projected on the unit axis (nx, ny), m.
fn radius(b: &OrientedBox, nx: f64, ny: f64) -> f64 {
    let (s, c) = sin_cos(b.yaw);
    0.5 * b.length * (nx * c + ny * s).abs() + 0.5 * b.width * (-nx * s + ny * c).abs()
}

/// The separating-axis gap of two boxes, m: positive when apart, minus the penetration
/// depth when they overlap (module docs).
pub fn separation(a: &OrientedBox, b: &OrientedBox) -> f64 {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let mut gap = f64::NEG_INFINITY;
    for yaw in [a.yaw, b.yaw] {
        let (s, c) = sin_cos(yaw);
        for (nx, ny) in [(c, s), (-s, c)] {
            let g = (nx * dx + ny * dy).abs() - radius(a, nx, ny) - radius(b, nx, ny);
            gap = gap.max(g);
        }
    }
    gap
}

/// Whether two boxes overlap or touch (`separation <= 0`).
pub fn boxes_overlap(a: &OrientedBox, b: &OrientedBox) -> bool {
    separation(a, b) <= 0.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_4;

    fn bx(x: f64, y: f64, yaw: f64, length: f64, width: f64) -> OrientedBox {
        OrientedBox {
            x,
            y,
            yaw,
            length,
            width,
        }
    }

    #[test]
    fn touching_edges_and_corners_overlap() {
        let a = bx(0.0, 0.0, 0.0, 4.0, 2.0);
        // Faces at x = 2 meet exactly.
        let b = bx(3.0, 0.5, 0.0, 2.0, 2.0);
        assert_eq!(separation(&a, &b), 0.0);
        assert!(boxes_overlap(&a, &b));
        // Corner to corner at (2, 1).
        let c = bx(3.0, 2.0, 0.0, 2.0, 2.0);
        assert!(boxes_overlap(&a, &c));
    }

    #[test]
    fn one_millimetre_apart_is_separate() {
        let a = bx(0.0, 0.0, 0.0, 4.0, 2.0);
        let b = bx(3.001, 0.0, 0.0, 2.0, 2.0);
        assert!((separation(&a, &b) - 0.001).abs() < 1e-12);
        assert!(!boxes_overlap(&a, &b));
        let side = bx(0.5, 2.001, 0.0, 4.0, 2.0);
        assert!(!boxes_overlap(&a, &side));
    }

    /// A unit square rotated 45° reaches √2/2 from its centre along x. Against the square
    /// [-1, 1]², its corner touches at a centre distance of 1 + √2/2: 1 mm closer it
    /// overlaps, 1 mm further it does not; near its corner an axis-aligned test would
    /// wrongly report a hit that the rotated axes reject.
    #[test]
    fn rotated_forty_five_degrees() {
        let a = bx(0.0, 0.0, 0.0, 2.0, 2.0);
        let reach = 1.0 + 0.5 * 2f64.sqrt();
        assert!(boxes_overlap(
            &a,
            &bx(reach - 0.001, 0.0, FRAC_PI_4, 1.0, 1.0)
        ));
        assert!(!boxes_overlap(
            &a,
            &bx(reach + 0.001, 0.0, FRAC_PI_4, 1.0, 1.0)
        ));
        // Diagonal placement: the rotated square's face normal (1,1)/√2 separates. The
        // corner of `a` at (1,1) lies √2 from the centre; the rotated square's face is at
        // distance 0.5 from its centre along that normal.
        let d = (2f64.sqrt() + 0.5 + 0.001) / 2f64.sqrt();
        let diag = bx(d, d, FRAC_PI_4, 1.0, 1.0);
        assert!(!boxes_overlap(&a, &diag));
        // Its axis-aligned bounding box (half extent √2/2) would overlap a.
        assert!(d - 0.5 * 2f64.sqrt() < 1.0);
        let d_in = (2f64.sqrt() + 0.5 - 0.001) / 2f64.sqrt();
        assert!(boxes_overlap(&a, &bx(d_in, d_in, FRAC_PI_4, 1.0, 1.0)));
    }

    #[test]
    fn one_inside_the_other_overlaps_with_full_depth() {
        let a = bx(0.0, 0.0, 0.3, 10.0, 6.0);
        let b = bx(0.5, 0.2, 1.0, 1.0, 0.5);
        assert!(boxes_overlap(&a, &b));
        assert!(boxes_overlap(&b, &a));
        // Concentric, aligned: the depth is the smaller of the summed half extents.
        let c = bx(0.0, 0.0, 0.3, 2.0, 1.0);
        assert!((separation(&a, &c) + 3.5).abs() < 1e-12);
    }
}
