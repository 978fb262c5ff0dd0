//! Invariants of `core_math::nnls` on random problems: the KKT conditions, warm start versus
//! cold start, fixed-size versus general, and optimality against Clarabel's interior-point
//! solution of the same problem written as a QP.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check
use crate::nnls_support;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};
use core_math::nnls::{NnlsOptions, NnlsStatus, nnls, nnls_fixed, nnls_fixed_warm, nnls_warm};
use core_math::rng::{RandomStream, stream_id};
use nalgebra::{DMatrix, SMatrix};
use nnls_support::{M, N, check_kkt, column_norms, estimator_problem, kkt_scale, perturb};
use proptest::collection::vec;
use proptest::prelude::*;

const OPTS: NnlsOptions = NnlsOptions {
    max_iter: None,
    tol: None,
};

/// Options for the random problems: a cap of 10n passive-set solves instead of the
/// default 3n. The cap is a safeguard, these tests are about the optimum: badly scaled wide
/// problems warm-started from a poor point can need more than 3n (a 7 x 12 case found by
/// proptest: 30 solves cold, 37 warm). The estimator-shape tests keep the default.
fn opts_for(n: usize) -> NnlsOptions {
    NnlsOptions {
        max_iter: Some(10 * n),
        tol: None,
    }
}

/// KKT allowance in units of `nnls_support::kkt_scale`. Measured: the smallest factor that
/// passes is at most 0.07 on the SciPy problems, 0.13 on 100,000 estimator-shape problems
/// and 0.55 on 200,000 random problems drawn like [`problem`]'s; 10 leaves room without
/// hiding an error (a wrong passive set or a stale factorisation gives ratios of 1e3 and
/// more).
const KKT_C: f64 = 10.0;

/// A random row-major problem `(m, n, a, b)`: sizes 0..=12 (tall, square and wide), about a
/// fifth of the entries exactly zero, each column scaled by 10^k with |k| <= `max_exp`
/// (6 gives the spread that breaks a tolerance based on the global |A|_1), optionally the
/// last column a multiple of the first (rank deficiency), and b either random or A x_true
/// with a sparse non-negative x_true (consistent, degenerate optima).
fn problem_scaled(max_exp: i32) -> impl Strategy<Value = (usize, usize, Vec<f64>, Vec<f64>)> {
    (0usize..=12, 0usize..=12)
        .prop_flat_map(move |(m, n)| {
            let entry = prop_oneof![4 => -10.0..10.0f64, 1 => Just(0.0)];
            let xt = prop_oneof![1 => Just(0.0), 1 => 0.0..5.0f64];
            (
                Just(m),
                Just(n),
                vec(entry, m * n),
                vec(-10.0..10.0f64, m),
                vec(-max_exp..=max_exp, n),
                any::<bool>(),
                vec(xt, n),
                any::<bool>(),
            )
        })
        .prop_map(|(m, n, mut a, mut b, scales, dup, xt, consistent)| {
            if dup && n >= 2 {
                for i in 0..m {
                    a[i * n + n - 1] = -0.5 * a[i * n];
                }
            }
            for (j, k) in scales.iter().enumerate() {
                for i in 0..m {
                    a[i * n + j] *= 10f64.powi(*k);
                }
            }
            if consistent {
                for (i, bi) in b.iter_mut().enumerate() {
                    *bi = (0..n).map(|j| a[i * n + j] * xt[j]).sum();
                }
            }
            (m, n, a, b)
        })
}

fn problem() -> impl Strategy<Value = (usize, usize, Vec<f64>, Vec<f64>)> {
    problem_scaled(6)
}

/// $\tfrac12\lVert A x - b\rVert^2$.
fn objective(a: &[f64], m: usize, n: usize, b: &[f64], x: &[f64]) -> f64 {
    0.5 * (0..m)
        .map(|i| {
            let r = (0..n).map(|j| a[i * n + j] * x[j]).sum::<f64>() - b[i];
            r * r
        })
        .sum::<f64>()
}

