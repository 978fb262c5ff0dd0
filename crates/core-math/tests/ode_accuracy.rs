//! Accuracy of `core_math::ode` against closed-form solutions: error proportional to the
//! tolerance, observed orders of convergence, dense output between steps, a stiff spring,
//! energy of a conservative oscillator, and random linear systems against the matrix
//! exponential.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use core_math::ode::{Dopri5, Grid, NoOutput, Rk4, Settings, Solution, Status, System};
use nalgebra::{SMatrix, SVector};
use proptest::prelude::*;
use std::f64::consts::PI;

fn dopri(rtol: f64, atol: f64) -> Dopri5<2> {
    Dopri5::new(Settings::new(rtol, atol)).unwrap()
}

/// Undamped oscillator x'' = -w^2 x, state [x, v].
fn oscillator(w: f64) -> impl FnMut(f64, &[f64; 2], &mut [f64; 2]) {
    move |_t, y, dy| {
        dy[0] = y[1];
        dy[1] = -w * w * y[0];
    }
}

/// Least-squares slope of log10(err) against log10(tol).
fn log_slope(tols: &[f64], errs: &[f64]) -> f64 {
    let xs: Vec<f64> = tols.iter().map(|t| t.log10()).collect();
    let ys: Vec<f64> = errs.iter().map(|e| e.log10()).collect();
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}

/// Exponential decay y' = -3y, y(0) = 1: closed form e^{-3t}. With error-per-step control
/// and local extrapolation the global error of DOPRI5 is proportional to the tolerance
/// (Hairer I, Sec. II.4, "tolerance proportionality"); on this dissipative problem errors do
/// not accumulate, so the relative error on a 100 Hz grid stays within 3 rtol (about 1.0-1.3
/// rtol is observed) and the slope of log(error) against log(rtol) is 1 within 0.1.
#[test]
fn exponential_decay_error_proportional_to_tolerance() {
    let tols = [1e-4, 1e-6, 1e-8, 1e-10];
    let mut errs = Vec::new();
    for &rtol in &tols {
        let s = Dopri5::new(Settings::new(rtol, rtol * 1e-3)).unwrap();
        let mut f = |_t: f64, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = -3.0 * y[0];
        let mut max_rel: f64 = 0.0;
        let mut n = 0;
        let sol = s
            .integrate(
                &mut f,
                (0.0, 2.0),
                &[1.0],
                Grid::Uniform {
                    start: 0.0,
                    dt: 0.01,
                },
                &mut |t: f64, y: &[f64; 1]| {
                    let exact = (-3.0 * t).exp();
                    max_rel = max_rel.max((y[0] - exact).abs() / exact);
                    n += 1;
                },
            )
            .unwrap();
        assert_eq!(sol.status, Status::Finished);
        assert_eq!(sol.t, 2.0);
        assert_eq!(n, 201);
        assert!(max_rel <= 3.0 * rtol, "rtol {rtol}: error {max_rel}");
        errs.push(max_rel);
    }
    let p = log_slope(&tols, &errs);
    assert!((0.9..=1.1).contains(&p), "slope {p}, errors {errs:?}");
}

/// Undamped oscillator x'' = -(2 pi)^2 x, x(0) = 1, v(0) = 0: closed form cos(2 pi t), over
/// 10 periods. A conservative problem accumulates the global error linearly in time; about
/// 1.25 rtol per period is observed (amplitude 1), so the bound is 2.5 rtol per period. The
/// dense output between steps (1600 Hz grid) must be as accurate as the step ends (within
/// a factor 2): its O(h^5) local error is of the size of the controlled local error.
#[test]
fn harmonic_oscillator_against_cosine_with_dense_output() {
    let w = 2.0 * PI;
    let periods = 10.0;
    let tols = [1e-5, 1e-7, 1e-9, 1e-11];
    let mut errs = Vec::new();
    for &rtol in &tols {
        let s = dopri(rtol, rtol);
        let mut f = oscillator(w);
        let (mut dense_err, mut step_err): (f64, f64) = (0.0, 0.0);
        let dt = 1.0 / 1600.0;
        s.integrate(
            &mut f,
            (0.0, periods),
            &[1.0, 0.0],
            Grid::Uniform { start: 0.0, dt },
            &mut |t: f64, y: &[f64; 2]| dense_err = dense_err.max((y[0] - (w * t).cos()).abs()),
        )
        .unwrap();
        let sol = s
            .integrate(
                &mut f,
                (0.0, periods),
                &[1.0, 0.0],
                Grid::Steps,
                &mut |t: f64, y: &[f64; 2]| step_err = step_err.max((y[0] - (w * t).cos()).abs()),
            )
            .unwrap();
        assert_eq!(sol.status, Status::Finished);
        assert!(
            dense_err <= 2.5 * rtol * periods,
            "rtol {rtol}: dense error {dense_err}"
        );
        assert!(
            dense_err <= 2.0 * step_err,
            "rtol {rtol}: dense {dense_err} vs steps {step_err}"
        );
        // The steps are far coarser than the grid, so the grid really tests interpolation.
        assert!(sol.stats.steps * 5 < 16_000, "{:?}", sol.stats);
        errs.push(dense_err);
    }
    let p = log_slope(&tols, &errs);
    assert!((0.9..=1.1).contains(&p), "slope {p}, errors {errs:?}");
}

