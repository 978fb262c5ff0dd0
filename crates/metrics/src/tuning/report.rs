//! The tuner report of one log (issue 21): what a suspension tuner reads off a travel log,
//! for each end and for the bike, over the riding samples.
//!
//! Per end with travel $x$ \[m\] (wheel travel when the log has it) at $f_s$ and its full
//! travel $x_{max}$ (`stroke_m`):
//!
//! - **velocity** $v = \dot x$ by a band-limited linear-phase FIR differentiator (Kaiser
//!   design, `core_math::signal::design::kaiser_differentiator`, delay-aligned with odd
//!   padding, applied by FFT convolution, `core_math::signal::FftFir`: the direct aligned
//!   convolution to rounding; thesis 3.3 preprocessing) or, as Sufni, by a Savitzky-Golay derivative
//!   (window 51, cubic: [`super::strokes::savitzky_golay_velocity`]), key `velocity`;
//! - **strokes and phases** ([`super::strokes`]): compressions, rebounds, idlings; the bike's
//!   airtimes and idle samples; the statistics use the samples [`SampleMask`] selects
//!   (default: in a compression or rebound, not airborne, not idle - Sufni's rule);
//! - **travel**: histogram in `travel_bins` (20: 5 %) bins of $[0, x_{max}]$ as % of the
//!   selected samples; mean travel (the *dynamic sag*, in mm and % of $x_{max}$) and maximum;
//!   bottom-outs: events at $x \ge x_{max} - m$ with hysteresis ([`bottom_outs`]) over the
//!   selected samples (a bottom-out at the turn of a stroke is one event, where Sufni's sum
//!   over strokes counts it in the compression and in the rebound: both are reported),
//!   and their rate per minute of selected time;
//! - **velocity**: Sufni's average and maximum compression and rebound speeds (mean of $v$
//!   over all compression samples, largest stroke peak; the same for rebounds, negative);
//!   the speed-band shares HSC/LSC/LSR/HSR ([`TimeShares`], threshold `speed_split_m_s`);
//!   the knee velocities of the thesis' CDF rule (5.2.2, eq. 5.2.5-5.2.7:
//!   $F^{-1}(0.25)$, $F^{-1}(0.75)$, [`VelocityCdf`]); the normal fit $(\mu, \sigma)$
//!   (maximum likelihood, as `scipy.stats.norm.fit`); the velocity histogram in bins of
//!   `velocity_bin_m_s` (0.1 m/s, a bin centred on 0, Sufni's layout) stacked by travel band
//!   (`travel_bands` = 5: 0-20, ..., 80-100 % of $x_{max}$);
//! - **balance** (Sufni's balance view): each stroke's (largest travel in %, peak velocity)
//!   and least-squares lines $v = a + b\,t$ through the compressions and the rebounds;
//! - **spectrum** of the travel over the riding span (first to last stroke,
//!   [`Strokes::riding_span`]) by Welch's method: [`TravelSpectrum`] holds it, but it is
//!   computed by the caller with `road::spectrum::welch` (Hann, 50 % overlap, mean removed),
//!   the workspace's one Welch, which `metrics` may not depend on (same layer); the
//!   `telemetry` kind of the CLI does, with `spectrum_segment` and `spectrum_max_hz`.
//!
//! For the bike: the airtimes, airtime and idle time, and the front/rear balance: the
//! relative difference of the rear trend slope from the front's,
//! $(b_r - b_f)/|b_f|$, for compression and rebound.

use std::collections::BTreeMap;

use core_math::signal::FftFir;
use core_math::signal::design::{DifferentiatorSpec, kaiser_differentiator};
use serde::{Deserialize, Serialize};

use super::strokes::{
    AirtimeEvent, PhaseFlags, PhaseRules, SampleMask, StrokeParams, Strokes, airtimes, phase_flags,
    savitzky_golay_velocity, segment,
};
use super::{BottomOutCounter, BottomOutParams, SpeedBands, TimeShareCounter, TimeShares};
use crate::Accumulator;
use crate::error::{Error, Result};
use crate::histogram::Bins;

/// How the velocity is computed from the travel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VelocityMethod {
    /// Kaiser FIR differentiator with the pass/stop edges of `velocity_band_hz`.
    #[default]
    Kaiser,
    /// Savitzky-Golay derivative, window 51, cubic (Sufni).
    SavitzkyGolay,
}

