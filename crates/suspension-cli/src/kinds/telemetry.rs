//! `kind = "telemetry"`: load one or several suspension logs (Sufni SST, MCAP or CSV
//! through the `telemetry` crate) and compute what a tuner looks at
//! ([`metrics::tuning::tuner_report`], issue 21): strokes, idle and airtime, travel
//! histograms in % of travel with dynamic sag and bottom-outs, velocity histograms stacked
//! by travel band, average and maximum speeds, HSC/LSC/LSR/HSR shares, the knee
//! velocities of thesis 5.2.2 (eq. 5.2.5-5.2.7), front/rear balance and the spectrum of
//! travel, over the riding samples.
//!
//! This file only maps files to settings and back: it reads the log, picks the channels
//! (rear wheel travel from the leverage table by default, the fork along its axis or
//! projected on the vertical), cuts `range_s`, and writes the tables and plots
//! ([`report::tuning`]), the full-rate series (`timeseries.parquet` by our own Parquet
//! writer, `telemetry::parquet`, or `timeseries.csv`, streamed to its file) and
//! `telemetry.mcap` (travel, velocity and the idle/airtime flags with the log's absolute
//! timestamps, at the content rate `mcap_rate_hz`). For speed (issue 21: a one-hour
//! 1 kHz log in about a second of CPU) an SST log is read with only the two travel channels
//! analysed, and no series is copied for the outputs. With
//! `files = [...]` each log is analysed in its own sub-folder and `comparison.csv` puts
//! every statistic side by side with its change.

use std::path::PathBuf;

use metrics::tuning::{SuspensionTravel, TunerReport, TunerReportConfig, tuner_report};
use serde::{Deserialize, Serialize};
use serde_json::json;
use telemetry::csv_log::CsvConfig;
use telemetry::sufni::{
    FORK_TRAVEL, FRONT_WHEEL_TRAVEL, REAR_WHEEL_TRAVEL, SHOCK_TRAVEL, SufniSetupConfig,
};
use telemetry::{Channel, Log};

use super::estimate::McapRate;
use crate::RunContext;
use crate::error::KindError;
use report::json_number;

/// Log format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Format {
    /// Sufni SST v3 (needs `[experiment.telemetry.sufni]` for counts-to-travel).
    #[default]
    Sst,
    /// MCAP written by `telemetry` (or any MCAP with JSON messages on a uniform grid).
    Mcap,
    /// CSV with a header row (see `[experiment.telemetry.csv]`).
    Csv,
}

/// One suspension to analyse.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuspensionChannel {
    /// Name used in outputs (`front`, `rear`, ...).
    pub name: String,
    /// Log channel holding the travel \[m\], compression positive.
    pub travel_channel: String,
    /// Full travel of that channel \[m\]: range of the travel histogram, 100 %, bottom-out
    /// threshold.
    pub stroke_m: f64,
}

/// Which rear travel an SST log is analysed as.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum RearTravel {
    /// Rear wheel travel from the leverage-ratio table (default; shock travel without one).
    #[default]
    Wheel,
    /// Shock (eye-to-eye) travel.
    Shock,
}

/// Which front travel an SST log is analysed as.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum FrontTravel {
    /// Fork travel along the steering axis (default).
    #[default]
    Fork,
    /// Fork travel projected on the vertical with the head angle (Sufni's front wheel
    /// travel, $x_f \sin\epsilon$).
    Wheel,
}

/// File format of the full-rate series (`timeseries_format`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum TimeseriesFormat {
    /// `timeseries.parquet` (default): `time_s` as `DOUBLE`, travel \[mm\] and velocity
    /// \[m/s\] as `FLOAT`, `idle` and `airtime` as `BOOLEAN` (`telemetry::parquet`; units,
    /// the log's start time and the source in the footer's key/value metadata).
    #[default]
    Parquet,
    /// `timeseries.csv`: the same columns as text at fixed decimals.
    Csv,
}

impl TimeseriesFormat {
    fn is_parquet(&self) -> bool {
        *self == TimeseriesFormat::Parquet
    }
}

/// One log of a comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabelledFile {
    /// The log (relative paths from the config's folder).
    pub file: PathBuf,
    /// Its name in the outputs (a sub-folder and a column of `comparison.csv`).
    pub label: String,
}

