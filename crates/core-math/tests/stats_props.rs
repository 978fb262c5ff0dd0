//! Known answers and properties of `core_math::stats`.
//!
//! Reference values marked "numpy 2.4" were computed with numpy 2.4.6
//! (`np.quantile`, `np.var`, `np.corrcoef`); the others are worked by hand in the comments.
#![allow(clippy::unwrap_used, clippy::expect_used)]
// tests: a panic is a failed check

// Index loops over small matrices read more clearly than iterator chains here.
#![allow(clippy::needless_range_loop)]

use approx::assert_relative_eq;
use core_math::Error;
use core_math::stats::{
    Ecdf, RunningMoments, mean, pearson, pearson_matrix, population_std_dev, population_variance,
    quantile, quantiles, std_dev, variance,
};
use proptest::prelude::*;

const X7: [f64; 7] = [0.3, -1.2, 4.5, 2.2, 0.0, 7.1, -3.3];

// ---------- quantiles ----------

/// Hand computation of type 7 for [1, 2, 3, 4]: h = 3p, Q = x[floor h] + frac(h) * 1.
#[test]
fn quantile_type7_by_hand() {
    let x = [1.0, 2.0, 3.0, 4.0];
    for (p, q) in [
        (0.0, 1.0),
        (0.25, 1.75),
        (0.5, 2.5),
        (0.75, 3.25),
        (1.0, 4.0),
    ] {
        assert_eq!(quantile(&x, p).unwrap(), q, "p = {p}");
    }
}

/// numpy 2.4: np.quantile([0.3, -1.2, 4.5, 2.2, 0.0, 7.1, -3.3], ps) (default 'linear').
/// The same interpolation formula is used, so the results agree to the last bit.
#[test]
fn quantile_matches_numpy_linear() {
    let ps = [0.0, 0.1, 0.25, 0.33, 0.5, 0.75, 0.9, 1.0];
    let np = [
        -3.3,
        -2.0399999999999996,
        -0.6,
        -0.02400000000000002,
        0.3,
        3.35,
        5.540000000000001,
        7.1,
    ];
    let all = quantiles(&X7, &ps).unwrap();
    let cdf = Ecdf::new(&X7).unwrap();
    for ((&p, &q), &qa) in ps.iter().zip(&np).zip(&all) {
        assert_eq!(quantile(&X7, p).unwrap(), q, "quantile p = {p}");
        assert_eq!(qa, q, "quantiles p = {p}");
        assert_eq!(cdf.quantile(p).unwrap(), q, "Ecdf::quantile p = {p}");
    }
}

#[test]
fn quantile_single_sample_and_sorted_input() {
    assert_eq!(quantile(&[2.5], 0.3).unwrap(), 2.5);
    let mut s = X7.to_vec();
    s.sort_by(f64::total_cmp);
    assert_eq!(quantile(&s, 0.33).unwrap(), quantile(&X7, 0.33).unwrap());
}

#[test]
fn quantile_rejects_empty_sample() {
    assert!(matches!(quantile(&[], 0.5), Err(Error::InvalidInput(_))));
}

#[test]
fn quantile_rejects_nan_sample() {
    let e = quantile(&[1.0, f64::NAN], 0.5).unwrap_err();
    assert!(matches!(e, Error::NonFinite { index: 1, .. }));
}

#[test]
fn quantile_rejects_p_outside_unit_interval() {
    for p in [-0.01, 1.01, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(
                quantile(&X7, p),
                Err(Error::InvalidParameter { name: "p", .. })
            ),
            "{p}"
        );
        assert!(quantiles(&X7, &[0.5, p]).is_err());
        assert!(Ecdf::new(&X7).unwrap().quantile(p).is_err());
        assert!(Ecdf::new(&X7).unwrap().inverse(p).is_err());
    }
}

// ---------- ECDF ----------

