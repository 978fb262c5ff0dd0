//! FIR design and application: the designed filters' responses against their specifications
//! (checked here by an independent direct evaluation), the differentiator against closed
//! forms, and the causal / aligned / zero-phase / streaming paths against each other.
#![allow(clippy::unwrap_used, clippy::expect_used)]
// tests: a panic is a failed check

// Sample indices enter the closed forms (t = k T), so index loops read best here.
#![allow(clippy::needless_range_loop)]

use core_math::Error;
use core_math::rng::RandomStream;
use core_math::signal::design::{self, MAX_TAPS};
use core_math::signal::{
    Complex, DifferentiatorSpec, FiltFiltOptions, Fir, LowpassSpec, Padding, Symmetry,
};
use proptest::prelude::*;
use std::f64::consts::TAU;

const FS: f64 = 1600.0;

/// $H(e^{j\omega}) = \sum_k h_k e^{-j\omega k}$ summed term by term with `from_polar` (a
/// different code path from the library's phasor recurrence).
fn direct_response(taps: &[f64], f_hz: f64) -> Complex<f64> {
    let w = TAU * f_hz / FS;
    taps.iter()
        .enumerate()
        .map(|(k, &h)| Complex::from_polar(h, -w * k as f64))
        .sum()
}

fn noise(n: usize, seed: u64) -> Vec<f64> {
    let mut r = RandomStream::new(seed, 0);
    (0..n).map(|_| r.normal()).collect()
}

#[test]
fn thesis_lowpass_meets_its_spec_on_an_independent_dense_grid() {
    let spec = LowpassSpec::thesis_preprocessing();
    let d = design::kaiser_lowpass(&spec).unwrap();
    let h = d.fir.taps();
    // Kaiser's estimate: A = 60 dB (delta = 1e-3 < 1 - 10^{-0.1/20}), dw = 2 pi 20 / 1600,
    // M = ceil(52 / (2.285 dw)) = 290, N = 291; beta = 0.1102 (60 - 8.7) = 5.65326. The first
    // design already meets the spec.
    assert_eq!(d.fir.len(), 291);
    assert!((d.beta - 5.65326).abs() < 1e-12);
    assert!(d.report.meets_spec);
    assert_eq!(d.fir.symmetry(), Symmetry::Symmetric);
    assert_eq!(d.fir.delay_samples(), Some(145));

    // 32,001 points over [0, 800] Hz: 80 per 2 pi / N, five times the design check's density.
    let mut worst_pass = 0.0_f64;
    let mut worst_stop = 0.0_f64;
    for i in 0..=32_000 {
        let f = 800.0 * i as f64 / 32_000.0;
        let hf = direct_response(h, f);
        // Exactly linear phase: H e^{j w D} is real (rounding of a 291-term sum: 1e-13).
        let zero_phase = hf * Complex::from_polar(1.0, TAU * f / FS * 145.0);
        assert!(
            zero_phase.im.abs() < 1e-13,
            "imaginary part {} at {f} Hz",
            zero_phase.im
        );
        if f <= spec.pass_edge_hz {
            worst_pass = worst_pass.max((20.0 * hf.norm().log10()).abs());
        } else if f >= spec.stop_edge_hz {
            worst_stop = worst_stop.max(hf.norm());
        }
    }
    let atten = -20.0 * worst_stop.log10();
    assert!(
        worst_pass <= spec.passband_ripple_db,
        "ripple {worst_pass} dB"
    );
    assert!(
        atten >= spec.stopband_attenuation_db,
        "attenuation {atten} dB"
    );
    // The design's refined figures are not optimistic: a denser grid finds no worse value
    // (beyond the parabola's 1e-3 relative error on the ripple and 0.01 dB on the attenuation).
    assert!(worst_pass <= d.report.passband_ripple_db * (1.0 + 1e-3));
    assert!(atten >= d.report.stopband_attenuation_db - 0.01);
    // Unit DC gain by construction.
    assert!((h.iter().sum::<f64>() - 1.0).abs() < 1e-14);
}

