//! FIR filters: the tap vector, its response and delay, causal / aligned / zero-phase
//! application and a streaming ring-buffer form.

use super::pad::{FiltFiltOptions, Padding, extend};
use super::{Complex, group_delay_with_zeros, omega_of, poly_group_delay};
use crate::error::{Error, Result, check_finite, check_len, check_positive};

/// Symmetry of a tap vector $h[0..N)$.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Symmetry {
    /// $h\[k\] = h[N-1-k]$: linear phase, types I (odd $N$) and II (even $N$).
    Symmetric,
    /// $h\[k\] = -h[N-1-k]$: linear phase with a $\pi/2$ shift, types III (odd $N$) and IV
    /// (even $N$); differentiators are of this kind.
    Antisymmetric,
    /// Neither: the phase is not linear.
    None,
}

/// A finite impulse response filter $y\[n\] = \sum_{k=0}^{N-1} h\[k\]\\, x[n-k]$ at a known
/// sample rate.
#[derive(Debug, Clone, PartialEq)]
pub struct Fir {
    taps: Vec<f64>,
    /// Taps reversed, so that an output is a dot product with a window of oldest-to-newest
    /// input samples.
    rev: Vec<f64>,
    sample_rate_hz: f64,
    symmetry: Symmetry,
}

/// Dot product with eight independent partial sums, so that the compiler can vectorise it.
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0_f64; 8];
    let ca = a.chunks_exact(8);
    let cb = b.chunks_exact(8);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for ((s, &u), &v) in acc.iter_mut().zip(x).zip(y) {
            *s += u * v;
        }
    }
    let mut s = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (&u, &v) in ra.iter().zip(rb) {
        s += u * v;
    }
    s
}

/// Outputs computed together by [`convolve_valid`]: the block's partial sums stay in registers
/// and every tap is loaded once per block.
const BLOCK: usize = 16;

/// `out[i] = sum_k rev[k] ext[i + k]` for `i` in `0..out.len()` ("valid" convolution with
/// reversed taps; `ext.len() >= out.len() + rev.len() - 1`). Outputs are computed in blocks of
/// [`BLOCK`], each summed over `k` in order; the tail uses [`dot`].
fn convolve_valid(rev: &[f64], ext: &[f64], out: &mut [f64]) {
    let n = rev.len();
    let mut blocks = out.chunks_exact_mut(BLOCK);
    let mut i0 = 0;
    for block in blocks.by_ref() {
        let mut acc = [0.0_f64; BLOCK];
        for (&h, w) in rev.iter().zip(ext[i0..i0 + n + BLOCK - 1].windows(BLOCK)) {
            for (a, &x) in acc.iter_mut().zip(w) {
                *a += h * x;
            }
        }
        block.copy_from_slice(&acc);
        i0 += BLOCK;
    }
    for (j, o) in blocks.into_remainder().iter_mut().enumerate() {
        *o = dot(rev, &ext[i0 + j..i0 + j + n]);
    }
}

impl Fir {
    /// A filter from its taps $h[0..N)$ (`N >= 1`, finite) at `sample_rate_hz` \[Hz\] (> 0).
    ///
    /// The symmetry is detected with a tolerance of $10^{-12} \max_k |h\[k\]|$.
    pub fn new(taps: Vec<f64>, sample_rate_hz: f64) -> Result<Self> {
        if taps.is_empty() {
            return Err(Error::InvalidInput("fir: no taps".into()));
        }
        check_finite("fir: taps", &taps)?;
        check_positive("sample_rate_hz", sample_rate_hz)?;
        let n = taps.len();
        let tol = 1e-12 * taps.iter().fold(0.0_f64, |m, t| m.max(t.abs()));
        let sym = (0..n / 2).all(|k| (taps[k] - taps[n - 1 - k]).abs() <= tol);
        let anti = (0..n.div_ceil(2)).all(|k| (taps[k] + taps[n - 1 - k]).abs() <= tol);
        let symmetry = if sym {
            Symmetry::Symmetric
        } else if anti {
            Symmetry::Antisymmetric
        } else {
            Symmetry::None
        };
        let rev = taps.iter().rev().copied().collect();
        Ok(Self {
            taps,
            rev,
            sample_rate_hz,
            symmetry,
        })
    }

