//! The sine and cosine, and the tangent, of an angle, with the last few angles' kept per
//! thread.
//!
//! One step of the closed loop turns the ego's yaw into its sine and cosine again and again
//! (the vehicle step, the front bumper, the body box, the sensor's pose, the controller, the
//! collision test), the objects' headings likewise, and the vehicle step takes the tangent of
//! the same steering angles from one step to the next; the values are those of
//! [`f64::sin_cos`] and [`f64::tan`] either way.

use std::cell::Cell;

/// The bits of no angle kept (a NaN's, which is computed every time).
const NONE: u64 = u64::MAX;

/// Angles kept per function and thread.
const KEPT: usize = 4;

/// The last [`KEPT`] angles (bits) of one function with its values, and the entry written
/// next.
struct Kept {
    entries: [Cell<(u64, f64, f64)>; KEPT],
    next: Cell<usize>,
}

impl Kept {
    const fn new() -> Kept {
        Kept {
            entries: [const { Cell::new((NONE, 0.0, 0.0)) }; KEPT],
            next: Cell::new(0),
        }
    }

    /// `f(angle)`, kept or computed (and kept).
    fn value(&self, angle: f64, f: impl FnOnce(f64) -> (f64, f64)) -> (f64, f64) {
        let bits = angle.to_bits();
        if bits == NONE {
            return f(angle);
        }
        for entry in &self.entries {
            let (b, u, v) = entry.get();
            if b == bits {
                return (u, v);
            }
        }
        let (u, v) = f(angle);
        let k = self.next.get();
        self.entries[k].set((bits, u, v));
        self.next.set((k + 1) % KEPT);
        (u, v)
    }
}

thread_local! {
    static SIN_COS: Kept = const { Kept::new() };
    static TAN: Kept = const { Kept::new() };
}

/// `angle.sin_cos()`: `(sin, cos)` of `angle` (rad).
pub fn sin_cos(angle: f64) -> (f64, f64) {
    SIN_COS.with(|kept| kept.value(angle, f64::sin_cos))
}

/// `angle.tan()` (rad).
pub fn tan(angle: f64) -> f64 {
    TAN.with(|kept| kept.value(angle, |a| (a.tan(), 0.0))).0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kept_or_not_the_values_are_those_of_sin_cos_and_tan() {
        // More angles than are kept, each asked again at once and after the others, and
        // the zeros' signs and NaNs (the one of the bits that marks an empty entry, too).
        let angles = [
            0.3,
            -0.0,
            0.0,
            1e-300,
            2.5,
            -7.25,
            0.3 + 1e-16,
            f64::NAN,
            f64::from_bits(u64::MAX),
            1e6,
        ];
        let bits = |(s, c): (f64, f64)| (s.to_bits(), c.to_bits());
        for _ in 0..3 {
            for &a in &angles {
                for _ in 0..2 {
                    assert_eq!(bits(sin_cos(a)), bits(a.sin_cos()), "{a}");
                    assert_eq!(tan(a).to_bits(), a.tan().to_bits(), "{a}");
                }
            }
        }
        assert_eq!(sin_cos(-0.0).0.to_bits(), (-0.0f64).to_bits());
        assert_eq!(tan(-0.0).to_bits(), (-0.0f64).to_bits());
    }
}
