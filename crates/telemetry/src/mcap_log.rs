//! Logs as MCAP files that Foxglove and Lichtblick plot: one message per sample and topic,
//! protobuf (the default) or JSON, in zstd-compressed chunks, with the log's metadata (the
//! experiment config) in the file.
//!
//! # Mapping
//!
//! One message per sample would cost an MCAP record per value; one message per topic per
//! sample holding every channel of the topic costs one record per sample, and compresses well.
//!
//! - **Topics.** Ungrouped channels go on the log topic ([`McapOptions::topic`], `/log` by
//!   default); a channel named `group/field` goes on topic `/group` as field `field`. A
//!   virtual experiment thus writes its sensors on `/sensors` and its ground truth
//!   (`truth/N_f`, ...) on `/truth`, and Foxglove plots `/truth.N_f`.
//! - **Times.** Sample $i$ has `log_time = publish_time = t_0 + round(i \cdot 10^9 / f_s)`
//!   \[ns\] and `sequence = i`. Topics are interleaved sample by sample, so chunks are in
//!   time order.
//! - **Protobuf profile** ([`McapEncoding::Protobuf`], the MCAP "well-known" protobuf
//!   encoding that Foxglove decodes natively): each topic has a schema of encoding
//!   `protobuf` named `telemetry.<Topic>` (`/truth` -> `telemetry.Truth`) whose data is a
//!   serialized `google.protobuf.FileDescriptorSet` (`google/protobuf/timestamp.proto` and
//!   `telemetry/<Topic>.proto`), built at write time because the fields are the log's
//!   channels:
//!
//!   ```text
//!   syntax = "proto3";
//!   package telemetry;
//!   import "google/protobuf/timestamp.proto";
//!   // Topic /truth of a telemetry log: one message per sample at 1600 Hz.
//!   message Truth {
//!     // Sample time (the message's log time), UTC since the Unix epoch.
//!     google.protobuf.Timestamp timestamp = 1;
//!     // truth/N_f [N]
//!     double N_f = 2;   // `float` with McapPrecision::Single
//!     // truth/N_r [N]
//!     double N_r = 3;
//!   }
//!   ```
//!
//!   Field $k + 2$ is the topic's $k$-th channel; its name is the channel's field made a
//!   protobuf identifier (other characters `_`, `_<number>` appended to a repeat or to
//!   `timestamp`); the comments (the file's source info) give the full channel name and
//!   unit. The `timestamp` follows Foxglove's own schemas, which carry time as
//!   `google.protobuf.Timestamp` (docs.foxglove.dev, "Timestamp"); Foxglove's Plot panel
//!   plots against the log time by default and can plot against such a field. Messages
//!   are `timestamp`, then every field, each written even when 0; message encoding
//!   `protobuf`.
//! - **JSON profile** ([`McapEncoding::Json`], readable by anything): sample $i$ of a topic
//!   is one JSON object `{"field": value, ...}` (the shortest decimal that reads back to the
//!   same `f64`, or to the same `f32` at single precision), message encoding `json`, one
//!   `jsonschema` schema per topic: an object whose properties are the fields, type
//!   `number`, with the unit as description.
//! - **Precision** ([`McapPrecision`]): `f64` (exact) or `f32` (relative error $\le 2^{-24}$
//!   per value in protobuf, $\le 2^{-23}$ through JSON's decimal).
//! - **Channel metadata** (the MCAP channel record's string map, the units table):
//!   `telemetry.sample_rate_hz`, `telemetry.start_time_ns`, `telemetry.samples`, and JSON
//!   arrays `telemetry.names`, `telemetry.units`, `telemetry.indices` (full channel names,
//!   units, and their positions in the log), so a log reads back exactly, channel order
//!   included.
//! - **Log metadata** (key/value strings, such as [`crate::CONFIG_KEY`] holding the experiment's
//!   TOML) is one MCAP metadata record named [`METADATA_NAME`]; `mcap get metadata` or
//!   Foxglove's metadata panel shows it.
//! - **Provenance** (optional, [`McapOptions::provenance`]): a second metadata record named
//!   [`PROVENANCE_METADATA_NAME`] (the CLI writes the tool, its commit and the SHA-256 of
//!   the experiment's config and of every input file; issue 15). The reader skips it.
//!
//! Size and speed, `cargo run --release -p telemetry --example mcap_profiles` on
//! `fixtures/laps/lap.mcap` (24 channels at 1600 Hz, values rounded to 7 digits) and the
//! estimate's output: docs/validation.md, "End-to-end speed".
//!
//! Writing is done by this crate's own chunk writer (`mcap_write`: each chunk's records
//! built in memory and compressed in one call, zstd level 1 (chosen on measurement) or lz4, in the calling thread;
//! `mcap::Writer`'s per-message cost was 60 % of a write, issue 16), so the bytes of a file
//! depend only on the log and the options, not on the machine. Files of earlier versions
//! (written by `mcap::Writer`) read as before.
//!
//! # Reading
//!
//! The reader walks the records itself so that every error names the byte offset of the
//! record at fault (for a record inside a chunk, the chunk's offset and the message's
//! topic and index); chunk, data-section and summary CRCs are checked; a file that ends
//! before its footer and closing magic is reported as truncated at the offset where it
//! ends. Before the `mcap` crate parses a record, every length field in it (strings, byte
//! arrays, maps, a chunk's compressed size) is checked against the bytes the record holds,
//! and a record longer than the file is refused, so a corrupt length is an error, never a
//! huge allocation; only the records the log needs are parsed at all. Protobuf topics are
//! read when they carry our channel metadata (field $k + 2$ = channel $k$; a field left
//! out reads as 0, as in proto3); other protobuf topics and other encodings are skipped. MCAP files from other
//! writers are read too when their JSON messages hold top-level numbers: channels are then
//! named `topic/field` (without the leading `/`), units are empty, and the sample rate is
//! inferred from the log times as for a CSV time column (the simplest rate within two
//! standard errors of the least-squares fit), and the times must lie within half a sample
//! period of the uniform grid.
//!
//! Round trip: [`write_mcap`] then [`read_mcap_bytes`] gives back an equal [`Log`], every
//! sample bit for bit (serde_json's `float_roundtrip` parsing).
//!
//! ```
//! use telemetry::{Channel, Log, mcap_log};
//! let mut log = Log::new(1600.0, 0, vec![
//!     Channel::new("fork_travel", "m", vec![0.0, 0.0125, 0.025]),
//!     Channel::new("truth/N_f", "N", vec![800.0, 812.5, 790.25]),
//! ])?;
//! log.metadata.insert(telemetry::CONFIG_KEY.into(), "[[experiment]]\nname = \"demo\"\n".into());
//! let bytes = mcap_log::to_mcap_bytes(&log, &mcap_log::McapOptions::default())?;
//! assert_eq!(mcap_log::read_mcap_bytes(&bytes)?, log);
//! # Ok::<(), telemetry::Error>(())
//! ```

use std::collections::BTreeMap;
use std::fmt;
use std::io::{Cursor, Read, Seek, Write};
use std::path::Path;

use mcap::records::{Record, op};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use serde::de::{DeserializeSeed, Deserializer, IgnoredAny, MapAccess, Visitor};

use crate::atomic::write_atomic;
use crate::error::{Error, Result};
use crate::log::{Channel, Log};
use crate::protobuf;

/// Name of the MCAP metadata record that holds the log's metadata.
pub const METADATA_NAME: &str = "telemetry.log";

/// Name of the MCAP metadata record that holds the file's provenance
/// ([`McapOptions::provenance`]).
pub const PROVENANCE_METADATA_NAME: &str = "provenance";

const FORMAT: &str = "MCAP";
const KEY_RATE: &str = "telemetry.sample_rate_hz";
const KEY_START: &str = "telemetry.start_time_ns";
const KEY_SAMPLES: &str = "telemetry.samples";
const KEY_NAMES: &str = "telemetry.names";
const KEY_UNITS: &str = "telemetry.units";
const KEY_INDICES: &str = "telemetry.indices";

/// Chunk compression of a written file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum McapCompression {
    /// zstd (level 1: on sampled values as small as level 3 and faster; Foxglove reads it).
    #[default]
    Zstd,
    /// lz4: faster, larger.
    Lz4,
    /// No compression.
    None,
}

/// Message encoding of a written file (the MCAP "profile" of its messages).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum McapEncoding {
    /// Protobuf messages with a `protobuf` schema (a `FileDescriptorSet`), which Foxglove
    /// and Lichtblick decode natively: 4 or 8 bytes per value.
    #[default]
    Protobuf,
    /// JSON messages with a `jsonschema` schema: readable by anything, 5-8 times larger.
    Json,
}

/// Precision of the stored values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum McapPrecision {
    /// `f64`: every value bit for bit (protobuf `double`; JSON: the shortest decimal that
    /// reads back to the same `f64`, up to 17 significant digits).
    #[default]
    Double,
    /// `f32` (IEEE-754 binary32, round to nearest): relative error at most
    /// $2^{-24} \approx 6 \cdot 10^{-8}$ per value, far below the noise of any sensor here
    /// and the accuracy of any estimate; protobuf `float` (4 bytes instead of 8), JSON the
    /// shortest decimal of the `f32` (at most 9 digits; read back as `f64`, within one `f32`
    /// ulp, $2^{-23}$ relative). Values beyond the `f32` range
    /// ($|v| > 3.4 \cdot 10^{38}$) are an error; below $1.2 \cdot 10^{-38}$ they lose
    /// relative precision (subnormal) or become 0.
    Single,
}

/// The zstd level for long logs of suspension series where writing speed counts more than
/// the last bytes (the telemetry kind's `telemetry.mcap`): zstd's fast level 3 (`--fast=3`),
/// chosen on measurement (one-hour 1 kHz log at 200 Hz, best of 5 in one process, time over
/// no compression and size: level 1 0.116 s, 31.3 MB; -1 0.109 s, 32.3 MB; -3 0.090 s,
/// 33.9 MB; -5 0.057 s, 41.4 MB; lz4 0.131 s, 39.3 MB; `docs/validation/telemetry.md`,
/// "Speed", session 12).
pub const FAST_ZSTD_LEVEL: i32 = -3;

/// How [`write_mcap`] lays out a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct McapOptions {
    /// Chunk compression (default zstd).
    pub compression: McapCompression,
    /// The zstd level of [`McapCompression::Zstd`] (default 1; negative levels are zstd's
    /// fast ones, `--fast=N` of its CLI: faster, larger; any level reads back the same).
    pub zstd_level: i32,
    /// Target uncompressed chunk size \[bytes\] (default 1 MiB).
    pub chunk_size: u64,
    /// Topic of the ungrouped channels (default `/log`).
    pub topic: String,
    /// Message encoding (default protobuf).
    pub encoding: McapEncoding,
    /// Value width of protobuf messages (default double: exact).
    pub precision: McapPrecision,
    /// The provenance of the file (who wrote it from what: tool, commit, hashes of the
    /// config and inputs), written as a second metadata record named
    /// [`PROVENANCE_METADATA_NAME`] when not empty (default empty). It describes this file,
    /// not the log, so reading the file back does not put it into [`Log::metadata`].
    pub provenance: BTreeMap<String, String>,
}