/// Rounding scale of the residual, eps (m + n) (|b| + sum_k |a_k| |x_k|) (see
/// `nnls_support::kkt_scale`).
fn residual_scale(a: &[f64], m: usize, n: usize, b: &[f64], x: &[f64]) -> f64 {
    let bn = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    let ax: f64 = column_norms(a, m, n)
        .iter()
        .zip(x)
        .map(|(c, x)| c * x.abs())
        .sum();
    f64::EPSILON * (m + n) as f64 * (bn + ax)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// The solution satisfies the KKT conditions: x >= 0, w_P ~ 0, w_Z <= tol |a_j|,
    /// x^T w ~ 0 (checked against A^T (b - A x) recomputed here).
    #[test]
    fn kkt_conditions_hold((m, n, a, b) in problem()) {
        let s = nnls(&a, m, n, &b, &opts_for(n)).unwrap();
        prop_assert_eq!(s.status, NnlsStatus::Converged);
        if let Err(e) = check_kkt(&a, m, n, &b, &s, KKT_C) {
            prop_assert!(false, "{}", e);
        }
    }

    /// A warm start from any point reaches an optimum too: the KKT conditions hold, and the
    /// objective equals the cold start's to the accuracy those conditions imply (x itself
    /// may differ where the minimiser is not unique). By convexity, a point whose duals are
    /// within `KKT_C * kkt_scale_j` of the KKT conditions has an objective within
    /// sum_j KKT_C kkt_scale_j |x_j - x*_j| of the optimum; with the rounding of the two
    /// evaluations (residual scale s times the residual norms) that gives the allowance.
    /// A pure rnorm comparison at rounding level is too strict here: a column that is
    /// nearly in the span of the passive ones (a wide, 1e-6-scaled case found by proptest)
    /// can carry a dual below the rounding allowance and still move rnorm from 6e-10 to
    /// 2e-5 with |b| = 3e6, i.e. the objective by 2e-10 out of 6e12.
    #[test]
    fn warm_start_reaches_the_same_optimum(
        (m, n, a, b) in problem(),
        x0 in vec(prop_oneof![1 => Just(0.0), 1 => -1.0..5.0f64, 1 => 0.0..1e-9f64], 12),
    ) {
        let x0 = &x0[..n];
        let cold = nnls(&a, m, n, &b, &opts_for(n)).unwrap();
        let warm = nnls_warm(&a, m, n, &b, x0, &opts_for(n)).unwrap();
        prop_assert_eq!(cold.status, NnlsStatus::Converged);
        prop_assert_eq!(warm.status, NnlsStatus::Converged);
        if let Err(e) = check_kkt(&a, m, n, &b, &warm, KKT_C) {
            prop_assert!(false, "{}", e);
        }
        let xmax: Vec<f64> = cold.x.iter().zip(&warm.x).map(|(p, q)| p.max(*q)).collect();
        let kkt = kkt_scale(&a, m, n, &b, &xmax);
        let allowance = KKT_C
            * kkt.iter().zip(&cold.x).zip(&warm.x).map(|((k, p), q)| k * (p + q)).sum::<f64>()
            + 10.0 * residual_scale(&a, m, n, &b, &xmax) * (cold.rnorm + warm.rnorm);
        let gap = 0.5 * (warm.rnorm * warm.rnorm - cold.rnorm * cold.rnorm);
        prop_assert!(gap.abs() <= allowance,
            "warm rnorm {} cold {} (objective gap {:e} > {:e})", warm.rnorm, cold.rnorm, gap, allowance);
    }

    /// No solution of the QP is better: the NNLS objective is at most Clarabel's at its
    /// solution projected onto x >= 0 (any feasible point will do), and, when Clarabel
    /// reports `Solved` on a problem with a unique minimiser, Clarabel is at most its own
    /// accuracy worse. Column scales within 1e+-2: with 1e+-6, P = A^T A spans 24 orders of
    /// magnitude and Clarabel's `Solved` answers are off by more than its nominal 1e-8 (a
    /// 2 x 3 case gave 1.3e-3 against an exact fit), which says nothing about NNLS; the
    /// one-sided check runs on those too.
    #[test]
    fn objective_never_worse_than_clarabel((m, n, a, b) in problem_scaled(2)) {
        if m == 0 || n == 0 {
            return Ok(());
        }
        let s = nnls(&a, m, n, &b, &opts_for(n)).unwrap();
        compare_with_clarabel(&a, m, n, &b, &s.x, true)?;
    }

    /// The one-sided check (NNLS no worse than Clarabel's feasible point) on badly scaled
    /// problems.
    #[test]
    fn objective_never_worse_than_clarabel_badly_scaled((m, n, a, b) in problem()) {
        if m == 0 || n == 0 {
            return Ok(());
        }
        let s = nnls(&a, m, n, &b, &opts_for(n)).unwrap();
        compare_with_clarabel(&a, m, n, &b, &s.x, false)?;
    }
}

