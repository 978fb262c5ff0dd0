//! The lap estimate as a stream (issue 16): a log of any length in constant memory.
//!
//! [`crate::pipeline::estimate_lap`] holds the whole lap: the thesis' per-lap mean
//! corrections (3.3.1, step 4) need every sample before the first output, so its memory
//! grows with the log (about 500 B per sample at its peak: 1.5 GB for 30 minutes at
//! 1600 Hz). [`LapStream`] takes one raw sample at a time and keeps only running state
//! (the estimate kind's default `mode = "auto"` takes it for logs whose batch peak would
//! exceed 256 MiB: [`auto_streams`]):
//!
//! 1. the input checks of [`crate::SensorData::repair_gaps`] and
//!    [`crate::SensorData::check_plausibility`] as a stream ([`InputStream`]): the same
//!    repairs and the same findings in the same order, delayed by at most
//!    `max_spike_samples + spike_window / 2 + 1` samples (plus a gap being repaired);
//! 2. the streaming preprocessing ([`crate::preprocess::Streamer`]: causal filters, every
//!    path delayed to the latency $D$, the per-lap means replaced by exponentially
//!    weighted running means of time constant `running_mean_s`), with the batch's
//!    linear-phase FIRs in block FFT form ([`crate::Preprocessor::block_streamer`]: the
//!    direct FIRs' output to rounding, 2.2 s later at the thesis' filters and 1600 Hz, at
//!    about 7 instead of 300 multiply-adds per filter and sample; the truth comparison's
//!    lowpass too);
//! 3. the per-sample solve of [`crate::solve`] with rider B, the static rider or none
//!    (rider A integrates along the whole lap and needs the batch);
//! 4. the lap summary ([`crate::LapSummary`]) from accumulators: rms4 and rms8 by
//!    [`metrics::means::PowerMean`] (equal to the batch sums to $10^{-12}$ relative),
//!    detachments by [`metrics::contact::DetachmentCounter`] (the batch's counting rule),
//!    flying times and impulses by counts and sums;
//! 5. every `store_every`-th estimate kept ([`StreamedLap::stored`]) for the files.
//!
//! Output sample $i$ is the estimate at input time $i/f_s$: the first $D$ outputs of the
//! stream (before the log's start) are dropped and the last $D$ are produced by holding the
//! last input sample. The stream is therefore not the batch: its filters are causal and
//! start from rest, its means are running means. On the fixture laps the two agree as
//! `docs/validation/estimator.md` ("Streaming") states; with `streaming_filter =
//! "linear-phase"` and no mean correction they are equal after the start-up transient.
//!
//! ```
//! use bike_planar::params::BikeConfig;
//! use bike_planar::forward::ForwardConfig;
//! use estimator::{PreprocessConfig, Preprocessor, RiderModel, EstimatorConfig, LapOptions};
//! use estimator::stream::{LapStream, StreamSettings};
//! let bike = BikeConfig::virtual_experiment().check()?;
//! let susp = ForwardConfig::from_bike(&bike).check()?;
//! let pre = Preprocessor::for_rate(&PreprocessConfig::default(), 1600.0, &bike)?;
//! let mut lap = LapStream::new(&pre, &bike, &susp, &RiderModel::default(),
//!     &EstimatorConfig::default(), &StreamSettings::default())?;
//! let mut raw = [0.0; 13];
//! raw[estimator::SensorId::A1SeatZ as usize] = -9.81;
//! raw[estimator::SensorId::L6ForkTravel as usize] = 0.09;
//! raw[estimator::SensorId::L9ShockTravel as usize] = 0.03;
//! for _ in 0..3200 {
//!     lap.push(&raw, None)?;
//! }
//! let out = lap.finish()?;
//! assert_eq!(out.samples, 3200);
//! assert_eq!(out.stored.estimates.len(), 3200 / 16);
//! # Ok::<(), estimator::Error>(())
//! ```

use std::collections::{BTreeMap, VecDeque};

use bike_planar::forward::{Coast, Flat, ForwardConfig, ForwardModel, NoRider};
use bike_planar::kinematics::ZS;
use bike_planar::params::Bike;
use core_math::signal::FftFirStream;
use metrics::Accumulator;
use metrics::contact::DetachmentCounter;
use metrics::means::PowerMean;

use crate::pipeline::{
    FlyingTime, LapEstimate, LapOptions, LapSummary, NamedSeries, PerSample, PerWheel, Rms8Normal,
};
use crate::preprocess::{
    InputChecks, InputFinding, Preprocessor, Streamer, hampel_flag, range_key, slide_sorted,
};
use crate::solve::{Estimator, EstimatorConfig, FORCE_NAMES, Status, simple_methods_from};
use crate::truth::{ForceError, TruthError};
use crate::{Error, Result, RiderModel};
use bike_planar::sensors::SensorId;

/// How long the first sample is held before the log's start \[s\] (plus the latency): the
/// default Butterworth lowpass (4th order, 20 Hz) settles to 1e-6 of a step within 0.25 s;
/// 1 s also covers the linear-phase FIRs' 0.2 s and slower custom filters.
pub const WARMUP_S: f64 = 1.0;

/// Peak memory of the batch estimate ([`crate::estimate_lap`] and the files written from
/// it) per sample of the log \[bytes\]: valgrind massif on the 55 s, 1600 Hz lap puts the
/// peak at about 500 B per sample (`docs/validation.md`, "End-to-end speed"; 1.39 GB
/// measured for 30 minutes, 2.88 M samples).
pub const BATCH_PEAK_BYTES_PER_SAMPLE: u64 = 500;