impl Default for McapOptions {
    fn default() -> Self {
        Self {
            compression: McapCompression::Zstd,
            zstd_level: crate::mcap_write::ZSTD_LEVEL,
            chunk_size: 1024 * 1024,
            topic: "/log".into(),
            encoding: McapEncoding::Protobuf,
            precision: McapPrecision::Double,
            provenance: BTreeMap::new(),
        }
    }
}

fn mcap_err(offset: u64, context: impl fmt::Display, e: mcap::McapError) -> Error {
    Error::format(FORMAT, offset, format!("{context}: {e}"))
}

fn json_err(e: serde_json::Error) -> Error {
    Error::InvalidLog(format!("JSON encoding failed: {e}"))
}

/// One topic of the log being written: its channel indices and the JSON keys of its fields.
struct TopicPlan {
    topic: String,
    indices: Vec<usize>,
    keys: Vec<Vec<u8>>,
}

/// The protobuf message name of a topic: `/truth` -> `Truth`, `/log` -> `Log`
/// ([`protobuf::identifier`] of the topic without its leading `/`, first letter upper case).
fn message_name(topic: &str) -> String {
    let mut name = protobuf::identifier(topic.trim_start_matches('/'));
    if let Some(first) = name.get_mut(..1) {
        first.make_ascii_uppercase();
    }
    name
}

/// The protobuf field names of a topic's channels: [`protobuf::identifier`] of each field,
/// made unique (and distinct from `timestamp`) by appending `_<field number>`.
fn proto_field_names(log: &Log, p: &TopicPlan) -> Vec<String> {
    let mut names: Vec<String> = Vec::with_capacity(p.indices.len());
    for (k, &i) in p.indices.iter().enumerate() {
        let mut n = protobuf::identifier(log.channels()[i].field());
        if n == "timestamp" || names.contains(&n) {
            n = format!("{n}_{}", k + 2);
        }
        names.push(n);
    }
    names
}

/// The `FileDescriptorSet` of a topic (see the module docs).
fn schema_protobuf(log: &Log, p: &TopicPlan, precision: McapPrecision) -> Vec<u8> {
    let names = proto_field_names(log, p);
    let scalar = match precision {
        McapPrecision::Double => protobuf::Scalar::Double,
        McapPrecision::Single => protobuf::Scalar::Float,
    };
    let fields: Vec<protobuf::FieldDesc> = p
        .indices
        .iter()
        .zip(&names)
        .enumerate()
        .map(|(k, (&i, name))| {
            let c = &log.channels()[i];
            protobuf::FieldDesc {
                name,
                number: k as u32 + 2,
                scalar,
                comment: if c.unit.is_empty() {
                    c.name.clone()
                } else {
                    format!("{} [{}]", c.name, c.unit)
                },
            }
        })
        .collect();
    let comment = format!(
        "Topic {} of a telemetry log: one message per sample at {} Hz.",
        p.topic,
        log.sample_rate_hz()
    );
    protobuf::file_descriptor_set(&message_name(&p.topic), &comment, &fields)
}

fn plan(log: &Log, options: &McapOptions) -> Result<Vec<TopicPlan>> {
    let mut plans: Vec<TopicPlan> = Vec::new();
    for (i, c) in log.channels().iter().enumerate() {
        let topic = match c.group() {
            Some(g) => format!("/{g}"),
            None => options.topic.clone(),
        };
        let key = serde_json::to_vec(c.field()).map_err(json_err)?;
        match plans.iter_mut().find(|p| p.topic == topic) {
            Some(p) => {
                if p.indices
                    .iter()
                    .any(|&j| log.channels()[j].field() == c.field())
                {
                    return Err(Error::InvalidLog(format!(
                        "channels {:?} and another map to the same field {:?} of topic {topic}",
                        c.name,
                        c.field()
                    )));
                }
                p.indices.push(i);
                p.keys.push(key);
            }
            None => plans.push(TopicPlan {
                topic,
                indices: vec![i],
                keys: vec![key],
            }),
        }
    }
    Ok(plans)
}

fn schema_json(log: &Log, p: &TopicPlan) -> Result<Vec<u8>> {
    let mut props = serde_json::Map::new();
    for &i in &p.indices {
        let c = &log.channels()[i];
        let desc = if c.unit.is_empty() {
            c.name.clone()
        } else {
            format!("{} [{}]", c.name, c.unit)
        };
        props.insert(
            c.field().to_string(),
            serde_json::json!({ "type": "number", "description": desc }),
        );
    }
    let required: Vec<&str> = p
        .indices
        .iter()
        .map(|&i| log.channels()[i].field())
        .collect();
    let schema = serde_json::json!({
        "title": p.topic,
        "type": "object",
        "properties": props,
        "required": required,
    });
    serde_json::to_vec(&schema).map_err(json_err)
}

/// Writes `log` as MCAP to `writer` (see the module docs for the layout) and returns the
/// writer. The file is complete only when this returns `Ok`.
pub fn write_mcap<W: Write + Seek>(log: &Log, writer: W, options: &McapOptions) -> Result<W> {
    let mut w = crate::mcap_write::Writer::new(
        writer,
        options.compression,
        options.zstd_level,
        options.chunk_size,
        concat!("telemetry/", env!("CARGO_PKG_VERSION")),
    )?;
    let plans = plan(log, options)?;
    let mut ids = Vec::with_capacity(plans.len());
    let protobuf = options.encoding == McapEncoding::Protobuf;
    for p in &plans {
        let schema_id = if protobuf {
            w.add_schema(
                &format!("telemetry.{}", message_name(&p.topic)),
                "protobuf",
                &schema_protobuf(log, p, options.precision),
            )
        } else {
            w.add_schema(
                &format!("telemetry{}", p.topic.replace('/', ".")),
                "jsonschema",
                &schema_json(log, p)?,
            )
        }?;
        let names: Vec<&str> = p
            .indices
            .iter()
            .map(|&i| log.channels()[i].name.as_str())
            .collect();
        let units: Vec<&str> = p
            .indices
            .iter()
            .map(|&i| log.channels()[i].unit.as_str())
            .collect();
        let meta = BTreeMap::from([
            (KEY_RATE.to_string(), format!("{:?}", log.sample_rate_hz())),
            (KEY_START.to_string(), log.start_time_ns().to_string()),
            (KEY_SAMPLES.to_string(), log.len().to_string()),
            (
                KEY_NAMES.to_string(),
                serde_json::to_string(&names).map_err(json_err)?,
            ),
            (
                KEY_UNITS.to_string(),
                serde_json::to_string(&units).map_err(json_err)?,
            ),
            (
                KEY_INDICES.to_string(),
                serde_json::to_string(&p.indices).map_err(json_err)?,
            ),
        ]);
        let encoding = if protobuf { "protobuf" } else { "json" };
        ids.push(w.add_channel(schema_id, &p.topic, encoding, &meta)?);
    }
    w.write_metadata(METADATA_NAME, &log.metadata)?;
    if !options.provenance.is_empty() {
        w.write_metadata(PROVENANCE_METADATA_NAME, &options.provenance)?;
    }
    let mut buf = Vec::with_capacity(32 * log.channels().len() + 2);
    for i in 0..log.len() {
        let t = log.timestamp_ns(i).ok_or_else(|| {
            Error::InvalidLog(format!("time stamp of sample {i} exceeds u64 nanoseconds"))
        })?;
        for (p, &channel_id) in plans.iter().zip(&ids) {
            buf.clear();
            if protobuf {
                protobuf::put_timestamp(&mut buf, t);
                for (k, &ci) in p.indices.iter().enumerate() {
                    let v = log.channels()[ci].samples[i];
                    let number = k as u32 + 2;
                    match options.precision {
                        McapPrecision::Double => {
                            protobuf::put_key(&mut buf, number, protobuf::I64);
                            buf.extend_from_slice(&v.to_le_bytes());
                        }
                        McapPrecision::Single => {
                            let x = single(v, log, ci, i)?;
                            protobuf::put_key(&mut buf, number, protobuf::I32);
                            buf.extend_from_slice(&x.to_le_bytes());
                        }
                    }
                }
            } else {
                buf.push(b'{');
                for (j, (&ci, key)) in p.indices.iter().zip(&p.keys).enumerate() {
                    if j > 0 {
                        buf.push(b',');
                    }
                    buf.extend_from_slice(key);
                    buf.push(b':');
                    let v = log.channels()[ci].samples[i];
                    match options.precision {
                        McapPrecision::Double => serde_json::to_writer(&mut buf, &v),
                        McapPrecision::Single => {
                            serde_json::to_writer(&mut buf, &single(v, log, ci, i)?)
                        }
                    }
                    .map_err(json_err)?;
                }
                buf.push(b'}');
            }
            w.message(channel_id, u32::try_from(i).unwrap_or(u32::MAX), t, t, &buf)?;
        }
    }
    w.finish()
}

/// Sample `i` of channel `ci` as `f32` (round to nearest); an error beyond the `f32` range.
fn single(v: f64, log: &Log, ci: usize, i: usize) -> Result<f32> {
    let x = v as f32;
    if x.is_infinite() && v.is_finite() {
        return Err(Error::InvalidLog(format!(
            "channel {:?}, sample {i}: {v} is beyond the range of a 32-bit float (write it \
             with McapPrecision::Double)",
            log.channels()[ci].name
        )));
    }
    Ok(x)
}

/// Writes `log` as MCAP into a new byte vector.
pub fn to_mcap_bytes(log: &Log, options: &McapOptions) -> Result<Vec<u8>> {
    Ok(write_mcap(log, Cursor::new(Vec::new()), options)?.into_inner())
}

/// Writes `log` as an MCAP file at `path`, atomically (temporary file, then rename).
pub fn write_mcap_file(log: &Log, path: &Path, options: &McapOptions) -> Result<()> {
    write_atomic(path, |w| write_mcap(log, w, options).map(|_| ()))
}

/// [`write_mcap_file`] without syncing the file: the caller syncs it with the other outputs
/// of its folder ([`crate::atomic::sync_files_and_dir`]).
pub fn write_mcap_file_unsynced(log: &Log, path: &Path, options: &McapOptions) -> Result<()> {
    crate::atomic::write_atomic_unsynced(path, |w| write_mcap(log, w, options).map(|_| ()))
}

/// Reads an MCAP file from a reader (see the module docs).
pub fn read_mcap<R: Read>(mut reader: R) -> Result<Log> {
    let mut bytes = Vec::new();
    reader
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(Path::new("<reader>"), e))?;
    read_mcap_bytes(&bytes)
}

/// Reads the MCAP file at `path`; errors name the file.
pub fn read_mcap_file(path: &Path) -> Result<Log> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let len = file.metadata().map_err(|e| Error::io(path, e))?.len();
    read_mcap_stream(std::io::BufReader::with_capacity(1 << 20, file), len)
        .map_err(|e| e.in_file(path))
}

/// Message encodings the reader understands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Wire {
    Json,
    Protobuf,
}

/// What the channel record of a topic declares (our own files) and what its messages hold.
struct TopicRead {
    topic: String,
    /// How its messages are read; `None`: skipped.
    wire: Option<Wire>,
    fields: Vec<String>,
    names: Vec<String>,
    units: Vec<String>,
    indices: Option<Vec<usize>>,
    rate: Option<f64>,
    start: Option<u64>,
    samples: Option<usize>,
    columns: Vec<Vec<f64>>,
    times: Vec<u64>,
    /// Field discovery is pending (a foreign topic before its first message).
    discover: bool,
    row: Vec<f64>,
    seen: Vec<bool>,
}