    /// The taps $h[0..N)$.
    pub fn taps(&self) -> &[f64] {
        &self.taps
    }

    /// Number of taps $N$.
    pub fn len(&self) -> usize {
        self.taps.len()
    }

    /// Always `false`: a filter has at least one tap.
    pub fn is_empty(&self) -> bool {
        self.taps.is_empty()
    }

    /// Sample rate \[Hz\].
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// Symmetry of the taps.
    pub fn symmetry(&self) -> Symmetry {
        self.symmetry
    }

    /// The delay $(N-1)/2$ \[samples\] of a linear-phase filter of odd length (the same at every
    /// frequency), `None` for even length or non-linear phase.
    pub fn delay_samples(&self) -> Option<usize> {
        (self.symmetry != Symmetry::None && self.taps.len() % 2 == 1)
            .then(|| (self.taps.len() - 1) / 2)
    }

    /// Complex frequency response $H(e^{j\omega}) = \sum_k h\[k\] e^{-j\omega k}$,
    /// $\omega = 2\pi f / f_s$, at `f_hz` \[Hz\].
    pub fn response(&self, f_hz: f64) -> Result<Complex<f64>> {
        let w = omega_of("fir: response frequency", f_hz, self.sample_rate_hz)?;
        Ok(response_at(&self.taps, w))
    }

    /// Group delay $-\mathrm{d}\arg H/\mathrm{d}\omega$ \[samples\] at `f_hz` \[Hz\]. For linear
    /// phase this is $(N-1)/2$ everywhere; otherwise it is computed from the taps (at a zero
    /// of $H$ on the unit circle, the mean of the two sides).
    pub fn group_delay_samples(&self, f_hz: f64) -> Result<f64> {
        let w = omega_of("fir: group delay frequency", f_hz, self.sample_rate_hz)?;
        if self.symmetry != Symmetry::None {
            return Ok((self.taps.len() - 1) as f64 / 2.0);
        }
        let w = w.rem_euclid(std::f64::consts::TAU);
        let w = if w > std::f64::consts::PI {
            std::f64::consts::TAU - w
        } else {
            w
        };
        Ok(group_delay_with_zeros(
            |w| poly_group_delay(&self.taps, w),
            w,
        ))
    }

    /// Causal filtering from rest (zero initial state, like SciPy `lfilter(h, 1, x)`): output
    /// `y[n]` lags the input by the filter's delay.
    pub fn filter(&self, x: &[f64]) -> Result<Vec<f64>> {
        check_finite("fir: input signal", x)?;
        let n = self.taps.len();
        let mut ext = vec![0.0; n - 1 + x.len()];
        ext[n - 1..].copy_from_slice(x);
        let mut y = vec![0.0; x.len()];
        convolve_valid(&self.rev, &ext, &mut y);
        Ok(y)
    }

    /// Delay-compensated filtering of an odd-length linear-phase filter: `y[n]` is the causal
    /// output at `n + D`, $D = (N-1)/2$, so it lines up with `x[n]`. The signal is extended by
    /// $D$ samples at each end with `padding` (odd reflection passes a straight line through a
    /// unit-DC-gain symmetric filter unchanged, edges included). Reflection padding needs
    /// `x.len() > D`.
    pub fn filter_aligned(&self, x: &[f64], padding: Padding) -> Result<Vec<f64>> {
        check_finite("fir: input signal", x)?;
        let d = self.delay_samples().ok_or_else(|| {
            Error::InvalidInput(format!(
                "fir: aligned filtering needs an odd-length linear-phase filter (integer delay); this one has {} taps and symmetry {:?}",
                self.taps.len(),
                self.symmetry
            ))
        })?;
        if x.is_empty() {
            return Ok(Vec::new());
        }
        let ext = extend("fir: aligned filtering", x, d, padding)?;
        let mut y = vec![0.0; x.len()];
        convolve_valid(&self.rev, &ext, &mut y);
        Ok(y)
    }

