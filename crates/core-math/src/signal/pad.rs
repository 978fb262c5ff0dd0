//! Edge extension of a finite signal before a non-causal (aligned or zero-phase) filter.

use crate::error::{Error, Result};

/// How a signal is extended beyond its two ends (SciPy's `padtype`).
///
/// With $x_0$ the first sample and $k = 1, 2, \dots$ (mirrored at the last sample):
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Padding {
    /// Odd reflection about the end sample, $x[-k] = 2x_0 - x\[k\]$ (SciPy `padtype="odd"`, the
    /// default of `filtfilt`). Continues the value and the slope: a straight line is extended
    /// exactly. Needs more samples than the pad length.
    #[default]
    Odd,
    /// Even reflection, $x[-k] = x\[k\]$ (SciPy `"even"`). Needs more samples than the pad length.
    Even,
    /// The end sample repeated, $x[-k] = x_0$ (SciPy `"constant"`).
    Constant,
    /// Zeros, what a plain convolution assumes.
    Zero,
}

/// Options of the zero-phase `filtfilt` methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FiltFiltOptions {
    /// Edge extension.
    pub padding: Padding,
    /// Samples added at each end; `None` takes SciPy's default (`3 * ntaps`, see the filter's
    /// `default_padlen`). The signal must be longer than this for reflection padding.
    pub padlen: Option<usize>,
}

/// `x` (non-empty) extended by `n` samples at each end.
pub(crate) fn extend(
    what: &'static str,
    x: &[f64],
    n: usize,
    padding: Padding,
) -> Result<Vec<f64>> {
    let len = x.len();
    let (Some(&first), Some(&last)) = (x.first(), x.last()) else {
        return Err(Error::InvalidInput(format!("{what}: empty signal")));
    };
    if matches!(padding, Padding::Odd | Padding::Even) && n >= len {
        return Err(Error::InvalidInput(format!(
            "{what}: reflection padding of {n} samples needs a signal longer than {n} samples, got {len}"
        )));
    }
    let mut out = Vec::with_capacity(len + 2 * n);
    match padding {
        Padding::Odd => out.extend((1..=n).rev().map(|j| 2.0 * first - x[j])),
        Padding::Even => out.extend((1..=n).rev().map(|j| x[j])),
        Padding::Constant => out.extend(std::iter::repeat_n(first, n)),
        Padding::Zero => out.extend(std::iter::repeat_n(0.0, n)),
    }
    out.extend_from_slice(x);
    match padding {
        Padding::Odd => out.extend((1..=n).map(|j| 2.0 * last - x[len - 1 - j])),
        Padding::Even => out.extend((1..=n).map(|j| x[len - 1 - j])),
        Padding::Constant => out.extend(std::iter::repeat_n(last, n)),
        Padding::Zero => out.extend(std::iter::repeat_n(0.0, n)),
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn odd_reflection_matches_scipy_odd_ext() {
        // scipy.signal._arraytools.odd_ext([1, 2, 4, 7], 2) = [-2, 0, 1, 2, 4, 7, 10, 12]
        let e = extend("t", &[1.0, 2.0, 4.0, 7.0], 2, Padding::Odd).unwrap();
        assert_eq!(e, vec![-2.0, 0.0, 1.0, 2.0, 4.0, 7.0, 10.0, 12.0]);
        // even_ext(.., 2) = [4, 2, 1, 2, 4, 7, 4, 2]
        let e = extend("t", &[1.0, 2.0, 4.0, 7.0], 2, Padding::Even).unwrap();
        assert_eq!(e, vec![4.0, 2.0, 1.0, 2.0, 4.0, 7.0, 4.0, 2.0]);
        let e = extend("t", &[1.0, 2.0], 3, Padding::Constant).unwrap();
        assert_eq!(e, vec![1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 2.0]);
        let e = extend("t", &[1.0], 1, Padding::Zero).unwrap();
        assert_eq!(e, vec![0.0, 1.0, 0.0]);
    }

    #[test]
    fn reflection_longer_than_signal_is_an_error() {
        assert!(extend("t", &[1.0, 2.0, 3.0], 3, Padding::Odd).is_err());
        assert!(extend("t", &[1.0, 2.0, 3.0], 2, Padding::Odd).is_ok());
        assert!(extend("t", &[], 0, Padding::Zero).is_err());
    }
}