#[test]
fn ecdf_known_values() {
    // sample {1, 2, 2, 3}: F = 0 below 1, 1/4 on [1, 2), 3/4 on [2, 3), 1 from 3 on
    let c = Ecdf::new(&[3.0, 2.0, 1.0, 2.0]).unwrap();
    assert_eq!(c.eval(0.999), 0.0);
    assert_eq!(c.eval(1.0), 0.25);
    assert_eq!(c.eval(1.5), 0.25);
    assert_eq!(c.eval(2.0), 0.75);
    assert_eq!(c.eval(3.0), 1.0);
    assert_eq!(c.eval(f64::INFINITY), 1.0);
    assert_eq!(c.eval(f64::NEG_INFINITY), 0.0);
    assert!(c.eval(f64::NAN).is_nan());
    // generalised inverse: smallest x with F(x) >= p
    assert_eq!(c.inverse(0.0).unwrap(), 1.0);
    assert_eq!(c.inverse(0.25).unwrap(), 1.0);
    assert_eq!(c.inverse(0.26).unwrap(), 2.0);
    assert_eq!(c.inverse(0.75).unwrap(), 2.0);
    assert_eq!(c.inverse(0.76).unwrap(), 3.0);
    assert_eq!(c.inverse(1.0).unwrap(), 3.0);
    assert_eq!((c.min(), c.max(), c.len()), (1.0, 3.0, 4));
    assert!(!c.is_empty());
    assert_eq!(c.sorted(), &[1.0, 2.0, 2.0, 3.0]);
}

#[test]
fn ecdf_rejects_empty_and_nonfinite() {
    assert!(Ecdf::new(&[]).is_err());
    assert!(matches!(
        Ecdf::new(&[0.0, f64::INFINITY]),
        Err(Error::NonFinite { index: 1, .. })
    ));
}

/// Thesis 5.2.2: the knee velocities are the 0.25 / 0.75 points of the suspension-velocity
/// CDF. For a large symmetric sample (standard normal, 88,000 samples as a log of 55 s at
/// 1600 Hz) the quartiles approach +-0.6745 (the normal quartile, Phi^-1(0.75) = 0.67449),
/// and the median approaches 0 as the thesis notes. Tolerance 0.02: the standard error of a
/// sample quartile is sqrt(p(1-p)/n)/phi(q) = 0.0046 for n = 88,000; 0.02 is over 4 of them.
#[test]
fn knee_velocities_from_normal_sample_quartiles() {
    let mut s = core_math::rng::RandomStream::new(2020, 522);
    let v: Vec<f64> = (0..88_000).map(|_| s.normal()).collect();
    let c = Ecdf::new(&v).unwrap();
    let (q1, q2, q3) = (
        c.quantile(0.25).unwrap(),
        c.quantile(0.5).unwrap(),
        c.quantile(0.75).unwrap(),
    );
    assert!((q1 + 0.67449).abs() < 0.02, "{q1}");
    assert!((q3 - 0.67449).abs() < 0.02, "{q3}");
    assert!(q2.abs() < 0.02, "{q2}");
    // the CDF at the quartiles is the quartile probability to within one sample
    assert!((c.eval(q1) - 0.25).abs() <= 1.0 / 88_000.0);
    // types 1 and 7 differ by less than a sample spacing here
    assert!((c.inverse(0.25).unwrap() - q1).abs() < 1e-3);
}

// ---------- moments ----------

/// numpy 2.4: np.mean, np.var(ddof=1), np.var (ddof=0) of X7. Tolerance 4 eps relative:
/// different summation orders round differently.
#[test]
fn moments_match_numpy() {
    assert_relative_eq!(mean(&X7).unwrap(), 1.3714285714285717, max_relative = 4e-16);
    assert_relative_eq!(
        variance(&X7).unwrap(),
        12.459047619047618,
        max_relative = 1e-15
    );
    assert_relative_eq!(
        population_variance(&X7).unwrap(),
        10.679183673469387,
        max_relative = 1e-15
    );
    assert_relative_eq!(
        std_dev(&X7).unwrap(),
        12.459047619047618_f64.sqrt(),
        max_relative = 1e-15
    );
    assert_relative_eq!(
        population_std_dev(&X7).unwrap(),
        10.679183673469387_f64.sqrt(),
        max_relative = 1e-15
    );
}

