//! FFT plans shared by the synthesis and the spectra: one `realfft` planner per thread,
//! which caches plans by length (as numpy's pocketfft caches them), so repeated transforms
//! of one length plan once. A plan is a pure function of its length: the cache changes
//! timings, never results.

use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use std::cell::RefCell;
use std::sync::Arc;

thread_local! {
    static PLANNER: RefCell<RealFftPlanner<f64>> = RefCell::new(RealFftPlanner::new());
}

/// Real-to-complex plan of length `n`.
pub(crate) fn forward(n: usize) -> Arc<dyn RealToComplex<f64>> {
    PLANNER.with(|p| p.borrow_mut().plan_fft_forward(n))
}

/// Complex-to-real plan of length `n`.
pub(crate) fn inverse(n: usize) -> Arc<dyn ComplexToReal<f64>> {
    PLANNER.with(|p| p.borrow_mut().plan_fft_inverse(n))
}