fn parse_meta<T: std::str::FromStr>(
    meta: &BTreeMap<String, String>,
    key: &str,
    offset: u64,
    topic: &str,
) -> Result<Option<T>> {
    match meta.get(key) {
        None => Ok(None),
        Some(s) => s.parse::<T>().map(Some).map_err(|_| {
            Error::format(
                FORMAT,
                offset,
                format!("channel {topic}: metadata {key} = {s:?} does not parse"),
            )
        }),
    }
}

fn parse_meta_json<T: serde::de::DeserializeOwned>(
    meta: &BTreeMap<String, String>,
    key: &str,
    offset: u64,
    topic: &str,
) -> Result<Option<T>> {
    match meta.get(key) {
        None => Ok(None),
        Some(s) => serde_json::from_str(s).map(Some).map_err(|e| {
            Error::format(
                FORMAT,
                offset,
                format!("channel {topic}: metadata {key}: {e}"),
            )
        }),
    }
}

impl TopicRead {
    /// The topic's declared sample count (metadata), if any, against the `m` messages it
    /// held: the whole reader's and the stream's end-of-file check.
    fn check_declared_count(&self, m: usize, end: u64) -> Result<()> {
        match self.samples {
            Some(s) if s != m => Err(Error::format(
                FORMAT,
                end,
                format!(
                    "topic {} declares {s} samples but holds {m} messages",
                    self.topic
                ),
            )),
            _ => Ok(()),
        }
    }

    fn new(ch: &mcap::records::Channel, offset: u64) -> Result<Self> {
        let topic = ch.topic.clone();
        let meta = &ch.metadata;
        let names: Option<Vec<String>> = parse_meta_json(meta, KEY_NAMES, offset, &topic)?;
        let units: Option<Vec<String>> = parse_meta_json(meta, KEY_UNITS, offset, &topic)?;
        let indices: Option<Vec<usize>> = parse_meta_json(meta, KEY_INDICES, offset, &topic)?;
        let rate: Option<f64> = parse_meta(meta, KEY_RATE, offset, &topic)?;
        let start: Option<u64> = parse_meta(meta, KEY_START, offset, &topic)?;
        let samples: Option<usize> = parse_meta(meta, KEY_SAMPLES, offset, &topic)?;
        let bad =
            |what: &str| Error::format(FORMAT, offset, format!("channel {topic}: metadata {what}"));
        let (names, units, discover) = match names {
            Some(n) => {
                let u = units.unwrap_or_else(|| vec![String::new(); n.len()]);
                if u.len() != n.len() {
                    return Err(bad(
                        "telemetry.units does not match telemetry.names in length",
                    ));
                }
                if let Some(ix) = &indices
                    && ix.len() != n.len()
                {
                    return Err(bad(
                        "telemetry.indices does not match telemetry.names in length",
                    ));
                }
                (n, u, false)
            }
            None => (Vec::new(), Vec::new(), true),
        };
        let fields: Vec<String> = names
            .iter()
            .map(|n| {
                n.rsplit_once('/')
                    .map_or(n.as_str(), |(_, f)| f)
                    .to_string()
            })
            .collect();
        let k = fields.len();
        Ok(Self {
            wire: match ch.message_encoding.as_str() {
                "json" => Some(Wire::Json),
                // Protobuf topics of our own files (field k of the topic is field number
                // k + 2); foreign protobuf topics would need their descriptor: skipped.
                "protobuf" if !discover => Some(Wire::Protobuf),
                _ => None,
            },
            topic,
            fields,
            names,
            units,
            indices,
            rate,
            start,
            samples,
            columns: vec![Vec::new(); k],
            times: Vec::new(),
            discover,
            row: vec![0.0; k],
            seen: vec![false; k],
        })
    }

    fn discover_fields(&mut self, data: &[u8]) -> std::result::Result<(), String> {
        let obj: serde_json::Map<String, serde_json::Value> =
            serde_json::from_slice(data).map_err(|e| e.to_string())?;
        let prefix = self.topic.trim_start_matches('/');
        for (k, v) in obj {
            if v.is_number() {
                self.names.push(if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}/{k}")
                });
                self.units.push(String::new());
                self.fields.push(k);
            }
        }
        if self.fields.is_empty() {
            return Err("the first message has no numeric top-level field".into());
        }
        let k = self.fields.len();
        self.columns = vec![Vec::new(); k];
        self.row = vec![0.0; k];
        self.seen = vec![false; k];
        self.discover = false;
        Ok(())
    }

    /// One protobuf message of our profile: field 1 (the timestamp) skipped (the log time
    /// is the sample time), field `k + 2` the topic's `k`-th channel as `float` (wire type 5)
    /// or `double` (1); a field that is absent is 0 (proto3: default values may be left out),
    /// unknown fields are skipped.
    fn push_protobuf(&mut self, log_time: u64, data: &[u8]) -> std::result::Result<(), String> {
        self.row.iter_mut().for_each(|v| *v = 0.0);
        let mut r = protobuf::WireReader::new(data);
        while let Some((number, value)) = r.next_field()? {
            let Some(slot) = number
                .checked_sub(2)
                .and_then(|k| usize::try_from(k).ok())
                .and_then(|k| self.row.get_mut(k))
            else {
                continue;
            };
            *slot = match value {
                protobuf::Value::I32(b) => f64::from(f32::from_le_bytes(b)),
                protobuf::Value::I64(b) => f64::from_le_bytes(b),
                _ => return Err(format!("field {number} is not a float or a double")),
            };
        }
        for (c, &v) in self.columns.iter_mut().zip(&self.row) {
            c.push(v);
        }
        self.times.push(log_time);
        Ok(())
    }

    fn push_message(&mut self, log_time: u64, data: &[u8]) -> std::result::Result<(), String> {
        if self.wire == Some(Wire::Protobuf) {
            return self.push_protobuf(log_time, data);
        }
        if self.discover {
            self.discover_fields(data)?;
        }
        self.seen.iter_mut().for_each(|s| *s = false);
        let mut de = serde_json::Deserializer::from_slice(data);
        RowSeed {
            fields: &self.fields,
            out: &mut self.row,
            seen: &mut self.seen,
        }
        .deserialize(&mut de)
        .and_then(|()| de.end())
        .map_err(|e| e.to_string())?;
        if let Some(j) = self.seen.iter().position(|s| !s) {
            return Err(format!("field {:?} is missing", self.fields[j]));
        }
        for (c, &v) in self.columns.iter_mut().zip(&self.row) {
            c.push(v);
        }
        self.times.push(log_time);
        Ok(())
    }
}

/// Deserialises one JSON object into `out`, by field name, without allocating.
struct RowSeed<'a> {
    fields: &'a [String],
    out: &'a mut [f64],
    seen: &'a mut [bool],
}

impl<'de> DeserializeSeed<'de> for RowSeed<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> std::result::Result<(), D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for RowSeed<'_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a JSON object of numbers")
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<(), A::Error> {
        let mut next = 0;
        while let Some(idx) = map.next_key_seed(FieldIndex {
            fields: self.fields,
            hint: next,
        })? {
            match idx {
                Some(i) => {
                    self.out[i] = map.next_value::<f64>()?;
                    self.seen[i] = true;
                    next = i + 1;
                }
                None => {
                    map.next_value::<IgnoredAny>()?;
                }
            }
        }
        Ok(())
    }
}

/// Looks a key up among the fields, trying the expected position first.
struct FieldIndex<'a> {
    fields: &'a [String],
    hint: usize,
}

impl<'de> DeserializeSeed<'de> for FieldIndex<'_> {
    type Value = Option<usize>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> std::result::Result<Self::Value, D::Error> {
        d.deserialize_str(self)
    }
}

impl<'de> Visitor<'de> for FieldIndex<'_> {
    type Value = Option<usize>;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a field name")
    }
    fn visit_str<E: serde::de::Error>(self, s: &str) -> std::result::Result<Self::Value, E> {
        if self.fields.get(self.hint).is_some_and(|f| f == s) {
            return Ok(Some(self.hint));
        }
        Ok(self.fields.iter().position(|f| f == s))
    }
}

/// Reader state across records.
#[derive(Default)]
struct State {
    schemas: BTreeMap<u16, String>,
    channels: BTreeMap<u16, usize>,
    topics: Vec<TopicRead>,
    metadata: Option<BTreeMap<String, String>>,
    seen_header: bool,
    seen_footer: bool,
}

impl State {
    /// Handles one record; `offset` is the byte offset of the record (or of its chunk) and
    /// `where_` says which for messages.
    fn record(&mut self, rec: Record<'_>, offset: u64, in_chunk: bool) -> Result<()> {
        let at = |reason: String| Error::format(FORMAT, offset, reason);
        let ctx = if in_chunk {
            "in the chunk at this offset: "
        } else {
            ""
        };
        match rec {
            Record::Header(_) => {
                if self.seen_header || in_chunk {
                    return Err(at("a second header record".into()));
                }
                self.seen_header = true;
            }
            Record::Footer(_) => self.seen_footer = true,
            Record::Schema { header, .. } => {
                self.schemas.entry(header.id).or_insert(header.encoding);
            }
            Record::Channel(ch) => {
                if self.channels.contains_key(&ch.id) {
                    return Ok(()); // repeated in the summary section
                }
                if ch.schema_id != 0 && !self.schemas.contains_key(&ch.schema_id) {
                    return Err(at(format!(
                        "{ctx}channel {} references unknown schema {}",
                        ch.topic, ch.schema_id
                    )));
                }
                let t = TopicRead::new(&ch, offset)?;
                self.channels.insert(ch.id, self.topics.len());
                self.topics.push(t);
            }
            Record::Message { header, data } => {
                let &ti = self.channels.get(&header.channel_id).ok_or_else(|| {
                    at(format!(
                        "{ctx}message {} references unknown channel {}",
                        header.sequence, header.channel_id
                    ))
                })?;
                let t = &mut self.topics[ti];
                if t.wire.is_none() {
                    return Ok(());
                }
                let k = t.times.len();
                t.push_message(header.log_time, &data)
                    .map_err(|e| at(format!("{ctx}message {k} on topic {}: {e}", t.topic)))?;
            }
            Record::Metadata(m) if m.name == METADATA_NAME => {
                self.metadata = Some(m.metadata);
            }
            // Indexes, statistics, attachments, data end, unknown records: not needed for
            // the log (CRCs are checked by the record reader).
            _ => {}
        }
        Ok(())
    }

