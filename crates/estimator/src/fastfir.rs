//! Delay-compensated FIR filtering by FFT convolution: the same output as
//! [`core_math::signal::Fir::filter_aligned`] with odd-reflection padding (to rounding,
//! ~1e-13 of $\sum_k |h_k| \max|x|$), in $O(n \log n)$ instead of $O(nN)$ - the batch
//! preprocessing applies 291- and 339-tap filters to 88,000-sample channels.
//!
//! The signal is extended by $D = (N-1)/2$ samples at each end by odd reflection
//! ($x[-k] = 2x_0 - x_k$) and linearly convolved with the taps by overlap-save (Oppenheim &
//! Schafer, *Discrete-Time Signal Processing*, 3rd ed., sec. 8.7.3): real FFTs of blocks of
//! $B$ extended samples, of which the last $B - 2D$ circular outputs are the linear ones;
//! the aligned output is the full convolution at $i + 2D$.

use core_math::signal::Fir;
use realfft::num_complex::Complex;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use std::sync::Arc;

use crate::{Error, Result};

/// The smallest $2^a 3^b 5^c \ge n$: mixed-radix FFTs of such lengths cost about as much
/// per point as powers of two, and the next power of two can be almost twice $n$
/// (88,677 -> 131,072 for a 55 s lap at 1600 Hz; 90,000 = $2^4 3^2 5^4$ instead).
fn smooth_length(n: usize) -> usize {
    let mut best = n.max(1).next_power_of_two();
    let mut p5 = 1usize;
    while p5 < best {
        let mut p35 = p5;
        while p35 < best {
            let mut m = p35;
            while m < n {
                m *= 2;
            }
            best = best.min(m);
            p35 *= 3;
        }
        p5 *= 5;
    }
    best
}

/// FFT plans and the spectra of a set of filters for signals of one length.
///
/// The convolution runs by overlap-save in blocks of `block` samples (a power of two or
/// 5-smooth length of at least eight filter lengths, or a single block covering the whole
/// signal when that is shorter): each block's FFT stays in the first-level caches, where
/// one FFT over a whole lap (90,000 points, 1.4 MB of spectrum) does not, and the work
/// per output sample grows with $\log_2$ of the block instead of the lap.
pub(crate) struct FftBank {
    n: usize,
    block: usize,
    r2c: Arc<dyn RealToComplex<f64>>,
    c2r: Arc<dyn ComplexToReal<f64>>,
    /// Per filter: half-delay D and the spectrum of the taps (scaled by 1/block).
    filters: Vec<(usize, Vec<Complex<f64>>)>,
}

impl FftBank {
    /// Plans for signals of `n` samples filtered by `firs` (odd-length, linear phase).
    pub(crate) fn new(n: usize, firs: &[&Fir]) -> Result<Self> {
        let mut need = 0;
        let mut taps = 1;
        for f in firs {
            let d = f.delay_samples().ok_or_else(|| {
                Error::Input("fft filtering needs odd-length linear-phase filters".into())
            })?;
            if n <= d {
                return Err(Error::Input(format!(
                    "{n} samples: odd reflection of {d} samples needs a longer signal"
                )));
            }
            need = need.max(n + 2 * d + f.len() - 1);
            taps = taps.max(f.len());
        }
        let block = smooth_length(need).min((8 * taps).next_power_of_two());
        let mut planner = RealFftPlanner::<f64>::new();
        let r2c = planner.plan_fft_forward(block);
        let c2r = planner.plan_fft_inverse(block);
        let mut filters = Vec::with_capacity(firs.len());
        for f in firs {
            let mut buf = vec![0.0; block];
            buf[..f.len()].copy_from_slice(f.taps());
            let mut spec = r2c.make_output_vec();
            r2c.process(&mut buf, &mut spec)
                .map_err(|e| Error::Input(format!("fft: {e}")))?;
            let scale = 1.0 / block as f64;
            for c in spec.iter_mut() {
                *c *= scale;
            }
            filters.push((f.delay_samples().unwrap_or(0), spec));
        }
        Ok(Self {
            n,
            block,
            r2c,
            c2r,
            filters,
        })
    }

