//! `kind = "estimate"`: contact forces from a sensor log (thesis chapter 3, crate
//! `estimator`). Reads an MCAP or CSV log (crate `telemetry`), maps its channels onto the
//! sensors of Table 3.3.3 with units, preprocesses them for the redundant or minimal set,
//! estimates $[N_f, N_r, B_f, B_r, D_r]$ per sample, and writes `estimate.mcap` (forces,
//! residuals, weights, status and the simple methods on their own topics), a decimated
//! `estimate.csv`, `forces.svg` (forces along the lap, detachments marked),
//! `residuals.svg` (the residuals of the five dynamic equations, thesis Figs. 3.2.3-3.2.4 and
//! 3.4.1-3.4.2; see [`report::estimate`]), `truth.svg` when the log carries the true forces, and
//! the lap summary in `summary.json` (`rms4_accel_m_s2`, `rms8_normal_n`, `detachments`,
//! `flying_time_s`, impulses).
//!
//! Bad input is an error naming what is wrong: a sensor of the set without a channel, a
//! channel missing from the log (the log's channels are listed), a unit that is not the
//! declared one or cannot be converted to the sensor's SI unit, a sample rate other than
//! `expected_rate_hz`. Gaps and NaN are rejected by the `telemetry` readers with the row.

use std::collections::BTreeMap;
use std::path::PathBuf;

use estimator::preprocess::SensorData;
use estimator::solve::FORCE_NAMES;
use estimator::{
    BikeConfig, EstimatorConfig, ForwardConfig, LapEstimate, LapOptions, PreprocessConfig,
    Preprocessor, RiderModel, SensorId, estimate_lap_with,
};
use serde::{Deserialize, Serialize};
use serde_json::json;
use telemetry::csv_log::CsvConfig;
use telemetry::mcap_log::{McapEncoding, McapOptions, McapPrecision};
use telemetry::{Channel, ChannelMap, Log};

use crate::RunContext;
use report::json_number;

/// Log format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Format {
    /// MCAP (as written by `telemetry`, or JSON messages on a uniform grid).
    #[default]
    Mcap,
    /// CSV with a header row (`[experiment.estimate.csv]`).
    Csv,
}

/// `[experiment.estimate]` settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// `mcap` or `csv`.
    pub format: Format,
    /// The log (relative paths from the config's folder).
    pub file: PathBuf,
    /// CSV layout (CSV only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub csv: Option<CsvConfig>,
    /// Bike preset: `virtual-experiment` (thesis Table 3.2.2, the only preset so far).
    pub bike: String,
    /// Sensor symbol (`a1`, `gamma2`, `v3`, ..., [`SensorId::symbol`]) -> channel; a sensor
    /// without an entry is read in SI units from the channel name of `bike-planar`'s
    /// virtual sensors (`a1_seat_z`, ..., also as `sensors/a1_seat_z` on the `/sensors`
    /// topic; [`ChannelMap::default_for`]), so the logs of the `virtual-experiment` kind
    /// need no map.
    pub channels: BTreeMap<String, ChannelMap>,
    /// The log's sample rate must be this \[Hz\] when given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub expected_rate_hz: Option<f64>,
    /// Preprocessing (sensor set, filters, mean correction, sensor geometry).
    pub preprocess: PreprocessConfig,
    /// The per-sample problem (weights, thresholds, solver).
    pub estimator: EstimatorConfig,
    /// Rider model (`model = "b"`, `"a"`, `"static"`, `"none"`).
    pub rider: RiderModel,
    /// Detachment threshold and shortest detachment of the summary.
    pub summary: LapOptions,
    /// Keep every n-th sample in `estimate.csv` and the plot.
    pub decimate: usize,
    /// Message encoding of `estimate.mcap`: `protobuf` (default; Foxglove and Lichtblick
    /// decode it with the schema in the file) or `json`. Left out of `config.resolved.toml`
    /// at its default, so that the resolved configs of earlier runs stay byte for byte.
    #[serde(skip_serializing_if = "is_protobuf")]
    pub mcap_encoding: McapEncoding,
    /// Precision of the values in `estimate.mcap`: `single` (default, `f32`: relative error
    /// <= 6e-8, 6e-5 N on a 1 kN force) or `double` (every bit). Left out of
    /// `config.resolved.toml` at its default.
    #[serde(skip_serializing_if = "is_single")]
    pub mcap_precision: McapPrecision,
    /// Sample rate of `estimate.mcap`: `auto` (default: every k-th sample, the stored rate
    /// at least five times the preprocessing's stop edge,
    /// [`PreprocessConfig::content_decimation`]; 200 Hz for a 1600 Hz log), `full` (every
    /// sample) or a rate in Hz that divides the log's rate. Left out of
    /// `config.resolved.toml` at its default.
    #[serde(skip_serializing_if = "McapRate::is_auto")]
    pub mcap_rate_hz: McapRate,
    /// `auto` (default: `batch` unless the batch's peak memory would exceed 256 MiB or the
    /// experiment's memory limit, `estimator::stream::auto_streams`), `batch` (the thesis'
    /// preprocessing with per-lap means, the whole lap in memory) or `stream`
    /// (`estimator::stream::LapStream`: the log read and estimated one sample at a time in
    /// constant memory, causal filters and running means). Left out of
    /// `config.resolved.toml` at its default.
    #[serde(skip_serializing_if = "Mode::is_auto")]
    pub mode: Mode,
}