    fn finish(self, end: u64) -> Result<Log> {
        if !self.seen_header {
            return Err(Error::format(FORMAT, 8, "no header record"));
        }
        let json: Vec<TopicRead> = self
            .topics
            .into_iter()
            .filter(|t| t.wire.is_some())
            .collect();
        if json.is_empty() {
            return Err(Error::format(
                FORMAT,
                end,
                "no topic with JSON or telemetry protobuf messages",
            ));
        }
        let mut rate: Option<(f64, String)> = None;
        let mut start: Option<(u64, String)> = None;
        let mut n: Option<(usize, String)> = None;
        let mut placed: Vec<(usize, Channel)> = Vec::new();
        let mut next_free = 0usize;
        let any_indexed = json.iter().any(|t| t.indices.is_some());
        for t in json {
            let m = t.times.len();
            t.check_declared_count(m, end)?;
            let r = match t.rate {
                Some(r) => r,
                None => infer_rate(&t.times)
                    .map_err(|e| Error::format(FORMAT, end, format!("topic {}: {e}", t.topic)))?,
            };
            crate::log::check_rate(r)
                .map_err(|e| Error::format(FORMAT, end, format!("topic {}: {e}", t.topic)))?;
            let t0 = t.start.or(t.times.first().copied()).unwrap_or(0);
            check_grid(&t.times, t0, r)
                .map_err(|e| Error::format(FORMAT, end, format!("topic {}: {e}", t.topic)))?;
            for (what, prev, this) in [
                (
                    "sample rate",
                    rate.as_ref().map(|(v, s)| (v.to_bits(), s)),
                    r.to_bits(),
                ),
                ("start time", start.as_ref().map(|(v, s)| (*v, s)), t0),
                (
                    "sample count",
                    n.as_ref().map(|(v, s)| (*v as u64, s)),
                    m as u64,
                ),
            ] {
                if let Some((p, other)) = prev
                    && p != this
                {
                    return Err(Error::format(
                        FORMAT,
                        end,
                        format!("topic {} and topic {other} differ in {what}", t.topic),
                    ));
                }
            }
            rate.get_or_insert((r, t.topic.clone()));
            start.get_or_insert((t0, t.topic.clone()));
            n.get_or_insert((m, t.topic.clone()));
            let TopicRead {
                names,
                units,
                columns,
                indices,
                ..
            } = t;
            let k = names.len();
            let idx = indices.unwrap_or_else(|| {
                let base = if any_indexed { usize::MAX / 2 } else { 0 } + next_free;
                (base..base + k).collect()
            });
            next_free += k;
            for ((name, unit), (col, i)) in names
                .into_iter()
                .zip(units)
                .zip(columns.into_iter().zip(idx))
            {
                placed.push((i, Channel::new(name, unit, col)));
            }
        }
        placed.sort_by_key(|(i, _)| *i);
        let (r, _) = rate.unwrap_or((1.0, String::new()));
        let (t0, _) = start.unwrap_or((0, String::new()));
        let mut log = Log::new(r, t0, placed.into_iter().map(|(_, c)| c).collect())?;
        log.metadata = self.metadata.unwrap_or_default();
        Ok(log)
    }
}

/// Rate \[Hz\] from log times \[ns\]: the nominal rate of the least-squares fit (as for CSV).
fn infer_rate(times: &[u64]) -> std::result::Result<f64, String> {
    if times.len() < 2 {
        return Err("cannot infer a sample rate from fewer than two messages".into());
    }
    if let Some(i) = (1..times.len()).find(|&i| times[i] < times[i - 1]) {
        return Err(format!(
            "message {i} has a log time before the previous message's"
        ));
    }
    if times[times.len() - 1] == times[0] {
        return Err("log times do not advance".into());
    }
    let rel: Vec<f64> = times
        .iter()
        .map(|&t| (t - times[0]) as f64 * 1e-9)
        .collect();
    crate::log::nominal_rate(&rel).ok_or_else(|| "cannot infer a sample rate".to_string())
}

/// Every time within half a period of the uniform grid from `t0` at `rate`, in integer
/// nanoseconds (an `f64` of a Unix time in ns is only good to 512 ns).
fn check_grid(times: &[u64], t0: u64, rate: f64) -> std::result::Result<(), String> {
    check_grid_from(times, 0, t0, rate)
}

/// [`check_grid`] of messages `first..first + times.len()`.
fn check_grid_from(
    times: &[u64],
    first: usize,
    t0: u64,
    rate: f64,
) -> std::result::Result<(), String> {
    let half = 0.5e9 / rate;
    for (k, &t) in times.iter().enumerate() {
        let i = first + k;
        let offset = (i as f64 * 1e9 / rate).round();
        let expected = (offset < u64::MAX as f64)
            .then(|| t0.checked_add(offset as u64))
            .flatten()
            .ok_or_else(|| format!("message {i}: the grid time overflows u64 ns"))?;
        if t.abs_diff(expected) as f64 > half {
            return Err(format!(
                "message {i} has log time {t} ns, more than half a period from the uniform \
                 grid ({expected} ns at {rate} Hz)"
            ));
        }
    }
    Ok(())
}

/// Reads the records of one chunk record (`record`: opcode, length and body, as in the
/// file), validating the chunk CRC before any record is used and bounding every allocation by
/// `limit` bytes.
fn read_chunk(record: &[u8], limit: usize, here: u64, state: &mut State) -> Result<()> {
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_skip_start_magic(true)
            .with_skip_end_magic(true)
            .with_validate_chunk_crcs(true)
            .with_prevalidate_chunk_crcs(true)
            .with_record_length_limit(limit),
    );
    let mut fed = 0usize;
    while let Some(event) = reader.next_event() {
        match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let n = need.min(record.len() - fed);
                reader.insert(n).copy_from_slice(&record[fed..fed + n]);
                reader.notify_read(n); // 0 at the end: EOF
                fed += n;
            }
            Ok(LinearReadEvent::Record { data, opcode }) => {
                chunk_record(opcode, data, here, state)?;
            }
            Err(e) => return Err(mcap_err(here, "chunk", e)),
        }
    }
    Ok(())
}

/// The records of an uncompressed or zstd chunk (the files this crate writes, and most
/// others), decompressed in one call into `buf` (its capacity bounded by the declared
/// size, which [`check_chunk_sizes`] bounded), the CRC of the records checked before any
/// is used (when the writer computed it: 0 means none, MCAP specification "Chunk"), each
/// record's length checked against the bytes left. The same records and checks as
/// [`read_chunk`]'s `mcap` linear reader, without its two copies of the chunk (the framed
/// record and the reader's buffer) and its per-record events.
fn read_chunk_records(
    header: &mcap::records::ChunkHeader,
    compressed: &[u8],
    here: u64,
    state: &mut State,
    buf: &mut Vec<u8>,
) -> Result<()> {
    let bad = |reason: String| Error::format(FORMAT, here, format!("chunk: {reason}"));
    let declared = usize::try_from(header.uncompressed_size)
        .map_err(|_| bad(format!("{} uncompressed bytes", header.uncompressed_size)))?;
    let records: &[u8] = if header.compression.is_empty() {
        compressed
    } else {
        buf.clear();
        buf.try_reserve_exact(declared)
            .map_err(|e| bad(format!("{declared} uncompressed bytes: {e}")))?;
        buf.resize(declared, 0);
        let n = zstd::bulk::decompress_to_buffer(compressed, &mut buf[..]).map_err(|e| {
            bad(format!(
                "zstd: {e} (declared {declared} uncompressed bytes)"
            ))
        })?;
        if n != declared {
            return Err(bad(format!(
                "decompressed to {n} bytes, the header declares {declared}"
            )));
        }
        &buf[..]
    };
    if header.uncompressed_crc != 0 {
        let crc = crc32fast::hash(records);
        if crc != header.uncompressed_crc {
            return Err(bad(format!(
                "CRC of the records 0x{crc:08X}, the header says 0x{:08X}",
                header.uncompressed_crc
            )));
        }
    }
    let mut pos = 0usize;
    while pos < records.len() {
        let Some((head, rest)) = records[pos..].split_first_chunk::<9>() else {
            return Err(bad(format!(
                "a record header cut at byte {pos} of {}",
                records.len()
            )));
        };
        let opcode = head[0];
        let mut len = [0u8; 8];
        len.copy_from_slice(&head[1..]);
        let len = u64::from_le_bytes(len);
        let body = usize::try_from(len)
            .ok()
            .and_then(|n| rest.get(..n))
            .ok_or_else(|| {
                bad(format!(
                    "record 0x{opcode:02X} at byte {pos} declares {len} bytes, {} are left",
                    rest.len()
                ))
            })?;
        pos += 9 + body.len();
        chunk_record(opcode, body, here, state)?;
    }
    Ok(())
}

/// One record of a chunk (opcode and body): the records the log needs are checked and
/// handed to `state`, the others skipped.
fn chunk_record(opcode: u8, body: &[u8], here: u64, state: &mut State) -> Result<()> {
    if !NEEDED.contains(&opcode) {
        return Ok(());
    }
    check_record_lengths(opcode, body).map_err(|e| {
        Error::format(
            FORMAT,
            here,
            format!("in the chunk at this offset: record 0x{opcode:02X}: {e}"),
        )
    })?;
    let rec = match message_record(opcode, body) {
        Some(rec) => rec,
        None => mcap::parse_record(opcode, body)
            .map_err(|e| mcap_err(here, format_args!("chunk: record 0x{opcode:02X}"), e))?,
    };
    state.record(rec, here, true)
}

/// A message record (opcode 0x05: channel id u16, sequence u32, log and publish times u64,
/// little-endian, then the data; MCAP specification "Message") parsed by hand: the
/// `mcap` crate's generic record parser was a tenth of reading a lap log, one message per
/// sample and topic. `None` for other records and for a body too short for the header
/// (which the crate's parser then reports).
fn message_record(opcode: u8, body: &[u8]) -> Option<mcap::records::Record<'_>> {
    if opcode != op::MESSAGE {
        return None;
    }
    let (h, data) = body.split_first_chunk::<22>()?;
    let u64_at = |i: usize| {
        let mut b = [0u8; 8];
        b.copy_from_slice(&h[i..i + 8]);
        u64::from_le_bytes(b)
    };
    Some(mcap::records::Record::Message {
        header: mcap::records::MessageHeader {
            channel_id: u16::from_le_bytes([h[0], h[1]]),
            sequence: u32::from_le_bytes([h[2], h[3], h[4], h[5]]),
            log_time: u64_at(6),
            publish_time: u64_at(14),
        },
        data: std::borrow::Cow::Borrowed(data),
    })
}

/// The records the reader parses; the others (indexes, statistics, attachments, summary
/// offsets, data end, unknown opcodes) are skipped unparsed (their CRC is still checked by
/// the record reader as part of the data or summary section).
const NEEDED: [u8; 7] = [
    op::HEADER,
    op::FOOTER,
    op::SCHEMA,
    op::CHANNEL,
    op::MESSAGE,
    op::CHUNK,
    op::METADATA,
];

/// A cursor over a record body that checks each untrusted length field against the bytes
/// actually left, before the `mcap` crate's parser sees the record: that parser (binrw
/// 0.15) reserves a string's or byte array's declared length before reading it, so a
/// corrupt length such as a chunk whose compression-string length is `0xBC000000` made it
/// reserve 3.15 GB for a file of a few hundred bytes.
struct Lengths<'a> {
    body: &'a [u8],
    pos: usize,
}

