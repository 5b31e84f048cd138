//! The perception side's error type: bad settings and malformed inputs.

use phantasis_model::{Micros, RatesError};

/// Why a detector or tracker could not be built, or an input was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SensorError {
    /// A set of detection rates is not a consistent set of probabilities.
    #[error("{which}.{source}")]
    Rates {
        /// Which rates: `sensor.rates` or `tracker.assumed_rates`.
        which: &'static str,
        /// What is wrong with them.
        #[source]
        source: RatesError,
    },
    /// A numeric setting is out of its range.
    #[error("{field} = {value} {reason}")]
    Setting {
        /// The setting, e.g. `sensor.range_m`.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A detection handed to the tracker has a NaN or infinite number.
    #[error("detection {index}: {field} = {value} is not finite")]
    NonFiniteDetection {
        /// Index of the detection in the list.
        index: usize,
        /// The offending field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// The tracker was asked to update at a time before its latest update.
    #[error("tracker update at {t_us} µs is earlier than the previous update at {last_us} µs")]
    TimeBackwards {
        /// The requested time, µs.
        t_us: Micros,
        /// The previous update's time, µs.
        last_us: Micros,
    },
}

/// Checks that `value` is finite and within `[lo, hi]`; names `field` otherwise.
pub(crate) fn check_range(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    reason: &'static str,
) -> Result<(), SensorError> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(SensorError::Setting {
            field,
            value,
            reason,
        })
    }
}

/// Checks that `value` is finite and strictly positive; names `field` otherwise.
pub(crate) fn check_positive(field: &'static str, value: f64) -> Result<(), SensorError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SensorError::Setting {
            field,
            value,
            reason: "must be finite and > 0",
        })
    }
}