#[test]
fn other_lowpass_specs_meet_their_spec() {
    // (pass, stop, ripple dB, attenuation dB): a wide transition, a narrow one at high
    // attenuation, a loose one in the 21-50 dB beta branch, a tight-ripple one.
    let cases = [
        (160.0, 240.0, 0.1, 60.0),
        (100.0, 110.0, 0.01, 80.0),
        (20.0, 40.0, 1.0, 30.0),
        (20.0, 40.0, 0.001, 100.0),
        (5.0, 7.0, 0.05, 50.0),
    ];
    for (fp, fstop, rp, a) in cases {
        let spec = LowpassSpec {
            pass_edge_hz: fp,
            stop_edge_hz: fstop,
            sample_rate_hz: FS,
            passband_ripple_db: rp,
            stopband_attenuation_db: a,
        };
        let d = design::kaiser_lowpass(&spec).unwrap();
        assert!(d.report.meets_spec, "{spec:?}: {:?}", d.report);
        assert_eq!(d.fir.len() % 2, 1);
        // Independent check on 8001 points.
        for i in 0..=8000 {
            let f = 800.0 * i as f64 / 8000.0;
            let g = direct_response(d.fir.taps(), f).norm();
            if f <= fp {
                assert!((20.0 * g.log10()).abs() <= rp, "{spec:?} at {f} Hz: {g}");
            } else if f >= fstop {
                assert!(-20.0 * g.log10() >= a, "{spec:?} at {f} Hz: {g}");
            }
        }
    }
}

#[test]
fn thesis_differentiator_response_is_j_omega_in_band_and_zero_above() {
    let spec = DifferentiatorSpec::thesis_preprocessing();
    let d = design::kaiser_differentiator(&spec).unwrap();
    assert!(d.report.meets_spec, "{:?}", d.report);
    assert_eq!(d.fir.symmetry(), Symmetry::Antisymmetric);
    let n = d.fir.len();
    let delay = d.fir.delay_samples().unwrap();
    assert_eq!(delay, (n - 1) / 2);
    assert_eq!(d.fir.taps()[delay], 0.0);
    let gain_pass_edge = TAU * spec.pass_edge_hz;
    for i in 1..=16_000 {
        let f = 800.0 * i as f64 / 16_000.0;
        let hf = direct_response(d.fir.taps(), f)
            * Complex::from_polar(1.0, TAU * f / FS * delay as f64);
        // Type III: after removing the delay the response is purely imaginary.
        assert!(
            hf.re.abs() < 1e-9 * gain_pass_edge,
            "real part {} at {f} Hz",
            hf.re
        );
        if f <= spec.pass_edge_hz {
            let rel = (hf.im - TAU * f).abs() / (TAU * f);
            assert!(
                rel <= spec.passband_relative_error,
                "relative error {rel} at {f} Hz"
            );
        } else if f >= spec.stop_edge_hz {
            assert!(
                hf.norm() <= 1e-3 * gain_pass_edge,
                "stopband gain {} at {f} Hz",
                hf.norm()
            );
        }
    }
}

#[test]
fn differentiator_of_in_band_sines_matches_the_closed_form_after_the_delay() {
    let spec = DifferentiatorSpec::thesis_preprocessing();
    let d = design::kaiser_differentiator(&spec).unwrap();
    let delay = d.fir.delay_samples().unwrap();
    let t = 1.0 / FS;
    for &f in &[0.5, 3.0, 12.5, 19.0] {
        let (amp, phase) = (2.0, 0.3);
        let x: Vec<f64> = (0..6000)
            .map(|k| amp * (TAU * f * k as f64 * t + phase).sin())
            .collect();
        let y = d.fir.filter(&x).unwrap();
        let w = TAU * f;
        // Linear phase makes the error a pure amplitude error, at most eps * amp * w
        // (eps = spec.passband_relative_error = 1e-3), plus rounding.
        let bound = spec.passband_relative_error * amp * w + 1e-9;
        for k in d.fir.len()..x.len() {
            let ideal = amp * w * (w * (k - delay) as f64 * t + phase).cos();
            assert!(
                (y[k] - ideal).abs() <= bound,
                "{f} Hz, sample {k}: {} vs {ideal}",
                y[k]
            );
        }
        // The aligned output is the derivative at the same instant (interior samples, where
        // the padding is not reached).
        let ya = d.fir.filter_aligned(&x, Padding::Odd).unwrap();
        for k in delay..x.len() - delay {
            let ideal = amp * w * (w * k as f64 * t + phase).cos();
            assert!((ya[k] - ideal).abs() <= bound, "{f} Hz aligned, sample {k}");
        }
    }
}