/// `mode`: how the lap is estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// `Batch` or `Stream` by the log's length (`estimator::stream::auto_streams`).
    #[default]
    Auto,
    /// The whole lap at once (`estimator::estimate_lap`).
    Batch,
    /// One sample at a time (`estimator::stream::LapStream`).
    Stream,
}

impl Mode {
    fn is_auto(&self) -> bool {
        *self == Mode::Auto
    }
}

/// `mcap_rate_hz`: `"auto"`, `"full"` or a rate \[Hz\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum McapRate {
    /// `"auto"` or `"full"`.
    Named(RateName),
    /// A rate \[Hz\] that divides the log's rate.
    Hz(f64),
}

/// The named rates of [`McapRate`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RateName {
    /// At least five times the preprocessing's stop edge.
    Auto,
    /// Every sample.
    Full,
}

impl Default for McapRate {
    fn default() -> Self {
        McapRate::Named(RateName::Auto)
    }
}

impl McapRate {
    pub(crate) fn is_auto(&self) -> bool {
        *self == McapRate::Named(RateName::Auto)
    }

    /// The decimation factor for a log at `fs` \[Hz\], `auto` that of `"auto"` (the domain
    /// crate's content rule: `estimator::PreprocessConfig::content_decimation`,
    /// `metrics::tuning::TunerReportConfig::content_decimation`); a message when a rate
    /// does not divide `fs`. Shared by the estimate and telemetry kinds.
    pub(crate) fn factor(&self, fs: f64, auto: usize) -> Result<usize, String> {
        match *self {
            McapRate::Named(RateName::Auto) => Ok(auto),
            McapRate::Named(RateName::Full) => Ok(1),
            McapRate::Hz(r) => {
                let k = (fs / r).round();
                if !(k >= 1.0 && (k * r - fs).abs() <= 1e-9 * fs) {
                    return Err(format!(
                        "mcap_rate_hz = {r} does not divide the log's rate {fs} Hz (a rate fs/k, k = 1, 2, ...; or \"auto\", \"full\")"
                    ));
                }
                Ok(k.min(u32::MAX as f64) as usize)
            }
        }
    }
}

fn is_protobuf(e: &McapEncoding) -> bool {
    *e == McapEncoding::Protobuf
}