/// The largest batch peak the automatic choice allows \[bytes\]: 256 MiB, so that a log of
/// any length stays within issue 16's 300 MB (the stream holds about 170 MB for 30
/// minutes at 1600 Hz): up to 536,870 samples, 5.6 minutes at 1600 Hz.
pub const AUTO_BATCH_PEAK_BYTES: u64 = 256 << 20;

/// Whether a log of `samples` is better estimated as a [`LapStream`] than whole (the
/// estimate kind's `mode = "auto"`): when the batch's estimated peak,
/// [`BATCH_PEAK_BYTES_PER_SAMPLE`] per sample, exceeds [`AUTO_BATCH_PEAK_BYTES`] or the
/// experiment's `memory_limit` \[bytes\]. Never with rider A, which integrates along the
/// whole lap. On long logs the two agree with the truth equally well (30-minute lap: N_f
/// 1.78 % streamed, 1.79 % batch; `docs/validation/estimator.md`).
pub fn auto_streams(samples: usize, memory_limit: u64, rider: &RiderModel) -> bool {
    auto_stream(samples, memory_limit, rider).is_some()
}

/// Why [`auto_streams`] streams a log: the batch's estimated peak and the bound it exceeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AutoStream {
    /// The batch's estimated peak, [`BATCH_PEAK_BYTES_PER_SAMPLE`] per sample \[bytes\].
    pub batch_peak_bytes: u64,
    /// The smaller of [`AUTO_BATCH_PEAK_BYTES`] and the memory limit \[bytes\].
    pub bound_bytes: u64,
}

/// [`auto_streams`] with its figures: `Some` when the log of `samples` is to be streamed.
pub fn auto_stream(samples: usize, memory_limit: u64, rider: &RiderModel) -> Option<AutoStream> {
    if matches!(rider, RiderModel::A(_)) {
        return None;
    }
    let batch_peak_bytes = (samples as u64).saturating_mul(BATCH_PEAK_BYTES_PER_SAMPLE);
    let bound_bytes = AUTO_BATCH_PEAK_BYTES.min(memory_limit);
    (batch_peak_bytes > bound_bytes).then_some(AutoStream {
        batch_peak_bytes,
        bound_bytes,
    })
}

/// Settings of a [`LapStream`] besides the preprocessing and the solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StreamSettings {
    /// The input checks (as the batch's `preprocess.input_checks`).
    pub input_checks: InputChecks,
    /// The lap summary's options.
    pub summary: LapOptions,
    /// Keep every n-th estimate, its inputs and truth for the files (>= 1; default 16).
    pub store_every: usize,
    /// Keep the 26 series of [`LapEstimate::series`] at every n-th sample (0: none;
    /// default 8, the content rate at 1600 Hz).
    pub series_every: usize,
}

impl Default for StreamSettings {
    fn default() -> Self {
        Self {
            input_checks: InputChecks::default(),
            summary: LapOptions::default(),
            store_every: 16,
            series_every: 8,
        }
    }
}

/// Per channel: the gap repair, the range check, dead stretches, the Hampel test and
/// spikes, in that order, as the batch applies them.
#[derive(Debug, Clone)]
struct ChannelCheck {
    sensor: SensorId,
    range: (f64, f64),
    /// Samples received (raw).
    received: usize,
    /// The last finite raw value, and the non-finite run after it.
    last_finite: Option<f64>,
    gap: usize,
    repaired: usize,
    /// Samples past the repair (index of the next one).
    checked: usize,
    /// Dead stretches: the open run (value, start, length) and the closed ones.
    run: Option<(f64, usize, usize)>,
    dead: Vec<(f64, usize, usize)>,
    min: f64,
    max: f64,
    /// The Hampel window: the last `w` values in order and sorted.
    ring: VecDeque<f64>,
    win: Vec<f64>,
    /// Index of the next sample to be flagged.
    flagged: usize,
    /// The current run of flagged samples (its values) and the sample before it.
    pend: Vec<f64>,
    prev: Option<f64>,
    spikes: Vec<InputFinding>,
    /// Checked (and repaired) values ready for the preprocessing.
    out: VecDeque<f64>,
}

/// The input checks of the batch ([`crate::SensorData::repair_gaps`] and
/// [`crate::SensorData::check_plausibility`]) as a stream over the channels of a sensor
/// set: the same repaired values, the same findings in the same order (module docs). An
/// error names the sensor and sample as the batch does; when two channels are both bad the
/// stream names the one whose bad sample comes first in time, the batch the first channel.
#[derive(Debug, Clone)]
pub struct InputStream {
    cfg: InputChecks,
    fs: f64,
    dead_len: usize,
    channels: Vec<ChannelCheck>,
}