#[test]
fn differentiator_is_exact_on_quadratics_and_lines() {
    // The taps are antisymmetric with unit slope at DC (sum_m m h[m] = -fs), so for
    // x = c0 + c1 t + c2 t^2 the causal output is exactly c1 + 2 c2 (t - D T).
    let d = design::kaiser_differentiator(&DifferentiatorSpec::thesis_preprocessing()).unwrap();
    let delay = d.fir.delay_samples().unwrap();
    let t = 1.0 / FS;
    let (c0, c1, c2) = (0.7, -1.3, 2.1);
    let x: Vec<f64> = (0..4000)
        .map(|k| {
            let tk = k as f64 * t;
            c0 + c1 * tk + c2 * tk * tk
        })
        .collect();
    let y = d.fir.filter(&x).unwrap();
    // Rounding: a sum of 339 products of taps up to ~fs/2 with |x| up to ~12; cancellation
    // leaves ~1e-10 absolute on an output of order 1-10.
    for k in d.fir.len()..x.len() {
        let ideal = c1 + 2.0 * c2 * (k - delay) as f64 * t;
        assert!(
            (y[k] - ideal).abs() < 1e-9,
            "sample {k}: {} vs {ideal}",
            y[k]
        );
    }
    // A line, aligned with odd padding (which continues a line exactly): the slope everywhere,
    // edges included.
    let line: Vec<f64> = (0..1000).map(|k| 0.4 - 3.0 * k as f64 * t).collect();
    let ya = d.fir.filter_aligned(&line, Padding::Odd).unwrap();
    for (k, v) in ya.iter().enumerate() {
        assert!((v + 3.0).abs() < 1e-9, "sample {k}: {v}");
    }
}

#[test]
fn lowpass_aligned_passes_a_line_exactly_edges_included() {
    // Symmetric taps with unit DC gain pass c0 + c1 t unchanged after the delay; odd
    // reflection extends the line, so the aligned output equals the input everywhere.
    let lp = design::kaiser_lowpass(&LowpassSpec::thesis_preprocessing())
        .unwrap()
        .fir;
    let x: Vec<f64> = (0..2000).map(|k| 1.5 + 0.01 * k as f64).collect();
    let y = lp.filter_aligned(&x, Padding::Odd).unwrap();
    for (k, (a, b)) in x.iter().zip(&y).enumerate() {
        assert!((a - b).abs() < 1e-11, "sample {k}: {a} vs {b}");
    }
    // Constant padding does not continue the slope: the first output is raised by
    // 0.01 * sum_{m=1}^{D} m h[D + m] (the padding exceeds the line by 0.01 m at offset -m).
    let yc = lp.filter_aligned(&x, Padding::Constant).unwrap();
    let d = lp.delay_samples().unwrap();
    let bias: f64 = (1..=d).map(|m| 0.01 * m as f64 * lp.taps()[d + m]).sum();
    assert!(bias > 0.01);
    assert!(
        (yc[0] - x[0] - bias).abs() < 1e-11,
        "{} vs {}",
        yc[0] - x[0],
        bias
    );
}

#[test]
fn causal_filter_equals_the_convolution_sum() {
    let taps: Vec<f64> = noise(37, 1);
    let fir = Fir::new(taps.clone(), FS).unwrap();
    let x = noise(500, 2);
    let y = fir.filter(&x).unwrap();
    for n in 0..x.len() {
        let mut s = 0.0;
        for (k, h) in taps.iter().enumerate() {
            if n >= k {
                s += h * x[n - k];
            }
        }
        // 37 products of O(1) numbers summed in a different order: 1e-13.
        assert!((y[n] - s).abs() < 1e-13, "n = {n}");
    }
}