/// `[experiment.telemetry]` settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// `sst`, `mcap` or `csv`.
    pub format: Format,
    /// The log file (relative paths from the config's folder); or `files`.
    #[serde(skip_serializing_if = "is_empty_path")]
    pub file: PathBuf,
    /// Several logs of the same setup, compared (`[{ file, label }, ...]`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub files: Vec<LabelledFile>,
    /// Sufni setup (SST only): calibrations, head angle, strokes, leverage-ratio table.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sufni: Option<SufniSetupConfig>,
    /// CSV layout (CSV only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub csv: Option<CsvConfig>,
    /// Suspensions to analyse; default for SST: `front` and `rear` as `front_travel` and
    /// `rear_travel` say.
    pub suspensions: Vec<SuspensionChannel>,
    /// SST: the rear as `wheel` (default) or `shock` travel.
    pub rear_travel: RearTravel,
    /// SST: the front as `fork` (default) or `wheel` (projected) travel.
    pub front_travel: FrontTravel,
    /// Analyse only `[from, to]` \[s\] from the start of the log.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range_s: Option<[f64; 2]>,
    /// Write the full-rate series (every sample; default true), as `timeseries_format`
    /// says.
    pub timeseries: bool,
    /// `parquet` (default: `timeseries.parquet`) or `csv` (`timeseries.csv`). Left out of
    /// `config.resolved.toml` at its default.
    #[serde(skip_serializing_if = "TimeseriesFormat::is_parquet")]
    pub timeseries_format: TimeseriesFormat,
    /// Write `telemetry.mcap` (for Foxglove; default true).
    pub mcap: bool,
    /// Sample rate of `telemetry.mcap`: `auto` (default: every k-th sample,
    /// [`TunerReportConfig::content_decimation`], 200 Hz for a 1 kHz log and the 40 Hz stop
    /// edge), `full` (every sample) or a rate \[Hz\] that divides the log's. Left out of
    /// `config.resolved.toml` at its default.
    #[serde(skip_serializing_if = "McapRate::is_auto")]
    pub mcap_rate_hz: McapRate,
    /// The analysis (`[experiment.telemetry.analysis]`; defaults of [`TunerReportConfig`]).
    pub analysis: TunerReportConfig,
}

fn is_empty_path(p: &std::path::Path) -> bool {
    p.as_os_str().is_empty()
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            format: Format::Sst,
            file: PathBuf::new(),
            files: Vec::new(),
            sufni: None,
            csv: None,
            suspensions: Vec::new(),
            rear_travel: RearTravel::Wheel,
            front_travel: FrontTravel::Fork,
            range_s: None,
            timeseries: true,
            timeseries_format: TimeseriesFormat::Parquet,
            mcap: true,
            mcap_rate_hz: McapRate::default(),
            analysis: TunerReportConfig::default(),
        }
    }
}

impl Settings {
    /// Checks every value; returns the offending key and why.
    pub fn check(&self) -> Result<(), (String, String)> {
        let has_file = !self.file.as_os_str().is_empty();
        if !has_file && self.files.is_empty() {
            return Err((
                "file".into(),
                "required: the log to analyse (or files)".into(),
            ));
        }
        if has_file && !self.files.is_empty() {
            return Err(("files".into(), "give either file or files, not both".into()));
        }
        let mut labels: Vec<&str> = self.files.iter().map(|f| f.label.as_str()).collect();
        for (i, f) in self.files.iter().enumerate() {
            let ok = !f.label.is_empty()
                && f.label
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
                && f.label != "."
                && f.label != "..";
            if !ok {
                return Err((
                    format!("files[{i}].label"),
                    format!("`{}`: letters, digits, - _ . only (a folder name)", f.label),
                ));
            }
        }
        labels.sort_unstable();
        if labels.windows(2).any(|w| w[0] == w[1]) {
            return Err(("files".into(), "labels must be unique".into()));
        }
        match self.format {
            Format::Sst if self.sufni.is_none() => {
                return Err((
                    "sufni".into(),
                    "an SST log needs [experiment.telemetry.sufni] (calibrations and strokes)"
                        .into(),
                ));
            }
            Format::Csv if self.csv.is_none() => {
                return Err((
                    "csv".into(),
                    "a CSV log needs [experiment.telemetry.csv] (time base and columns)".into(),
                ));
            }
            _ => {}
        }
        if self.format != Format::Sst && self.suspensions.is_empty() {
            return Err((
                "suspensions".into(),
                "name at least one travel channel for MCAP or CSV logs".into(),
            ));
        }
        for (i, s) in self.suspensions.iter().enumerate() {
            if !(s.stroke_m.is_finite() && s.stroke_m > 0.0) {
                return Err((
                    format!("suspensions[{i}].stroke_m"),
                    format!("{} ({}): must be > 0", s.stroke_m, s.name),
                ));
            }
        }
        if let McapRate::Hz(r) = self.mcap_rate_hz
            && !(r.is_finite() && r > 0.0)
        {
            return Err(("mcap_rate_hz".into(), format!("{r} must be > 0")));
        }
        if let Some([a, b]) = self.range_s
            && !(a.is_finite() && b.is_finite() && 0.0 <= a && a < b)
        {
            return Err(("range_s".into(), format!("[{a}, {b}] needs 0 <= from < to")));
        }
        self.analysis
            .check()
            .map_err(|(k, m)| (format!("analysis.{k}"), m))?;
        Ok(())
    }
}

