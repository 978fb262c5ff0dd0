//! The files of a tuner report ([`metrics::tuning::TunerReport`], issue 21).
//!
//! Tables, per end: `<name>_travel_histogram.csv` (5 % bins in mm and %, share of the
//! riding samples in %), `<name>_velocity_histogram.csv` (bins in m/s, share in % in all
//! and per travel band), `<name>_velocity_cdf.csv`, `<name>_strokes.csv` (every
//! compression and rebound: times, length, largest travel, peak velocity, bottom-outs),
//! `<name>_spectrum.csv` (Welch PSD of travel); for the log: `airtime.csv` and
//! `timeseries.csv` (every sample: time, travel and velocity of each end, idle and airtime
//! flags; CSV, see `docs/validation/telemetry.md` for why not Parquet), which is not a
//! [`Table`] but streamed into the caller's writer by [`write_timeseries_csv`] (a one-hour
//! 1 kHz log is 157 MB of text; issue 21, "Speed").
//!
//! Figures, one colour per end everywhere (front palette 0, rear 1): `travel_histogram.svg`
//! (bars in % of travel with mean, dynamic sag, maximum and bottom-outs written on),
//! `velocity_histogram.svg` (bars stacked by travel band, the normal fit, the average and
//! maximum speeds written on), `balance.svg` (peak velocity against largest travel per
//! stroke with the trend lines, compression and rebound panels; at most 3000 markers per
//! end, every k-th stroke), `travel.svg` (travel in
//! % against time, airtimes shaded, peak-keeping decimation to 4000 points per end),
//! `spectrum.svg`, `velocity_cdf.svg` (the CDFs with their knees at $F = 0.25$ and $0.75$,
//! thesis 5.2.2, eq. 5.2.5-5.2.7), and with a leverage table `leverage.svg`
//! ([`leverage_plot`]).

use metrics::tuning::TunerReport;
use metrics::tuning::strokes::StrokeKind;

use crate::plot::Bars;
use crate::{Artifacts, Figure, Plot, Series, Table, View, envelope_uniform};

/// Palette colour of an end: front 0, rear 1, others after.
fn end_color(name: &str, index: usize) -> usize {
    match name {
        "front" => 0,
        "rear" => 1,
        _ => 2 + index,
    }
}

/// Most points per end in `travel.svg`.
const TIME_PLOT_POINTS: usize = 4000;

/// Most stroke markers per end and panel in `balance.svg` (every stroke is in the table).
const BALANCE_POINTS: usize = 3000;

/// Every k-th point, at most `max` (a long log's strokes, evenly through the ride).
fn thin(points: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    let k = points.len().div_ceil(max.max(1)).max(1);
    points.iter().step_by(k).copied().collect()
}

/// One end's travel \[m\] as the report was computed from.
#[derive(Debug, Clone, Copy)]
pub struct EndTravel<'a> {
    /// Name in the report.
    pub name: &'a str,
    /// Travel \[m\] per sample.
    pub travel: &'a [f64],
}

