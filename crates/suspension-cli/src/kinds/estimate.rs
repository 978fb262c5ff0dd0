//! `kind = "estimate"`: contact forces from a sensor log (thesis chapter 3, crate
//! `estimator`). Reads an MCAP or CSV log (crate `telemetry`), maps its channels onto the
//! sensors of Table 3.3.3 with units, preprocesses them for the redundant or minimal set,
//! estimates $[N_f, N_r, B_f, B_r, D_r]$ per sample, and writes `estimate.mcap` (forces,
//! residuals, weights, status and the simple methods on their own topics), a decimated
//! `estimate.csv`, `forces.svg` (forces along the lap, detachments marked),
//! `residuals.svg` (the residuals of the five dynamic equations, thesis Figs. 3.2.3-3.2.4 and
//! 3.4.1-3.4.2; see [`residual_plot`]), `truth.svg` when the log carries the true forces, and
//! the lap summary in `summary.json` (`rms4_accel_m_s2`, `rms8_normal_n`, `detachments`,
//! `flying_time_s`, impulses).
//!
//! Bad input is an error naming what is wrong: a sensor of the set without a channel, a
//! channel missing from the log (the log's channels are listed), a unit that is not the
//! declared one or cannot be converted to the sensor's SI unit, a sample rate other than
//! `expected_rate_hz`. Gaps and NaN are rejected by the `telemetry` readers with the row.

use std::collections::BTreeMap;
use std::path::PathBuf;

use estimator::bike_planar::forward::ForwardConfig;
use estimator::bike_planar::params::BikeConfig;
use estimator::pipeline::{LapOptions, RiderModel, estimate_lap};
use estimator::preprocess::{PreprocessConfig, Preprocessor, Sensor, SensorData};
use estimator::solve::{EstimatorConfig, FORCE_NAMES, RESIDUAL_NAMES};
use serde::{Deserialize, Serialize};
use serde_json::json;
use telemetry::csv_log::CsvConfig;
use telemetry::{Channel, Log};

use crate::RunContext;
use crate::output::{Table, json_number};
use crate::plot::{Plot, Series, envelope, stack_svg};

/// Points per series in `residuals.svg` and `truth.svg`: the full-rate signals are
/// decimated for plotting by [`envelope`] (each bucket's minimum and maximum, so short
/// peaks such as landings survive) to at most this many, which keeps a figure of ten
/// series around 150-250 KB whatever the log's length.
const PLOT_POINTS: usize = 1200;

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

/// Which log channel is a sensor, and in which unit it is logged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelMap {
    /// Log channel name.
    pub channel: String,
    /// Unit of the logged values: one of `m/s^2`, `g`, `rad`, `deg`, `m/s`, `km/h`, `m`,
    /// `mm`, `rad/s`, `rpm`, compatible with the sensor.
    pub unit: String,
    /// Extra factor applied after the unit conversion (sign flips, calibration), default 1.
    #[serde(default = "one")]
    pub scale: f64,
}

fn one() -> f64 {
    1.0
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
    /// Sensor name (`a1`, `gamma2`, `v3`, ...) -> channel; a sensor without an entry is
    /// read in SI units from the channel name of `bike-planar`'s virtual sensors
    /// (`a1_seat_z`, `gamma2_pitch`, `v3_gps_speed`, ..., also as `sensors/a1_seat_z` on
    /// the `/sensors` topic), so the logs of the `virtual-experiment` kind need no map.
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
        }
    }
}

