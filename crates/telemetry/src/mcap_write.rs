//! The MCAP writer of [`crate::mcap_log`]: records laid out as the `mcap` crate's writer lays
//! them out, built in memory and compressed one chunk at a time (issue 16).
//!
//! # Why not `mcap::Writer`
//!
//! A log is one small message per sample and topic (tens of bytes). `mcap::Writer` encodes
//! every record field by field through a CRC writer into a streaming zstd encoder, so each
//! message costs a dozen small writes, each one a call into zstd's streaming API: in profiles
//! of the estimate and telemetry kinds that per-message overhead was 60 % of writing an MCAP
//! file (zstd's own compression the rest). Here a chunk's records are appended to a byte
//! vector and the chunk is compressed in one call (`zstd::bulk`, or an lz4 frame), which
//! leaves the compression as the cost. The bytes follow the MCAP specification
//! (mcap.dev/spec, version 0x30 "0"):
//!
//! ```text
//! magic, Header, Schema..., Channel..., Metadata,            (data section)
//! [Chunk, MessageIndex per channel]...,
//! DataEnd (CRC-32 of every byte before it),
//! Schema..., Channel..., Statistics, ChunkIndex..., MetadataIndex,   (summary section)
//! SummaryOffset per group, Footer (summary CRC), magic
//! ```
//!
//! Every chunk holds messages only, in time order, each indexed per channel by its log time
//! and offset in the uncompressed records; the chunk's CRC is that of its uncompressed
//! records. The files read with `mcap`'s own readers (linear and indexed: tests below) and
//! with [`crate::mcap_log::read_mcap_bytes`], which checks every CRC.

use std::collections::BTreeMap;
use std::io::Write;

use crate::error::{Error, Result};
use crate::mcap_log::McapCompression;

const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// The default zstd level of the chunks (see [`Writer::new`]).
pub(crate) const ZSTD_LEVEL: i32 = 1;

mod op {
    pub const HEADER: u8 = 0x01;
    pub const FOOTER: u8 = 0x02;
    pub const SCHEMA: u8 = 0x03;
    pub const CHANNEL: u8 = 0x04;
    pub const MESSAGE: u8 = 0x05;
    pub const CHUNK: u8 = 0x06;
    pub const MESSAGE_INDEX: u8 = 0x07;
    pub const CHUNK_INDEX: u8 = 0x08;
    pub const STATISTICS: u8 = 0x0B;
    pub const METADATA: u8 = 0x0C;
    pub const METADATA_INDEX: u8 = 0x0D;
    pub const SUMMARY_OFFSET: u8 = 0x0E;
    pub const DATA_END: u8 = 0x0F;
}

fn put_u16(b: &mut Vec<u8>, v: u16) {
    b.extend_from_slice(&v.to_le_bytes());
}
fn put_u32(b: &mut Vec<u8>, v: u32) {
    b.extend_from_slice(&v.to_le_bytes());
}
fn put_u64(b: &mut Vec<u8>, v: u64) {
    b.extend_from_slice(&v.to_le_bytes());
}
fn len32(n: usize) -> Result<u32> {
    u32::try_from(n)
        .map_err(|_| Error::InvalidLog(format!("MCAP writer: a field of {n} bytes exceeds 4 GiB")))
}
/// An MCAP string or byte array: u32 length, then the bytes.
fn put_bytes(b: &mut Vec<u8>, s: &[u8]) -> Result<()> {
    put_u32(b, len32(s.len())?);
    b.extend_from_slice(s);
    Ok(())
}
/// An MCAP `Map<string, string>`: u32 byte length, then the entries (in key order).
fn put_map(b: &mut Vec<u8>, m: &BTreeMap<String, String>) -> Result<()> {
    let mut body = Vec::new();
    for (k, v) in m {
        put_bytes(&mut body, k.as_bytes())?;
        put_bytes(&mut body, v.as_bytes())?;
    }
    put_bytes(b, &body)
}
/// A record: opcode, u64 body length, body.
fn put_record(b: &mut Vec<u8>, opcode: u8, body: &[u8]) {
    b.push(opcode);
    put_u64(b, body.len() as u64);
    b.extend_from_slice(body);
}