fn is_single(p: &McapPrecision) -> bool {
    *p == McapPrecision::Single
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            format: Format::Mcap,
            file: PathBuf::from("lap.mcap"),
            csv: None,
            bike: "virtual-experiment".into(),
            channels: BTreeMap::new(),
            expected_rate_hz: None,
            preprocess: PreprocessConfig::default(),
            estimator: EstimatorConfig::default(),
            rider: RiderModel::default(),
            summary: LapOptions::default(),
            decimate: 16,
            mcap_encoding: McapEncoding::Protobuf,
            mcap_precision: McapPrecision::Single,
            mcap_rate_hz: McapRate::default(),
            mode: Mode::Auto,
        }
    }
}

impl Settings {
    /// Validation: `(key, message)` of the first problem.
    pub fn check(&self) -> Result<(), (String, String)> {
        if self.file.as_os_str().is_empty() {
            return Err(("file".into(), "must name the log".into()));
        }
        if self.format == Format::Csv && self.csv.is_none() {
            return Err((
                "csv".into(),
                "format = \"csv\" needs [experiment.estimate.csv]".into(),
            ));
        }
        if self.bike != "virtual-experiment" {
            return Err((
                "bike".into(),
                format!("unknown preset `{}` (known: virtual-experiment)", self.bike),
            ));
        }
        for (name, m) in &self.channels {
            let Some(s) = SensorId::from_symbol(name) else {
                return Err((
                    format!("channels.{name}"),
                    format!(
                        "unknown sensor (known: {})",
                        SensorId::ALL.map(|s| s.symbol()).join(", ")
                    ),
                ));
            };
            match m.factor(s.unit()) {
                Err(telemetry::Error::InvalidParameter { .. }) => Err((
                    format!("channels.{name}.scale"),
                    format!("{} must be finite and non-zero", m.scale),
                )),
                Err(e) => Err((
                    format!("channels.{name}.unit"),
                    format!("sensor {name}: {e}"),
                )),
                Ok(_) => Ok(()),
            }?;
        }
        if let Some(r) = self.expected_rate_hz {
            super::finite_pos("expected_rate_hz", r)?;
        }
        if self.decimate == 0 {
            return Err(("decimate".into(), "must be >= 1".into()));
        }
        if let McapRate::Hz(r) = self.mcap_rate_hz {
            super::finite_pos("mcap_rate_hz", r)?;
        }
        if self.mode == Mode::Stream && matches!(self.rider, RiderModel::A(_)) {
            return Err((
                "mode".into(),
                "rider A integrates along the whole lap: use mode = \"batch\" (or rider B, \"static\", \"none\")".into(),
            ));
        }
        let keyed = |table: &str, e: estimator::Error| match e.key() {
            Some(k) => (format!("{table}.{k}"), e.to_string()),
            None => (table.to_string(), e.to_string()),
        };
        self.preprocess
            .check()
            .map_err(|e| keyed("preprocess", e))?;
        self.estimator.check().map_err(|e| keyed("estimator", e))?;
        Ok(())
    }
}

/// The sensors of the set from the log, converted to SI by their channel maps.
fn sensor_data(s: &Settings, log: &Log) -> Result<SensorData, crate::error::KindError> {
    let mut d = SensorData::new(log.sample_rate_hz(), log.len());
    for (sensor, m) in sensor_maps(s, log) {
        let x = m
            .read(log, sensor.unit())
            .map_err(|e| map_error(s, sensor.symbol(), e))?;
        d.set(sensor, x)?;
    }
    Ok(d)
}

/// The channel map of every sensor of the set: the config's, or the virtual sensors'
/// channel names in SI units ([`ChannelMap::default_for`]; both modes).
fn sensor_maps(s: &Settings, log: &Log) -> Vec<(SensorId, ChannelMap)> {
    SensorId::ALL
        .into_iter()
        .filter(|sensor| s.preprocess.set.contains(*sensor))
        .map(|sensor| {
            let m = match s.channels.get(sensor.symbol()) {
                Some(m) => m.clone(),
                None => ChannelMap::default_for(log, sensor.name(), sensor.unit()),
            };
            (sensor, m)
        })
        .collect()
}

