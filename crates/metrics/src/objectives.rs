//! The normalised objectives of the suspension optimisation (thesis 5.2.3, eq. 5.2.8-5.2.9).
//!
//! Comfort is the rms4 of the (unweighted) chassis vertical acceleration and road holding
//! the rms8 of the sum of the contact forces, each divided by the same index of the
//! reference suspension on the same scenario:
//!
//! $$ J_1 = \frac{\text{rms4}(\ddot z_s)}{\text{rms4}(\ddot z_s)_{ref}}, \qquad
//!    J_2 = \frac{\text{rms8}(N_f + N_r)}{\text{rms8}(N_f + N_r)_{ref}}. $$
//!
//! $J < 1$ is an improvement on the reference. The reference index is a number (computed
//! once per scenario, before an optimisation), so the functions take it as `f64`; use
//! [`crate::means::rms4`] / [`crate::means::rms8`] (or [`j2_reference`]) on the reference run.
//! The streaming [`Objective`] accumulates the numerator sample by sample.
//!
//! ```
//! use metrics::objectives::{j1, Objective};
//! use metrics::{Accumulator, means::rms4};
//! let a_ref = [1.0, -2.0, 2.0, -1.0];
//! let a = [0.5, -1.0, 1.0, -0.5];
//! let r = rms4(&a_ref)?;
//! assert!((j1(&a, r)? - 0.5).abs() < 1e-15);
//! let mut j = Objective::j1(r)?;
//! j.extend_from_slice(&a);
//! assert!((j.value()? - 0.5).abs() < 1e-15);
//! # Ok::<(), metrics::Error>(())
//! ```

use crate::Accumulator;
use crate::error::{Error, Result, check_min_len};
use crate::means::{Order, PowerMean, power_mean};

fn check_reference(what: &'static str, reference: f64) -> Result<()> {
    if reference.is_finite() && reference > 0.0 {
        Ok(())
    } else if reference == 0.0 {
        Err(Error::ZeroDenominator {
            what,
            value: reference,
        })
    } else {
        Err(core_math::Error::InvalidParameter {
            name: "reference",
            value: reference,
            reason: "a reference index must be finite and > 0",
        }
        .into())
    }
}

/// Comfort objective $J_1$, eq. 5.2.8: rms4 of the chassis acceleration `accel` [m/s²]
/// over `reference_rms4` [m/s²], the rms4 of the reference suspension (> 0).
pub fn j1(accel: &[f64], reference_rms4: f64) -> Result<f64> {
    check_reference("j1: reference rms4", reference_rms4)?;
    Ok(power_mean(accel, Order::Four, "j1: chassis acceleration")? / reference_rms4)
}

/// Road-holding objective $J_2$, eq. 5.2.9: rms8 of $N_f + N_r$ \[N\] (sample by sample)
/// over `reference_rms8` \[N\], the rms8 of the reference suspension (> 0).
/// `normal_front` and `normal_rear` must have the same length.
pub fn j2(normal_front: &[f64], normal_rear: &[f64], reference_rms8: f64) -> Result<f64> {
    check_reference("j2: reference rms8", reference_rms8)?;
    Ok(rms8_of_sum(normal_front, normal_rear)? / reference_rms8)
}

/// The reference index of $J_2$: rms8 of $N_f + N_r$ \[N\] for the reference suspension.
pub fn j2_reference(normal_front: &[f64], normal_rear: &[f64]) -> Result<f64> {
    rms8_of_sum(normal_front, normal_rear)
}

fn rms8_of_sum(front: &[f64], rear: &[f64]) -> Result<f64> {
    core_math::error::check_len("j2: rear normal force", front.len(), rear.len())?;
    check_min_len("j2: front normal force", front, 1)?;
    let mut acc = PowerMean::with_order(Order::Eight);
    for (&f, &r) in front.iter().zip(rear) {
        acc.push(f + r);
    }
    acc.value().map_err(|e| match e {
        // Name the offending channel: a non-finite sum means a non-finite input sample.
        Error::Core(core_math::Error::NonFinite { index, .. }) => {
            let (what, value) = if front[index].is_finite() {
                ("j2: rear normal force", rear[index])
            } else {
                ("j2: front normal force", front[index])
            };
            crate::error::non_finite(what, index, value)
        }
        other => other,
    })
}

/// Streaming $J_1$ or $J_2$: a generalised-mean accumulator of order 4 or 8 divided by a
/// fixed reference index. For $J_2$ push $N_f + N_r$.
#[derive(Debug, Clone)]
pub struct Objective {
    acc: PowerMean,
    reference: f64,
}