/// Factor from `unit` to the SI unit of `sensor`, or an error naming both.
fn unit_factor(sensor: Sensor, unit: &str) -> Result<f64, String> {
    let f = match (sensor.unit(), unit) {
        ("m/s^2", "m/s^2") | ("rad", "rad") | ("m/s", "m/s") | ("m", "m") | ("rad/s", "rad/s") => {
            1.0
        }
        ("m/s^2", "g") => 9.80665,
        ("rad", "deg") => std::f64::consts::PI / 180.0,
        ("m/s", "km/h") => 1.0 / 3.6,
        ("m", "mm") => 1e-3,
        ("rad/s", "rpm") => std::f64::consts::TAU / 60.0,
        (si, u) => {
            return Err(format!(
                "sensor {}: unit `{u}` cannot be converted to `{si}`",
                sensor.name()
            ));
        }
    };
    Ok(f)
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
            let Some(s) = Sensor::from_name(name) else {
                return Err((
                    format!("channels.{name}"),
                    format!(
                        "unknown sensor (known: {})",
                        Sensor::ALL.map(|s| s.name()).join(", ")
                    ),
                ));
            };
            unit_factor(s, &m.unit).map_err(|e| (format!("channels.{name}.unit"), e))?;
            if !m.scale.is_finite() || m.scale == 0.0 {
                return Err((
                    format!("channels.{name}.scale"),
                    format!("{} must be finite and non-zero", m.scale),
                ));
            }
        }
        if let Some(r) = self.expected_rate_hz {
            super::finite_pos("expected_rate_hz", r)?;
        }
        if self.decimate == 0 {
            return Err(("decimate".into(), "must be >= 1".into()));
        }
        self.estimator
            .check()
            .map_err(|e| ("estimator".into(), e.to_string()))?;
        Ok(())
    }
}

