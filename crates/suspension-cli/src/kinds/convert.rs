//! `kind = "convert"` (issue 21): a suspension log (Sufni SST, CSV or MCAP, read by
//! `telemetry` as the `telemetry` kind reads it) written as MCAP for Foxglove: every
//! channel of the log with its unit, the log's absolute start time (the SST header's
//! timestamp) and its metadata, protobuf messages in zstd chunks
//! (`telemetry::mcap_log::McapOptions::default()`).

use std::path::PathBuf;

use serde::{Deserialize, Serialize};
use serde_json::json;
use telemetry::csv_log::CsvConfig;
use telemetry::sufni::SufniSetupConfig;

use super::telemetry::{Format, load};
use crate::RunContext;
use crate::error::KindError;

/// `[experiment.convert]` settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// `sst`, `mcap` or `csv`.
    pub format: Format,
    /// The log (relative paths from the config's folder).
    pub file: PathBuf,
    /// Sufni setup (SST only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sufni: Option<SufniSetupConfig>,
    /// CSV layout (CSV only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub csv: Option<CsvConfig>,
    /// Output file name in the experiment folder (`log.mcap`).
    pub out: String,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            format: Format::Sst,
            file: PathBuf::new(),
            sufni: None,
            csv: None,
            out: "log.mcap".into(),
        }
    }
}

impl Settings {
    /// Checks every value; returns the offending key and why.
    pub fn check(&self) -> Result<(), (String, String)> {
        if self.file.as_os_str().is_empty() {
            return Err(("file".into(), "required: the log to convert".into()));
        }
        match self.format {
            Format::Sst if self.sufni.is_none() => {
                return Err((
                    "sufni".into(),
                    "an SST log needs [experiment.convert.sufni]".into(),
                ));
            }
            Format::Csv if self.csv.is_none() => {
                return Err((
                    "csv".into(),
                    "a CSV log needs [experiment.convert.csv]".into(),
                ));
            }
            _ => {}
        }
        let ok = self.out.ends_with(".mcap")
            && !self.out.contains(['/', '\\'])
            && self.out.len() > ".mcap".len();
        if !ok {
            return Err((
                "out".into(),
                format!("`{}`: a file name ending in .mcap", self.out),
            ));
        }
        Ok(())
    }
}

/// Reads the log and writes it as MCAP; the summary names the channels.
pub fn run(s: &Settings, ctx: &RunContext<'_>) -> Result<serde_json::Value, KindError> {
    let (log, _) = load(s.format, &s.file, s.sufni.as_ref(), s.csv.as_ref(), ctx)?;
    ctx.dir
        .write_mcap(&s.out, &log, &ctx.mcap_options(Default::default()))?;
    Ok(json!({
        "file": ctx.input(&s.file).display().to_string(),
        "mcap": s.out,
        "records": log.len(),
        "sample_rate_hz": report::json_number(log.sample_rate_hz()),
        "start_time_ns": log.start_time_ns(),
        "channels": log.channels().iter().map(|c| json!({"name": c.name, "unit": c.unit})).collect::<Vec<_>>(),
    }))
}
