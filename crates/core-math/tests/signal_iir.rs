//! IIR sections: bilinear transform against closed forms and SciPy values, responses and
//! group delays, causal / streaming / zero-phase filtering, and the thesis leaky integrators.
#![allow(clippy::unwrap_used, clippy::expect_used)]
// tests: a panic is a failed check

// Sample indices enter the closed forms (t = k T), so index loops read best here.
#![allow(clippy::needless_range_loop)]

use core_math::Error;
use core_math::rng::RandomStream;
use core_math::signal::{
    AnalogBiquad, AnalogFirstOrder, Biquad, Complex, FiltFiltOptions, LeakyIntegrator, Padding, Sos,
};
use proptest::prelude::*;
use std::f64::consts::{SQRT_2, TAU};

const FS: f64 = 1600.0;

fn noise(n: usize, seed: u64) -> Vec<f64> {
    let mut r = RandomStream::new(seed, 7);
    (0..n).map(|_| r.normal()).collect()
}

fn rel(a: Complex<f64>, b: Complex<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

/// Closed form of the prewarped second-order Butterworth lowpass: $K = \tan(\pi f_c/f_s)$,
/// $b_0 = K^2/(1 + \sqrt2 K + K^2)$, $b_1 = 2 b_0$, $b_2 = b_0$,
/// $a_1 = 2(K^2 - 1)/(\dots)$, $a_2 = (1 - \sqrt2 K + K^2)/(\dots)$.
fn butterworth_closed_form(fc: f64, fs: f64) -> [f64; 5] {
    let k = (std::f64::consts::PI * fc / fs).tan();
    let d = 1.0 + SQRT_2 * k + k * k;
    let b0 = k * k / d;
    [
        b0,
        2.0 * b0,
        b0,
        2.0 * (k * k - 1.0) / d,
        (1.0 - SQRT_2 * k + k * k) / d,
    ]
}

/// Condition number of evaluating $B(e^{j\omega})/A(e^{j\omega})$ from the direct-form
/// coefficients: $\sum|b_k| / |B| + \sum |a_k| / |A|$. Near DC a section whose corner is far
/// below $f_s$ has $B$ and $A$ of size $\omega^2$ made of O(1) coefficients, so relative
/// rounding of the coefficients (and of the sum) is amplified by this factor.
fn condition(s: &Biquad, f_hz: f64, fs: f64) -> f64 {
    let z = Complex::from_polar(1.0, -TAU * f_hz / fs);
    let b = z * z * s.b2 + z * s.b1 + s.b0;
    let a = z * z * s.a2 + z * s.a1 + 1.0;
    (s.b0.abs() + s.b1.abs() + s.b2.abs()) / b.norm() + (1.0 + s.a1.abs() + s.a2.abs()) / a.norm()
}

/// Tolerance for a digital-vs-analogue comparison: the bilinear map and the evaluation take
/// O(10) roundings each, amplified by the condition number.
fn tolerance(s: &Biquad, f_hz: f64, fs: f64) -> f64 {
    1e-13 + 64.0 * f64::EPSILON * condition(s, f_hz, fs)
}

fn coeffs(s: &Biquad) -> [f64; 5] {
    [s.b0, s.b1, s.b2, s.a1, s.a2]
}

#[test]
fn butterworth_lowpass_matches_the_closed_form_and_scipy() {
    for &(fc, fs) in &[(20.0, FS), (100.0, FS), (0.1, 2.0), (0.5, 2.0), (700.0, FS)] {
        let sos = Sos::butterworth2_lowpass(fc, fs).unwrap();
        let got = coeffs(&sos.sections()[0]);
        let want = butterworth_closed_form(fc, fs);
        for (g, w) in got.iter().zip(&want) {
            assert!(
                (g - w).abs() < 1e-14,
                "fc = {fc}, fs = {fs}: {got:?} vs {want:?}"
            );
        }
    }
    // scipy.signal.butter(2, 0.1) (fc = 0.1 x Nyquist), printed to 8 decimals:
    // b = [0.02008337, 0.04016673, 0.02008337], a = [1, -1.56101808, 0.64135154].
    let s = coeffs(&Sos::butterworth2_lowpass(0.1, 2.0).unwrap().sections()[0]);
    let scipy = [0.02008337, 0.04016673, 0.02008337, -1.56101808, 0.64135154];
    for (g, w) in s.iter().zip(&scipy) {
        assert!((g - w).abs() < 1e-8, "{s:?}");
    }
    // scipy.signal.butter(2, 0.5): b = [0.29289322, 0.58578644, 0.29289322], a = [1, 0, 0.17157288].
    let s = coeffs(&Sos::butterworth2_lowpass(0.5, 2.0).unwrap().sections()[0]);
    let scipy = [0.29289322, 0.58578644, 0.29289322, 0.0, 0.17157288];
    for (g, w) in s.iter().zip(&scipy) {
        assert!((g - w).abs() < 1e-8, "{s:?}");
    }
    // scipy.signal.butter(2, 0.1, "high"): b = [0.80059240, -1.60118481, 0.80059240].
    let s = coeffs(&Sos::butterworth2_highpass(0.1, 2.0).unwrap().sections()[0]);
    let scipy = [0.80059240, -1.60118481, 0.80059240, -1.56101808, 0.64135154];
    for (g, w) in s.iter().zip(&scipy) {
        assert!((g - w).abs() < 1e-8, "{s:?}");
    }
    // |H(fc)| = 1/sqrt 2 exactly (prewarping), unit DC gain, zero at Nyquist. The DC gain
    // divides by 1 + a1 + a2 = 0.0060, which amplifies rounding ~170 times: 1e-13.
    let lp = Sos::butterworth2_lowpass(20.0, FS).unwrap();
    assert!((lp.response(20.0).unwrap().norm() - 1.0 / SQRT_2).abs() < 1e-14);
    assert!((lp.dc_gain().unwrap() - 1.0).abs() < 1e-13);
    assert!(lp.response(800.0).unwrap().norm() < 1e-14);
    assert!(lp.is_stable());
}

/// The ISO 2631-1 W_k building blocks (Table A.2 of the standard: f1 = 0.4 Hz, f2 = 100 Hz,
/// f3 = f4 = 12.5 Hz, Q4 = 0.63, f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91), written
/// as general analogue biquads.
fn iso_like_sections() -> Vec<(AnalogBiquad, f64)> {
    let w = |f: f64| TAU * f;
    let (w3, w4, w5, w6) = (w(12.5), w(12.5), w(2.37), w(3.35));
    vec![
        (AnalogBiquad::highpass(0.4, 1.0 / SQRT_2).unwrap(), 0.4),
        (AnalogBiquad::lowpass(100.0, 1.0 / SQRT_2).unwrap(), 100.0),
        // Acceleration-velocity transition (s/w3 + 1) / (s^2/w4^2 + s/(Q4 w4) + 1).
        (
            AnalogBiquad {
                b0: 1.0,
                b1: 1.0 / w3,
                b2: 0.0,
                a0: 1.0,
                a1: 1.0 / (0.63 * w4),
                a2: 1.0 / (w4 * w4),
            },
            12.5,
        ),
        // Upward step (s^2/w5^2 + s/(Q5 w5) + 1) / (s^2/w6^2 + s/(Q6 w6) + 1) * (w5/w6)^2.
        (
            AnalogBiquad {
                b0: (w5 / w6).powi(2),
                b1: (w5 / w6).powi(2) / (0.91 * w5),
                b2: (w5 / w6).powi(2) / (w5 * w5),
                a0: 1.0,
                a1: 1.0 / (0.91 * w6),
                a2: 1.0 / (w6 * w6),
            },
            3.35,
        ),
    ]
}

#[test]
fn prewarped_digital_response_equals_the_analogue_one_at_the_prewarp_frequency() {
    for (a, f0) in iso_like_sections() {
        for &p in &[f0, 1.0, 50.0, 799.0] {
            let s = a.bilinear(FS, Some(p)).unwrap();
            let d = Sos::new(vec![s], 1.0, FS).unwrap();
            let e = rel(d.response(p).unwrap(), a.response(p));
            // Exact by construction; the residue is rounding, amplified by the conditioning
            // of the direct form (up to ~4e5 for the 0.4 Hz high-pass near DC).
            let tol = tolerance(&s, p, FS);
            assert!(
                e < tol,
                "{a:?} prewarped at {p} Hz: relative error {e}, tolerance {tol}"
            );
        }
    }
    let first = [
        AnalogFirstOrder::lowpass(3.0).unwrap(),
        AnalogFirstOrder::highpass(40.0).unwrap(),
    ];
    for a in first {
        for &p in &[3.0, 40.0, 400.0] {
            let s = a.bilinear(FS, Some(p)).unwrap();
            let d = Sos::new(vec![s], 1.0, FS).unwrap();
            assert!(rel(d.response(p).unwrap(), a.response(p)) < tolerance(&s, p, FS));
        }
    }
}

#[test]
fn unwarped_bilinear_maps_frequencies_by_the_tangent_law() {
    // With c = 2 fs, z = e^{j w_d T} maps to s = j (2/T) tan(w_d T / 2): the digital response
    // at f_d is the analogue response at f_a = (fs / pi) tan(pi f_d / fs).
    for (a, _) in iso_like_sections() {
        let s = a.bilinear(FS, None).unwrap();
        let d = Sos::new(vec![s], 1.0, FS).unwrap();
        for &fd in &[0.3, 2.0, 12.5, 100.0, 400.0, 790.0] {
            let fa = FS / std::f64::consts::PI * (std::f64::consts::PI * fd / FS).tan();
            let e = rel(d.response(fd).unwrap(), a.response(fa));
            assert!(e < tolerance(&s, fd, FS), "{a:?} at {fd} Hz: {e}");
        }
        // DC maps to DC, Nyquist to infinity: H(z = -1) = b2 / a2.
        let dc = d.response(0.0).unwrap();
        assert!((dc - Complex::new(a.b0 / a.a0, 0.0)).norm() < 1e-12);
        let ny = d.response(800.0).unwrap();
        assert!((ny - Complex::new(a.b2 / a.a2, 0.0)).norm() < 1e-9 * (1.0 + (a.b2 / a.a2).abs()));
    }
}

/// Direct form I of one biquad, written from the difference equation (an independent check
/// of the DF2T implementation).
fn df1(s: &Biquad, x: &[f64]) -> Vec<f64> {
    let (mut x1, mut x2, mut y1, mut y2) = (0.0, 0.0, 0.0, 0.0);
    x.iter()
        .map(|&v| {
            let y = s.b0 * v + s.b1 * x1 + s.b2 * x2 - s.a1 * y1 - s.a2 * y2;
            (x2, x1, y2, y1) = (x1, v, y1, y);
            y
        })
        .collect()
}

fn iso_cascade() -> Sos {
    let sections = iso_like_sections()
        .iter()
        .map(|(a, f0)| a.bilinear(FS, Some(*f0)).unwrap())
        .collect();
    Sos::new(sections, 1.0, FS).unwrap()
}

#[test]
fn cascade_filter_matches_the_difference_equations() {
    let sos = iso_cascade();
    assert!(sos.is_stable());
    let x = noise(5000, 1);
    let y = sos.filter(&x).unwrap();
    let mut r = x.clone();
    for s in sos.sections() {
        r = df1(s, &r);
    }
    let scale = r.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    for (a, b) in y.iter().zip(&r) {
        // DF1 and DF2T round differently; the 0.4 Hz section has poles at radius 0.9989, which
        // amplifies rounding by ~1/(1 - r) ~ 1e3: 1e-11 of the output scale.
        assert!((a - b).abs() < 1e-11 * scale, "{a} vs {b}");
    }
    // The response is the DFT of the impulse response (truncated where it has decayed below
    // 1e-16: the slowest pole decays as 0.9989^n, 60,000 samples).
    let mut imp = vec![0.0; 60_000];
    imp[0] = 1.0;
    let h = sos.filter(&imp).unwrap();
    for &f in &[0.5, 5.0, 30.0, 200.0] {
        let w = TAU * f / FS;
        let dft: Complex<f64> = h
            .iter()
            .enumerate()
            .map(|(k, &v)| Complex::from_polar(v, -w * k as f64))
            .sum();
        assert!(rel(dft, sos.response(f).unwrap()) < 1e-9, "{f} Hz");
    }
}

#[test]
fn group_delay_matches_the_derivative_of_the_unwrapped_phase() {
    let sos = iso_cascade();
    let lp = Sos::butterworth2_lowpass(50.0, FS).unwrap();
    for s in [&sos, &lp] {
        for &f in &[0.2, 1.0, 5.0, 12.5, 50.0, 300.0] {
            // Central difference of arg H with h = 1e-3 Hz; phases differ by << pi so no
            // unwrapping is needed. Truncation error h^2 tau''' / 6: below 1e-5 samples here.
            let h = 1e-3;
            let dphi = (s.response(f + h).unwrap() / s.response(f - h).unwrap()).arg();
            let tau = -dphi / (TAU * 2.0 * h / FS);
            let got = s.group_delay_samples(f).unwrap();
            assert!(
                (got - tau).abs() < 1e-4 * (1.0 + tau.abs()),
                "{f} Hz: {got} vs {tau}"
            );
        }
    }
    // The Butterworth lowpass has a double zero at Nyquist: (1 + z^-1)^2 has a constant
    // delay of 1 sample, so the value there is the limit from below.
    let ny = lp.group_delay_samples(800.0).unwrap();
    let below = lp.group_delay_samples(799.0).unwrap();
    assert!((ny - below).abs() < 1e-3, "{ny} vs {below}");
    // Second-order Butterworth at DC: tau(0) = sqrt 2 / w_c in the analogue prototype; the
    // digital value is close for fc << fs: 1600 sqrt2 / (2 pi 50) = 7.2 samples.
    let dc = lp.group_delay_samples(0.0).unwrap();
    assert!((dc - FS * SQRT_2 / (TAU * 50.0)).abs() < 0.05, "{dc}");
}

#[test]
fn streaming_equals_slice_and_steady_state_removes_the_transient() {
    let sos = iso_cascade();
    let x = noise(4000, 2);
    let y = sos.filter(&x).unwrap();
    let mut s = sos.stream();
    let ys: Vec<f64> = x.iter().map(|&v| s.process(v).unwrap()).collect();
    assert_eq!(ys, y); // the same DF2T arithmetic in the same order: bit-identical
    let mut s = sos.stream();
    let mut yb = vec![0.0; x.len()];
    s.process_slice(&x[..123], &mut yb[..123]).unwrap();
    s.process_slice(&x[123..], &mut yb[123..]).unwrap();
    assert_eq!(yb, y);

    // A lowpass started in steady state gives dc_gain * x0 from the first sample (unit DC
    // gain; the steady state divides by 1 + a1 + a2 = 0.006 for the 20 Hz section, which
    // amplifies rounding ~500 times: 1e-12 on an output of 3).
    let lp = Sos::butterworth2_lowpass(20.0, FS)
        .unwrap()
        .then(&Sos::butterworth2_lowpass(80.0, FS).unwrap())
        .unwrap();
    let mut s = lp.stream();
    s.set_steady_state(3.0).unwrap();
    for _ in 0..50 {
        assert!((s.process(3.0).unwrap() - 3.0).abs() < 1e-12);
    }
    // From rest there is a transient.
    s.reset();
    assert!((s.process(3.0).unwrap() - 3.0).abs() > 1.0);
}

#[test]
fn filtfilt_has_zero_phase_and_squared_magnitude() {
    let lp = Sos::butterworth2_lowpass(50.0, FS)
        .unwrap()
        .then(&Sos::butterworth2_lowpass(50.0, FS).unwrap())
        .unwrap();
    assert_eq!(lp.default_padlen(), 15); // SciPy: 3 * (2 * 2 + 1)
    let t = 1.0 / FS;
    for &f in &[5.0, 50.0, 70.0] {
        let x: Vec<f64> = (0..8000)
            .map(|k| (TAU * f * k as f64 * t + 0.4).sin())
            .collect();
        let y = lp.filtfilt(&x).unwrap();
        let g2 = lp.response(f).unwrap().norm_sqr();
        // The slowest pole (radius exp(-0.707 * 2 pi 50 / 1600) = 0.87) has decayed by
        // 1e-20 after 400 samples: the interior is the steady state |H|^2 x with no shift.
        for k in 400..x.len() - 400 {
            assert!(
                (y[k] - g2 * x[k]).abs() < 1e-12,
                "{f} Hz sample {k}: {} vs {}",
                y[k],
                g2 * x[k]
            );
        }
    }
    // 50 Hz is the -3 dB point of each section: |H|^2 = (1/2)^2.
    assert!((lp.response(50.0).unwrap().norm_sqr() - 0.25).abs() < 1e-14);
    // A constant passes unchanged everywhere (odd padding, steady-state starts).
    let yc = lp.filtfilt(&[2.0; 100]).unwrap();
    assert!(yc.iter().all(|v| (v - 2.0).abs() < 1e-13), "{yc:?}");
    // Explicit options: constant padding of 200 samples gives the same interior.
    let x = noise(3000, 5);
    let a = lp.filtfilt(&x).unwrap();
    let b = lp
        .filtfilt_with(
            &x,
            FiltFiltOptions {
                padding: Padding::Constant,
                padlen: Some(200),
            },
        )
        .unwrap();
    for k in 400..x.len() - 400 {
        assert!((a[k] - b[k]).abs() < 1e-12);
    }
    assert!((a[0] - b[0]).abs() > 1e-9);
}

#[test]
fn leaky_integrator_is_the_erratum_7_recursion() {
    // y[n] = T x[n] + 0.99 y[n-1] (thesis eq. 3.3.1 with T written in).
    let li = LeakyIntegrator::thesis(FS).unwrap();
    let t = 1.0 / FS;
    let x = noise(3000, 3);
    let y = li.single().filter(&x).unwrap();
    let mut prev = 0.0;
    for (k, (&xi, &yi)) in x.iter().zip(&y).enumerate() {
        let want = t * xi + 0.99 * prev;
        assert!(
            (yi - want).abs() <= 1e-15 * (1.0 + want.abs()),
            "sample {k}"
        );
        prev = want;
    }
    // H2 is H1 applied twice.
    let y2 = li.double().filter(&x).unwrap();
    let yy = li.single().filter(&y).unwrap();
    for (a, b) in y2.iter().zip(&yy) {
        assert!((a - b).abs() < 1e-18);
    }
}

#[test]
fn leaky_integrator_of_a_constant_settles_at_t_over_one_minus_099() {
    let li = LeakyIntegrator::thesis(FS).unwrap();
    let t = 1.0 / FS;
    let x = vec![3.0; 8000];
    let y = li.single().filter(&x).unwrap();
    // Steady state 3 T / (1 - 0.99) = 300 T; the transient 0.99^8000 = 1e-35 is gone.
    assert!((y[7999] - 300.0 * t).abs() < 1e-12 * 300.0 * t);
    assert!((li.dc_gain() - 100.0 * t).abs() < 1e-15);
    // Double: (100 T)^2 * 3; the transient of the double pole, n 0.99^n, is 1e-31.
    let y2 = li.double().filter(&x).unwrap();
    assert!((y2[7999] - 3.0 * (100.0 * t).powi(2)).abs() < 1e-12 * 3.0 * (100.0 * t).powi(2));
    // Delay and phase at DC: 99 samples and 0 (H2: 198).
    assert!((li.dc_group_delay_samples() - 99.0).abs() < 1e-12);
    assert!((li.single().group_delay_samples(0.0).unwrap() - 99.0).abs() < 1e-9);
    assert!((li.double().group_delay_samples(0.0).unwrap() - 198.0).abs() < 1e-9);
    assert_eq!(li.single().response(0.0).unwrap().im, 0.0);
    // Time constant -T / ln 0.99 = 99.4992 T.
    assert!((li.time_constant_s().unwrap() / t - 99.499_162_47).abs() < 1e-6);
}

#[test]
fn leaky_integrator_of_an_in_band_sine_approximates_the_integral() {
    let li = LeakyIntegrator::thesis(FS).unwrap().single();
    let t = 1.0 / FS;
    for &(f, stated) in &[(10.0, 0.268), (20.0, 0.167)] {
        let w = TAU * f;
        let x: Vec<f64> = (0..12_000).map(|k| (w * k as f64 * t).cos()).collect();
        let y = li.filter(&x).unwrap();
        // Closed form of H1 at w T, by hand: T / (1 - 0.99 cos wT + j 0.99 sin wT).
        let th = w * t;
        let h1 = Complex::new(t, 0.0) / Complex::new(1.0 - 0.99 * th.cos(), 0.99 * th.sin());
        // The integral of cos(w t) is sin(w t) / w, i.e. 1/(j w) applied to the phasor.
        let ideal = Complex::new(0.0, -1.0 / w);
        let bound = (h1 - ideal).norm(); // amplitude of (output - integral) in steady state
        assert!(
            bound * w < stated,
            "{f} Hz: relative deviation {}",
            bound * w
        );
        let mut worst = 0.0_f64;
        // After 6000 samples the start-up transient 0.99^n is below 1e-26.
        for k in 6000..x.len() {
            let tk = k as f64 * t;
            // Output equals the closed-form steady state of H1 ...
            let steady = (h1 * Complex::from_polar(1.0, w * tk)).re;
            assert!((y[k] - steady).abs() < 1e-12, "{f} Hz sample {k}");
            // ... and differs from the integral by at most |H1 - 1/(jw)|.
            let integral = (w * tk).sin() / w;
            worst = worst.max((y[k] - integral).abs());
        }
        assert!(worst <= bound * (1.0 + 1e-9), "{f} Hz: {worst} vs {bound}");
        assert!(worst >= bound * 0.999); // the bound is attained (16 samples per period... and more)
    }
}

#[test]
fn invalid_parameters_and_inputs_are_errors() {
    let a = AnalogBiquad::lowpass(20.0, 0.7).unwrap();
    for p in [0.0, -1.0, 800.0, 900.0, f64::NAN] {
        assert!(a.bilinear(FS, Some(p)).is_err(), "prewarp {p}");
    }
    for fs in [0.0, -FS, f64::NAN] {
        assert!(a.bilinear(fs, None).is_err(), "fs {fs}");
    }
    assert!(AnalogBiquad::lowpass(0.0, 0.7).is_err());
    assert!(AnalogBiquad::highpass(10.0, -0.7).is_err());
    assert!(AnalogFirstOrder::lowpass(f64::NAN).is_err());
    let zero = AnalogBiquad {
        b0: 1.0,
        b1: 0.0,
        b2: 0.0,
        a0: 0.0,
        a1: 0.0,
        a2: 0.0,
    };
    assert!(zero.bilinear(FS, None).is_err());
    let nan = AnalogBiquad { b1: f64::NAN, ..a };
    assert!(matches!(
        nan.bilinear(FS, None),
        Err(Error::NonFinite { index: 1, .. })
    ));
    // A pole at s = 2 fs maps to z = infinity: denominator s - 2 fs.
    let rhp = AnalogFirstOrder {
        b0: 1.0,
        b1: 0.0,
        a0: -2.0 * FS,
        a1: 1.0,
    };
    assert!(rhp.bilinear(FS, None).is_err());
    assert!(Biquad::new([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]).is_err());
    assert!(Biquad::new([1.0, f64::INFINITY, 0.0], [1.0, 0.0, 0.0]).is_err());
    assert!(Sos::new(vec![], f64::NAN, FS).is_err());
    assert!(Sos::new(vec![], 1.0, 0.0).is_err());
    let lp = Sos::butterworth2_lowpass(20.0, FS).unwrap();
    assert!(
        lp.then(&Sos::butterworth2_lowpass(20.0, 1000.0).unwrap())
            .is_err()
    );
    let mut x = vec![0.0; 50];
    x[17] = f64::NEG_INFINITY;
    assert!(matches!(
        lp.filter(&x),
        Err(Error::NonFinite { index: 17, .. })
    ));
    assert!(matches!(
        lp.filtfilt(&x),
        Err(Error::NonFinite { index: 17, .. })
    ));
    assert!(lp.response(f64::NAN).is_err());
    assert!(lp.group_delay_samples(f64::INFINITY).is_err());
    // filtfilt needs more samples than padlen (9 for one section) with reflection padding.
    assert_eq!(lp.default_padlen(), 9);
    assert!(lp.filtfilt(&[1.0; 9]).is_err());
    assert!(lp.filtfilt(&[1.0; 10]).is_ok());
    // A pole at z = 1 has no steady state.
    let integ = Sos::new(
        vec![Biquad::new([1.0, 0.0, 0.0], [1.0, -1.0, 0.0]).unwrap()],
        1.0,
        FS,
    )
    .unwrap();
    assert!(integ.steady_state(1.0).is_err());
    assert!(integ.filtfilt(&[1.0; 20]).is_err());
    let mut s = integ.stream();
    s.process(1.0).unwrap();
    assert!(s.set_steady_state(1.0).is_err());
    assert_eq!(s.state()[0], [1.0, 0.0]); // unchanged by the failed call
    assert!(matches!(
        s.process(f64::NAN),
        Err(Error::NonFinite { index: 1, .. })
    ));
    assert_eq!(s.state()[0], [1.0, 0.0]);
    let mut y = [0.0; 2];
    assert!(matches!(
        s.process_slice(&[1.0], &mut y),
        Err(Error::DimensionMismatch { .. })
    ));
    // Leaky integrators.
    for a in [-1.0, 1.0, 1.5, f64::NAN] {
        assert!(LeakyIntegrator::new(a, 1.0 / FS).is_err(), "a = {a}");
    }
    assert!(LeakyIntegrator::new(-0.99, 0.0).is_err());
    assert!(LeakyIntegrator::thesis(-FS).is_err());
}

fn stable_biquad() -> impl Strategy<Value = Biquad> {
    // Poles r e^{+-j th} with r < 0.95, arbitrary numerator.
    (
        0.0..0.95f64,
        0.0..3.1f64,
        -1.0..1.0f64,
        -1.0..1.0f64,
        -1.0..1.0f64,
    )
        .prop_map(|(r, th, b0, b1, b2)| Biquad {
            b0,
            b1,
            b2,
            a1: -2.0 * r * th.cos(),
            a2: r * r,
        })
}

proptest! {
    #[test]
    fn sos_filter_is_linear_and_time_invariant(
        secs in prop::collection::vec(stable_biquad(), 1..4),
        x in prop::collection::vec(-10.0..10.0f64, 1..100),
        a in -3.0..3.0f64,
        shift in 0usize..20,
        seed in 0u64..1000,
    ) {
        let sos = Sos::new(secs, 0.7, FS).unwrap();
        let z = noise(x.len(), seed);
        let mix: Vec<f64> = x.iter().zip(&z).map(|(u, v)| a * u + v).collect();
        let (yx, yz, ym) = (sos.filter(&x).unwrap(), sos.filter(&z).unwrap(), sos.filter(&mix).unwrap());
        let scale = 1.0 + yx.iter().chain(&yz).fold(0.0_f64, |m, v| m.max(v.abs()));
        for i in 0..x.len() {
            prop_assert!((ym[i] - (a * yx[i] + yz[i])).abs() < 1e-10 * scale);
        }
        let mut delayed = vec![0.0; shift];
        delayed.extend_from_slice(&x);
        let yd = sos.filter(&delayed).unwrap();
        for i in 0..x.len() {
            prop_assert!((yd[i + shift] - yx[i]).abs() < 1e-12 * scale);
        }
    }

    #[test]
    fn streaming_in_any_blocks_equals_the_slice(
        secs in prop::collection::vec(stable_biquad(), 1..4),
        x in prop::collection::vec(-10.0..10.0f64, 2..100),
        cut in 0.0..1.0f64,
    ) {
        let sos = Sos::new(secs, 1.3, FS).unwrap();
        let y = sos.filter(&x).unwrap();
        let k = ((x.len() as f64) * cut) as usize;
        let mut s = sos.stream();
        let mut yb = vec![0.0; x.len()];
        s.process_slice(&x[..k], &mut yb[..k]).unwrap();
        for i in k..x.len() {
            yb[i] = s.process(x[i]).unwrap();
        }
        prop_assert_eq!(yb, y);
    }

    #[test]
    fn sos_filtfilt_is_linear(
        secs in prop::collection::vec(stable_biquad(), 1..3),
        x in prop::collection::vec(-10.0..10.0f64, 30..100),
        a in -3.0..3.0f64,
        seed in 0u64..1000,
    ) {
        // Steady-state starts scaled by the first sample and odd padding are both linear.
        let mut secs = secs;
        for s in &mut secs {
            // Keep DC gains moderate so that zi stays well scaled.
            s.b0 += 1.5;
        }
        let sos = Sos::new(secs, 1.0, FS).unwrap();
        let z = noise(x.len(), seed);
        let mix: Vec<f64> = x.iter().zip(&z).map(|(u, v)| a * u + v).collect();
        let (fx, fz, fm) = (sos.filtfilt(&x).unwrap(), sos.filtfilt(&z).unwrap(), sos.filtfilt(&mix).unwrap());
        let scale = 1.0 + fx.iter().chain(&fz).fold(0.0_f64, |m, v| m.max(v.abs()));
        for i in 0..x.len() {
            prop_assert!((fm[i] - (a * fx[i] + fz[i])).abs() < 1e-9 * scale);
        }
    }
}