/// The tables and figures of `report` (sampled at `sample_rate_hz`, first sample at
/// `start_s` s into the log), the ends in the order of `ends` (names the report does not
/// hold are left out). The full-rate `timeseries.csv` is not among them: it is streamed by
/// [`write_timeseries_csv`].
pub fn artifacts(
    report: &TunerReport,
    ends: &[EndTravel<'_>],
    sample_rate_hz: f64,
    start_s: f64,
) -> Artifacts {
    let fs = sample_rate_hz;
    let mut out = Artifacts::new();
    let mut cdf_plot = Plot::new(
        "Suspension velocity CDF (knees at F = 0.25 and 0.75, thesis 5.2.2)",
        "suspension velocity [m/s] (compression > 0)",
        "cumulative fraction F [-]",
    );
    let mut travel_panels = Vec::new();
    let mut velocity_panels = Vec::new();
    let mut comp_plot = Plot::new(
        "Balance, compression: peak velocity per stroke",
        "largest travel of the stroke [% of travel]",
        "peak velocity [m/s]",
    );
    let mut reb_plot = Plot::new(
        "Balance, rebound: peak velocity per stroke",
        "largest travel of the stroke [% of travel]",
        "peak velocity [m/s] (rebound < 0)",
    );
    let mut spec_plot = Plot::new(
        "Spectrum of travel (Welch, riding span)",
        "frequency [Hz]",
        "PSD [mm^2/Hz]",
    );
    let mut time_plot = Plot::new(
        "Travel against time (airtimes shaded)",
        "time [s]",
        "travel [% of travel]",
    );
    for a in &report.airtimes {
        time_plot = time_plot.with_span(start_s + a.start_s, start_s + a.end_s);
    }
    // the report's views (no file): travel and velocity over time, airtimes (orange) and
    // idle (grey, palette colour 8) shaded
    let mut travel_time = Plot::new(
        "Travel over time (airtimes orange, idle grey)",
        "time [s]",
        "travel [% of travel]",
    );
    let mut velocity_time = Plot::new(
        "Velocity over time (compression > 0; airtimes orange, idle grey)",
        "time [s]",
        "velocity [m/s]",
    );
    for (from, to, k) in idle_and_airtime_spans(report, start_s, fs) {
        travel_time = travel_time.with_colored_span(from, to, k);
        velocity_time = velocity_time.with_colored_span(from, to, k);
    }
    for (index, end) in ends.iter().enumerate() {
        let name = end.name;
        let Some(r) = report.suspensions.get(name) else {
            continue;
        };
        let (Some(th), Some(vh)) = (&r.travel_histogram, &r.velocity_histogram) else {
            continue;
        };
        let color = end_color(name, index);
        let full_mm = 1e3 * r.stroke_m;
        let pct = |x_m: f64| 100.0 * x_m / r.stroke_m;
        let lows = &th.edges[..th.edges.len().saturating_sub(1)];
        let highs = th.edges.get(1..).unwrap_or(&[]);
        out = out.table(
            format!("{name}_travel_histogram.csv"),
            Table::new()
                .column("bin_low_mm", lows.iter().map(|x| 1e3 * x).collect())
                .column("bin_high_mm", highs.iter().map(|x| 1e3 * x).collect())
                .column("bin_low_pct", lows.iter().map(|x| pct(*x)).collect())
                .column("bin_high_pct", highs.iter().map(|x| pct(*x)).collect())
                .column(
                    "time_share_pct",
                    th.share.iter().map(|s| 100.0 * s).collect(),
                ),
        );
        let bands = r.velocity_by_band.len();
        let band_label = |b: usize| {
            format!(
                "{:.0}-{:.0} %",
                100.0 * b as f64 / bands as f64,
                100.0 * (b + 1) as f64 / bands as f64
            )
        };
        let mut vt = Table::new()
            .column(
                "bin_low_m_s",
                vh.edges[..vh.edges.len().saturating_sub(1)].to_vec(),
            )
            .column("bin_high_m_s", vh.edges.get(1..).unwrap_or(&[]).to_vec())
            .column(
                "time_share_pct",
                vh.share.iter().map(|s| 100.0 * s).collect(),
            );
        for (b, shares) in r.velocity_by_band.iter().enumerate() {
            vt = vt.column(
                &format!(
                    "travel_{:.0}_{:.0}_pct",
                    100.0 * b as f64 / bands as f64,
                    100.0 * (b + 1) as f64 / bands as f64
                ),
                shares.iter().map(|s| 100.0 * s).collect(),
            );
        }
        out = out.table(format!("{name}_velocity_histogram.csv"), vt);
        let (grid, fvals): (Vec<f64>, Vec<f64>) = r.velocity_cdf.iter().copied().unzip();
        out = out.table(
            format!("{name}_velocity_cdf.csv"),
            Table::new()
                .column("velocity_m_s", grid)
                .column("cdf", fvals),
        );
        let strokes: Vec<_> = r.stroke_list.strokes().collect();
        out = out.table(
            format!("{name}_strokes.csv"),
            Table::new()
                .text_column(
                    "kind",
                    strokes
                        .iter()
                        .map(|s| match s.kind {
                            StrokeKind::Compression => "compression".to_string(),
                            _ => "rebound".to_string(),
                        })
                        .collect(),
                )
                .column(
                    "start_s",
                    strokes
                        .iter()
                        .map(|s| start_s + s.start as f64 / fs)
                        .collect(),
                )
                .column(
                    "end_s",
                    strokes
                        .iter()
                        .map(|s| start_s + s.end as f64 / fs)
                        .collect(),
                )
                .column(
                    "length_mm",
                    strokes.iter().map(|s| 1e3 * s.length_m).collect(),
                )
                .column(
                    "max_travel_pct",
                    strokes.iter().map(|s| pct(s.max_travel_m)).collect(),
                )
                .column(
                    "peak_velocity_m_s",
                    strokes.iter().map(|s| s.peak_velocity_m_s).collect(),
                )
                .column(
                    "bottom_outs",
                    strokes.iter().map(|s| f64::from(s.bottom_outs)).collect(),
                ),
        );
        // Travel histogram: bars in % of travel, statistics written on.
        let width = 100.0 / th.share.len().max(1) as f64;
        let bars: Vec<(f64, f64)> = th
            .centres
            .iter()
            .zip(&th.share)
            .map(|(c, s)| (pct(*c), 100.0 * s))
            .collect();
        travel_panels.push(
            Plot::new(
                &format!("{name}: travel histogram (riding samples)"),
                "travel [% of travel]",
                "time [%]",
            )
            .with_bars(Bars::new(name, bars, 0.9 * width).colored(color))
            .with_note(format!(
                "mean (dynamic sag) {:.1} mm = {:.1} %",
                r.mean_travel_mm, r.dynamic_sag_pct
            ))
            .with_note(format!(
                "max {:.1} mm = {:.1} % of {:.1} mm",
                r.max_travel_mm, r.max_travel_pct, full_mm
            ))
            .with_note(format!(
                "{} bottom-outs ({:.2} per min)",
                r.bottom_outs, r.bottom_outs_per_min
            )),
        );
        // Velocity histogram stacked by travel band, with the normal fit.
        let step = vh
            .edges
            .get(1)
            .zip(vh.edges.first())
            .map_or(0.1, |(a, b)| a - b);
        let mut vplot = Plot::new(
            &format!("{name}: velocity histogram by travel band"),
            "velocity [m/s] (compression > 0)",
            "time [%]",
        );
        let mut base = vec![0.0; vh.centres.len()];
        for (b, shares) in r.velocity_by_band.iter().enumerate() {
            let pts: Vec<(f64, f64)> = vh
                .centres
                .iter()
                .zip(shares)
                .map(|(c, s)| (*c, 100.0 * s))
                .collect();
            vplot = vplot.with_bars(
                Bars::new(&band_label(b), pts, 0.9 * step)
                    .on(base.clone())
                    .colored(2 + b),
            );
            for (acc, s) in base.iter_mut().zip(shares) {
                *acc += 100.0 * s;
            }
        }
        let [mu, sigma] = r.velocity_normal_m_s;
        if sigma > 0.0 {
            let (lo, hi) = (
                vh.edges.first().copied().unwrap_or(-1.0),
                vh.edges.last().copied().unwrap_or(1.0),
            );
            let pdf: Vec<(f64, f64)> = (0..=200)
                .map(|i| lo + (hi - lo) * i as f64 / 200.0)
                .map(|v| {
                    let z = (v - mu) / sigma;
                    let d = (-0.5 * z * z).exp() / (sigma * (std::f64::consts::TAU).sqrt());
                    (v, 100.0 * d * step)
                })
                .collect();
            vplot = vplot.with(Series::line("normal fit", pdf).colored(color));
        }
        velocity_panels.push(
            vplot
                .with_note(format!(
                    "avg / max compression {:.3} / {:.3} m/s",
                    r.avg_compression_m_s, r.max_compression_m_s
                ))
                .with_note(format!(
                    "avg / max rebound {:.3} / {:.3} m/s",
                    r.avg_rebound_m_s, r.max_rebound_m_s
                ))
                .with_note(format!(
                    "HSC {:.1} %  LSC {:.1} %  LSR {:.1} %  HSR {:.1} %",
                    100.0 * r.time_shares.high_speed_compression,
                    100.0 * r.time_shares.low_speed_compression,
                    100.0 * r.time_shares.low_speed_rebound,
                    100.0 * r.time_shares.high_speed_rebound
                )),
        );
        // Balance.
        for (plot, pts, t) in [
            (
                &mut comp_plot,
                &r.balance.compression,
                r.balance.compression_trend,
            ),
            (&mut reb_plot, &r.balance.rebound, r.balance.rebound_trend),
        ] {
            let mut p = std::mem::take(plot)
                .with(Series::points(name, thin(pts, BALANCE_POINTS)).colored(color));
            if let Some(t) = t {
                let line = (0..=20)
                    .map(|i| 5.0 * i as f64)
                    .map(|x| (x, t.intercept + t.slope * x))
                    .collect();
                p = p.with(Series::line(&format!("{name} trend"), line).colored(color));
            }
            *plot = p;
        }
        if let Some(sp) = &r.spectrum {
            let pts: Vec<(f64, f64)> = sp
                .frequency_hz
                .iter()
                .zip(&sp.psd_m2_hz)
                .map(|(f, p)| (*f, 1e6 * p))
                .collect();
            out = out.table(
                format!("{name}_spectrum.csv"),
                Table::new()
                    .column("frequency_hz", sp.frequency_hz.clone())
                    .column("psd_m2_hz", sp.psd_m2_hz.clone()),
            );
            spec_plot = spec_plot.with(Series::line(name, pts).colored(color));
        }
        // decimated as the samples are visited: the full series is never materialised
        let travel_env = envelope_uniform(
            end.travel.len(),
            start_s,
            fs,
            |i| pct(end.travel[i]),
            TIME_PLOT_POINTS,
        );
        let velocity_env = envelope_uniform(
            r.velocity.len(),
            start_s,
            fs,
            |i| r.velocity[i],
            TIME_PLOT_POINTS,
        );
        time_plot = time_plot.with(Series::line(name, travel_env.clone()).colored(color));
        velocity_time = velocity_time.with(Series::line(name, velocity_env).colored(color));
        travel_time = travel_time.with(Series::line(name, travel_env).colored(color));
        let [rebound, compression] = r.knee_velocities_m_s;
        cdf_plot = cdf_plot
            .with(Series::line(name, r.velocity_cdf.clone()).colored(color))
            .with(
                Series::points(
                    &format!("{name} knees"),
                    vec![(rebound, 0.25), (compression, 0.75)],
                )
                .colored(color),
            );
    }
    out.table(
        "airtime.csv",
        Table::new()
            .column(
                "start_s",
                report
                    .airtimes
                    .iter()
                    .map(|a| start_s + a.start_s)
                    .collect(),
            )
            .column(
                "end_s",
                report.airtimes.iter().map(|a| start_s + a.end_s).collect(),
            )
            .column(
                "duration_s",
                report.airtimes.iter().map(|a| a.duration_s()).collect(),
            ),
    )
    .figure("velocity_cdf.svg", cdf_plot)
    .figure(
        "travel_histogram.svg",
        Figure::Stack {
            panels: travel_panels,
            panel_height: 380,
        },
    )
    .figure(
        "velocity_histogram.svg",
        Figure::Stack {
            panels: velocity_panels,
            panel_height: 420,
        },
    )
    .figure(
        "balance.svg",
        Figure::Stack {
            panels: vec![comp_plot, reb_plot],
            panel_height: 400,
        },
    )
    .figure("travel.svg", time_plot)
    .figure("spectrum.svg", spec_plot)
    .view("travel over time", View::Chart(travel_time))
    .view("velocity over time", View::Chart(velocity_time))
}

/// `timeseries.csv` of `report` (every sample, the ends as [`artifacts`] orders them):
/// `time_s` (from `start_s`, at the decimals that write every sample time exactly),
/// `<name>_travel_mm` at 3 decimals and `<name>_velocity_m_s` at 5 (1 um and 10 um/s: far
/// below the resolution of a 12-bit angle sensor's travel), `idle` and `airtime` (0 or 1).
/// The text is that of a [`Table`] of [`Table::fixed_column`]s (a shorter column leaves its
/// cells empty), written row by row through a 128 KiB buffer into `out`, so that a one-hour
/// 1 kHz log (3.6 M rows, 157 MB) is never held in memory, as columns nor as text (issue 21,
/// "Speed"). For speed the cells are stored at a position kept in a register rather than
/// pushed onto a `Vec` (`table::CsvChunks`), the digits of a number computed in one
/// register, and the sample times counted as integers (`IntegerTimes`); the text is
/// byte for byte the same. The caller opens and owns the file.
pub fn write_timeseries_csv<W: std::io::Write>(
    report: &TunerReport,
    ends: &[EndTravel<'_>],
    sample_rate_hz: f64,
    start_s: f64,
    out: W,
) -> std::io::Result<()> {
    let fs = sample_rate_hz;
    let mut header = timeseries_columns(report, ends, fs, start_s)
        .iter()
        .map(|c| c.name.as_str())
        .collect::<Vec<_>>()
        .join(",");
    header.push('\n');
    let columns: Vec<(&[f64], &[f64])> = timeseries_ends(report, ends)
        .into_iter()
        .map(|(_, travel, velocity)| (travel, velocity))
        .collect();
    let (idle, air) = (&report.flags.idle, &report.flags.airtime);
    let n = ends.first().map_or(0, |e| e.travel.len());
    let rows = columns
        .iter()
        .map(|(t, v)| t.len().max(v.len()))
        .chain([n, idle.len(), air.len()])
        .max()
        .unwrap_or(0);
    let td = time_decimals(fs);
    let times = IntegerTimes::new(start_s, fs, td, rows);
    let mut csv = crate::table::CsvChunks::new(out);
    csv.bytes(header.as_bytes())?;
    let flag = |f: bool| if f { b'1' } else { b'0' };
    for i in 0..rows {
        if i < n {
            match &times {
                Some(t) => csv.decimal(t.at(i), td)?,
                None => csv.fixed(start_s + i as f64 / fs, td)?,
            }
        }
        for (travel, velocity) in &columns {
            csv.byte(b',')?;
            if let Some(x) = travel.get(i) {
                csv.fixed(1e3 * x, 3)?;
            }
            csv.byte(b',')?;
            if let Some(v) = velocity.get(i) {
                csv.fixed(*v, 5)?;
            }
        }
        csv.byte(b',')?;
        if let Some(&f) = idle.get(i) {
            csv.byte(flag(f))?;
        }
        csv.byte(b',')?;
        if let Some(&f) = air.get(i) {
            csv.byte(flag(f))?;
        }
        csv.byte(b'\n')?;
    }
    csv.finish()
}

/// The values of one column of the full-rate series.
#[derive(Debug, Clone, Copy)]
pub enum SeriesValues<'a> {
    /// Sample times `start_s + i / rate_hz`, `i` = 0 .. `len` \[s\].
    Times {
        /// Time of the first sample \[s\].
        start_s: f64,
        /// Sample rate \[Hz\].
        rate_hz: f64,
        /// Number of samples.
        len: usize,
    },
    /// `scale` times each of `values` (1e3: metres to the column's millimetres).
    Scaled {
        /// The samples in SI units.
        values: &'a [f64],
        /// Factor to the column's unit.
        scale: f64,
    },
    /// A flag per sample.
    Flags(&'a [bool]),
}

/// One column of the full-rate series: its name, unit and values.
#[derive(Debug, Clone)]
pub struct SeriesColumn<'a> {
    /// Column name (`time_s`, `<end>_travel_mm`, ...).
    pub name: String,
    /// Unit of the stored values (`s`, `mm`, `m/s`, `1` for a flag).
    pub unit: &'static str,
    /// The values.
    pub values: SeriesValues<'a>,
}

/// The columns of the full-rate series, in file order: `time_s` \[s\] from `start_s` at
/// `sample_rate_hz`, per end of [`timeseries_ends`] `<name>_travel_mm` \[mm\] and
/// `<name>_velocity_m_s` \[m/s\], then `idle` and `airtime`. One layout for
/// `timeseries.csv` ([`write_timeseries_csv`]) and the telemetry kind's
/// `timeseries.parquet`.
pub fn timeseries_columns<'a>(
    report: &'a TunerReport,
    ends: &[EndTravel<'a>],
    sample_rate_hz: f64,
    start_s: f64,
) -> Vec<SeriesColumn<'a>> {
    let n = ends.first().map_or(0, |e| e.travel.len());
    let mut columns = vec![SeriesColumn {
        name: "time_s".into(),
        unit: "s",
        values: SeriesValues::Times {
            start_s,
            rate_hz: sample_rate_hz,
            len: n,
        },
    }];
    for (name, travel, velocity) in timeseries_ends(report, ends) {
        columns.push(SeriesColumn {
            name: format!("{name}_travel_mm"),
            unit: "mm",
            values: SeriesValues::Scaled {
                values: travel,
                scale: 1e3,
            },
        });
        columns.push(SeriesColumn {
            name: format!("{name}_velocity_m_s"),
            unit: "m/s",
            values: SeriesValues::Scaled {
                values: velocity,
                scale: 1.0,
            },
        });
    }
    for (name, flags) in [
        ("idle", &report.flags.idle),
        ("airtime", &report.flags.airtime),
    ] {
        columns.push(SeriesColumn {
            name: name.into(),
            unit: "1",
            values: SeriesValues::Flags(flags),
        });
    }
    columns
}