    /// SciPy's default pad length for `filtfilt(h, [1], x)`: $3N$.
    pub fn default_padlen(&self) -> usize {
        3 * self.taps.len()
    }

    /// Zero-phase forward-backward filtering with odd padding of [`Fir::default_padlen`]
    /// samples (SciPy `filtfilt(h, [1], x)`): magnitude $|H|^2$, no delay. For a
    /// differentiator this is $|j\omega|^2 = \omega^2$, i.e. *minus the second* derivative; use
    /// [`Fir::filter_aligned`] for a delay-free first derivative.
    pub fn filtfilt(&self, x: &[f64]) -> Result<Vec<f64>> {
        self.filtfilt_with(x, FiltFiltOptions::default())
    }

    /// Zero-phase forward-backward filtering with the given padding and pad length. Each pass
    /// starts from the steady state of a constant equal to its first sample (SciPy's
    /// `lfilter_zi` scaled by `x[0]`).
    pub fn filtfilt_with(&self, x: &[f64], options: FiltFiltOptions) -> Result<Vec<f64>> {
        check_finite("fir: input signal", x)?;
        if x.is_empty() {
            return Ok(Vec::new());
        }
        let padlen = options.padlen.unwrap_or_else(|| self.default_padlen());
        check_padlen("fir: filtfilt", x.len(), padlen, options.padding)?;
        let ext = extend("fir: filtfilt", x, padlen, options.padding)?;
        let fwd = self.pass_from_steady_state(ext.iter().copied());
        let bwd = self.pass_from_steady_state(fwd.iter().rev().copied());
        Ok(bwd
            .iter()
            .rev()
            .skip(padlen)
            .take(x.len())
            .copied()
            .collect())
    }

    /// One causal pass over `x` with the history filled by its first sample.
    fn pass_from_steady_state(&self, x: impl ExactSizeIterator<Item = f64> + Clone) -> Vec<f64> {
        let n = self.taps.len();
        let len = x.len();
        let first = x.clone().next().unwrap_or(0.0);
        let mut ext = Vec::with_capacity(n - 1 + len);
        ext.extend(std::iter::repeat_n(first, n - 1));
        ext.extend(x);
        let mut y = vec![0.0; len];
        convolve_valid(&self.rev, &ext, &mut y);
        y
    }

    /// A streaming form of this filter, at rest.
    pub fn stream(&self) -> FirStream {
        FirStream::new(self)
    }
}

/// Reflection padding needs more samples than the pad length (SciPy raises the same).
pub(crate) fn check_padlen(
    what: &'static str,
    len: usize,
    padlen: usize,
    padding: Padding,
) -> Result<()> {
    if matches!(padding, Padding::Odd | Padding::Even) && len <= padlen {
        return Err(Error::InvalidInput(format!(
            "{what}: the signal ({len} samples) must be longer than padlen = {padlen} for reflection padding"
        )));
    }
    Ok(())
}

/// $\sum_k h\[k\] e^{-j\omega k}$ by a phasor recurrence, re-anchored every 256 taps to keep the
/// rounding drift below $10^{-13}$.
pub(crate) fn response_at(taps: &[f64], omega: f64) -> Complex<f64> {
    let step = Complex::from_polar(1.0, -omega);
    let mut acc = Complex::new(0.0, 0.0);
    for (block, chunk) in taps.chunks(256).enumerate() {
        let mut p = Complex::from_polar(1.0, -omega * (block * 256) as f64);
        for &h in chunk {
            acc += p * h;
            p *= step;
        }
    }
    acc
}

