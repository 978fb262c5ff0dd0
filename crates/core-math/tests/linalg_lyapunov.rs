//! Known answers, residuals, error cases and properties of `core_math::linalg::{lyapunov,
//! h2_norm}`.
#![allow(clippy::unwrap_used, clippy::expect_used)]
// tests: a panic is a failed check

// Index loops over small matrices read more clearly than iterator chains here.
#![allow(clippy::needless_range_loop)]

use approx::assert_relative_eq;
use core_math::Error;
use core_math::linalg::{LYAPUNOV_MAX_ORDER, h2_norm, lyapunov};
use nalgebra::{DMatrix, dmatrix};
use proptest::prelude::*;

fn residual(a: &DMatrix<f64>, l: &DMatrix<f64>, q: &DMatrix<f64>) -> f64 {
    let al = a * l;
    (&al + al.transpose() + q).norm() / (2.0 * a.norm() * l.norm() + q.norm())
}

fn is_singular_error(r: Result<impl std::fmt::Debug, Error>) -> bool {
    matches!(r, Err(Error::InvalidInput(ref s)) if s.contains("singular"))
}

// ---------- closed forms ----------

/// Scalar: a l + l a + q = 0 gives l = q / (-2a).
#[test]
fn scalar_closed_form() {
    for (a, q) in [(-1.0, 1.0), (-0.3, 2.5), (-1e3, 1e-3), (2.0, 1.0)] {
        let s = lyapunov(
            &DMatrix::from_element(1, 1, a),
            &DMatrix::from_element(1, 1, q),
        )
        .unwrap();
        assert_relative_eq!(s.l[(0, 0)], q / (-2.0 * a), max_relative = 1e-15);
        assert_eq!(s.pivot_ratio, 1.0);
    }
}

/// Single mass-spring-damper m x'' + c x' + k x = w under white-noise force of unit
/// intensity (E[w(t) w(t + tau)] = delta(tau)): E[x^2] = 1/(2ck), E[x'^2] = 1/(2cm),
/// E[x x'] = 0. Crandall & Mark, *Random Vibration in Mechanical Systems* (1963), §2.6,
/// give E[x^2] = pi S0 / (k c) for a two-sided force spectral density S0, which is
/// 1/(2 pi) for unit intensity; Newland, *An Introduction to Random Vibrations, Spectral and
/// Wavelet Analysis* (3rd ed., 1993), ch. 7, the same. Tolerance 1e-13 relative: the
/// Kronecker system is 3x3 with condition number ~ k/(c^2/m) here.
#[test]
fn mass_spring_damper_white_noise_variances() {
    for (m, c, k) in [
        (1.0, 0.2, 1.0),
        (12.0, 966.0, 150_000.0),
        (81.0, 397.0, 15_961.0),
        (2.0, 3.0, 50.0),
    ] {
        let a = dmatrix![0.0, 1.0; -k / m, -c / m];
        let b = dmatrix![0.0; 1.0 / m];
        let q = &b * b.transpose();
        let s = lyapunov(&a, &q).unwrap();
        assert_relative_eq!(s.l[(0, 0)], 1.0 / (2.0 * c * k), max_relative = 1e-13);
        assert_relative_eq!(s.l[(1, 1)], 1.0 / (2.0 * c * m), max_relative = 1e-13);
        assert!(s.l[(0, 1)].abs() < 1e-13 * s.l[(0, 0)].max(s.l[(1, 1)]));
        assert_eq!(s.l[(0, 1)], s.l[(1, 0)]);
        assert!(s.relative_residual < 1e-15, "{}", s.relative_residual);
        assert_relative_eq!(
            s.relative_residual,
            residual(&a, &s.l, &q),
            max_relative = 1e-12,
            epsilon = 1e-30
        );
        // velocity as the output: H2 norm^2 = E[x'^2]
        let cv = dmatrix![0.0, 1.0];
        assert_relative_eq!(
            h2_norm(&a, &b, &cv).unwrap().powi(2),
            1.0 / (2.0 * c * m),
            max_relative = 1e-13
        );
    }
}

/// Diagonal A: L_ij = -Q_ij / (a_i + a_j).
#[test]
fn diagonal_closed_form() {
    let d = [-0.5, -2.0, -7.0, -0.1];
    let n = d.len();
    let a = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&d));
    let q = DMatrix::from_fn(n, n, |i, j| {
        1.0 + (i + j) as f64 + if i == j { 3.0 } else { 0.0 }
    });
    let s = lyapunov(&a, &q).unwrap();
    for i in 0..n {
        for j in 0..n {
            assert_relative_eq!(
                s.l[(i, j)],
                -q[(i, j)] / (d[i] + d[j]),
                max_relative = 1e-14
            );
        }
    }
}

