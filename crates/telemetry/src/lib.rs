//! # telemetry: suspension logs in and out
//!
//! Domain crates compute on plain in-memory signals; reading and writing files belongs here
//! (issue 3, `telemetry`). Every reader returns a [`Log`]: named channels with units, one
//! sample rate $f_s$ \[Hz\] (sample $i$ at $t_0 + i/f_s$), a start time $t_0$ and key/value
//! metadata (such as [`CONFIG_KEY`], the experiment's TOML).
//!
//! | module | format | read | write |
//! | --- | --- | --- | --- |
//! | [`mcap_log`] | MCAP: one topic per channel group, one message per sample holding the group's channels: protobuf (default) with the `FileDescriptorSet` in the schema, or JSON with `jsonschema` schemas, both native to Foxglove; zstd chunks, metadata record | yes | yes (atomic) |
//! | [`csv_log`] | CSV with a header row; a column map (channel <- column, unit, scale) and a time column or a given rate | yes | yes (atomic) |
//! | [`parquet`] | Apache Parquet: flat tables of required `DOUBLE`, `FLOAT`, `INT64`, `BOOLEAN` columns, `PLAIN`, uncompressed, bounded row groups, units and metadata in the footer (our own minimal writer) | - | yes (atomic) |
//! | [`sst`] | Sufni SST v3 binary (fork and shock AS5600 counts) | yes | (bytes, for tests) |
//! | [`units`] | unit factors to SI and the channel map (channel, unit, scale) of a quantity | - | - |
//! | [`sufni`] | Sufni counts to fork, shock and wheel travel: calibration methods and leverage-ratio table | - | - |
//!
//! Every entry point exists for paths (errors then name the file) and for in-memory bytes
//! or readers (so parsing is testable without files). Truncated, corrupted or inconsistent
//! input is an [`Error`] naming the file, the byte offset, and for tables the line and
//! column; nothing here panics on file content. Writes go to a temporary file that is
//! renamed over the target ([`atomic::write_atomic`]).
//!
//! ```
//! use telemetry::{Channel, Log, csv_log, mcap_log};
//! let log = Log::new(1000.0, 0, vec![
//!     Channel::new("rear_wheel_travel", "m", vec![0.0, 0.01, 0.02, 0.015]),
//! ])?;
//! // MCAP round trip, bit for bit.
//! let bytes = mcap_log::to_mcap_bytes(&log, &mcap_log::McapOptions::default())?;
//! assert_eq!(mcap_log::read_mcap_bytes(&bytes)?, log);
//! // CSV round trip.
//! let mut csv = Vec::new();
//! csv_log::write_csv(&log, &mut csv)?;
//! assert_eq!(csv_log::read_csv_bytes(&csv, &csv_log::CsvConfig::default())?, log);
//! # Ok::<(), telemetry::Error>(())
//! ```

#![warn(missing_docs)]

pub mod atomic;
pub mod csv_log;
pub mod error;
pub mod log;
pub mod mcap_log;
mod mcap_write;
pub mod parquet;
mod protobuf;
pub mod sst;
pub mod sufni;
pub mod units;

pub use error::{Error, Result};
pub use log::{CONFIG_KEY, Channel, Log};
pub use sst::SstRecording;
pub use sufni::{LeverageRatio, SensorCalibration, SufniSetup, SufniSetupConfig};
pub use units::ChannelMap;
