//! Known answers and properties of `core_math::linalg::{polyfit, Polynomial}`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use approx::assert_relative_eq;
use core_math::Error;
use core_math::linalg::{Polynomial, polyfit};
use proptest::prelude::*;

/// p(x) = 1 - 2x + 0.5x^3 sampled at 10 points is recovered to rounding. Tolerance 1e-13:
/// the scaled Vandermonde matrix of degree 3 on [-1, 3] has a condition number near 10, so
/// the QR solution carries a few tens of eps; the monomial expansion adds the factor
/// (1 + |c|/s)^3 = 8.
#[test]
fn recovers_exact_cubic() {
    let truth = [1.0, -2.0, 0.0, 0.5];
    let x: Vec<f64> = (0..10).map(|i| -1.0 + 0.4 * i as f64).collect();
    let p = Polynomial::new(truth.to_vec()).unwrap();
    let y: Vec<f64> = x.iter().map(|&v| p.eval(v)).collect();
    let fit = polyfit(&x, &y, 3).unwrap();
    assert!(fit.residual_rms < 1e-14, "{}", fit.residual_rms);
    assert!(fit.max_abs_residual < 1e-13);
    assert!(fit.rcond > 0.1, "{}", fit.rcond);
    for (c, t) in fit.polynomial.to_monomial().iter().zip(truth) {
        assert!((c - t).abs() < 1e-13, "{c} vs {t}");
    }
    for v in [-3.0, 0.123, 2.5, 7.0] {
        assert_relative_eq!(fit.polynomial.eval(v), p.eval(v), max_relative = 1e-13);
    }
}

/// numpy 2.4: `np.polynomial.polynomial.polyfit(xs, sin(20 xs) + xs^2, 3)` with
/// `xs = linspace(0.25, 0.31, 9)` (a shock-stroke-like range far from 0). numpy solves an
/// SVD least-squares problem with column scaling, we a QR on centred data: the monomial
/// coefficients are conditioned by (1 + c/s)^3 ~ 2000 and the problem itself by ~1e4, so
/// they agree to 1e-9 relative. The fitted values agree to 2e-13 absolute: evaluating numpy's
/// monomial form at x ~ 0.28 cancels terms of size sum |c_k x^k| ~ 230 down to ~0.01, so that
/// reference itself carries eps * 230 ~ 5e-14.
#[test]
fn matches_numpy_polyfit_far_from_origin() {
    let xs: Vec<f64> = (0..9).map(|i| 0.25 + 0.0075 * i as f64).collect();
    let ys: Vec<f64> = xs.iter().map(|&x| (20.0 * x).sin() + x * x).collect();
    let np = [
        26.804557145574268,
        -290.6885203089467,
        972.1426648986813,
        -1010.396247652621,
    ];
    let fit = polyfit(&xs, &ys, 3).unwrap();
    let mono = fit.polynomial.to_monomial();
    for (c, r) in mono.iter().zip(np) {
        assert_relative_eq!(*c, r, max_relative = 1e-9);
    }
    let pnp = Polynomial::new(np.to_vec()).unwrap();
    for &x in &xs {
        let (ours, theirs) = (fit.polynomial.eval(x), pnp.eval(x));
        assert!((ours - theirs).abs() < 2e-13, "{ours} vs {theirs}");
    }
    // the stored centre and scale are those documented: mid-range and half-range
    assert_relative_eq!(fit.polynomial.centre(), 0.28, max_relative = 1e-15);
    assert_relative_eq!(fit.polynomial.scale(), 0.03, max_relative = 1e-13);
}

/// Least squares by hand: the line through (0,0), (1,1), (2,0) is y = 1/3 (slope 0 by
/// symmetry), residuals (-1/3, 2/3, -1/3), RMS sqrt(2/9).
#[test]
fn line_fit_residuals_by_hand() {
    let fit = polyfit(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.0], 1).unwrap();
    let m = fit.polynomial.to_monomial();
    assert_relative_eq!(m[0], 1.0 / 3.0, max_relative = 1e-15);
    assert!(m[1].abs() < 1e-15);
    assert_relative_eq!(
        fit.residual_rms,
        (2.0_f64 / 9.0).sqrt(),
        max_relative = 1e-15
    );
    assert_relative_eq!(fit.max_abs_residual, 2.0 / 3.0, max_relative = 1e-15);
}

