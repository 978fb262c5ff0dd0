//! Kaiser-window design of linear-phase FIR lowpass filters and band-limited differentiators,
//! each checked from its own frequency response.
//!
//! Sources: J. F. Kaiser (1974), "Nonrecursive digital filter design using the $I_0$-sinh
//! window function", Proc. IEEE Int. Symp. Circuits and Systems, 20-23; Oppenheim & Schafer,
//! *Discrete-Time Signal Processing*, 3rd ed. (2010), Sec. 7.5.3 (the Kaiser window design
//! method: $\beta$ and $M$ from $A$ and $\Delta\omega$) and Sec. 7.6 (lowpass and
//! differentiator examples). The module docs of [`crate::signal`] state the formulas.
//!
//! # Specifications and their check
//!
//! *Lowpass* ([`LowpassSpec`]): passband $[0, f_p]$ with gain within $\pm R_p$ dB of 1, that
//! is $\max_{f \le f_p} |20\log_{10}|H(f)|| \le R_p$; stopband $[f_{stop}, f_s/2]$ with
//! $\max |H| \le 10^{-A_s/20}$.
//!
//! *Differentiator* ([`DifferentiatorSpec`]): the ideal is $H(f) = j 2\pi f\\, e^{-j 2\pi f D /
//! f_s}$ [1/s] (the derivative, delayed by $D = (N-1)/2$ samples). Passband $(0, f_p]$ with
//! relative error $|H(f) - j2\pi f e^{-j2\pi f D/f_s}| / (2\pi f) \le \varepsilon$; stopband
//! $[f_{stop}, f_s/2]$ with $|H(f)| \le 10^{-A_s/20}\\, 2\pi f_p$ (attenuation relative to the
//! gain at the pass edge).
//!
//! The check evaluates $H$ on a grid with 16 points per $2\pi/N$ rad/sample (at least 64 per
//! band, band edges included) and refines every local maximum of the error by a parabola
//! through its three grid points.

use super::Complex;
use super::fir::{Fir, responses_at};
use crate::error::{Error, Result, check_finite, check_positive};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// Largest filter length the designers produce (5.1 s at 1600 Hz).
pub const MAX_TAPS: usize = 8191;

/// Design iterations: each tightens the design tolerance by [`TIGHTEN_DB`].
const MAX_ITERATIONS: usize = 40;
/// Tightening per iteration \[dB\].
const TIGHTEN_DB: f64 = 0.5;

/// Modified Bessel function of the first kind, order zero, $I_0(x) = \sum_{k \ge 0}
/// \big((x/2)^k / k!\big)^2$ (summed until a term is below $10^{-17}$ of the sum; all
/// terms are positive, so there is no cancellation).
pub fn bessel_i0(x: f64) -> f64 {
    let q = 0.25 * x * x;
    let (mut term, mut sum) = (1.0_f64, 1.0_f64);
    let mut k = 1.0_f64;
    while k < 1000.0 {
        term *= q / (k * k);
        sum += term;
        if term <= 1e-17 * sum {
            break;
        }
        k += 1.0;
    }
    sum
}

/// Kaiser's shape parameter $\beta$ for a stopband attenuation `attenuation_db` $= A$ \[dB\]
/// (O&S Sec. 7.5.3): $0.1102(A - 8.7)$ for $A > 50$, $0.5842(A-21)^{0.4} + 0.07886(A-21)$ for
/// $21 \le A \le 50$, $0$ for $A < 21$.
pub fn kaiser_beta(attenuation_db: f64) -> f64 {
    let a = attenuation_db;
    if a > 50.0 {
        0.1102 * (a - 8.7)
    } else if a >= 21.0 {
        0.5842 * (a - 21.0).powf(0.4) + 0.07886 * (a - 21.0)
    } else {
        0.0
    }
}

