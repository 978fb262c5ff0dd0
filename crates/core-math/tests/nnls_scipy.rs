//! The ten problems of SciPy's `scipy/optimize/tests/test_nnls.py` (data and provenance:
//! `shared/data/nnls/README.md`; inputs and `x`, `rnorm` recorded from SciPy 1.17.1, whose
//! `nnls` is a C translation of Lawson & Hanson's Fortran `NNLS`).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check
use crate::nnls_support;

use core_math::nnls::{NnlsOptions, NnlsSolution, NnlsStatus, nnls, nnls_fixed};
use nnls_support::{check_kkt, column_norms};

struct Case {
    test: String,
    a: Vec<f64>,
    m: usize,
    n: usize,
    b: Vec<f64>,
    x_scipy: Vec<f64>,
    rnorm_scipy: f64,
}

/// The cases, or `None` (with a message) when the shared data folder is absent.
fn load() -> Option<Vec<Case>> {
    let path = workspace_tests::shared_data(
        env!("CARGO_MANIFEST_DIR"),
        "nnls/scipy_test_nnls_cases.json",
    )?;
    let text = std::fs::read_to_string(&path).expect("readable");
    let v: serde_json::Value = serde_json::from_str(&text).expect("valid JSON");
    let floats = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .expect("array")
            .iter()
            .map(|x| x.as_f64().expect("number"))
            .collect()
    };
    let cases: Vec<Case> = v["cases"]
        .as_array()
        .expect("cases")
        .iter()
        .map(|c| {
            let rows = c["A"].as_array().expect("A");
            let m = rows.len();
            let n = rows.first().map_or(0, |r| r.as_array().expect("row").len());
            let a: Vec<f64> = rows.iter().flat_map(floats).collect();
            assert_eq!(a.len(), m * n, "{}: ragged A", c["test"]);
            // Every recorded call used the defaults (maxiter = 3n), as we do.
            assert!(c["kwargs"].as_object().expect("kwargs").is_empty());
            Case {
                test: c["test"].as_str().expect("test").to_string(),
                a,
                m,
                n,
                b: floats(&c["b"]),
                x_scipy: floats(&c["x_scipy"]),
                rnorm_scipy: c["rnorm_scipy"].as_f64().expect("rnorm"),
            }
        })
        .collect();
    assert_eq!(cases.len(), 10);
    Some(cases)
}

/// Problems whose minimiser is not unique, so that only rnorm and the KKT conditions are
/// compared: `gh21021_ex1` (5 x 8, consistent, rnorm = 0: a 3-dimensional null space) and
/// `gh_22791_32bit` (5 x 12 with two zero rows, rank <= 3). Every other case has full
/// column rank and hence a unique minimiser, except `test_nnls_wide` (100 x 120, a
/// 20-dimensional null space): there SciPy's test asserts the planted solution to 1e-10,
/// i.e. relies on no null-space direction keeping the 60 zero entries non-negative; for a
/// rotation-invariant random A that fails with probability
/// 2^-59 sum_{k<20} C(59, k) < 1 % (Wendel's theorem), so its x is compared too.
const NON_UNIQUE: [&str; 2] = ["test_nnls_gh21021_ex1", "test_gh_22791_32bit"];

fn rounding_scale(c: &Case, x: &[f64]) -> f64 {
    // eps (m + n) (|b| + sum_k |a_k| |x_k|): the size of rounding errors in the residual of
    // a backward-stable solve (see nnls_support::kkt_scale).
    let bn = c.b.iter().map(|v| v * v).sum::<f64>().sqrt();
    let ax: f64 = column_norms(&c.a, c.m, c.n)
        .iter()
        .zip(x)
        .map(|(cn, x)| cn * x.abs())
        .sum();
    f64::EPSILON * (c.m + c.n) as f64 * (bn + ax)
}

/// x and rnorm against SciPy, and the KKT conditions.
///
/// Tolerances: rnorm to 10 x the rounding scale of the residual (both solvers are backward
/// stable; consistent problems have rnorm ~ 1e-14 in both, which is pure rounding). x (for
/// the unique cases) to 1e-9 (|x|_inf + 1): both codes run the same Lawson-Hanson pivoting
/// and reach the same passive set, so they differ by rounding amplified by the condition of
/// the passive columns; measured differences are <= 1.1e-14 absolute (7.5 in |x|_inf).
/// KKT with 10 x the rounding scale (measured worst ratio 0.07).
#[test]
fn scipy_cases_general_solver() {
    let Some(cases) = load() else { return };
    for c in &cases {
        let s = nnls(&c.a, c.m, c.n, &c.b, &NnlsOptions::default()).unwrap();
        check_against_scipy(c, &s);
    }
}