struct ChunkIndex {
    start: u64,
    end: u64,
    offset: u64,
    length: u64,
    index_offsets: BTreeMap<u16, u64>,
    index_length: u64,
    compressed: u64,
    uncompressed: u64,
}

/// The open chunk: its uncompressed records and their per-channel index. The buffers are
/// kept from chunk to chunk (cleared, not freed): a one-hour 1 kHz log is hundreds of
/// chunks, and a fresh megabyte per chunk cost a page fault per 4 KiB (issue 21, "Speed").
#[derive(Default)]
struct Chunk {
    records: Vec<u8>,
    /// Per channel (in the order first seen in the file; sorted by id when written): the
    /// (log time, offset) of its messages in this chunk.
    index: Vec<(u16, Vec<(u64, u64)>)>,
    /// Position in `index` of the channel of the last message.
    last: usize,
    bounds: Option<(u64, u64)>,
}

impl Chunk {
    /// The index entries of `channel_id` (usually the last message's channel: no search).
    fn entries(&mut self, channel_id: u16) -> &mut Vec<(u64, u64)> {
        if self.index.get(self.last).is_none_or(|e| e.0 != channel_id) {
            self.last = match self.index.iter().position(|e| e.0 == channel_id) {
                Some(k) => k,
                None => {
                    self.index.push((channel_id, Vec::new()));
                    self.index.len() - 1
                }
            };
        }
        &mut self.index[self.last].1
    }

    /// Empties the chunk, keeping its buffers.
    fn clear(&mut self) {
        self.records.clear();
        for (_, e) in &mut self.index {
            e.clear();
        }
        self.bounds = None;
    }
}

/// An MCAP file being written to `W` (see the module docs).
pub(crate) struct Writer<W: Write> {
    out: W,
    /// Bytes written so far (the position in the file).
    position: u64,
    /// CRC-32 of the data section so far.
    crc: crc32fast::Hasher,
    compression: McapCompression,
    chunk_size: usize,
    zstd: Option<zstd::bulk::Compressor<'static>>,
    schemas: Vec<(u16, Vec<u8>)>,
    channels: Vec<(u16, Vec<u8>)>,
    chunk: Chunk,
    chunk_indexes: Vec<ChunkIndex>,
    metadata_indexes: Vec<(u64, u64, String)>,
    counts: BTreeMap<u16, u64>,
    bounds: Option<(u64, u64)>,
    /// Reused buffer of a chunk record.
    scratch: Vec<u8>,
    /// Reused buffer of a compressed chunk.
    compressed: Vec<u8>,
}

fn io(e: std::io::Error) -> Error {
    Error::InvalidLog(format!("MCAP writer: {e}"))
}

impl<W: Write> Writer<W> {
    /// Starts a file: magic and header (`library` names the writer).
    pub(crate) fn new(
        out: W,
        compression: McapCompression,
        zstd_level: i32,
        chunk_size: u64,
        library: &str,
    ) -> Result<Self> {
        let zstd = match compression {
            // level 1, chosen on measurement (issue 16): on sampled values, whose low
            // mantissa bits are noise, level 3 (zstd's and the `mcap` crate's default)
            // compressed no better - a one-hour Sufni log's telemetry.mcap 140.8 MB at 3,
            // 139.9 MB at 1; the 55 s estimate 2.277 vs 2.276 MB - and the whole telemetry
            // run took 3.3-3.9 s CPU at 3 against 2.7 s at 1
            // (the default, [`ZSTD_LEVEL`]; `McapOptions::zstd_level`)
            McapCompression::Zstd => Some(zstd::bulk::Compressor::new(zstd_level).map_err(io)?),
            _ => None,
        };
        let mut w = Self {
            out,
            position: 0,
            crc: crc32fast::Hasher::new(),
            compression,
            chunk_size: usize::try_from(chunk_size.max(1)).unwrap_or(usize::MAX),
            zstd,
            schemas: Vec::new(),
            channels: Vec::new(),
            chunk: Chunk::default(),
            chunk_indexes: Vec::new(),
            metadata_indexes: Vec::new(),
            counts: BTreeMap::new(),
            bounds: None,
            scratch: Vec::new(),
            compressed: Vec::new(),
        };
        w.emit(MAGIC)?;
        let mut body = Vec::new();
        put_bytes(&mut body, b"")?; // profile
        put_bytes(&mut body, library.as_bytes())?;
        w.record(op::HEADER, &body)?;
        Ok(w)
    }