/// The ends of the full-rate series (`timeseries.csv`, and the telemetry kind's
/// `timeseries.parquet` with the same columns): those of `ends` that `report` analysed
/// (with travel and velocity histograms), in the order of `ends`, each as (name, travel
/// \[m\], velocity \[m/s\]). The series' columns are then `time_s`, per end
/// `<name>_travel_mm` and `<name>_velocity_m_s`, then `idle` and `airtime`.
pub fn timeseries_ends<'a>(
    report: &'a TunerReport,
    ends: &[EndTravel<'a>],
) -> Vec<(&'a str, &'a [f64], &'a [f64])> {
    ends.iter()
        .filter_map(|end| {
            let r = report.suspensions.get(end.name)?;
            (r.travel_histogram.is_some() && r.velocity_histogram.is_some()).then_some((
                end.name,
                end.travel,
                r.velocity.as_slice(),
            ))
        })
        .collect()
}

/// The sample times of `timeseries.csv` as integers of $10^{-d}$ s: sample $i$ at
/// $s_0 + i q$ with $q = 10^d / f_s$ and $s_0 = 10^d t_0$, both integers - the numbers that
/// [`crate::table::push_fixed`] rounds `start_s + i as f64 / fs` to, without the division
/// and the rounding per row (issue 21, "Speed"). `None` (the caller then formats each time)
/// when $q$ is not exactly an integer in `f64`, $10^d t_0$ is more than $10^{-3}$ from one,
/// or the last time exceeds $2^{40}$ units: below that bound the float time's error, a few
/// ulp of at most $2^{40}$, i.e. $< 10^{-3}$ units, is far from the half unit that could
/// change the rounding (test `integer_times_are_the_rounded_float_times`).
struct IntegerTimes {
    first: u64,
    step: u64,
}