/// The analysis settings of the report (units in the names; defaults those of the
/// `telemetry` kind of the CLI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TunerReportConfig {
    /// Velocity: `kaiser` (default) or `savitzky-golay`.
    pub velocity: VelocityMethod,
    /// Differentiator pass and stop band edges \[Hz\] for `kaiser` (20, 40).
    pub velocity_band_hz: (f64, f64),
    /// Number of travel histogram bins over \[0, stroke\] (20: 5 % bins).
    pub travel_bins: usize,
    /// Velocity histogram bin width \[m/s\] (0.1), a bin centred on 0.
    pub velocity_bin_m_s: f64,
    /// Travel bands the velocity histogram is stacked by (5: 20 % each).
    pub travel_bands: usize,
    /// Low/high-speed split \[m/s\] in compression and (magnitude) in rebound (0.2, 0.2).
    pub speed_split_m_s: (f64, f64),
    /// A bottom-out starts within this distance of full travel \[m\] (0.003) ...
    pub bottom_out_margin_m: f64,
    /// ... and ends this far below the threshold \[m\] (hysteresis, 0.005).
    pub bottom_out_hysteresis_m: f64,
    /// Stroke segmentation (Sufni's constants).
    pub strokes: StrokeParams,
    /// Airtime and idle rules.
    pub phases: PhaseRules,
    /// Which samples the statistics use.
    pub mask: SampleMask,
    /// Welch segment length \[samples\] (4096; shortened to the riding span when longer).
    pub spectrum_segment: usize,
    /// Highest spectrum frequency kept \[Hz\] (10, as Sufni's plot).
    pub spectrum_max_hz: f64,
}

impl Default for TunerReportConfig {
    fn default() -> Self {
        Self {
            velocity: VelocityMethod::Kaiser,
            velocity_band_hz: (20.0, 40.0),
            travel_bins: 20,
            velocity_bin_m_s: 0.1,
            travel_bands: 5,
            speed_split_m_s: (0.2, 0.2),
            bottom_out_margin_m: 0.003,
            bottom_out_hysteresis_m: 0.005,
            strokes: StrokeParams::default(),
            phases: PhaseRules::default(),
            mask: SampleMask::default(),
            spectrum_segment: 4096,
            spectrum_max_hz: 10.0,
        }
    }
}

impl TunerReportConfig {
    /// The decimation $k = \max(1, \lfloor f_s / (5 f_{stop}) \rfloor)$ that keeps the
    /// content of the velocity ($f_{stop}$ the differentiator's stop edge,
    /// `velocity_band_hz.1`; 1000 Hz and 40 Hz: every 5th sample, 200 Hz), for a stored
    /// copy of the series (the telemetry kind's `telemetry.mcap`, issue 21, "Speed"): the
    /// Kaiser velocity has no content above $f_{stop}$, and $5 f_{stop}$ puts the Nyquist
    /// frequency at $2.5 f_{stop}$, the rule of the estimator's stored rate
    /// (`estimator::PreprocessConfig::content_decimation`). A stored travel sample is then
    /// at most $(k - 1)/f_s$ (4 ms) from any travel sample; every statistic of the report
    /// is computed at the full rate.
    pub fn content_decimation(&self, sample_rate_hz: f64) -> usize {
        let k = (sample_rate_hz / (5.0 * self.velocity_band_hz.1)).floor();
        if k.is_finite() && k >= 1.0 {
            k.min(u32::MAX as f64) as usize
        } else {
            1
        }
    }

    /// Checks every value; `Err((key, message))` of the first problem (the key dotted as
    /// in the config: `strokes.stroke_min_m`).
    pub fn check(&self) -> std::result::Result<(), (String, String)> {
        let (p, st) = self.velocity_band_hz;
        if !(p.is_finite() && p > 0.0 && st.is_finite() && st > p) {
            return Err((
                "velocity_band_hz".into(),
                format!("[{p}, {st}] needs 0 < pass < stop"),
            ));
        }
        if self.travel_bins == 0 {
            return Err(("travel_bins".into(), "must be >= 1".into()));
        }
        if self.travel_bands == 0 || self.travel_bands > self.travel_bins {
            return Err((
                "travel_bands".into(),
                format!("{} must be in 1..=travel_bins", self.travel_bands),
            ));
        }
        if !(self.velocity_bin_m_s.is_finite() && self.velocity_bin_m_s > 0.0) {
            return Err(("velocity_bin_m_s".into(), "must be > 0".into()));
        }
        let (c, r) = self.speed_split_m_s;
        if !(c.is_finite() && c > 0.0 && r.is_finite() && r > 0.0) {
            return Err(("speed_split_m_s".into(), format!("[{c}, {r}] must be > 0")));
        }
        for (k, v) in [
            ("bottom_out_margin_m", self.bottom_out_margin_m),
            ("bottom_out_hysteresis_m", self.bottom_out_hysteresis_m),
            ("spectrum_max_hz", self.spectrum_max_hz),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err((k.into(), format!("{v} must be finite and >= 0")));
            }
        }
        if self.spectrum_segment < 8 {
            return Err(("spectrum_segment".into(), "must be >= 8".into()));
        }
        self.strokes
            .check()
            .map_err(|(k, m)| (format!("strokes.{k}"), m))?;
        self.phases
            .check()
            .map_err(|(k, m)| (format!("phases.{k}"), m))?;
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
    /// Full travel \[m\]: range of the travel histogram, bottom-out threshold, 100 %.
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

/// A histogram as time shares: bin edges and each bin's share of the selected samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShareHistogram {
    /// Bin edges (one more than bins).
    pub edges: Vec<f64>,
    /// Bin centres.
    pub centres: Vec<f64>,
    /// Count of each bin over the number of selected samples.
    pub share: Vec<f64>,
}

/// A least-squares line $y = a + b x$ through `n` points.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Trend {
    /// Intercept $a$.
    pub intercept: f64,
    /// Slope $b$.
    pub slope: f64,
    /// Points.
    pub n: usize,
}

