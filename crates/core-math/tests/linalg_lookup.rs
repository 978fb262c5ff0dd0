//! Known answers, extrapolation modes, validation rules and properties of
//! `core_math::linalg::Lookup1d`.
#![allow(clippy::unwrap_used, clippy::expect_used)]
// tests: a panic is a failed check

// Index loops over small matrices read more clearly than iterator chains here.
#![allow(clippy::needless_range_loop)]

use approx::assert_relative_eq;
use core_math::Error;
use core_math::linalg::{Extrapolation, Interpolation, Lookup1d, Lookup1dSpec};
use proptest::prelude::*;

/// A spring curve (travel [m] -> force [N]), linear then progressive (shape of thesis
/// Fig. 5.2.6; the numbers are illustrative).
const XK: [f64; 7] = [0.0, 0.02, 0.05, 0.09, 0.14, 0.2, 0.24];
const YK: [f64; 7] = [0.0, 300.0, 720.0, 1250.0, 1900.0, 3100.0, 5200.0];

fn table(i: Interpolation, e: Extrapolation) -> Lookup1d {
    Lookup1d::new(XK.to_vec(), YK.to_vec(), i, e).unwrap()
}

#[test]
fn linear_known_answers() {
    let t = table(Interpolation::Linear, Extrapolation::Error);
    for (&x, &y) in XK.iter().zip(&YK) {
        assert_eq!(t.eval(x).unwrap(), y, "knots are reproduced exactly");
    }
    // midpoint of [0.05, 0.09]: (720 + 1250) / 2
    assert_relative_eq!(t.eval(0.07).unwrap(), 985.0, max_relative = 1e-15);
    // slope on [0.14, 0.2]: 1200 / 0.06
    assert_relative_eq!(t.derivative(0.17).unwrap(), 20000.0, max_relative = 1e-13);
    // at an interior knot the right-hand slope: [0.02, 0.05] has 420 / 0.03
    assert_relative_eq!(t.derivative(0.02).unwrap(), 14000.0, max_relative = 1e-13);
    // at the last knot the last interval's slope
    assert_relative_eq!(t.derivative(0.24).unwrap(), 52500.0, max_relative = 1e-13);
    let (v, d) = t.eval_with_derivative(0.07).unwrap();
    assert_relative_eq!(v, 985.0, max_relative = 1e-15);
    assert_relative_eq!(d, 13250.0, max_relative = 1e-13);
    assert_eq!(t.domain(), (0.0, 0.24));
    assert_eq!((t.x(), t.y()), (&XK[..], &YK[..]));
    assert_eq!(t.interpolation(), Interpolation::Linear);
    assert_eq!(t.extrapolation(), Extrapolation::Error);
}

#[test]
fn extrapolation_error() {
    let t = table(Interpolation::Linear, Extrapolation::Error);
    for x in [-1e-9, 0.2400001, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(
            matches!(t.eval(x), Err(Error::InvalidParameter { name: "x", .. })),
            "{x}"
        );
        assert!(t.derivative(x).is_err());
        assert!(t.eval_near(x, &mut 0).is_err());
    }
}

#[test]
fn extrapolation_clamp() {
    let t = table(Interpolation::Linear, Extrapolation::Clamp);
    assert_eq!(t.eval(-0.1).unwrap(), 0.0);
    assert_eq!(t.eval(0.5).unwrap(), 5200.0);
    assert_eq!(t.eval(f64::INFINITY).unwrap(), 5200.0);
    assert_eq!(t.derivative(-0.1).unwrap(), 0.0);
    assert_eq!(t.derivative(0.5).unwrap(), 0.0);
}

#[test]
fn extrapolation_linear_extends_end_slopes() {
    let t = table(Interpolation::Linear, Extrapolation::Linear);
    // left slope 300 / 0.02 = 15000, right slope 2100 / 0.04 = 52500
    assert_relative_eq!(t.eval(-0.01).unwrap(), -150.0, max_relative = 1e-13);
    assert_relative_eq!(t.eval(0.26).unwrap(), 5200.0 + 1050.0, max_relative = 1e-13);
    assert_relative_eq!(t.derivative(-0.01).unwrap(), 15000.0, max_relative = 1e-13);
    assert_relative_eq!(t.derivative(0.3).unwrap(), 52500.0, max_relative = 1e-13);
    // PCHIP extends the end-knot tangent: d_0 = 15400, d_6 = 65500 (SciPy, below)
    let p = table(Interpolation::Pchip, Extrapolation::Linear);
    assert_relative_eq!(p.eval(-0.01).unwrap(), -154.0, max_relative = 1e-12);
    assert_relative_eq!(p.derivative(0.3).unwrap(), 65500.0, max_relative = 1e-12);
}