impl Lengths<'_> {
    fn left(&self, end: usize) -> usize {
        end.saturating_sub(self.pos)
    }

    fn fixed(&mut self, n: usize, what: &str, end: usize) -> std::result::Result<(), String> {
        if n > self.left(end) {
            return Err(format!(
                "{what}: needs {n} bytes, {} left in the record",
                self.left(end)
            ));
        }
        self.pos += n;
        Ok(())
    }

    fn u32(&mut self, what: &str, end: usize) -> std::result::Result<u64, String> {
        let start = self.pos;
        self.fixed(4, what, end)?;
        let b: [u8; 4] = self.body[start..start + 4]
            .try_into()
            .map_err(|_| what.to_string())?;
        Ok(u64::from(u32::from_le_bytes(b)))
    }

    fn u64(&mut self, what: &str, end: usize) -> std::result::Result<u64, String> {
        let start = self.pos;
        self.fixed(8, what, end)?;
        let b: [u8; 8] = self.body[start..start + 8]
            .try_into()
            .map_err(|_| what.to_string())?;
        Ok(u64::from_le_bytes(b))
    }

    /// A `u32` length and that many bytes, within `end`.
    fn sized(&mut self, what: &str, end: usize) -> std::result::Result<(), String> {
        let n = self.u32(&format!("{what} length"), end)?;
        if n > self.left(end) as u64 {
            return Err(format!(
                "{what} length {n} (0x{n:X}) exceeds the {} bytes left in the record",
                self.left(end)
            ));
        }
        self.pos += n as usize;
        Ok(())
    }

    /// A string map: a `u32` byte length, then key and value strings within it.
    fn map(&mut self, what: &str) -> std::result::Result<(), String> {
        let all = self.body.len();
        let n = self.u32(&format!("{what} length"), all)?;
        if n > self.left(all) as u64 {
            return Err(format!(
                "{what} length {n} (0x{n:X}) exceeds the {} bytes left in the record",
                self.left(all)
            ));
        }
        let end = self.pos + n as usize;
        while self.pos < end {
            self.sized(&format!("{what} key"), end)?;
            self.sized(&format!("{what} value"), end)?;
        }
        Ok(())
    }
}

/// Checks the length fields of a record that [`NEEDED`] lists (MCAP spec, "Records": the
/// layouts of header, schema, channel, chunk and metadata records; footer and message have
/// none that allocate).
fn check_record_lengths(opcode: u8, body: &[u8]) -> std::result::Result<(), String> {
    let mut c = Lengths { body, pos: 0 };
    let all = body.len();
    match opcode {
        op::HEADER => {
            c.sized("profile", all)?;
            c.sized("library", all)?;
        }
        op::SCHEMA => {
            c.fixed(2, "schema id", all)?;
            c.sized("schema name", all)?;
            c.sized("schema encoding", all)?;
            c.sized("schema data", all)?;
        }
        op::CHANNEL => {
            c.fixed(4, "channel and schema ids", all)?;
            c.sized("topic", all)?;
            c.sized("message encoding", all)?;
            c.map("channel metadata")?;
        }
        op::CHUNK => {
            c.fixed(28, "chunk times, size and CRC", all)?;
            c.sized("compression string", all)?;
            let n = c.u64("compressed size", all)?;
            if n > c.left(all) as u64 {
                return Err(format!(
                    "compressed size {n} exceeds the {} bytes left in the record",
                    c.left(all)
                ));
            }
        }
        op::METADATA => {
            c.sized("metadata name", all)?;
            c.map("metadata")?;
        }
        _ => {}
    }
    Ok(())
}

/// Largest uncompressed chunk accepted \[bytes\]. Writers target about 1 MiB.
const MAX_CHUNK_BYTES: u64 = 256 << 20;

/// Rejects a chunk header whose uncompressed size cannot be right, before the chunk reader
/// allocates that size: mcap 0.26's `ChunkReader` reserves `uncompressed_size` bytes up front,
/// so a corrupted size aborts the process on allocation failure (this reader reads chunks
/// through [`read_chunk`] with a record-length limit, and checks the size first). No zstd frame expands more
/// than 32768:1 (a 128 KiB RLE block from 4 bytes), lz4 far less; an uncompressed chunk is
/// its own size.
fn check_chunk_sizes(header: &mcap::records::ChunkHeader, offset: u64) -> Result<()> {
    let (c, u) = (header.compressed_size, header.uncompressed_size);
    let ok = if header.compression.is_empty() {
        u == c
    } else {
        u <= c.saturating_mul(32_768).saturating_add(4096) && u <= MAX_CHUNK_BYTES
    };
    if ok {
        Ok(())
    } else {
        Err(Error::format(
            FORMAT,
            offset,
            format!(
                "chunk declares {u} uncompressed bytes for {c} {} bytes: corrupt chunk header",
                if header.compression.is_empty() {
                    "uncompressed"
                } else {
                    &header.compression
                }
            ),
        ))
    }
}

/// Reads an MCAP file held in memory (see the module docs).
pub fn read_mcap_bytes(bytes: &[u8]) -> Result<Log> {
    read_mcap_stream(bytes, bytes.len() as u64)
}

/// Reads an MCAP file of `len` bytes from `src` as a stream (issue 16: the file is never
/// held whole in memory beside the log decoded from it; the reader holds one record - at
/// most one chunk - at a time).
fn read_mcap_stream<R: Read>(src: R, len: u64) -> Result<Log> {
    let mut pump = Pump::new(src, len)?;
    let mut state = State::default();
    while pump.step(&mut state)? {}
    pump.finished(&state)?;
    state.finish(pump.offset)
}

/// The record pump of the readers: one record (a chunk with its messages, or a record
/// outside chunks) per [`Pump::step`], from a byte source read in pieces.
struct Pump<R: Read> {
    src: R,
    reader: LinearReader,
    /// Byte offset of the next record: the reader yields records in file order, each
    /// framed as opcode (1) + length (8) + body.
    offset: u64,
    /// Bytes read ahead while checking the magic, fed to the reader first.
    head: Vec<u8>,
    fed: u64,
    record: Vec<u8>,
}

impl<R: Read> Pump<R> {
    fn new(mut src: R, len: u64) -> Result<Self> {
        let limit = usize::try_from(len).unwrap_or(usize::MAX);
        let reader = LinearReader::new_with_options(
            LinearReaderOptions::default()
                .with_emit_chunks(true)
                .with_validate_data_section_crc(true)
                .with_validate_summary_section_crc(true)
                .with_record_length_limit(limit),
        );
        let mut magic = [0u8; 8];
        let got = read_full(&mut src, &mut magic).map_err(|e| Error::InvalidLog(e.to_string()))?;
        if got < mcap::MAGIC.len() || magic[..] != mcap::MAGIC[..] {
            return Err(Error::format(
                FORMAT,
                0,
                "not an MCAP file: bad or missing magic",
            ));
        }
        Ok(Self {
            src,
            reader,
            offset: mcap::MAGIC.len() as u64,
            head: magic[..got].to_vec(),
            fed: 0,
            record: Vec::new(),
        })
    }

    /// Handles the next record into `state`; `false` once the file has ended.
    fn step(&mut self, state: &mut State) -> Result<bool> {
        while let Some(event) = self.reader.next_event() {
            match event {
                Ok(LinearReadEvent::ReadRequest(need)) => {
                    let buf = self.reader.insert(need);
                    let mut n = self.head.len().min(buf.len());
                    buf[..n].copy_from_slice(&self.head[..n]);
                    self.head.drain(..n);
                    if n < buf.len() {
                        n += read_full(&mut self.src, &mut buf[n..])
                            .map_err(|e| Error::InvalidLog(e.to_string()))?;
                    }
                    if n == 0 {
                        return Err(Error::format(
                            FORMAT,
                            self.offset,
                            format!(
                                "truncated: the file ends at byte {} inside or before the \
                                 record at this offset (no footer and closing magic)",
                                self.fed
                            ),
                        ));
                    }
                    self.reader.notify_read(n);
                    self.fed += n as u64;
                }
                Ok(LinearReadEvent::Record { data, opcode }) => {
                    let here = self.offset;
                    self.offset += 9 + data.len() as u64;
                    if !NEEDED.contains(&opcode) {
                        continue;
                    }
                    check_record_lengths(opcode, data).map_err(|e| {
                        Error::format(FORMAT, here, format!("record 0x{opcode:02X}: {e}"))
                    })?;
                    let rec = mcap::parse_record(opcode, data)
                        .map_err(|e| mcap_err(here, format_args!("record 0x{opcode:02X}"), e))?;
                    match rec {
                        Record::Chunk { header, data }
                            if header.compression.is_empty() || header.compression == "zstd" =>
                        {
                            check_chunk_sizes(&header, here)?;
                            read_chunk_records(&header, &data, here, state, &mut self.record)?;
                        }
                        Record::Chunk { header, .. } => {
                            check_chunk_sizes(&header, here)?;
                            // the chunk record as framed in the file: opcode, length, body
                            let record = &mut self.record;
                            record.clear();
                            record.push(opcode);
                            record.extend_from_slice(&(data.len() as u64).to_le_bytes());
                            record.extend_from_slice(data);
                            let limit = usize::try_from(header.uncompressed_size)
                                .unwrap_or(usize::MAX)
                                .max(record.len());
                            read_chunk(record, limit, here, state)?;
                        }
                        other => state.record(other, here, false)?,
                    }
                    return Ok(true);
                }
                Err(e) => return Err(mcap_err(self.offset, "record", e)),
            }
        }
        Ok(false)
    }

    /// The end of a complete file: its footer was read.
    fn finished(&self, state: &State) -> Result<()> {
        if !state.seen_footer {
            return Err(Error::format(
                FORMAT,
                self.offset,
                "truncated: no footer record",
            ));
        }
        Ok(())
    }
}

/// An MCAP log read as a stream of rows of chosen channels (issue 16: a log is never held
/// whole; memory is bounded by one chunk and the rows not yet complete on every topic).
///
/// [`McapRows::open`] reads the records up to the first messages: every channel must be
/// declared by then (our files declare them all before the first chunk; files of the `mcap`
/// crate's writer declare each channel just before its first message, which for a log on a
/// uniform grid is within the first sample). Every topic read must carry the
/// `telemetry.sample_rate_hz` metadata of our files ([`McapRows::streamable`] says why a file
/// cannot be streamed; read it whole with [`read_mcap_file`] then). The checks of the
/// whole-file reader are kept: every message on the uniform grid, the same rate, start and
/// sample count on every topic read, declared counts, CRCs, a footer at the end.
///
/// ```
/// use telemetry::{Channel, Log, mcap_log};
/// let log = Log::new(100.0, 0, vec![
///     Channel::new("a", "m", vec![1.0, 2.0, 3.0]),
///     Channel::new("b", "N", vec![4.0, 5.0, 6.0]),
/// ])?;
/// let bytes = mcap_log::to_mcap_bytes(&log, &mcap_log::McapOptions::default())?;
/// let mut rows = mcap_log::McapRows::open(&bytes[..], bytes.len() as u64)?;
/// rows.streamable().unwrap();
/// rows.select(&["b", "a"])?;
/// let mut out = Vec::new();
/// while rows.next_rows(&mut out)? > 0 {}
/// assert_eq!(out, [4.0, 1.0, 5.0, 2.0, 6.0, 3.0]);
/// # Ok::<(), telemetry::Error>(())
/// ```
pub struct McapRows<R: Read> {
    pump: Pump<R>,
    state: State,
    /// Topics declared when opened.
    topics: usize,
    /// Per selected channel: (topic, field).
    selected: Vec<(usize, usize)>,
    /// Per topic: rows handed out so far, and the grid's start \[ns\] once known.
    emitted: Vec<usize>,
    start: Vec<Option<u64>>,
    ended: bool,
}

impl<R: Read> McapRows<R> {
    /// Opens the file (`len` bytes) and reads up to its first messages.
    pub fn open(src: R, len: u64) -> Result<Self> {
        let mut pump = Pump::new(src, len)?;
        let mut state = State::default();
        let mut ended = false;
        while !state.topics.iter().any(|t| !t.times.is_empty()) {
            if !pump.step(&mut state)? {
                ended = true;
                break;
            }
        }
        let topics = state.topics.len();
        Ok(Self {
            pump,
            state,
            topics,
            selected: Vec::new(),
            emitted: vec![0; topics],
            start: vec![None; topics],
            ended,
        })
    }

