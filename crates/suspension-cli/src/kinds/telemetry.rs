//! `kind = "telemetry"`: load a suspension log (Sufni SST, MCAP or CSV through the
//! `telemetry` crate) and compute what a tuner looks at (`metrics`): travel and velocity
//! histograms, the velocity CDF with its quartiles - the knee velocities of thesis 5.2.2
//! (eq. 5.2.5-5.2.7) - time shares in low- and high-speed compression and rebound,
//! bottom-outs and airtime.
//!
//! The report itself is [`metrics::tuning::tuner_report`] (velocity by a band-limited
//! linear-phase FIR differentiator, CDF and knees, time shares, bottom-outs, histograms,
//! airtime); this kind reads the log and writes its tables and plots.

use std::path::PathBuf;

use metrics::tuning::{ShareHistogram, SuspensionTravel, TunerReportConfig, tuner_report};
use serde::{Deserialize, Serialize};
use serde_json::json;
use telemetry::csv_log::CsvConfig;
use telemetry::sufni::SufniSetupConfig;

use crate::RunContext;
use crate::output::{Table, json_number};
use crate::plot::{Plot, Series};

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
    /// Stroke \[m\]: range of the travel histogram and bottom-out threshold.
    pub stroke_m: f64,
}

/// `[experiment.telemetry]` settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// `sst`, `mcap` or `csv`.
    pub format: Format,
    /// The log file (relative paths from the config's folder).
    pub file: PathBuf,
    /// Sufni setup (SST only): calibrations, head angle, strokes, leverage-ratio table.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sufni: Option<SufniSetupConfig>,
    /// CSV layout (CSV only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub csv: Option<CsvConfig>,
    /// Suspensions to analyse; default for SST: `fork_travel` and `shock_travel` with the
    /// setup's strokes.
    pub suspensions: Vec<SuspensionChannel>,
    /// Differentiator pass and stop band edges \[Hz\] for the velocity.
    pub velocity_band_hz: (f64, f64),
    /// Number of travel histogram bins over [0, stroke].
    pub travel_bins: usize,
    /// Velocity histogram range [m/s] and bin count.
    pub velocity_histogram: (f64, f64, usize),
    /// Low/high-speed split [m/s] in compression and (magnitude) in rebound.
    pub speed_split_m_s: (f64, f64),
    /// A bottom-out starts within this distance of full stroke \[m\] ...
    pub bottom_out_margin_m: f64,
    /// ... and ends this far below the threshold \[m\] (hysteresis).
    pub bottom_out_hysteresis_m: f64,
    /// Airborne while every suspension's travel is at most this \[m\] ...
    pub airtime_travel_m: f64,
    /// ... for at least this long \[s\].
    pub airtime_min_s: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            format: Format::Sst,
            file: PathBuf::new(),
            sufni: None,
            csv: None,
            suspensions: Vec::new(),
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

impl Settings {
    /// The analysis settings of [`metrics::tuning::tuner_report`].
    fn report_config(&self) -> TunerReportConfig {
        TunerReportConfig {
            velocity_band_hz: self.velocity_band_hz,
            travel_bins: self.travel_bins,
            velocity_histogram: self.velocity_histogram,
            speed_split_m_s: self.speed_split_m_s,
            bottom_out_margin_m: self.bottom_out_margin_m,
            bottom_out_hysteresis_m: self.bottom_out_hysteresis_m,
            airtime_travel_m: self.airtime_travel_m,
            airtime_min_s: self.airtime_min_s,
        }
    }

    /// Checks every value; returns the offending key and why.
    pub fn check(&self) -> Result<(), (String, String)> {
        if self.file.as_os_str().is_empty() {
            return Err(("file".into(), "required: the log to analyse".into()));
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
                    "suspensions".into(),
                    format!(
                        "suspension {i} ({}): stroke_m = {} must be > 0",
                        s.name, s.stroke_m
                    ),
                ));
            }
        }
        self.report_config()
            .check()
            .map_err(|(k, m)| (k.to_string(), m))?;
        Ok(())
    }
}