/// Solves min 1/2 x^T (A^T A) x - (A^T b)^T x s.t. x >= 0 with Clarabel (written as
/// -x + s = 0, s in the non-negative cone; only the upper triangle of P is read) and
/// returns its x and status.
fn clarabel_nnls(a: &[f64], m: usize, n: usize, b: &[f64]) -> (Vec<f64>, SolverStatus) {
    let mut p = vec![vec![0.0; n]; n];
    for (i, row) in p.iter_mut().enumerate() {
        for (j, pij) in row.iter_mut().enumerate().skip(i) {
            *pij = (0..m).map(|k| a[k * n + i] * a[k * n + j]).sum();
        }
    }
    let p = CscMatrix::from(&p);
    let q: Vec<f64> = (0..n)
        .map(|j| -(0..m).map(|k| a[k * n + j] * b[k]).sum::<f64>())
        .collect();
    let ac = CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), vec![-1.0; n]);
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .unwrap();
    let cones = [NonnegativeConeT(n)];
    let mut solver = DefaultSolver::new(&p, &q, &ac, &vec![0.0; n], &cones, settings).unwrap();
    solver.solve();
    (solver.solution.x.clone(), solver.solution.status)
}

/// Tolerances:
/// - one-sided (NNLS <= Clarabel): the NNLS point is optimal up to rounding, so the only
///   allowance is the rounding of the two objective evaluations and of the NNLS optimum,
///   10 (m + n) eps (|b| + sum_k |a_k| max(|x_k|, |x_cl,k|))^2 - the square of the residual
///   rounding scale;
/// - two-sided (Clarabel not much worse): Clarabel stops at relative duality gap and
///   feasibility 1e-8 (its defaults `tol_gap_rel`, `tol_feas`) of its equilibrated problem,
///   whose objective is at most 1/2 |b|^2 in size; 1e-6 (1 + 1/2 |b|^2) allows 100x for the
///   equilibration and the projection onto x >= 0. Only where the minimiser is unique and
///   bounded (full column rank, condition number <= 1e6): on a wide 1 x 5 problem with an
///   unbounded optimal ray Clarabel reported `Solved` at |x| ~ 1e10 with a residual of 1.6
///   against an exact fit (its own objective value, -823.01, lies below the true minimum
///   -790.57: cancellation at that |x|).
fn compare_with_clarabel(
    a: &[f64],
    m: usize,
    n: usize,
    b: &[f64],
    x: &[f64],
    two_sided: bool,
) -> Result<(), TestCaseError> {
    let (xc, status) = clarabel_nnls(a, m, n, b);
    let xc: Vec<f64> = xc.iter().map(|v| v.max(0.0)).collect();
    let f_nnls = objective(a, m, n, b, x);
    let f_cl = objective(a, m, n, b, &xc);
    let xmax: Vec<f64> = x.iter().zip(&xc).map(|(p, q)| p.max(*q)).collect();
    // residual_scale = eps (m + n) R with R = |b| + sum_k |a_k| max(|x_k|, |x_cl,k|).
    let r_big = residual_scale(a, m, n, b, &xmax) / (f64::EPSILON * (m + n) as f64);
    let allowance = 10.0 * (m + n) as f64 * f64::EPSILON * r_big * r_big;
    prop_assert!(
        f_nnls <= f_cl + allowance,
        "NNLS objective {f_nnls:e} > Clarabel's {f_cl:e} (+{allowance:e}), status {status:?}"
    );
    if two_sided && status == SolverStatus::Solved && condition_number(a, m, n) <= 1e6 {
        let half_b2 = 0.5 * b.iter().map(|v| v * v).sum::<f64>();
        prop_assert!(
            f_cl - f_nnls <= 1e-6 * (1.0 + half_b2),
            "Clarabel objective {f_cl:e} far above NNLS {f_nnls:e}"
        );
    }
    Ok(())
}