/// Least-squares line through `(x, y)` points (`None` with fewer than two distinct x).
pub fn trend(points: &[(f64, f64)]) -> Option<Trend> {
    let n = points.len();
    if n < 2 {
        return None;
    }
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n as f64;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n as f64;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    Some(Trend {
        intercept: my - slope * mx,
        slope,
        n,
    })
}

/// Balance points of one end: per stroke, (largest travel in % of full travel, peak
/// velocity in m/s), and their trend lines.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Balance {
    /// Compression strokes' points.
    #[serde(skip)]
    pub compression: Vec<(f64, f64)>,
    /// Rebound strokes' points (negative velocities).
    #[serde(skip)]
    pub rebound: Vec<(f64, f64)>,
    /// Trend of the compressions: velocity \[m/s\] against travel \[%\].
    pub compression_trend: Option<Trend>,
    /// Trend of the rebounds.
    pub rebound_trend: Option<Trend>,
}

/// A spectrum of travel: Welch PSD and its peak.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TravelSpectrum {
    /// Frequencies \[Hz\] up to `spectrum_max_hz`.
    #[serde(skip)]
    pub frequency_hz: Vec<f64>,
    /// One-sided density \[m²/Hz\].
    #[serde(skip)]
    pub psd_m2_hz: Vec<f64>,
    /// Frequency of the largest density above the lowest bin \[Hz\].
    pub peak_hz: f64,
    /// Bin width \[Hz\].
    pub resolution_hz: f64,
    /// Averaged segments.
    pub segments: usize,
}

impl TravelSpectrum {
    /// The spectrum of a Welch estimate (`frequencies` ascending, `psd`, its bin width and
    /// segment count) kept up to `max_hz`, with its peak: the largest density above the
    /// lowest bin (the mean-removed estimate's lowest bin holds the drift, not a stroke).
    pub fn from_psd(
        frequencies: &[f64],
        psd: &[f64],
        resolution_hz: f64,
        segments: usize,
        max_hz: f64,
    ) -> Self {
        let keep = frequencies
            .iter()
            .take_while(|f| **f <= max_hz)
            .count()
            .min(psd.len());
        let peak = (1..keep)
            .max_by(|&i, &j| psd[i].total_cmp(&psd[j]))
            .map_or(f64::NAN, |k| frequencies[k]);
        Self {
            frequency_hz: frequencies[..keep].to_vec(),
            psd_m2_hz: psd[..keep].to_vec(),
            peak_hz: peak,
            resolution_hz,
            segments,
        }
    }
}

/// Strokes counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct StrokeCounts {
    /// Compressions.
    pub compressions: usize,
    /// Rebounds.
    pub rebounds: usize,
    /// Idlings.
    pub idlings: usize,
}

/// The report of one suspension (module docs). The serialised fields are those of the
/// summary; histograms, curves and per-sample series are for tables and plots.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SuspensionReport {
    /// Full travel \[m\].
    pub stroke_m: f64,
    /// Selected samples ...
    pub samples_used: usize,
    /// ... their time \[s\].
    pub time_used_s: f64,
    /// Strokes.
    pub strokes: StrokeCounts,
    /// Largest travel of the selected samples \[mm\] ...
    pub max_travel_mm: f64,
    /// ... in % of full travel.
    pub max_travel_pct: f64,
    /// Mean travel of the selected samples \[mm\] (dynamic sag) ...
    pub mean_travel_mm: f64,
    /// ... in % of full travel.
    pub dynamic_sag_pct: f64,
    /// Bottom-out events over the selected samples (with hysteresis).
    pub bottom_outs: u64,
    /// ... per minute of selected time.
    pub bottom_outs_per_min: f64,
    /// Sufni's count: bottom-outs per stroke summed over compressions and rebounds.
    pub bottom_outs_sufni: u64,
    /// Time bottomed \[s\].
    pub bottomed_s: f64,
    /// Mean velocity of the compression samples \[m/s\].
    pub avg_compression_m_s: f64,
    /// Largest compression peak \[m/s\].
    pub max_compression_m_s: f64,
    /// Mean velocity of the rebound samples \[m/s\] (negative).
    pub avg_rebound_m_s: f64,
    /// Most negative rebound peak \[m/s\].
    pub max_rebound_m_s: f64,
    /// Knee velocities \[rebound, compression\] \[m/s\]: $F^{-1}(0.25)$, $F^{-1}(0.75)$.
    pub knee_velocities_m_s: [f64; 2],
    /// Velocity quartiles \[m/s\].
    pub velocity_quartiles_m_s: [f64; 3],
    /// Normal fit of the selected velocities: $(\mu, \sigma)$ \[m/s\].
    pub velocity_normal_m_s: [f64; 2],
    /// Speed-band time shares.
    pub time_shares: BandShares,
    /// Balance points and trends.
    pub balance: Balance,
    /// Spectrum of travel: `None` from [`tuner_report`], filled by the caller (module docs).
    pub spectrum: Option<TravelSpectrum>,
    /// Travel histogram over \[0, stroke\] (shares of the selected samples).
    #[serde(skip)]
    pub travel_histogram: Option<ShareHistogram>,
    /// Velocity histogram (all bands).
    #[serde(skip)]
    pub velocity_histogram: Option<ShareHistogram>,
    /// Velocity histogram shares per travel band (`[band][bin]`), summing to the above.
    #[serde(skip)]
    pub velocity_by_band: Vec<Vec<f64>>,
    /// The velocity CDF on 201 points over the velocity histogram's range: $(v, F(v))$.
    #[serde(skip)]
    pub velocity_cdf: Vec<(f64, f64)>,
    /// The velocity \[m/s\] per sample.
    #[serde(skip)]
    pub velocity: Vec<f64>,
    /// The strokes.
    #[serde(skip)]
    pub stroke_list: Strokes,
}