    /// Writes bytes of the data section.
    fn emit(&mut self, bytes: &[u8]) -> Result<()> {
        self.out.write_all(bytes).map_err(io)?;
        self.crc.update(bytes);
        self.position += bytes.len() as u64;
        Ok(())
    }

    fn record(&mut self, opcode: u8, body: &[u8]) -> Result<()> {
        let mut head = [0u8; 9];
        head[0] = opcode;
        head[1..].copy_from_slice(&(body.len() as u64).to_le_bytes());
        self.emit(&head)?;
        self.emit(body)
    }

    /// Adds a schema (ids from 1), written at once outside any chunk.
    pub(crate) fn add_schema(&mut self, name: &str, encoding: &str, data: &[u8]) -> Result<u16> {
        self.flush_chunk()?;
        let id = u16::try_from(self.schemas.len() + 1)
            .map_err(|_| Error::InvalidLog("MCAP writer: more than 65535 schemas".into()))?;
        let mut body = Vec::new();
        put_u16(&mut body, id);
        put_bytes(&mut body, name.as_bytes())?;
        put_bytes(&mut body, encoding.as_bytes())?;
        put_bytes(&mut body, data)?;
        self.record(op::SCHEMA, &body)?;
        self.schemas.push((id, body));
        Ok(id)
    }

    /// Adds a channel (ids from 1) of `schema_id`, written at once outside any chunk.
    pub(crate) fn add_channel(
        &mut self,
        schema_id: u16,
        topic: &str,
        message_encoding: &str,
        metadata: &BTreeMap<String, String>,
    ) -> Result<u16> {
        self.flush_chunk()?;
        let id = u16::try_from(self.channels.len() + 1)
            .map_err(|_| Error::InvalidLog("MCAP writer: more than 65535 channels".into()))?;
        let mut body = Vec::new();
        put_u16(&mut body, id);
        put_u16(&mut body, schema_id);
        put_bytes(&mut body, topic.as_bytes())?;
        put_bytes(&mut body, message_encoding.as_bytes())?;
        put_map(&mut body, metadata)?;
        self.record(op::CHANNEL, &body)?;
        self.channels.push((id, body));
        self.counts.entry(id).or_insert(0);
        Ok(id)
    }

    /// Writes a metadata record (outside any chunk) and indexes it.
    pub(crate) fn write_metadata(
        &mut self,
        name: &str,
        metadata: &BTreeMap<String, String>,
    ) -> Result<()> {
        self.flush_chunk()?;
        let mut body = Vec::new();
        put_bytes(&mut body, name.as_bytes())?;
        put_map(&mut body, metadata)?;
        let offset = self.position;
        self.record(op::METADATA, &body)?;
        self.metadata_indexes
            .push((offset, 9 + body.len() as u64, name.to_string()));
        Ok(())
    }

