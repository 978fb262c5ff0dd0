//! Road-holding by time off the ground: the flying time of eq. 2.1.11.
//!
//! The thesis (2.1.2, after ref. \[63\]) measures loss of contact as the sum of the time
//! intervals in which the normal load on the wheel is null,
//!
//! $$ \text{flyt} = \sum \Delta t_{N = 0}. $$
//!
//! Sampled at $f_s$, each sample stands for $\Delta t = 1/f_s$, and a sample counts as
//! airborne when $N_i \le N_c$, a contact threshold \[N\]. $N_c = 0$ reproduces the
//! definition for a model whose unilateral contact gives exactly zero force; a small
//! positive $N_c$ is what measured or estimated forces need (noise keeps them from being
//! exactly 0). Negative forces (a tyre that pulls) count as airborne.
//!
//! ```
//! use metrics::contact::flying_time;
//! let n = [500.0, 0.0, 0.0, 12.0, 0.0, 800.0];
//! assert!((flying_time(&n, 10.0, 0.0)? - 0.3).abs() < 1e-15);   // 3 samples of 0.1 s
//! assert!((flying_time(&n, 10.0, 20.0)? - 0.4).abs() < 1e-15);  // 12 N counts as airborne
//! # Ok::<(), metrics::Error>(())
//! ```

use crate::Accumulator;
use crate::error::{
    Error, Result, check_finite, check_finite_param, check_min_len, check_positive, non_finite,
};

/// Flying time, eq. 2.1.11 \[s\]: the number of samples with `normal_force <= threshold`
/// times $1/f_s$. `normal_force` in N, `sample_rate` in Hz (> 0), `threshold` in N (finite).
pub fn flying_time(normal_force: &[f64], sample_rate: f64, threshold: f64) -> Result<f64> {
    check_positive("sample_rate", sample_rate)?;
    check_finite_param("threshold", threshold)?;
    check_min_len("flying_time: normal force", normal_force, 1)?;
    check_finite("flying_time: normal force", normal_force)?;
    let airborne = normal_force.iter().filter(|&&n| n <= threshold).count();
    Ok(airborne as f64 / sample_rate)
}

/// Streaming flying time (eq. 2.1.11); [`Accumulator::value`] is in seconds.
#[derive(Debug, Clone)]
pub struct FlyingTime {
    sample_rate: f64,
    threshold: f64,
    count: usize,
    airborne: usize,
    bad: Option<(usize, f64)>,
}

impl FlyingTime {
    /// An empty accumulator for forces sampled at `sample_rate` Hz (> 0) with contact
    /// threshold `threshold` N (finite; a sample is airborne when its force is <= it).
    pub fn new(sample_rate: f64, threshold: f64) -> Result<Self> {
        check_positive("sample_rate", sample_rate)?;
        check_finite_param("threshold", threshold)?;
        Ok(Self {
            sample_rate,
            threshold,
            count: 0,
            airborne: 0,
            bad: None,
        })
    }

    /// Number of airborne samples so far.
    pub fn airborne_samples(&self) -> usize {
        self.airborne
    }
}

impl Accumulator for FlyingTime {
    #[inline]
    fn push(&mut self, x: f64) {
        let index = self.count;
        self.count += 1;
        if !x.is_finite() {
            if self.bad.is_none() {
                self.bad = Some((index, x));
            }
            return;
        }
        self.airborne += usize::from(x <= self.threshold);
    }
    fn value(&self) -> Result<f64> {
        if let Some((index, value)) = self.bad {
            return Err(non_finite("FlyingTime: pushed force", index, value));
        }
        if self.count == 0 {
            return Err(Error::TooFewSamples {
                what: "FlyingTime",
                min: 1,
                got: 0,
            });
        }
        Ok(self.airborne as f64 / self.sample_rate)
    }
    fn count(&self) -> usize {
        self.count
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A wheel that leaves the ground for exactly 0.25 s in 2 s at 1600 Hz: 400 samples of
    /// zero force (eq. 2.1.11 by hand).
    #[test]
    fn known_flight() {
        let fs = 1600.0;
        let mut n = vec![900.0; 3200];
        n[1000..1400].iter_mut().for_each(|v| *v = 0.0);
        assert_eq!(flying_time(&n, fs, 0.0).unwrap(), 0.25);
        let mut acc = FlyingTime::new(fs, 0.0).unwrap();
        acc.extend_from_slice(&n);
        assert_eq!(acc.value().unwrap(), 0.25);
        assert_eq!(acc.airborne_samples(), 400);
    }

    #[test]
    fn validation() {
        assert!(flying_time(&[], 100.0, 0.0).is_err());
        assert!(flying_time(&[1.0], 0.0, 0.0).is_err());
        assert!(flying_time(&[1.0], 100.0, f64::NAN).is_err());
        let e = flying_time(&[1.0, 2.0, f64::NAN], 100.0, 0.0).unwrap_err();
        assert!(matches!(
            e,
            Error::Core(core_math::Error::NonFinite { index: 2, .. })
        ));
        assert!(FlyingTime::new(-1.0, 0.0).is_err());
        assert!(FlyingTime::new(100.0, 0.0).unwrap().value().is_err());
    }

    proptest! {
        /// Streaming equals batch exactly (both count the same samples), and the flying
        /// time grows with the threshold and is at most the duration.
        #[test]
        fn streaming_equals_batch(x in prop::collection::vec(-10.0f64..1000.0, 1..300),
                                  t in -10.0f64..500.0) {
            let fs = 1000.0;
            let mut acc = FlyingTime::new(fs, t).unwrap();
            acc.extend_from_slice(&x);
            let b = flying_time(&x, fs, t).unwrap();
            prop_assert_eq!(acc.value().unwrap(), b);
            prop_assert!(flying_time(&x, fs, t + 1.0).unwrap() >= b);
            prop_assert!(b <= x.len() as f64 / fs);
        }
    }
}