/// Kaiser's order estimate $M = \lceil (A - 8) / (2.285\\, \Delta\omega) \rceil$ (O&S Sec.
/// 7.5.3; the filter has $M + 1$ taps) for attenuation $A$ \[dB\] and transition width
/// `transition_rad` $= \Delta\omega$ [rad/sample]; at least 2.
pub fn kaiser_order(attenuation_db: f64, transition_rad: f64) -> usize {
    let m = ((attenuation_db - 8.0) / (2.285 * transition_rad)).ceil();
    if m.is_finite() && m > 2.0 {
        // Saturating conversion; callers compare against MAX_TAPS.
        m.min(1e9) as usize
    } else {
        2
    }
}

/// The Kaiser window $w\[n\] = I_0\big(\beta\sqrt{1 - (2n/(N-1) - 1)^2}\big) / I_0(\beta)$,
/// $n = 0..N$, exactly symmetric. `n_taps >= 1`, `beta >= 0` and finite.
pub fn kaiser_window(n_taps: usize, beta: f64) -> Result<Vec<f64>> {
    if n_taps == 0 {
        return Err(Error::InvalidInput("kaiser window: length 0".into()));
    }
    if !(beta.is_finite() && beta >= 0.0) {
        return Err(Error::InvalidParameter {
            name: "beta",
            value: beta,
            reason: "must be finite and >= 0",
        });
    }
    if n_taps == 1 {
        return Ok(vec![1.0]);
    }
    let m = (n_taps - 1) as f64;
    let i0b = bessel_i0(beta);
    let mut w = vec![0.0; n_taps];
    for k in 0..n_taps.div_ceil(2) {
        let r = 2.0 * k as f64 / m - 1.0;
        let v = bessel_i0(beta * (1.0 - r * r).max(0.0).sqrt()) / i0b;
        w[k] = v;
        w[n_taps - 1 - k] = v;
    }
    Ok(w)
}

/// Specification of a lowpass filter. All frequencies in Hz. Deserialisable from a config
/// (unknown fields rejected); [`LowpassSpec::check`] validates it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LowpassSpec {
    /// Pass edge $f_p$ \[Hz\], `0 < f_p < stop_edge_hz`.
    pub pass_edge_hz: f64,
    /// Stop edge $f_{stop}$ \[Hz\], below the Nyquist frequency.
    pub stop_edge_hz: f64,
    /// Sample rate $f_s$ \[Hz\].
    pub sample_rate_hz: f64,
    /// Largest passband gain deviation $R_p$ \[dB\] (gain within $\pm R_p$ dB of 1), > 0.
    pub passband_ripple_db: f64,
    /// Smallest stopband attenuation $A_s$ \[dB\], > 0.
    pub stopband_attenuation_db: f64,
}

impl LowpassSpec {
    /// The thesis preprocessing lowpass (Sec. 3.3.1): 20 Hz pass edge, 40 Hz stop edge at
    /// 1600 Hz. The thesis gives no ripple or attenuation; this project uses 0.1 dB and 60 dB
    /// (a 16-bit-class sensor chain's noise floor is below -60 dB of full scale; 60 dB gives
    /// $\delta = 10^{-3}$, so the ripple actually achieved is about 0.01 dB).
    pub fn thesis_preprocessing() -> Self {
        Self {
            pass_edge_hz: 20.0,
            stop_edge_hz: 40.0,
            sample_rate_hz: 1600.0,
            passband_ripple_db: 0.1,
            stopband_attenuation_db: 60.0,
        }
    }

    /// Checks the specification: finite, positive, $f_p < f_{stop} < f_s/2$.
    pub fn check(&self) -> Result<()> {
        check_edges(self.pass_edge_hz, self.stop_edge_hz, self.sample_rate_hz)?;
        check_positive("passband_ripple_db", self.passband_ripple_db)?;
        check_positive("stopband_attenuation_db", self.stopband_attenuation_db)
    }
}