    /// Appends a message to the open chunk (a new chunk starts once the open one holds
    /// `chunk_size` bytes).
    pub(crate) fn message(
        &mut self,
        channel_id: u16,
        sequence: u32,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    ) -> Result<()> {
        if self.chunk.records.len() >= self.chunk_size {
            self.flush_chunk()?;
        }
        let c = &mut self.chunk;
        let offset = c.records.len() as u64;
        c.entries(channel_id).push((log_time, offset));
        c.bounds = Some(match c.bounds {
            None => (log_time, log_time),
            Some((a, b)) => (a.min(log_time), b.max(log_time)),
        });
        let r = &mut c.records;
        r.reserve(31 + data.len());
        r.push(op::MESSAGE);
        put_u64(r, 22 + data.len() as u64);
        put_u16(r, channel_id);
        put_u32(r, sequence);
        put_u64(r, log_time);
        put_u64(r, publish_time);
        r.extend_from_slice(data);
        // the message counts are added up per chunk (flush_chunk)
        Ok(())
    }

    /// Compresses and writes the open chunk and its message indexes (nothing when empty).
    fn flush_chunk(&mut self) -> Result<()> {
        let Some((start, end)) = self.chunk.bounds else {
            return Ok(());
        };
        self.bounds = Some(match self.bounds {
            None => (start, end),
            Some((a, b)) => (a.min(start), b.max(end)),
        });
        let mut chunk = std::mem::take(&mut self.chunk);
        chunk.index.sort_unstable_by_key(|e| e.0);
        for (channel, entries) in &chunk.index {
            if !entries.is_empty() {
                *self.counts.entry(*channel).or_insert(0) += entries.len() as u64;
            }
        }
        let uncompressed = chunk.records.len() as u64;
        let uncompressed_crc = crc32fast::hash(&chunk.records);
        let mut compressed = std::mem::take(&mut self.compressed);
        compressed.clear();
        let name = match self.compression {
            McapCompression::Zstd => {
                let z = self
                    .zstd
                    .as_mut()
                    .ok_or_else(|| Error::InvalidLog("MCAP writer: no zstd context".into()))?;
                compressed.reserve(zstd::zstd_safe::compress_bound(chunk.records.len()));
                z.compress_to_buffer(&chunk.records, &mut compressed)
                    .map_err(io)?;
                "zstd"
            }
            McapCompression::Lz4 => {
                let mut enc = lz4::EncoderBuilder::new()
                    .block_checksum(lz4::liblz4::BlockChecksum::NoBlockChecksum)
                    .build(compressed)
                    .map_err(io)?;
                enc.write_all(&chunk.records).map_err(io)?;
                let (v, r) = enc.finish();
                r.map_err(io)?;
                compressed = v;
                "lz4"
            }
            McapCompression::None => {
                compressed.extend_from_slice(&chunk.records);
                ""
            }
        };
        let mut body = std::mem::take(&mut self.scratch);
        body.clear();
        put_u64(&mut body, start);
        put_u64(&mut body, end);
        put_u64(&mut body, uncompressed);
        put_u32(&mut body, uncompressed_crc);
        put_bytes(&mut body, name.as_bytes())?;
        put_u64(&mut body, compressed.len() as u64);
        body.extend_from_slice(&compressed);
        let offset = self.position;
        self.record(op::CHUNK, &body)?;
        let length = self.position - offset;
        let compressed_len = compressed.len() as u64;
        self.scratch = body;
        self.compressed = compressed;

        let index_start = self.position;
        let mut index_offsets = BTreeMap::new();
        let mut ib = Vec::new();
        for (channel, entries) in &chunk.index {
            if entries.is_empty() {
                continue;
            }
            ib.clear();
            put_u16(&mut ib, *channel);
            put_u32(&mut ib, len32(entries.len() * 16)?);
            for &(t, o) in entries {
                put_u64(&mut ib, t);
                put_u64(&mut ib, o);
            }
            index_offsets.insert(*channel, self.position);
            self.record(op::MESSAGE_INDEX, &ib)?;
        }
        self.chunk_indexes.push(ChunkIndex {
            start,
            end,
            offset,
            length,
            index_offsets,
            index_length: self.position - index_start,
            compressed: compressed_len,
            uncompressed,
        });
        chunk.clear();
        self.chunk = chunk;
        Ok(())
    }