/// The velocity method of a report.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DifferentiatorInfo {
    /// `kaiser` or `savitzky-golay`.
    pub method: VelocityMethod,
    /// FIR length (window for Savitzky-Golay).
    pub taps: usize,
    /// Its delay (compensated) \[samples\], `None` when not a whole number.
    pub delay_samples: Option<usize>,
    /// Pass and stop band edges \[Hz\] (Kaiser).
    pub band_hz: [f64; 2],
}

/// The tuner report of a log (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TunerReport {
    /// Per suspension, by name.
    pub suspensions: BTreeMap<String, SuspensionReport>,
    /// Total airtime \[s\] ...
    pub airtime_s: f64,
    /// ... in this many events.
    pub airtime_events: usize,
    /// Idle time (every end idle) \[s\].
    pub idle_s: f64,
    /// Front/rear balance: $(b_r - b_f)/|b_f|$ of the compression and rebound trend
    /// slopes (`front` and `rear` present).
    pub balance_slope_difference: Option<[f64; 2]>,
    /// The velocity differentiator.
    pub velocity_differentiator: DifferentiatorInfo,
    /// The airtimes.
    #[serde(skip)]
    pub airtimes: Vec<AirtimeEvent>,
    /// Per-sample idle and airtime flags.
    #[serde(skip)]
    pub flags: PhaseFlags,
}

/// A velocity differentiator: travel \[m\] to velocity \[m/s\].
type Differentiator = Box<dyn Fn(&[f64]) -> Result<Vec<f64>>>;

fn ctx(context: String) -> impl FnOnce(Error) -> Error {
    move |e| Error::Context {
        context,
        source: Box::new(e),
    }
}