/// Runs the experiment, writes tables and plots, returns the summary.
pub fn run(
    s: &Settings,
    ctx: &RunContext<'_>,
) -> Result<serde_json::Value, crate::error::KindError> {
    let path = if s.file.is_absolute() {
        s.file.clone()
    } else {
        ctx.config_dir.join(&s.file)
    };
    let (log, suspensions) = match s.format {
        Format::Sst => {
            let Some(setup_cfg) = s.sufni.as_ref() else {
                return Err("an SST log needs [experiment.telemetry.sufni]".into());
            };
            let setup = setup_cfg.check(&ctx.config_dir)?;
            let rec = telemetry::sst::SstRecording::from_path(&path)?;
            let log = rec.to_log(&setup)?;
            let mut sus = s.suspensions.clone();
            if sus.is_empty() {
                let default = setup.travel_channels(&log).into_iter();
                sus.extend(default.map(|(name, channel, stroke_m)| SuspensionChannel {
                    name: name.into(),
                    travel_channel: channel.into(),
                    stroke_m,
                }));
            }
            (log, sus)
        }
        Format::Mcap => (
            telemetry::mcap_log::read_mcap_file(&path)?,
            s.suspensions.clone(),
        ),
        Format::Csv => {
            let Some(csv) = s.csv.as_ref() else {
                return Err("a CSV log needs [experiment.telemetry.csv]".into());
            };
            let log = telemetry::csv_log::read_csv_file(&path, csv)?;
            (log, s.suspensions.clone())
        }
    };
    if suspensions.is_empty() {
        return Err(format!(
            "{}: no suspension travel channel to analyse (channels: {})",
            path.display(),
            log.channels()
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )
        .into());
    }
    let fs = log.sample_rate_hz();
    let mut input = Vec::with_capacity(suspensions.len());
    for sus in &suspensions {
        let travel = log
            .samples(&sus.travel_channel)
            .map_err(|e| format!("suspension `{}`: {e}", sus.name))?;
        input.push(SuspensionTravel {
            name: &sus.name,
            travel,
            stroke_m: sus.stroke_m,
        });
    }
    let report = tuner_report(&input, fs, &s.report_config())?;
    let mut cdf_plot = Plot::new(
        "Suspension velocity CDF (knees at F = 0.25 and 0.75, thesis 5.2.2)",
        "suspension velocity [m/s] (compression > 0)",
        "cumulative fraction F [-]",
    );
    let mut vel_plot = Plot::new(
        "Suspension velocity histogram",
        "velocity [m/s]",
        "time share [-]",
    );
    let mut trav_plot = Plot::new(
        "Suspension travel histogram",
        "travel [m]",
        "time share [-]",
    );
    let mut per = serde_json::Map::new();
    for sus in &suspensions {
        let Some(r) = report.suspensions.get(&sus.name) else {
            continue;
        };
        let (Some(th), Some(vh)) = (&r.travel_histogram, &r.velocity_histogram) else {
            continue;
        };
        for (what, unit, h) in [("travel", "m", th), ("velocity", "m_s", vh)] {
            ctx.dir.write_csv(
                &format!("{}_{what}_histogram.csv", sus.name),
                &Table::new()
                    .column(
                        &format!("bin_low_{unit}"),
                        h.edges[..h.edges.len() - 1].to_vec(),
                    )
                    .column(&format!("bin_high_{unit}"), h.edges[1..].to_vec())
                    .column("time_share", h.share.clone()),
            )?;
        }
        let (grid, fvals): (Vec<f64>, Vec<f64>) = r.velocity_cdf.iter().copied().unzip();
        ctx.dir.write_csv(
            &format!("{}_velocity_cdf.csv", sus.name),
            &Table::new()
                .column("velocity_m_s", grid)
                .column("cdf", fvals),
        )?;
        let [rebound, compression] = r.knee_velocities_m_s;
        cdf_plot = cdf_plot
            .with(Series::line(&sus.name, r.velocity_cdf.clone()))
            .with(Series::points(
                &format!("{} knees", sus.name),
                vec![(rebound, 0.25), (compression, 0.75)],
            ));
        vel_plot = vel_plot.with(Series::line(&sus.name, vh_points(vh)));
        trav_plot = trav_plot.with(Series::line(&sus.name, vh_points(th)));
        let mut j = json!(r);
        j["travel_channel"] = json!(sus.travel_channel);
        per.insert(sus.name.clone(), j);
    }
    let (start, duration): (Vec<f64>, Vec<f64>) = report.airtimes.iter().copied().unzip();
    ctx.dir.write_csv(
        "airtime.csv",
        &Table::new()
            .column("start_s", start)
            .column("duration_s", duration),
    )?;
    for (name, plot) in [
        ("velocity_cdf.svg", &cdf_plot),
        ("velocity_histogram.svg", &vel_plot),
        ("travel_histogram.svg", &trav_plot),
    ] {
        ctx.dir.write_text(name, &plot.to_svg()?)?;
    }
    let mut summary = json!(report);
    summary["suspensions"] = serde_json::Value::Object(per);
    summary["file"] = json!(path.display().to_string());
    summary["records"] = json!(log.len());
    summary["duration_s"] = json_number(log.duration_s());
    summary["sample_rate_hz"] = json_number(fs);
    Ok(summary)
}

/// Step-like points of a histogram (bin centres) for plotting.
fn vh_points(h: &ShareHistogram) -> Vec<(f64, f64)> {
    h.centres
        .iter()
        .copied()
        .zip(h.share.iter().copied())
        .collect()
}
