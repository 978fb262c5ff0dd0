//! The tuner report of one log: what a suspension tuner reads off a travel log (thesis
//! 5.2.2 for the knees), for each suspension and for the bike.
//!
//! Per suspension with travel $x$ \[m\] at $f_s$: the velocity $v = \dot x$ by a
//! band-limited linear-phase FIR differentiator (Kaiser design,
//! `core_math::signal::design::kaiser_differentiator`, applied delay-aligned with odd
//! padding); its empirical CDF $F$ ([`VelocityCdf`]) with the quartiles and the knee
//! velocities $F^{-1}(0.25)$ (rebound) and $F^{-1}(0.75)$ (compression) of eq. 5.2.5-5.2.7;
//! the [`TimeShares`] of the five speed bands; the [`bottom_outs`] within `margin` of the
//! stroke with hysteresis; travel and velocity histograms as time shares (counts over the
//! number of samples); and the suspension's own topped-out time ([`detect_airtime`] on it
//! alone). For the bike: the airtimes with every suspension topped out.
//!
//! ```
//! use metrics::tuning::{SuspensionTravel, TunerReportConfig, tuner_report};
//! let fs = 1000.0;
//! let travel: Vec<f64> = (0..4000).map(|i| 0.05 + 0.04 * (i as f64 / fs * 6.0).sin()).collect();
//! let sus = [SuspensionTravel { name: "rear", travel: &travel, stroke_m: 0.1 }];
//! let r = tuner_report(&sus, fs, &TunerReportConfig::default())?;
//! let k = r.suspensions["rear"].knee_velocities_m_s;
//! assert!(k[0] < 0.0 && k[1] > 0.0);
//! # Ok::<(), metrics::Error>(())
//! ```

use std::collections::BTreeMap;

use core_math::signal::Padding;
use core_math::signal::design::{DifferentiatorSpec, kaiser_differentiator};
use serde::{Deserialize, Serialize};

use super::{
    AirtimeParams, BottomOutParams, SpeedBands, TimeShares, VelocityCdf, bottom_outs,
    detect_airtime, time_shares,
};
use crate::error::{Error, Result};
use crate::histogram::{Bins, histogram};

/// The analysis settings of the report (units in the names; defaults those of the
/// `telemetry` kind of the CLI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TunerReportConfig {
    /// Differentiator pass and stop band edges \[Hz\] for the velocity (20, 40).
    pub velocity_band_hz: (f64, f64),
    /// Number of travel histogram bins over \[0, stroke\] (20).
    pub travel_bins: usize,
    /// Velocity histogram range \[m/s\] and bin count (-3, 3, 60).
    pub velocity_histogram: (f64, f64, usize),
    /// Low/high-speed split \[m/s\] in compression and (magnitude) in rebound (0.2, 0.2).
    pub speed_split_m_s: (f64, f64),
    /// A bottom-out starts within this distance of full stroke \[m\] (0.003) ...
    pub bottom_out_margin_m: f64,
    /// ... and ends this far below the threshold \[m\] (hysteresis, 0.005).
    pub bottom_out_hysteresis_m: f64,
    /// Airborne while every suspension's travel is at most this \[m\] (0.005) ...
    pub airtime_travel_m: f64,
    /// ... for at least this long \[s\] (0.2).
    pub airtime_min_s: f64,
}

impl Default for TunerReportConfig {
    fn default() -> Self {
        Self {
            velocity_band_hz: (20.0, 40.0),
            travel_bins: 20,
            velocity_histogram: (-3.0, 3.0, 60),
            speed_split_m_s: (0.2, 0.2),
            bottom_out_margin_m: 0.003,
            bottom_out_hysteresis_m: 0.005,
            airtime_travel_m: 0.005,
            airtime_min_s: 0.2,
        }
    }
}