/// A log read as the settings say, with the suspensions to analyse, and the leverage
/// table (wheel travel \[m\], ratio) when the rear is wheel travel from one.
pub(crate) struct Loaded {
    pub log: Log,
    pub suspensions: Vec<SuspensionChannel>,
    pub leverage: Option<(Vec<f64>, Vec<f64>)>,
}

/// Reads `file` in `format` (SST needs `sufni`, CSV `csv`).
pub(crate) fn load(
    format: Format,
    file: &std::path::Path,
    sufni: Option<&SufniSetupConfig>,
    csv: Option<&CsvConfig>,
    ctx: &RunContext<'_>,
) -> Result<(Log, Option<telemetry::SufniSetup>), KindError> {
    load_channels(format, file, sufni, csv, ctx, None)
}

/// [`load`]; an SST log with only the channels of `keep` that its setup can give (all of
/// them when none can): the analysis reads two of the six (issue 21, "Speed").
fn load_channels(
    format: Format,
    file: &std::path::Path,
    sufni: Option<&SufniSetupConfig>,
    csv: Option<&CsvConfig>,
    ctx: &RunContext<'_>,
    keep: Option<&[&str]>,
) -> Result<(Log, Option<telemetry::SufniSetup>), KindError> {
    let path = ctx.input(file);
    Ok(match format {
        Format::Sst => {
            let Some(setup_cfg) = sufni else {
                return Err("an SST log needs [experiment.telemetry.sufni]".into());
            };
            if let Some(f) = &setup_cfg.leverage_ratio_file {
                ctx.input(f); // for the provenance and the rerunnable resolved config
            }
            let setup = setup_cfg.check(&ctx.config_dir)?;
            let rec = telemetry::sst::SstRecording::from_path(&path)?;
            let log = match keep.map(|k| rec.to_log_channels(&setup, |n| k.contains(&n))) {
                Some(Ok(log)) => log,
                _ => rec.to_log(&setup)?,
            };
            (log, Some(setup))
        }
        Format::Mcap => (telemetry::mcap_log::read_mcap_file(&path)?, None),
        Format::Csv => {
            let Some(csv) = csv else {
                return Err("a CSV log needs [experiment.telemetry.csv]".into());
            };
            (telemetry::csv_log::read_csv_file(&path, csv)?, None)
        }
    })
}