/// H2 norm of 1/(s + a) is 1/sqrt(2a); of 1/(s^2 + 2 zeta w s + w^2) it is
/// 1/sqrt(4 zeta w^3) (the SDOF result above with m = 1, c = 2 zeta w, k = w^2).
#[test]
fn h2_norm_of_first_and_second_order_lags() {
    let a = DMatrix::from_element(1, 1, -3.0);
    let one = DMatrix::from_element(1, 1, 1.0);
    assert_relative_eq!(
        h2_norm(&a, &one, &one).unwrap(),
        (1.0_f64 / 6.0).sqrt(),
        max_relative = 1e-15
    );
    let (z, w) = (0.3, 7.0);
    let a = dmatrix![0.0, 1.0; -w * w, -2.0 * z * w];
    let b = dmatrix![0.0; 1.0];
    let c = dmatrix![1.0, 0.0];
    assert_relative_eq!(
        h2_norm(&a, &b, &c).unwrap(),
        1.0 / (4.0 * z * w * w * w).sqrt(),
        max_relative = 1e-14
    );
    // two outputs: the squares add
    let c2 = dmatrix![1.0, 0.0; 0.0, 1.0];
    let both = h2_norm(&a, &b, &c2).unwrap().powi(2);
    assert_relative_eq!(
        both,
        1.0 / (4.0 * z * w * w * w) + 1.0 / (4.0 * z * w),
        max_relative = 1e-14
    );
}

// ---------- the single-wheel station of thesis 5.1.2 ----------

/// Quarter car with road velocity white-noise input (thesis eq. 5.1.3-5.1.5), tyre damping
/// dropped as in eq. 5.1.11. States [z_c - z_w, z_w - z_g, v_c, v_w].
fn quarter_car(m_c: f64, m_w: f64, k_t: f64, k_s: f64, c: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let a = dmatrix![
        0.0, 0.0, 1.0, -1.0;
        0.0, 0.0, 0.0, 1.0;
        -k_s / m_c, 0.0, -c / m_c, c / m_c;
        k_s / m_w, -k_t / m_w, c / m_w, -c / m_w
    ];
    let b = dmatrix![0.0; -1.0; 0.0; 0.0];
    (a, b)
}

const M_C: f64 = 81.0;
const M_W: f64 = 12.0;
const K_T: f64 = 150_000.0;
const K_S: f64 = 15_961.0;

/// ||H_A||_2^2 (chassis acceleration) and ||H_TD||_2^2 (tyre deflection).
fn j_comfort(k: f64, c: f64) -> f64 {
    let (a, b) = quarter_car(M_C, M_W, K_T, k, c);
    let ca = dmatrix![-k / M_C, 0.0, -c / M_C, c / M_C];
    h2_norm(&a, &b, &ca).unwrap().powi(2)
}

fn j_road_holding(k: f64, c: f64) -> f64 {
    let (a, b) = quarter_car(M_C, M_W, K_T, k, c);
    let ct = dmatrix![0.0, 1.0, 0.0, 0.0];
    h2_norm(&a, &b, &ct).unwrap().powi(2)
}

/// Golden-section minimiser on [lo, hi] to a relative bracket of 1e-10.
fn golden(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let g = (5.0_f64.sqrt() - 1.0) / 2.0;
    let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    while hi - lo > 1e-10 * hi.abs() {
        if f1 < f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        }
    }
    0.5 * (lo + hi)
}

/// Thesis eq. 5.1.14 and 5.1.20: with k_s fixed, ||H_A||^2 is minimal at
/// c = k_s sqrt((m_c + m_w)/k_t) = 397 Ns/m. The numerical minimiser of the Lyapunov-based
/// norm agrees with the closed form to 1e-6 relative (the minimum is found to about
/// sqrt(1e-14) ~ 1e-7 relative: J is evaluated to ~1e-14 and is quadratic near its minimum).
#[test]
fn quarter_car_comfort_optimum_matches_eq_5_1_14() {
    let closed = K_S * ((M_C + M_W) / K_T).sqrt();
    let c = golden(50.0, 5000.0, |c| j_comfort(K_S, c));
    assert_relative_eq!(c, closed, max_relative = 1e-6);
    assert_eq!(closed.round(), 397.0); // eq. 5.1.20
}