/// Degree 0 is the mean; repeated abscissae are allowed as long as enough are distinct.
#[test]
fn degree_zero_is_mean_and_repeats_allowed() {
    let fit = polyfit(&[1.0, 1.0, 1.0], &[1.0, 2.0, 6.0], 0).unwrap();
    assert_relative_eq!(fit.polynomial.eval(10.0), 3.0, max_relative = 1e-15);
    let fit = polyfit(&[0.0, 0.0, 1.0, 1.0], &[0.0, 2.0, 3.0, 5.0], 1).unwrap();
    // averages 1 and 4 at x = 0 and 1
    assert_relative_eq!(fit.polynomial.eval(0.5), 2.5, max_relative = 1e-14);
}

/// A polynomial in (x - 1e6) on a 3 mm range: the raw Vandermonde would be hopeless
/// (kappa ~ 1e36), the centred one is as good as on [-1, 1].
#[test]
fn centring_keeps_conditioning_sane() {
    let x: Vec<f64> = (0..7).map(|i| 1e6 + 5e-4 * i as f64).collect();
    let y: Vec<f64> = x
        .iter()
        .map(|&v| {
            let u = (v - 1e6) * 1e3;
            2.0 + u - 0.25 * u * u * u
        })
        .collect();
    let fit = polyfit(&x, &y, 3).unwrap();
    // y is computed from x with rounding of x near 1e6 (ulp 1.2e-10, times dy/dx <= 7e3)
    assert!(fit.residual_rms < 1e-6, "{}", fit.residual_rms);
    assert!(fit.rcond > 0.1);
}

#[test]
fn rejects_degree_not_below_distinct_points() {
    let e = polyfit(&[0.0, 0.0, 1.0, 1.0], &[0.0; 4], 2).unwrap_err();
    assert!(
        matches!(e, Error::InvalidInput(ref s) if s.contains("distinct")),
        "{e}"
    );
    assert!(polyfit(&[0.0, 1.0], &[0.0, 1.0], 2).is_err());
}

#[test]
fn rejects_degree_above_cap() {
    let x: Vec<f64> = (0..100).map(f64::from).collect();
    let e = polyfit(&x, &x, core_math::linalg::POLYFIT_MAX_DEGREE + 1).unwrap_err();
    assert!(
        matches!(e, Error::InvalidParameter { name: "degree", .. }),
        "{e}"
    );
}

#[test]
fn rejects_empty_input() {
    assert!(polyfit(&[], &[], 0).is_err());
}

#[test]
fn rejects_length_mismatch() {
    assert!(matches!(
        polyfit(&[0.0, 1.0, 2.0], &[0.0, 1.0], 1),
        Err(Error::DimensionMismatch { .. })
    ));
}

#[test]
fn rejects_nan_in_x_or_y() {
    assert!(matches!(
        polyfit(&[0.0, f64::NAN, 2.0], &[0.0; 3], 1),
        Err(Error::NonFinite { index: 1, .. })
    ));
    assert!(matches!(
        polyfit(&[0.0, 1.0, 2.0], &[0.0, 0.0, f64::INFINITY], 1),
        Err(Error::NonFinite { index: 2, .. })
    ));
}

/// Nearly coincident abscissae make the fit numerically rank deficient: an error, not
/// garbage.
#[test]
fn rejects_numerically_rank_deficient_fit() {
    let x = [0.0, 1.0, 1.0 + 1e-15, 1.0 + 2e-15];
    let r = polyfit(&x, &[0.0, 1.0, 2.0, 3.0], 3);
    assert!(
        matches!(r, Err(Error::InvalidInput(ref s)) if s.contains("rank")),
        "{r:?}"
    );
}

#[test]
fn polynomial_construction_rules() {
    assert!(Polynomial::new(vec![]).is_err());
    assert!(Polynomial::new(vec![1.0, f64::NAN]).is_err());
    assert!(Polynomial::with_scaling(vec![1.0], 0.0, 0.0).is_err());
    assert!(Polynomial::with_scaling(vec![1.0], 0.0, -1.0).is_err());
    assert!(Polynomial::with_scaling(vec![1.0], f64::INFINITY, 1.0).is_err());
}