impl IntegerTimes {
    fn new(start_s: f64, fs: f64, d: usize, rows: usize) -> Option<Self> {
        let p = 10f64.powi(i32::try_from(d).ok()?);
        let q = p / fs;
        let s = start_s * p;
        let (qi, si) = (q.round(), s.round());
        let last = si + qi * rows as f64;
        // q exact (its drift over the rows then below 2^40 * 2^-53 units), the start
        // within 1e-3 units of an integer: with the float times' own error (a few ulp of
        // 2^40, ~1e-3 units) far from the half unit that changes a rounding
        (qi >= 1.0 && si >= 0.0 && q == qi && (s - si).abs() <= 1e-3 && last < (1u64 << 40) as f64)
            .then_some(Self {
                first: si as u64,
                step: qi as u64,
            })
    }

    fn at(&self, i: usize) -> u64 {
        self.first + self.step * i as u64
    }
}

/// Decimals that write every sample time of a log at `fs` \[Hz\] exactly: the fewest $d \le
/// 9$ with $10^d / f_s$ an integer (1000 Hz: 3, 1600 Hz: 6, 0.000625 s), 9 (ns) otherwise.
fn time_decimals(fs: f64) -> usize {
    (0..=9usize)
        .find(|&d| {
            let q = 10f64.powi(d as i32) / fs;
            q >= 1.0 && (q - q.round()).abs() < 1e-9 * q
        })
        .unwrap_or(9)
}