/// Wikipedia's standard-deviation example {2, 4, 4, 4, 5, 5, 7, 9}: mean 5, population
/// variance 4, sample variance 32/7.
#[test]
fn moments_textbook_example() {
    let x = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
    assert_eq!(mean(&x).unwrap(), 5.0);
    assert_eq!(population_variance(&x).unwrap(), 4.0);
    assert_relative_eq!(variance(&x).unwrap(), 32.0 / 7.0, max_relative = 1e-15);
}

/// A large offset does not destroy the variance (the naive one-pass formula loses all digits
/// here): {1e9 + 4, 1e9 + 7, 1e9 + 13, 1e9 + 16} has sample variance 30 as {4, 7, 13, 16}.
#[test]
fn variance_survives_large_offset() {
    let x = [1e9 + 4.0, 1e9 + 7.0, 1e9 + 13.0, 1e9 + 16.0];
    assert_eq!(variance(&x).unwrap(), 30.0);
    let mut m = RunningMoments::new();
    for &v in &x {
        m.push(v).unwrap();
    }
    assert_eq!(m.variance(), Some(30.0));
}

#[test]
fn moments_reject_short_and_nonfinite() {
    assert!(mean(&[]).is_err());
    assert!(variance(&[1.0]).is_err());
    assert_eq!(population_variance(&[1.0]).unwrap(), 0.0);
    assert!(matches!(
        mean(&[1.0, f64::NAN]),
        Err(Error::NonFinite { index: 1, .. })
    ));
    let mut m = RunningMoments::new();
    assert!(m.push(f64::NAN).is_err());
    assert_eq!(m.count(), 0);
    assert_eq!(m.mean(), None);
    assert_eq!(m.variance(), None);
}

// ---------- Pearson ----------

/// Hand computation: x = [1..5], y = [2, 4, 5, 4, 5]; deviations [-2,-1,0,1,2] and
/// [-2,0,1,0,1]; Sxy = 6, Sxx = 10, Syy = 6; r = 6 / sqrt(60).
#[test]
fn pearson_by_hand() {
    let r = pearson(&[1.0, 2.0, 3.0, 4.0, 5.0], &[2.0, 4.0, 5.0, 4.0, 5.0]).unwrap();
    assert_relative_eq!(r, 6.0 / 60.0_f64.sqrt(), max_relative = 2e-16);
}

/// numpy 2.4: np.corrcoef of three rows. numpy's own diagonal is 0.9999999999999998 in one
/// place and its matrix is asymmetric in the last bit; ours is exact on both counts. Off the
/// diagonal the tolerance is 4 eps relative (different rounding order).
#[test]
fn pearson_matrix_matches_numpy() {
    let a = [0.3, 1.7, 2.2, 5.9, 4.1];
    let b = [2.0, -1.0, 0.5, 3.3, 0.1];
    let c = [10.0, 8.0, 9.5, 1.0, 2.0];
    let r = pearson_matrix(&[&a, &b, &c]).unwrap();
    let np = [
        [1.0, 0.40497191231769625, -0.9362838512110211],
        [0.40497191231769625, 1.0, -0.3344735886147975],
        [-0.9362838512110212, -0.33447358861479753, 1.0],
    ];
    for i in 0..3 {
        assert_eq!(r[i][i], 1.0);
        for j in 0..3 {
            assert_relative_eq!(r[i][j], np[i][j], max_relative = 1e-15);
            assert_eq!(r[i][j], r[j][i]);
        }
    }
}