#[test]
fn extrapolation_constant() {
    let t = table(Interpolation::Pchip, Extrapolation::Constant(-7.5));
    assert_eq!(t.eval(-1.0).unwrap(), -7.5);
    assert_eq!(t.eval(1.0).unwrap(), -7.5);
    assert_eq!(t.derivative(1.0).unwrap(), 0.0);
    // inside, the table rules
    assert_eq!(t.eval(0.24).unwrap(), 5200.0);
}

/// SciPy 1.17: `PchipInterpolator(XK, YK)` and its first derivative at these points.
/// Tolerance 1e-13 relative: same formulas, different operation order.
#[test]
fn pchip_matches_scipy() {
    let t = table(Interpolation::Pchip, Extrapolation::Error);
    let q = [0.0, 0.01, 0.033, 0.07, 0.1, 0.17, 0.22, 0.24];
    let v = [
        0.0,
        152.20967741935485,
        485.3275470136125,
        987.5205278239304,
        1376.570923458113,
        2393.4933580101706,
        3971.789099526067,
        5200.0,
    ];
    let d = [
        15400.0,
        15020.967741935485,
        14023.719131882706,
        13184.753425317253,
        12297.159311591773,
        18621.311447054348,
        54910.545023696715,
        65500.00000000003,
    ];
    for i in 0..q.len() {
        assert_relative_eq!(
            t.eval(q[i]).unwrap(),
            v[i],
            max_relative = 1e-13,
            epsilon = 1e-12
        );
        assert_relative_eq!(t.derivative(q[i]).unwrap(), d[i], max_relative = 1e-13);
    }
    // knot slopes (SciPy `p(XK, 1)`)
    let dk = [
        15400.0,
        14516.129032258063,
        13632.545931758528,
        13128.440366972476,
        15656.93430656934,
        29857.819905213277,
        65500.00000000003,
    ];
    for (x, s) in XK.iter().zip(dk) {
        assert_relative_eq!(t.derivative(*x).unwrap(), s, max_relative = 1e-13);
    }
}

/// SciPy 1.17 on non-monotone data: slopes are 0 at the turning points and on the flat
/// interval, the end slope is limited (3.5 = Moler's three-point formula, 2.1333 at the
/// right end), and there is no overshoot.
#[test]
fn pchip_non_monotone_matches_scipy() {
    let t = Lookup1d::new(
        vec![0.0, 1.0, 2.0, 3.0, 4.5],
        vec![0.0, 2.0, 1.0, 1.0, 3.0],
        Interpolation::Pchip,
        Extrapolation::Error,
    )
    .unwrap();
    for (x, y) in [
        (0.5, 1.4375),
        (1.5, 1.5),
        (2.5, 1.0),
        (3.7, 1.5284740740740743),
    ] {
        assert_relative_eq!(t.eval(x).unwrap(), y, max_relative = 1e-14);
    }
    for (x, s) in [
        (0.0, 3.5),
        (1.0, 0.0),
        (2.0, 0.0),
        (3.0, 0.0),
        (4.5, 2.133333333333333),
    ] {
        assert!((t.derivative(x).unwrap() - s).abs() < 1e-14, "{x}");
    }
}

/// With two knots PCHIP is the straight line.
#[test]
fn pchip_two_knots_is_linear() {
    let t = Lookup1d::new(
        vec![1.0, 3.0],
        vec![2.0, 6.0],
        Interpolation::Pchip,
        Extrapolation::Linear,
    )
    .unwrap();
    assert_relative_eq!(t.eval(2.5).unwrap(), 5.0, max_relative = 1e-15);
    assert_relative_eq!(t.eval(4.0).unwrap(), 8.0, max_relative = 1e-15);
    assert_relative_eq!(t.derivative(1.7).unwrap(), 2.0, max_relative = 1e-15);
}

// ---------- validation rules, one test each ----------

#[test]
fn rejects_length_mismatch() {
    assert!(matches!(
        Lookup1d::linear(vec![0.0, 1.0], vec![0.0], Extrapolation::Clamp),
        Err(Error::DimensionMismatch { .. })
    ));
}

#[test]
fn rejects_fewer_than_two_knots() {
    assert!(matches!(
        Lookup1d::linear(vec![0.0], vec![0.0], Extrapolation::Clamp),
        Err(Error::InvalidInput(_))
    ));
}