/// Specification of a band-limited differentiator. All frequencies in Hz. Deserialisable
/// from a config; [`DifferentiatorSpec::check`] validates it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DifferentiatorSpec {
    /// Pass edge $f_p$ \[Hz\]: the response is $j 2\pi f$ (times the delay) up to here.
    pub pass_edge_hz: f64,
    /// Stop edge $f_{stop}$ \[Hz\]: the gain is (nearly) zero from here to Nyquist.
    pub stop_edge_hz: f64,
    /// Sample rate $f_s$ \[Hz\].
    pub sample_rate_hz: f64,
    /// Largest relative passband error $\varepsilon$ (dimensionless, in (0, 1)).
    pub passband_relative_error: f64,
    /// Smallest stopband attenuation $A_s$ \[dB\] relative to the gain $2\pi f_p$ at the pass
    /// edge, > 0.
    pub stopband_attenuation_db: f64,
}

impl DifferentiatorSpec {
    /// The thesis preprocessing differentiator (Sec. 3.3.1: "the same frequency limits as the
    /// lowpass filter"): 20 / 40 Hz at 1600 Hz; this project asks for a relative passband error
    /// of $10^{-3}$ and 60 dB attenuation (the thesis states neither).
    pub fn thesis_preprocessing() -> Self {
        Self {
            pass_edge_hz: 20.0,
            stop_edge_hz: 40.0,
            sample_rate_hz: 1600.0,
            passband_relative_error: 1e-3,
            stopband_attenuation_db: 60.0,
        }
    }

    /// Checks the specification: finite, positive, $f_p < f_{stop} < f_s/2$,
    /// $0 < \varepsilon < 1$.
    pub fn check(&self) -> Result<()> {
        check_edges(self.pass_edge_hz, self.stop_edge_hz, self.sample_rate_hz)?;
        let e = self.passband_relative_error;
        if !(e.is_finite() && e > 0.0 && e < 1.0) {
            return Err(Error::InvalidParameter {
                name: "passband_relative_error",
                value: e,
                reason: "must be in (0, 1)",
            });
        }
        check_positive("stopband_attenuation_db", self.stopband_attenuation_db)
    }
}

fn check_edges(fp: f64, fstop: f64, fs: f64) -> Result<()> {
    check_finite(
        "filter spec: pass edge, stop edge, sample rate",
        &[fp, fstop, fs],
    )?;
    check_positive("sample_rate_hz", fs)?;
    check_positive("pass_edge_hz", fp)?;
    if fp >= fstop {
        return Err(Error::InvalidInput(format!(
            "filter spec: pass edge {fp} Hz must be below the stop edge {fstop} Hz"
        )));
    }
    if fstop >= 0.5 * fs {
        return Err(Error::InvalidParameter {
            name: "stop_edge_hz",
            value: fstop,
            reason: "must be below the Nyquist frequency sample_rate_hz / 2",
        });
    }
    Ok(())
}

/// Figures of a lowpass read from its frequency response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowpassReport {
    /// $\max_{f \le f_p} |20 \log_{10} |H(f)||$ \[dB\].
    pub passband_ripple_db: f64,
    /// $-20\log_{10} \max_{f \ge f_{stop}} |H(f)|$ \[dB\].
    pub stopband_attenuation_db: f64,
    /// Both figures within the specification.
    pub meets_spec: bool,
}

/// Figures of a differentiator read from its frequency response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DifferentiatorReport {
    /// $\max_{0 < f \le f_p} |H(f) - j2\pi f e^{-j2\pi f D/f_s}| / (2\pi f)$.
    pub passband_relative_error: f64,
    /// $-20\log_{10}\big(\max_{f \ge f_{stop}} |H(f)| / (2\pi f_p)\big)$ \[dB\].
    pub stopband_attenuation_db: f64,
    /// Both figures within the specification.
    pub meets_spec: bool,
}

/// A designed lowpass, its Kaiser parameter and its checked figures.
#[derive(Debug, Clone, PartialEq)]
pub struct LowpassDesign {
    /// The filter: odd length, symmetric, unit DC gain, delay $(N-1)/2$.
    pub fir: Fir,
    /// Kaiser $\beta$ of the final design.
    pub beta: f64,
    /// The response check of the final design. `meets_spec == false` only if the design hit
    /// [`MAX_TAPS`] or the iteration cap first; the filter is then the last one tried.
    pub report: LowpassReport,
}

