//! Simulation time in integer microseconds.
//!
//! Floating seconds are derived from the integer clock, never accumulated, so that the
//! dynamics step divides the sensor cycle and the sensor cycle divides the replanning period
//! exactly, and the same seed gives the same timeline on every machine.

/// A point in simulation time or a duration, in integer microseconds.
pub type Micros = i64;

/// Microseconds in one second.
pub const MICROS_PER_SECOND: Micros = 1_000_000;

/// Converts seconds to the nearest whole microsecond.
pub fn secs_to_micros(seconds: f64) -> Micros {
    (seconds * MICROS_PER_SECOND as f64).round() as Micros
}

/// Converts microseconds to seconds.
pub fn micros_to_secs(micros: Micros) -> f64 {
    micros as f64 / MICROS_PER_SECOND as f64
}

/// True when `seconds` is, to 1e-9 s, a whole number of microseconds.
pub fn is_whole_micros(seconds: f64) -> bool {
    (seconds * MICROS_PER_SECOND as f64 - secs_to_micros(seconds) as f64).abs() < 1e-3
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_common_steps() {
        for (s, us) in [
            (0.01, 10_000),
            (0.1, 100_000),
            (0.2, 200_000),
            (12.0, 12_000_000),
        ] {
            assert_eq!(secs_to_micros(s), us);
            assert!((micros_to_secs(us) - s).abs() < 1e-15);
            assert!(is_whole_micros(s));
        }
        assert!(!is_whole_micros(1e-7));
    }
}