fn load_for_report(
    s: &Settings,
    file: &std::path::Path,
    ctx: &RunContext<'_>,
) -> Result<Loaded, KindError> {
    // An SST log analysed with the default suspensions: only the front and rear travel
    // channels they read are built (the rear wheel travel with a leverage table).
    let front_channel = match s.front_travel {
        FrontTravel::Fork => FORK_TRAVEL,
        FrontTravel::Wheel => FRONT_WHEEL_TRAVEL,
    };
    let rear_channel = match (&s.sufni, s.rear_travel) {
        (Some(c), RearTravel::Wheel) if c.leverage_ratio_file.is_some() => REAR_WHEEL_TRAVEL,
        _ => SHOCK_TRAVEL,
    };
    let keep = [front_channel, rear_channel];
    let keep = (s.format == Format::Sst && s.suspensions.is_empty()).then_some(&keep[..]);
    let (log, setup) = load_channels(s.format, file, s.sufni.as_ref(), s.csv.as_ref(), ctx, keep)?;
    let mut suspensions = s.suspensions.clone();
    let mut leverage = None;
    if let Some(setup) = setup
        && suspensions.is_empty()
    {
        // FORK_TRAVEL and FRONT_WHEEL_TRAVEL exist together (a fork sensor and its
        // calibration), as SHOCK_TRAVEL does with REAR_WHEEL_TRAVEL when there is a linkage
        if setup.front.is_some() && log.channel(front_channel).is_some() {
            let (channel, full) = match s.front_travel {
                FrontTravel::Fork => (FORK_TRAVEL, setup.fork_stroke_m),
                FrontTravel::Wheel => (FRONT_WHEEL_TRAVEL, setup.max_front_wheel_travel_m()),
            };
            suspensions.push(SuspensionChannel {
                name: "front".into(),
                travel_channel: channel.into(),
                stroke_m: full,
            });
        }
        if setup.rear.is_some() && log.channel(rear_channel).is_some() {
            let wheel = match (&setup.linkage, setup.max_rear_wheel_travel_m()) {
                (Some(l), Some(max)) if s.rear_travel == RearTravel::Wheel => {
                    l.check_covers(setup.shock_stroke_m)?;
                    leverage = Some((l.wheel_m().to_vec(), l.ratio().to_vec()));
                    Some(max)
                }
                _ => None,
            };
            suspensions.push(match wheel {
                Some(max) => SuspensionChannel {
                    name: "rear".into(),
                    travel_channel: REAR_WHEEL_TRAVEL.into(),
                    stroke_m: max,
                },
                None => SuspensionChannel {
                    name: "rear".into(),
                    travel_channel: SHOCK_TRAVEL.into(),
                    stroke_m: setup.shock_stroke_m,
                },
            });
        }
    }
    if suspensions.is_empty() {
        // every channel of the log in the message, not only those built for the analysis
        let (log, _) = load(s.format, file, s.sufni.as_ref(), s.csv.as_ref(), ctx)?;
        return Err(format!(
            "{}: no suspension travel channel to analyse (channels: {})",
            ctx.input(file).display(),
            log.channels()
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )
        .into());
    }
    Ok(Loaded {
        log,
        suspensions,
        leverage,
    })
}

/// Runs the experiment, writes tables and plots, returns the summary.
pub fn run(s: &Settings, ctx: &RunContext<'_>) -> Result<serde_json::Value, KindError> {
    if s.files.is_empty() {
        return Ok(run_one(s, &s.file, ctx, &ctx.dir)?.0);
    }
    let mut summaries = Vec::with_capacity(s.files.len());
    let mut reports = Vec::with_capacity(s.files.len());
    for f in &s.files {
        let dir = ctx.dir.sub(&f.label);
        let (sum, rep, names) = run_one(s, &f.file, ctx, &dir).map_err(|e| e.context(&f.label))?;
        summaries.push((f.label.clone(), sum));
        reports.push((f.label.clone(), rep, names));
    }
    let ends: Vec<&str> = reports
        .first()
        .map(|r| r.2.iter().map(String::as_str).collect())
        .unwrap_or_default();
    let labelled: Vec<(&str, &TunerReport)> =
        reports.iter().map(|(l, r, _)| (l.as_str(), r)).collect();
    ctx.dir.write_artifacts(
        &comparison(&summaries).extend(report::tuning::comparison_figures(&labelled, &ends)),
    )?;
    let mut out = serde_json::Map::new();
    for (label, sum) in summaries {
        out.insert(label, sum);
    }
    Ok(json!({ "files": out }))
}