/// sigma_max / sigma_min of the row-major `m x n` `a` (infinite unless m >= n and the
/// columns are independent).
fn condition_number(a: &[f64], m: usize, n: usize) -> f64 {
    if m < n {
        return f64::INFINITY;
    }
    let sv = DMatrix::from_row_slice(m, n, a).singular_values();
    let (lo, hi) = sv.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &v| {
        (lo.min(v), hi.max(v))
    });
    if lo > 0.0 { hi / lo } else { f64::INFINITY }
}

fn flat(a: &[[f64; N]; M]) -> Vec<f64> {
    a.as_flattened().to_vec()
}

/// Condition number of the 10 x 5 `a`, from the eigenvalues of A^T A (accurate enough for
/// a tolerance: kappa up to 1e6 keeps the smallest eigenvalue to ~1e-4 relative).
fn kappa(a: &[[f64; N]; M]) -> f64 {
    let am = SMatrix::<f64, M, N>::from_row_slice(a.as_flattened());
    let ev = (am.transpose() * am).symmetric_eigen().eigenvalues;
    let (lo, hi) = ev.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &v| {
        (lo.min(v), hi.max(v))
    });
    (hi / lo).sqrt()
}

/// Bound on the difference of two backward-stable solutions of the same full-rank
/// least-squares problem (Higham, Accuracy and Stability, 2nd ed., Thm 20.1, with relative
/// backward error 10 (m + n) eps, twice because both solutions carry it):
/// |dx| <= 20 (m+n) eps kappa (2 + (kappa + 1) |r| / (|A|_2 |x|)) |x|.
fn x_tolerance(a: &[[f64; N]; M], x: &[f64; N], rnorm: f64) -> f64 {
    let k = kappa(a);
    let am = SMatrix::<f64, M, N>::from_row_slice(a.as_flattened());
    let a2 = (am.transpose() * am)
        .symmetric_eigen()
        .eigenvalues
        .max()
        .sqrt();
    let xn = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    if xn == 0.0 {
        return 0.0;
    }
    20.0 * (M + N) as f64 * f64::EPSILON * k * (2.0 + (k + 1.0) * rnorm / (a2 * xn)) * xn
}

/// The fixed-size solver (normal equations with one refinement step, see the module docs)
/// and the general one (Householder QR) agree on the estimator's shape: x within the
/// least-squares perturbation bound of [`x_tolerance`] (the estimator's A has full column
/// rank, so the minimiser is unique), rnorm within 10x the residual rounding scale, the
/// same status, and KKT for both. Cold and warm.
#[test]
fn fixed_agrees_with_general_on_estimator_shape() {
    let mut rng = RandomStream::new(2020, stream_id(&[1]));
    let mut worst = 0.0f64;
    for k in 0..2000 {
        let (a, b) = estimator_problem(&mut rng);
        let x0 = [1.0, 0.0, 5.0, -1.0, 2.0];
        let pairs = [
            (
                nnls_fixed(&a, &b, &OPTS).unwrap(),
                nnls(&flat(&a), M, N, &b, &OPTS).unwrap(),
            ),
            (
                nnls_fixed_warm(&a, &b, &x0, &OPTS).unwrap(),
                nnls_warm(&flat(&a), M, N, &b, &x0, &OPTS).unwrap(),
            ),
        ];
        for (f, g) in &pairs {
            assert_eq!(f.status, g.status, "problem {k}");
            let tol = x_tolerance(&a, &g.x.as_slice().try_into().unwrap(), g.rnorm);
            for (xf, xg) in f.x.iter().zip(&g.x) {
                assert!(
                    (xf - xg).abs() <= tol,
                    "problem {k}: {:?} vs {:?}",
                    f.x,
                    g.x
                );
                if tol > 0.0 {
                    worst = worst.max((xf - xg).abs() / tol);
                }
            }
            let scale = residual_scale(&flat(&a), M, N, &b, &g.x);
            assert!((f.rnorm - g.rnorm).abs() <= 10.0 * scale, "problem {k}");
            check_kkt(&flat(&a), M, N, &b, f, KKT_C).unwrap();
        }
    }
    println!("worst |x_fixed - x_general| / tolerance: {worst:.2e}");
}

