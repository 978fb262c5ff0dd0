//! Logs as CSV: a header row, one row per sample, and a column map saying which column is
//! which channel.
//!
//! # Reading
//!
//! A [`CsvConfig`] (a serde struct, so it sits in an experiment's TOML) maps each log channel
//! to a CSV column with a unit and a scale: channel value = cell $\times$ `scale`, for
//! example a column in millimetres read into a channel in metres with `scale = 0.001`. A
//! column is found by its exact header text or by the header's name before a ` [unit]`
//! suffix. With no channels listed, every column but the time column becomes a channel,
//! named and unit-ed from its `name [unit]` header.
//!
//! The time base is either a given sample rate, or a time column (in seconds times
//! `time_scale`) from which the rate is estimated: the least-squares slope $\hat T$ of $t_i$
//! against $i$ gives $1/\hat T$, and the rate with the fewest significant digits (1 to 15)
//! within two standard errors of it (and at least $10^{-12}$ relative) is taken, so a
//! logger's nominal 1600 Hz comes back as exactly 1600 rather than 1599.9999999999998, and a
//! jittery 100 Hz logger as 100 Hz. Every time must
//! lie within half a period of the uniform grid from the first row (a jittery logger passes, a
//! gap or a restart does not), must increase, and must start at $t_0 \ge 0$; the log's start
//! time is $t_0$.
//!
//! Every fault is an [`Error::Table`] naming the line (the header is line 1), the column and
//! the byte offset of the row: a missing column, an empty cell, a cell that is not a
//! number, NaN or an infinity, a row with a different number of fields, a time off the grid.
//!
//! # Writing
//!
//! [`write_csv`] writes `time \[s\]` and then each channel as `name [unit]` (or `name` when
//! the unit is empty), with every number as the shortest decimal that reads back to the same
//! `f64` (Rust's `{:?}` formatting). Reading that file with [`CsvConfig::default`] gives
//! back the channels, units and samples bit for bit, and the sample rate exactly when it has
//! at most 15 significant digits; CSV carries neither the start time (the time column
//! starts at 0) nor the metadata: MCAP is the archive format.
//!
//! ```
//! use telemetry::{Channel, Log, csv_log::{self, CsvConfig}};
//! let text = "t,fork (mm)\n0.000,12.5\n0.001,13.0\n0.002,13.5\n";
//! let cfg: CsvConfig = toml::from_str(r#"
//!     time_column = "t"
//!     [[channels]]
//!     name = "fork_travel"
//!     column = "fork (mm)"
//!     unit = "m"
//!     scale = 0.001
//! "#).unwrap();
//! let log = csv_log::read_csv_bytes(text.as_bytes(), &cfg)?;
//! assert_eq!(log.sample_rate_hz(), 1000.0);
//! let fork = log.samples("fork_travel")?; // 12.5 mm, 13 mm, 13.5 mm in metres
//! assert!((fork[1] - 0.013).abs() < 1e-15); // 13 * 0.001 rounds to 0.013000000000000001
//! # Ok::<(), telemetry::Error>(())
//! ```

use std::fmt::Write as _;
use std::io::{Read, Write};
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::atomic::write_atomic;
use crate::error::{Error, Result};
use crate::log::{Channel, Log, check_rate, nominal_rate};

const FORMAT: &str = "CSV";
/// Header of the time column that [`write_csv`] writes and [`CsvConfig::default`] reads.
pub const TIME_HEADER: &str = "time [s]";

fn one() -> f64 {
    1.0
}

fn comma() -> char {
    ','
}

/// One log channel read from a CSV column.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsvChannel {
    /// Log channel name.
    pub name: String,
    /// CSV column: its header text, or the header's name before a ` [unit]` suffix.
    pub column: String,
    /// Unit of the channel after scaling (default `""`).
    #[serde(default)]
    pub unit: String,
    /// Factor from the cell to the channel's unit (default 1).
    #[serde(default = "one")]
    pub scale: f64,
}

/// How to read a CSV log: delimiter, time base and the column map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsvConfig {
    /// Field delimiter, one ASCII character (default `,`).
    #[serde(default = "comma")]
    pub delimiter: char,
    /// Time column (seconds times `time_scale`). Default: `time \[s\]` unless
    /// `sample_rate_hz` is given; giving both is an error.
    #[serde(default)]
    pub time_column: Option<String>,
    /// Seconds per unit of the time column (default 1; 0.001 for milliseconds).
    #[serde(default = "one")]
    pub time_scale: f64,
    /// Sample rate \[Hz\] of a file without a time column (default: none).
    #[serde(default)]
    pub sample_rate_hz: Option<f64>,
    /// The channels to read (default: every column but the time column).
    #[serde(default)]
    pub channels: Vec<CsvChannel>,
}