impl InputStream {
    /// The checks of `cfg` on the sensors `set` takes, at `sample_rate_hz`. Errors: the
    /// settings' (named).
    pub fn new(set: crate::SensorSet, cfg: &InputChecks, sample_rate_hz: f64) -> Result<Self> {
        cfg.check()?;
        let w = cfg.spike_window;
        Ok(Self {
            cfg: *cfg,
            fs: sample_rate_hz,
            dead_len: (cfg.dead_s * sample_rate_hz).ceil().max(2.0) as usize,
            channels: SensorId::ALL
                .into_iter()
                .filter(|s| set.contains(*s))
                .map(|s| ChannelCheck {
                    sensor: s,
                    range: cfg.range(s),
                    received: 0,
                    last_finite: None,
                    gap: 0,
                    repaired: 0,
                    checked: 0,
                    run: None,
                    dead: Vec::new(),
                    min: f64::INFINITY,
                    max: f64::NEG_INFINITY,
                    ring: VecDeque::with_capacity(w),
                    win: Vec::with_capacity(w),
                    flagged: 0,
                    pend: Vec::new(),
                    prev: None,
                    spikes: Vec::new(),
                    out: VecDeque::new(),
                })
                .collect(),
        })
    }

    /// Takes one raw sample (`raw[s as usize]` for sensor `s`, SI units; the others are
    /// ignored). Errors: a value outside its range, a non-finite run longer than
    /// `max_spike_samples` or at the start.
    pub fn push(&mut self, raw: &[f64; 13]) -> Result<()> {
        for c in 0..self.channels.len() {
            let x = raw[self.channels[c].sensor as usize];
            self.receive(c, x)?;
        }
        Ok(())
    }

    /// The next checked sample of every channel, when every channel has one (`row` keeps
    /// the entries of sensors outside the set).
    pub fn pop(&mut self, row: &mut [f64; 13]) -> bool {
        if self.channels.iter().any(|c| c.out.is_empty()) {
            return false;
        }
        for c in &mut self.channels {
            row[c.sensor as usize] = c.out.pop_front().unwrap_or(0.0);
        }
        true
    }

    /// The end of the log: a pending non-finite run is an error (at the end, as the
    /// batch's), the last samples are flagged with the last window, open runs close.
    pub fn finish(&mut self) -> Result<()> {
        for c in 0..self.channels.len() {
            let ch = &self.channels[c];
            if ch.gap > 0 {
                return Err(self.gap_error(c, ch.gap, ch.received - ch.gap));
            }
            self.finish_channel(c);
        }
        Ok(())
    }

    /// The repaired non-finite samples per sensor (as
    /// [`crate::SensorData::repair_gaps`]) and the findings (as
    /// [`crate::SensorData::check_plausibility`]), after [`InputStream::finish`].
    pub fn report(&self) -> (Vec<(SensorId, usize)>, Vec<InputFinding>) {
        let repaired = self
            .channels
            .iter()
            .filter(|c| c.repaired > 0)
            .map(|c| (c.sensor, c.repaired))
            .collect();
        let mut findings = Vec::new();
        for c in &self.channels {
            for &(v, start, len) in &c.dead {
                let saturated = c.min < c.max && (v == c.max || v == c.min);
                findings.push(InputFinding {
                    channel: c.sensor.name(),
                    finding: if saturated { "saturated" } else { "dead" },
                    sample: start,
                    time_s: start as f64 / self.fs,
                    samples: len,
                    repaired: false,
                });
            }
            findings.extend(c.spikes.iter().cloned());
        }
        (repaired, findings)
    }

    fn gap_error(&self, c: usize, run: usize, start: usize) -> Error {
        Error::Input(format!(
            "sensor {}: {run} non-finite samples from sample {start} (repair allows at most {}, inside the log)",
            self.channels[c].sensor.symbol(),
            self.cfg.max_spike_samples
        ))
    }

    /// Stage 1: the gap repair (batch: linear interpolation between the finite
    /// neighbours of a run of at most `max_spike_samples`).
    fn receive(&mut self, c: usize, x: f64) -> Result<()> {
        let enabled = self.cfg.enabled;
        let max_gap = self.cfg.max_spike_samples;
        let ch = &mut self.channels[c];
        ch.received += 1;
        if !enabled {
            // no checks: the preprocessing rejects a non-finite sample itself
            ch.out.push_back(x);
            return Ok(());
        }
        if !x.is_finite() {
            ch.gap += 1;
            let (run, start) = (ch.gap, ch.received - ch.gap);
            if ch.last_finite.is_none() || run > max_gap {
                return Err(self.gap_error(c, run, start));
            }
            return Ok(());
        }
        if ch.gap > 0 {
            let (a, run) = (ch.last_finite.unwrap_or(x), ch.gap);
            for k in 0..run {
                let u = (k + 1) as f64 / (run + 1) as f64;
                self.check(c, a + u * (x - a))?;
            }
            let ch = &mut self.channels[c];
            ch.repaired += run;
            ch.gap = 0;
        }
        self.channels[c].last_finite = Some(x);
        self.check(c, x)
    }