/// A sequence of estimator samples (each problem a 1e-3 relative perturbation of the
/// previous, the activation pattern redrawn every 200 samples): the warm start from the
/// previous solution gives the cold-start x within the least-squares perturbation bound
/// (the estimator's A has full column rank, so the minimiser is unique), satisfies KKT, and
/// needs fewer passive-set solves on average.
#[test]
fn warm_start_along_estimator_samples() {
    let mut rng = RandomStream::new(2020, stream_id(&[2]));
    let (mut a, mut b) = estimator_problem(&mut rng);
    let mut prev = nnls_fixed(&a, &b, &OPTS).unwrap().x;
    let (mut it_cold, mut it_warm) = (0usize, 0usize);
    let mut worst = 0.0f64;
    let samples = 4000;
    for k in 0..samples {
        (a, b) = if k % 200 == 199 {
            estimator_problem(&mut rng)
        } else {
            perturb(&mut rng, &a, &b, 1e-3)
        };
        let cold = nnls_fixed(&a, &b, &OPTS).unwrap();
        let warm = nnls_fixed_warm(&a, &b, &prev, &OPTS).unwrap();
        assert_eq!(cold.status, NnlsStatus::Converged);
        assert_eq!(warm.status, NnlsStatus::Converged);
        let tol = x_tolerance(&a, &cold.x, cold.rnorm);
        let dx = cold
            .x
            .iter()
            .zip(&warm.x)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(
            dx <= tol,
            "sample {k}: |x_warm - x_cold| = {dx:e} > {tol:e}"
        );
        if tol > 0.0 {
            worst = worst.max(dx / tol);
        }
        if let Err(e) = check_kkt(&flat(&a), M, N, &b, &warm, KKT_C) {
            panic!("sample {k}: {e}");
        }
        it_cold += cold.iterations;
        it_warm += warm.iterations;
        prev = warm.x;
    }
    let (mc, mw) = (
        it_cold as f64 / samples as f64,
        it_warm as f64 / samples as f64,
    );
    println!("mean iterations: cold {mc:.3}, warm {mw:.3}; worst dx/tol {worst:.2e}");
    assert!(mw < mc, "warm {mw} vs cold {mc}");
}

/// KKT on many estimator-shape problems (full rank, rows scaled 1..1e3 and 100).
#[test]
fn kkt_on_estimator_shape() {
    let mut rng = RandomStream::new(2020, stream_id(&[3]));
    for k in 0..2000 {
        let (a, b) = estimator_problem(&mut rng);
        let s = nnls_fixed(&a, &b, &OPTS).unwrap();
        assert_eq!(s.status, NnlsStatus::Converged);
        if let Err(e) = check_kkt(&flat(&a), M, N, &b, &s, KKT_C) {
            panic!("problem {k}: {e}");
        }
    }
}

/// Clarabel on the estimator's shape (the shape the thesis solves per sample).
#[test]
fn objective_never_worse_than_clarabel_on_estimator_shape() {
    let mut rng = RandomStream::new(2020, stream_id(&[4]));
    for k in 0..200 {
        let (a, b) = estimator_problem(&mut rng);
        let s = nnls_fixed(&a, &b, &OPTS).unwrap();
        if let Err(e) = compare_with_clarabel(&flat(&a), M, N, &b, &s.x, true) {
            panic!("problem {k}: {e}");
        }
    }
}