impl Default for CsvConfig {
    /// The layout [`write_csv`] writes: `,`, a `time \[s\]` column, every other column a channel.
    fn default() -> Self {
        Self {
            delimiter: ',',
            time_column: None,
            time_scale: 1.0,
            sample_rate_hz: None,
            channels: Vec::new(),
        }
    }
}

enum TimeBase {
    Column(String, f64),
    Rate(f64),
}

impl CsvConfig {
    /// Checks the config: an ASCII delimiter, one time base, finite non-zero scales, unique
    /// channel names.
    pub fn check(&self) -> Result<()> {
        self.time_base().map(|_| ())?;
        if !self.delimiter.is_ascii() || self.delimiter == '"' || self.delimiter == '\n' {
            return Err(Error::InvalidConfig(format!(
                "CSV delimiter {:?} must be one ASCII character other than a quote or newline",
                self.delimiter
            )));
        }
        for (i, c) in self.channels.iter().enumerate() {
            if !(c.scale.is_finite() && c.scale != 0.0) {
                return Err(Error::InvalidConfig(format!(
                    "CSV channel {:?}: scale {} must be finite and non-zero",
                    c.name, c.scale
                )));
            }
            if self.channels[..i].iter().any(|d| d.name == c.name) {
                return Err(Error::InvalidConfig(format!(
                    "CSV channel {:?} is mapped twice",
                    c.name
                )));
            }
        }
        Ok(())
    }

    fn time_base(&self) -> Result<TimeBase> {
        match (&self.time_column, self.sample_rate_hz) {
            (Some(_), Some(_)) => Err(Error::InvalidConfig(
                "CSV: give either time_column or sample_rate_hz, not both".into(),
            )),
            (None, Some(r)) => {
                check_rate(r)?;
                Ok(TimeBase::Rate(r))
            }
            (col, None) => {
                let s = self.time_scale;
                if !(s.is_finite() && s > 0.0) {
                    return Err(Error::InvalidParameter {
                        name: "time_scale",
                        value: s,
                        reason: "must be finite and > 0",
                    });
                }
                Ok(TimeBase::Column(
                    col.clone().unwrap_or_else(|| TIME_HEADER.to_string()),
                    s,
                ))
            }
        }
    }
}

/// Splits a header `name [unit]` into its parts; a header without the suffix has no unit.
fn split_header(h: &str) -> (&str, &str) {
    if let Some(rest) = h.strip_suffix(']')
        && let Some((name, unit)) = rest.rsplit_once(" [")
    {
        return (name.trim_end(), unit);
    }
    (h, "")
}

fn find_column(headers: &[String], column: &str) -> Option<usize> {
    headers
        .iter()
        .position(|h| h == column)
        .or_else(|| headers.iter().position(|h| split_header(h).0 == column))
}

fn table_err(line: u64, column: Option<&str>, offset: u64, reason: impl Into<String>) -> Error {
    Error::Table {
        file: None,
        format: FORMAT,
        line,
        column: column.map(str::to_string),
        offset,
        reason: reason.into(),
    }
}

fn csv_err(e: csv::Error) -> Error {
    let (line, offset) = e.position().map_or((0, 0), |p| (p.line(), p.byte()));
    match e.into_kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => table_err(
            line,
            None,
            offset,
            format!("the row has {len} fields, the header {expected_len}"),
        ),
        csv::ErrorKind::Io(err) => Error::io(Path::new("<reader>"), err),
        other => table_err(line, None, offset, format!("{other:?}")),
    }
}

