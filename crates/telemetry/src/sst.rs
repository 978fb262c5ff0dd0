//! Sufni SST v3 files: raw fork and shock rotary-encoder counts from the Sufni Suspension
//! Telemetry data logger (sghctoma/sst).
//!
//! # Format (little-endian)
//!
//! | bytes | field |
//! | --- | --- |
//! | 0-2 | magic `SST` |
//! | 3 | version, `u8` = 3 |
//! | 4-5 | sample rate \[Hz\], `u16` (1000 in the firmware) |
//! | 6-7 | padding (alignment of the C struct; its content is undefined) |
//! | 8-15 | start time [s since the Unix epoch], `i64` |
//! | 16.. | records of (fork `u16`, shock `u16`), 4 bytes each, one per sample |
//!
//! The counts are AS5600 12-bit angles (4096 per revolution) relative to the position the
//! logger saw when recording started (it writes that raw angle into the sensor's start
//! position register, so a fully extended suspension reads 0); `0xFFFF` in the first record
//! marks a sensor that was absent for the whole recording. Sources: the v3 firmware
//! `firmware/pico-w/sst.c` (`struct header`, `data_acquisition_cb`, `setup_baseline`) and the
//! v3 decoder `gosst/internal/formats/sst/sst.go`, sghctoma/sst. Version 4 (a chunked format
//! with a rates chunk and markers) is not read here.
//!
//! # What is checked
//!
//! Every fault is an [`Error::Format`] naming the byte offset: a header shorter than 16
//! bytes, a bad magic, a version other than 3, a sample rate of 0, a negative time stamp, no
//! records, a length that is not 16 + 4k (trailing bytes of a torn last record), both sensors
//! absent, an absent sensor that later reports counts, and a present sensor's count above
//! 4095 (not a 12-bit angle). Upstream's decoder does none of these (it would index an empty
//! record slice, and silently drops a torn record).
//!
//! Decoding is one pass over the records; 500 k records take well under the 20 ms target
//! (see `benches/telemetry.rs`).
//!
//! ```
//! use telemetry::sst::SstRecording;
//! let rec = SstRecording::from_counts(1000, 1_688_747_710, Some(vec![0, 5, 9]), None)?;
//! let bytes = rec.to_bytes();
//! let back = SstRecording::decode(&bytes)?;
//! assert_eq!(back, rec);
//! assert_eq!(back.len(), 3);
//! assert!(back.shock().is_none());
//! # Ok::<(), telemetry::Error>(())
//! ```

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};
use crate::log::{Channel, Log};

/// Length of the SST v3 header \[bytes\].
pub const HEADER_LEN: usize = 16;
/// Length of one record \[bytes\].
pub const RECORD_LEN: usize = 4;
/// The marker of an absent sensor in the first record.
pub const ABSENT: u16 = 0xFFFF;
/// Counts per revolution of the AS5600 (12 bits).
pub const COUNTS_PER_REV: u16 = 4096;
/// Log channel of the raw fork counts.
pub const FORK_COUNTS: &str = "fork_counts";
/// Log channel of the raw shock counts.
pub const SHOCK_COUNTS: &str = "shock_counts";

const FORMAT: &str = "SST";

/// A decoded SST v3 recording: header fields and the raw counts of each present sensor.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SstRecording {
    sample_rate_hz: u16,
    timestamp_s: i64,
    len: usize,
    fork: Option<Vec<u16>>,
    shock: Option<Vec<u16>>,
}

impl SstRecording {
    /// A recording from counts (for synthetic data and tests), with the checks the decoder
    /// applies: rate > 0, timestamp >= 0, at least one sensor, equal lengths >= 1, counts
    /// <= 4095.
    pub fn from_counts(
        sample_rate_hz: u16,
        timestamp_s: i64,
        fork: Option<Vec<u16>>,
        shock: Option<Vec<u16>>,
    ) -> Result<Self> {
        if sample_rate_hz == 0 {
            return Err(Error::InvalidParameter {
                name: "sample_rate_hz",
                value: 0.0,
                reason: "must be > 0",
            });
        }
        if timestamp_s < 0 {
            return Err(Error::InvalidParameter {
                name: "timestamp_s",
                value: timestamp_s as f64,
                reason: "must be >= 0",
            });
        }
        let len = match (&fork, &shock) {
            (None, None) => {
                return Err(Error::InvalidConfig(
                    "an SST recording needs at least one sensor".into(),
                ));
            }
            (Some(f), Some(s)) if f.len() != s.len() => {
                return Err(Error::InvalidConfig(format!(
                    "fork has {} counts but shock has {}",
                    f.len(),
                    s.len()
                )));
            }
            (Some(f), _) => f.len(),
            (None, Some(s)) => s.len(),
        };
        if len == 0 {
            return Err(Error::InvalidConfig(
                "an SST recording needs records".into(),
            ));
        }
        for (name, counts) in [("fork", &fork), ("shock", &shock)] {
            if let Some(c) = counts
                && let Some(i) = c.iter().position(|&v| v >= COUNTS_PER_REV)
            {
                return Err(Error::InvalidConfig(format!(
                    "{name} count {} at record {i} exceeds the 12-bit range 0..=4095",
                    c[i]
                )));
            }
        }
        Ok(Self {
            sample_rate_hz,
            timestamp_s,
            len,
            fork,
            shock,
        })
    }