/// [`response_at`] at each of `omegas`, bit for bit: the same recurrence, four frequencies
/// at a time so that their independent phasor chains overlap in the pipeline (the filter
/// designs check ~2000 frequencies per attempt; one chain at a time is latency-bound: issue
/// 16, the differentiator design was a quarter of a five-file telemetry run).
pub(crate) fn responses_at(taps: &[f64], omegas: &[f64]) -> Vec<Complex<f64>> {
    const LANES: usize = 4;
    let mut out = Vec::with_capacity(omegas.len());
    let mut groups = omegas.chunks_exact(LANES);
    for w in groups.by_ref() {
        let step: [Complex<f64>; LANES] = std::array::from_fn(|j| Complex::from_polar(1.0, -w[j]));
        let mut acc = [Complex::new(0.0, 0.0); LANES];
        for (block, chunk) in taps.chunks(256).enumerate() {
            let mut p: [Complex<f64>; LANES] =
                std::array::from_fn(|j| Complex::from_polar(1.0, -w[j] * (block * 256) as f64));
            for &h in chunk {
                for j in 0..LANES {
                    acc[j] += p[j] * h;
                    p[j] *= step[j];
                }
            }
        }
        out.extend_from_slice(&acc);
    }
    out.extend(groups.remainder().iter().map(|&w| response_at(taps, w)));
    out
}

/// A streaming FIR filter: one sample in, one sample out, no allocation per sample.
///
/// The history lives in a doubled ring buffer (each sample written twice, `N` apart) so that
/// the newest `N` samples are always a contiguous slice and an output is one dot product.
/// The output lags the input by the filter's delay ([`Fir::delay_samples`]); aligned and
/// zero-phase filtering need the future and are slice-only.
#[derive(Debug, Clone)]
pub struct FirStream {
    rev: Vec<f64>,
    buf: Vec<f64>,
    pos: usize,
    count: usize,
}

impl FirStream {
    /// A stream of `fir`, at rest (zero history).
    pub fn new(fir: &Fir) -> Self {
        let n = fir.len();
        Self {
            rev: fir.rev.clone(),
            buf: vec![0.0; 2 * n],
            pos: 0,
            count: 0,
        }
    }

    /// Clears the history (as if all past inputs were zero).
    pub fn reset(&mut self) {
        self.buf.fill(0.0);
        self.pos = 0;
        self.count = 0;
    }

    /// Sets the history to a constant `x0`, the steady state for a constant input: the next
    /// outputs for input `x0` are `H(1) * x0` with no transient (SciPy `lfilter_zi * x0`).
    pub fn prime(&mut self, x0: f64) -> Result<()> {
        check_finite("fir stream: priming value", &[x0])?;
        self.buf.fill(x0);
        Ok(())
    }

    /// Filters one sample. A non-finite `x` is an error and leaves the state unchanged
    /// (the error's index counts the samples accepted so far).
    #[inline]
    pub fn process(&mut self, x: f64) -> Result<f64> {
        if !x.is_finite() {
            return Err(Error::NonFinite {
                what: "fir stream: input sample",
                index: self.count,
                value: x,
            });
        }
        Ok(self.push(x))
    }

    #[inline]
    fn push(&mut self, x: f64) -> f64 {
        let n = self.rev.len();
        self.buf[self.pos] = x;
        self.buf[self.pos + n] = x;
        // Oldest-to-newest window: the newest sample sits at pos + n.
        let y = dot(&self.rev, &self.buf[self.pos + 1..self.pos + 1 + n]);
        self.pos = if self.pos + 1 == n { 0 } else { self.pos + 1 };
        self.count += 1;
        y
    }