/// The log's rate against `expected_rate_hz` (shared by both modes).
fn check_rate(s: &Settings, path: &std::path::Path, fs: f64) -> Result<(), String> {
    match s.expected_rate_hz {
        Some(r) if (fs - r).abs() > 1e-9 * r => Err(format!(
            "{}: sample rate {fs} Hz, expected_rate_hz = {r}",
            path.display()
        )),
        _ => Ok(()),
    }
}

/// `estimate.mcap`: the estimate's series at `rate_hz`, the source named, this run's
/// provenance, the configured encoding and precision (both modes).
fn write_estimate_mcap(
    s: &Settings,
    ctx: &RunContext<'_>,
    path: &std::path::Path,
    rate_hz: f64,
    start_time_ns: u64,
    series: Vec<estimator::NamedSeries>,
) -> Result<(), crate::error::KindError> {
    let channels = series
        .into_iter()
        .map(|c| Channel::new(c.name, c.unit, c.samples))
        .collect();
    let mut log = Log::new(rate_hz, start_time_ns, channels)?;
    log.metadata
        .insert("source".into(), path.display().to_string());
    let mcap = ctx.mcap_options(McapOptions {
        encoding: s.mcap_encoding,
        precision: s.mcap_precision,
        ..McapOptions::default()
    });
    ctx.dir.write_mcap("estimate.mcap", &log, &mcap)?;
    Ok(())
}

/// `estimate.csv`, `forces.svg` and `residuals.svg` of `lap` at every `decimate`-th of its
/// samples (both modes).
fn write_lap_files(
    s: &Settings,
    ctx: &RunContext<'_>,
    bike: &estimator::Bike,
    lap: &LapEstimate,
    decimate: usize,
) -> Result<(), crate::error::KindError> {
    let (w, l_r) = (bike.config().wheelbase, bike.config().swingarm_length);
    let thr = s.summary.detachment_threshold_n;
    ctx.dir
        .write_artifacts(&report::estimate::artifacts(lap, decimate, thr, w, l_r))?;
    Ok(())
}

/// `summary.json` of an estimate: the lap summary (`estimator::LapSummary`'s keys) and what
/// the run read and used (both modes).
#[allow(clippy::too_many_arguments)]
fn lap_summary_json(
    s: &Settings,
    summary: &estimator::LapSummary,
    path: &std::path::Path,
    records: usize,
    fs: f64,
    every: usize,
    input_checks: Vec<serde_json::Value>,
    pre: &Preprocessor,
) -> serde_json::Value {
    let mut j = json!(summary);
    j["file"] = json!(path.display().to_string());
    j["records"] = json!(records);
    j["sample_rate_hz"] = json_number(fs);
    j["mcap_rate_hz"] = json_number(fs / every as f64);
    j["input_checks"] = json!(input_checks);
    j["sensor_set"] = json!(format!("{:?}", s.preprocess.set).to_lowercase());
    j["preprocessing"] = json!({
        "lowpass_taps": pre.lowpass().len(),
        "differentiator_taps": pre.differentiator().len(),
        "streaming_latency_s": json_number(pre.streamer().latency_s()),
    });
    j
}

/// The message of a channel map that does not fit the log (shared by both modes).
fn map_error(s: &Settings, sym: &str, e: telemetry::Error) -> String {
    match e {
        telemetry::Error::MissingChannel { name, available } => format!(
            "sensor {sym} ({:?} set): channel `{name}` is not in the log (channels: {available}); map it in [experiment.estimate.channels]",
            s.preprocess.set
        ),
        e => format!("sensor {sym}: {e}"),
    }
}

/// `summary.json`'s `input_checks`: the repaired non-finite samples per sensor, then the
/// findings (shared by both modes).
fn input_checks_json(
    repaired: &[(SensorId, usize)],
    findings: &[estimator::InputFinding],
) -> Vec<serde_json::Value> {
    repaired
        .iter()
        .map(|(sensor, n)| {
            json!({
                "channel": sensor.name(), "finding": "non_finite", "samples": n, "repaired": true,
            })
        })
        .chain(findings.iter().map(|f| json!(f)))
        .collect()
}

