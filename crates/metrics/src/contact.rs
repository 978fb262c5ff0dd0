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
//!
//! # Detachments
//!
//! A **detachment** is a run of consecutive airborne samples ($x_i \le x_c$ for a contact
//! force or a tyre deflection series) of at least $n_d = \mathrm{round}(t_d f_s)$ samples
//! ($\ge 1$; shorter runs are contact chatter and are not counted), and a detachment that
//! starts fewer than $n_c = \mathrm{round}(t_c f_s)$ samples after the end of the previous
//! counted one continues it (a contact shorter than the minimum contact duration $t_c$ does
//! not separate two flights). With $t_d = t_c = 0$ every contact-to-airborne transition
//! counts (a series that starts airborne counts one at its start). [`detachments`] gives
//! the count and the flying time of the same samples (eq. 2.1.11).
//!
//! ```
//! use metrics::contact::detachments;
//! let n = [500.0, 0.0, 0.0, 300.0, 0.0, 800.0, 0.0, 0.0, 0.0, 900.0];
//! let d = detachments(&n, 10.0, 0.0, 0.0, 0.0)?;
//! assert_eq!(d.count, 3);
//! assert!((d.airborne_s - 0.6).abs() < 1e-15);
//! assert_eq!(detachments(&n, 10.0, 0.0, 0.2, 0.0)?.count, 2); // runs of >= 2 samples
//! assert_eq!(detachments(&n, 10.0, 0.0, 0.2, 0.4)?.count, 1); // a 3-sample contact joins them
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

/// Detachments of one wheel and its flying time (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Detachments {
    /// Number of detachments.
    pub count: usize,
    /// Flying time, eq. 2.1.11 \[s\]: all airborne samples (also those of runs too short to
    /// count) times $1/f_s$.
    pub airborne_s: f64,
}

/// Detachments of `series` (a contact force \[N\] or a tyre deflection \[m\], airborne while
/// `<= threshold`) sampled at `sample_rate` Hz (> 0): runs of at least `min_detachment_s`
/// \[s\] (>= 0), a contact shorter than `min_contact_s` \[s\] (>= 0) continuing the
/// previous detachment (module docs). Errors: bad parameters, an empty or non-finite series.
pub fn detachments(
    series: &[f64],
    sample_rate: f64,
    threshold: f64,
    min_detachment_s: f64,
    min_contact_s: f64,
) -> Result<Detachments> {
    check_positive("sample_rate", sample_rate)?;
    check_finite_param("threshold", threshold)?;
    for (name, v) in [
        ("min_detachment_s", min_detachment_s),
        ("min_contact_s", min_contact_s),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(core_math::Error::InvalidParameter {
                name,
                value: v,
                reason: "must be finite and >= 0",
            }
            .into());
        }
    }
    check_min_len("detachments: series", series, 1)?;
    check_finite("detachments: series", series)?;
    let min_len = (min_detachment_s * sample_rate).round() as usize;
    let min_gap = (min_contact_s * sample_rate).round() as usize;
    let airborne = series.iter().filter(|&&x| x <= threshold).count();
    Ok(Detachments {
        count: count_detachments(series, threshold, min_len, min_gap),
        airborne_s: airborne as f64 / sample_rate,
    })
}

/// The count of [`detachments`] in samples: runs of at least `min_len` (>= 1) samples with
/// `x <= threshold`, a run that starts fewer than `min_gap` samples after the end of the
/// previous counted run continuing it (shorter runs in between are ignored). A NaN sample
/// counts as contact.
pub fn count_detachments(x: &[f64], threshold: f64, min_len: usize, min_gap: usize) -> usize {
    let mut c = DetachmentCounter::new(threshold, min_len, min_gap);
    for &v in x {
        c.push(v);
    }
    c.count()
}

/// [`count_detachments`] one sample at a time (the same rule and the same count; the
/// streaming lap estimate's).
#[derive(Debug, Clone, Copy)]
pub struct DetachmentCounter {
    threshold: f64,
    min_len: usize,
    min_gap: usize,
    count: usize,
    run: usize,
    /// Samples pushed.
    i: usize,
    /// One past the last sample of the last run of at least `min_len`.
    last_end: Option<usize>,
}