#[test]
fn streaming_equals_slice_and_aligned_is_the_shifted_causal_output() {
    let lp = design::kaiser_lowpass(&LowpassSpec::thesis_preprocessing())
        .unwrap()
        .fir;
    let x = noise(3000, 3);
    let y = lp.filter(&x).unwrap();
    // One sample at a time, then in uneven blocks. The slice method sums each output over the
    // taps in order, the stream with eight partial sums: the same products, added in another
    // order, so they agree to the summation bound 2 N eps sum|h| max|x| (Higham, Accuracy and
    // Stability of Numerical Algorithms, Sec. 4.2), below 1e-12 here.
    let tol = 2.0
        * lp.len() as f64
        * f64::EPSILON
        * lp.taps().iter().map(|h| h.abs()).sum::<f64>()
        * x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(u, v)| (u - v).abs() <= tol);
    let mut s = lp.stream();
    let ys: Vec<f64> = x.iter().map(|&v| s.process(v).unwrap()).collect();
    assert!(close(&ys, &y));
    let mut s = lp.stream();
    let mut yb = vec![0.0; x.len()];
    let (a, rest) = x.split_at(1000);
    let (b, c) = rest.split_at(7);
    s.process_slice(a, &mut yb[..1000]).unwrap();
    s.process_slice(b, &mut yb[1000..1007]).unwrap();
    s.process_slice(c, &mut yb[1007..]).unwrap();
    assert!(close(&yb, &y));
    assert_eq!(yb, ys); // the stream is the same arithmetic in any block sizes
    // Aligned = causal advanced by D wherever the padding is not involved.
    let d = lp.delay_samples().unwrap();
    let ya = lp.filter_aligned(&x, Padding::Odd).unwrap();
    for n in d..x.len() - d {
        assert!((ya[n] - y[n + d]).abs() <= tol, "n = {n}");
    }
}

#[test]
fn primed_stream_has_no_transient_for_a_constant() {
    let lp = design::kaiser_lowpass(&LowpassSpec::thesis_preprocessing())
        .unwrap()
        .fir;
    let mut s = lp.stream();
    s.prime(2.5).unwrap();
    for _ in 0..10 {
        // Unit DC gain: 2.5 out from the first sample (rounding of a 291-term sum).
        assert!((s.process(2.5).unwrap() - 2.5).abs() < 1e-13);
    }
    s.reset();
    assert_eq!(s.process(1.0).unwrap(), lp.taps()[0]);
}

#[test]
fn filtfilt_has_zero_phase_and_squared_magnitude() {
    let lp = design::kaiser_lowpass(&LowpassSpec::thesis_preprocessing())
        .unwrap()
        .fir;
    let n = lp.len();
    let t = 1.0 / FS;
    // 5 Hz (passband), 30 Hz (transition, |H| about 0.5), 33 Hz.
    for &f in &[5.0, 30.0, 33.0] {
        let x: Vec<f64> = (0..8000)
            .map(|k| (TAU * f * k as f64 * t + 0.2).sin())
            .collect();
        let y = lp.filtfilt(&x).unwrap();
        let g2 = direct_response(lp.taps(), f).norm_sqr();
        // Away from the ends by N - 1 samples each pass reads only true samples, so the output
        // is the steady state |H|^2 x exactly, with no shift (rounding: 1e-12).
        for k in 2 * n..x.len() - 2 * n {
            assert!(
                (y[k] - g2 * x[k]).abs() < 1e-12,
                "{f} Hz sample {k}: {} vs {}",
                y[k],
                g2 * x[k]
            );
        }
    }
    // A constant comes out unchanged everywhere (odd padding and steady-state starts).
    let c = vec![-1.25; 2000];
    let yc = lp.filtfilt(&c).unwrap();
    assert!(yc.iter().all(|v| (v + 1.25).abs() < 1e-12));
    // Padding choices and explicit pad length are honoured; a zero-padded run differs at the
    // edges but not in the interior.
    let x = noise(3000, 4);
    let y_odd = lp.filtfilt(&x).unwrap();
    let y_zero = lp
        .filtfilt_with(
            &x,
            FiltFiltOptions {
                padding: Padding::Zero,
                padlen: Some(10),
            },
        )
        .unwrap();
    assert!((y_odd[0] - y_zero[0]).abs() > 1e-6);
    for k in 2 * n..x.len() - 2 * n {
        assert!((y_odd[k] - y_zero[k]).abs() < 1e-12);
    }
}