    /// `Err` with the reason when the file cannot be read as a stream (no readable
    /// topic, a topic without the `telemetry.sample_rate_hz` metadata, topics of
    /// different rates).
    pub fn streamable(&self) -> std::result::Result<(), String> {
        let read: Vec<&TopicRead> = self
            .state
            .topics
            .iter()
            .filter(|t| t.wire.is_some())
            .collect();
        if read.is_empty() {
            return Err("no topic with JSON or telemetry protobuf messages".into());
        }
        let mut rate = None;
        for t in read {
            let Some(r) = t.rate else {
                return Err(format!(
                    "topic {} has no {KEY_RATE} metadata (its rate would be inferred from every message)",
                    t.topic
                ));
            };
            if rate.is_some_and(|q: f64| q.to_bits() != r.to_bits()) {
                return Err(format!("topic {} has another sample rate", t.topic));
            }
            rate = Some(r);
        }
        Ok(())
    }

    /// The log's channels (names, units, order, rate and start as [`read_mcap_file`] gives
    /// them) without samples, for channel maps and messages.
    pub fn header(&self) -> Result<Log> {
        let mut channels: Vec<(usize, Channel)> = Vec::new();
        let mut next_free = 0usize;
        let read = self.state.topics.iter().filter(|t| t.wire.is_some());
        let any_indexed = self
            .state
            .topics
            .iter()
            .any(|t| t.wire.is_some() && t.indices.is_some());
        let (mut rate, mut t0) = (None, None);
        for t in read {
            let k = t.names.len();
            let idx = t.indices.clone().unwrap_or_else(|| {
                let base = if any_indexed { usize::MAX / 2 } else { 0 } + next_free;
                (base..base + k).collect()
            });
            next_free += k;
            for ((name, unit), i) in t.names.iter().zip(&t.units).zip(idx) {
                channels.push((i, Channel::new(name.clone(), unit.clone(), Vec::new())));
            }
            rate = rate.or(t.rate);
            t0 = t0.or(t.start).or(t.times.first().copied());
        }
        channels.sort_by_key(|(i, _)| *i);
        let rate = rate.ok_or_else(|| {
            Error::format(FORMAT, self.pump.offset, "no topic declares a sample rate")
        })?;
        let mut log = Log::new(
            rate,
            t0.unwrap_or(0),
            channels.into_iter().map(|(_, c)| c).collect(),
        )?;
        log.metadata = self.state.metadata.clone().unwrap_or_default();
        Ok(log)
    }

    /// The sample count the file declares (`telemetry.samples`), when it does.
    pub fn declared_samples(&self) -> Option<usize> {
        self.state
            .topics
            .iter()
            .filter(|t| t.wire.is_some())
            .find_map(|t| t.samples)
    }

    /// Chooses the channels [`McapRows::next_rows`] gives, in this order; topics without a
    /// chosen channel are no longer decoded. Errors: a name that is not a channel.
    pub fn select(&mut self, names: &[&str]) -> Result<()> {
        let mut sel = Vec::with_capacity(names.len());
        for name in names {
            let hit = self.state.topics.iter().enumerate().find_map(|(ti, t)| {
                (t.wire.is_some())
                    .then(|| t.names.iter().position(|n| n == name).map(|f| (ti, f)))
                    .flatten()
            });
            match hit {
                Some(h) => sel.push(h),
                None => {
                    return Err(Error::MissingChannel {
                        name: name.to_string(),
                        available: self
                            .header()?
                            .channels()
                            .iter()
                            .map(|c| c.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", "),
                    });
                }
            }
        }
        for (ti, t) in self.state.topics.iter_mut().enumerate() {
            if !sel.iter().any(|(s, _)| *s == ti) {
                t.wire = None;
                t.columns.iter_mut().for_each(Vec::clear);
                t.times.clear();
            }
        }
        self.selected = sel;
        Ok(())
    }

    /// Appends the next complete rows (row-major, the selected channels in their order) to
    /// `out` and returns how many; 0 once the log has ended (after the end-of-file checks).
    pub fn next_rows(&mut self, out: &mut Vec<f64>) -> Result<usize> {
        loop {
            let active: Vec<usize> = self.active_topics();
            let ready = active
                .iter()
                .map(|&ti| self.state.topics[ti].times.len())
                .min()
                .unwrap_or(0);
            if ready > 0 {
                self.emit(&active, ready, out)?;
                return Ok(ready);
            }
            if self.ended {
                return self.end(&active).map(|()| 0);
            }
            if !self.pump.step(&mut self.state)? {
                self.ended = true;
            }
            if self.state.topics.len() != self.topics {
                return Err(Error::format(
                    FORMAT,
                    self.pump.offset,
                    "a channel is declared after the first messages: read this file whole",
                ));
            }
        }
    }

    fn active_topics(&self) -> Vec<usize> {
        let mut v: Vec<usize> = self.selected.iter().map(|(t, _)| *t).collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    fn emit(&mut self, active: &[usize], ready: usize, out: &mut Vec<f64>) -> Result<()> {
        let end = self.pump.offset;
        for &ti in active {
            let t = &self.state.topics[ti];
            let rate = t.rate.ok_or_else(|| {
                Error::format(
                    FORMAT,
                    end,
                    format!("topic {}: no {KEY_RATE} metadata", t.topic),
                )
            })?;
            let t0 =
                *self.start[ti].get_or_insert(t.start.or(t.times.first().copied()).unwrap_or(0));
            check_grid_from(&t.times[..ready], self.emitted[ti], t0, rate)
                .map_err(|e| Error::format(FORMAT, end, format!("topic {}: {e}", t.topic)))?;
        }
        out.reserve(ready * self.selected.len());
        for i in 0..ready {
            for &(ti, f) in &self.selected {
                out.push(self.state.topics[ti].columns[f][i]);
            }
        }
        for &ti in active {
            let t = &mut self.state.topics[ti];
            t.times.drain(..ready);
            t.columns.iter_mut().for_each(|c| {
                c.drain(..ready);
            });
            self.emitted[ti] += ready;
        }
        Ok(())
    }

    fn end(&self, active: &[usize]) -> Result<()> {
        self.pump.finished(&self.state)?;
        let end = self.pump.offset;
        let mut n: Option<(usize, &str)> = None;
        for &ti in active {
            let t = &self.state.topics[ti];
            let m = self.emitted[ti] + t.times.len();
            t.check_declared_count(m, end)?;
            if let Some((p, other)) = n
                && p != m
            {
                return Err(Error::format(
                    FORMAT,
                    end,
                    format!("topic {} and topic {other} differ in sample count", t.topic),
                ));
            }
            n = Some((m, &t.topic));
        }
        Ok(())
    }
}

/// Opens the MCAP file at `path` as a stream of rows ([`McapRows`]); errors name the file.
pub fn open_mcap_rows(path: &Path) -> Result<McapRows<std::io::BufReader<std::fs::File>>> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let len = file.metadata().map_err(|e| Error::io(path, e))?.len();
    McapRows::open(std::io::BufReader::with_capacity(1 << 20, file), len)
        .map_err(|e| e.in_file(path))
}

