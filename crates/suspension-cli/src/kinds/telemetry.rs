//! `kind = "telemetry"`: load a suspension log (Sufni SST, MCAP or CSV through the
//! `telemetry` crate) and compute what a tuner looks at (`metrics`): travel and velocity
//! histograms, the velocity CDF with its quartiles - the knee velocities of thesis 5.2.2
//! (eq. 5.2.5-5.2.7) - time shares in low- and high-speed compression and rebound,
//! bottom-outs and airtime.
//!
//! Suspension velocity is the derivative of travel by a band-limited linear-phase FIR
//! differentiator (`core_math::signal::kaiser_differentiator`), applied delay-aligned.

use std::path::PathBuf;

use core_math::signal::Padding;
use core_math::signal::design::{DifferentiatorSpec, kaiser_differentiator};
use metrics::histogram::{Bins, histogram};
use metrics::tuning::{
    AirtimeParams, BottomOutParams, SpeedBands, VelocityCdf, bottom_outs, detect_airtime,
    time_shares,
};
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
        let (lo, hi, n) = self.velocity_histogram;
        if !(lo.is_finite() && hi.is_finite() && hi > lo && n >= 1) {
            return Err((
                "velocity_histogram".into(),
                format!("[{lo}, {hi}, {n}] needs low < high and bins >= 1"),
            ));
        }
        let (c, r) = self.speed_split_m_s;
        if !(c.is_finite() && c > 0.0 && r.is_finite() && r > 0.0) {
            return Err(("speed_split_m_s".into(), format!("[{c}, {r}] must be > 0")));
        }
        for (k, v) in [
            ("bottom_out_margin_m", self.bottom_out_margin_m),
            ("bottom_out_hysteresis_m", self.bottom_out_hysteresis_m),
            ("airtime_min_s", self.airtime_min_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err((k.into(), format!("{v} must be finite and >= 0")));
            }
        }
        if !self.airtime_travel_m.is_finite() {
            return Err(("airtime_travel_m".into(), "must be finite".into()));
        }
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
            let setup_cfg = s.sufni.as_ref().expect("checked");
            let setup = setup_cfg
                .check(&ctx.config_dir)
                .map_err(|e| e.to_string())?;
            let rec = telemetry::sst::SstRecording::from_path(&path).map_err(|e| e.to_string())?;
            let log = rec.to_log(&setup).map_err(|e| e.to_string())?;
            let mut sus = s.suspensions.clone();
            if sus.is_empty() {
                if setup_cfg.front.is_some() && log.channel("fork_travel").is_some() {
                    sus.push(SuspensionChannel {
                        name: "front".into(),
                        travel_channel: "fork_travel".into(),
                        stroke_m: setup.fork_stroke_m,
                    });
                }
                if setup_cfg.rear.is_some() && log.channel("shock_travel").is_some() {
                    sus.push(SuspensionChannel {
                        name: "rear".into(),
                        travel_channel: "shock_travel".into(),
                        stroke_m: setup.shock_stroke_m,
                    });
                }
            }
            (log, sus)
        }
        Format::Mcap => (
            telemetry::mcap_log::read_mcap_file(&path).map_err(|e| e.to_string())?,
            s.suspensions.clone(),
        ),
        Format::Csv => (
            telemetry::csv_log::read_csv_file(&path, s.csv.as_ref().expect("checked"))
                .map_err(|e| e.to_string())?,
            s.suspensions.clone(),
        ),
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
    let diff = kaiser_differentiator(&DifferentiatorSpec {
        pass_edge_hz: s.velocity_band_hz.0,
        stop_edge_hz: s.velocity_band_hz.1,
        sample_rate_hz: fs,
        ..DifferentiatorSpec::thesis_preprocessing()
    })
    .map_err(|e| format!("velocity differentiator at {fs} Hz: {e}"))?;
    let bands =
        SpeedBands::new(s.speed_split_m_s.0, s.speed_split_m_s.1).map_err(|e| e.to_string())?;
    let airtime =
        AirtimeParams::new(s.airtime_travel_m, s.airtime_min_s).map_err(|e| e.to_string())?;
    let (vlo, vhi, vn) = s.velocity_histogram;
    let vbins = Bins::uniform(vlo, vhi, vn).map_err(|e| e.to_string())?;

    let mut per = serde_json::Map::new();
    let mut travels: Vec<&[f64]> = Vec::new();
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
    for sus in &suspensions {
        let travel = log
            .samples(&sus.travel_channel)
            .map_err(|e| format!("suspension `{}`: {e}", sus.name))?;
        travels.push(travel);
        let velocity = diff
            .fir
            .filter_aligned(travel, Padding::Odd)
            .map_err(|e| format!("suspension `{}`: velocity: {e}", sus.name))?;
        let cdf = VelocityCdf::new(&velocity).map_err(|e| e.to_string())?;
        let knees = cdf.knees();
        let q = cdf.quartiles();
        let shares = time_shares(&velocity, &bands).map_err(|e| e.to_string())?;
        let bo = bottom_outs(
            travel,
            &BottomOutParams::from_stroke(
                sus.stroke_m,
                s.bottom_out_margin_m,
                s.bottom_out_hysteresis_m,
            )
            .map_err(|e| e.to_string())?,
        )
        .map_err(|e| e.to_string())?;
        let tbins = Bins::uniform(0.0, sus.stroke_m, s.travel_bins).map_err(|e| e.to_string())?;
        let th = histogram(travel, &tbins).map_err(|e| e.to_string())?;
        let vh = histogram(&velocity, &vbins).map_err(|e| e.to_string())?;
        let n = travel.len() as f64;
        let tfrac: Vec<f64> = th.counts().iter().map(|c| *c as f64 / n).collect();
        let vfrac: Vec<f64> = vh.counts().iter().map(|c| *c as f64 / n).collect();
        ctx.dir
            .write_csv(
                &format!("{}_travel_histogram.csv", sus.name),
                &Table::new()
                    .column(
                        "bin_low_m",
                        tbins.edges()[..tbins.edges().len() - 1].to_vec(),
                    )
                    .column("bin_high_m", tbins.edges()[1..].to_vec())
                    .column("time_share", tfrac.clone()),
            )
            .map_err(|e| e.to_string())?;
        ctx.dir
            .write_csv(
                &format!("{}_velocity_histogram.csv", sus.name),
                &Table::new()
                    .column(
                        "bin_low_m_s",
                        vbins.edges()[..vbins.edges().len() - 1].to_vec(),
                    )
                    .column("bin_high_m_s", vbins.edges()[1..].to_vec())
                    .column("time_share", vfrac.clone()),
            )
            .map_err(|e| e.to_string())?;
        let grid: Vec<f64> = (0..=200)
            .map(|i| vlo + (vhi - vlo) * i as f64 / 200.0)
            .collect();
        let fvals: Vec<f64> = grid.iter().map(|v| cdf.eval(*v)).collect();
        ctx.dir
            .write_csv(
                &format!("{}_velocity_cdf.csv", sus.name),
                &Table::new()
                    .column("velocity_m_s", grid.clone())
                    .column("cdf", fvals.clone()),
            )
            .map_err(|e| e.to_string())?;
        cdf_plot = cdf_plot
            .with(Series::line(
                &sus.name,
                grid.into_iter().zip(fvals).collect(),
            ))
            .with(Series::points(
                &format!("{} knees", sus.name),
                vec![(knees.rebound, 0.25), (knees.compression, 0.75)],
            ));
        vel_plot = vel_plot.with(Series::line(&sus.name, vh_points(&vbins, &vfrac)));
        trav_plot = trav_plot.with(Series::line(&sus.name, vh_points(&tbins, &tfrac)));
        // This suspension topped out (its wheel off the ground, or unloaded) long enough.
        let own_air = detect_airtime(&[travel], fs, &airtime).map_err(|e| e.to_string())?;
        let own_airtime_s: f64 = own_air.iter().map(|a| a.duration_s).sum();
        let max_travel = travel.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let mean_travel = travel.iter().sum::<f64>() / n;
        per.insert(
            sus.name.clone(),
            json!({
                "travel_channel": sus.travel_channel,
                "stroke_m": sus.stroke_m,
                "max_travel_m": json_number(max_travel),
                "mean_travel_m": json_number(mean_travel),
                "knee_velocities_m_s": [json_number(knees.rebound), json_number(knees.compression)],
                "velocity_quartiles_m_s": q.map(json_number),
                "bottom_outs": bo.events,
                "bottomed_s": json_number(bo.samples_bottomed as f64 / fs),
                "airtime_s": json_number(own_airtime_s),
                "airtime_events": own_air.len(),
                "time_shares": {
                    "high_speed_rebound": json_number(shares.high_speed_rebound),
                    "low_speed_rebound": json_number(shares.low_speed_rebound),
                    "zero": json_number(shares.zero),
                    "low_speed_compression": json_number(shares.low_speed_compression),
                    "high_speed_compression": json_number(shares.high_speed_compression),
                },
            }),
        );
    }
    let airtimes = detect_airtime(&travels, fs, &airtime).map_err(|e| e.to_string())?;
    let airtime_s: f64 = airtimes.iter().map(|a| a.duration_s).sum();
    ctx.dir
        .write_csv(
            "airtime.csv",
            &Table::new()
                .column("start_s", airtimes.iter().map(|a| a.start_s).collect())
                .column(
                    "duration_s",
                    airtimes.iter().map(|a| a.duration_s).collect(),
                ),
        )
        .map_err(|e| e.to_string())?;
    for (name, plot) in [
        ("velocity_cdf.svg", &cdf_plot),
        ("velocity_histogram.svg", &vel_plot),
        ("travel_histogram.svg", &trav_plot),
    ] {
        ctx.dir
            .write_text(name, &plot.to_svg()?)
            .map_err(|e| e.to_string())?;
    }
    Ok(json!({
        "file": path.display().to_string(),
        "records": log.len(),
        "duration_s": json_number(log.duration_s()),
        "sample_rate_hz": json_number(fs),
        "suspensions": per,
        "airtime_s": json_number(airtime_s),
        "airtime_events": airtimes.len(),
        "velocity_differentiator": {
            "taps": diff.fir.len(),
            "delay_samples": diff.fir.delay_samples(),
            "band_hz": [s.velocity_band_hz.0, s.velocity_band_hz.1],
        },
    }))
}

/// Step-like points of a histogram (bin centres) for plotting.
fn vh_points(bins: &Bins, fracs: &[f64]) -> Vec<(f64, f64)> {
    bins.centres()
        .into_iter()
        .zip(fracs.iter().copied())
        .collect()
}