/// Energy E = (v^2 + w^2 x^2)/2 of the undamped oscillator is conserved by the flow; DOPRI5
/// is not symplectic, so E drifts with the global error, linearly in time: the oscillator
/// test above shows about 2.5 rtol per period (twice the amplitude error); 1.1e-8 is observed
/// here over 100 periods at rtol 1e-10. Bound: 5 rtol per period.
#[test]
fn energy_of_conservative_oscillator_conserved_to_tolerance() {
    let w = 3.0;
    let rtol = 1e-10;
    let s = dopri(rtol, 1e-12);
    let mut f = oscillator(w);
    let energy = |y: &[f64; 2]| 0.5 * (y[1] * y[1] + w * w * y[0] * y[0]);
    let y0 = [0.3, -1.2];
    let e0 = energy(&y0);
    let periods = 100.0;
    let t_end = periods * 2.0 * PI / w;
    let mut worst: f64 = 0.0;
    let sol = s
        .integrate(
            &mut f,
            (0.0, t_end),
            &y0,
            Grid::Steps,
            &mut |_t: f64, y: &[f64; 2]| worst = worst.max((energy(y) / e0 - 1.0).abs()),
        )
        .unwrap();
    assert_eq!(sol.status, Status::Finished);
    assert!(worst <= 5.0 * rtol * periods, "relative drift {worst}");
}

/// Classical RK4 has order 4 (Hairer I, Sec. II.1): on the oscillator with w = 1 over one
/// period, halving h divides the error at the end by 16; the observed order over
/// h = T/25 ... T/200 must be within 0.15 of 4. The Hermite output between steps has the
/// same order (its O(h^4) error at a fixed time), within 0.3 of 4.
#[test]
fn rk4_observed_order_is_four() {
    let t_end = 2.0 * PI;
    let times = [1.0, 2.5, 4.0]; // not on the step grids below
    let mut end_errs = Vec::new();
    let mut mid_errs = Vec::new();
    for n in [25, 50, 100, 200] {
        let rk = Rk4::new(t_end / n as f64).unwrap();
        let mut f = oscillator(1.0);
        let mut mid: f64 = 0.0;
        let sol = rk
            .integrate(
                &mut f,
                (0.0, t_end),
                &[1.0, 0.0],
                Grid::Times(&times),
                &mut |t: f64, y: &[f64; 2]| mid = mid.max((y[0] - t.cos()).abs()),
            )
            .unwrap();
        assert_eq!(sol.status, Status::Finished);
        assert_eq!(sol.stats.steps, n);
        assert_eq!(sol.stats.evaluations, 4 * n + 1);
        assert_eq!(sol.t, t_end);
        end_errs.push((sol.y[0] - 1.0).abs().max(sol.y[1].abs()));
        mid_errs.push(mid);
    }
    for w in end_errs.windows(2) {
        let p = (w[0] / w[1]).log2();
        assert!((p - 4.0).abs() <= 0.15, "order {p}, errors {end_errs:?}");
    }
    for w in mid_errs.windows(2) {
        let p = (w[0] / w[1]).log2();
        assert!(
            (p - 4.0).abs() <= 0.3,
            "Hermite order {p}, errors {mid_errs:?}"
        );
    }
}