/// A constant column gives NaN in its whole row and column, diagonal included (numpy).
#[test]
fn pearson_constant_column_is_nan_row_and_column() {
    let x = [1.0, 2.0, 4.0];
    let k = [0.1, 0.1, 0.1];
    let r = pearson_matrix(&[&x, &k, &x]).unwrap();
    for i in 0..3 {
        assert!(r[1][i].is_nan() && r[i][1].is_nan(), "{i}");
    }
    assert_eq!(r[0][0], 1.0);
    assert_eq!(r[0][2], 1.0);
}

#[test]
fn pearson_rejects_no_columns() {
    assert!(matches!(pearson_matrix(&[]), Err(Error::InvalidInput(_))));
}

#[test]
fn pearson_rejects_unequal_lengths() {
    let e = pearson_matrix(&[&[1.0, 2.0, 3.0][..], &[1.0, 2.0][..]]).unwrap_err();
    assert!(matches!(
        e,
        Error::DimensionMismatch {
            expected: 3,
            got: 2,
            ..
        }
    ));
}

#[test]
fn pearson_rejects_fewer_than_two_samples() {
    assert!(matches!(
        pearson_matrix(&[&[1.0], &[2.0]]),
        Err(Error::InvalidInput(_))
    ));
}

#[test]
fn pearson_rejects_nonfinite_naming_column_and_sample() {
    let e = pearson_matrix(&[&[1.0, 2.0, 3.0], &[1.0, f64::INFINITY, 2.0]]).unwrap_err();
    // index = column * n + sample = 1 * 3 + 1
    assert!(matches!(e, Error::NonFinite { index: 4, .. }), "{e}");
}

// ---------- properties ----------

fn sample(min_len: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-10.0..10.0f64, min_len..40)
}