/// Regression (found by proptest): a badly scaled wide 7 x 12 problem warm-started from a
/// poor point (x0 with many entries of 1e-10, so that the initial passive set is full)
/// needs 37 passive-set solves, more than the default cap 3n = 36; cold it needs 30. The
/// cap then gives `IterationCap` with a feasible iterate no worse than the start, and
/// with a larger cap the warm start reaches the cold start's optimum.
#[test]
fn warm_start_beyond_default_cap_is_a_status() {
    let a = [
        0.001119069045798216,
        0.0,
        0.0007779216621432325,
        0.0,
        43.05465908734241,
        23033.939756742915,
        1.263094948421278,
        0.0,
        605.0760063362299,
        1.0220801373819448,
        0.0,
        2479.693210148362,
        -0.006535769596788072,
        0.0,
        -0.0002950603314781383,
        81.20428018316457,
        0.0,
        0.0,
        7.951713094262838,
        157.81399097954022,
        0.0,
        6.071141845709552,
        98.58696604641574,
        0.0,
        0.0,
        -4.522954556360792,
        0.00031583023838480464,
        -27.15248400599744,
        -29.33859106833244,
        0.0,
        6.462944983030607,
        0.0,
        0.0,
        0.2104156114087817,
        0.0,
        0.0,
        -0.0028140551391773335,
        0.0,
        0.0,
        0.0,
        66.03610554604843,
        349819.0383975586,
        -2.1877410335279084,
        -213.64760587120014,
        452.44100318173884,
        0.0,
        -38.71985994737726,
        1758.751438715851,
        -0.005890549496709251,
        8.827521885705924,
        0.00014209754098361968,
        -0.6131109219228866,
        -25.832819858156846,
        731803.17037462,
        -3.120140311816243,
        -860.7573870028192,
        121.86010605962096,
        0.0,
        -78.81563752060148,
        -9605.364415157383,
        0.002270415051327038,
        2.286515671904674,
        0.0009267890872606899,
        0.0,
        49.00506288846717,
        0.0,
        1.6012651269037708,
        -407.92305526574415,
        -83.62070917998186,
        7.47581784751351,
        0.0,
        -4902.250058823488,
        -0.007622917687763773,
        8.716197042252588,
        -0.000209503301514369,
        -18.20957275617276,
        -95.78784384704774,
        -442898.0899697799,
        0.0,
        -955.6628087348416,
        282.80007011108506,
        0.0,
        0.0,
        0.0,
    ];
    let b = [
        2488.370563348335,
        29.7596708898651,
        24.213126444114714,
        1848.9080821867935,
        488.479541743833,
        -337.2229402727346,
        1160.7636768019288,
    ];
    let x0 = [
        2.6776182272080937e-10,
        6.504018003575459e-10,
        2.988597884746739,
        3.7579641468352177e-13,
        6.55629085481747e-10,
        0.0,
        4.849032995605362e-10,
        3.0885355112975996,
        0.0,
        0.0,
        0.0,
        1.8080125810613719,
    ];
    let (m, n) = (7, 12);
    let cold = nnls(&a, m, n, &b, &OPTS).unwrap();
    assert_eq!(cold.status, NnlsStatus::Converged);
    let capped = nnls_warm(&a, m, n, &b, &x0, &OPTS).unwrap();
    assert_eq!(
        (capped.status, capped.iterations),
        (NnlsStatus::IterationCap, 3 * n)
    );
    assert!(capped.x.iter().all(|&v| v >= 0.0));
    let start: Vec<f64> = x0.iter().map(|v| v.max(0.0)).collect();
    assert!(objective(&a, m, n, &b, &capped.x) <= objective(&a, m, n, &b, &start));
    let warm = nnls_warm(&a, m, n, &b, &x0, &opts_for(n)).unwrap();
    assert_eq!(warm.status, NnlsStatus::Converged);
    check_kkt(&a, m, n, &b, &warm, KKT_C).unwrap();
    // Both are exact fits up to rounding (rnorm 7e-13 and 1e-12 with |b| = 3.4e3).
    let scale = residual_scale(&a, m, n, &b, &warm.x).max(residual_scale(&a, m, n, &b, &cold.x));
    assert!(warm.rnorm <= 10.0 * scale && cold.rnorm <= 10.0 * scale);
}