/// The last RK4 step is shortened to end exactly on t_end; Grid::Steps gives t0 and each step
/// end.
#[test]
fn rk4_steps_grid_and_short_last_step() {
    let rk = Rk4::new(0.3).unwrap();
    let mut f = |_t: f64, _y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = 1.0;
    let mut ts = Vec::new();
    let sol = rk
        .integrate(
            &mut f,
            (0.0, 1.0),
            &[0.0],
            Grid::Steps,
            &mut |t: f64, _: &[f64; 1]| ts.push(t),
        )
        .unwrap();
    assert_eq!(ts.len(), 5);
    assert_eq!(ts[4], 1.0);
    assert!((ts[3] - 0.9).abs() < 1e-15);
    // y' = 1 is integrated exactly.
    assert!((sol.y[0] - 1.0).abs() < 1e-15);
}

/// Two masses in a chain, wall -k1- m1 -k2- m2, with a soft spring k1 = 1 N/m and a stiff
/// one k2 = 1e6 N/m (m = 1 kg; k/m = 1e6 as in the stiff tyre and bump-stop springs of the
/// models): eigenfrequencies 0.707 and 1414 rad/s. The closed form is the modal solution
/// with the eigenvectors of the 2x2 stiffness matrix (Meirovitch, *Fundamentals of
/// Vibrations*, Sec. 7.4). Both modes are excited (the stiff spring starts stretched by
/// 1 mm) and the 450 fast periods over 2 s must be resolved: error of positions within
/// 2.5 rtol per fast period times the position amplitude (the bound of the oscillator test)
/// and the step count within 1.5 times that of a lone oscillator at the fast frequency at
/// the same tolerance (the stiff mode sets the step; the soft one must not cost more).
#[test]
fn stiff_spring_chain_is_resolved() {
    let (k1, k2) = (1.0_f64, 1e6_f64);
    // Eigenvalues of K = [[k1 + k2, -k2], [-k2, k2]]; the small one from the determinant
    // to avoid cancellation.
    let tr = k1 + 2.0 * k2;
    let l_fast = 0.5 * (tr + (tr * tr - 4.0 * k1 * k2).sqrt());
    let l_slow = k1 * k2 / l_fast;
    let modes: Vec<(f64, [f64; 2])> = [l_slow, l_fast]
        .iter()
        .map(|&l| {
            let v = [k2, k1 + k2 - l];
            let n = (v[0] * v[0] + v[1] * v[1]).sqrt();
            (l.sqrt(), [v[0] / n, v[1] / n])
        })
        .collect();
    let x0 = [0.0, 1e-3];
    let exact = |t: f64| {
        let mut x = [0.0; 2];
        for (w, phi) in &modes {
            let q0 = phi[0] * x0[0] + phi[1] * x0[1];
            for i in 0..2 {
                x[i] += phi[i] * q0 * (w * t).cos();
            }
        }
        x
    };
    let rtol = 1e-8;
    let atol = [1e-12, 1e-12, 1e-9, 1e-9]; // positions ~1e-3 m, velocities ~1 m/s
    let s = Dopri5::new(Settings {
        atol,
        ..Settings::new(rtol, 1.0)
    })
    .unwrap();
    let mut f = |_t: f64, y: &[f64; 4], dy: &mut [f64; 4]| {
        dy[0] = y[2];
        dy[1] = y[3];
        dy[2] = -k1 * y[0] + k2 * (y[1] - y[0]);
        dy[3] = -k2 * (y[1] - y[0]);
    };
    let t_end = 2.0;
    let mut worst: f64 = 0.0;
    let sol = s
        .integrate(
            &mut f,
            (0.0, t_end),
            &[x0[0], x0[1], 0.0, 0.0],
            Grid::Uniform {
                start: 0.0,
                dt: 1e-3,
            },
            &mut |t: f64, y: &[f64; 4]| {
                let x = exact(t);
                worst = worst.max((y[0] - x[0]).abs()).max((y[1] - x[1]).abs());
            },
        )
        .unwrap();
    assert_eq!(sol.status, Status::Finished);
    let fast_periods = t_end * modes[1].0 / (2.0 * PI);
    assert!(
        worst <= 2.5 * rtol * fast_periods * 1e-3,
        "position error {worst} m over {fast_periods} fast periods"
    );
    // A lone oscillator at the fast frequency, amplitude and tolerances alike.
    let lone = Dopri5::new(Settings {
        atol: [1e-12, 1e-9],
        ..Settings::new(rtol, 1.0)
    })
    .unwrap();
    let mut g = oscillator(modes[1].0);
    let reference = lone
        .integrate(
            &mut g,
            (0.0, t_end),
            &[1e-3, 0.0],
            Grid::None,
            &mut NoOutput,
        )
        .unwrap();
    assert!(
        sol.stats.steps as f64 <= 1.5 * reference.stats.steps as f64,
        "chain {:?}, lone oscillator {:?}",
        sol.stats,
        reference.stats
    );
}