/// The log of `s` read, its rate checked against `expected_rate_hz`, its sensors mapped
/// and put through the input checks (repair, plausibility: issue 15): the log, its path,
/// the sensor data and the findings for `summary.json`. Shared by the `estimate` and
/// `uncertainty` kinds, so that the uncertainty study's nominal is the estimate exactly.
pub(crate) fn load_inputs(
    s: &Settings,
    ctx: &RunContext<'_>,
) -> Result<(Log, std::path::PathBuf, SensorData, Vec<serde_json::Value>), crate::error::KindError>
{
    let path = ctx.input(&s.file);
    let log = match (s.format, &s.csv) {
        (Format::Csv, Some(csv)) => telemetry::csv_log::read_csv_file(&path, csv)?,
        (Format::Csv, None) => {
            return Err("format = \"csv\" needs [experiment.estimate.csv]".into());
        }
        (Format::Mcap, _) => telemetry::mcap_log::read_mcap_file(&path)?,
    };
    let fs = log.sample_rate_hz();
    check_rate(s, &path, fs)?;
    let mut data = sensor_data(s, &log)?;
    // issue 15: plausibility of the inputs (estimator::preprocess), in summary.json
    let checks = &s.preprocess.input_checks;
    let repaired = if checks.enabled {
        data.repair_gaps(checks.max_spike_samples)
            .map_err(|e| format!("{}: input checks: {e}", path.display()))?
    } else {
        Vec::new()
    };
    let findings = data
        .check_plausibility(checks)
        .map_err(|e| format!("{}: input checks: {e}", path.display()))?;
    let input_checks = input_checks_json(&repaired, &findings);
    Ok((log, path, data, input_checks))
}

/// Runs the experiment, writes the outputs, returns the summary.
pub fn run(
    s: &Settings,
    ctx: &RunContext<'_>,
) -> Result<serde_json::Value, crate::error::KindError> {
    match s.mode {
        Mode::Stream => return run_stream(s, ctx, None),
        Mode::Batch => {}
        Mode::Auto => {
            if let Some(rows) = auto_stream_rows(s, ctx)? {
                return run_stream(s, ctx, Some(rows));
            }
        }
    }
    let (log, path, data, input_checks) = load_inputs(s, ctx)?;
    let fs = log.sample_rate_hz();
    // what the rest needs of the log, then the log is dropped (issue 16: peak memory; the
    // views are decimated, the truth is 5 of its channels)
    let views = {
        let inputs: Vec<(&str, &str, &[f64])> = log
            .channels()
            .iter()
            .filter(|c| !c.name.starts_with("truth/"))
            .map(|c| (c.name.as_str(), c.unit.as_str(), c.samples.as_slice()))
            .collect();
        report::estimate::sensor_views(fs, &inputs)
    };
    let truth: Option<Vec<Vec<f64>>> = FORCE_NAMES
        .iter()
        .map(|name| {
            log.channel(&format!("truth/{name}"))
                .map(|c| c.samples.clone())
        })
        .collect();
    let start_time_ns = log.start_time_ns();
    drop(log);
    let bike = BikeConfig::virtual_experiment().check()?;
    let pre = Preprocessor::for_rate(&s.preprocess, fs, &bike)
        .map_err(|e| format!("preprocessing: {e}"))?;
    let kin = pre.run(&data).map_err(|e| format!("preprocessing: {e}"))?;
    drop(data);
    let susp = ForwardConfig::from_bike(&bike).check()?;
    let lap = estimate_lap_with(
        &bike,
        &susp,
        &s.rider,
        &s.estimator,
        &kin,
        &ctx.bar("samples"),
    )?;
    let summary = lap.summary(&kin, &s.summary)?;

    // MCAP with forces, residuals, weights, status, simple methods, at the stored rate
    let n = lap.estimates.len();
    let every = s
        .mcap_rate_hz
        .factor(fs, s.preprocess.content_decimation(fs))
        .map_err(|e| format!("mcap_rate_hz: {e}"))?;
    write_estimate_mcap(
        s,
        ctx,
        &path,
        fs / every as f64,
        start_time_ns,
        lap.series_every(every),
    )?;

    write_lap_files(s, ctx, &bike, &lap, s.decimate)?;
    ctx.dir.write_artifacts(&views)?;

    // the lap summary (`estimator::LapSummary`'s keys) and what this run read and used
    let mut summary_json = lap_summary_json(s, &summary, &path, n, fs, every, input_checks, &pre);
    // A virtual-experiment log carries the true tyre forces (`truth/N_f` ...): compare.
    if let Some(t) = truth_comparison(truth.as_deref(), &lap, pre.lowpass(), ctx)? {
        summary_json["truth_comparison"] = t;
    }
    Ok(summary_json)
}