#[test]
fn rejects_non_increasing_x() {
    let e = Lookup1d::linear(vec![0.0, 1.0, 1.0], vec![0.0; 3], Extrapolation::Clamp).unwrap_err();
    assert!(
        matches!(e, Error::InvalidInput(ref s) if s.contains("x[2]")),
        "{e}"
    );
    assert!(Lookup1d::linear(vec![0.0, 2.0, 1.0], vec![0.0; 3], Extrapolation::Clamp).is_err());
}

#[test]
fn rejects_nan_in_x() {
    assert!(matches!(
        Lookup1d::linear(vec![0.0, f64::NAN], vec![0.0; 2], Extrapolation::Clamp),
        Err(Error::NonFinite { index: 1, .. })
    ));
}

#[test]
fn rejects_nan_in_y() {
    assert!(matches!(
        Lookup1d::linear(
            vec![0.0, 1.0],
            vec![f64::INFINITY, 0.0],
            Extrapolation::Clamp
        ),
        Err(Error::NonFinite { index: 0, .. })
    ));
}

#[test]
fn rejects_overflowing_slope() {
    let e = Lookup1d::linear(vec![0.0, 1e-300], vec![-1e10, 1e10], Extrapolation::Clamp);
    assert!(
        matches!(e, Err(Error::InvalidInput(ref s)) if s.contains("overflows")),
        "{e:?}"
    );
}

#[test]
fn rejects_nonfinite_constant_extrapolation() {
    assert!(
        Lookup1d::linear(
            vec![0.0, 1.0],
            vec![0.0; 2],
            Extrapolation::Constant(f64::NAN)
        )
        .is_err()
    );
}

#[test]
fn rejects_nan_query() {
    let t = table(Interpolation::Linear, Extrapolation::Clamp);
    assert!(matches!(t.eval(f64::NAN), Err(Error::NonFinite { .. })));
    assert!(t.derivative(f64::NAN).is_err());
    assert!(t.eval_near(f64::NAN, &mut 3).is_err());
}