    /// Stage 2: the range, dead stretches, the Hampel window.
    fn check(&mut self, c: usize, v: f64) -> Result<()> {
        let (fs, dead_len, w) = (self.fs, self.dead_len, self.cfg.spike_window);
        let ch = &mut self.channels[c];
        let i = ch.checked;
        ch.checked += 1;
        let (lo, hi) = ch.range;
        if !(lo..=hi).contains(&v) {
            let s = ch.sensor;
            return Err(Error::Input(format!(
                "sensor {} ({}): sample {i} at t = {:.4} s is {} {}, outside its plausible \
                 range [{lo}, {hi}] (input_checks.{} to widen it)",
                s.name(),
                s.symbol(),
                i as f64 / fs,
                v,
                s.unit(),
                range_key(s)
            )));
        }
        ch.min = ch.min.min(v);
        ch.max = ch.max.max(v);
        match &mut ch.run {
            Some((val, _, len)) if *val == v => *len += 1,
            run => {
                if let Some((val, start, len)) = *run
                    && len >= dead_len
                {
                    ch.dead.push((val, start, len));
                }
                *run = Some((v, i, 1));
            }
        }
        // the Hampel window of the last w values
        if ch.ring.len() == w {
            let old = ch.ring.pop_front().unwrap_or(v);
            slide_sorted(&mut ch.win, old, v);
        } else {
            let j = ch.win.partition_point(|u| *u <= v);
            ch.win.insert(j, v);
        }
        ch.ring.push_back(v);
        if ch.ring.len() == w {
            let half = w / 2;
            // the first full window flags samples 0..=half, each later one the sample
            // half before its newest (batch: the window centred on k, clamped at the ends)
            let upto = if ch.flagged == 0 { half } else { ch.flagged };
            while ch.flagged <= upto {
                let k = ch.flagged - (ch.checked - w);
                let x = ch.ring[k];
                let flag = hampel_flag(&ch.win, x, self.cfg.spike_mads);
                ch.flagged += 1;
                Self::spike_stage(&self.cfg, fs, ch, x, flag);
            }
        }
        Ok(())
    }

    /// Stage 3: runs of flagged samples; runs of at most `max_spike_samples` with a
    /// neighbour on each side are spikes (repaired with `repair_spikes`).
    fn spike_stage(cfg: &InputChecks, fs: f64, ch: &mut ChannelCheck, x: f64, flag: bool) {
        if flag {
            ch.pend.push(x);
            return;
        }
        if !ch.pend.is_empty() {
            let run = ch.pend.len();
            let start = ch.flagged - 1 - run;
            match ch.prev {
                Some(a) if run <= cfg.max_spike_samples => {
                    if cfg.repair_spikes {
                        for (m, p) in ch.pend.iter_mut().enumerate() {
                            let u = (m + 1) as f64 / (run + 1) as f64;
                            *p = a + u * (x - a);
                        }
                    }
                    ch.spikes.push(InputFinding {
                        channel: ch.sensor.name(),
                        finding: "spike",
                        sample: start,
                        time_s: start as f64 / fs,
                        samples: run,
                        repaired: cfg.repair_spikes,
                    });
                }
                _ => {}
            }
            ch.out.extend(ch.pend.drain(..));
        }
        ch.out.push_back(x);
        ch.prev = Some(x);
    }

    fn finish_channel(&mut self, c: usize) {
        let (cfg, fs, dead_len, w) = (self.cfg, self.fs, self.dead_len, self.cfg.spike_window);
        let ch = &mut self.channels[c];
        if !cfg.enabled {
            return;
        }
        if let Some((val, start, len)) = ch.run.take()
            && len >= dead_len
        {
            ch.dead.push((val, start, len));
        }
        if ch.checked < w {
            // too short for the spike test (the batch skips it): every value as it is
            ch.out.extend(ch.ring.drain(..));
            return;
        }
        // the last half of the samples against the last window
        while ch.flagged < ch.checked {
            let k = ch.flagged - (ch.checked - w);
            let x = ch.ring[k];
            let flag = hampel_flag(&ch.win, x, cfg.spike_mads);
            ch.flagged += 1;
            Self::spike_stage(&cfg, fs, ch, x, flag);
        }
        // a run reaching the end is no spike
        ch.out.extend(ch.pend.drain(..));
    }
}

/// The result of a [`LapStream`].
#[derive(Debug, Clone, PartialEq)]
pub struct StreamedLap {
    /// Samples estimated (the log's length).
    pub samples: usize,
    /// The lap summary from the accumulators (module docs).
    pub summary: LapSummary,
    /// Every `store_every`-th estimate (sample 0, k, 2k, ...), at the rate `fs / k`.
    pub stored: LapEstimate,
    /// The decimation of `stored`.
    pub store_every: usize,
    /// The 26 series of [`LapEstimate::series`] at every `series_every`-th sample (empty
    /// series when `series_every` is 0).
    pub series: Vec<NamedSeries>,
    /// The raw inputs at the stored samples, after the input checks (`[s as usize]` for
    /// sensor `s`; 0 outside the set).
    pub stored_inputs: Vec<[f64; 13]>,
    /// The true forces at the stored samples, when they were pushed.
    pub stored_truth: Vec<[f64; 5]>,
    /// Non-finite samples repaired per sensor and the input findings (as the batch's).
    pub repaired: Vec<(SensorId, usize)>,
    /// The input findings.
    pub findings: Vec<InputFinding>,
    /// The latency of the streaming preprocessing \[samples\].
    pub latency_samples: usize,
    /// The errors against the true forces, when they were pushed (keyed by
    /// [`FORCE_NAMES`]); the band-limited truth is the truth through the preprocessing's
    /// lowpass FIR, causal and delayed by its half length (the batch filters it
    /// zero-phase with odd padding: the two differ in the first and last half lengths).
    pub truth: Option<BTreeMap<&'static str, ForceError>>,
}

/// Sums of [`crate::truth::truth_errors`] for one force.
#[derive(Debug, Clone, Copy, Default)]
struct ErrorSums {
    se: f64,
    st: f64,
    peak: f64,
}