/// When the log holds the true tyre forces (channels `truth/N_f` ... `truth/D_r` of the
/// `virtual-experiment` kind), the error of each estimated force
/// ([`estimator::truth::compare_with_truth`]) for `summary.json`, and `truth.svg`
/// ([`report::estimate::truth_artifacts`]).
fn truth_comparison(
    truth: Option<&[Vec<f64>]>,
    lap: &LapEstimate,
    lowpass: &core_math::signal::Fir,
    ctx: &RunContext<'_>,
) -> Result<Option<serde_json::Value>, crate::error::KindError> {
    let Some(channels) = truth else {
        return Ok(None);
    };
    let mut truth: [&[f64]; 5] = [&[]; 5];
    for (k, c) in channels.iter().enumerate().take(5) {
        if c.len() != lap.estimates.len() {
            return Ok(None);
        }
        truth[k] = c;
    }
    let errors = estimator::truth::compare_with_truth(lap, truth, lowpass)?;
    ctx.dir
        .write_artifacts(&report::estimate::truth_artifacts(lap, truth))?;
    Ok(Some(json!(errors)))
}

/// The rows of a log for the stream: an MCAP file read as a stream when it can be
/// ([`telemetry::mcap_log::McapRows`]), else (CSV, or an MCAP without the rate metadata) the
/// whole log read and its rows handed out.
enum Rows {
    Mcap(Box<McapRows>),
    Whole {
        log: Log,
        names: Vec<String>,
        next: usize,
    },
}

impl Rows {
    /// A log read whole, and its channels without samples.
    fn whole(log: Log) -> Result<(Self, Log), telemetry::Error> {
        let header = Log::new(
            log.sample_rate_hz(),
            log.start_time_ns(),
            log.channels()
                .iter()
                .map(|c| Channel::new(c.name.clone(), c.unit.clone(), Vec::new()))
                .collect(),
        )?;
        Ok((
            Rows::Whole {
                log,
                names: Vec::new(),
                next: 0,
            },
            header,
        ))
    }

    fn select(&mut self, names: &[&str]) -> Result<(), telemetry::Error> {
        match self {
            Rows::Mcap(r) => r.select(names),
            Rows::Whole { log, names: n, .. } => {
                for name in names {
                    log.samples(name)?;
                }
                *n = names.iter().map(|s| s.to_string()).collect();
                Ok(())
            }
        }
    }

    /// Appends up to 64 Ki rows; 0 at the end.
    fn next_rows(&mut self, out: &mut Vec<f64>) -> Result<usize, telemetry::Error> {
        match self {
            Rows::Mcap(r) => r.next_rows(out),
            Rows::Whole { log, names, next } => {
                let cols: Vec<&[f64]> = names
                    .iter()
                    .map(|n| log.samples(n))
                    .collect::<Result<_, _>>()?;
                let end = (*next + 65_536).min(log.len());
                for i in *next..end {
                    out.extend(cols.iter().map(|c| c[i]));
                }
                let k = end - *next;
                *next = end;
                Ok(k)
            }
        }
    }
}

/// The opened MCAP rows a [`run_stream`] reads.
type McapRows = telemetry::mcap_log::McapRows<std::io::BufReader<std::fs::File>>;