/// The tuner report (module docs) of `suspensions` sampled at `sample_rate_hz` \[Hz\]: one
/// or two ends (`front` then `rear` for the bike's airtimes; with more, the first two).
/// Errors: settings [`TunerReportConfig::check`] rejects (as [`Error::Context`] naming
/// the key), a differentiator that cannot be designed at this rate, a travel that is
/// shorter than the velocity filter, non-finite, outside \[0, stroke\] or of another length
/// than the first, an end with no compression or rebound stroke.
pub fn tuner_report(
    suspensions: &[SuspensionTravel<'_>],
    sample_rate_hz: f64,
    cfg: &TunerReportConfig,
) -> Result<TunerReport> {
    let fs = sample_rate_hz;
    cfg.check().map_err(|(key, msg)| Error::Context {
        context: key,
        source: Box::new(Error::Invalid(msg)),
    })?;
    if suspensions.is_empty() {
        return Err(Error::Invalid("tuner_report: no suspension given".into()));
    }
    let n = suspensions[0].travel.len();
    for sus in suspensions {
        let what = format!("suspension `{}`", sus.name);
        if sus.travel.len() != n {
            return Err(Error::Invalid(format!(
                "{what}: {} samples, the first suspension has {n}",
                sus.travel.len()
            )));
        }
        if !(sus.stroke_m.is_finite() && sus.stroke_m > 0.0) {
            return Err(Error::Invalid(format!(
                "{what}: full travel {} m must be > 0",
                sus.stroke_m
            )));
        }
        crate::error::check_finite("tuner_report: travel", sus.travel)
            .map_err(ctx(what.clone()))?;
        let tol = 1e-9 * sus.stroke_m;
        if let Some((i, x)) = sus
            .travel
            .iter()
            .enumerate()
            .find(|(_, x)| **x < -tol || **x > sus.stroke_m + tol)
        {
            return Err(Error::Invalid(format!(
                "{what}: travel {:.6} m at sample {i} is outside [0, {}] m (the calibration or \
                 the full travel is wrong)",
                x, sus.stroke_m
            )));
        }
    }
    // Velocity.
    let (velocity_of, info): (Differentiator, DifferentiatorInfo) = match cfg.velocity {
        VelocityMethod::Kaiser => {
            let diff = kaiser_differentiator(&DifferentiatorSpec {
                pass_edge_hz: cfg.velocity_band_hz.0,
                stop_edge_hz: cfg.velocity_band_hz.1,
                sample_rate_hz: fs,
                ..DifferentiatorSpec::thesis_preprocessing()
            })
            .map_err(|e| ctx(format!("velocity differentiator at {fs} Hz"))(e.into()))?;
            let info = DifferentiatorInfo {
                method: VelocityMethod::Kaiser,
                taps: diff.fir.len(),
                delay_samples: diff.fir.delay_samples(),
                band_hz: [cfg.velocity_band_hz.0, cfg.velocity_band_hz.1],
            };
            // by FFT convolution: the direct form's result to rounding, ~13 instead of 245
            // multiply-adds per sample at 1 kHz (issue 21, "Speed")
            let plan = FftFir::new(&diff.fir)
                .map_err(|e| ctx(format!("velocity differentiator at {fs} Hz"))(e.into()))?;
            (Box::new(move |x: &[f64]| Ok(plan.filter_aligned(x)?)), info)
        }
        VelocityMethod::SavitzkyGolay => (
            Box::new(move |x: &[f64]| savitzky_golay_velocity(x, fs, 51, 3)),
            DifferentiatorInfo {
                method: VelocityMethod::SavitzkyGolay,
                taps: 51,
                delay_samples: Some(25),
                band_hz: [f64::NAN, f64::NAN],
            },
        ),
    };
    let mut velocities = Vec::with_capacity(suspensions.len());
    let mut strokes = Vec::with_capacity(suspensions.len());
    for sus in suspensions {
        let what = format!("suspension `{}`", sus.name);
        let v = velocity_of(sus.travel).map_err(ctx(format!("{what}: velocity")))?;
        let s = segment(sus.travel, &v, fs, sus.stroke_m, &cfg.strokes)
            .map_err(ctx(format!("{what}: strokes")))?;
        if s.strokes().next().is_none() {
            return Err(Error::Invalid(format!(
                "{what}: no compression or rebound stroke of {} mm or more: is the channel \
                 present and the calibration right?",
                cfg.strokes.stroke_min_m * 1e3
            )));
        }
        velocities.push(v);
        strokes.push(s);
    }
    // Airtimes of the first two ends (front, rear).
    let air = {
        let k = strokes.len().min(2);
        let (a, b) = strokes.split_at_mut(1);
        let mut ends: Vec<(&mut Strokes, &[f64])> = vec![(&mut a[0], suspensions[0].travel)];
        if k == 2 {
            ends.push((&mut b[0], suspensions[1].travel));
        }
        airtimes(&mut ends, &cfg.strokes, &cfg.phases)?
    };
    let refs: Vec<&Strokes> = strokes.iter().collect();
    let flags = phase_flags(&refs, &air, &cfg.phases);
    let bands = SpeedBands::new(cfg.speed_split_m_s.0, cfg.speed_split_m_s.1)?;
    let mut out = BTreeMap::new();
    for ((sus, v), s) in suspensions.iter().zip(velocities).zip(strokes) {
        let what = format!("suspension `{}`", sus.name);
        let r = end_report(sus, v, s, &flags, &bands, fs, cfg).map_err(ctx(what))?;
        out.insert(sus.name.to_string(), r);
    }
    let balance_slope_difference = match (out.get("front"), out.get("rear")) {
        (Some(f), Some(r)) => {
            let d = |a: Option<Trend>, b: Option<Trend>| match (a, b) {
                (Some(a), Some(b)) if a.slope != 0.0 => (b.slope - a.slope) / a.slope.abs(),
                _ => f64::NAN,
            };
            Some([
                d(f.balance.compression_trend, r.balance.compression_trend),
                d(f.balance.rebound_trend, r.balance.rebound_trend),
            ])
        }
        _ => None,
    };
    Ok(TunerReport {
        suspensions: out,
        airtime_s: air.iter().map(|a| a.duration_s()).sum(),
        airtime_events: air.len(),
        idle_s: flags.idle.iter().filter(|b| **b).count() as f64 / fs,
        balance_slope_difference,
        velocity_differentiator: info,
        airtimes: air,
        flags,
    })
}

/// $\hat F(g_j)$, the share of `values` at or below each point of the ascending `grid`:
/// what `core_math::stats::Ecdf::eval` gives at each point (the count of values $\le g_j$
/// over their number), without sorting the values: each value is counted at the first
/// grid point at or above it (a binary search) and the counts are summed up the grid.
fn ecdf_on_grid(values: &[f64], grid: &[f64]) -> Vec<f64> {
    let m = grid.len();
    let mut first_at = vec![0u64; m + 1];
    let (g0, span) = match (grid.first(), grid.last()) {
        (Some(&a), Some(&b)) if b > a => (a, b - a),
        _ => (0.0, 0.0),
    };
    for &v in values {
        // a guess from the (near-uniform) spacing, then settled by comparisons alone: the
        // index is the binary search's, `grid.partition_point(|&g| g < v)`
        let mut j = if span > 0.0 {
            (((v - g0) / span * (m - 1) as f64) as usize).min(m)
        } else {
            grid.partition_point(|&g| g < v)
        };
        while j > 0 && grid[j - 1] >= v {
            j -= 1;
        }
        while j < m && grid[j] < v {
            j += 1;
        }
        first_at[j] += 1;
    }
    let n = values.len() as f64;
    let mut count = 0u64;
    first_at[..grid.len()]
        .iter()
        .map(|c| {
            count += c;
            count as f64 / n
        })
        .collect()
}

fn end_report(
    sus: &SuspensionTravel<'_>,
    velocity: Vec<f64>,
    strokes: Strokes,
    flags: &PhaseFlags,
    bands: &SpeedBands,
    fs: f64,
    cfg: &TunerReportConfig,
) -> Result<SuspensionReport> {
    let x = sus.travel;
    let full = sus.stroke_m;
    let mask = cfg.mask.select(&strokes, flags);
    // One pass over the selected samples, in time order (issue 21, "Speed": no copy of the
    // selected travel, no sort): the sums are accumulated in the order the earlier
    // copies were summed (`Iterator::sum`, from -0.0), so every statistic is the same bit
    // for bit. Bottom-outs are counted run by run (a gap in the selection ends one).
    let bo_params =
        BottomOutParams::from_stroke(full, cfg.bottom_out_margin_m, cfg.bottom_out_hysteresis_m)?;
    let mut bo = super::BottomOuts {
        events: 0,
        samples_bottomed: 0,
    };
    let mut run: Option<BottomOutCounter> = None;
    let tbins = Bins::uniform(0.0, full, cfg.travel_bins)?;
    let mut th = crate::histogram::Histogram::new(tbins.clone());
    let mut shares = TimeShareCounter::new(*bands);
    let mut vs: Vec<f64> = Vec::new();
    let (mut max_x, mut sum_x, mut sum_v) = (f64::NEG_INFINITY, -0.0, -0.0);
    let (mut vmin, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut close = |run: &mut Option<BottomOutCounter>| -> Result<()> {
        if let Some(c) = run.take() {
            let b = c.result()?;
            bo.events += b.events;
            bo.samples_bottomed += b.samples_bottomed;
        }
        Ok(())
    };
    for ((&xi, &vi), &m) in x.iter().zip(&velocity).zip(&mask) {
        if !m {
            close(&mut run)?;
            continue;
        }
        run.get_or_insert_with(|| BottomOutCounter::new(bo_params))
            .push(xi);
        max_x = max_x.max(xi);
        sum_x += xi;
        th.push(xi);
        vs.push(vi);
        sum_v += vi;
        vmin = vmin.min(vi);
        vmax = vmax.max(vi);
        shares.push(vi);
    }
    close(&mut run)?;
    let used = vs.len();
    if used == 0 {
        return Err(Error::Invalid(
            "no sample is selected by the mask (every stroke is airborne or idle)".into(),
        ));
    }
    let nf = used as f64;
    let mean_x = sum_x / nf;
    let bottom_outs_sufni: u64 = strokes.strokes().map(|s| u64::from(s.bottom_outs)).sum();
    // Sufni's speeds.
    let (mut csum, mut ccount, mut cmax) = (0.0, 0usize, 0.0f64);
    for c in strokes.compressions() {
        csum += c.sum_velocity_m_s;
        ccount += c.count();
        cmax = cmax.max(c.peak_velocity_m_s);
    }
    let (mut rsum, mut rcount, mut rmax) = (0.0, 0usize, 0.0f64);
    for r in strokes.rebounds() {
        rsum += r.sum_velocity_m_s;
        rcount += r.count();
        rmax = rmax.min(r.peak_velocity_m_s);
    }
    let avg = |s: f64, c: usize| if c > 0 { s / c as f64 } else { f64::NAN };
    let shares = shares.shares()?;
    let mu = sum_v / nf;
    let sigma = (vs.iter().map(|v| (v - mu).powi(2)).sum::<f64>() / nf).sqrt();
    // Velocity histogram (its range from the selected velocities), stacked by travel band.
    let step = cfg.velocity_bin_m_s;
    let lo = ((vmin / step).floor() - 0.5) * step;
    let hi = ((vmax / step).floor() + 1.5) * step;
    let nv = ((hi - lo) / step).round().max(1.0) as usize;
    let vbins = Bins::uniform(lo, hi, nv)?;
    let mut vh = crate::histogram::Histogram::new(vbins.clone());
    let band_width = full / cfg.travel_bands as f64;
    let selected = x.iter().zip(&mask).filter(|p| *p.1).map(|p| *p.0);
    // counted as integers, then each cell's share summed as before - `1/n` added once per
    // sample, in a cell's own order: bit for bit the running float sums, without their
    // store-to-load chain per sample (issue 21, "Speed")
    let mut band_counts = vec![0u64; cfg.travel_bands * nv];
    for (xi, &vi) in selected.zip(&vs) {
        vh.push(vi);
        // `q as usize` is `q.floor().max(0.0) as usize` for every q (truncation and floor
        // agree at q >= 0; below, and for NaN, both give 0), without a libm call
        let b = ((xi / band_width) as usize).min(cfg.travel_bands - 1);
        let k = (((vi - lo) / step) as usize).min(nv - 1);
        if let Some(c) = band_counts.get_mut(b * nv + k) {
            *c += 1;
        }
    }
    let one = 1.0 / nf;
    let by_band: Vec<Vec<f64>> = band_counts
        .chunks(nv)
        .map(|band| {
            band.iter()
                .map(|&c| (0..c).fold(0.0, |s: f64, _| s + one))
                .collect()
        })
        .collect();
    let share = |h: &crate::histogram::Histogram, b: &Bins| ShareHistogram {
        edges: b.edges().to_vec(),
        centres: b.centres(),
        share: h.counts().iter().map(|c| *c as f64 / nf).collect(),
    };
    let (clo, chi) = (lo.min(-step), hi.max(step));
    let grid: Vec<f64> = (0..=200)
        .map(|i| clo + (chi - clo) * i as f64 / 200.0)
        .collect();
    let velocity_cdf = grid.iter().copied().zip(ecdf_on_grid(&vs, &grid)).collect();
    // The quartiles last: selection reorders the selected velocities.
    let quartiles: [f64; 3] = core_math::stats::quantiles_in_place(&mut vs, &[0.25, 0.5, 0.75])?
        .try_into()
        .map_err(|_| Error::Invalid("three quartiles".into()))?;
    // Balance.
    let pct = |s: &super::strokes::Stroke| 100.0 * s.max_travel_m / full;
    let comp: Vec<(f64, f64)> = strokes
        .compressions()
        .map(|s| (pct(s), s.peak_velocity_m_s))
        .collect();
    let reb: Vec<(f64, f64)> = strokes
        .rebounds()
        .map(|s| (pct(s), s.peak_velocity_m_s))
        .collect();
    let balance = Balance {
        compression_trend: trend(&comp),
        rebound_trend: trend(&reb),
        compression: comp,
        rebound: reb,
    };
    // The spectrum (Welch) is computed by the caller: `road::spectrum` is a crate of the
    // same layer (module docs).
    let spectrum = None;
    let time_used_s = nf / fs;
    Ok(SuspensionReport {
        stroke_m: full,
        samples_used: used,
        time_used_s,
        strokes: StrokeCounts {
            compressions: strokes.compressions().count(),
            rebounds: strokes.rebounds().count(),
            idlings: strokes.idlings().count(),
        },
        max_travel_mm: 1e3 * max_x,
        max_travel_pct: 100.0 * max_x / full,
        mean_travel_mm: 1e3 * mean_x,
        dynamic_sag_pct: 100.0 * mean_x / full,
        bottom_outs: bo.events,
        bottom_outs_per_min: bo.events as f64 / (time_used_s / 60.0),
        bottom_outs_sufni,
        bottomed_s: bo.samples_bottomed as f64 / fs,
        avg_compression_m_s: avg(csum, ccount),
        max_compression_m_s: cmax,
        avg_rebound_m_s: avg(rsum, rcount),
        max_rebound_m_s: rmax,
        knee_velocities_m_s: [quartiles[0], quartiles[2]],
        velocity_quartiles_m_s: quartiles,
        velocity_normal_m_s: [mu, sigma],
        time_shares: shares.into(),
        balance,
        spectrum,
        travel_histogram: Some(share(&th, &tbins)),
        velocity_histogram: Some(share(&vh, &vbins)),
        velocity_by_band: by_band,
        velocity_cdf,
        velocity,
        stroke_list: strokes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{PI, TAU};

    #[test]
    fn content_decimation_keeps_five_times_the_stop_edge() {
        let c = TunerReportConfig::default();
        assert_eq!(c.content_decimation(1000.0), 5); // 200 Hz for the 40 Hz stop edge
        assert_eq!(c.content_decimation(1600.0), 8);
        assert_eq!(c.content_decimation(100.0), 1);
        assert_eq!(c.content_decimation(f64::NAN), 1);
    }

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
                travel_bands: 30,
                ..d()
            }),
            "travel_bands"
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
                strokes: StrokeParams {
                    stroke_min_m: 0.0,
                    ..Default::default()
                },
                ..d()
            }),
            "strokes.stroke_min_m"
        );
        assert_eq!(
            key(TunerReportConfig {
                phases: PhaseRules {
                    airtime_max_s: 0.1,
                    ..Default::default()
                },
                ..d()
            }),
            "phases.airtime_max_s"
        );
        d().check().unwrap();
    }

    fn sine(n: usize, fs: f64, f: f64, c: f64, a: f64) -> Vec<f64> {
        (0..n)
            .map(|i| c - a * (TAU * f * i as f64 / fs).cos())
            .collect()
    }

    /// The sine's known answers through the whole report (Savitzky-Golay velocity: exact for
    /// the cubic part, 51 samples of a 1 Hz sine at 1 kHz lose 1e-5 relative).
    #[test]
    fn a_sine_gives_its_speeds_shares_histogram_and_spectrum_peak() {
        let fs = 1000.0;
        let (f, c, a) = (1.0, 0.05, 0.04);
        let x = sine(60_000, fs, f, c, a);
        let sus = [SuspensionTravel {
            name: "rear",
            travel: &x,
            stroke_m: 0.1,
        }];
        let cfg = TunerReportConfig {
            velocity: VelocityMethod::SavitzkyGolay,
            ..Default::default()
        };
        let r = tuner_report(&sus, fs, &cfg).unwrap();
        let e = &r.suspensions["rear"];
        assert_eq!((e.strokes.compressions, e.strokes.rebounds), (60, 60));
        let vp = TAU * f * a;
        // Peak speed 2 pi f a; SG smoothing of a 1 Hz sine over 51 ms: < 1e-4 relative.
        assert!(
            (e.max_compression_m_s - vp).abs() < 1e-4 * vp,
            "{}",
            e.max_compression_m_s
        );
        assert!((e.max_rebound_m_s + vp).abs() < 1e-4 * vp);
        // Mean speed 4 f a (continuous); the sampled strokes lose their zero-speed ends:
        // within 0.5 %.
        assert!((e.avg_compression_m_s / (4.0 * f * a) - 1.0).abs() < 5e-3);
        assert!((e.avg_rebound_m_s / (-4.0 * f * a) - 1.0).abs() < 5e-3);
        // High-speed share above t = 0.2 m/s: |v| > t for a fraction 1 - (2/pi) asin(t/vp)
        // of the time, half of it in compression (to one sample per stroke: 0.2 %).
        let hs = 1.0 - 2.0 / PI * (0.2 / vp).asin();
        assert!((e.time_shares.high_speed_compression - hs / 2.0).abs() < 2e-3);
        assert!((e.time_shares.high_speed_rebound - hs / 2.0).abs() < 2e-3);
        // Travel histogram: arcsine law, share of [x1, x2] = (asin(u2) - asin(u1)) / pi
        // with u = (x - c)/a; 5 % bins of 100 mm. The log is periodic with 1000 samples per
        // period and crosses a bin twice per period, each crossing counted to one sample:
        // 2e-3 absolute, plus the two zero-speed samples per period left out (0.2 %).
        let th = e.travel_histogram.as_ref().unwrap();
        for (k, s) in th.share.iter().enumerate() {
            let u = |x: f64| ((x - c) / a).clamp(-1.0, 1.0).asin();
            let exact = (u(th.edges[k + 1]) - u(th.edges[k])) / PI;
            assert!((s - exact).abs() < 2.5e-3, "bin {k}: {s} vs {exact}");
        }
        assert!((e.dynamic_sag_pct - 50.0).abs() < 0.05);
        // Stacked velocity histogram sums to the plain one.
        let vh = e.velocity_histogram.as_ref().unwrap();
        for (k, s) in vh.share.iter().enumerate() {
            let sum: f64 = e.velocity_by_band.iter().map(|b| b[k]).sum();
            assert!((sum - s).abs() < 1e-12);
        }
        // Balance: every compression peaks at 90 % (c + a = 90 mm) and 2 pi f a.
        for p in &e.balance.compression {
            assert!((p.0 - 90.0).abs() < 1e-3 && (p.1 - vp).abs() < 1e-4 * vp);
        }
    }

    #[test]
    fn the_issue_s_idle_and_flights_log_gives_two_airtimes_through_the_report() {
        let fs = 1000.0;
        let (x, _) = super::super::strokes::tests_support::idle_and_two_flights(fs);
        let sus = [
            SuspensionTravel {
                name: "front",
                travel: &x,
                stroke_m: 0.15,
            },
            SuspensionTravel {
                name: "rear",
                travel: &x,
                stroke_m: 0.12,
            },
        ];
        for velocity in [VelocityMethod::Kaiser, VelocityMethod::SavitzkyGolay] {
            let cfg = TunerReportConfig {
                velocity,
                ..Default::default()
            };
            let r = tuner_report(&sus, fs, &cfg).unwrap();
            assert_eq!(r.airtime_events, 2, "{velocity:?}: {:?}", r.airtimes);
            // Each flight is 0.8 s; the filters smear its edges by a few ms.
            assert!((r.airtime_s - 1.6).abs() < 0.05, "{}", r.airtime_s);
            assert!((r.idle_s - 6.0).abs() < 0.1, "{}", r.idle_s);
        }
    }

    #[test]
    fn bad_input_gives_clear_errors() {
        let fs = 1000.0;
        let x = sine(5000, fs, 1.0, 0.05, 0.04);
        let cfg = TunerReportConfig::default();
        let over = tuner_report(
            &[SuspensionTravel {
                name: "rear",
                travel: &x,
                stroke_m: 0.08,
            }],
            fs,
            &cfg,
        )
        .unwrap_err()
        .to_string();
        assert!(over.contains("outside [0, 0.08]"), "{over}");
        let flat = vec![0.02; 5000];
        let none = tuner_report(
            &[SuspensionTravel {
                name: "front",
                travel: &flat,
                stroke_m: 0.1,
            }],
            fs,
            &cfg,
        )
        .unwrap_err()
        .to_string();
        assert!(none.contains("no compression or rebound"), "{none}");
        let short = tuner_report(
            &[
                SuspensionTravel {
                    name: "front",
                    travel: &x,
                    stroke_m: 0.1,
                },
                SuspensionTravel {
                    name: "rear",
                    travel: &x[..100],
                    stroke_m: 0.1,
                },
            ],
            fs,
            &cfg,
        )
        .unwrap_err()
        .to_string();
        assert!(short.contains("100 samples"), "{short}");
    }
}