impl ErrorSums {
    #[inline]
    fn add(&mut self, e: f64, t: f64) {
        self.se += (e - t) * (e - t);
        self.st += t * t;
        self.peak = self.peak.max((e - t).abs());
    }
    fn value(&self) -> TruthError {
        TruthError {
            rms_error_over_rms_truth: if self.st > 0.0 {
                (self.se / self.st).sqrt()
            } else {
                f64::NAN
            },
            peak_error_n: self.peak,
        }
    }
}

/// The truth comparison as a stream: raw errors at once, the band-limited truth through
/// causal FIRs whose output is aligned by holding the estimate for the FIR's delay.
#[derive(Debug, Clone)]
struct TruthStream {
    firs: Vec<FftFirStream>,
    delay: usize,
    /// Estimates waiting for their band-limited truth.
    held: VecDeque<[f64; 5]>,
    raw: [ErrorSums; 5],
    band: [ErrorSums; 5],
    /// Samples fed to the FIRs.
    fed: usize,
    last: [f64; 5],
}

/// The tyre forces along a log from one raw sample at a time (module docs).
pub struct LapStream<'a> {
    bike: &'a Bike,
    checks: InputStream,
    streamer: Streamer,
    latency: usize,
    /// Samples of the first input pushed before it (`WARMUP_S` plus the latency).
    warmup: usize,
    est: Estimator<'a>,
    model: ForwardModel<'a, Flat, NoRider, Coast>,
    rider: PerSample,
    rider_mass: f64,
    settings: StreamSettings,
    fs: f64,
    /// Raw samples pushed, estimates produced (including the dropped first `latency`).
    pushed: usize,
    produced: usize,
    last_raw: [f64; 13],
    /// Checked inputs waiting for the preprocessing's latency (to be stored beside their
    /// estimate).
    inputs: VecDeque<[f64; 13]>,
    truth_in: VecDeque<[f64; 5]>,
    truth: Option<TruthStream>,
    acc: Accumulators,
    stored: LapEstimate,
    stored_inputs: Vec<[f64; 13]>,
    stored_truth: Vec<[f64; 5]>,
    series: Vec<NamedSeries>,
}

struct Accumulators {
    zdd: PowerMean,
    nf: PowerMean,
    nr: PowerMean,
    total: PowerMean,
    det: [DetachmentCounter; 2],
    airborne: [usize; 3],
    impulse: [f64; 3],
    not_converged: usize,
    bad: Option<(usize, f64)>,
}