/// `mode = "auto"`: the log's rows, opened, when it is to be estimated as a stream, by
/// `estimator::stream::auto_stream` on the sample count an MCAP log declares and the
/// experiment's memory limit (said on stderr when it streams); `None` for the batch. A CSV
/// log, or an MCAP that cannot be streamed or declares no count, is estimated whole.
fn auto_stream_rows(
    s: &Settings,
    ctx: &RunContext<'_>,
) -> Result<Option<McapRows>, crate::error::KindError> {
    if s.format != Format::Mcap {
        return Ok(None);
    }
    let path = ctx.input(&s.file);
    let rows = telemetry::mcap_log::open_mcap_rows(&path)?;
    let Some(n) = rows
        .declared_samples()
        .filter(|_| rows.streamable().is_ok())
    else {
        return Ok(None);
    };
    let Some(why) = estimator::stream::auto_stream(n, ctx.limits.memory, &s.rider) else {
        return Ok(None);
    };
    eprintln!(
        "note: {}: {n} samples, estimated as a stream (mode = \"auto\": the whole lap would need about {} at its peak, over {}; mode = \"batch\" to hold it whole)",
        path.display(),
        core_math::budget::format_bytes(why.batch_peak_bytes),
        core_math::budget::format_bytes(why.bound_bytes),
    );
    Ok(Some(rows))
}