/// Thesis eq. 5.1.15-5.1.16 and 5.1.21-5.1.22: ||H_TD||^2 is minimal at
/// k = k_t m_c m_w / (m_c + m_w)^2 = 16857 N/m and c = c_rh(k) = 1091 Ns/m; with k_s = 15961
/// fixed the optimal c is also 1091 (the thesis notes both). Nested golden sections; the
/// outer minimum is flatter (the inner one is re-solved at each k), so 1e-5 relative.
#[test]
fn quarter_car_road_holding_optimum_matches_eq_5_1_15_16() {
    let m = M_C + M_W;
    let c_rh = |k: f64| {
        ((k * k * m.powi(3) + K_T * M_W * M_C * (K_T * M_C - 2.0 * k * m)) / (K_T * m * m)).sqrt()
    };
    // c alone, k_s = 15961
    let c = golden(100.0, 10_000.0, |c| j_road_holding(K_S, c));
    assert_relative_eq!(c, c_rh(K_S), max_relative = 1e-6);
    assert_eq!(c_rh(K_S).round(), 1091.0); // eq. 5.1.22
    // k and c together
    let inner = |k: f64| golden(100.0, 10_000.0, |c| j_road_holding(k, c));
    let k = golden(5_000.0, 50_000.0, |k| j_road_holding(k, inner(k)));
    let k_closed = K_T * M_C * M_W / (m * m);
    assert_relative_eq!(k, k_closed, max_relative = 1e-5);
    assert_eq!(k_closed.round(), 16857.0); // eq. 5.1.21
    assert_relative_eq!(inner(k), c_rh(k_closed), max_relative = 1e-5);
    assert_eq!(c_rh(k_closed).round(), 1091.0);
}