impl Objective {
    /// $J_1$ (eq. 5.2.8) against `reference_rms4` [m/s²] (> 0).
    pub fn j1(reference_rms4: f64) -> Result<Self> {
        check_reference("j1: reference rms4", reference_rms4)?;
        Ok(Self {
            acc: PowerMean::with_order(Order::Four),
            reference: reference_rms4,
        })
    }

    /// $J_2$ (eq. 5.2.9) against `reference_rms8` \[N\] (> 0); push $N_f + N_r$.
    pub fn j2(reference_rms8: f64) -> Result<Self> {
        check_reference("j2: reference rms8", reference_rms8)?;
        Ok(Self {
            acc: PowerMean::with_order(Order::Eight),
            reference: reference_rms8,
        })
    }
}

impl Accumulator for Objective {
    #[inline]
    fn push(&mut self, x: f64) {
        self.acc.push(x);
    }
    fn extend_from_slice(&mut self, xs: &[f64]) {
        self.acc.extend_from_slice(xs);
    }
    fn value(&self) -> Result<f64> {
        Ok(self.acc.value()? / self.reference)
    }
    fn count(&self) -> usize {
        self.acc.count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::means::{rms4, rms8};
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    /// The reference against itself gives J = 1; a suspension whose signal is scaled by c
    /// gives J = c (rms-n is homogeneous).
    #[test]
    fn reference_gives_one_and_scaling_gives_c() {
        let a: Vec<f64> = (0..500).map(|i| (i as f64 * 0.37).sin() * 9.81).collect();
        let r = rms4(&a).unwrap();
        assert_relative_eq!(j1(&a, r).unwrap(), 1.0, max_relative = 1e-15);
        let b: Vec<f64> = a.iter().map(|v| 0.93 * v).collect();
        assert_relative_eq!(j1(&b, r).unwrap(), 0.93, max_relative = 1e-14);

        let nf: Vec<f64> = (0..500)
            .map(|i| 1200.0 + 400.0 * (i as f64 * 0.11).sin())
            .collect();
        let nr: Vec<f64> = (0..500)
            .map(|i| 1500.0 + 600.0 * (i as f64 * 0.07).cos())
            .collect();
        let sum: Vec<f64> = nf.iter().zip(&nr).map(|(f, r)| f + r).collect();
        let r8 = j2_reference(&nf, &nr).unwrap();
        assert_relative_eq!(r8, rms8(&sum).unwrap(), max_relative = 1e-13);
        assert_relative_eq!(j2(&nf, &nr, r8).unwrap(), 1.0, max_relative = 1e-13);
    }

    #[test]
    fn validation() {
        assert!(matches!(
            j1(&[1.0], 0.0),
            Err(Error::ZeroDenominator { .. })
        ));
        assert!(j1(&[1.0], -1.0).is_err());
        assert!(j1(&[1.0], f64::NAN).is_err());
        assert!(j1(&[], 1.0).is_err());
        assert!(matches!(
            j2(&[1.0, 2.0], &[1.0], 1.0),
            Err(Error::Core(core_math::Error::DimensionMismatch { .. }))
        ));
        let e = j2(&[1.0, 2.0], &[1.0, f64::NAN], 1.0).unwrap_err();
        assert!(e.to_string().contains("rear"), "{e}");
        assert!(e.to_string().contains("index 1"), "{e}");
        assert!(Objective::j2(0.0).is_err());
    }

    proptest! {
        /// Streaming equals batch (an rms-n accumulator: 1e-12 relative, see means.rs).
        #[test]
        fn streaming_equals_batch(nf in prop::collection::vec(0.0f64..5000.0, 1..200),
                                  reference in 100.0f64..5000.0) {
            let nr: Vec<f64> = nf.iter().map(|v| 0.5 * v + 10.0).collect();
            let mut o = Objective::j2(reference).unwrap();
            for (f, r) in nf.iter().zip(&nr) {
                o.push(f + r);
            }
            let b = j2(&nf, &nr, reference).unwrap();
            prop_assert!((o.value().unwrap() - b).abs() <= 1e-12 * b);
            let mut o1 = Objective::j1(reference).unwrap();
            o1.extend_from_slice(&nf);
            let b1 = j1(&nf, reference).unwrap();
            prop_assert!((o1.value().unwrap() - b1).abs() <= 1e-12 * b1.abs());
        }
    }
}