/// The table round-trips through JSON, and deserialising validates.
#[test]
fn serde_round_trip_and_validation() {
    let t = table(Interpolation::Pchip, Extrapolation::Constant(1.5));
    let s = serde_json::to_string(&t).unwrap();
    assert!(
        s.contains("\"pchip\"") && s.contains("\"constant\":1.5"),
        "{s}"
    );
    let back: Lookup1d = serde_json::from_str(&s).unwrap();
    assert_eq!(back, t);
    let bad = r#"{"x": [0.0, 0.0], "y": [1.0, 2.0], "extrapolation": "clamp"}"#;
    let e = serde_json::from_str::<Lookup1d>(bad).unwrap_err();
    assert!(e.to_string().contains("strictly increasing"), "{e}");
    // interpolation defaults to linear; extrapolation is required; unknown keys are refused
    let ok: Lookup1dSpec =
        serde_json::from_str(r#"{"x": [0, 1], "y": [0, 1], "extrapolation": "error"}"#).unwrap();
    assert_eq!(ok.interpolation, Interpolation::Linear);
    assert!(serde_json::from_str::<Lookup1dSpec>(r#"{"x": [0, 1], "y": [0, 1]}"#).is_err());
    assert!(
        serde_json::from_str::<Lookup1dSpec>(
            r#"{"x": [0, 1], "y": [0, 1], "extrapolation": "error", "typo": 1}"#
        )
        .is_err()
    );
}

// ---------- properties ----------

/// Strictly increasing knots with arbitrary values.
fn knots() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    prop::collection::vec((0.01..2.0f64, -10.0..10.0f64), 2..15).prop_map(|v| {
        let mut x = Vec::with_capacity(v.len());
        let mut acc = -1.0;
        for (h, _) in &v {
            acc += h;
            x.push(acc);
        }
        (x, v.into_iter().map(|p| p.1).collect())
    })
}

proptest! {
    /// `eval_near` with a carried hint gives the identical result to `eval`, whatever the
    /// order of the queries.
    #[test]
    fn eval_near_equals_eval((x, y) in knots(), qs in prop::collection::vec(-3.0..35.0f64, 1..50),
                             pchip in any::<bool>()) {
        let i = if pchip { Interpolation::Pchip } else { Interpolation::Linear };
        let t = Lookup1d::new(x, y, i, Extrapolation::Linear).unwrap();
        let mut hint = 0usize;
        let mut sorted = qs.clone();
        sorted.sort_by(f64::total_cmp);
        for q in qs.iter().chain(&sorted) {
            prop_assert_eq!(t.eval_near(*q, &mut hint).unwrap(), t.eval(*q).unwrap());
        }
        let mut wild = usize::MAX;
        prop_assert_eq!(t.eval_near(qs[0], &mut wild).unwrap(), t.eval(qs[0]).unwrap());
    }

    /// PCHIP never leaves the range of the two knots around the query (no overshoot), is
    /// monotone on monotone data, and its slope matches a central finite difference
    /// (h = 1e-6 of the interval; the cubic's third derivative bounds the error by
    /// ~1e-6 relative to the data's slope scale, tolerance 1e-4 of that scale).
    #[test]
    fn pchip_shape_preservation((x, y) in knots(), monotone in any::<bool>(), u in 0.0..1.0f64) {
        let y = if monotone {
            let mut acc = 0.0;
            y.iter().map(|v| { acc += v.abs(); acc }).collect()
        } else { y };
        let t = Lookup1d::new(x.clone(), y.clone(), Interpolation::Pchip, Extrapolation::Error).unwrap();
        let n = x.len();
        let k = ((u * (n - 1) as f64) as usize).min(n - 2);
        let (a, b) = (x[k], x[k + 1]);
        let lo = y[k].min(y[k + 1]);
        let hi = y[k].max(y[k + 1]);
        let slope_scale = y.windows(2).zip(x.windows(2))
            .map(|(w, v)| ((w[1] - w[0]) / (v[1] - v[0])).abs()).fold(1.0, f64::max);
        // probe points of [a, b], the last one exactly b (a + (b - a) * 1 may round past b)
        let probe = |j: usize| if j == 20 { b } else { a + (b - a) * j as f64 / 20.0 };
        for j in 0..=20 {
            let v = t.eval(probe(j)).unwrap();
            prop_assert!(v >= lo - 1e-12 * (1.0 + lo.abs()) && v <= hi + 1e-12 * (1.0 + hi.abs()));
            if monotone && j > 0 {
                let prev = t.eval(probe(j - 1)).unwrap();
                prop_assert!(v >= prev - 1e-12 * (1.0 + v.abs()));
            }
        }
        let q = a + (b - a) * (0.1 + 0.8 * u);
        let h = 1e-6 * (b - a);
        let fd = (t.eval(q + h).unwrap() - t.eval(q - h).unwrap()) / (2.0 * h);
        prop_assert!((t.derivative(q).unwrap() - fd).abs() <= 1e-4 * slope_scale,
                     "{} vs {}", t.derivative(q).unwrap(), fd);
    }

    /// Both interpolants are continuous at the knots, and PCHIP's slope is too. Probing at
    /// +-e = 1e-9: with S the largest secant slope, PCHIP slopes are <= 3S and its curvature
    /// <= 24 S / h_min, so the value may move by 3 S e and the slope by 24 S e / h_min; the
    /// bounds below are twice those plus rounding.
    #[test]
    fn continuity_at_knots((x, y) in knots()) {
        let s = y.windows(2).zip(x.windows(2))
            .map(|(w, v)| ((w[1] - w[0]) / (v[1] - v[0])).abs()).fold(0.0, f64::max);
        let h_min = x.windows(2).map(|v| v[1] - v[0]).fold(f64::INFINITY, f64::min);
        let e = 1e-9;
        for i in [Interpolation::Linear, Interpolation::Pchip] {
            let t = Lookup1d::new(x.clone(), y.clone(), i, Extrapolation::Linear).unwrap();
            for k in 0..x.len() {
                let (l, r) = (t.eval(x[k] - e).unwrap(), t.eval(x[k] + e).unwrap());
                let tol = 6.0 * s * e + 1e-12;
                prop_assert!((l - y[k]).abs() < tol && (r - y[k]).abs() < tol);
                if i == Interpolation::Pchip {
                    let (dl, dr) = (t.derivative(x[k] - e).unwrap(), t.derivative(x[k] + e).unwrap());
                    prop_assert!((dl - dr).abs() < 96.0 * s * e / h_min + 1e-9 * (1.0 + s), "{} {}", dl, dr);
                }
            }
        }
    }
}

/// Regression: a hint of `usize::MAX` overflowed `hint + 1` in `eval_near` (found by
/// `eval_near_equals_eval`).
#[test]
fn eval_near_with_usize_max_hint_does_not_overflow() {
    let t = table(Interpolation::Linear, Extrapolation::Clamp);
    let mut hint = usize::MAX;
    assert_eq!(t.eval_near(0.0, &mut hint).unwrap(), 0.0);
    assert_eq!(hint, 0);
}