/// Reads into `buf` until it is full or the source ends; the bytes read.
fn read_full<R: Read>(src: &mut R, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match src.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mcap::records::MessageHeader;

    /// The hand-parsed message record is the `mcap` crate's, field for field (the debug
    /// forms compared), for data of several lengths; a body shorter than the 22-byte header
    /// is left to the crate's parser (which refuses it); other opcodes are not parsed here.
    #[test]
    fn message_records_are_parsed_as_the_mcap_crate_does() {
        for len in [0usize, 1, 9, 300] {
            let mut body = Vec::new();
            body.extend_from_slice(&0xBEEFu16.to_le_bytes());
            body.extend_from_slice(&0x0102_0304u32.to_le_bytes());
            body.extend_from_slice(&0x1122_3344_5566_7788u64.to_le_bytes());
            body.extend_from_slice(&0x99AA_BBCC_DDEE_FF00u64.to_le_bytes());
            body.extend((0..len).map(|i| (i * 7) as u8));
            let ours = message_record(op::MESSAGE, &body).unwrap();
            let theirs = mcap::parse_record(op::MESSAGE, &body).unwrap();
            assert_eq!(format!("{ours:?}"), format!("{theirs:?}"), "{len} bytes");
        }
        assert!(message_record(op::MESSAGE, &[0u8; 21]).is_none());
        assert!(mcap::parse_record(op::MESSAGE, &[0u8; 21]).is_err());
        assert!(message_record(op::CHANNEL, &[0u8; 40]).is_none());
    }

    fn demo() -> Log {
        let n = 50;
        let mut log = Log::new(
            1600.0,
            1_700_000_000_000_000_000,
            vec![
                Channel::new(
                    "a_x",
                    "m/s^2",
                    (0..n).map(|i| (i as f64 * 0.37).sin()).collect(),
                ),
                Channel::new(
                    "truth/N_f",
                    "N",
                    (0..n).map(|i| 800.0 + i as f64 / 3.0).collect(),
                ),
                Channel::new(
                    "fork \"q\"",
                    "m",
                    (0..n).map(|i| -(i as f64) * 1e-300).collect(),
                ),
                Channel::new(
                    "truth/N_r",
                    "N",
                    (0..n).map(|i| 1e20 / (i as f64 + 1.0)).collect(),
                ),
            ],
        )
        .unwrap();
        log.metadata
            .insert(crate::CONFIG_KEY.into(), "a = 1\n[b]\nc = \"x\"\n".into());
        log
    }

    fn json() -> McapOptions {
        McapOptions {
            encoding: McapEncoding::Json,
            ..McapOptions::default()
        }
    }

    /// Rows streamed from small chunks (many per file) equal the whole log's samples in
    /// both encodings and precisions; the end-of-file check of the whole-file reader holds
    /// (a truncated file is an error); a name not in the log is
    /// refused listing the channels.
    #[test]
    fn rows_streamed_in_small_chunks_equal_the_whole_log() {
        let log = demo();
        for (encoding, precision) in [
            (McapEncoding::Protobuf, McapPrecision::Double),
            (McapEncoding::Protobuf, McapPrecision::Single),
            (McapEncoding::Json, McapPrecision::Double),
        ] {
            let opt = McapOptions {
                encoding,
                precision,
                chunk_size: 256,
                ..McapOptions::default()
            };
            let bytes = to_mcap_bytes(&log, &opt).unwrap();
            let whole = read_mcap_bytes(&bytes).unwrap();
            let mut rows = McapRows::open(&bytes[..], bytes.len() as u64).unwrap();
            rows.streamable().unwrap();
            let header = rows.header().unwrap();
            assert_eq!(header.sample_rate_hz(), whole.sample_rate_hz());
            assert_eq!(header.start_time_ns(), whole.start_time_ns());
            assert_eq!(header.metadata, whole.metadata);
            let names: Vec<&str> = header.channels().iter().map(|c| c.name.as_str()).collect();
            let want: Vec<&str> = whole.channels().iter().map(|c| c.name.as_str()).collect();
            assert_eq!(names, want);
            rows.select(&["truth/N_r", "a_x"]).unwrap();
            let (mut out, mut calls) = (Vec::new(), 0);
            while rows.next_rows(&mut out).unwrap() > 0 {
                calls += 1;
            }
            assert!(calls > 1, "{encoding:?}: more than one chunk");
            let (nr, ax) = (
                whole.samples("truth/N_r").unwrap(),
                whole.samples("a_x").unwrap(),
            );
            assert_eq!(out.len(), 2 * whole.len());
            for i in 0..whole.len() {
                assert_eq!(out[2 * i].to_bits(), nr[i].to_bits());
                assert_eq!(out[2 * i + 1].to_bits(), ax[i].to_bits());
            }
            // truncated: named at the end, never a silent short log
            let cut = &bytes[..bytes.len() * 2 / 3];
            let mut rows = McapRows::open(cut, cut.len() as u64).unwrap();
            rows.select(&["a_x"]).unwrap();
            let mut out = Vec::new();
            let err = loop {
                match rows.next_rows(&mut out) {
                    Ok(0) => panic!("a truncated file read to its end"),
                    Ok(_) => {}
                    Err(e) => break e.to_string(),
                }
            };
            assert!(err.contains("truncated"), "{err}");
            let mut rows = McapRows::open(&bytes[..], bytes.len() as u64).unwrap();
            let err = rows.select(&["a_y"]).unwrap_err().to_string();
            assert!(err.contains("a_y") && err.contains("truth/N_f"), "{err}");
        }
    }

    #[test]
    fn a_file_streamed_from_disk_reads_as_from_memory_and_truncation_is_named() {
        let log = demo();
        let bytes = to_mcap_bytes(&log, &McapOptions::default()).unwrap();
        let dir = std::env::temp_dir().join(format!("telemetry-stream-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.mcap");
        std::fs::write(&p, &bytes).unwrap();
        assert_eq!(read_mcap_file(&p).unwrap(), log);
        // every truncation: the same error from the file as from the bytes (plus its name)
        for cut in [
            0,
            5,
            8,
            9,
            40,
            bytes.len() / 2,
            bytes.len() - 9,
            bytes.len() - 1,
        ] {
            std::fs::write(&p, &bytes[..cut]).unwrap();
            let from_file = read_mcap_file(&p).unwrap_err().to_string();
            let from_bytes = read_mcap_bytes(&bytes[..cut]).unwrap_err().to_string();
            let from_bytes = from_bytes.strip_prefix("<bytes>: ").unwrap_or(&from_bytes);
            assert!(
                from_file.contains(from_bytes),
                "{cut}: {from_file} / {from_bytes}"
            );
            assert!(from_file.contains("a.mcap"), "{from_file}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn provenance_is_its_own_metadata_record_and_not_read_into_the_log() {
        let log = demo();
        let opts = McapOptions {
            provenance: BTreeMap::from([
                ("tool".to_string(), "suspension 0.1.0".to_string()),
                ("config_sha256".to_string(), "ab".repeat(32)),
            ]),
            ..McapOptions::default()
        };
        let bytes = to_mcap_bytes(&log, &opts).unwrap();
        // Read by an independent reader (the mcap crate): two metadata records, indexed.
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        let mut by_name = BTreeMap::new();
        for idx in &summary.metadata_indexes {
            let m = mcap::read::metadata(&bytes, idx).unwrap();
            by_name.insert(m.name.clone(), m.metadata);
        }
        assert_eq!(by_name.len(), 2);
        assert_eq!(by_name[PROVENANCE_METADATA_NAME], opts.provenance);
        assert_eq!(by_name[METADATA_NAME], log.metadata);
        // Our reader gives back exactly the log: the provenance describes the file.
        assert_eq!(read_mcap_bytes(&bytes).unwrap(), log);
        // Without provenance the file is the one written before the option existed.
        let plain = to_mcap_bytes(&log, &McapOptions::default()).unwrap();
        let summary = mcap::Summary::read(&plain).unwrap().unwrap();
        assert_eq!(summary.metadata_indexes.len(), 1);
    }

    #[test]
    fn round_trip_every_compression_is_bit_exact_and_keeps_order() {
        let log = demo();
        for (compression, encoding) in [
            McapCompression::Zstd,
            McapCompression::Lz4,
            McapCompression::None,
        ]
        .into_iter()
        .flat_map(|c| [(c, McapEncoding::Protobuf), (c, McapEncoding::Json)])
        {
            let opts = McapOptions {
                compression,
                encoding,
                ..McapOptions::default()
            };
            let back = read_mcap_bytes(&to_mcap_bytes(&log, &opts).unwrap()).unwrap();
            assert_eq!(back, log, "{compression:?}");
            for (a, b) in back.channels().iter().zip(log.channels()) {
                assert!(
                    a.samples
                        .iter()
                        .zip(&b.samples)
                        .all(|(x, y)| x.to_bits() == y.to_bits())
                );
            }
        }
    }

    proptest::proptest! {
        #[test]
        fn round_trip_any_finite_values_and_names(
            values in proptest::collection::vec(
                proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO,
                0..40,
            ),
            name in "[a-zA-Z0-9_ \"\\\\é°]{1,12}",
            group in proptest::option::of("[a-z]{1,6}"),
            rate in 0.001f64..1e6,
            start in 0u64..4_000_000_000_000_000_000,
        ) {
            let full = match &group { Some(g) => format!("{g}/{name}"), None => name.clone() };
            let rev: Vec<f64> = values.iter().rev().copied().collect();
            let log = Log::new(rate, start, vec![
                Channel::new(full, "m", values),
                Channel::new("other", "", rev),
            ]).unwrap();
            for opts in [McapOptions::default(), json()] {
                let back = read_mcap_bytes(&to_mcap_bytes(&log, &opts).unwrap()).unwrap();
                proptest::prop_assert_eq!(&back, &log);
            }
        }
    }

    #[test]
    fn grid_check_near_3e18_ns_at_1_mhz_is_exact() {
        // Regression: the grid check ran in f64, whose spacing at 3.3e18 ns is 512 ns, more
        // than half a period at 988.8 kHz (506 ns), and rejected a file it had written.
        let log = Log::new(
            988_813.777_990_113_5,
            3_318_741_256_734_517_505, // the case proptest shrank to
            vec![Channel::new("x", "", vec![0.0; 17])],
        )
        .unwrap();
        let back = read_mcap_bytes(&to_mcap_bytes(&log, &McapOptions::default()).unwrap());
        assert_eq!(back.unwrap(), log);
    }

    #[test]
    fn same_log_same_bytes() {
        let a = to_mcap_bytes(&demo(), &McapOptions::default()).unwrap();
        let b = to_mcap_bytes(&demo(), &McapOptions::default()).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn topics_and_messages_as_documented() {
        let bytes = to_mcap_bytes(&demo(), &json()).unwrap();
        let mut topics = BTreeMap::new();
        let mut first = BTreeMap::new();
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            *topics.entry(m.channel.topic.clone()).or_insert(0) += 1;
            assert_eq!(m.channel.message_encoding, "json");
            let s = m.channel.schema.as_ref().unwrap();
            assert_eq!(s.encoding, "jsonschema");
            first
                .entry(m.channel.topic.clone())
                .or_insert_with(|| (m.log_time, String::from_utf8(m.data.to_vec()).unwrap()));
        }
        assert_eq!(
            topics,
            BTreeMap::from([("/log".to_string(), 50), ("/truth".to_string(), 50)])
        );
        let (t, msg) = &first["/truth"];
        assert_eq!(*t, 1_700_000_000_000_000_000);
        assert_eq!(msg, r#"{"N_f":800.0,"N_r":1e+20}"#);
    }

    /// Every message of a protobuf file decoded by `prost-reflect` with the descriptor the
    /// file's own schema record holds (as Foxglove does), never with our reader: the
    /// `timestamp` is the log time, each field the channel's value, the comments carry units.
    fn decode_dynamically(bytes: &[u8], log: &Log, exact: bool) {
        use prost_reflect::{DescriptorPool, DynamicMessage, Value};
        let mut count = BTreeMap::new();
        for m in mcap::MessageStream::new(bytes).unwrap() {
            let m = m.unwrap();
            assert_eq!(m.channel.message_encoding, "protobuf");
            let schema = m.channel.schema.as_ref().unwrap();
            assert_eq!(schema.encoding, "protobuf");
            let pool = DescriptorPool::decode(schema.data.as_ref()).unwrap();
            let desc = pool.get_message_by_name(&schema.name).unwrap();
            let msg = DynamicMessage::decode(desc.clone(), m.data.as_ref()).unwrap();
            let ts = msg.get_field_by_name("timestamp").unwrap();
            let Value::Message(ts) = ts.as_ref() else {
                panic!("timestamp is not a message")
            };
            let seconds = ts.get_field_by_name("seconds").unwrap().as_i64().unwrap();
            let nanos = ts.get_field_by_name("nanos").unwrap().as_i32().unwrap();
            assert_eq!(
                seconds as u64 * 1_000_000_000 + nanos as u64,
                m.log_time,
                "{}",
                m.channel.topic
            );
            let i = count.entry(m.channel.topic.clone()).or_insert(0usize);
            let names: Vec<String> = serde_json::from_str(&m.channel.metadata[KEY_NAMES]).unwrap();
            // Field k + 2 is the k-th channel (by number: names may be sanitised).
            for (k, name) in names.iter().enumerate() {
                let field = desc.get_field(k as u32 + 2).unwrap();
                let v = msg.get_field(&field);
                let got = match v.as_ref() {
                    Value::F64(x) => *x,
                    Value::F32(x) => f64::from(*x),
                    other => panic!("{other:?}"),
                };
                let want = log.samples(name).unwrap()[*i];
                if exact {
                    assert_eq!(got.to_bits(), want.to_bits(), "{name}[{i}]");
                } else {
                    assert_eq!(got, f64::from(want as f32), "{name}[{i}]");
                }
            }
            *i += 1;
        }
        for t in count.values() {
            assert_eq!(*t, log.len());
        }
    }

    #[test]
    fn protobuf_messages_decode_with_the_schema_in_the_file() {
        let log = demo();
        let bytes = to_mcap_bytes(&log, &McapOptions::default()).unwrap();
        decode_dynamically(&bytes, &log, true);
        // Single precision: what an independent decoder reads is the value rounded to f32.
        let mut small = log.clone();
        small = Log::new(
            small.sample_rate_hz(),
            small.start_time_ns(),
            small
                .into_channels()
                .into_iter()
                .filter(|c| c.name != "truth/N_r" && c.name != "fork \"q\"")
                .collect(),
        )
        .unwrap();
        let single = McapOptions {
            precision: McapPrecision::Single,
            ..McapOptions::default()
        };
        let bytes = to_mcap_bytes(&small, &single).unwrap();
        decode_dynamically(&bytes, &small, false);
    }

    #[test]
    fn protobuf_schema_names_fields_and_units() {
        use prost_reflect::{DescriptorPool, FieldDescriptor, Kind};
        let kind = |f: &FieldDescriptor| match f.kind() {
            Kind::Message(m) => m.full_name().to_string(),
            Kind::Double => "double".into(),
            Kind::Float => "float".into(),
            k => format!("{k:?}"),
        };
        let bytes = to_mcap_bytes(&demo(), &McapOptions::default()).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        let mut schemas: Vec<(String, Vec<String>)> = Vec::new();
        for ch in summary.channels.values() {
            let s = ch.schema.as_ref().unwrap();
            let pool = DescriptorPool::decode(s.data.as_ref()).unwrap();
            let d = pool.get_message_by_name(&s.name).unwrap();
            let fields = d
                .fields()
                .map(|f| format!("{} {}", f.name(), kind(&f)))
                .collect();
            schemas.push((s.name.clone(), fields));
            // units in the field comments (source info of the file)
            let file = d.parent_file_descriptor_proto();
            let comments: Vec<&str> = file
                .source_code_info
                .as_ref()
                .unwrap()
                .location
                .iter()
                .filter_map(|l| l.leading_comments.as_deref())
                .collect();
            if ch.topic == "/truth" {
                assert!(comments.contains(&" truth/N_f [N]\n"), "{comments:?}");
            }
        }
        schemas.sort();
        assert_eq!(
            schemas,
            [
                (
                    "telemetry.Log".to_string(),
                    vec![
                        "timestamp google.protobuf.Timestamp".to_string(),
                        "a_x double".to_string(),
                        "fork__q_ double".to_string(),
                    ]
                ),
                (
                    "telemetry.Truth".to_string(),
                    vec![
                        "timestamp google.protobuf.Timestamp".to_string(),
                        "N_f double".to_string(),
                        "N_r double".to_string(),
                    ]
                ),
            ]
        );
    }

    #[test]
    fn single_precision_error_is_at_most_half_an_f32_ulp() {
        let log = demo();
        let small = Log::new(
            log.sample_rate_hz(),
            log.start_time_ns(),
            log.channels()
                .iter()
                .filter(|c| c.name != "fork \"q\"") // 1e-300 underflows f32: see below
                .cloned()
                .collect(),
        )
        .unwrap();
        let single = McapOptions {
            precision: McapPrecision::Single,
            ..McapOptions::default()
        };
        let back = read_mcap_bytes(&to_mcap_bytes(&small, &single).unwrap()).unwrap();
        for (a, b) in back.channels().iter().zip(small.channels()) {
            for (x, y) in a.samples.iter().zip(&b.samples) {
                // round to nearest binary32: relative error <= 2^-24 (normal range)
                assert!((x - y).abs() <= y.abs() * 2f64.powi(-24), "{x} {y}");
            }
        }
        // JSON at single precision: the shortest decimal of the f32, within the same bound.
        let json_single = McapOptions {
            encoding: McapEncoding::Json,
            ..single.clone()
        };
        // The decimal is within half an f32 ulp of the f32, which is within half an ulp of
        // the value: one ulp in all, 2^-23 relative.
        let back = read_mcap_bytes(&to_mcap_bytes(&small, &json_single).unwrap()).unwrap();
        for (a, b) in back.channels().iter().zip(small.channels()) {
            for (x, y) in a.samples.iter().zip(&b.samples) {
                assert!((x - y).abs() <= y.abs() * 2f64.powi(-23), "{x} {y}");
            }
        }
        // Beyond f32's range: an error, not an infinity.
        let big = Log::new(1.0, 0, vec![Channel::new("x", "", vec![1e39])]).unwrap();
        let e = to_mcap_bytes(&big, &single).unwrap_err();
        assert!(e.to_string().contains("32-bit"), "{e}");
    }

    /// MAGIC, an empty header record, then a chunk record whose compression-string length
    /// is `len` (record length consistent with a 40-byte body).
    fn chunk_with_compression_len(len: u32) -> Vec<u8> {
        let mut b = mcap::MAGIC.to_vec();
        b.push(op::HEADER);
        b.extend_from_slice(&8u64.to_le_bytes());
        b.extend_from_slice(&[0; 8]);
        b.push(op::CHUNK);
        b.extend_from_slice(&40u64.to_le_bytes());
        b.extend_from_slice(&[0; 28]); // start, end, uncompressed size, CRC
        b.extend_from_slice(&len.to_le_bytes());
        b.extend_from_slice(&0u64.to_le_bytes()); // compressed size
        b.extend_from_slice(&[0; 8]); // stands where a footer would
        b.extend_from_slice(mcap::MAGIC);
        b
    }

    #[test]
    fn huge_compression_string_length_is_rejected_before_any_allocation() {
        // Regression: a chunk whose compression-string length is 0xBC000000 made mcap's
        // record parser reserve 3.15 GB for this 80-byte file.
        let bytes = chunk_with_compression_len(0xBC00_0000);
        let e = read_mcap_bytes(&bytes).unwrap_err();
        assert_eq!(e.offset(), Some(25), "{e}");
        let s = e.to_string();
        assert!(
            s.contains(
                "compression string length 3154116608 (0xBC000000) exceeds the 8 bytes left"
            ),
            "{s}"
        );
    }

    #[test]
    fn every_length_field_is_checked_against_the_record() {
        // Each record the reader parses, with one length field raised beyond its record.
        let body_of = |op: u8, body: &[u8]| {
            let mut b = mcap::MAGIC.to_vec();
            b.push(op::HEADER);
            b.extend_from_slice(&8u64.to_le_bytes());
            b.extend_from_slice(&[0; 8]);
            b.push(op);
            b.extend_from_slice(&(body.len() as u64).to_le_bytes());
            b.extend_from_slice(body);
            b
        };
        let huge = 0xF000_0000u32.to_le_bytes();
        let cases: [(u8, Vec<u8>, &str); 5] = [
            (op::HEADER, [&huge[..], &[0; 4]].concat(), "profile length"),
            (
                op::SCHEMA,
                [&[1, 0][..], &[0; 8], &huge].concat(),
                "schema data length",
            ),
            (
                op::CHANNEL,
                [&[1, 0, 0, 0][..], &[0; 8], &[12, 0, 0, 0], &huge, &[0; 8]].concat(),
                "channel metadata key length",
            ),
            (
                op::METADATA,
                [&[0; 4][..], &huge].concat(),
                "metadata length",
            ),
            (
                op::CHUNK,
                [&[0u8; 28][..], &[0; 4], &u64::MAX.to_le_bytes()].concat(),
                "compressed size",
            ),
        ];
        for (op, body, what) in cases {
            let mut bytes = body_of(op, &body);
            if op == op::HEADER {
                bytes.drain(8..25); // the tested header is the first record
            }
            let e = read_mcap_bytes(&bytes).unwrap_err().to_string();
            assert!(e.contains(what), "{op}: {e}");
        }
    }

    #[test]
    fn empty_channels_round_trip() {
        let log = Log::new(100.0, 0, vec![Channel::new("x", "m", vec![])]).unwrap();
        let back = read_mcap_bytes(&to_mcap_bytes(&log, &McapOptions::default()).unwrap()).unwrap();
        assert_eq!(back, log);
    }

    #[test]
    fn truncation_anywhere_is_an_error_with_an_offset_never_a_panic() {
        let bytes = to_mcap_bytes(&demo(), &McapOptions::default()).unwrap();
        let step = (bytes.len() / 300).max(1);
        for cut in (0..bytes.len())
            .step_by(step)
            .chain(bytes.len() - 8..bytes.len())
        {
            let e = read_mcap_bytes(&bytes[..cut]).unwrap_err();
            let off = e.offset().unwrap_or_else(|| panic!("{cut}: {e}"));
            assert!(off <= cut as u64, "cut {cut}: offset {off}: {e}");
        }
    }

    #[test]
    fn corrupted_bytes_are_errors_never_panics() {
        let log = demo();
        let bytes = to_mcap_bytes(&log, &McapOptions::default()).unwrap();
        let step = (bytes.len() / 400).max(1);
        let mut detected = 0;
        let mut total = 0;
        for i in (8..bytes.len()).step_by(step) {
            let mut b = bytes.clone();
            b[i] ^= 0x5A;
            total += 1;
            match read_mcap_bytes(&b) {
                Err(e) => {
                    assert!(
                        e.offset().is_some() || matches!(e, Error::InvalidLog(_)),
                        "{e}"
                    );
                    detected += 1;
                }
                // A flip in a part the log does not use (an index, statistics) may go
                // unnoticed, but must never change the log.
                Ok(back) => assert_eq!(back, log, "flip at {i} changed the log silently"),
            }
        }
        assert!(detected * 2 > total, "{detected} of {total}");
    }

    #[test]
    fn not_mcap_and_bad_messages() {
        assert_eq!(
            read_mcap_bytes(b"SST\x03abcd").unwrap_err().offset(),
            Some(0)
        );
        // A message whose field is not a number.
        let mut buf = Cursor::new(Vec::new());
        {
            let mut w = mcap::Writer::new(&mut buf).unwrap();
            let s = w.add_schema("x", "jsonschema", b"{}").unwrap();
            let c = w.add_channel(s, "/imu", "json", &BTreeMap::new()).unwrap();
            for (i, body) in [r#"{"ax":1.0}"#, r#"{"ax":"oops"}"#].iter().enumerate() {
                let h = MessageHeader {
                    channel_id: c,
                    sequence: i as u32,
                    log_time: i as u64 * 1_000_000,
                    publish_time: 0,
                };
                w.write_to_known_channel(&h, body.as_bytes()).unwrap();
            }
            w.finish().unwrap();
        }
        let e = read_mcap_bytes(buf.get_ref()).unwrap_err();
        let s = e.to_string();
        assert!(s.contains("message 1 on topic /imu"), "{s}");
        assert!(e.offset().is_some());
    }

    fn foreign(times: &[u64]) -> Vec<u8> {
        let mut buf = Cursor::new(Vec::new());
        {
            let mut w = mcap::Writer::new(&mut buf).unwrap();
            let s = w.add_schema("imu", "jsonschema", b"{}").unwrap();
            let c = w.add_channel(s, "/imu", "json", &BTreeMap::new()).unwrap();
            let c2 = w
                .add_channel(0, "/camera", "cdr", &BTreeMap::new())
                .unwrap();
            for (i, &t) in times.iter().enumerate() {
                let body = format!(r#"{{"ax":{i}.5,"label":"x","nested":{{"y":1}},"az":-9.81}}"#);
                let h = MessageHeader {
                    channel_id: c,
                    sequence: i as u32,
                    log_time: t,
                    publish_time: t,
                };
                w.write_to_known_channel(&h, body.as_bytes()).unwrap();
                let h2 = MessageHeader {
                    channel_id: c2,
                    ..h
                };
                w.write_to_known_channel(&h2, &[1, 2, 3]).unwrap();
            }
            w.finish().unwrap();
        }
        buf.into_inner()
    }

    #[test]
    fn foreign_json_topics_are_read_with_inferred_rate() {
        // 100 Hz with +-2 ms jitter (within half a period of 5 ms).
        let times: Vec<u64> = (0..20u64)
            .map(|i| 5_000_000_000 + i * 10_000_000 + if i % 2 == 1 { 2_000_000 } else { 0 })
            .collect();
        let log = read_mcap_bytes(&foreign(&times)).unwrap();
        let names: Vec<&str> = log.channels().iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["imu/ax", "imu/az"]); // serde_json map order: sorted keys
        assert_eq!(log.sample_rate_hz(), 100.0);
        assert_eq!(log.start_time_ns(), 5_000_000_000);
        assert_eq!(log.samples("imu/ax").unwrap()[3], 3.5);
        assert!(log.metadata.is_empty());
    }

    #[test]
    fn foreign_times_off_the_grid_are_an_error() {
        let mut times: Vec<u64> = (0..20u64).map(|i| i * 10_000_000).collect();
        times[7] += 6_000_000;
        let e = read_mcap_bytes(&foreign(&times)).unwrap_err();
        assert!(e.to_string().contains("message 7"), "{e}");
    }
}