/// Reads a CSV log from a reader (see the module docs).
pub fn read_csv<R: Read>(reader: R, config: &CsvConfig) -> Result<Log> {
    config.check()?;
    let time_base = config.time_base()?;
    let mut rdr = csv::ReaderBuilder::new()
        .delimiter(config.delimiter as u8)
        .has_headers(true)
        .trim(csv::Trim::All)
        .flexible(false)
        .from_reader(reader);
    let headers: Vec<String> = rdr
        .byte_headers()
        .map_err(csv_err)?
        .iter()
        .enumerate()
        .map(|(j, h)| {
            String::from_utf8(h.to_vec())
                .map_err(|_| table_err(1, None, 0, format!("header field {j} is not UTF-8")))
        })
        .collect::<Result<_>>()?;
    let missing = |col: &str| {
        table_err(
            1,
            Some(col),
            0,
            format!("no such column; the header has: {}", headers.join(", ")),
        )
    };
    let time_col = match &time_base {
        TimeBase::Column(c, _) => Some(find_column(&headers, c).ok_or_else(|| missing(c))?),
        TimeBase::Rate(_) => None,
    };
    // (column index, channel name, unit, scale)
    let mut map: Vec<(usize, String, String, f64)> = Vec::new();
    if config.channels.is_empty() {
        for (j, h) in headers.iter().enumerate() {
            if Some(j) != time_col {
                let (name, unit) = split_header(h);
                map.push((j, name.to_string(), unit.to_string(), 1.0));
            }
        }
        if map.is_empty() {
            return Err(table_err(
                1,
                None,
                0,
                "no data column besides the time column",
            ));
        }
    } else {
        for c in &config.channels {
            let j = find_column(&headers, &c.column).ok_or_else(|| missing(&c.column))?;
            map.push((j, c.name.clone(), c.unit.clone(), c.scale));
        }
    }
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); map.len()];
    let mut times: Vec<f64> = Vec::new();
    let mut row_pos: Vec<(u64, u64)> = Vec::new();
    let mut record = csv::ByteRecord::new();
    let cell = |record: &csv::ByteRecord, j: usize, line: u64, offset: u64| -> Result<f64> {
        let col = Some(headers[j].as_str());
        let raw = record.get(j).unwrap_or(b"");
        let s = std::str::from_utf8(raw)
            .map_err(|_| table_err(line, col, offset, "the cell is not UTF-8"))?;
        if s.is_empty() {
            return Err(table_err(line, col, offset, "empty cell"));
        }
        let v: f64 = s
            .parse()
            .map_err(|_| table_err(line, col, offset, format!("not a number: {s:?}")))?;
        if !v.is_finite() {
            return Err(table_err(
                line,
                col,
                offset,
                format!("non-finite value {s:?}"),
            ));
        }
        Ok(v)
    };
    while rdr.read_byte_record(&mut record).map_err(csv_err)? {
        let pos = record.position().map_or((0, 0), |p| (p.line(), p.byte()));
        let (line, offset) = pos;
        for (k, (j, _, _, scale)) in map.iter().enumerate() {
            let v = cell(&record, *j, line, offset)? * scale;
            if !v.is_finite() {
                return Err(table_err(
                    line,
                    Some(&headers[*j]),
                    offset,
                    format!("value times scale {scale} overflows"),
                ));
            }
            columns[k].push(v);
        }
        if let (Some(tj), TimeBase::Column(_, scale)) = (time_col, &time_base) {
            times.push(cell(&record, tj, line, offset)? * scale);
            row_pos.push(pos);
        }
    }
    let (rate, start_ns) = match (&time_base, time_col) {
        (TimeBase::Rate(r), _) => (*r, 0),
        (TimeBase::Column(..), Some(tj)) => time_grid(&times, &row_pos, &headers[tj])?,
        (TimeBase::Column(c, _), None) => return Err(missing(c)),
    };
    let channels = map
        .into_iter()
        .zip(columns)
        .map(|((_, name, unit, _), samples)| Channel::new(name, unit, samples))
        .collect();
    Log::new(rate, start_ns, channels)
}

