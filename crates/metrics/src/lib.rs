//! # metrics: the performance indices of the thesis, and the statistics tuners use
//!
//! Indices that condense a simulated or measured signal into a number, each on a whole
//! signal (`fn(&[f64]) -> Result<f64>`) and as a streaming accumulator fed sample by sample
//! ([`Accumulator`]: `push(x)`, then `value()`); the two give the same number (property
//! tests in every module, tolerances stated there).
//!
//! | module | what | thesis |
//! | --- | --- | --- |
//! | [`means`] | rms-n generalised mean for any real n and $\pm\infty$; rms, rms4, rms8, max, min | eq. 2.1.12-2.1.13, 2.1.6-2.1.7 |
//! | [`vibration`] | VDV, crest factor, severity ratio, running rms and MTVV, mean, std | eq. 2.1.1-2.1.5 |
//! | [`contact`] | flying time with a contact threshold, detachment counts | eq. 2.1.11 |
//! | [`vliet`] | Vliet's stationary and transient indices $V_s$, $V_t$, $F_{opt}$ | eq. 2.1.8-2.1.10 |
//! | [`objectives`] | the normalised optimisation objectives $J_1$, $J_2$ | eq. 5.2.8-5.2.9 |
//! | [`histogram`] | travel and velocity histograms with configurable bins, densities | eq. 5.2.7 |
//! | [`tuning`] | velocity CDF and knee velocities, time shares in low/high-speed compression and rebound, bottom-outs, airtime | eq. 5.2.5-5.2.7 (and telemetry practice) |
//! | [`weighting`] | ISO 2631-1 $W_k$ and $W_d$ as digital filters for any rate >= 200 Hz; weighted accumulators | App. A.4 |
//!
//! Filtering and statistics come from `core-math` (`signal`: bilinear biquads, SOS cascades,
//! Kaiser FIR design; `stats`: moments, ECDF, quantiles).
//!
//! Inputs are validated: an empty signal, a NaN or infinite sample (named by its index), a
//! sample rate or window <= 0 are an [`Error`]. Accumulators never fail on `push`; a bad
//! sample is remembered and reported by `value()`.
//!
//! ```
//! use metrics::{Accumulator, means::{rms4, PowerMean}};
//! let a: Vec<f64> = (0..1600).map(|i| (i as f64 * 0.05).sin()).collect();
//! let mut acc = PowerMean::new(4.0)?;
//! for &x in &a {
//!     acc.push(x);
//! }
//! assert!((acc.value()? - rms4(&a)?).abs() <= 1e-12 * rms4(&a)?);
//! # Ok::<(), metrics::Error>(())
//! ```

#![warn(missing_docs)]

pub mod contact;
pub mod error;
pub mod histogram;
pub mod means;
pub mod objectives;
pub mod tuning;
pub mod vibration;
pub mod vliet;
pub mod weighting;

pub use error::{Error, Result};

/// A streaming index: feed samples with [`push`](Accumulator::push), read the index of
/// everything pushed so far with [`value`](Accumulator::value).
///
/// `push` never fails and never allocates; a non-finite sample is skipped and remembered,
/// and `value` then returns an error naming its index (counted from 0 over all pushes).
/// `value` also errors when too few samples have been pushed for the index to exist.
pub trait Accumulator {
    /// Adds one sample.
    fn push(&mut self, x: f64);

    /// The index of the samples pushed so far.
    fn value(&self) -> Result<f64>;

    /// Number of samples pushed so far (including any non-finite ones).
    fn count(&self) -> usize;

    /// Pushes every sample of `xs`, in order. Implementations may process the block at once
    /// (the rms-n accumulators of orders 2, 4, 8 and $\pm\infty$ do, vectorised); the value
    /// is the same as pushing one by one, to rounding.
    fn extend_from_slice(&mut self, xs: &[f64]) {
        for &x in xs {
            self.push(x);
        }
    }
}