/// A system with state: counts its own evaluations, which must equal the reported count
/// (1 at t0 + 1 for the initial-step estimate + 6 per attempted step, FSAL).
#[test]
fn evaluation_count_matches_a_counting_system() {
    struct Counting {
        calls: u64,
    }
    impl System<2> for Counting {
        fn rhs(&mut self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
            self.calls += 1;
            dy[0] = y[1];
            dy[1] = -y[0] - 0.1 * y[1];
        }
    }
    let mut sys = Counting { calls: 0 };
    let sol = dopri(1e-6, 1e-9)
        .integrate(
            &mut sys,
            (0.0, 20.0),
            &[1.0, 0.0],
            Grid::None,
            &mut NoOutput,
        )
        .unwrap();
    assert_eq!(sol.stats.evaluations, sys.calls);
    assert_eq!(
        sol.stats.evaluations,
        2 + 6 * (sol.stats.steps + sol.stats.rejected)
    );
}

/// Continuing a run from its end with the proposed step `h_next` gives the same result as
/// one run over the whole span, to the tolerance (the two step sequences differ, so the
/// results agree to the global error, 1e-8 here, not bit for bit).
#[test]
fn piecewise_run_matches_single_run() {
    let s = dopri(1e-9, 1e-12);
    let mut f = |t: f64, y: &[f64; 2], dy: &mut [f64; 2]| {
        dy[0] = y[1];
        dy[1] = -y[0] - 0.2 * y[1] + (2.0 * t).sin();
    };
    let whole = s
        .integrate(&mut f, (0.0, 10.0), &[1.0, 0.0], Grid::None, &mut NoOutput)
        .unwrap();
    let mut part: Solution<2> = s
        .integrate(&mut f, (0.0, 3.0), &[1.0, 0.0], Grid::None, &mut NoOutput)
        .unwrap();
    for (a, b) in [(3.0, 6.5), (6.5, 10.0)] {
        let cont = Dopri5::new(Settings {
            h_init: Some(part.h_next),
            ..*s.settings()
        })
        .unwrap();
        part = cont
            .integrate(&mut f, (a, b), &part.y, Grid::None, &mut NoOutput)
            .unwrap();
    }
    assert_eq!(part.t, 10.0);
    for i in 0..2 {
        assert!(
            (part.y[i] - whole.y[i]).abs() < 1e-8,
            "{:?} {:?}",
            part.y,
            whole.y
        );
    }
}