/// The sensors of the set from the log, converted to SI.
fn sensor_data(s: &Settings, log: &Log) -> Result<SensorData, String> {
    let mut d = SensorData::new(log.sample_rate_hz(), log.len());
    let names = || {
        log.channels()
            .iter()
            .map(|c| c.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    for sensor in Sensor::ALL {
        if !sensor.in_set(s.preprocess.set) {
            continue;
        }
        let m = s.channels.get(sensor.name()).cloned().unwrap_or_else(|| {
            // the virtual sensors' name, ungrouped or on the `virtual-experiment` kind's
            // `/sensors` topic
            let plain = sensor.channel();
            let grouped = format!("sensors/{plain}");
            ChannelMap {
                channel: if log.channel(plain).is_none() && log.channel(&grouped).is_some() {
                    grouped
                } else {
                    plain.into()
                },
                unit: sensor.unit().into(),
                scale: 1.0,
            }
        });
        let ch = log.channel(&m.channel).ok_or_else(|| {
            format!(
                "sensor {} ({:?} set): channel `{}` is not in the log (channels: {}); map it in [experiment.estimate.channels]",
                sensor.name(),
                s.preprocess.set,
                m.channel,
                names()
            )
        })?;
        if !ch.unit.is_empty() && ch.unit != m.unit {
            return Err(format!(
                "sensor {}: channel `{}` is logged in `{}` but the channel map says `{}`",
                sensor.name(),
                m.channel,
                ch.unit,
                m.unit
            ));
        }
        let f = unit_factor(sensor, &m.unit)? * m.scale;
        d.set(sensor, ch.samples.iter().map(|v| v * f).collect())
            .map_err(|e| e.to_string())?;
    }
    Ok(d)
}

/// Runs the experiment, writes the outputs, returns the summary.
pub fn run(
    s: &Settings,
    ctx: &RunContext<'_>,
) -> Result<serde_json::Value, crate::error::KindError> {
    let path = if s.file.is_absolute() {
        s.file.clone()
    } else {
        ctx.config_dir.join(&s.file)
    };
    let log = match s.format {
        Format::Mcap => telemetry::mcap_log::read_mcap_file(&path),
        Format::Csv => telemetry::csv_log::read_csv_file(&path, s.csv.as_ref().expect("checked")),
    }
    .map_err(|e| e.to_string())?;
    let fs = log.sample_rate_hz();
    if let Some(r) = s.expected_rate_hz
        && (fs - r).abs() > 1e-9 * r
    {
        return Err(format!(
            "{}: sample rate {fs} Hz, expected_rate_hz = {r}",
            path.display()
        )
        .into());
    }
    let data = sensor_data(s, &log)?;
    let bike = BikeConfig::virtual_experiment()
        .check()
        .map_err(|e| e.to_string())?;
    let pre = Preprocessor::for_rate(&s.preprocess, fs, &bike)
        .map_err(|e| format!("preprocessing: {e}"))?;
    let kin = pre.run(&data).map_err(|e| format!("preprocessing: {e}"))?;
    let susp = ForwardConfig::from_bike(&bike)
        .check()
        .map_err(|e| e.to_string())?;
    let lap =
        estimate_lap(&bike, &susp, &s.rider, &s.estimator, &kin).map_err(|e| e.to_string())?;
    let summary = lap.summary(&kin, &s.summary).map_err(|e| e.to_string())?;

    // MCAP with forces, residuals, weights, status, simple methods
    let n = lap.estimates.len();
    let mut channels = Vec::new();
    for (k, name) in FORCE_NAMES.iter().enumerate() {
        channels.push(Channel::new(format!("estimate/{name}"), "N", lap.force(k)));
    }
    for (k, name) in RESIDUAL_NAMES.iter().enumerate() {
        let unit = if k == 2 || k == 4 { "N m" } else { "N" };
        channels.push(Channel::new(
            format!("residual/{name}"),
            unit,
            lap.estimates.iter().map(|e| e.residual[k]).collect(),
        ));
    }
    for k in 0..5 {
        channels.push(Channel::new(
            format!("weights/W_{0}{0}", k + 1),
            "",
            lap.estimates.iter().map(|e| e.activation[k]).collect(),
        ));
    }
    channels.push(Channel::new(
        "status/code",
        "",
        lap.estimates
            .iter()
            .map(|e| e.status.code() as f64)
            .collect(),
    ));
    for (k, name) in FORCE_NAMES.iter().enumerate() {
        channels.push(Channel::new(
            format!("simple/{name}"),
            "N",
            lap.simple.iter().map(|f| f[k]).collect(),
        ));
    }
    let mut out = Log::new(fs, log.start_time_ns(), channels).map_err(|e| e.to_string())?;
    out.metadata
        .insert("source".into(), path.display().to_string());
    std::fs::create_dir_all(ctx.dir.path())
        .map_err(|e| format!("{}: {e}", ctx.dir.path().display()))?;
    telemetry::mcap_log::write_mcap_file(
        &out,
        &ctx.dir.file("estimate.mcap"),
        &telemetry::mcap_log::McapOptions::default(),
    )
    .map_err(|e| e.to_string())?;

    // decimated CSV and the plot
    let idx: Vec<usize> = (0..n).step_by(s.decimate).collect();
    let t: Vec<f64> = idx.iter().map(|&i| i as f64 / fs).collect();
    let mut table = Table::new().column("time_s", t.clone());
    for (k, name) in FORCE_NAMES.iter().enumerate() {
        table = table.column(
            &format!("{name}_N"),
            idx.iter().map(|&i| lap.estimates[i].forces[k]).collect(),
        );
    }
    for (k, name) in FORCE_NAMES.iter().enumerate() {
        table = table.column(
            &format!("simple_{name}_N"),
            idx.iter().map(|&i| lap.simple[i][k]).collect(),
        );
    }
    for k in 0..5 {
        table = table.column(
            &format!("W_{0}{0}", k + 1),
            idx.iter()
                .map(|&i| lap.estimates[i].activation[k])
                .collect(),
        );
    }
    ctx.dir
        .write_csv("estimate.csv", &table)
        .map_err(|e| e.to_string())?;
    let thr = s.summary.detachment_threshold_n;
    let mut plot = Plot::new(
        "Estimated tyre forces (detachments marked at 0)",
        "time [s]",
        "force [N]",
    );
    for (k, name) in FORCE_NAMES.iter().enumerate() {
        plot = plot.with(Series::line(
            name,
            idx.iter()
                .map(|&i| (i as f64 / fs, lap.estimates[i].forces[k]))
                .collect(),
        ));
    }
    for (k, name) in [(0, "front detached"), (1, "rear detached")] {
        let pts: Vec<(f64, f64)> = idx
            .iter()
            .filter(|&&i| lap.estimates[i].forces[k] <= thr)
            .map(|&i| (i as f64 / fs, 0.0))
            .collect();
        if !pts.is_empty() {
            plot = plot.with(Series::points(name, pts));
        }
    }
    ctx.dir
        .write_text("forces.svg", &plot.to_svg()?)
        .map_err(|e| e.to_string())?;
    ctx.dir
        .write_text(
            "residuals.svg",
            &residual_plot(&lap, bike.config(), fs).to_svg()?,
        )
        .map_err(|e| e.to_string())?;

    // A virtual-experiment log carries the true tyre forces (`truth/N_f` ...): compare.
    let truth = truth_comparison(&log, &lap, pre.lowpass(), fs, ctx)?;

    let mut summary_json = json!({
        "file": path.display().to_string(),
        "records": n,
        "sample_rate_hz": json_number(fs),
        "sensor_set": format!("{:?}", s.preprocess.set).to_lowercase(),
        "duration_s": json_number(summary.duration_s),
        "rms4_accel_m_s2": json_number(summary.rms4_accel_m_s2),
        "rms8_normal_n": {
            "front": json_number(summary.rms8_normal_n.front),
            "rear": json_number(summary.rms8_normal_n.rear),
            "total": json_number(summary.rms8_normal_n.total),
        },
        "detachments": {
            "front": summary.detachments.front,
            "rear": summary.detachments.rear,
        },
        "flying_time_s": {
            "front": json_number(summary.flying_time_s.front),
            "rear": json_number(summary.flying_time_s.rear),
            "both": json_number(summary.flying_time_s.both),
        },
        "braking_impulse_n_s": {
            "front": json_number(summary.braking_impulse_n_s.front),
            "rear": json_number(summary.braking_impulse_n_s.rear),
        },
        "driving_impulse_n_s": json_number(summary.driving_impulse_n_s),
        "not_converged": summary.not_converged,
        "preprocessing": {
            "lowpass_taps": pre.lowpass().len(),
            "differentiator_taps": pre.differentiator().len(),
            "streaming_latency_s": json_number(pre.streamer().latency_s()),
        },
    });
    if let Some(t) = truth {
        summary_json["truth_comparison"] = t;
    }
    Ok(summary_json)
}

/// `residuals.svg`: the residuals $r = B(A f_t - b)$ of the five dynamic equations (thesis
/// eq. 3.1.10-3.1.11; the first five entries of [`estimator::solve::Estimate::residual`])
/// along the log, as thesis Figs. 3.2.3-3.2.4 and 3.4.1-3.4.2 show them. Each is the
/// generalised force missing along its coordinate (thesis 3.2): $x_s$, $z_s$, $z_f$ in N;
/// the rotational ones, $\mu$ and $\alpha_r$ in N m, divided by the representative lengths
/// of the thesis, the wheelbase $w$ and the swingarm length $l_r$ of the bike, so that all
/// five are forces on one scale (labelled `mu/w`, `alpha_r/l_r`, with the lengths in the
/// legend). With the default $B_d = 1$ they are the unweighted equation errors.
fn residual_plot(lap: &estimator::pipeline::LapEstimate, bike: &BikeConfig, fs: f64) -> Plot {
    let (w, l_r) = (bike.wheelbase, bike.swingarm_length);
    let labels = [
        "x_s".to_string(),
        "z_s".to_string(),
        format!("mu/w (w = {w} m)"),
        "z_f".to_string(),
        format!("alpha_r/l_r (l_r = {l_r} m)"),
    ];
    let scale = [1.0, 1.0, 1.0 / w, 1.0, 1.0 / l_r];
    let mut plot = Plot::new(
        &format!("Residuals r = B(A f_t - b): mu by w = {w} m, alpha_r by l_r = {l_r} m"),
        "time [s]",
        "residual [N]",
    );
    for (k, label) in labels.iter().enumerate() {
        let pts: Vec<(f64, f64)> = lap
            .estimates
            .iter()
            .enumerate()
            .map(|(i, e)| (i as f64 / fs, e.residual[k] * scale[k]))
            .collect();
        plot = plot.with(Series::line(label, envelope(&pts, PLOT_POINTS)));
    }
    plot
}

/// When the log holds the true tyre forces (channels `truth/N_f` ... `truth/D_r` of the
/// `virtual-experiment` kind), the error of each estimated force - RMS error over RMS truth
/// and peak error \[N\] over the whole log, against the raw truth and against the truth
/// band-limited by the preprocessing's own lowpass (what a 20/40 Hz preprocessing can
/// recover at best) - for `summary.json`, and `truth.svg`: estimate (line) and truth (wide
/// light band, same colour) of each force along the log, the normal forces in the upper
/// panel and the tangential ones in the lower (the forces of thesis Figs. 3.2.3-3.2.4),
/// decimated for plotting by [`envelope`] to [`PLOT_POINTS`] points per series.
fn truth_comparison(
    log: &Log,
    lap: &estimator::pipeline::LapEstimate,
    lowpass: &core_math::signal::Fir,
    fs: f64,
    ctx: &RunContext<'_>,
) -> Result<Option<serde_json::Value>, String> {
    let mut truth = Vec::with_capacity(5);
    for name in FORCE_NAMES {
        match log.channel(&format!("truth/{name}")) {
            Some(c) if c.samples.len() == lap.estimates.len() => truth.push(&c.samples),
            _ => return Ok(None),
        }
    }
    let mut out = serde_json::Map::new();
    let mut normal = Plot::new(
        "Normal forces: estimated (line) and true (light band)",
        "time [s]",
        "force [N]",
    );
    let mut tangential = Plot::new(
        "Braking and driving forces: estimated (line) and true (light band)",
        "time [s]",
        "force [N]",
    );
    let along = |y: &[f64]| -> Vec<(f64, f64)> {
        let pts: Vec<(f64, f64)> = y
            .iter()
            .enumerate()
            .map(|(i, v)| (i as f64 / fs, *v))
            .collect();
        envelope(&pts, PLOT_POINTS)
    };
    for (k, name) in FORCE_NAMES.iter().enumerate() {
        let est = lap.force(k);
        let band = lowpass
            .filter_aligned(truth[k], core_math::signal::Padding::Odd)
            .map_err(|e| format!("truth/{name}: {e}"))?;
        let errors = |truth: &[f64]| {
            let (mut se, mut st, mut peak) = (0.0, 0.0, 0.0f64);
            for (e, t) in est.iter().zip(truth) {
                se += (e - t) * (e - t);
                st += t * t;
                peak = peak.max((e - t).abs());
            }
            let rel = if st > 0.0 { (se / st).sqrt() } else { f64::NAN };
            json!({ "rms_error_over_rms_truth": json_number(rel), "peak_error_n": json_number(peak) })
        };
        out.insert(
            name.to_string(),
            json!({ "raw": errors(truth[k]), "band_limited": errors(&band) }),
        );
        let panel = if k < 2 { &mut normal } else { &mut tangential };
        let colour = if k < 2 { k } else { k - 2 };
        panel
            .series
            .push(Series::band(&format!("{name} true"), along(truth[k])).colored(colour));
        panel
            .series
            .push(Series::line(name, along(&est)).colored(colour));
    }
    ctx.dir
        .write_text("truth.svg", &stack_svg(&[normal, tangential], 400)?)
        .map_err(|e| e.to_string())?;
    Ok(Some(serde_json::Value::Object(out)))
}