impl TunerReportConfig {
    /// Checks every value; `Err((key, message))` of the first problem (the key as in this
    /// struct).
    pub fn check(&self) -> std::result::Result<(), (&'static str, String)> {
        let (p, st) = self.velocity_band_hz;
        if !(p.is_finite() && p > 0.0 && st.is_finite() && st > p) {
            return Err((
                "velocity_band_hz",
                format!("[{p}, {st}] needs 0 < pass < stop"),
            ));
        }
        if self.travel_bins == 0 {
            return Err(("travel_bins", "must be >= 1".into()));
        }
        let (lo, hi, n) = self.velocity_histogram;
        if !(lo.is_finite() && hi.is_finite() && hi > lo && n >= 1) {
            return Err((
                "velocity_histogram",
                format!("[{lo}, {hi}, {n}] needs low < high and bins >= 1"),
            ));
        }
        let (c, r) = self.speed_split_m_s;
        if !(c.is_finite() && c > 0.0 && r.is_finite() && r > 0.0) {
            return Err(("speed_split_m_s", format!("[{c}, {r}] must be > 0")));
        }
        for (k, v) in [
            ("bottom_out_margin_m", self.bottom_out_margin_m),
            ("bottom_out_hysteresis_m", self.bottom_out_hysteresis_m),
            ("airtime_min_s", self.airtime_min_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err((k, format!("{v} must be finite and >= 0")));
            }
        }
        if !self.airtime_travel_m.is_finite() {
            return Err(("airtime_travel_m", "must be finite".into()));
        }
        Ok(())
    }
}

/// One suspension's travel \[m\] (compression positive) to report on.
#[derive(Debug, Clone, Copy)]
pub struct SuspensionTravel<'a> {
    /// Name in the report (`front`, `rear`, ...).
    pub name: &'a str,
    /// Travel \[m\], one sample per $1/f_s$.
    pub travel: &'a [f64],
    /// Stroke \[m\]: range of the travel histogram and bottom-out threshold.
    pub stroke_m: f64,
}

/// Time shares of the five speed bands (the fractions of [`TimeShares`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BandShares {
    /// $v < -t_r$.
    pub high_speed_rebound: f64,
    /// $-t_r \le v < 0$.
    pub low_speed_rebound: f64,
    /// $v = 0$.
    pub zero: f64,
    /// $0 < v \le t_c$.
    pub low_speed_compression: f64,
    /// $v > t_c$.
    pub high_speed_compression: f64,
}

impl From<TimeShares> for BandShares {
    fn from(s: TimeShares) -> Self {
        Self {
            high_speed_rebound: s.high_speed_rebound,
            low_speed_rebound: s.low_speed_rebound,
            zero: s.zero,
            low_speed_compression: s.low_speed_compression,
            high_speed_compression: s.high_speed_compression,
        }
    }
}

/// A histogram as time shares: bin edges and each bin's share of all samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShareHistogram {
    /// Bin edges (one more than bins).
    pub edges: Vec<f64>,
    /// Bin centres.
    pub centres: Vec<f64>,
    /// Count of each bin over the number of samples.
    pub share: Vec<f64>,
}

/// The report of one suspension (module docs). The serialised fields are those of the
/// summary; the histograms and the CDF curve are for tables and plots.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SuspensionReport {
    /// Stroke \[m\].
    pub stroke_m: f64,
    /// Largest travel \[m\].
    pub max_travel_m: f64,
    /// Mean travel \[m\].
    pub mean_travel_m: f64,
    /// Knee velocities \[rebound, compression\] \[m/s\]: $F^{-1}(0.25)$, $F^{-1}(0.75)$.
    pub knee_velocities_m_s: [f64; 2],
    /// Velocity quartiles \[m/s\].
    pub velocity_quartiles_m_s: [f64; 3],
    /// Bottom-out events.
    pub bottom_outs: u64,
    /// Time bottomed \[s\].
    pub bottomed_s: f64,
    /// This suspension's own topped-out time \[s\] ...
    pub airtime_s: f64,
    /// ... in this many runs.
    pub airtime_events: usize,
    /// Speed-band time shares.
    pub time_shares: BandShares,
    /// Travel histogram over \[0, stroke\].
    #[serde(skip)]
    pub travel_histogram: Option<ShareHistogram>,
    /// Velocity histogram.
    #[serde(skip)]
    pub velocity_histogram: Option<ShareHistogram>,
    /// The velocity CDF on 201 points over the velocity histogram's range: $(v, F(v))$.
    #[serde(skip)]
    pub velocity_cdf: Vec<(f64, f64)>,
}