    /// Filter number `k` applied to `x` (length `n`), delay-compensated.
    pub(crate) fn apply(&self, k: usize, x: &[f64]) -> Result<Vec<f64>> {
        if x.len() != self.n {
            return Err(Error::Input(format!(
                "fft filtering: {} samples, planned for {}",
                x.len(),
                self.n
            )));
        }
        let (d, h) = &self.filters[k];
        let d = *d;
        let n = self.n;
        // The odd extension, ext[j] = x[j - d] inside, 2 x_0 - x_{d-j} before and
        // 2 x_{n-1} - x_{n-1-j'} after; the aligned output is
        // out[i] = sum_t h[t] ext[i + 2D - t], which reads ext[i .. i + 2D] only.
        let m = n + 2 * d;
        let (first, last) = (x[0], x[n - 1]);
        let ext = |t: usize| {
            if t < d {
                2.0 * first - x[d - t]
            } else if t < d + n {
                x[t - d]
            } else {
                2.0 * last - x[n - 1 - (t + 1 - d - n)]
            }
        };
        // Overlap-save: a block of `block` extended samples from i0 gives, at circular
        // indices 2D.., the outputs i0 .. i0 + hop (the first 2D wrap around).
        let block = self.block;
        let hop = block - 2 * d;
        let mut seg = self.r2c.make_input_vec();
        let mut spec = self.r2c.make_output_vec();
        let mut scratch = self.r2c.make_scratch_vec();
        let mut iscratch = self.c2r.make_scratch_vec();
        let mut out = Vec::with_capacity(n);
        let mut i0 = 0;
        while i0 < n {
            let avail = (m - i0).min(block);
            // the interior by copy, the reflected ends (2D samples at most) one by one
            let (lo, hi) = (i0.max(d), (i0 + avail).min(d + n));
            for (t, v) in (i0..lo).zip(seg.iter_mut()) {
                *v = ext(t);
            }
            if lo < hi {
                seg[lo - i0..hi - i0].copy_from_slice(&x[lo - d..hi - d]);
            }
            for t in hi.max(lo)..i0 + avail {
                seg[t - i0] = ext(t);
            }
            seg[avail..].fill(0.0);
            self.r2c
                .process_with_scratch(&mut seg, &mut spec, &mut scratch)
                .map_err(|e| Error::Input(format!("fft: {e}")))?;
            for (s, hk) in spec.iter_mut().zip(h) {
                *s *= hk;
            }
            self.c2r
                .process_with_scratch(&mut spec, &mut seg, &mut iscratch)
                .map_err(|e| Error::Input(format!("fft: {e}")))?;
            let len = hop.min(n - i0);
            out.extend_from_slice(&seg[2 * d..2 * d + len]);
            i0 += len;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core_math::signal::{DifferentiatorSpec, LowpassSpec, Padding, design};

    /// Equal to the direct aligned convolution: bound 1e-12 of sum|h| max|x| (FFT rounding
    /// ~ eps log2(L) relative to the signal energy).
    /// The smallest 5-smooth length not below n (exhaustive check against a direct search).
    #[test]
    fn smooth_length_is_the_smallest_5_smooth_number_not_below_n() {
        let smooth = |mut m: usize| {
            for p in [2, 3, 5] {
                while m.is_multiple_of(p) {
                    m /= p;
                }
            }
            m == 1
        };
        for n in 1..3000 {
            let want = (n..).find(|&m| smooth(m)).unwrap();
            assert_eq!(smooth_length(n), want, "n = {n}");
        }
        assert_eq!(smooth_length(88_677), 90_000);
    }

    #[test]
    fn equals_direct_aligned_filtering() {
        let lp = design::kaiser_lowpass(&LowpassSpec::thesis_preprocessing())
            .unwrap()
            .fir;
        let df = design::kaiser_differentiator(&DifferentiatorSpec::thesis_preprocessing())
            .unwrap()
            .fir;
        // one block shorter than the default (n = 400), two blocks, and many with a short
        // last block
        for n in [400, 5000, 20_011] {
            let x: Vec<f64> = (0..n)
                .map(|i| {
                    let t = i as f64 / 1600.0;
                    3.0 + (7.0 * t).sin() + 0.3 * (93.0 * t).cos() + 0.1 * t * t
                })
                .collect();
            let bank = FftBank::new(n, &[&lp, &df]).unwrap();
            for (k, f) in [&lp, &df].into_iter().enumerate() {
                let a = f.filter_aligned(&x, Padding::Odd).unwrap();
                let b = bank.apply(k, &x).unwrap();
                assert_eq!(b.len(), n);
                let scale: f64 = f.taps().iter().map(|h| h.abs()).sum::<f64>() * 4.5;
                let err = a
                    .iter()
                    .zip(&b)
                    .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
                assert!(err < 1e-12 * scale, "n {n}, filter {k}: {err}");
            }
        }
        let bank = FftBank::new(5000, &[&lp, &df]).unwrap();
        let x = vec![0.0; 5000];
        assert!(bank.apply(0, &x[..10]).is_err());
    }
}
