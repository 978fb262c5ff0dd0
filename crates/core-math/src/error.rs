//! The error type of `core-math`: bad input, named precisely.
//!
//! Numerical *outcomes* (an ODE run that stopped at a step-size underflow, an NNLS solve that
//! hit its iteration cap) are statuses on the result types, not errors; `Err` is reserved for
//! input the routine cannot accept (NaN, mismatched dimensions, impossible specifications).

/// Errors of `core-math`. Every variant names what was wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An input contained NaN or an infinity.
    #[error("{what}: non-finite value {value} at index {index}")]
    NonFinite {
        /// Which input (for example "nnls: matrix A").
        what: &'static str,
        /// Position of the first offending entry (row-major for matrices).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// Two inputs that must agree in size do not.
    #[error("{what}: dimension mismatch, expected {expected}, got {got}")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// The size required.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// A scalar parameter outside its admissible range.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name, as in the docs.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The rule it breaks (for example "must be > 0").
        reason: &'static str,
    },
    /// Any other input the routine cannot accept, with an explanation.
    #[error("invalid input: {0}")]
    InvalidInput(String),
}

/// Result alias of `core-math`.
pub type Result<T> = std::result::Result<T, Error>;

/// Returns an error naming the first non-finite entry of `values`.
#[inline]
pub fn check_finite(what: &'static str, values: &[f64]) -> Result<()> {
    // A branch-free scan (it vectorises, and is inlined for the short arrays of the hot
    // paths); the position is looked up only when it fails.
    if values.iter().fold(true, |ok, v| ok & v.is_finite()) {
        return Ok(());
    }
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(Error::NonFinite {
            what,
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

/// Returns an error unless `value` is finite and strictly positive.
pub fn check_positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Returns an error unless `got == expected`.
pub fn check_len(what: &'static str, expected: usize, got: usize) -> Result<()> {
    if expected == got {
        Ok(())
    } else {
        Err(Error::DimensionMismatch {
            what,
            expected,
            got,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_finite_names_first_bad_entry() {
        let e = check_finite("signal x", &[1.0, f64::NAN, f64::INFINITY]).unwrap_err();
        assert!(matches!(e, Error::NonFinite { index: 1, .. }));
        assert!(e.to_string().contains("signal x"));
        assert!(check_finite("x", &[0.0, -1.0]).is_ok());
    }

    #[test]
    fn check_positive_rejects_zero_negative_nan() {
        for v in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(check_positive("rtol", v).is_err(), "{v}");
        }
        assert!(check_positive("rtol", 1e-9).is_ok());
    }

    #[test]
    fn check_len_reports_both_sizes() {
        let e = check_len("b", 3, 4).unwrap_err();
        assert_eq!(e.to_string(), "b: dimension mismatch, expected 3, got 4");
    }
}