fn check_against_scipy(c: &Case, s: &NnlsSolution) {
    assert_eq!(s.status, NnlsStatus::Converged, "{}", c.test);
    let scale = rounding_scale(c, &s.x);
    assert!(
        (s.rnorm - c.rnorm_scipy).abs() <= 10.0 * scale,
        "{}: rnorm {} vs scipy {} (allowed {:e})",
        c.test,
        s.rnorm,
        c.rnorm_scipy,
        10.0 * scale
    );
    if !NON_UNIQUE.contains(&c.test.as_str()) {
        let xmax = c.x_scipy.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (j, (x, xs)) in s.x.iter().zip(&c.x_scipy).enumerate() {
            assert!(
                (x - xs).abs() <= 1e-9 * (xmax + 1.0),
                "{}: x[{j}] = {x} vs scipy {xs}",
                c.test
            );
        }
    }
    if let Err(e) = check_kkt(&c.a, c.m, c.n, &c.b, s, 10.0) {
        panic!("{}: {e}", c.test);
    }
}

/// gh-20302 (89 x 5, column norms from 0.4 to 2e13), the answer printed in SciPy's test:
/// x = [0.61124315, 8.22262829, 0, 0, 0] (to half a unit of the 8th decimal printed),
/// rnorm = 1.0556460808977297 (to 1e-13: rounding of a residual of size 1 with |b| = 9.4).
/// A tolerance on the dual scaled by the global |A|_1 (MATLAB's) stops this one early.
#[test]
fn gh20302_known_answer() {
    let Some(cases) = load() else { return };
    let c = cases
        .iter()
        .find(|c| c.test == "test_nnls_gh20302")
        .expect("case present");
    let s = nnls(&c.a, c.m, c.n, &c.b, &NnlsOptions::default()).unwrap();
    let expected = [0.61124315, 8.22262829, 0.0, 0.0, 0.0];
    for (x, e) in s.x.iter().zip(expected) {
        assert!((x - e).abs() <= 5e-9, "{:?}", s.x);
    }
    assert_eq!(&s.x[2..], &[0.0; 3]);
    assert!((s.rnorm - 1.0556460808977297).abs() < 1e-13, "{}", s.rnorm);
}

fn fixed<const M: usize, const N: usize>(c: &Case) -> NnlsSolution<Vec<f64>> {
    assert_eq!((c.m, c.n), (M, N), "{}", c.test);
    let mut a = [[0.0; N]; M];
    for (i, row) in a.iter_mut().enumerate() {
        row.copy_from_slice(&c.a[i * N..(i + 1) * N]);
    }
    let b: [f64; M] = c.b.as_slice().try_into().unwrap();
    let s = nnls_fixed(&a, &b, &NnlsOptions::default()).unwrap();
    NnlsSolution {
        x: s.x.to_vec(),
        rnorm: s.rnorm,
        dual: s.dual.to_vec(),
        iterations: s.iterations,
        status: s.status,
        tol: s.tol,
    }
}

/// The fixed-size solver on the cases of a size it is meant for (the normal-equation path
/// where the passive columns are well enough conditioned, the QR path otherwise, e.g. for
/// gh-20302 with column norms 0.4 .. 2e13): the same checks and tolerances as
/// [`scipy_cases_general_solver`].
#[test]
fn scipy_cases_fixed_solver() {
    let Some(cases) = load() else { return };
    let mut compared = 0;
    for c in &cases {
        let s = match (c.m, c.n) {
            (5, 12) => fixed::<5, 12>(c),
            (5, 5) => fixed::<5, 5>(c),
            (89, 5) => fixed::<89, 5>(c),
            (5, 8) => fixed::<5, 8>(c),
            (4, 2) => fixed::<4, 2>(c),
            (25, 5) => fixed::<25, 5>(c),
            (50, 10) => fixed::<50, 10>(c),
            _ => continue, // 67 x 67, 68 x 68, 100 x 120: not the fixed solver's use
        };
        check_against_scipy(c, &s);
        compared += 1;
    }
    assert_eq!(compared, 7);
}