/// `nnls_fixed_diag` (A with diagonal rows below it, the estimator's layout: 5 dynamic rows,
/// 5 weighted constraint rows) equals `nnls_fixed` on the stacked 10 x 5 matrix, cold and
/// warm-started along the same drifting estimator samples as above: the same x within the
/// least-squares perturbation bound of the stacked problem, the same residual norm to
/// 1e-12 relative, and its own dual satisfies KKT for the stacked problem.
#[test]
fn diagonal_rows_equal_the_stacked_problem() {
    use core_math::nnls::nnls_fixed_diag;
    let mut rng = RandomStream::new(2021, stream_id(&[3]));
    let (mut a, mut b) = estimator_problem(&mut rng);
    let split = |a: &[[f64; N]; M]| -> ([[f64; N]; 5], [f64; N]) {
        let top: [[f64; N]; 5] = std::array::from_fn(|i| a[i]);
        let d: [f64; N] = std::array::from_fn(|j| a[5 + j][j]);
        (top, d)
    };
    let mut prev: Option<[f64; N]> = None;
    let mut warm_solves = 0;
    for k in 0..3000 {
        (a, b) = if k % 150 == 149 {
            estimator_problem(&mut rng)
        } else {
            perturb(&mut rng, &a, &b, 1e-3)
        };
        // the generator's constraint rows are diagonal; check that assumption
        for (j, row) in a[5..].iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                assert!(c == j || *v == 0.0);
            }
        }
        let (top, d) = split(&a);
        let bt: [f64; 5] = std::array::from_fn(|i| b[i]);
        assert!(b[5..].iter().all(|&v| v == 0.0));
        let want = nnls_fixed(&a, &b, &OPTS).unwrap();
        for x0 in [None, prev.as_ref()] {
            let got = nnls_fixed_diag(&top, &bt, &d, x0, &OPTS).unwrap();
            assert_eq!(got.status, NnlsStatus::Converged);
            let tol = x_tolerance(&a, &want.x, want.rnorm);
            let dx = want
                .x
                .iter()
                .zip(&got.x)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max);
            assert!(
                dx <= tol,
                "sample {k}: |x_diag - x_dense| = {dx:e} > {tol:e}"
            );
            assert!(
                (got.rnorm - want.rnorm).abs() <= 1e-12 * want.rnorm.max(1e-300) + 1e-12,
                "sample {k}: rnorm {} vs {}",
                got.rnorm,
                want.rnorm
            );
            if let Err(e) = check_kkt(&flat(&a), M, N, &b, &got, KKT_C) {
                panic!("sample {k} (warm {}): {e}", x0.is_some());
            }
            warm_solves += usize::from(x0.is_some() && got.iterations == 1);
        }
        prev = Some(
            nnls_fixed_diag(&top, &bt, &d, prev.as_ref(), &OPTS)
                .unwrap()
                .x,
        );
    }
    // the drifting samples keep their passive set: the warm path takes one solve
    assert!(warm_solves > 2500, "{warm_solves}");
}

/// Non-finite diagonal weights are an error naming them.
#[test]
fn diagonal_rows_reject_non_finite_weights() {
    use core_math::nnls::nnls_fixed_diag;
    let a = [[1.0, 0.0], [0.0, 1.0]];
    let e = nnls_fixed_diag(&a, &[1.0, 1.0], &[f64::NAN, 1.0], None, &OPTS).unwrap_err();
    assert!(e.to_string().contains("diagonal rows d"), "{e}");
}