fn run_one(
    s: &Settings,
    file: &std::path::Path,
    ctx: &RunContext<'_>,
    dir: &crate::output::ExperimentDir,
) -> Result<(serde_json::Value, TunerReport, Vec<String>), KindError> {
    let path = ctx.input(file);
    let loaded = load_for_report(s, file, ctx)?;
    let log = &loaded.log;
    let fs = log.sample_rate_hz();
    let (first, last) = match s.range_s {
        None => (0, log.len()),
        Some([a, b]) => {
            let d = log.duration_s();
            if b > d + 1.0 / fs {
                return Err(format!(
                    "range_s = [{a}, {b}]: the log {} lasts {d:.3} s",
                    path.display()
                )
                .into());
            }
            let i = (a * fs).round() as usize;
            let j = ((b * fs).round() as usize).min(log.len());
            (i, j)
        }
    };
    let mut input = Vec::with_capacity(loaded.suspensions.len());
    for sus in &loaded.suspensions {
        let travel = log
            .samples(&sus.travel_channel)
            .map_err(|e| format!("suspension `{}`: {e}", sus.name))?;
        input.push(SuspensionTravel {
            name: &sus.name,
            travel: &travel[first..last],
            stroke_m: sus.stroke_m,
        });
    }
    let mut report = tuner_report(&input, fs, &s.analysis)?;
    for i in &input {
        if let Some(r) = report.suspensions.get_mut(i.name) {
            r.spectrum = travel_spectrum(i.travel, r, fs, &s.analysis)?;
        }
    }
    let start_s = first as f64 / fs;
    let ends: Vec<report::tuning::EndTravel<'_>> = input
        .iter()
        .map(|i| report::tuning::EndTravel {
            name: i.name,
            travel: i.travel,
        })
        .collect();
    let mut files = report::tuning::artifacts(&report, &ends, fs, start_s);
    if let Some((w, r)) = &loaded.leverage {
        files = files.figure("leverage.svg", report::tuning::leverage_plot(w, r));
    }
    dir.write_artifacts(&files)?;
    match (s.timeseries, s.timeseries_format) {
        (false, _) => {}
        (true, TimeseriesFormat::Parquet) => {
            // written from the series in memory, no copy: 87 MB for a one-hour 1 kHz log
            let source = path.display().to_string();
            let meta = timeseries_metadata(log, &source, ctx);
            let meta: Vec<(&str, &str)> =
                meta.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
            let columns = timeseries_columns(&report, &ends, fs, start_s);
            let options = telemetry::parquet::ParquetOptions::default();
            dir.write_with("timeseries.parquet", |w| {
                telemetry::parquet::write_parquet(&columns, &meta, &options, w)
                    .map(|_| ())
                    .map_err(std::io::Error::other)
            })?;
        }
        (true, TimeseriesFormat::Csv) => {
            // streamed: 157 MB of text for a one-hour 1 kHz log, never in memory (issue 21)
            dir.write_with("timeseries.csv", |w| {
                report::tuning::write_timeseries_csv(&report, &ends, fs, start_s, w)
            })?;
        }
    }
    let (records, duration_s) = (log.len(), log.duration_s());
    let every = if s.mcap {
        s.mcap_rate_hz
            .factor(fs, s.analysis.content_decimation(fs))
            .map_err(|e| format!("mcap_rate_hz: {e}"))?
    } else {
        1
    };
    let suspensions = if s.mcap {
        let names: Vec<String> = input.iter().map(|i| i.name.to_string()).collect();
        let Loaded {
            log, suspensions, ..
        } = loaded;
        let out = mcap_log(&mut report, &names, &suspensions, log, first..last, every)?;
        // single precision: the 12-bit angle sensors resolve ~0.05 mm, f32 ~1e-8 m at 0.2 m
        let options = ctx.mcap_options(telemetry::mcap_log::McapOptions {
            precision: telemetry::mcap_log::McapPrecision::Single,
            zstd_level: telemetry::mcap_log::FAST_ZSTD_LEVEL,
            ..Default::default()
        });
        dir.write_mcap("telemetry.mcap", &out, &options)?;
        suspensions
    } else {
        loaded.suspensions
    };
    let (mut summary, report, names) = finish_summary(
        &path,
        report,
        &suspensions,
        (records, duration_s),
        (start_s, last as f64 / fs, fs),
    );
    if s.mcap {
        summary["mcap_rate_hz"] = json_number(fs / every as f64);
    }
    Ok((summary, report, names))
}

/// The summary of one log (and its report and end names, for a comparison).
fn finish_summary(
    path: &std::path::Path,
    report: TunerReport,
    suspensions: &[SuspensionChannel],
    (records, duration_s): (usize, f64),
    (start_s, end_s, fs): (f64, f64, f64),
) -> (serde_json::Value, TunerReport, Vec<String>) {
    let mut per = serde_json::Map::new();
    for sus in suspensions {
        if let Some(r) = report.suspensions.get(&sus.name) {
            let mut j = json!(r);
            j["travel_channel"] = json!(sus.travel_channel);
            per.insert(sus.name.clone(), j);
        }
    }
    let mut summary = json!(report);
    summary["suspensions"] = serde_json::Value::Object(per);
    summary["suggestions"] = json!(metrics::tuning::suggest::suggestions(&report));
    summary["file"] = json!(path.display().to_string());
    summary["records"] = json!(records);
    summary["duration_s"] = json_number(duration_s);
    summary["analysed_s"] = json!([json_number(start_s), json_number(end_s)]);
    summary["sample_rate_hz"] = json_number(fs);
    let names = suspensions.iter().map(|s| s.name.clone()).collect();
    (summary, report, names)
}