/// Rate and start time \[ns\] from a time column \[s\]; see the module docs.
fn time_grid(times: &[f64], pos: &[(u64, u64)], col: &str) -> Result<(f64, u64)> {
    let n = times.len();
    let at = |i: usize, reason: String| table_err(pos[i].0, Some(col), pos[i].1, reason);
    if n < 2 {
        let (line, offset) = pos.first().copied().unwrap_or((1, 0));
        return Err(table_err(
            line,
            Some(col),
            offset,
            format!("{n} rows: at least two are needed to infer the sample rate"),
        ));
    }
    for i in 1..n {
        if times[i] <= times[i - 1] {
            return Err(at(
                i,
                format!(
                    "time {} s does not increase (previous {} s)",
                    times[i],
                    times[i - 1]
                ),
            ));
        }
    }
    let t0 = times[0];
    if t0 < 0.0 {
        return Err(at(0, format!("negative start time {t0} s")));
    }
    // A gap first, against the median step (issue 15: fitting the rate across a gap at row
    // 5002 shifted the grid so that the error named row 92): a step beyond 1.5 median
    // steps is a gap or a dropout, named at its row. Jitter of a logger's clock stays far
    // below half a period.
    let mut steps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    if !steps.is_empty() {
        let mid = steps.len() / 2;
        let (_, &mut median, _) = steps.select_nth_unstable_by(mid, f64::total_cmp);
        for (i, w) in times.windows(2).enumerate() {
            let step = w[1] - w[0];
            if step > 1.5 * median {
                return Err(at(
                    i + 1,
                    format!(
                        "time {} s follows {} s: a gap of {step:.6} s, {:.1} times the median                          step {median:.6} s (a dropout or a restart; cut the log there)",
                        w[1],
                        w[0],
                        step / median
                    ),
                ));
            }
        }
    }
    let rel: Vec<f64> = times.iter().map(|t| t - t0).collect();
    let rate = nominal_rate(&rel).ok_or_else(|| {
        at(
            n - 1,
            "cannot infer a sample rate from the time column".into(),
        )
    })?;
    check_rate(rate)?;
    let half = 0.5 / rate;
    for (i, t) in times.iter().enumerate() {
        let dev = t - t0 - i as f64 / rate;
        if dev.abs() > half {
            return Err(at(
                i,
                format!(
                    "time {t} s is {dev:+.3e} s off the uniform grid of {rate} Hz (more than \
                     half a period: a gap or a restart)"
                ),
            ));
        }
    }
    let start = (t0 * 1e9).round();
    if start >= u64::MAX as f64 {
        return Err(at(0, format!("start time {t0} s is out of range")));
    }
    Ok((rate, start as u64))
}

/// Reads a CSV log held in memory.
pub fn read_csv_bytes(bytes: &[u8], config: &CsvConfig) -> Result<Log> {
    read_csv(bytes, config)
}

/// Reads the CSV log at `path`; errors name the file.
pub fn read_csv_file(path: &Path, config: &CsvConfig) -> Result<Log> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    read_csv(std::io::BufReader::new(file), config).map_err(|e| match e {
        Error::Io { source, .. } => Error::io(path, source),
        other => other.in_file(path),
    })
}

/// Writes `log` as CSV (see the module docs).
pub fn write_csv<W: Write>(log: &Log, writer: W) -> Result<()> {
    let io = |e: csv::Error| match e.into_kind() {
        csv::ErrorKind::Io(err) => Error::io(Path::new("<writer>"), err),
        other => Error::InvalidLog(format!("CSV writer: {other:?}")),
    };
    let mut w = csv::WriterBuilder::new().from_writer(writer);
    w.write_field(TIME_HEADER).map_err(io)?;
    for c in log.channels() {
        if c.unit.is_empty() {
            w.write_field(&c.name).map_err(io)?;
        } else {
            w.write_field(format!("{} [{}]", c.name, c.unit))
                .map_err(io)?;
        }
    }
    w.write_record(None::<&[u8]>).map_err(io)?;
    let mut buf = String::with_capacity(32);
    for i in 0..log.len() {
        buf.clear();
        let _ = write!(buf, "{:?}", log.time_s(i));
        w.write_field(&buf).map_err(io)?;
        for c in log.channels() {
            buf.clear();
            let _ = write!(buf, "{:?}", c.samples[i]);
            w.write_field(&buf).map_err(io)?;
        }
        w.write_record(None::<&[u8]>).map_err(io)?;
    }
    w.flush().map_err(|e| Error::io(Path::new("<writer>"), e))?;
    Ok(())
}