/// A designed differentiator, its Kaiser parameter and its checked figures.
#[derive(Debug, Clone, PartialEq)]
pub struct DifferentiatorDesign {
    /// The filter [1/s]: odd length, antisymmetric, unit slope at DC (it differentiates
    /// polynomials up to degree 2 exactly, after the delay), delay $(N-1)/2$.
    pub fir: Fir,
    /// Kaiser $\beta$ of the final design.
    pub beta: f64,
    /// The response check of the final design (see [`LowpassDesign::report`]).
    pub report: DifferentiatorReport,
}

/// Designs made in this process, by the bits of their spec (issue 16: the telemetry kind
/// redesigned the same velocity differentiator, ~26 design attempts, for every file, 42-55 %
/// of its CPU). A design is a pure function of its spec, so a cached one is the very design
/// a new call would make; at most [`CACHE_ENTRIES`] of each kind are kept (a process uses
/// a handful; past that, the oldest is dropped).
struct DesignCache<T> {
    entries: std::sync::Mutex<Vec<([u64; 5], T)>>,
}

/// Designs kept per kind by the cache.
const CACHE_ENTRIES: usize = 32;

impl<T: Clone> DesignCache<T> {
    const fn new() -> Self {
        Self {
            entries: std::sync::Mutex::new(Vec::new()),
        }
    }

    fn get_or(&self, key: [u64; 5], design: impl FnOnce() -> Result<T>) -> Result<T> {
        let lock = || {
            self.entries
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
        };
        if let Some((_, d)) = lock().iter().find(|(k, _)| *k == key) {
            return Ok(d.clone());
        }
        // Designed outside the lock (a design takes milliseconds; two threads asking for the
        // same new spec both design it, with the same result).
        let d = design()?;
        let mut entries = lock();
        if !entries.iter().any(|(k, _)| *k == key) {
            if entries.len() == CACHE_ENTRIES {
                entries.remove(0);
            }
            entries.push((key, d.clone()));
        }
        Ok(d)
    }
}

static LOWPASS_CACHE: DesignCache<LowpassDesign> = DesignCache::new();
static DIFFERENTIATOR_CACHE: DesignCache<DifferentiatorDesign> = DesignCache::new();

/// Kaiser-window lowpass meeting `spec`, checked from its frequency response (see the module
/// docs). Errors for an invalid spec or one that needs more than [`MAX_TAPS`] taps. Designs
/// are cached per spec within the process (the same spec returns the same design at once).
pub fn kaiser_lowpass(spec: &LowpassSpec) -> Result<LowpassDesign> {
    spec.check()?;
    let key = [
        spec.pass_edge_hz,
        spec.stop_edge_hz,
        spec.sample_rate_hz,
        spec.passband_ripple_db,
        spec.stopband_attenuation_db,
    ]
    .map(f64::to_bits);
    LOWPASS_CACHE.get_or(key, || design_lowpass(spec))
}

fn design_lowpass(spec: &LowpassSpec) -> Result<LowpassDesign> {
    let fs = spec.sample_rate_hz;
    let delta_p = 1.0 - 10f64.powf(-spec.passband_ripple_db / 20.0);
    let delta_s = 10f64.powf(-spec.stopband_attenuation_db / 20.0);
    let a0 = -20.0 * delta_p.min(delta_s).log10();
    let dw = TAU * (spec.stop_edge_hz - spec.pass_edge_hz) / fs;
    let wc = PI * (spec.pass_edge_hz + spec.stop_edge_hz) / fs;
    let mut last = None;
    for it in 0..MAX_ITERATIONS {
        let a = a0 + TIGHTEN_DB * it as f64;
        let Some(n) = odd_length(a, dw, it, &mut last)? else {
            break;
        };
        let beta = kaiser_beta(a);
        let w = kaiser_window(n, beta)?;
        let half = (n - 1) / 2;
        let mut taps: Vec<f64> = w
            .iter()
            .enumerate()
            .map(|(k, &wk)| {
                let m = k as f64 - half as f64;
                let ideal = if k == half {
                    wc / PI
                } else {
                    (wc * m).sin() / (PI * m)
                };
                wk * ideal
            })
            .collect();
        let dc: f64 = taps.iter().sum();
        taps.iter_mut().for_each(|t| *t /= dc);
        symmetrise(&mut taps, 1.0);
        let fir = Fir::new(taps, fs)?;
        let report = lowpass_report(&fir, spec)?;
        let done = report.meets_spec;
        last = Some(LowpassDesign { fir, beta, report });
        if done {
            break;
        }
    }
    last.ok_or_else(|| unreachable_design("lowpass"))
}