impl DetachmentCounter {
    /// A counter of runs of at least `min_len` (>= 1) samples `<= threshold`, joined
    /// across contacts shorter than `min_gap` samples.
    pub fn new(threshold: f64, min_len: usize, min_gap: usize) -> Self {
        Self {
            threshold,
            min_len: min_len.max(1),
            min_gap,
            count: 0,
            run: 0,
            i: 0,
            last_end: None,
        }
    }

    /// Takes the next sample (NaN counts as contact).
    #[inline]
    pub fn push(&mut self, v: f64) {
        let i = self.i;
        self.i += 1;
        if v <= self.threshold {
            self.run += 1;
            if self.run == self.min_len {
                let start = i + 1 - self.run;
                if self.last_end.is_none_or(|e| start - e >= self.min_gap) {
                    self.count += 1;
                }
            }
            if self.run >= self.min_len {
                self.last_end = Some(i + 1);
            }
        } else {
            self.run = 0;
        }
    }

    /// Detachments counted so far.
    pub fn count(&self) -> usize {
        self.count
    }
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

    /// Runs of >= 3 samples at [0, 4), [6, 9), [12, 15) with contacts of 2 samples (and a
    /// 1-sample run at 10 in the second contact, ignored as shorter than 3) and 3 samples
    /// between them. A minimum contact of 0, 1 or 2 samples separates all three; 3 merges
    /// the first two (contact 2 < 3), not the third (contact 3, from the end of [6, 9) to
    /// 12); 4 merges all three.
    #[test]
    fn short_contacts_continue_a_detachment() {
        let mut x = [500.0; 16];
        for i in (0..4).chain(6..9).chain(12..15) {
            x[i] = 0.0;
        }
        x[10] = 0.0;
        for (gap, want) in [(0, 3), (1, 3), (2, 3), (3, 2), (4, 1)] {
            assert_eq!(count_detachments(&x, 10.0, 3, gap), want, "min_gap {gap}");
        }
        // in seconds at 100 Hz: 0.03 s merges two, 0.04 s all three; the flying time is
        // every airborne sample (11), also the short run's
        let d = detachments(&x, 100.0, 10.0, 0.03, 0.04).unwrap();
        assert_eq!(d.count, 1);
        assert_eq!(d.airborne_s, 0.11);
        assert_eq!(detachments(&x, 100.0, 10.0, 0.03, 0.03).unwrap().count, 2);
    }

    #[test]
    fn runs_are_counted_once_and_only_when_long_enough() {
        let x = [5.0, 0.0, 0.0, 0.0, 50.0, 0.0, 60.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(count_detachments(&x, 10.0, 3, 0), 2);
        assert_eq!(count_detachments(&x, 10.0, 1, 0), 3);
        assert_eq!(count_detachments(&x, 10.0, 0, 0), 3);
        assert_eq!(count_detachments(&x, 10.0, 5, 0), 0);
        // a series that starts airborne counts one at its start (deflection: <= 0 airborne)
        assert_eq!(count_detachments(&[-1.0, 2.0, 0.0, 1.0], 0.0, 0, 0), 2);
    }

    #[test]
    fn detachment_rules_reject() {
        assert!(detachments(&[1.0], 0.0, 0.0, 0.0, 0.0).is_err());
        assert!(detachments(&[1.0], 10.0, f64::NAN, 0.0, 0.0).is_err());
        assert!(detachments(&[1.0], 10.0, 0.0, -1.0, 0.0).is_err());
        assert!(detachments(&[1.0], 10.0, 0.0, 0.0, f64::INFINITY).is_err());
        assert!(detachments(&[], 10.0, 0.0, 0.0, 0.0).is_err());
        assert!(detachments(&[1.0, f64::NAN], 10.0, 0.0, 0.0, 0.0).is_err());
    }

    proptest! {
        /// The detachment count never exceeds the number of airborne samples, and its
        /// flying time is eq. 2.1.11's.
        #[test]
        fn detachments_agree_with_flying_time(x in prop::collection::vec(-10.0f64..1000.0, 1..300),
                                              t in -10.0f64..500.0) {
            let d = detachments(&x, 1000.0, t, 0.0, 0.0).unwrap();
            prop_assert_eq!(d.airborne_s, flying_time(&x, 1000.0, t).unwrap());
            prop_assert!(d.count <= x.iter().filter(|v| **v <= t).count());
        }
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