/// The differentiator the velocities were computed with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DifferentiatorInfo {
    /// FIR length.
    pub taps: usize,
    /// Its delay (compensated) \[samples\], `None` when not a whole number.
    pub delay_samples: Option<usize>,
    /// Pass and stop band edges \[Hz\].
    pub band_hz: [f64; 2],
}

/// The tuner report of a log (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TunerReport {
    /// Per suspension, by name.
    pub suspensions: BTreeMap<String, SuspensionReport>,
    /// Total airtime with every suspension topped out \[s\] ...
    pub airtime_s: f64,
    /// ... in this many runs.
    pub airtime_events: usize,
    /// The velocity differentiator.
    pub velocity_differentiator: DifferentiatorInfo,
    /// The airtimes: (start \[s\], duration \[s\]).
    #[serde(skip)]
    pub airtimes: Vec<(f64, f64)>,
}

fn shares(bins: &Bins, x: &[f64], n: f64) -> Result<ShareHistogram> {
    let h = histogram(x, bins)?;
    Ok(ShareHistogram {
        edges: bins.edges().to_vec(),
        centres: bins.centres(),
        share: h.counts().iter().map(|c| *c as f64 / n).collect(),
    })
}

/// The tuner report (module docs) of `suspensions` sampled at `sample_rate_hz` \[Hz\].
/// Errors: settings [`TunerReportConfig::check`] rejects (as [`Error::Context`] naming
/// the key), a differentiator that cannot be designed at this rate, a travel that is
/// empty, non-finite or of another length than the first.
pub fn tuner_report(
    suspensions: &[SuspensionTravel<'_>],
    sample_rate_hz: f64,
    cfg: &TunerReportConfig,
) -> Result<TunerReport> {
    let fs = sample_rate_hz;
    cfg.check().map_err(|(key, msg)| Error::Context {
        context: key.to_string(),
        source: Box::new(Error::Invalid(msg)),
    })?;
    let in_context = |context: String| {
        move |e: Error| Error::Context {
            context,
            source: Box::new(e),
        }
    };
    let diff = kaiser_differentiator(&DifferentiatorSpec {
        pass_edge_hz: cfg.velocity_band_hz.0,
        stop_edge_hz: cfg.velocity_band_hz.1,
        sample_rate_hz: fs,
        ..DifferentiatorSpec::thesis_preprocessing()
    })
    .map_err(|e| in_context(format!("velocity differentiator at {fs} Hz"))(e.into()))?;
    let bands = SpeedBands::new(cfg.speed_split_m_s.0, cfg.speed_split_m_s.1)?;
    let airtime = AirtimeParams::new(cfg.airtime_travel_m, cfg.airtime_min_s)?;
    let (vlo, vhi, vn) = cfg.velocity_histogram;
    let vbins = Bins::uniform(vlo, vhi, vn)?;
    let mut out = BTreeMap::new();
    for sus in suspensions {
        let travel = sus.travel;
        let velocity = diff
            .fir
            .filter_aligned(travel, Padding::Odd)
            .map_err(|e| in_context(format!("suspension `{}`: velocity", sus.name))(e.into()))?;
        let cdf = VelocityCdf::new(&velocity)?;
        let knees = cdf.knees();
        let shares_ = time_shares(&velocity, &bands)?;
        let bo = bottom_outs(
            travel,
            &BottomOutParams::from_stroke(
                sus.stroke_m,
                cfg.bottom_out_margin_m,
                cfg.bottom_out_hysteresis_m,
            )?,
        )?;
        let tbins = Bins::uniform(0.0, sus.stroke_m, cfg.travel_bins)?;
        let n = travel.len() as f64;
        let th = shares(&tbins, travel, n)?;
        let vh = shares(&vbins, &velocity, n)?;
        let velocity_cdf = (0..=200)
            .map(|i| vlo + (vhi - vlo) * i as f64 / 200.0)
            .map(|v| (v, cdf.eval(v)))
            .collect();
        let own_air = detect_airtime(&[travel], fs, &airtime)?;
        out.insert(
            sus.name.to_string(),
            SuspensionReport {
                stroke_m: sus.stroke_m,
                max_travel_m: travel.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
                mean_travel_m: travel.iter().sum::<f64>() / n,
                knee_velocities_m_s: [knees.rebound, knees.compression],
                velocity_quartiles_m_s: cdf.quartiles(),
                bottom_outs: bo.events,
                bottomed_s: bo.samples_bottomed as f64 / fs,
                airtime_s: own_air.iter().map(|a| a.duration_s).sum(),
                airtime_events: own_air.len(),
                time_shares: shares_.into(),
                travel_histogram: Some(th),
                velocity_histogram: Some(vh),
                velocity_cdf,
            },
        );
    }
    let travels: Vec<&[f64]> = suspensions.iter().map(|s| s.travel).collect();
    let airtimes = detect_airtime(&travels, fs, &airtime)?;
    Ok(TunerReport {
        suspensions: out,
        airtime_s: airtimes.iter().map(|a| a.duration_s).sum(),
        airtime_events: airtimes.len(),
        velocity_differentiator: DifferentiatorInfo {
            taps: diff.fir.len(),
            delay_samples: diff.fir.delay_samples(),
            band_hz: [cfg.velocity_band_hz.0, cfg.velocity_band_hz.1],
        },
        airtimes: airtimes.iter().map(|a| (a.start_s, a.duration_s)).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_names_the_key_of_each_rule() {
        let d = TunerReportConfig::default;
        let key = |c: TunerReportConfig| c.check().unwrap_err().0;
        assert_eq!(
            key(TunerReportConfig {
                velocity_band_hz: (40.0, 20.0),
                ..d()
            }),
            "velocity_band_hz"
        );
        assert_eq!(
            key(TunerReportConfig {
                travel_bins: 0,
                ..d()
            }),
            "travel_bins"
        );
        assert_eq!(
            key(TunerReportConfig {
                velocity_histogram: (1.0, -1.0, 3),
                ..d()
            }),
            "velocity_histogram"
        );
        assert_eq!(
            key(TunerReportConfig {
                speed_split_m_s: (0.0, 0.2),
                ..d()
            }),
            "speed_split_m_s"
        );
        assert_eq!(
            key(TunerReportConfig {
                bottom_out_margin_m: -1.0,
                ..d()
            }),
            "bottom_out_margin_m"
        );
        assert_eq!(
            key(TunerReportConfig {
                bottom_out_hysteresis_m: f64::NAN,
                ..d()
            }),
            "bottom_out_hysteresis_m"
        );
        assert_eq!(
            key(TunerReportConfig {
                airtime_min_s: -0.1,
                ..d()
            }),
            "airtime_min_s"
        );
        assert_eq!(
            key(TunerReportConfig {
                airtime_travel_m: f64::INFINITY,
                ..d()
            }),
            "airtime_travel_m"
        );
        d().check().unwrap();
    }

    #[test]
    fn a_topped_out_then_bottomed_log_has_one_airtime_and_one_bottom_out() {
        let fs = 1000.0;
        let mut x = vec![0.0; 500];
        x.extend((0..500).map(|i| 0.05 + 0.045 * (i as f64 / 500.0 * std::f64::consts::PI).sin()));
        let sus = [SuspensionTravel {
            name: "rear",
            travel: &x,
            stroke_m: 0.1,
        }];
        let r = tuner_report(
            &sus,
            fs,
            &TunerReportConfig {
                bottom_out_margin_m: 0.006,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(r.airtime_events, 1);
        assert_eq!(r.suspensions["rear"].bottom_outs, 1);
    }
}