/// The Welch PSD of `travel` over the end's riding span (first to last stroke), cut and
/// peak-picked by [`metrics::tuning::TravelSpectrum::from_psd`] (`road::spectrum::welch`,
/// the workspace's one Welch: Hann, 50 % overlap, mean removed; `metrics` sits beside
/// `road` and may not call it).
fn travel_spectrum(
    travel: &[f64],
    r: &metrics::tuning::SuspensionReport,
    fs: f64,
    cfg: &TunerReportConfig,
) -> Result<Option<metrics::tuning::TravelSpectrum>, KindError> {
    let Some((a, b)) = r.stroke_list.riding_span() else {
        return Ok(None);
    };
    if b + 1 - a < 8 {
        return Ok(None);
    }
    let span = &travel[a..=b];
    let seg = cfg.spectrum_segment.min(span.len());
    let sp = road::spectrum::welch(span, 1.0 / fs, &road::spectrum::WelchOptions::new(seg))?;
    Ok(Some(metrics::tuning::TravelSpectrum::from_psd(
        &sp.frequencies,
        &sp.psd,
        sp.resolution,
        sp.segments,
        cfg.spectrum_max_hz,
    )))
}

/// The columns of `timeseries.parquet`: [`report::tuning::timeseries_columns`] (those of
/// `timeseries.csv`) as Parquet columns: times as `DOUBLE` (a one-hour log needs more than
/// f32's 24 bits), travel \[mm\] and velocity \[m/s\] as `FLOAT` (rounded to nearest: at
/// most 7.6e-6 mm below 256 mm and 4.8e-7 m/s below 8 m/s, against the CSV's 5e-4 mm and
/// 5e-6 m/s), the flags as `BOOLEAN`.
fn timeseries_columns<'a>(
    report: &'a TunerReport,
    ends: &[report::tuning::EndTravel<'a>],
    fs: f64,
    start_s: f64,
) -> Vec<telemetry::parquet::Column<'a>> {
    use report::tuning::SeriesValues;
    use telemetry::parquet::{Column, ColumnData};
    report::tuning::timeseries_columns(report, ends, fs, start_s)
        .into_iter()
        .map(|c| {
            let data = match c.values {
                SeriesValues::Times {
                    start_s,
                    rate_hz,
                    len,
                } => ColumnData::DoubleGrid {
                    start: start_s,
                    rate_hz,
                    len,
                },
                SeriesValues::Scaled { values, scale } => ColumnData::Float { values, scale },
                SeriesValues::Flags(f) => ColumnData::Boolean(f),
            };
            Column::new(c.name, c.unit, data)
        })
        .collect()
}

/// The footer metadata of `timeseries.parquet`: `start_time_unix_ns` (the log's absolute
/// start: row $i$ was sampled at that plus `time_s` seconds), `sample_rate_hz`, `source`
/// (the log file) and the run's provenance as `provenance.<key>` (as in every MCAP).
fn timeseries_metadata(log: &Log, source: &str, ctx: &RunContext<'_>) -> Vec<(String, String)> {
    let mut meta = vec![
        (
            "start_time_unix_ns".to_string(),
            log.start_time_ns().to_string(),
        ),
        (
            "sample_rate_hz".to_string(),
            format!("{:?}", log.sample_rate_hz()),
        ),
        ("source".to_string(), source.to_string()),
    ];
    for (k, v) in ctx.provenance().to_metadata() {
        meta.push((format!("provenance.{k}"), v));
    }
    meta
}