    /// Decodes an SST v3 file held in memory.
    pub fn decode(bytes: &[u8]) -> Result<Self> {
        if bytes.len() < HEADER_LEN {
            return Err(Error::format(
                FORMAT,
                bytes.len() as u64,
                format!(
                    "truncated header: the file has {} bytes, the header needs {HEADER_LEN}",
                    bytes.len()
                ),
            ));
        }
        if &bytes[0..3] != b"SST" {
            return Err(Error::format(
                FORMAT,
                0,
                format!("bad magic {:?}, expected \"SST\"", &bytes[0..3]),
            ));
        }
        let version = bytes[3];
        if version != 3 {
            return Err(Error::format(
                FORMAT,
                3,
                format!("unsupported version {version}: this reader decodes version 3"),
            ));
        }
        let sample_rate_hz = u16::from_le_bytes([bytes[4], bytes[5]]);
        if sample_rate_hz == 0 {
            return Err(Error::format(FORMAT, 4, "sample rate is 0 Hz"));
        }
        let mut ts = [0u8; 8];
        ts.copy_from_slice(&bytes[8..16]);
        let timestamp_s = i64::from_le_bytes(ts);
        if timestamp_s < 0 {
            return Err(Error::format(
                FORMAT,
                8,
                format!("negative start time stamp {timestamp_s} s"),
            ));
        }
        let body = &bytes[HEADER_LEN..];
        let len = body.len() / RECORD_LEN;
        let trailing = body.len() % RECORD_LEN;
        if trailing != 0 {
            return Err(Error::format(
                FORMAT,
                (HEADER_LEN + len * RECORD_LEN) as u64,
                format!(
                    "{trailing} trailing bytes after record {len}: the last record is torn \
                     (records are {RECORD_LEN} bytes)"
                ),
            ));
        }
        if len == 0 {
            return Err(Error::format(
                FORMAT,
                HEADER_LEN as u64,
                "no records after the header",
            ));
        }
        let rec = |i: usize, k: usize| {
            let o = HEADER_LEN + i * RECORD_LEN + 2 * k;
            u16::from_le_bytes([bytes[o], bytes[o + 1]])
        };
        let has_fork = rec(0, 0) != ABSENT;
        let has_shock = rec(0, 1) != ABSENT;
        if !has_fork && !has_shock {
            return Err(Error::format(
                FORMAT,
                HEADER_LEN as u64,
                "both sensors are marked absent (0xFFFF) in the first record",
            ));
        }
        let mut fork = Vec::with_capacity(if has_fork { len } else { 0 });
        let mut shock = Vec::with_capacity(if has_shock { len } else { 0 });
        // One branch-light pass; faults are located afterwards from the accumulated flags.
        let (mut fork_or, mut shock_or) = (0u16, 0u16);
        let (mut fork_and, mut shock_and) = (u16::MAX, u16::MAX);
        for r in body.chunks_exact(RECORD_LEN) {
            let f = u16::from_le_bytes([r[0], r[1]]);
            let s = u16::from_le_bytes([r[2], r[3]]);
            fork_or |= f;
            shock_or |= s;
            fork_and &= f;
            shock_and &= s;
            if has_fork {
                fork.push(f);
            }
            if has_shock {
                shock.push(s);
            }
        }
        for (k, name, present, or, and) in [
            (0, "fork", has_fork, fork_or, fork_and),
            (1, "shock", has_shock, shock_or, shock_and),
        ] {
            let bad = if present {
                or >= COUNTS_PER_REV
            } else {
                and != ABSENT
            };
            if !bad {
                continue;
            }
            // Locate the first offending record (cold path).
            let i = (0..len)
                .find(|&i| {
                    let v = rec(i, k);
                    if present {
                        v >= COUNTS_PER_REV
                    } else {
                        v != ABSENT
                    }
                })
                .unwrap_or(0);
            let v = rec(i, k);
            let reason = if present {
                format!(
                    "{name} count {v} (0x{v:04X}) at record {i} is not a 12-bit angle (0..=4095)"
                )
            } else {
                format!(
                    "{name} is marked absent (0xFFFF) in the first record but record {i} holds count {v}"
                )
            };
            return Err(Error::format(
                FORMAT,
                (HEADER_LEN + i * RECORD_LEN + 2 * k) as u64,
                reason,
            ));
        }
        Ok(Self {
            sample_rate_hz,
            timestamp_s,
            len,
            fork: has_fork.then_some(fork),
            shock: has_shock.then_some(shock),
        })
    }