/// Kaiser-window band-limited differentiator meeting `spec` (windowed ideal differentiator cut
/// at the middle of the transition band, scaled to unit slope at DC), checked from its
/// frequency response. Errors for an invalid spec or one that needs more than [`MAX_TAPS`]
/// taps. Designs are cached per spec within the process, as for [`kaiser_lowpass`].
pub fn kaiser_differentiator(spec: &DifferentiatorSpec) -> Result<DifferentiatorDesign> {
    spec.check()?;
    let key = [
        spec.pass_edge_hz,
        spec.stop_edge_hz,
        spec.sample_rate_hz,
        spec.passband_relative_error,
        spec.stopband_attenuation_db,
    ]
    .map(f64::to_bits);
    DIFFERENTIATOR_CACHE.get_or(key, || design_differentiator(spec))
}

fn design_differentiator(spec: &DifferentiatorSpec) -> Result<DifferentiatorDesign> {
    let fs = spec.sample_rate_hz;
    let wp = TAU * spec.pass_edge_hz / fs;
    let wc = PI * (spec.pass_edge_hz + spec.stop_edge_hz) / fs;
    let dw = TAU * (spec.stop_edge_hz - spec.pass_edge_hz) / fs;
    // The window's ripple scales with the jump of the ideal response at wc (height wc); both
    // tolerances are relative to the pass-edge gain wp.
    let delta_s = 10f64.powf(-spec.stopband_attenuation_db / 20.0);
    let delta = delta_s.min(spec.passband_relative_error) * wp / wc;
    let a0 = -20.0 * delta.log10();
    let mut last = None;
    for it in 0..MAX_ITERATIONS {
        let a = a0 + TIGHTEN_DB * it as f64;
        let Some(n) = odd_length(a, dw, it, &mut last)? else {
            break;
        };
        let beta = kaiser_beta(a);
        let w = kaiser_window(n, beta)?;
        let half = (n - 1) / 2;
        let mut taps = vec![0.0; n];
        // Unit-sample ideal (T = 1): h[m] = (wc m cos(wc m) - sin(wc m)) / (pi m^2), odd in m.
        let mut slope = 0.0; // A'(0) = -2 sum_{m>0} m h[m]
        for m in 1..=half {
            let mf = m as f64;
            let h = w[half + m] * (wc * mf * (wc * mf).cos() - (wc * mf).sin()) / (PI * mf * mf);
            taps[half + m] = h;
            slope -= 2.0 * mf * h;
        }
        let scale = fs / slope;
        for m in 1..=half {
            taps[half + m] *= scale;
            taps[half - m] = -taps[half + m];
        }
        let fir = Fir::new(taps, fs)?;
        let report = differentiator_report(&fir, spec)?;
        let done = report.meets_spec;
        last = Some(DifferentiatorDesign { fir, beta, report });
        if done {
            break;
        }
    }
    last.ok_or_else(|| unreachable_design("differentiator"))
}

fn unreachable_design(what: &str) -> Error {
    Error::InvalidInput(format!("{what} design: no design produced (internal)"))
}

/// Odd length from Kaiser's order for `a`; `None` to stop iterating (too long after the first
/// attempt, keeping the last design); `Err` if even the first attempt is too long.
fn odd_length<T>(a: f64, dw: f64, iteration: usize, last: &mut Option<T>) -> Result<Option<usize>> {
    let mut m = kaiser_order(a, dw);
    if m % 2 == 1 {
        m += 1;
    }
    let n = m + 1;
    if n > MAX_TAPS {
        if iteration == 0 || last.is_none() {
            return Err(Error::InvalidInput(format!(
                "filter design: the specification needs about {n} taps, more than MAX_TAPS = {MAX_TAPS}; widen the transition band or relax the attenuation"
            )));
        }
        return Ok(None);
    }
    Ok(Some(n))
}