/// The idle runs (palette colour 8) and the airtimes (colour 3) of a report as time spans
/// \[s\] from `start_s`.
fn idle_and_airtime_spans(report: &TunerReport, start_s: f64, fs: f64) -> Vec<(f64, f64, usize)> {
    let mut out = Vec::new();
    let mut from: Option<usize> = None;
    let idle = &report.flags.idle;
    for (i, &f) in idle.iter().chain(std::iter::once(&false)).enumerate() {
        match (f, from) {
            (true, None) => from = Some(i),
            (false, Some(a)) => {
                out.push((start_s + a as f64 / fs, start_s + i as f64 / fs, 8));
                from = None;
            }
            _ => {}
        }
    }
    out.extend(
        report
            .airtimes
            .iter()
            .map(|a| (start_s + a.start_s, start_s + a.end_s, 3)),
    );
    out
}

/// The leverage ratio against rear wheel travel (the table the rear wheel travel was
/// computed with).
pub fn leverage_plot(wheel_m: &[f64], ratio: &[f64]) -> Plot {
    Plot::new(
        "Leverage ratio (rear wheel travel from shock travel)",
        "rear wheel travel [mm]",
        "leverage ratio dw/dx_s [-]",
    )
    .with(
        Series::line(
            "leverage ratio",
            wheel_m
                .iter()
                .zip(ratio)
                .map(|(w, r)| (1e3 * w, *r))
                .collect(),
        )
        .colored(1),
    )
}