/// Writes `log` as a CSV file at `path`, atomically (temporary file, then rename).
pub fn write_csv_file(log: &Log, path: &Path) -> Result<()> {
    write_atomic(path, |w| {
        write_csv(log, w).map_err(|e| match e {
            Error::Io { source, .. } => Error::io(path, source),
            other => other,
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn cfg(toml_text: &str) -> CsvConfig {
        toml::from_str(toml_text).unwrap()
    }

    #[test]
    fn header_splitting() {
        assert_eq!(split_header("fork [m]"), ("fork", "m"));
        assert_eq!(split_header("a_z [m/s^2]"), ("a_z", "m/s^2"));
        assert_eq!(split_header("fork"), ("fork", ""));
        assert_eq!(split_header("x[1]"), ("x[1]", ""));
    }

    #[test]
    fn round_trip_is_bit_exact_with_exact_rate() {
        let n = 400;
        let log = Log::new(
            1600.0,
            0,
            vec![
                Channel::new("a", "m", (0..n).map(|i| (i as f64 * 0.1).sin()).collect()),
                Channel::new(
                    "b, odd \"name\"",
                    "",
                    (0..n).map(|i| 1e-300 * i as f64).collect(),
                ),
                Channel::new(
                    "c",
                    "N",
                    (0..n).map(|i| -1e300 / (i as f64 + 1.0)).collect(),
                ),
            ],
        )
        .unwrap();
        let mut bytes = Vec::new();
        write_csv(&log, &mut bytes).unwrap();
        let back = read_csv_bytes(&bytes, &CsvConfig::default()).unwrap();
        assert_eq!(back, log);
        assert_eq!(back.sample_rate_hz().to_bits(), 1600f64.to_bits());
    }

    #[test]
    fn column_map_scale_and_units() {
        let text = "ms;Fork [mm];Shock [mm];junk\n0;10;1;a\n2;20;2;b\n4;30;3;c\n";
        let c = cfg(r#"
            delimiter = ";"
            time_column = "ms"
            time_scale = 0.001
            [[channels]]
            name = "shock_travel"
            column = "Shock"
            unit = "m"
            scale = 0.001
            [[channels]]
            name = "fork_travel"
            column = "Fork [mm]"
            unit = "m"
            scale = 0.001
        "#);
        let log = read_csv_bytes(text.as_bytes(), &c).unwrap();
        assert_eq!(log.sample_rate_hz(), 500.0);
        assert_eq!(log.channels()[0].name, "shock_travel");
        assert_eq!(log.samples("fork_travel").unwrap(), &[0.01, 0.02, 0.03]);
        assert_eq!(log.channels()[1].unit, "m");
    }

    #[test]
    fn given_rate_without_time_column() {
        let c = cfg("sample_rate_hz = 1000.0");
        let log = read_csv_bytes(b"x [g]\n1\n2\n", &c).unwrap();
        assert_eq!(log.sample_rate_hz(), 1000.0);
        assert_eq!(log.channels()[0].unit, "g");
        assert_eq!(log.start_time_ns(), 0);
    }

    #[test]
    fn missing_column_names_it() {
        let c = cfg(r#"
            [[channels]]
            name = "fork"
            column = "Fork"
        "#);
        let e = read_csv_bytes(b"time [s],Shock\n0,1\n", &c).unwrap_err();
        assert!(
            matches!(&e, Error::Table { line: 1, column: Some(c), .. } if c == "Fork"),
            "{e}"
        );
        assert!(e.to_string().contains("time [s], Shock"), "{e}");
        let e = read_csv_bytes(b"t,x\n0,1\n", &CsvConfig::default()).unwrap_err();
        assert!(e.to_string().contains("\"time [s]\""), "{e}");
    }

    #[test]
    fn nan_non_number_and_empty_cells_name_row_and_column() {
        let cases: [(&[u8], u64, &str, &str); 5] = [
            (b"time [s],fork\n0,1\n0.001,NaN\n", 3, "fork", "non-finite"),
            (
                b"time [s],fork\n0,1\n0.001,2\n0.002,abc\n",
                4,
                "fork",
                "not a number: \"abc\"",
            ),
            (b"time [s],fork\n0,1\n0.001,inf\n", 3, "fork", "non-finite"),
            (b"time [s],fork\n0,1\n0.001,\n", 3, "fork", "empty cell"),
            (b"time [s],fork\n0,1\nx,2\n", 3, "time [s]", "not a number"),
        ];
        for (text, line, col, what) in cases {
            let e = read_csv_bytes(text, &CsvConfig::default()).unwrap_err();
            match &e {
                Error::Table {
                    line: l,
                    column: Some(c),
                    ..
                } => {
                    assert_eq!((*l, c.as_str()), (line, col), "{e}");
                    assert!(e.to_string().contains(what), "{e}");
                }
                _ => panic!("{e}"),
            }
        }
    }

    #[test]
    fn byte_offset_points_at_the_row() {
        let text = b"time [s],fork\n0,1\n0.001,oops\n";
        let e = read_csv_bytes(text, &CsvConfig::default()).unwrap_err();
        assert_eq!(e.offset(), Some(18)); // "time [s],fork\n" (14) + "0,1\n" (4)
    }

    #[test]
    fn ragged_row_is_an_error_with_its_line() {
        let e = read_csv_bytes(b"time [s],a,b\n0,1,2\n0.1,1\n", &CsvConfig::default()).unwrap_err();
        assert!(matches!(e, Error::Table { line: 3, .. }), "{e}");
    }

    #[test]
    fn time_faults() {
        let d = CsvConfig::default();
        // Not increasing.
        let e = read_csv_bytes(b"time [s],a\n0,1\n0.1,1\n0.1,1\n", &d).unwrap_err();
        assert!(matches!(e, Error::Table { line: 4, .. }), "{e}");
        // A gap of two periods.
        let e = read_csv_bytes(b"time [s],a\n0,1\n0.1,1\n0.2,1\n0.5,1\n0.6,1\n", &d).unwrap_err();
        assert!(e.to_string().contains("a gap of"), "{e}");
        assert!(matches!(e, Error::Table { line: 5, .. }), "{e}");
        // issue 15: a gap at data row 5000 of a 100 Hz log is named at its line (5002 with
        // the header), not where a rate fitted across it first leaves the grid
        let mut text = String::from("time [s],a\n");
        for i in 0..10_000 {
            let t = i as f64 * 0.01 + if i >= 5000 { 0.05 } else { 0.0 };
            text.push_str(&format!("{t},{i}\n"));
        }
        let e = read_csv_bytes(text.as_bytes(), &d).unwrap_err();
        assert!(matches!(e, Error::Table { line: 5002, .. }), "{e}");
        // One row only.
        let e = read_csv_bytes(b"time [s],a\n0,1\n", &d).unwrap_err();
        assert!(e.to_string().contains("at least two"), "{e}");
        // Negative start.
        let e = read_csv_bytes(b"time [s],a\n-0.1,1\n0,1\n", &d).unwrap_err();
        assert!(e.to_string().contains("negative start"), "{e}");
    }

    #[test]
    fn jittered_times_give_the_nominal_rate_and_start() {
        // 100 Hz logger with +-1 ms jitter, starting at t = 12.5 s.
        let mut text = String::from("time [s],a\n");
        for i in 0..200 {
            let jitter = [0.0, 0.001, -0.001, 0.0005][i % 4];
            text.push_str(&format!("{},{}\n", 12.5 + i as f64 * 0.01 + jitter, i));
        }
        let log = read_csv_bytes(text.as_bytes(), &CsvConfig::default()).unwrap();
        assert_eq!(log.sample_rate_hz(), 100.0);
        assert_eq!(log.start_time_ns(), 12_500_000_000);
    }

    #[test]
    fn config_checks() {
        assert!(
            cfg("time_column = \"t\"\nsample_rate_hz = 10.0")
                .check()
                .is_err()
        );
        assert!(cfg("sample_rate_hz = 0.0").check().is_err());
        assert!(cfg("time_scale = -1.0").check().is_err());
        assert!(cfg("delimiter = \"é\"").check().is_err());
        let dup = r#"
            [[channels]]
            name = "a"
            column = "x"
            [[channels]]
            name = "a"
            column = "y"
        "#;
        assert!(cfg(dup).check().is_err());
        assert!(
            cfg("[[channels]]\nname = \"a\"\ncolumn = \"x\"\nscale = 0.0")
                .check()
                .is_err()
        );
        assert!(toml::from_str::<CsvConfig>("bogus = 1").is_err());
        assert!(
            toml::from_str::<CsvConfig>(
                "[[channels]]\nname = \"a\"\ncolumn = \"x\"\nunits = \"m\""
            )
            .is_err()
        );
    }

    proptest! {
        #[test]
        fn round_trip_any_finite_values(
            values in proptest::collection::vec(proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO, 2..60),
            rate in prop_oneof![Just(1000.0), Just(1600.0), Just(200.0), 1.0f64..5000.0],
        ) {
            let log = Log::new(rate, 0, vec![Channel::new("v", "m", values)]).unwrap();
            let mut bytes = Vec::new();
            write_csv(&log, &mut bytes).unwrap();
            let back = read_csv_bytes(&bytes, &CsvConfig::default()).unwrap();
            prop_assert_eq!(&back.channels()[0], &log.channels()[0]);
            // Rates with at most 15 significant digits come back exactly; others within
            // 1e-12 relative (the least-squares estimate from rounded times).
            prop_assert!((back.sample_rate_hz() / rate - 1.0).abs() < 1e-12);
        }
    }
}