/// Makes `taps` exactly (anti)symmetric: `sign = 1` mirrors, `-1` anti-mirrors.
fn symmetrise(taps: &mut [f64], sign: f64) {
    let n = taps.len();
    for k in 0..n / 2 {
        let v = 0.5 * (taps[k] + sign * taps[n - 1 - k]);
        taps[k] = v;
        taps[n - 1 - k] = sign * v;
    }
}

/// Grid over `[lo, hi]` [rad/sample] with at least 16 points per $2\pi/N$ and 64 in all.
fn band_grid(lo: f64, hi: f64, n_taps: usize) -> impl Iterator<Item = f64> {
    let step = PI / (8.0 * n_taps as f64);
    let k = (((hi - lo) / step).ceil() as usize).max(64);
    (0..=k).map(move |i| lo + (hi - lo) * i as f64 / k as f64)
}

/// Largest value of the samples `e` of a smooth function on an even grid, each interior local
/// maximum refined by the parabola through it and its neighbours.
fn refined_max(e: &[f64]) -> f64 {
    let mut best = e.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    for w in e.windows(3) {
        let (y0, y1, y2) = (w[0], w[1], w[2]);
        let curv = y0 - 2.0 * y1 + y2;
        if y1 >= y0 && y1 >= y2 && curv < 0.0 {
            best = best.max(y1 - (y0 - y2) * (y0 - y2) / (8.0 * curv));
        }
    }
    best
}

/// Checks a filter against a lowpass specification from its frequency response.
pub fn lowpass_report(fir: &Fir, spec: &LowpassSpec) -> Result<LowpassReport> {
    spec.check()?;
    let fs = spec.sample_rate_hz;
    let n = fir.len();
    let wp = TAU * spec.pass_edge_hz / fs;
    let ws = TAU * spec.stop_edge_hz / fs;
    let grid: Vec<f64> = band_grid(0.0, wp, n).collect();
    let pass: Vec<f64> = responses_at(fir.taps(), &grid)
        .iter()
        .map(|h| (20.0 * h.norm().log10()).abs())
        .collect();
    let grid: Vec<f64> = band_grid(ws, PI, n).collect();
    let stop: Vec<f64> = responses_at(fir.taps(), &grid)
        .iter()
        .map(|h| h.norm())
        .collect();
    let ripple = refined_max(&pass);
    let atten = -20.0 * refined_max(&stop).log10();
    Ok(LowpassReport {
        passband_ripple_db: ripple,
        stopband_attenuation_db: atten,
        meets_spec: ripple <= spec.passband_ripple_db && atten >= spec.stopband_attenuation_db,
    })
}