    /// Filters a block `x` into `y` (same length) without allocating. The whole block is
    /// checked first: on an error nothing is processed.
    pub fn process_slice(&mut self, x: &[f64], y: &mut [f64]) -> Result<()> {
        check_len("fir stream: output buffer", x.len(), y.len())?;
        check_finite("fir stream: input block", x).map_err(|e| offset_index(e, self.count))?;
        for (&xi, yi) in x.iter().zip(y.iter_mut()) {
            *yi = self.push(xi);
        }
        Ok(())
    }
}

/// Shifts the index of a `NonFinite` error by the samples already processed by a stream.
pub(crate) fn offset_index(e: Error, offset: usize) -> Error {
    match e {
        Error::NonFinite { what, index, value } => Error::NonFinite {
            what,
            index: index + offset,
            value,
        },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dot_matches_naive_sum_for_all_remainders() {
        for n in 0..20 {
            let a: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let b: Vec<f64> = (0..n).map(|i| 1.0 + i as f64 * 0.1).collect();
            let naive: f64 = a.iter().zip(&b).map(|(u, v)| u * v).sum();
            assert!((dot(&a, &b) - naive).abs() < 1e-13, "n = {n}");
        }
    }

    #[test]
    fn symmetry_detection() {
        let s = Fir::new(vec![1.0, 2.0, 1.0], 1.0).unwrap();
        assert_eq!(s.symmetry(), Symmetry::Symmetric);
        assert_eq!(s.delay_samples(), Some(1));
        let a = Fir::new(vec![1.0, 0.0, -1.0], 1.0).unwrap();
        assert_eq!(a.symmetry(), Symmetry::Antisymmetric);
        let e = Fir::new(vec![1.0, 1.0], 1.0).unwrap();
        assert_eq!(e.symmetry(), Symmetry::Symmetric);
        assert_eq!(e.delay_samples(), None); // half-sample delay: not an integer
        let n = Fir::new(vec![1.0, 0.5], 1.0).unwrap();
        assert_eq!(n.symmetry(), Symmetry::None);
        assert!(n.filter_aligned(&[1.0, 2.0, 3.0], Padding::Odd).is_err());
    }

    #[test]
    fn group_delay_of_a_non_linear_phase_filter() {
        // h = [1, 0.5]: H = 1 + 0.5 e^{-jw}; tau = Re(0.5 e^{-jw} / H). At w = 0: 0.5/1.5 = 1/3;
        // at w = pi: -0.5/0.5 = -1.
        let f = Fir::new(vec![1.0, 0.5], 2.0).unwrap();
        assert!((f.group_delay_samples(0.0).unwrap() - 1.0 / 3.0).abs() < 1e-12);
        assert!((f.group_delay_samples(1.0).unwrap() + 1.0).abs() < 1e-12);
    }

    #[test]
    fn response_recurrence_matches_direct_sum() {
        let taps: Vec<f64> = (0..1000)
            .map(|i| ((i * 7919) % 113) as f64 / 113.0 - 0.5)
            .collect();
        for &w in &[0.0, 0.1, 1.0, 3.0] {
            let direct: Complex<f64> = taps
                .iter()
                .enumerate()
                .map(|(k, &h)| Complex::from_polar(h, -w * k as f64))
                .sum();
            assert!((response_at(&taps, w) - direct).norm() < 1e-11, "w = {w}");
        }
    }

    #[test]
    fn responses_at_equals_response_at_bit_for_bit() {
        let taps: Vec<f64> = (0..600)
            .map(|i| ((i * 7919) % 113) as f64 / 113.0 - 0.5)
            .collect();
        // 4 k + 3 frequencies: full groups and a remainder
        let omegas: Vec<f64> = (0..23).map(|i| 0.137 * i as f64).collect();
        let many = responses_at(&taps, &omegas);
        assert_eq!(many.len(), omegas.len());
        for (&w, h) in omegas.iter().zip(&many) {
            let one = response_at(&taps, w);
            assert_eq!(one.re.to_bits(), h.re.to_bits(), "w = {w}");
            assert_eq!(one.im.to_bits(), h.im.to_bits(), "w = {w}");
        }
    }
}