proptest! {
    /// The ECDF is a non-decreasing step function from 0 (below the minimum) to 1 (at the
    /// maximum), and the generalised inverse is its left inverse: F(F^-1(p)) >= p.
    #[test]
    fn ecdf_properties(x in sample(1), probes in prop::collection::vec(-12.0..12.0f64, 2..20),
                       p in 0.0..=1.0f64) {
        let c = Ecdf::new(&x).unwrap();
        let mut probes = probes;
        probes.sort_by(f64::total_cmp);
        for w in probes.windows(2) {
            prop_assert!(c.eval(w[0]) <= c.eval(w[1]));
        }
        prop_assert_eq!(c.eval(c.min() - 1e-9), 0.0);
        prop_assert_eq!(c.eval(c.max()), 1.0);
        for &v in &probes {
            let f = c.eval(v);
            prop_assert!((0.0..=1.0).contains(&f));
        }
        let xi = c.inverse(p).unwrap();
        prop_assert!(c.eval(xi) >= p);
        // and nothing smaller reaches p (for p > 0)
        if p > 0.0 {
            let below = c.sorted().iter().copied().filter(|&v| v < xi).fold(f64::NEG_INFINITY, f64::max);
            prop_assert!(below == f64::NEG_INFINITY || c.eval(below) < p);
        }
    }

    /// Type-7 quantiles are non-decreasing in p, lie in [min, max], hit both ends, and do not
    /// depend on the order of the sample.
    #[test]
    fn quantile_properties(x in sample(1), p1 in 0.0..=1.0f64, p2 in 0.0..=1.0f64,
                           seed in any::<u64>()) {
        let (lo, hi) = if p1 <= p2 { (p1, p2) } else { (p2, p1) };
        let (q_lo, q_hi) = (quantile(&x, lo).unwrap(), quantile(&x, hi).unwrap());
        prop_assert!(q_lo <= q_hi);
        let c = Ecdf::new(&x).unwrap();
        prop_assert!(q_lo >= c.min() && q_hi <= c.max());
        prop_assert_eq!(quantile(&x, 0.0).unwrap(), c.min());
        prop_assert_eq!(quantile(&x, 1.0).unwrap(), c.max());
        let mut shuffled = x.clone();
        core_math::rng::RandomStream::new(seed, 0).shuffle(&mut shuffled);
        prop_assert_eq!(quantile(&shuffled, lo).unwrap(), q_lo);
        prop_assert_eq!(c.quantile(lo).unwrap(), q_lo);
    }

    /// Streaming moments (also merged from two halves) agree with the two-pass slice
    /// functions. Tolerance 1e-12 relative to the scale of x^2 (values up to 10, so ~100):
    /// both algorithms are backward stable with errors of a few n eps.
    #[test]
    fn running_moments_agree_with_slices(x in sample(2), split in 0usize..40) {
        let mut all = RunningMoments::new();
        let (mut a, mut b) = (RunningMoments::new(), RunningMoments::new());
        let split = split.min(x.len());
        for (i, &v) in x.iter().enumerate() {
            all.push(v).unwrap();
            if i < split { a.push(v).unwrap() } else { b.push(v).unwrap() }
        }
        a.merge(&b);
        let (m, s2) = (mean(&x).unwrap(), variance(&x).unwrap());
        for r in [all, a] {
            prop_assert_eq!(r.count(), x.len() as u64);
            prop_assert!((r.mean().unwrap() - m).abs() <= 1e-12 * 10.0);
            prop_assert!((r.variance().unwrap() - s2).abs() <= 1e-12 * 100.0);
            prop_assert!((r.population_variance().unwrap() - population_variance(&x).unwrap()).abs() <= 1e-12 * 100.0);
        }
    }

    /// The correlation matrix is exactly symmetric, has a unit diagonal and |r| <= 1.
    #[test]
    fn pearson_matrix_structure(cols in prop::collection::vec(prop::collection::vec(-5.0..5.0f64, 12), 1..6)) {
        let refs: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
        let r = pearson_matrix(&refs).unwrap();
        for i in 0..cols.len() {
            prop_assert_eq!(r[i][i], 1.0); // continuous samples are never constant
            for j in 0..cols.len() {
                prop_assert_eq!(r[i][j], r[j][i]);
                prop_assert!(r[i][j].abs() <= 1.0);
            }
        }
    }

    /// y = a x + b gives r = sign(a) (to 1e-14: the centred y is a times the centred x up to
    /// a few roundings of relative size eps * |y| / std(y) <= ~100 eps for these ranges).
    #[test]
    fn pearson_perfect_linear_relation(x in sample(3), a in prop_oneof![-10.0..-0.1f64, 0.1..10.0f64],
                                       b in -10.0..10.0f64) {
        prop_assume!(variance(&x).unwrap() > 0.1);
        let y: Vec<f64> = x.iter().map(|v| a * v + b).collect();
        let r = pearson(&x, &y).unwrap();
        prop_assert!((r - a.signum()).abs() < 1e-14, "r = {}", r);
    }

    /// Invariance under affine maps of either variable: r(a x + b, c y + d) = sign(a c) r(x, y).
    /// Tolerance 1e-9: the maps add rounding of relative size eps |a x + b| / (|a| std x)
    /// <= eps * 200 / 0.03, about 1.5e-12 per entry (values <= 10, |b| <= 100, std >= 0.3).
    #[test]
    fn pearson_affine_invariance(x in sample(3), y in sample(3),
                                 a in prop_oneof![-10.0..-0.1f64, 0.1..10.0f64], b in -100.0..100.0f64,
                                 c in prop_oneof![-10.0..-0.1f64, 0.1..10.0f64], d in -100.0..100.0f64) {
        let n = x.len().min(y.len());
        let (x, y) = (&x[..n], &y[..n]);
        prop_assume!(variance(x).unwrap() > 0.1 && variance(y).unwrap() > 0.1);
        let r0 = pearson(x, y).unwrap();
        let xa: Vec<f64> = x.iter().map(|v| a * v + b).collect();
        let yc: Vec<f64> = y.iter().map(|v| c * v + d).collect();
        let r1 = pearson(&xa, &yc).unwrap();
        prop_assert!((r1 - (a * c).signum() * r0).abs() < 1e-9, "{} vs {}", r1, r0);
    }
}