/// Checks a filter against a differentiator specification from its frequency response, with
/// the ideal delayed by $D = (N-1)/2$ samples.
pub fn differentiator_report(fir: &Fir, spec: &DifferentiatorSpec) -> Result<DifferentiatorReport> {
    spec.check()?;
    let fs = spec.sample_rate_hz;
    let n = fir.len();
    let d = (n as f64 - 1.0) / 2.0;
    let wp = TAU * spec.pass_edge_hz / fs;
    let ws = TAU * spec.stop_edge_hz / fs;
    // The passband grid starts one step above 0, where the relative error is 0/0.
    let grid: Vec<f64> = band_grid(0.0, wp, n).skip(1).collect();
    let pass: Vec<f64> = grid
        .iter()
        .zip(responses_at(fir.taps(), &grid))
        .map(|(&w, h)| {
            let ideal = Complex::new(0.0, w * fs) * Complex::from_polar(1.0, -w * d);
            (h - ideal).norm() / (w * fs)
        })
        .collect();
    let grid: Vec<f64> = band_grid(ws, PI, n).collect();
    let stop: Vec<f64> = responses_at(fir.taps(), &grid)
        .iter()
        .map(|h| h.norm() / (wp * fs))
        .collect();
    let err = refined_max(&pass);
    let atten = -20.0 * refined_max(&stop).log10();
    Ok(DifferentiatorReport {
        passband_relative_error: err,
        stopband_attenuation_db: atten,
        meets_spec: err <= spec.passband_relative_error && atten >= spec.stopband_attenuation_db,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bessel_i0_known_values() {
        // I0(1) = 1.26606587775200833559... (OEIS A197036); Abramowitz & Stegun Table 9.8
        // (e^{-x} I0(x), 10 digits): x = 5: 0.1835408126.
        assert!((bessel_i0(0.0) - 1.0).abs() < 1e-16);
        assert!((bessel_i0(1.0) - 1.266_065_877_752_008_3).abs() < 1e-15);
        assert!((bessel_i0(5.0) * (-5.0f64).exp() - 0.1835408126).abs() < 1e-10);
        // x = 10: e^{-10} I0(10) = 0.1278333372 (A&S Table 9.8).
        assert!((bessel_i0(10.0) * (-10.0f64).exp() - 0.1278333372).abs() < 1e-10);
    }

    #[test]
    fn cached_designs_equal_fresh_ones() {
        let spec = DifferentiatorSpec {
            sample_rate_hz: 1234.0,
            ..DifferentiatorSpec::thesis_preprocessing()
        };
        let a = kaiser_differentiator(&spec).unwrap();
        let b = kaiser_differentiator(&spec).unwrap();
        assert_eq!(a, b);
        assert_eq!(a, design_differentiator(&spec).unwrap());
        let lp = LowpassSpec {
            sample_rate_hz: 1234.0,
            ..LowpassSpec::thesis_preprocessing()
        };
        assert_eq!(kaiser_lowpass(&lp).unwrap(), design_lowpass(&lp).unwrap());
        assert_eq!(kaiser_lowpass(&lp).unwrap(), design_lowpass(&lp).unwrap());
    }

    #[test]
    fn kaiser_formulas_reproduce_oppenheim_schafer_example() {
        // O&S Sec. 7.6.1: wp = 0.4 pi, ws = 0.6 pi, delta = 0.001 -> A = 60, beta = 5.653, M = 37.
        assert!((kaiser_beta(60.0) - 5.653).abs() < 5e-4);
        assert_eq!(kaiser_order(60.0, 0.2 * PI), 37);
        assert_eq!(kaiser_beta(20.0), 0.0);
        // 21 <= A <= 50 branch at A = 40: 0.5842 * 19^0.4 + 0.07886 * 19 = 3.3953.
        assert!((kaiser_beta(40.0) - 3.3953).abs() < 1e-4);
    }

    #[test]
    fn kaiser_window_shape() {
        let w = kaiser_window(11, 5.0).unwrap();
        assert_eq!(w[5], 1.0);
        assert!((w[0] - 1.0 / bessel_i0(5.0)).abs() < 1e-15);
        for k in 0..11 {
            assert_eq!(w[k], w[10 - k]);
        }
        assert_eq!(kaiser_window(1, 3.0).unwrap(), vec![1.0]);
        assert!(kaiser_window(0, 3.0).is_err());
        assert!(kaiser_window(5, f64::NAN).is_err());
        // beta = 0 is the rectangular window.
        assert!(kaiser_window(7, 0.0).unwrap().iter().all(|&v| v == 1.0));
    }

    #[test]
    fn refined_max_recovers_a_cosine_peak() {
        // cos sampled 16 points per period, peak between grid points: parabola error ~1e-3 of
        // the curvature term, far below the raw grid's 1 - cos(pi/16) = 0.019.
        let e: Vec<f64> = (0..40)
            .map(|i| (TAU * (i as f64 + 0.5) / 16.0).cos())
            .collect();
        let raw = e.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let refined = refined_max(&e);
        assert!(1.0 - raw > 0.004);
        assert!((refined - 1.0).abs() < 1e-3);
    }
}