/// y' = t^3 has the quartic solution t^4/4, which both the fifth-order step (quadrature
/// conditions up to sum b c^4 = 1/5) and the fourth-order dense output reproduce exactly, so
/// any tolerance gives it to rounding: 1e-13 relative to max |y| = 4.
#[test]
fn polynomial_solution_is_exact() {
    let s = Dopri5::new(Settings::<1>::new(1e-3, 1e-3)).unwrap();
    let mut f = |t: f64, _y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = t.powi(3);
    let mut worst: f64 = 0.0;
    s.integrate(
        &mut f,
        (0.0, 2.0),
        &[0.0],
        Grid::Uniform {
            start: 0.0,
            dt: 0.05,
        },
        &mut |t: f64, y: &[f64; 1]| worst = worst.max((y[0] - t.powi(4) / 4.0).abs()),
    )
    .unwrap();
    assert!(worst <= 1e-13 * 4.0, "{worst}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Random linear systems y' = A y (3x3, entries in [-2, 2], shifted by -2 I so most are
    /// stable) against the matrix exponential y(1) = exp(A) y0 (nalgebra, Pade with scaling
    /// and squaring, accurate to ~1e-14 here). Over one time unit the global error of DOPRI5
    /// is about rtol times the size of the solution (tolerance proportionality, see the decay
    /// test; at most 0.15 rtol is observed); the bound is 10 rtol * max(|y|_max over the run, 1).
    #[test]
    fn random_linear_systems_match_matrix_exponential(
        a in proptest::collection::vec(-2.0..2.0_f64, 9),
        y0 in proptest::collection::vec(-1.0..1.0_f64, 3),
    ) {
        let m = SMatrix::<f64, 3, 3>::from_row_slice(&a) - 2.0 * SMatrix::<f64, 3, 3>::identity();
        let y0v = SVector::<f64, 3>::from_column_slice(&y0);
        let exact = m.exp() * y0v;
        let s = Dopri5::new(Settings::<3>::new(1e-9, 1e-12)).unwrap();
        let mut f = |_t: f64, y: &[f64; 3], dy: &mut [f64; 3]| {
            let v = m * SVector::<f64, 3>::from_column_slice(y);
            dy.copy_from_slice(v.as_slice());
        };
        let mut scale: f64 = 1.0;
        let sol = s
            .integrate(&mut f, (0.0, 1.0), &[y0[0], y0[1], y0[2]], Grid::Steps,
                &mut |_t: f64, y: &[f64; 3]| scale = y.iter().fold(scale, |s, v| s.max(v.abs())))
            .unwrap();
        prop_assert_eq!(sol.status, Status::Finished);
        for i in 0..3 {
            prop_assert!((sol.y[i] - exact[i]).abs() <= 1e-8 * scale,
                "component {}: {} vs {}", i, sol.y[i], exact[i]);
        }
    }
}

/// The 3-DOF vertical chain of the bench (rider 24 kg, chassis 57 kg, wheel 12 kg; springs
/// 26464, 15961, 150000 N/m; dampers 483, 966, 100 Ns/m; thesis Table A.3.1), released at
/// -1 m/s, over 5 s at the bench settings (rtol 1e-6, atol 1e-9) with 1600 Hz output, against
/// the exact samples y_{k+1} = exp(A dt) y_k (nalgebra's matrix exponential of the 6x6
/// first-order system over one sample, ||A dt|| ~ 10, so the reference is accurate to
/// ~1e-13). Bound: 10 rtol times the largest state magnitude (1 m/s), since the problem is
/// damped and the error does not accumulate (decay test).
#[test]
fn three_dof_chain_matches_matrix_exponential_at_1600_hz() {
    let m = [24.0, 57.0, 12.0];
    let k = [26464.0, 15961.0, 150000.0];
    let c = [483.0, 966.0, 100.0];
    let chain = |p: [f64; 3]| {
        SMatrix::<f64, 3, 3>::new(
            p[0],
            -p[0],
            0.0,
            -p[0],
            p[0] + p[1],
            -p[1],
            0.0,
            -p[1],
            p[1] + p[2],
        )
    };
    let minv = SMatrix::<f64, 3, 3>::from_diagonal(&SVector::<f64, 3>::new(
        1.0 / m[0],
        1.0 / m[1],
        1.0 / m[2],
    ));
    let mut a = SMatrix::<f64, 6, 6>::zeros();
    a.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&SMatrix::<f64, 3, 3>::identity());
    a.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(-minv * chain(k)));
    a.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(-minv * chain(c)));
    let fs = 1600.0;
    let phi = (a / fs).exp();
    let y0 = [0.0, 0.0, 0.0, -1.0, -1.0, -1.0];
    let mut f = |_t: f64, y: &[f64; 6], dy: &mut [f64; 6]| {
        let v = a * SVector::<f64, 6>::from_column_slice(y);
        dy.copy_from_slice(v.as_slice());
    };
    let rtol = 1e-6;
    let s = Dopri5::new(Settings::<6>::new(rtol, 1e-9)).unwrap();
    let mut exact = SVector::<f64, 6>::from_column_slice(&y0);
    let mut worst: f64 = 0.0;
    let mut n = 0;
    let sol = s
        .integrate(
            &mut f,
            (0.0, 5.0),
            &y0,
            Grid::Uniform {
                start: 0.0,
                dt: 1.0 / fs,
            },
            &mut |_t: f64, y: &[f64; 6]| {
                for i in 0..6 {
                    worst = worst.max((y[i] - exact[i]).abs());
                }
                exact = phi * exact;
                n += 1;
            },
        )
        .unwrap();
    assert_eq!(sol.status, Status::Finished);
    assert_eq!(n, 8001);
    assert!(worst <= 10.0 * rtol, "worst error {worst}");
    // Far fewer steps than samples: the output rate does not set the step.
    assert!(sol.stats.steps < 2000, "{:?}", sol.stats);
}