/// Figures comparing several logs' reports (`files = [...]`): `comparison_travel_histogram.svg`
/// (one panel per end, the travel histograms of every log overlaid, % of travel) and
/// `comparison_balance.svg` (the compression and rebound balance trend lines of every log
/// and end). Colours by log (palette position); dashes are not available, so ends are told
/// apart by panel (histogram) or label (balance).
pub fn comparison_figures(reports: &[(&str, &TunerReport)], ends: &[&str]) -> Artifacts {
    let mut hist_panels = Vec::new();
    for end in ends {
        let mut p = Plot::new(
            &format!("{end}: travel histograms compared"),
            "travel [% of travel]",
            "time [%]",
        );
        for (k, (label, r)) in reports.iter().enumerate() {
            if let Some(th) = r
                .suspensions
                .get(*end)
                .and_then(|s| s.travel_histogram.as_ref().map(|h| (h, s.stroke_m)))
            {
                let (h, full) = th;
                let pts = h
                    .centres
                    .iter()
                    .zip(&h.share)
                    .map(|(c, s)| (100.0 * c / full, 100.0 * s))
                    .collect();
                p = p.with(Series::line(label, pts).colored(k));
            }
        }
        hist_panels.push(p);
    }
    let mut comp = Plot::new(
        "Balance trend lines compared: compression",
        "largest travel of the stroke [% of travel]",
        "peak velocity [m/s]",
    );
    let mut reb = Plot::new(
        "Balance trend lines compared: rebound",
        "largest travel of the stroke [% of travel]",
        "peak velocity [m/s] (rebound < 0)",
    );
    let line = |t: metrics::tuning::Trend| -> Vec<(f64, f64)> {
        (0..=20)
            .map(|i| 5.0 * i as f64)
            .map(|x| (x, t.intercept + t.slope * x))
            .collect()
    };
    for (k, (label, r)) in reports.iter().enumerate() {
        for end in ends {
            if let Some(s) = r.suspensions.get(*end) {
                if let Some(t) = s.balance.compression_trend {
                    comp = comp.with(Series::line(&format!("{label} {end}"), line(t)).colored(k));
                }
                if let Some(t) = s.balance.rebound_trend {
                    reb = reb.with(Series::line(&format!("{label} {end}"), line(t)).colored(k));
                }
            }
        }
    }
    Artifacts::new()
        .figure(
            "comparison_travel_histogram.svg",
            Figure::Stack {
                panels: hist_panels,
                panel_height: 380,
            },
        )
        .figure(
            "comparison_balance.svg",
            Figure::Stack {
                panels: vec![comp, reb],
                panel_height: 400,
            },
        )
}