/// Independent check of the H2 norm of the quarter car by the impulse response:
/// ||H||^2 = int_0^inf |C e^{At} B|^2 dt, integrated by Simpson's rule with dt = 1e-4 s to
/// 4 s (the slowest mode decays as e^{-4.7 t}, leaving e^{-37} of the integral). Simpson's
/// error at this step is below 1e-10 relative; tolerance 1e-8.
#[test]
fn quarter_car_h2_norm_matches_impulse_response_integral() {
    let (k, c) = (K_S, 966.0);
    let (a, b) = quarter_car(M_C, M_W, K_T, k, c);
    let ct = dmatrix![0.0, 1.0, 0.0, 0.0];
    let dt = 1e-4;
    let phi = (&a * dt).exp();
    let steps = 40_000; // even, for Simpson
    let mut x = b.clone();
    let mut acc = 0.0;
    for i in 0..=steps {
        let y = (&ct * &x)[(0, 0)];
        let w = if i == 0 || i == steps {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        acc += w * y * y;
        x = &phi * x;
    }
    let integral = acc * dt / 3.0;
    let h2 = h2_norm(&a, &b, &ct).unwrap().powi(2);
    assert_relative_eq!(h2, integral, max_relative = 1e-8);
}

/// Units must not matter: the SDOF system in state coordinates scaled by S = diag(s1, s2)
/// (x in um, v in km/s, say) has L_S = S L S. Balancing makes the pivot test and the
/// accuracy independent of such scalings; without it the pivot ratio here would be ~1e-24
/// and the problem reported singular. Tolerance 1e-13 relative, as for the unscaled case.
#[test]
fn state_scaling_does_not_matter() {
    let (m, c, k) = (12.0, 966.0, 150_000.0);
    let a = dmatrix![0.0, 1.0; -k / m, -c / m];
    let b = dmatrix![0.0; 1.0 / m];
    for (s1, s2) in [(1e6, 1e-6), (1e-8, 1e4), (1.0, 1e9)] {
        let s = dmatrix![s1, 0.0; 0.0, s2];
        let si = dmatrix![1.0 / s1, 0.0; 0.0, 1.0 / s2];
        let a_s = &s * &a * &si;
        let b_s = &s * &b;
        let sol = lyapunov(&a_s, &(&b_s * b_s.transpose())).unwrap();
        assert!(sol.pivot_ratio > 1e-3, "{}", sol.pivot_ratio);
        assert_relative_eq!(sol.l[(0, 0)], s1 * s1 / (2.0 * c * k), max_relative = 1e-13);
        assert_relative_eq!(sol.l[(1, 1)], s2 * s2 / (2.0 * c * m), max_relative = 1e-13);
        // the H2 norm of the position output is unchanged by the scaling
        let c_s = dmatrix![1.0 / s1, 0.0];
        assert_relative_eq!(
            h2_norm(&a_s, &b_s, &c_s).unwrap(),
            (1.0 / (2.0 * c * k)).sqrt(),
            max_relative = 1e-13
        );
    }
}

// ---------- singular, unstable and bad input ----------

/// An undamped oscillator has eigenvalues +-i w (lambda_1 + lambda_2 = 0): no unique
/// solution, and an error rather than garbage.
#[test]
fn undamped_mode_is_singular() {
    for w2 in [1.0, 150_000.0 / 12.0, 1e-3] {
        let a = dmatrix![0.0, 1.0; -w2, 0.0];
        let q = dmatrix![0.0, 0.0; 0.0, 1.0];
        assert!(is_singular_error(lyapunov(&a, &q)), "w2 = {w2}");
        let b = dmatrix![0.0; 1.0];
        assert!(is_singular_error(h2_norm(&a, &b, &dmatrix![1.0, 0.0])));
    }
}

/// A free integrator (eigenvalue 0) and a saddle (+1, -1) are singular as well.
#[test]
fn zero_and_opposite_eigenvalues_are_singular() {
    assert!(is_singular_error(lyapunov(
        &DMatrix::from_element(1, 1, 0.0),
        &DMatrix::from_element(1, 1, 1.0)
    )));
    let saddle = dmatrix![1.0, 0.0; 0.0, -1.0];
    assert!(is_singular_error(lyapunov(
        &saddle,
        &DMatrix::identity(2, 2)
    )));
    // the same saddle in another basis
    let t = dmatrix![1.0, 2.0; 0.5, 3.0];
    let a = &t * saddle * t.try_inverse().unwrap();
    assert!(is_singular_error(lyapunov(&a, &DMatrix::identity(2, 2))));
}

/// A lightly damped mode is ill-conditioned but solvable: zeta = 1e-6 still gives the
/// closed form to 1e-8 (the pivot ratio, ~zeta, reports the conditioning).
#[test]
fn lightly_damped_mode_is_solved_and_flagged() {
    let (z, w) = (1e-6, 1.0);
    let a = dmatrix![0.0, 1.0; -w * w, -2.0 * z * w];
    let q = dmatrix![0.0, 0.0; 0.0, 1.0];
    let s = lyapunov(&a, &q).unwrap();
    assert_relative_eq!(
        s.l[(0, 0)],
        1.0 / (4.0 * z * w * w * w),
        max_relative = 1e-8
    );
    assert!(s.pivot_ratio < 1e-5, "{}", s.pivot_ratio);
    assert!(s.relative_residual < 1e-12);
}

/// An unstable A without lambda_i + lambda_j = 0 has a unique (indefinite) solution, so
/// `lyapunov` returns it; `h2_norm` refuses: the norm is not finite.
#[test]
fn unstable_a_solves_but_has_no_h2_norm() {
    let a = DMatrix::from_element(1, 1, 2.0);
    let one = DMatrix::from_element(1, 1, 1.0);
    assert_relative_eq!(lyapunov(&a, &one).unwrap().l[(0, 0)], -0.25);
    let e = h2_norm(&a, &one, &one).unwrap_err();
    assert!(
        matches!(e, Error::InvalidInput(ref s) if s.contains("Hurwitz")),
        "{e}"
    );
    // an unstable mode that B does not excite still makes the norm undefined here
    let a = dmatrix![-1.0, 0.0; 0.0, 0.5];
    let b = dmatrix![1.0; 0.0];
    assert!(h2_norm(&a, &b, &dmatrix![1.0, 0.0]).is_err());
}

#[test]
fn rejects_non_symmetric_q() {
    let a = dmatrix![-1.0, 0.0; 0.0, -2.0];
    let q = dmatrix![1.0, 0.5; 0.4, 1.0];
    assert!(matches!(lyapunov(&a, &q), Err(Error::InvalidInput(ref s)) if s.contains("symmetric")));
}

#[test]
fn rejects_non_square_a() {
    let a = DMatrix::from_element(2, 3, -1.0);
    assert!(matches!(
        lyapunov(&a, &DMatrix::identity(2, 2)),
        Err(Error::DimensionMismatch { .. })
    ));
}

#[test]
fn rejects_mismatched_q() {
    let a = -DMatrix::<f64>::identity(2, 2);
    assert!(lyapunov(&a, &DMatrix::identity(3, 3)).is_err());
}

#[test]
fn rejects_mismatched_b_and_c() {
    let a = -DMatrix::<f64>::identity(2, 2);
    let b_bad = DMatrix::from_element(3, 1, 1.0);
    let c_bad = DMatrix::from_element(1, 3, 1.0);
    let b = DMatrix::from_element(2, 1, 1.0);
    let c = DMatrix::from_element(1, 2, 1.0);
    assert!(matches!(
        h2_norm(&a, &b_bad, &c),
        Err(Error::DimensionMismatch { .. })
    ));
    assert!(matches!(
        h2_norm(&a, &b, &c_bad),
        Err(Error::DimensionMismatch { .. })
    ));
}

#[test]
fn rejects_empty_and_oversized_a() {
    assert!(lyapunov(&DMatrix::zeros(0, 0), &DMatrix::zeros(0, 0)).is_err());
    let n = LYAPUNOV_MAX_ORDER + 1;
    let a = -DMatrix::<f64>::identity(n, n);
    assert!(matches!(
        lyapunov(&a, &DMatrix::identity(n, n)),
        Err(Error::InvalidInput(_))
    ));
}

#[test]
fn rejects_nonfinite_entries() {
    let a = dmatrix![-1.0, f64::NAN; 0.0, -1.0];
    assert!(matches!(
        lyapunov(&a, &DMatrix::identity(2, 2)),
        Err(Error::NonFinite { index: 2, .. }) // column-major index of (0, 1)
    ));
    let a = -DMatrix::<f64>::identity(2, 2);
    let mut q = DMatrix::identity(2, 2);
    q[(1, 1)] = f64::INFINITY;
    assert!(matches!(lyapunov(&a, &q), Err(Error::NonFinite { .. })));
    let b = dmatrix![1.0; f64::NAN];
    assert!(matches!(
        h2_norm(&a, &b, &dmatrix![1.0, 0.0]),
        Err(Error::NonFinite { .. })
    ));
    let b = dmatrix![1.0; 0.0];
    assert!(matches!(
        h2_norm(&a, &b, &dmatrix![1.0, f64::INFINITY]),
        Err(Error::NonFinite { .. })
    ));
}

// ---------- properties ----------

/// A random stable A: M - (||M||_F + margin) I has every eigenvalue with real part
/// <= -margin, since |lambda(M)| <= ||M||_F.
fn stable_a(n: usize, entries: &[f64], margin: f64) -> DMatrix<f64> {
    let m = DMatrix::from_column_slice(n, n, &entries[..n * n]);
    let shift = m.norm() + margin;
    m - DMatrix::identity(n, n) * shift
}

proptest! {
    /// For a stable A and Q = B B^T + 0.1 I > 0: the residual is at rounding level
    /// (1e-13; LU with complete pivoting is backward stable in practice and the Kronecker
    /// matrix here has condition number below ~1e3), L is exactly symmetric and positive
    /// definite, and the H2 norm is sqrt(trace(C L C^T)) for Q = B B^T.
    #[test]
    fn stable_systems_give_spd_solutions(n in 1usize..=6,
                                         entries in prop::collection::vec(-1.0..1.0f64, 72),
                                         margin in 0.05..2.0f64) {
        let a = stable_a(n, &entries, margin);
        let b = DMatrix::from_column_slice(n, n, &entries[36..36 + n * n]);
        let q = &b * b.transpose() + DMatrix::identity(n, n) * 0.1;
        let s = lyapunov(&a, &q).unwrap();
        prop_assert!(s.relative_residual < 1e-13, "{}", s.relative_residual);
        prop_assert!(residual(&a, &s.l, &q) < 1e-13);
        prop_assert_eq!(&s.l, &s.l.transpose());
        prop_assert!(s.l.clone().cholesky().is_some());
        let c = DMatrix::from_fn(2, n, |i, j| entries[(i * 7 + j) % 72]);
        let l_bb = lyapunov(&a, &(&b * b.transpose())).unwrap().l;
        let expect = (&c * l_bb * c.transpose()).trace().sqrt();
        let h2 = h2_norm(&a, &b, &c).unwrap();
        prop_assert!((h2 - expect).abs() <= 1e-12 * expect.max(1e-300), "{} vs {}", h2, expect);
    }

    /// Manufactured solution: pick an SPD L*, set Q = -(A L* + L* A^T), and recover L*.
    /// Tolerance 1e-10 relative: the error is bounded by cond(M) * eps with cond(M) below
    /// ~1e4 for these A (real parts of lambda_i + lambda_j <= -2 margin, ||A|| <= 13).
    #[test]
    fn recovers_manufactured_solution(n in 1usize..=6,
                                      entries in prop::collection::vec(-1.0..1.0f64, 72),
                                      margin in 0.2..2.0f64) {
        let a = stable_a(n, &entries, margin);
        let r = DMatrix::from_column_slice(n, n, &entries[36..36 + n * n]);
        let l_star = &r * r.transpose() + DMatrix::identity(n, n);
        let al = &a * &l_star;
        let q = -(&al + al.transpose());
        let s = lyapunov(&a, &q).unwrap();
        let err = (&s.l - &l_star).norm() / l_star.norm();
        prop_assert!(err < 1e-10, "relative error {}", err);
    }
}