/// The log of `telemetry.mcap`: one topic `/suspension` (one message per stored sample: a third of the
/// records of a topic per end, issue 16) with per end `<name>_travel` \[m\] and
/// `<name>_velocity` \[m/s\], and `idle`, `airtime` (0 or 1), every `every`-th sample of
/// `range` (`mcap_rate_hz`), from the log's start time plus the range. At the full rate the
/// travel channels are moved out of the log (cut to `range` in place) and the velocities
/// out of the report (which keeps none: nothing reads them after the outputs), so that
/// the file's log costs no copy of a series (issue 21, "Speed").
fn mcap_log(
    report: &mut TunerReport,
    names: &[String],
    suspensions: &[SuspensionChannel],
    log: Log,
    range: std::ops::Range<usize>,
    every: usize,
) -> Result<Log, KindError> {
    let fs = log.sample_rate_hz();
    let t0 = log.start_time_ns() + (range.start as f64 / fs * 1e9).round() as u64;
    let metadata = log.metadata.clone();
    let mut travels = log.into_channels();
    let mut channels: Vec<Channel> = Vec::new();
    let thin = |v: &[f64]| v.iter().step_by(every).copied().collect::<Vec<f64>>();
    // (log channel, position in `channels`) of each travel moved so far
    let mut moved: Vec<(usize, usize)> = Vec::new();
    for name in names {
        let Some(r) = report.suspensions.get_mut(name) else {
            continue;
        };
        let Some(sus) = suspensions.iter().find(|s| &s.name == name) else {
            continue;
        };
        let Some(k) = travels.iter().position(|c| c.name == sus.travel_channel) else {
            continue;
        };
        let travel = match moved.iter().find(|m| m.0 == k) {
            // two ends on one channel: the second a copy of the first
            Some(&(_, at)) => channels[at].samples.clone(),
            None if every > 1 => {
                moved.push((k, channels.len()));
                thin(&travels[k].samples[range.clone()])
            }
            None => {
                let mut t = std::mem::take(&mut travels[k].samples);
                t.truncate(range.end);
                t.drain(..range.start);
                moved.push((k, channels.len()));
                t
            }
        };
        let velocity = if every > 1 {
            thin(&r.velocity)
        } else {
            std::mem::take(&mut r.velocity)
        };
        channels.push(Channel::new(
            format!("suspension/{name}_travel"),
            "m",
            travel,
        ));
        channels.push(Channel::new(
            format!("suspension/{name}_velocity"),
            "m/s",
            velocity,
        ));
    }
    drop(travels);
    let flag = |v: &[bool]| {
        v.iter()
            .step_by(every)
            .map(|b| f64::from(u8::from(*b)))
            .collect()
    };
    channels.push(Channel::new(
        "suspension/idle",
        "1",
        flag(&report.flags.idle),
    ));
    channels.push(Channel::new(
        "suspension/airtime",
        "1",
        flag(&report.flags.airtime),
    ));
    let mut out = Log::new(fs / every as f64, t0, channels)?;
    out.metadata = metadata;
    Ok(out)
}

/// Every number of the summaries, flattened to dotted keys.
fn flatten(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, f64)>) {
    match v {
        serde_json::Value::Number(n) => {
            if let Some(x) = n.as_f64() {
                out.push((prefix.to_string(), x));
            }
        }
        serde_json::Value::Object(m) => {
            for (k, v) in m {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, v, out);
            }
        }
        serde_json::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                flatten(&format!("{prefix}[{i}]"), v, out);
            }
        }
        _ => {}
    }
}

/// `comparison.csv`: every statistic of each log, side by side, and the change of the
/// last from the first (absolute and in %).
fn comparison(summaries: &[(String, serde_json::Value)]) -> report::Artifacts {
    let flat: Vec<Vec<(String, f64)>> = summaries
        .iter()
        .map(|(_, v)| {
            let mut out = Vec::new();
            flatten("", v, &mut out);
            out
        })
        .collect();
    let keys: Vec<String> = flat
        .first()
        .map(|f| f.iter().map(|(k, _)| k.clone()).collect())
        .unwrap_or_default();
    let get = |i: usize, k: &str| {
        flat[i]
            .iter()
            .find(|(kk, _)| kk == k)
            .map_or(f64::NAN, |p| p.1)
    };
    let mut t = report::Table::new().text_column("statistic", keys.clone());
    for (i, (label, _)) in summaries.iter().enumerate() {
        t = t.column(label, keys.iter().map(|k| get(i, k)).collect());
    }
    let last = summaries.len().saturating_sub(1);
    let change: Vec<f64> = keys.iter().map(|k| get(last, k) - get(0, k)).collect();
    let change_pct: Vec<f64> = keys
        .iter()
        .map(|k| {
            let a = get(0, k);
            if a != 0.0 {
                100.0 * (get(last, k) - a) / a.abs()
            } else {
                f64::NAN
            }
        })
        .collect();
    t = t.column("change", change).column("change_pct", change_pct);
    report::Artifacts::new().table("comparison.csv", t)
}