#[test]
fn invalid_specs_and_inputs_are_errors() {
    let ok = LowpassSpec::thesis_preprocessing();
    let bad = [
        LowpassSpec {
            pass_edge_hz: 40.0,
            ..ok
        }, // fp >= fstop
        LowpassSpec {
            pass_edge_hz: 50.0,
            ..ok
        }, // fp > fstop
        LowpassSpec {
            stop_edge_hz: 800.0,
            ..ok
        }, // at Nyquist
        LowpassSpec {
            stop_edge_hz: 900.0,
            ..ok
        }, // above Nyquist
        LowpassSpec {
            sample_rate_hz: 0.0,
            ..ok
        }, // non-positive rate
        LowpassSpec {
            sample_rate_hz: -1600.0,
            ..ok
        },
        LowpassSpec {
            pass_edge_hz: 0.0,
            ..ok
        }, // pass edge at DC
        LowpassSpec {
            pass_edge_hz: f64::NAN,
            ..ok
        }, // NaN
        LowpassSpec {
            stop_edge_hz: f64::INFINITY,
            ..ok
        },
        LowpassSpec {
            passband_ripple_db: 0.0,
            ..ok
        }, // no ripple allowed
        LowpassSpec {
            stopband_attenuation_db: -3.0,
            ..ok
        },
    ];
    for s in bad {
        assert!(design::kaiser_lowpass(&s).is_err(), "{s:?}");
    }
    // A transition too narrow for MAX_TAPS.
    let narrow = LowpassSpec {
        pass_edge_hz: 20.0,
        stop_edge_hz: 20.05,
        ..ok
    };
    let e = design::kaiser_lowpass(&narrow).unwrap_err();
    assert!(
        matches!(e, Error::InvalidInput(ref m) if m.contains(&MAX_TAPS.to_string())),
        "{e}"
    );

    let dok = DifferentiatorSpec::thesis_preprocessing();
    for s in [
        DifferentiatorSpec {
            pass_edge_hz: 40.0,
            ..dok
        },
        DifferentiatorSpec {
            stop_edge_hz: 801.0,
            ..dok
        },
        DifferentiatorSpec {
            sample_rate_hz: f64::NAN,
            ..dok
        },
        DifferentiatorSpec {
            passband_relative_error: 0.0,
            ..dok
        },
        DifferentiatorSpec {
            passband_relative_error: 1.5,
            ..dok
        },
        DifferentiatorSpec {
            stopband_attenuation_db: 0.0,
            ..dok
        },
    ] {
        assert!(design::kaiser_differentiator(&s).is_err(), "{s:?}");
    }

    let fir = Fir::new(vec![0.25, 0.5, 0.25], FS).unwrap();
    assert!(Fir::new(vec![], FS).is_err());
    assert!(Fir::new(vec![1.0, f64::NAN], FS).is_err());
    assert!(Fir::new(vec![1.0], 0.0).is_err());
    let mut x = vec![1.0; 10];
    x[6] = f64::NAN;
    for r in [
        fir.filter(&x),
        fir.filter_aligned(&x, Padding::Odd),
        fir.filtfilt(&x),
    ] {
        assert!(matches!(r, Err(Error::NonFinite { index: 6, .. })), "{r:?}");
    }
    assert!(fir.response(f64::NAN).is_err());
    // filtfilt needs more samples than padlen (3 N = 9) with reflection padding.
    assert!(fir.filtfilt(&[1.0; 9]).is_err());
    assert!(fir.filtfilt(&[1.0; 10]).is_ok());
    assert!(fir.filtfilt(&[]).unwrap().is_empty());

    // A stream rejects a NaN sample, names its index, and its state is untouched.
    let mut s = fir.stream();
    let mut r = fir.stream();
    for v in [1.0, 2.0] {
        s.process(v).unwrap();
        r.process(v).unwrap();
    }
    assert!(matches!(
        s.process(f64::NAN),
        Err(Error::NonFinite { index: 2, .. })
    ));
    assert_eq!(s.process(3.0).unwrap(), r.process(3.0).unwrap());
    let mut y = vec![0.0; 3];
    assert!(matches!(
        s.process_slice(&[1.0, f64::INFINITY, 2.0], &mut y),
        Err(Error::NonFinite { index: 4, .. })
    ));
    assert!(matches!(
        s.process_slice(&[1.0], &mut y),
        Err(Error::DimensionMismatch { .. })
    ));
    assert!(s.prime(f64::NAN).is_err());
}