/// `mode = "stream"`: the log estimated one sample at a time (`estimator::stream`), the
/// same files as the batch from the stored estimates (module docs of `estimator::stream`;
/// `docs/config.md`). `opened`: the MCAP rows `mode = "auto"` has opened and found
/// streamable (not opened again).
fn run_stream(
    s: &Settings,
    ctx: &RunContext<'_>,
    opened: Option<McapRows>,
) -> Result<serde_json::Value, crate::error::KindError> {
    use estimator::stream::{LapStream, StreamSettings};
    let path = ctx.input(&s.file);
    let (mut rows, header) = match (s.format, &s.csv) {
        (Format::Csv, Some(csv)) => Rows::whole(telemetry::csv_log::read_csv_file(&path, csv)?)?,
        (Format::Csv, None) => {
            return Err("format = \"csv\" needs [experiment.estimate.csv]".into());
        }
        (Format::Mcap, _) => {
            let r = match opened {
                Some(r) => r,
                None => telemetry::mcap_log::open_mcap_rows(&path)?,
            };
            match r.streamable() {
                Ok(()) => {
                    let header = r.header().map_err(|e| e.in_file(&path))?;
                    (Rows::Mcap(Box::new(r)), header)
                }
                Err(why) => {
                    eprintln!(
                        "note: {}: read whole, not as a stream ({why})",
                        path.display()
                    );
                    Rows::whole(telemetry::mcap_log::read_mcap_file(&path)?)?
                }
            }
        }
    };
    let fs = header.sample_rate_hz();
    check_rate(s, &path, fs)?;
    // the sensors of the set: their channels and factors to SI (the batch's maps)
    let mut sensors: Vec<(SensorId, String, f64)> = Vec::new();
    for (sensor, m) in sensor_maps(s, &header) {
        let sym = sensor.symbol();
        m.read(&header, sensor.unit())
            .map_err(|e| map_error(s, sym, e))?;
        let f = m
            .factor(sensor.unit())
            .map_err(|e| format!("sensor {sym}: {e}"))?;
        sensors.push((sensor, m.channel.clone(), f));
    }
    let truth_names: Vec<String> = FORCE_NAMES.iter().map(|n| format!("truth/{n}")).collect();
    let has_truth = truth_names.iter().all(|n| header.channel(n).is_some());
    let mut names: Vec<&str> = sensors.iter().map(|(_, c, _)| c.as_str()).collect();
    if has_truth {
        names.extend(truth_names.iter().map(String::as_str));
    }
    rows.select(&names).map_err(|e| e.in_file(&path))?;

    let bike = BikeConfig::virtual_experiment().check()?;
    let pre = Preprocessor::for_rate(&s.preprocess, fs, &bike)
        .map_err(|e| format!("preprocessing: {e}"))?;
    let susp = ForwardConfig::from_bike(&bike).check()?;
    let every = s
        .mcap_rate_hz
        .factor(fs, s.preprocess.content_decimation(fs))
        .map_err(|e| format!("mcap_rate_hz: {e}"))?;
    let store = s.decimate;
    let settings = StreamSettings {
        input_checks: s.preprocess.input_checks,
        summary: s.summary,
        store_every: store,
        series_every: every,
    };
    let mut lap = LapStream::new(&pre, &bike, &susp, &s.rider, &s.estimator, &settings)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    if has_truth {
        lap.compare_with_truth(pre.lowpass())
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let bar = ctx.bar("samples");
    use core_math::progress::Progress;
    bar.start(header_samples(&rows));
    let width = names.len();
    let mut buf: Vec<f64> = Vec::with_capacity(65_536 * width);
    loop {
        buf.clear();
        let k = rows.next_rows(&mut buf).map_err(|e| e.in_file(&path))?;
        if k == 0 {
            break;
        }
        for row in buf.chunks_exact(width) {
            let mut raw = [0.0; 13];
            for ((sensor, _, f), v) in sensors.iter().zip(row) {
                raw[*sensor as usize] = v * f;
            }
            let truth: Option<[f64; 5]> =
                has_truth.then(|| std::array::from_fn(|j| row[sensors.len() + j]));
            lap.push(&raw, truth.as_ref())
                .map_err(|e| format!("{}: {e}", path.display()))?;
        }
        bar.advance(k as u64);
    }
    drop(rows);
    let out = lap
        .finish()
        .map_err(|e| format!("{}: {e}", path.display()))?;

    // estimate.mcap at the content rate
    write_estimate_mcap(
        s,
        ctx,
        &path,
        fs / every as f64,
        header.start_time_ns(),
        out.series,
    )?;

    write_lap_files(s, ctx, &bike, &out.stored, 1)?;
    // the input views: the checked sensors of the set in SI units, at the stored rate
    let inputs: Vec<(SensorId, Vec<f64>)> = sensors
        .iter()
        .map(|(sensor, _, _)| {
            (
                *sensor,
                out.stored_inputs
                    .iter()
                    .map(|r| r[*sensor as usize])
                    .collect(),
            )
        })
        .collect();
    let views: Vec<(&str, &str, &[f64])> = inputs
        .iter()
        .map(|(sensor, x)| (sensor.name(), sensor.unit(), x.as_slice()))
        .collect();
    ctx.dir
        .write_artifacts(&report::estimate::sensor_views(fs / store as f64, &views))?;
    if has_truth {
        let truth: Vec<Vec<f64>> = (0..5)
            .map(|k| out.stored_truth.iter().map(|t| t[k]).collect())
            .collect();
        let t: [&[f64]; 5] = std::array::from_fn(|k| truth[k].as_slice());
        ctx.dir
            .write_artifacts(&report::estimate::truth_artifacts(&out.stored, t))?;
    }

    let input_checks = input_checks_json(&out.repaired, &out.findings);
    let mut summary_json = lap_summary_json(
        s,
        &out.summary,
        &path,
        out.samples,
        fs,
        every,
        input_checks,
        &pre,
    );
    summary_json["mode"] = json!("stream");
    // what ran: the lap stream's block FIRs (`streaming_latency_s` stays the configured
    // online streamer's, as in batch mode)
    summary_json["preprocessing"]["stream_latency_s"] =
        json_number(out.latency_samples as f64 / fs);
    if let Some(t) = out.truth {
        summary_json["truth_comparison"] = json!(t);
    }
    Ok(summary_json)
}

/// The sample count the log declares, for the progress bar (0 when unknown).
fn header_samples(rows: &Rows) -> u64 {
    match rows {
        Rows::Mcap(r) => r.declared_samples().unwrap_or(0) as u64,
        Rows::Whole { log, .. } => log.len() as u64,
    }
}