impl<'a> LapStream<'a> {
    /// A stream with the filters of `pre` (its streaming form), the bike, its suspension,
    /// the rider model, the solve settings and `settings`. Errors: rider A (it needs the
    /// whole lap: use [`crate::estimate_lap`]), invalid settings.
    pub fn new(
        pre: &Preprocessor,
        bike: &'a Bike,
        suspension: &'a ForwardConfig,
        rider_model: &RiderModel,
        cfg: &EstimatorConfig,
        settings: &StreamSettings,
    ) -> Result<Self> {
        let opt = &settings.summary;
        for (name, v) in [
            ("min_detachment_s", opt.min_detachment_s),
            ("min_contact_s", opt.min_contact_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::Parameter {
                    name,
                    value: v,
                    reason: "must be finite and >= 0",
                });
            }
        }
        if !opt.detachment_threshold_n.is_finite() {
            return Err(Error::Parameter {
                name: "detachment_threshold_n",
                value: opt.detachment_threshold_n,
                reason: "must be finite",
            });
        }
        if settings.store_every == 0 {
            return Err(Error::Parameter {
                name: "store_every",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        let rider = PerSample::evaluated(rider_model)?;
        let fs = pre.lowpass().sample_rate_hz();
        let streamer = pre.block_streamer()?;
        let latency = streamer.latency_samples();
        let min_len = (opt.min_detachment_s * fs).round() as usize;
        let min_gap = (opt.min_contact_s * fs).round() as usize;
        let thr = opt.detachment_threshold_n;
        Ok(Self {
            bike,
            checks: InputStream::new(pre.config().set, &settings.input_checks, fs)?,
            streamer,
            latency,
            warmup: latency + (WARMUP_S * fs).ceil() as usize,
            est: Estimator::new(bike, *cfg)?,
            model: ForwardModel::new(bike, suspension, Flat, NoRider, Coast)?,
            rider,
            rider_mass: rider_model.mass(),
            settings: *settings,
            fs,
            pushed: 0,
            produced: 0,
            last_raw: [0.0; 13],
            inputs: VecDeque::with_capacity(latency + 1),
            truth_in: VecDeque::with_capacity(latency + 1),
            truth: None,
            acc: Accumulators {
                zdd: PowerMean::new(4.0)?,
                nf: PowerMean::new(8.0)?,
                nr: PowerMean::new(8.0)?,
                total: PowerMean::new(8.0)?,
                det: [
                    DetachmentCounter::new(thr, min_len, min_gap),
                    DetachmentCounter::new(thr, min_len, min_gap),
                ],
                airborne: [0; 3],
                impulse: [0.0; 3],
                not_converged: 0,
                bad: None,
            },
            stored: LapEstimate {
                sample_rate_hz: fs / settings.store_every as f64,
                estimates: Vec::new(),
                simple: Vec::new(),
                rider: Vec::new(),
                suspension: Vec::new(),
            },
            stored_inputs: Vec::new(),
            stored_truth: Vec::new(),
            series: crate::pipeline::empty_series(0),
        })
    }

    /// Enables the truth comparison with the preprocessing's lowpass `lowpass` (call
    /// before the first [`LapStream::push`]; every push then carries the true forces).
    /// The band-limiting runs the lowpass in block FFT form (its hop later; the direct
    /// FIR's output to rounding). Errors: a filter the block form cannot plan.
    pub fn compare_with_truth(&mut self, lowpass: &core_math::signal::Fir) -> Result<()> {
        let fir = FftFirStream::new(lowpass)?;
        self.truth = Some(TruthStream {
            delay: lowpass.delay_samples().unwrap_or(0) + fir.hop(),
            firs: vec![fir; 5],
            held: VecDeque::new(),
            raw: [ErrorSums::default(); 5],
            band: [ErrorSums::default(); 5],
            fed: 0,
            last: [0.0; 5],
        });
        Ok(())
    }

    /// Pushes one raw sample (`raw[s as usize]` for sensor `s`, SI units) and, with the
    /// truth comparison on, its true forces $[N_f, N_r, B_f, B_r, D_r]$. Errors: the input
    /// checks', a non-finite sample the checks let through, a failed solve (named with its
    /// sample).
    pub fn push(&mut self, raw: &[f64; 13], truth: Option<&[f64; 5]>) -> Result<()> {
        self.checks.push(raw)?;
        self.last_raw = *raw;
        self.pushed += 1;
        if self.truth.is_some() {
            let t = truth.ok_or_else(|| {
                Error::Input(format!("sample {}: the truth is missing", self.pushed - 1))
            })?;
            self.truth_in.push_back(*t);
        }
        let mut row = [0.0; 13];
        while self.checks.pop(&mut row) {
            self.preprocess(&row)?;
        }
        Ok(())
    }

    fn preprocess(&mut self, row: &[f64; 13]) -> Result<()> {
        if self.inputs.is_empty() && self.produced == 0 {
            // the first sample held before the log's start, so that the causal filters
            // start in their steady state for it rather than from rest (module docs)
            for _ in 0..self.warmup {
                self.streamer.push(row)?;
            }
            self.streamer.restart_means();
        }
        let m = self.streamer.push(row)?;
        self.inputs.push_back(*row);
        let k = self.produced;
        self.produced += 1;
        if k < self.latency {
            // the motion of a sample before the log's start
            return Ok(());
        }
        let input = self.inputs.pop_front().unwrap_or(*row);
        self.estimate(k - self.latency, &m, &input)
    }

    fn estimate(
        &mut self,
        i: usize,
        m: &crate::preprocess::Motion,
        input: &[f64; 13],
    ) -> Result<()> {
        let bike = self.bike;
        let crate::pipeline::SampleEstimate {
            sample: s,
            n_qc,
            estimate: e,
        } = crate::pipeline::estimate_sample(&mut self.est, &self.model, &self.rider, i, m)
            .map_err(|e| Error::Input(format!("sample {i}: {e}")))?;
        let a = &mut self.acc;
        let f = e.forces;
        for (k, x) in [(0usize, m.qdd[ZS]), (1, f[0]), (2, f[1]), (3, f[0] + f[1])] {
            if !x.is_finite() && a.bad.is_none() {
                a.bad = Some((i, x));
            }
            match k {
                0 => a.zdd.push(x),
                1 => a.nf.push(x),
                2 => a.nr.push(x),
                _ => a.total.push(x),
            }
        }
        let thr = self.settings.summary.detachment_threshold_n;
        a.det[0].push(f[0]);
        a.det[1].push(f[1]);
        a.airborne[0] += usize::from(f[0] <= thr);
        a.airborne[1] += usize::from(f[1] <= thr);
        a.airborne[2] += usize::from(f[0].max(f[1]) <= thr);
        a.impulse[0] += f[2];
        a.impulse[1] += f[3];
        a.impulse[2] += f[4];
        a.not_converged += usize::from(e.status != Status::Converged);
        let truth = match self.truth.as_mut() {
            Some(t) => {
                let truth = self.truth_in.pop_front().unwrap_or([0.0; 5]);
                t.push(&f, &truth)?;
                Some(truth)
            }
            None => None,
        };
        let se = self.settings.series_every;
        let in_series = se > 0 && i.is_multiple_of(se);
        let stored = i.is_multiple_of(self.settings.store_every);
        if !(in_series || stored) {
            return Ok(());
        }
        // the simple methods only at the samples kept
        let simple = simple_methods_from(bike, n_qc, m.qdd[0], self.rider_mass);
        if in_series {
            crate::pipeline::push_series(&mut self.series, &e, &simple);
        }
        if stored {
            if let Some(t) = truth {
                self.stored_truth.push(t);
            }
            self.stored.estimates.push(e);
            self.stored.simple.push(simple);
            self.stored.suspension.push(s.suspension);
            self.stored.rider.push(s.rider);
            self.stored_inputs.push(*input);
        }
        Ok(())
    }

    /// Ends the log: flushes the checks and the preprocessing's latency (the last input
    /// held), and returns the summary and the stored estimates. Errors: an empty log, the
    /// checks' end-of-log errors, a non-finite estimate.
    pub fn finish(mut self) -> Result<StreamedLap> {
        let n = self.pushed;
        if n == 0 {
            return Err(Error::Input("the log has no samples".into()));
        }
        self.checks.finish()?;
        let mut row = [0.0; 13];
        while self.checks.pop(&mut row) {
            self.preprocess(&row)?;
        }
        // hold the last checked input for the latency
        let last = self.inputs.back().copied().unwrap_or(self.last_raw);
        while self.produced < n + self.latency {
            let m = self.streamer.push(&last)?;
            let k = self.produced;
            self.produced += 1;
            if k < self.latency {
                continue;
            }
            let input = self.inputs.pop_front().unwrap_or(last);
            self.estimate(k - self.latency, &m, &input)?;
        }
        let truth = match self.truth.take() {
            Some(t) => Some(t.finish()?),
            None => None,
        };
        let a = &self.acc;
        if let Some((i, v)) = a.bad {
            return Err(Error::Input(format!(
                "lap summary: sample {i} is {v} (a non-finite estimate)"
            )));
        }
        let dt = 1.0 / self.fs;
        let (repaired, findings) = self.checks.report();
        Ok(StreamedLap {
            samples: n,
            summary: LapSummary {
                duration_s: n as f64 * dt,
                rms4_accel_m_s2: a.zdd.value()?,
                rms8_normal_n: Rms8Normal {
                    front: a.nf.value()?,
                    rear: a.nr.value()?,
                    total: a.total.value()?,
                },
                detachments: PerWheel {
                    front: a.det[0].count(),
                    rear: a.det[1].count(),
                },
                flying_time_s: FlyingTime {
                    front: a.airborne[0] as f64 / self.fs,
                    rear: a.airborne[1] as f64 / self.fs,
                    both: a.airborne[2] as f64 / self.fs,
                },
                braking_impulse_n_s: PerWheel {
                    front: a.impulse[0] * dt,
                    rear: a.impulse[1] * dt,
                },
                driving_impulse_n_s: a.impulse[2] * dt,
                not_converged: a.not_converged,
            },
            stored: self.stored,
            store_every: self.settings.store_every,
            stored_inputs: self.stored_inputs,
            stored_truth: self.stored_truth,
            series: self.series,
            repaired,
            findings,
            latency_samples: self.latency,
            truth,
        })
    }
}

impl TruthStream {
    fn push(&mut self, est: &[f64; 5], truth: &[f64; 5]) -> Result<()> {
        for k in 0..5 {
            self.raw[k].add(est[k], truth[k]);
        }
        self.held.push_back(*est);
        self.last = *truth;
        let b = self.feed(truth)?;
        self.add_band(&b);
        Ok(())
    }

    /// One truth sample into the FIRs: the band-limited truth `delay` samples earlier.
    fn feed(&mut self, truth: &[f64; 5]) -> Result<[f64; 5]> {
        let mut b = [0.0; 5];
        for k in 0..5 {
            b[k] = self.firs[k]
                .process(truth[k])
                .map_err(|e| Error::Input(format!("truth/{}: {e}", FORCE_NAMES[k])))?;
        }
        self.fed += 1;
        Ok(b)
    }

    /// Pairs the FIR's latest output (the truth `delay` samples before the last fed) with
    /// its estimate, once the outputs have reached the log's first sample.
    fn add_band(&mut self, b: &[f64; 5]) {
        if self.fed <= self.delay {
            return;
        }
        if let Some(e) = self.held.pop_front() {
            for k in 0..5 {
                self.band[k].add(e[k], b[k]);
            }
        }
    }

    fn finish(mut self) -> Result<BTreeMap<&'static str, ForceError>> {
        // the last truth sample held for the FIR's delay
        let last = self.last;
        while !self.held.is_empty() {
            let b = self.feed(&last)?;
            self.add_band(&b);
        }
        Ok(FORCE_NAMES
            .into_iter()
            .enumerate()
            .map(|(k, name)| {
                (
                    name,
                    ForceError {
                        raw: self.raw[k].value(),
                        band_limited: self.band[k].value(),
                    },
                )
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The automatic choice: batch up to a 256 MiB peak (536,870 samples at 500 B), the
    /// stream beyond it or beyond a smaller memory limit, never with rider A.
    #[test]
    fn auto_streams_beyond_the_batch_peak_or_the_limit() {
        let four_gib = 4u64 << 30;
        let b = RiderModel::default();
        assert!(!auto_streams(88_001, four_gib, &b)); // the 55 s lap
        assert!(!auto_streams(536_870, four_gib, &b)); // 268,435,000 B <= 256 MiB
        assert!(auto_streams(536_871, four_gib, &b));
        assert!(auto_streams(2_880_001, four_gib, &b)); // 30 minutes
        assert!(auto_streams(88_001, 40_000_000, &b)); // 44 MB > a 40 MB limit
        assert!(!auto_streams(
            usize::MAX,
            four_gib,
            &RiderModel::A(Default::default())
        ));
    }
    use crate::{SensorData, SensorSet};

    /// A deterministic test signal per sensor: a sine, with non-finite gaps of 1-2
    /// samples, one- and two-sample spikes, a three-sample excursion (no spike), a dead
    /// stretch and a stretch held at the channel's maximum (saturated), a spike near each
    /// end; values inside every sensor kind's default range.
    fn channel(k: usize, n: usize) -> Vec<f64> {
        let mut x: Vec<f64> = (0..n)
            .map(|i| 0.01 * ((i as f64) * (0.05 + 0.003 * k as f64)).sin())
            .collect();
        let s = |x: &mut Vec<f64>, i: usize, v: f64| {
            if i < x.len() {
                x[i] = v;
            }
        };
        s(&mut x, 3, 0.02);
        s(&mut x, n.saturating_sub(4).max(4), -0.02);
        for (i, v) in [(100 + k, 0.04), (300, 0.04), (301, 0.035)] {
            s(&mut x, i, v);
        }
        for i in 500..503 {
            s(&mut x, i, 0.03);
        }
        s(&mut x, 700 + 3 * k, f64::NAN);
        s(&mut x, 900, f64::INFINITY);
        s(&mut x, 901, f64::NAN);
        for i in 1000..1100 {
            s(&mut x, i, 0.005);
        }
        for i in 1200..1300 {
            s(&mut x, i, 0.05);
        }
        x
    }

    type Checked<T> = Result<(Vec<(SensorId, usize)>, Vec<InputFinding>, T)>;

    fn run_both(
        n: usize,
        cfg: &InputChecks,
        set: SensorSet,
    ) -> (Checked<SensorData>, Checked<Vec<[f64; 13]>>) {
        let fs = 100.0;
        let chans: Vec<Vec<f64>> = (0..13).map(|k| channel(k, n)).collect();
        let batch = (|| {
            let mut d = SensorData::new(fs, n);
            for s in SensorId::ALL {
                if set.contains(s) {
                    d.set(s, chans[s as usize].clone())?;
                }
            }
            let rep = if cfg.enabled {
                d.repair_gaps(cfg.max_spike_samples)?
            } else {
                Vec::new()
            };
            let f = d.check_plausibility(cfg)?;
            Ok((rep, f, d))
        })();
        let stream = (|| {
            let mut st = InputStream::new(set, cfg, fs)?;
            let mut rows = Vec::new();
            let mut row = [0.0; 13];
            for i in 0..n {
                let raw: [f64; 13] = std::array::from_fn(|k| chans[k][i]);
                st.push(&raw)?;
                while st.pop(&mut row) {
                    rows.push(row);
                }
            }
            st.finish()?;
            while st.pop(&mut row) {
                rows.push(row);
            }
            let (rep, f) = st.report();
            Ok((rep, f, rows))
        })();
        (batch, stream)
    }

    /// The streamed checks give the batch's repaired values bit for bit and its findings in
    /// its order, for repair on and off, windows 5 and 15, the redundant and minimal sets,
    /// lengths shorter than the window, and the batch's errors for a gap at the start and a
    /// gap that is too long.
    #[test]
    fn streamed_input_checks_equal_the_batch() {
        for (window, repair, set, n) in [
            (15, false, SensorSet::Redundant, 2000),
            (15, true, SensorSet::Redundant, 2000),
            (5, true, SensorSet::Minimal, 1500),
            (15, true, SensorSet::Minimal, 12),
            (5, false, SensorSet::Redundant, 3),
        ] {
            let cfg = InputChecks {
                spike_window: window,
                repair_spikes: repair,
                dead_s: 0.5,
                ..InputChecks::default()
            };
            let (b, s) = run_both(n, &cfg, set);
            let (brep, bf, d) = b.unwrap();
            let (srep, sf, rows) = s.unwrap();
            assert_eq!(brep, srep, "w {window} repair {repair} n {n}");
            assert_eq!(bf, sf, "w {window} repair {repair} n {n}");
            assert_eq!(rows.len(), n);
            for sensor in SensorId::ALL.into_iter().filter(|s| set.contains(*s)) {
                let x = d.get(sensor).unwrap();
                for i in 0..n {
                    assert_eq!(
                        x[i].to_bits(),
                        rows[i][sensor as usize].to_bits(),
                        "{sensor:?} sample {i}"
                    );
                }
            }
            if n == 2000 {
                assert!(bf.iter().any(|f| f.finding == "spike"));
                assert!(bf.iter().any(|f| f.finding == "dead"));
                assert!(bf.iter().any(|f| f.finding == "saturated"));
                assert!(!brep.is_empty());
            }
        }
        // a gap longer than allowed, and one at the start: errors on both paths
        let cfg = InputChecks {
            max_spike_samples: 1,
            ..InputChecks::default()
        };
        let (b, s) = run_both(2000, &cfg, SensorSet::Redundant);
        let (b, s) = (b.unwrap_err().to_string(), s.unwrap_err().to_string());
        assert!(
            b.contains("non-finite") && s.contains("non-finite"),
            "{b} / {s}"
        );
        assert!(s.contains("from sample 900"), "{s}");
        // checks off: values through unchanged, nothing reported
        let cfg = InputChecks {
            enabled: false,
            ..InputChecks::default()
        };
        let (_, s) = run_both(50, &cfg, SensorSet::Minimal);
        let (rep, f, rows) = s.unwrap();
        assert!(rep.is_empty() && f.is_empty());
        assert_eq!(rows.len(), 50);
        // a value beyond its range: the batch's message
        let mut st = InputStream::new(SensorSet::Minimal, &InputChecks::default(), 100.0).unwrap();
        let mut raw = [0.0; 13];
        raw[SensorId::A7HeadFork as usize] = 600.0;
        let e = st.push(&raw).unwrap_err().to_string();
        assert!(
            e.contains("outside its plausible range") && e.contains("input_checks.accelerometer"),
            "{e}"
        );
    }
}