    /// Reads and decodes an SST v3 file from a reader.
    pub fn read<R: Read>(mut reader: R) -> Result<Self> {
        let mut bytes = Vec::new();
        reader
            .read_to_end(&mut bytes)
            .map_err(|e| Error::io(Path::new("<reader>"), e))?;
        Self::decode(&bytes)
    }

    /// Reads and decodes the SST v3 file at `path`; errors name the file.
    pub fn from_path(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        Self::decode(&bytes).map_err(|e| e.in_file(path))
    }

    /// Encodes the recording as SST v3 bytes (padding written as zero; an absent sensor as
    /// `0xFFFF` in every record, as the firmware does).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(HEADER_LEN + self.len * RECORD_LEN);
        out.extend_from_slice(b"SST");
        out.push(3);
        out.extend_from_slice(&self.sample_rate_hz.to_le_bytes());
        out.extend_from_slice(&[0, 0]);
        out.extend_from_slice(&self.timestamp_s.to_le_bytes());
        for i in 0..self.len {
            let f = self.fork.as_ref().map_or(ABSENT, |v| v[i]);
            let s = self.shock.as_ref().map_or(ABSENT, |v| v[i]);
            out.extend_from_slice(&f.to_le_bytes());
            out.extend_from_slice(&s.to_le_bytes());
        }
        out
    }

    /// Sample rate \[Hz\].
    pub fn sample_rate_hz(&self) -> u16 {
        self.sample_rate_hz
    }

    /// Start of the recording [s since the Unix epoch].
    pub fn timestamp_s(&self) -> i64 {
        self.timestamp_s
    }

    /// Number of records.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are no records (never true for a decoded file).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Duration: records / sample rate \[s\].
    pub fn duration_s(&self) -> f64 {
        self.len as f64 / f64::from(self.sample_rate_hz)
    }

    /// Fork counts (0..=4095), `None` if the fork sensor was absent.
    pub fn fork(&self) -> Option<&[u16]> {
        self.fork.as_deref()
    }

    /// Shock counts (0..=4095), `None` if the shock sensor was absent.
    pub fn shock(&self) -> Option<&[u16]> {
        self.shock.as_deref()
    }

    /// Start time [ns since the Unix epoch].
    pub fn start_time_ns(&self) -> u64 {
        // timestamp_s >= 0 by construction; saturate rather than wrap for absurd values.
        (self.timestamp_s as u64).saturating_mul(1_000_000_000)
    }

    /// A log of the raw counts: channels `fork_counts` and/or `shock_counts` \[count\], with
    /// metadata `source = "sufni-sst"` and `sst.version = "3"`.
    pub fn counts_log(&self) -> Result<Log> {
        let mut channels = Vec::new();
        if let Some(f) = &self.fork {
            channels.push(Channel::new(
                FORK_COUNTS,
                "count",
                f.iter().map(|&c| f64::from(c)).collect(),
            ));
        }
        if let Some(s) = &self.shock {
            channels.push(Channel::new(
                SHOCK_COUNTS,
                "count",
                s.iter().map(|&c| f64::from(c)).collect(),
            ));
        }
        let mut log = Log::new(
            f64::from(self.sample_rate_hz),
            self.start_time_ns(),
            channels,
        )?;
        log.metadata.insert("source".into(), "sufni-sst".into());
        log.metadata.insert("sst.version".into(), "3".into());
        Ok(log)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(records: &[(u16, u16)]) -> Vec<u8> {
        let mut b = b"SST\x03".to_vec();
        b.extend_from_slice(&1000u16.to_le_bytes());
        b.extend_from_slice(&0x1001u16.to_le_bytes()); // padding as in the real files
        b.extend_from_slice(&1_688_747_710i64.to_le_bytes());
        for &(f, s) in records {
            b.extend_from_slice(&f.to_le_bytes());
            b.extend_from_slice(&s.to_le_bytes());
        }
        b
    }

    fn offset_of(e: &Error) -> u64 {
        e.offset().expect("a format error with an offset")
    }

    #[test]
    fn decodes_header_and_records() {
        let r = SstRecording::decode(&file(&[(0, 1), (2, 3), (4095, 0)])).unwrap();
        assert_eq!(r.sample_rate_hz(), 1000);
        assert_eq!(r.timestamp_s(), 1_688_747_710);
        assert_eq!(r.fork().unwrap(), &[0, 2, 4095]);
        assert_eq!(r.shock().unwrap(), &[1, 3, 0]);
        assert_eq!(r.duration_s(), 0.003);
    }

    #[test]
    fn absent_sensor_is_none() {
        let r = SstRecording::decode(&file(&[(ABSENT, 1), (ABSENT, 2)])).unwrap();
        assert!(r.fork().is_none());
        assert_eq!(r.shock().unwrap(), &[1, 2]);
        let log = r.counts_log().unwrap();
        assert_eq!(log.channels().len(), 1);
        assert_eq!(log.samples(SHOCK_COUNTS).unwrap(), &[1.0, 2.0]);
    }

    #[test]
    fn truncated_header_every_length() {
        let f = file(&[(0, 0)]);
        for n in 0..HEADER_LEN {
            let e = SstRecording::decode(&f[..n]).unwrap_err();
            assert_eq!(offset_of(&e), n as u64, "{e}");
            assert!(e.to_string().contains("truncated header"), "{e}");
        }
    }

    #[test]
    fn odd_trailing_bytes_point_at_the_torn_record() {
        let f = file(&[(0, 0), (1, 1), (2, 2)]);
        for cut in 1..RECORD_LEN {
            let e = SstRecording::decode(&f[..f.len() - cut]).unwrap_err();
            assert_eq!(offset_of(&e), (HEADER_LEN + 2 * RECORD_LEN) as u64, "{e}");
            assert!(e.to_string().contains("trailing"), "{e}");
        }
    }

    #[test]
    fn bad_magic_wrong_version_zero_rate_negative_time() {
        let mut f = file(&[(0, 0)]);
        f[1] = b'X';
        let e = SstRecording::decode(&f).unwrap_err();
        assert_eq!(offset_of(&e), 0);
        assert!(e.to_string().contains("magic"));

        for v in [0u8, 2, 4, 255] {
            let mut f = file(&[(0, 0)]);
            f[3] = v;
            let e = SstRecording::decode(&f).unwrap_err();
            assert_eq!(offset_of(&e), 3);
            assert!(e.to_string().contains(&format!("version {v}")), "{e}");
        }

        let mut f = file(&[(0, 0)]);
        f[4] = 0;
        f[5] = 0;
        assert_eq!(offset_of(&SstRecording::decode(&f).unwrap_err()), 4);

        let mut f = file(&[(0, 0)]);
        f[15] = 0x80;
        assert_eq!(offset_of(&SstRecording::decode(&f).unwrap_err()), 8);
    }

    #[test]
    fn header_only_and_both_absent_are_errors() {
        let e = SstRecording::decode(&file(&[])).unwrap_err();
        assert_eq!(offset_of(&e), 16);
        let e = SstRecording::decode(&file(&[(ABSENT, ABSENT), (0, 0)])).unwrap_err();
        assert_eq!(offset_of(&e), 16);
    }

    #[test]
    fn inconsistent_absent_sensor_names_the_record() {
        let e = SstRecording::decode(&file(&[(ABSENT, 0), (ABSENT, 1), (7, 2)])).unwrap_err();
        // record 2, fork field
        assert_eq!(offset_of(&e), (HEADER_LEN + 2 * RECORD_LEN) as u64);
        assert!(e.to_string().contains("record 2 holds count 7"), "{e}");
    }

    #[test]
    fn count_out_of_12_bits_names_the_record() {
        let e = SstRecording::decode(&file(&[(0, 0), (1, 4096), (2, 0)])).unwrap_err();
        // record 1, shock field
        assert_eq!(offset_of(&e), (HEADER_LEN + RECORD_LEN + 2) as u64);
        assert!(e.to_string().contains("shock count 4096"), "{e}");
        let e = SstRecording::decode(&file(&[(0, 0), (ABSENT, 0)])).unwrap_err();
        assert_eq!(offset_of(&e), (HEADER_LEN + RECORD_LEN) as u64);
    }

    #[test]
    fn from_counts_checks() {
        assert!(SstRecording::from_counts(0, 0, Some(vec![0]), None).is_err());
        assert!(SstRecording::from_counts(1000, -1, Some(vec![0]), None).is_err());
        assert!(SstRecording::from_counts(1000, 0, None, None).is_err());
        assert!(SstRecording::from_counts(1000, 0, Some(vec![]), None).is_err());
        assert!(SstRecording::from_counts(1000, 0, Some(vec![0]), Some(vec![0, 1])).is_err());
        assert!(SstRecording::from_counts(1000, 0, Some(vec![4096]), None).is_err());
    }

    #[test]
    fn read_from_a_reader_and_a_missing_path() {
        let f = file(&[(3, 4)]);
        let r = SstRecording::read(std::io::Cursor::new(&f)).unwrap();
        assert_eq!(r.fork().unwrap(), &[3]);
        let e = SstRecording::from_path(Path::new("/nonexistent/00000.SST")).unwrap_err();
        assert!(matches!(e, Error::Io { .. }));
        assert!(e.to_string().contains("00000.SST"));
    }
}
