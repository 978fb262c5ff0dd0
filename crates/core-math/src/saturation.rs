//! The smooth saturation (switching) function of the thesis, App. A.1, eq. A.1.1 and 3.3.5:
//!
//! $$ s(y) = \frac{1 + \sin(\arctan(y/y_0))}{2} = \frac{1}{2}\left(1 + \frac{y}{\sqrt{y^2 + y_0^2}}\right) $$
//!
//! since $\sin(\arctan t) = t/\sqrt{1+t^2}$. It is a step from 0 to 1 whose transition width is
//! set by $y_0 > 0$: 98 % of the transition (0.01 to 0.99) lies within $|y| < 5 y_0$.
//! The 3-DOF model switches bottoming, top-out and tyre-contact forces with it; the
//! estimator maps driving and detachment signals onto weights in $[0, 1]$ with it (eq. 3.3.6).
//!
//! The trigonometry-free form is evaluated so that it keeps full relative accuracy in both
//! tails: for $y < 0$, $1 + y/r = y_0^2 / (r (r - y))$ with $r = \sqrt{y^2+y_0^2}$, which avoids
//! the cancellation of $1 - 0.99999\ldots$.
//!
//! ```
//! use core_math::saturation::saturation;
//! assert_eq!(saturation(0.0, 1e-4), 0.5);
//! assert!((saturation(1e-4, 1e-4) - 0.853_553).abs() < 1e-6); // thesis Fig. A.1.1: 0.854
//! ```

/// The saturation function $s(y)$ of eq. A.1.1 with transition width `y0` (> 0, same unit as `y`).
///
/// Returns a value in $[0, 1]$; $s(0) = 1/2$, $s(-y) = 1 - s(y)$. `y0` is not validated here
/// (this is called in ODE right-hand sides); callers validate it once when building parameters.
/// A non-finite `y` propagates: NaN gives NaN, $\pm\infty$ gives 1 or 0.
#[inline]
pub fn saturation(y: f64, y0: f64) -> f64 {
    let r = (y * y + y0 * y0).sqrt();
    if !r.is_finite() {
        // |y| (or y0) so large that y^2 overflows: the step is fully switched.
        return if y.is_nan() || y0.is_nan() {
            f64::NAN
        } else if y > 0.0 {
            1.0
        } else {
            0.0
        };
    }
    if y >= 0.0 {
        0.5 * (1.0 + y / r)
    } else {
        0.5 * y0 * y0 / (r * (r - y))
    }
}

/// Derivative $ds/dy = y_0^2 / (2 (y^2 + y_0^2)^{3/2})$ [1/unit of y], for Jacobians.
#[inline]
pub fn saturation_derivative(y: f64, y0: f64) -> f64 {
    let r2 = y * y + y0 * y0;
    0.5 * y0 * y0 / (r2 * r2.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    /// Thesis Fig. A.1.1 prints these to 2-3 digits; the tolerance is half a unit of the
    /// last printed digit.
    #[test]
    fn thesis_tabulated_values() {
        let y0 = 1e-4; // the 3-DOF model's y0 (Table A.3.1)
        let cases = [
            (-5.0, 0.01, 0.005),
            (-1.0, 0.146, 0.0005),
            (0.0, 0.5, 0.0),
            (1.0, 0.854, 0.0005),
            (5.0, 0.99, 0.005),
        ];
        for (k, expected, tol) in cases {
            let s = saturation(k * y0, y0);
            assert!(
                (s - expected).abs() <= tol,
                "s({k} y0) = {s}, thesis {expected}"
            );
        }
    }

    /// The closed form against the thesis' trigonometric definition (eq. A.1.1), to a few ulps.
    #[test]
    fn matches_trigonometric_definition() {
        let y0 = 0.3;
        for i in -200..=200 {
            let y = i as f64 * 0.01;
            let trig = (1.0 + (y / y0).atan().sin()) / 2.0;
            assert_relative_eq!(
                saturation(y, y0),
                trig,
                max_relative = 1e-14,
                epsilon = 1e-16
            );
        }
    }

    /// "98 % of the transition (from 0.01 to 0.99) is 10 y0 wide" (App. A.1).
    #[test]
    fn ninety_eight_percent_within_ten_y0() {
        let y0 = 2.0;
        assert!(saturation(-5.0 * y0, y0) < 0.01);
        assert!(saturation(5.0 * y0, y0) > 0.99);
        assert!(saturation(-4.8 * y0, y0) > 0.01);
    }

    #[test]
    fn left_tail_keeps_relative_accuracy() {
        // s(-1e6 y0) = y0^2/(r(r-y)) / 2 ~ 1/(4e12): the naive form would give 0 or noise.
        let s = saturation(-1e6, 1.0);
        assert_relative_eq!(s, 0.25e-12, max_relative = 1e-6);
    }

    #[test]
    fn extreme_arguments_do_not_break() {
        assert_eq!(saturation(f64::INFINITY, 1.0), 1.0);
        assert_eq!(saturation(f64::NEG_INFINITY, 1.0), 0.0);
        assert_eq!(saturation(1e300, 1.0), 1.0);
        assert_eq!(saturation(-1e300, 1.0), 0.0);
        assert!(saturation(f64::NAN, 1.0).is_nan());
    }

    proptest! {
        #[test]
        fn symmetric_monotone_bounded(y in -1e3f64..1e3, d in 1e-6f64..1.0, y0 in 1e-4f64..10.0) {
            let s = saturation(y, y0);
            prop_assert!((0.0..=1.0).contains(&s));
            prop_assert!((s + saturation(-y, y0) - 1.0).abs() < 1e-12);
            prop_assert!(saturation(y + d, y0) >= s);
        }

        #[test]
        fn derivative_matches_finite_difference(y in -5.0f64..5.0, y0 in 0.1f64..2.0) {
            let h = 1e-6;
            let fd = (saturation(y + h, y0) - saturation(y - h, y0)) / (2.0 * h);
            // central difference error ~ h^2 s'''/6 with |s'''| < 10/y0^3 here.
            prop_assert!((fd - saturation_derivative(y, y0)).abs() < 1e-8 / (y0 * y0 * y0));
        }
    }
}
