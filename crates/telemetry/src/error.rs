//! The error type of `telemetry`: which file, where in it, and what was wrong.
//!
//! Parsers of in-memory bytes report `file: None`; the path-based entry points fill in the
//! path ([`Error::in_file`]), so a message reads
//! `logs/00642.SST: byte 16: ...` or `run.csv: line 17, column "fork" (byte 402): ...`.

use std::fmt;
use std::path::{Path, PathBuf};

/// Errors of `telemetry`. Every variant names what was wrong and, for file content, where.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The operating system refused a read, write or rename.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory concerned.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A binary file (MCAP, SST) is truncated, corrupted or inconsistent.
    #[error("{}: {format} byte {offset}: {reason}", FileName(file))]
    Format {
        /// The file, when the bytes came from one.
        file: Option<PathBuf>,
        /// The format being read (`"MCAP"`, `"SST"`).
        format: &'static str,
        /// Byte offset from the start of the file where the problem was found.
        offset: u64,
        /// What was wrong.
        reason: String,
    },
    /// A text table (CSV log, leverage-ratio table) has a bad cell, row or header.
    #[error(
        "{}: {format} line {line}{} (byte {offset}): {reason}",
        FileName(file),
        ColumnName(column)
    )]
    Table {
        /// The file, when the text came from one.
        file: Option<PathBuf>,
        /// The format being read (`"CSV"`, `"leverage-ratio table"`).
        format: &'static str,
        /// 1-based line number (the header is line 1 of a CSV file).
        line: u64,
        /// The column concerned, by its header name, where one applies.
        column: Option<String>,
        /// Byte offset of the start of that line.
        offset: u64,
        /// What was wrong.
        reason: String,
    },
    /// A channel holds NaN or an infinity.
    #[error("channel {channel:?}: non-finite value {value} at sample {index}")]
    NonFinite {
        /// Channel name.
        channel: String,
        /// Sample index of the first offending value.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A log that breaks the log model's rules (lengths differ, names repeat, ...).
    #[error("invalid log: {0}")]
    InvalidLog(String),
    /// A channel the caller asked for is not in the log.
    #[error("no channel {name:?} in the log (channels: {available})")]
    MissingChannel {
        /// The name asked for.
        name: String,
        /// The channels the log has, comma-separated.
        available: String,
    },
    /// A scalar parameter outside its admissible range.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name, as in the docs and configs.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The rule it breaks.
        reason: &'static str,
    },
    /// A unit the channel map cannot convert to the quantity's SI unit
    /// ([`crate::units::si_factor`]).
    #[error("unit `{unit}` cannot be converted to `{si}`")]
    UnitConversion {
        /// The unit given.
        unit: String,
        /// The SI unit wanted.
        si: String,
    },
    /// A channel logged in another unit than its channel map declares.
    #[error("channel `{channel}` is logged in `{logged}` but the channel map says `{declared}`")]
    UnitMismatch {
        /// Channel name.
        channel: String,
        /// The unit in the log.
        logged: String,
        /// The unit of the map.
        declared: String,
    },
    /// A configuration (column map, setup) that cannot be used, with an explanation.
    #[error("invalid configuration: {0}")]
    InvalidConfig(String),
}

/// Result alias of `telemetry`.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Attaches `path` to a [`Error::Format`] or [`Error::Table`] error that has no file yet;
    /// other errors are returned unchanged.
    pub fn in_file(self, path: &Path) -> Self {
        match self {
            Error::Format {
                file: None,
                format,
                offset,
                reason,
            } => Error::Format {
                file: Some(path.to_path_buf()),
                format,
                offset,
                reason,
            },
            Error::Table {
                file: None,
                format,
                line,
                column,
                offset,
                reason,
            } => Error::Table {
                file: Some(path.to_path_buf()),
                format,
                line,
                column,
                offset,
                reason,
            },
            other => other,
        }
    }

    /// The byte offset a [`Error::Format`] or [`Error::Table`] error points at.
    pub fn offset(&self) -> Option<u64> {
        match self {
            Error::Format { offset, .. } | Error::Table { offset, .. } => Some(*offset),
            _ => None,
        }
    }

    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    pub(crate) fn format(format: &'static str, offset: u64, reason: impl Into<String>) -> Self {
        Error::Format {
            file: None,
            format,
            offset,
            reason: reason.into(),
        }
    }
}

/// Displays a file name, or `<bytes>` for in-memory input.
struct FileName<'a>(&'a Option<PathBuf>);

impl fmt::Display for FileName<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(p) => write!(f, "{}", p.display()),
            None => f.write_str("<bytes>"),
        }
    }
}

/// Displays `, column "name"` when a column is known.
struct ColumnName<'a>(&'a Option<String>);

impl fmt::Display for ColumnName<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(c) => write!(f, ", column {c:?}"),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_error_names_file_and_offset() {
        let e = Error::format("SST", 16, "bad magic").in_file(Path::new("a/00642.SST"));
        assert_eq!(e.to_string(), "a/00642.SST: SST byte 16: bad magic");
        assert_eq!(e.offset(), Some(16));
        let e = Error::format("MCAP", 3, "x");
        assert_eq!(e.to_string(), "<bytes>: MCAP byte 3: x");
    }

    #[test]
    fn table_error_names_line_and_column() {
        let e = Error::Table {
            file: None,
            format: "CSV",
            line: 17,
            column: Some("fork".into()),
            offset: 402,
            reason: "not a number: \"abc\"".into(),
        }
        .in_file(Path::new("run.csv"));
        assert_eq!(
            e.to_string(),
            "run.csv: CSV line 17, column \"fork\" (byte 402): not a number: \"abc\""
        );
    }

    #[test]
    fn in_file_keeps_an_existing_file() {
        let e = Error::format("SST", 0, "x").in_file(Path::new("first"));
        let e = e.in_file(Path::new("second"));
        assert!(e.to_string().starts_with("first:"));
    }
}
