//! The error type of `metrics`: bad input, named precisely.
//!
//! Input errors of the layer below (a NaN sample, a non-positive sample rate, mismatched
//! lengths) are `core_math::Error` values wrapped in [`Error::Core`]; the variants added here
//! are the ones only an index can have (too few samples, a zero reference). Numerical
//! outcomes are never errors: an accumulator that has seen nothing reports
//! [`Error::TooFewSamples`] because the index is undefined, not because a computation failed.

/// Errors of `metrics`. Every variant names what was wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Bad input detected by a `core-math` check: a non-finite sample (with its index), a
    /// parameter out of range (for example a sample rate <= 0), mismatched lengths.
    #[error(transparent)]
    Core(#[from] core_math::Error),
    /// The signal is shorter than the index needs (an empty signal for a mean, one sample for
    /// a sample standard deviation).
    #[error("{what}: {got} samples, at least {min} needed")]
    TooFewSamples {
        /// Which input (for example "rms_n: signal x").
        what: &'static str,
        /// The number of samples the index needs.
        min: usize,
        /// The number given.
        got: usize,
    },
    /// A normalised index (J1, J2, crest factor, severity ratio) whose denominator is zero:
    /// the reference signal, or the signal itself, is identically zero.
    #[error("{what}: denominator is zero (the reference index is {value})")]
    ZeroDenominator {
        /// Which index (for example "j1: reference rms4").
        what: &'static str,
        /// The offending denominator.
        value: f64,
    },
    /// An error with what was being computed (`suspension \`rear\`: velocity`).
    #[error("{context}: {source}")]
    Context {
        /// What was being computed, or the offending setting's key.
        context: String,
        /// The error.
        #[source]
        source: Box<Error>,
    },
    /// A setting outside its admissible range, explained.
    #[error("{0}")]
    Invalid(String),
}

/// Result alias of `metrics`.
pub type Result<T> = std::result::Result<T, Error>;

/// Errors unless `x` has at least `min` samples.
pub(crate) fn check_min_len(what: &'static str, x: &[f64], min: usize) -> Result<()> {
    if x.len() < min {
        Err(Error::TooFewSamples {
            what,
            min,
            got: x.len(),
        })
    } else {
        Ok(())
    }
}

/// Errors unless every sample of `x` is finite (naming the first bad index).
///
/// A branch-free scan (an OR of the exponent-all-ones test, which vectorises) runs first;
/// the position is searched only when a bad sample exists.
pub(crate) fn check_finite(what: &'static str, x: &[f64]) -> Result<()> {
    const EXP: u64 = 0x7FF0_0000_0000_0000;
    let any_bad = x
        .iter()
        .fold(false, |acc, v| acc | ((v.to_bits() & EXP) == EXP));
    if any_bad {
        core_math::error::check_finite(what, x)?;
    }
    Ok(())
}

/// Errors unless `value` is finite and > 0 (a sample rate, a window length, a mass).
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<()> {
    Ok(core_math::error::check_positive(name, value)?)
}

/// Errors unless `value` is finite.
pub(crate) fn check_finite_param(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(core_math::Error::InvalidParameter {
            name,
            value,
            reason: "must be finite",
        }
        .into())
    }
}

/// The error an accumulator reports for a non-finite sample it skipped.
pub(crate) fn non_finite(what: &'static str, index: usize, value: f64) -> Error {
    core_math::Error::NonFinite { what, index, value }.into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_finite_names_index_of_nan() {
        let e = check_finite("signal a", &[0.0, 1.0, f64::NAN, f64::INFINITY]).unwrap_err();
        assert!(matches!(
            e,
            Error::Core(core_math::Error::NonFinite { index: 2, .. })
        ));
        assert!(e.to_string().contains("signal a"), "{e}");
        assert!(e.to_string().contains("index 2"), "{e}");
        assert!(check_finite("x", &[0.0, -1e300, 5e-324]).is_ok());
    }

    #[test]
    fn too_few_samples_message() {
        let e = check_min_len("std: signal x", &[1.0], 2).unwrap_err();
        assert_eq!(e.to_string(), "std: signal x: 1 samples, at least 2 needed");
    }

    #[test]
    fn positive_and_finite_parameters() {
        assert!(check_positive("sample_rate", 0.0).is_err());
        assert!(check_positive("sample_rate", -1.0).is_err());
        assert!(check_positive("sample_rate", f64::NAN).is_err());
        assert!(check_positive("sample_rate", 1600.0).is_ok());
        assert!(check_finite_param("threshold", f64::INFINITY).is_err());
        assert!(check_finite_param("threshold", -3.0).is_ok());
    }
}