/// d/dx of (x - 1)^2 / 4 written as t^2 with t = (x - 1)/2: 2t/2 = (x - 1)/2; second 1/2.
#[test]
fn derivatives_of_scaled_polynomial_by_hand() {
    let p = Polynomial::with_scaling(vec![0.0, 0.0, 1.0], 1.0, 2.0).unwrap();
    assert_eq!(p.eval(5.0), 4.0);
    assert_eq!(p.derivative(1).eval(5.0), 2.0);
    assert_eq!(p.derivative(2).eval(5.0), 0.5);
    assert_eq!(p.derivative(3).coefficients(), &[0.0]);
    assert_eq!(p.derivative(7).eval(5.0), 0.0);
    assert_eq!(p.eval_derivatives::<4>(5.0), [4.0, 2.0, 0.5, 0.0]);
    assert_eq!(p.eval_derivatives::<0>(5.0), [0.0_f64; 0]);
    assert_eq!(p.to_monomial(), vec![0.25, -0.5, 0.25]);
    assert_eq!(p.degree(), 2);
}

proptest! {
    /// Fitting samples of a random polynomial of degree <= 4 at >= degree + 3 points on a
    /// random interval recovers it. Tolerance 1e-9 relative to the size of the data: the
    /// scaled Vandermonde of degree 4 on equispaced points has kappa < 100.
    #[test]
    fn recovers_random_polynomials(coeffs in prop::collection::vec(-5.0..5.0f64, 1..6),
                                   lo in -50.0..50.0f64, width in 0.01..20.0f64,
                                   extra in 2usize..20) {
        let d = coeffs.len() - 1;
        let n = d + 1 + extra;
        let c = lo + width / 2.0;
        let s = width / 2.0;
        let truth = Polynomial::with_scaling(coeffs.clone(), c, s).unwrap();
        let x: Vec<f64> = (0..n).map(|i| lo + width * i as f64 / (n - 1) as f64).collect();
        let y: Vec<f64> = x.iter().map(|&v| truth.eval(v)).collect();
        let scale = y.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        let fit = polyfit(&x, &y, d).unwrap();
        prop_assert!(fit.max_abs_residual <= 1e-12 * scale * n as f64);
        for i in 0..=10 {
            let v = lo + width * i as f64 / 10.0;
            prop_assert!((fit.polynomial.eval(v) - truth.eval(v)).abs() <= 1e-9 * scale);
        }
    }

    /// `eval_derivatives`, `derivative(k).eval` and central finite differences agree.
    /// FD step h = 1e-4 s: truncation error p''' h^2 / 6 and rounding eps |p| / h, both below
    /// 1e-6 relative to the polynomial's scale for these coefficient sizes.
    #[test]
    fn derivatives_agree_with_finite_differences(coeffs in prop::collection::vec(-3.0..3.0f64, 1..7),
                                                 c in -2.0..2.0f64, s in 0.1..4.0f64, t in -1.0..1.0f64) {
        let p = Polynomial::with_scaling(coeffs.clone(), c, s).unwrap();
        let x = c + s * t;
        let [v, d1, d2] = p.eval_derivatives::<3>(x);
        let mag = coeffs.iter().map(|a| a.abs()).sum::<f64>().max(1.0);
        prop_assert!((v - p.eval(x)).abs() <= 1e-14 * mag);
        prop_assert!((d1 - p.derivative(1).eval(x)).abs() <= 1e-13 * mag / s);
        prop_assert!((d2 - p.derivative(2).eval(x)).abs() <= 1e-12 * mag / (s * s));
        let h = 1e-4 * s;
        let fd1 = (p.eval(x + h) - p.eval(x - h)) / (2.0 * h);
        let fd2 = (p.eval(x + h) - 2.0 * p.eval(x) + p.eval(x - h)) / (h * h);
        prop_assert!((d1 - fd1).abs() <= 1e-6 * mag / s, "{} vs {}", d1, fd1);
        prop_assert!((d2 - fd2).abs() <= 1e-3 * mag / (s * s), "{} vs {}", d2, fd2);
    }
}