#[cfg(test)]
mod tests {
    /// The integer sample times give the text of the float times formatted one by one:
    /// rates with exact and inexact periods, offsets into the log, long logs.
    #[test]
    fn integer_times_are_the_rounded_float_times() {
        let rates = [
            1000.0,
            1600.0,
            500.0,
            200.0,
            100.0,
            8.0,
            1.0,
            3.0,
            3200.0,
            20_000.0,
            1_000.000_000_1,
        ];
        let starts = [
            (0usize, 0.0),
            (1, 0.0),
            (7, 3e-10),
            (12_345, -2e-10),
            (3_600_000, 0.0),
        ];
        for fs in rates {
            let d = super::time_decimals(fs);
            for (first, off) in starts {
                let start_s = first as f64 / fs + off;
                let rows = 123_456_790;
                let Some(t) = super::IntegerTimes::new(start_s, fs, d, rows) else {
                    // on the sample grid, at a rate with an exact period: always counted
                    assert!(d == 9 || fs.fract() != 0.0 || off != 0.0, "{fs} Hz");
                    continue;
                };
                let check = |i: usize| {
                    let (mut a, mut b) = (Vec::new(), Vec::new());
                    crate::table::push_fixed(&mut a, start_s + i as f64 / fs, d);
                    crate::table::push_decimal(&mut b, t.at(i), d, false);
                    assert_eq!(a, b, "{fs} Hz, first {first}, row {i}");
                };
                (0..50_000).for_each(check);
                [1_000_003, 10_000_000, 123_456_789]
                    .into_iter()
                    .for_each(check);
            }
        }
    }

    #[test]
    fn sample_times_are_written_exactly() {
        assert_eq!(super::time_decimals(1000.0), 3);
        assert_eq!(super::time_decimals(1600.0), 6);
        assert_eq!(super::time_decimals(1.0), 0);
        assert_eq!(super::time_decimals(3.0), 9);
    }
}
