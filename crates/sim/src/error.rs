//! The simulator's error type: malformed settings and non-finite inputs.

use thiserror::Error;

/// Why a path, a setting or a step input was rejected.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// A number that must be finite was NaN or infinite.
    #[error("{field} = {value} is not a finite number")]
    NonFinite {
        /// The offending field.
        field: String,
        /// Its value.
        value: f64,
    },
    /// A number outside its allowed range.
    #[error("{field} = {value} {requirement}")]
    OutOfRange {
        /// The offending field.
        field: String,
        /// Its value.
        value: f64,
        /// What the value must satisfy, e.g. "must be > 0".
        requirement: &'static str,
    },
    /// A polyline with fewer than two distinct points.
    #[error("path.points has {distinct} distinct point(s); a polyline needs at least 2")]
    TooFewPoints {
        /// Number of distinct consecutive points.
        distinct: usize,
    },
    /// A path shorter than [`crate::path::MIN_PATH_LENGTH_M`].
    #[error("path length {length_m} m is shorter than the minimum {min_m} m")]
    PathTooShort {
        /// The path's length, m.
        length_m: f64,
        /// The minimum, m.
        min_m: f64,
    },
    /// An arc that turns a full circle or more, so that projection onto it is ambiguous.
    #[error("path arc turns {turn_rad} rad; an arc must turn less than a full circle (2π)")]
    ArcWraps {
        /// |curvature · length|, rad.
        turn_rad: f64,
    },
    /// A longitudinal reference with too few samples.
    #[error("reference has {len} sample(s); it needs at least 2")]
    ReferenceTooShort {
        /// Number of samples given.
        len: usize,
    },
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &str, value: f64) -> Result<f64, SimError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SimError::NonFinite {
            field: field.to_string(),
            value,
        })
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(field: &str, value: f64) -> Result<f64, SimError> {
    finite(field, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(SimError::OutOfRange {
            field: field.to_string(),
            value,
            requirement: "must be > 0",
        })
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn non_negative(field: &str, value: f64) -> Result<f64, SimError> {
    finite(field, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(SimError::OutOfRange {
            field: field.to_string(),
            value,
            requirement: "must be >= 0",
        })
    }
}
