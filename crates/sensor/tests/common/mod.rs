//! A straight reference path for the tests: it starts at `(x0, y0)` with arc length `s0` and
//! runs along `heading`.

use phantasis_model::PathFrame;

/// A straight line through `(x0, y0)` along `heading` (rad); arc length `s0` at `(x0, y0)`.
pub struct StraightPath {
    pub x0: f64,
    pub y0: f64,
    pub s0: f64,
    pub heading: f64,
}

impl PathFrame for StraightPath {
    fn to_path(&self, x: f64, y: f64) -> (f64, f64) {
        let (sin_h, cos_h) = self.heading.sin_cos();
        let (dx, dy) = (x - self.x0, y - self.y0);
        (self.s0 + cos_h * dx + sin_h * dy, -sin_h * dx + cos_h * dy)
    }

    fn heading_at(&self, _s: f64) -> f64 {
        self.heading
    }

    fn to_plane(&self, s: f64, d: f64) -> (f64, f64) {
        let (sin_h, cos_h) = self.heading.sin_cos();
        let ds = s - self.s0;
        (
            self.x0 + cos_h * ds - sin_h * d,
            self.y0 + sin_h * ds + cos_h * d,
        )
    }
}