#[test]
fn kaiser_lowpass_reproduces_the_oppenheim_schafer_example_length() {
    // O&S Sec. 7.6.1: wp = 0.4 pi, ws = 0.6 pi, delta1 = 0.01, delta2 = 0.001 gives
    // beta = 5.653, M = 37 (38 taps). This designer keeps odd lengths, so 39 taps, and its
    // own check confirms the spec (ripple 20 log10(1.01) = 0.0864 dB, 60 dB).
    let spec = LowpassSpec {
        pass_edge_hz: 0.2 * FS,
        stop_edge_hz: 0.3 * FS,
        sample_rate_hz: FS,
        passband_ripple_db: 20.0 * 1.01f64.log10(),
        stopband_attenuation_db: 60.0,
    };
    let d = design::kaiser_lowpass(&spec).unwrap();
    assert!(d.report.meets_spec, "{:?}", d.report);
    assert!(d.fir.len() == 39 || d.fir.len() == 41, "{}", d.fir.len());
    assert!(d.beta >= 5.653 - 1e-3);
}

fn small_fir() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-1.0..1.0f64, 1..24)
}

proptest! {
    #[test]
    fn causal_fir_is_linear(
        taps in small_fir(),
        x in prop::collection::vec(-10.0..10.0f64, 1..80),
        a in -3.0..3.0f64,
        b in -3.0..3.0f64,
        seed in 0u64..1000,
    ) {
        let fir = Fir::new(taps, FS).unwrap();
        let z = noise(x.len(), seed);
        let mix: Vec<f64> = x.iter().zip(&z).map(|(u, v)| a * u + b * v).collect();
        let (yx, yz, ym) = (fir.filter(&x).unwrap(), fir.filter(&z).unwrap(), fir.filter(&mix).unwrap());
        for i in 0..x.len() {
            // Sums of <= 24 products of magnitude <= 30: 1e-11 absolute.
            prop_assert!((ym[i] - (a * yx[i] + b * yz[i])).abs() < 1e-11);
        }
    }

    #[test]
    fn causal_fir_is_time_invariant(
        taps in small_fir(),
        x in prop::collection::vec(-10.0..10.0f64, 1..80),
        shift in 0usize..30,
    ) {
        let fir = Fir::new(taps, FS).unwrap();
        let mut delayed = vec![0.0; shift];
        delayed.extend_from_slice(&x);
        let y = fir.filter(&x).unwrap();
        let yd = fir.filter(&delayed).unwrap();
        for i in 0..shift {
            prop_assert_eq!(yd[i], 0.0);
        }
        for i in 0..x.len() {
            prop_assert!((yd[i + shift] - y[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn zero_phase_fir_is_linear(
        half in prop::collection::vec(-1.0..1.0f64, 1..8),
        x in prop::collection::vec(-10.0..10.0f64, 60..120),
        a in -3.0..3.0f64,
        seed in 0u64..1000,
    ) {
        // A symmetric odd-length filter, so the aligned mode applies too.
        let mut taps = half.clone();
        taps.extend(half.iter().rev().skip(1));
        let fir = Fir::new(taps, FS).unwrap();
        let z = noise(x.len(), seed);
        let mix: Vec<f64> = x.iter().zip(&z).map(|(u, v)| a * u + v).collect();
        let f = |s: &[f64]| fir.filtfilt(s).unwrap();
        let g = |s: &[f64]| fir.filter_aligned(s, Padding::Odd).unwrap();
        let (fx, fz, fm) = (f(&x), f(&z), f(&mix));
        let (gx, gz, gm) = (g(&x), g(&z), g(&mix));
        for i in 0..x.len() {
            prop_assert!((fm[i] - (a * fx[i] + fz[i])).abs() < 1e-9);
            prop_assert!((gm[i] - (a * gx[i] + gz[i])).abs() < 1e-10);
        }
    }
}

#[test]
fn specs_deserialise_from_config_and_reject_unknown_fields() {
    let json = r#"{"pass_edge_hz": 20, "stop_edge_hz": 40, "sample_rate_hz": 1600,
                   "passband_ripple_db": 0.1, "stopband_attenuation_db": 60}"#;
    let spec: LowpassSpec = serde_json::from_str(json).unwrap();
    assert_eq!(spec, LowpassSpec::thesis_preprocessing());
    let typo = json.replace("passband_ripple_db", "passband_ripple");
    assert!(serde_json::from_str::<LowpassSpec>(&typo).is_err());
    let d = serde_json::to_string(&DifferentiatorSpec::thesis_preprocessing()).unwrap();
    let back: DifferentiatorSpec = serde_json::from_str(&d).unwrap();
    assert_eq!(back, DifferentiatorSpec::thesis_preprocessing());
}