    /// Writes the last chunk, the data end, the summary and the footer; returns the sink.
    pub(crate) fn finish(mut self) -> Result<W> {
        self.flush_chunk()?;
        let mut b = Vec::new();
        put_u32(&mut b, self.crc.clone().finalize());
        self.record(op::DATA_END, &b)?;

        // the summary section, CRC'ed from its first byte through the footer's offsets
        let summary_start = self.position;
        let mut s = Vec::new();
        let mut offsets: Vec<(u8, u64, u64)> = Vec::new();
        let mut group = |s: &mut Vec<u8>, opcode: u8, from: usize| {
            if s.len() > from {
                offsets.push((opcode, summary_start + from as u64, (s.len() - from) as u64));
            }
        };
        let from = s.len();
        for (_, body) in &self.schemas {
            put_record(&mut s, op::SCHEMA, body);
        }
        group(&mut s, op::SCHEMA, from);
        let from = s.len();
        for (_, body) in &self.channels {
            put_record(&mut s, op::CHANNEL, body);
        }
        group(&mut s, op::CHANNEL, from);

        let from = s.len();
        let mut st = Vec::new();
        let (t0, t1) = self.bounds.unwrap_or((0, 0));
        put_u64(&mut st, self.counts.values().sum());
        put_u16(&mut st, self.schemas.len() as u16);
        put_u32(&mut st, len32(self.channels.len())?);
        put_u32(&mut st, 0); // attachments
        put_u32(&mut st, len32(self.metadata_indexes.len())?);
        put_u32(&mut st, len32(self.chunk_indexes.len())?);
        put_u64(&mut st, t0);
        put_u64(&mut st, t1);
        put_u32(&mut st, len32(self.counts.len() * 10)?);
        for (id, n) in &self.counts {
            put_u16(&mut st, *id);
            put_u64(&mut st, *n);
        }
        put_record(&mut s, op::STATISTICS, &st);
        group(&mut s, op::STATISTICS, from);

        let from = s.len();
        for c in &self.chunk_indexes {
            let mut ci = Vec::new();
            put_u64(&mut ci, c.start);
            put_u64(&mut ci, c.end);
            put_u64(&mut ci, c.offset);
            put_u64(&mut ci, c.length);
            put_u32(&mut ci, len32(c.index_offsets.len() * 10)?);
            for (id, o) in &c.index_offsets {
                put_u16(&mut ci, *id);
                put_u64(&mut ci, *o);
            }
            put_u64(&mut ci, c.index_length);
            let name: &[u8] = match self.compression {
                McapCompression::Zstd => b"zstd",
                McapCompression::Lz4 => b"lz4",
                McapCompression::None => b"",
            };
            put_bytes(&mut ci, name)?;
            put_u64(&mut ci, c.compressed);
            put_u64(&mut ci, c.uncompressed);
            put_record(&mut s, op::CHUNK_INDEX, &ci);
        }
        group(&mut s, op::CHUNK_INDEX, from);

        let from = s.len();
        for (offset, length, name) in &self.metadata_indexes {
            let mut mi = Vec::new();
            put_u64(&mut mi, *offset);
            put_u64(&mut mi, *length);
            put_bytes(&mut mi, name.as_bytes())?;
            put_record(&mut s, op::METADATA_INDEX, &mi);
        }
        group(&mut s, op::METADATA_INDEX, from);

        let summary_offset_start = summary_start + s.len() as u64;
        for (opcode, start, length) in offsets {
            let mut so = Vec::new();
            so.push(opcode);
            put_u64(&mut so, start);
            put_u64(&mut so, length);
            put_record(&mut s, op::SUMMARY_OFFSET, &so);
        }
        s.push(op::FOOTER);
        put_u64(&mut s, 20);
        put_u64(&mut s, summary_start);
        put_u64(&mut s, summary_offset_start);
        let summary_crc = crc32fast::hash(&s);
        put_u32(&mut s, summary_crc);
        s.extend_from_slice(MAGIC);
        self.out.write_all(&s).map_err(io)?;
        self.out.flush().map_err(io)?;
        Ok(self.out)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    fn sample(compression: McapCompression, chunk_size: u64) -> Vec<u8> {
        let mut w = Writer::new(Vec::new(), compression, ZSTD_LEVEL, chunk_size, "test").unwrap();
        let s = w.add_schema("t.A", "jsonschema", b"{}").unwrap();
        let meta = BTreeMap::from([("k".to_string(), "v".to_string())]);
        let a = w.add_channel(s, "/a", "json", &meta).unwrap();
        let b = w.add_channel(s, "/b", "json", &BTreeMap::new()).unwrap();
        w.write_metadata("m", &meta).unwrap();
        for i in 0..1000u32 {
            let t = 1_000_000 * u64::from(i);
            w.message(a, i, t, t, format!("{{\"x\":{i}}}").as_bytes())
                .unwrap();
            if i % 2 == 0 {
                w.message(b, i, t, t + 1, b"{\"y\":1}").unwrap();
            }
        }
        w.finish().unwrap()
    }

    /// The `mcap` crate's own readers (not ours) read what this writer writes: every
    /// message in order with its header and data, the summary (statistics, chunk indexes,
    /// schemas, channels with their metadata, the metadata index), the messages again
    /// through the chunk indexes, and the metadata record; for zstd, lz4 and no
    /// compression, one chunk or many.
    #[test]
    fn the_mcap_crate_reads_every_record_back() {
        for compression in [
            McapCompression::Zstd,
            McapCompression::Lz4,
            McapCompression::None,
        ] {
            for chunk_size in [1 << 20, 500] {
                let bytes = sample(compression, chunk_size);
                let msgs: Vec<_> = mcap::MessageStream::new(&bytes)
                    .unwrap()
                    .collect::<std::result::Result<_, _>>()
                    .unwrap();
                assert_eq!(msgs.len(), 1500);
                let (mut a, mut b) = (0u32, 0u32);
                for m in &msgs {
                    if m.channel.topic == "/a" {
                        assert_eq!(m.sequence, a);
                        assert_eq!(m.log_time, 1_000_000 * u64::from(a));
                        assert_eq!(&*m.data, format!("{{\"x\":{a}}}").as_bytes());
                        assert_eq!(m.channel.metadata["k"], "v");
                        a += 1;
                    } else {
                        assert_eq!(m.channel.topic, "/b");
                        assert_eq!(m.publish_time, m.log_time + 1);
                        b += 1;
                    }
                }
                assert_eq!((a, b), (1000, 500));
                let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
                let stats = summary.stats.as_ref().unwrap();
                assert_eq!(stats.message_count, 1500);
                assert_eq!(stats.channel_count, 2);
                assert_eq!(stats.metadata_count, 1);
                assert_eq!(stats.message_end_time, 999_000_000);
                assert_eq!(stats.chunk_count as usize, summary.chunk_indexes.len());
                assert_eq!(summary.chunk_indexes.len() > 1, chunk_size == 500);
                assert_eq!(summary.channels.len(), 2);
                assert_eq!(summary.metadata_indexes.len(), 1);
                let meta = mcap::read::metadata(&bytes, &summary.metadata_indexes[0]).unwrap();
                assert_eq!(meta.metadata["k"], "v");
                let mut n = 0;
                for ci in &summary.chunk_indexes {
                    let idx = summary.read_message_indexes(&bytes, ci).unwrap();
                    for entries in idx.values() {
                        for e in entries {
                            let m = summary.seek_message(&bytes, ci, e).unwrap();
                            assert_eq!(m.log_time, e.log_time);
                            n += 1;
                        }
                    }
                }
                assert_eq!(n, 1500);
            }
        }
    }
}
