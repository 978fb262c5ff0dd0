//! A minimal Apache Parquet writer for flat tables of required columns (issue 21, item 4:
//! the full-rate series in a columnar file).
//!
//! The `parquet` crate was measured in session 10 (`docs/validation/telemetry.md`,
//! "Parquet, measured"): 15 minutes of build and no faster than our CSV. What the series
//! need is a small subset of the format, written here from the specification
//! (apache/parquet-format, `parquet.thrift` and `Encodings.md`):
//!
//! - **Layout**: `PAR1`, then per row group per column one *column chunk* of data pages
//!   (v1, `DATA_PAGE`), then the `FileMetaData` footer in Thrift's compact protocol, its
//!   length (u32, little-endian) and `PAR1` again.
//! - **Columns**: flat, `REQUIRED` (no nulls, so neither definition nor repetition levels
//!   are stored: their maximum level is 0), physical types `DOUBLE`, `FLOAT`, `INT64`
//!   (8, 4, 8 bytes little-endian IEEE 754 / two's complement) and `BOOLEAN` (one bit per
//!   value, least significant bit first, each page padded to whole bytes), all `PLAIN`
//!   encoded and `UNCOMPRESSED` (compression measured and not chosen: see
//!   `docs/validation/telemetry.md`, "Parquet, our own writer").
//! - **Row groups** of at most [`ParquetOptions::row_group_rows`] rows (default $2^{20}$),
//!   each column chunk in pages of at most [`ParquetOptions::page_rows`] (default $2^{16}$),
//!   so a reader can stream a long log one row group at a time.
//! - **Footer**: the schema (a root group `schema` with one leaf per column), `num_rows`,
//!   the row groups with each column chunk's offsets and sizes, `created_by`, and the
//!   key/value metadata: per column `<name>.unit` (its unit), then the caller's pairs
//!   (the telemetry kind gives the log's absolute start time and the source).
//!
//! No statistics, dictionaries, indexes, Bloom filters or CRCs are written (all optional).
//! Every value is stored bit for bit (NaN payloads, infinities, negative zero): the
//! round trip through pyarrow is tested (`tests/files.rs`,
//! `pyarrow_reads_our_parquet_bit_for_bit`). Errors (columns of different lengths,
//! repeated or empty names, bad options, I/O) are [`Error`]s; nothing here panics.
//!
//! ```
//! use telemetry::parquet::{Column, ColumnData, ParquetOptions, write_parquet};
//! let t = [0.0, 0.001, 0.002];
//! let flags = [false, true, false];
//! let columns = [
//!     Column::new("time_s", "s", ColumnData::Double(&t)),
//!     Column::new("travel_mm", "mm", ColumnData::Float { values: &t, scale: 1e3 }),
//!     Column::new("idle", "1", ColumnData::Boolean(&flags)),
//! ];
//! let mut bytes = Vec::new();
//! write_parquet(&columns, &[("source", "demo")], &ParquetOptions::default(), &mut bytes)?;
//! assert_eq!(&bytes[..4], b"PAR1");
//! assert_eq!(&bytes[bytes.len() - 4..], b"PAR1");
//! # Ok::<(), telemetry::Error>(())
//! ```

use std::io::Write;
use std::path::Path;

use crate::atomic;
use crate::error::{Error, Result};

/// The values of one column, by the physical type they are stored as.
#[derive(Debug, Clone, Copy)]
pub enum ColumnData<'a> {
    /// `DOUBLE`, bit for bit.
    Double(&'a [f64]),
    /// `DOUBLE`: $t_0 + i / f_s$ for $i = 0 \dots n-1$ (a sample-time column, computed
    /// as `start + i as f64 / rate_hz`, the expression of the CSV's times).
    DoubleGrid {
        /// $t_0$.
        start: f64,
        /// $f_s$ \[Hz\] (finite, > 0).
        rate_hz: f64,
        /// $n$.
        len: usize,
    },
    /// `FLOAT`: each value `(scale * x) as f32` (`x as f32` when `scale` is 1: NaN
    /// payloads kept), i.e. rounded to nearest.
    Float {
        /// The values before scaling.
        values: &'a [f64],
        /// The factor (a unit conversion, such as 1e3 for m to mm).
        scale: f64,
    },
    /// `FLOAT`, bit for bit.
    Float32(&'a [f32]),
    /// `INT64`.
    Int64(&'a [i64]),
    /// `BOOLEAN`.
    Boolean(&'a [bool]),
}

impl ColumnData<'_> {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            ColumnData::Double(v) => v.len(),
            ColumnData::DoubleGrid { len, .. } => *len,
            ColumnData::Float { values, .. } => values.len(),
            ColumnData::Float32(v) => v.len(),
            ColumnData::Int64(v) => v.len(),
            ColumnData::Boolean(v) => v.len(),
        }
    }

    /// True when there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The Parquet physical type (`parquet.thrift` `Type`).
    fn physical_type(&self) -> i32 {
        match self {
            ColumnData::Boolean(_) => 0,
            ColumnData::Int64(_) => 2,
            ColumnData::Float { .. } | ColumnData::Float32(_) => 4,
            ColumnData::Double(_) | ColumnData::DoubleGrid { .. } => 5,
        }
    }

    /// Appends rows `from..to` (within `0..len`), `PLAIN` encoded, to `out`: the bytes are
    /// reserved once and filled in place (a capacity check per value was most of the
    /// encoding's time).
    fn encode_plain(&self, from: usize, to: usize, out: &mut Vec<u8>) {
        let at = out.len();
        out.resize(at + self.plain_size(to.saturating_sub(from)), 0);
        let dst = out.get_mut(at..).unwrap_or(&mut []);
        fn fill<const N: usize, T: Copy>(dst: &mut [u8], src: &[T], bytes: impl Fn(T) -> [u8; N]) {
            for (d, &x) in dst.chunks_exact_mut(N).zip(src) {
                d.copy_from_slice(&bytes(x));
            }
        }
        match *self {
            ColumnData::Double(v) => fill(dst, v.get(from..to).unwrap_or(&[]), f64::to_le_bytes),
            ColumnData::DoubleGrid { start, rate_hz, .. } => {
                for (d, i) in dst.chunks_exact_mut(8).zip(from..to) {
                    d.copy_from_slice(&(start + i as f64 / rate_hz).to_le_bytes());
                }
            }
            ColumnData::Float { values, scale } => {
                let v = values.get(from..to).unwrap_or(&[]);
                if scale == 1.0 {
                    fill(dst, v, |x: f64| (x as f32).to_le_bytes());
                } else {
                    fill(dst, v, |x: f64| ((scale * x) as f32).to_le_bytes());
                }
            }
            ColumnData::Float32(v) => fill(dst, v.get(from..to).unwrap_or(&[]), f32::to_le_bytes),
            ColumnData::Int64(v) => fill(dst, v.get(from..to).unwrap_or(&[]), i64::to_le_bytes),
            ColumnData::Boolean(v) => {
                for (d, bits) in dst.iter_mut().zip(v.get(from..to).unwrap_or(&[]).chunks(8)) {
                    *d = bits
                        .iter()
                        .enumerate()
                        .fold(0u8, |b, (k, &f)| b | (u8::from(f) << k));
                }
            }
        }
    }

    /// Bytes of `rows` values, `PLAIN` encoded.
    fn plain_size(&self, rows: usize) -> usize {
        match self {
            ColumnData::Boolean(_) => rows.div_ceil(8),
            ColumnData::Float { .. } | ColumnData::Float32(_) => 4 * rows,
            _ => 8 * rows,
        }
    }
}

/// One column of a table: a name, a unit (written to the footer's key/value metadata as
/// `<name>.unit`) and its values.
#[derive(Debug, Clone)]
pub struct Column<'a> {
    /// Column name (non-empty, unique in the table).
    pub name: String,
    /// Unit of the stored values (`"mm"`, `"m/s"`, `"s"`, `"1"` for flags).
    pub unit: String,
    /// The values.
    pub data: ColumnData<'a>,
}

impl<'a> Column<'a> {
    /// A column named `name` in `unit`.
    pub fn new(name: impl Into<String>, unit: impl Into<String>, data: ColumnData<'a>) -> Self {
        Self {
            name: name.into(),
            unit: unit.into(),
            data,
        }
    }
}

/// How a table is cut into row groups and pages, and who wrote it.
#[derive(Debug, Clone, PartialEq)]
pub struct ParquetOptions {
    /// Most rows per row group (default $2^{20}$: a reader holds about 25 MB of the
    /// telemetry series at a time). At least 1.
    pub row_group_rows: usize,
    /// Most rows per data page (default $2^{16}$: 512 KiB of doubles). At least 1, at
    /// most $2^{27}$ (a page's size is an `i32`).
    pub page_rows: usize,
    /// The footer's `created_by` (`<application> version <version>`).
    pub created_by: String,
}

impl Default for ParquetOptions {
    fn default() -> Self {
        Self {
            row_group_rows: 1 << 20,
            page_rows: 1 << 16,
            created_by: concat!(
                "offroad-suspension telemetry version ",
                env!("CARGO_PKG_VERSION")
            )
            .to_string(),
        }
    }
}

/// Most rows per page: $2^{27}$ doubles are 1 GiB, below `i32::MAX` bytes.
const MAX_PAGE_ROWS: usize = 1 << 27;

/// Thrift compact protocol type codes (`TCompactProtocol`).
mod ct {
    pub const I16: u8 = 4;
    pub const I32: u8 = 5;
    pub const I64: u8 = 6;
    pub const BINARY: u8 = 8;
    pub const LIST: u8 = 9;
    pub const STRUCT: u8 = 12;
}

/// A Thrift compact-protocol encoder of the few shapes the footer and page headers use:
/// fields of i16, i32 (enums too), i64, binary (strings), structs and lists of them.
/// Integers are zigzag varints; a field header is one byte (id delta 1-15 in the high
/// nibble, type in the low) or the type byte and the zigzag varint id; a struct ends with
/// a 0 byte; a list header is one byte (size < 15 in the high nibble) or `0xF_` and a
/// varint size.
struct Compact {
    buf: Vec<u8>,
    last: i16,
    stack: Vec<i16>,
}

impl Compact {
    fn new() -> Self {
        Self {
            buf: Vec::with_capacity(256),
            last: 0,
            stack: Vec::new(),
        }
    }

    fn varint(&mut self, mut v: u64) {
        while v >= 0x80 {
            self.buf.push((v as u8) | 0x80);
            v >>= 7;
        }
        self.buf.push(v as u8);
    }

    fn zigzag(&mut self, v: i64) {
        self.varint(((v << 1) ^ (v >> 63)) as u64);
    }

    fn field(&mut self, id: i16, ty: u8) {
        let delta = i32::from(id) - i32::from(self.last);
        if (1..=15).contains(&delta) {
            self.buf.push(((delta as u8) << 4) | ty);
        } else {
            self.buf.push(ty);
            self.zigzag(i64::from(id));
        }
        self.last = id;
    }

    fn i16(&mut self, id: i16, v: i16) {
        self.field(id, ct::I16);
        self.zigzag(i64::from(v));
    }

    fn i32(&mut self, id: i16, v: i32) {
        self.field(id, ct::I32);
        self.zigzag(i64::from(v));
    }

    fn i64(&mut self, id: i16, v: i64) {
        self.field(id, ct::I64);
        self.zigzag(v);
    }

    fn binary_value(&mut self, b: &[u8]) {
        self.varint(b.len() as u64);
        self.buf.extend_from_slice(b);
    }

    fn binary(&mut self, id: i16, b: &[u8]) {
        self.field(id, ct::BINARY);
        self.binary_value(b);
    }

    fn list(&mut self, id: i16, elem: u8, n: usize) {
        self.field(id, ct::LIST);
        if n < 15 {
            self.buf.push(((n as u8) << 4) | elem);
        } else {
            self.buf.push(0xF0 | elem);
            self.varint(n as u64);
        }
    }

    /// A struct as a field.
    fn begin(&mut self, id: i16) {
        self.field(id, ct::STRUCT);
        self.begin_element();
    }

    /// A struct as a list element.
    fn begin_element(&mut self) {
        self.stack.push(self.last);
        self.last = 0;
    }

    fn end(&mut self) {
        self.buf.push(0);
        self.last = self.stack.pop().unwrap_or(0);
    }
}

/// A written column chunk: its physical type, first page offset and size in bytes.
struct ChunkMeta {
    offset: u64,
    size: u64,
    rows: usize,
}

/// Converts a size or count to the footer's `i64`.
fn to_i64(v: impl TryInto<i64>, what: &'static str) -> Result<i64> {
    v.try_into()
        .map_err(|_| Error::InvalidLog(format!("Parquet: {what} exceeds i64")))
}

/// Writes `columns` as a Parquet file into `out` (see the module docs), with the
/// key/value pairs of `metadata` in the footer after the columns' units; returns the
/// number of bytes written. The columns must be non-empty, of equal length, with
/// distinct non-empty names; a table of 0 rows is a valid file with no row groups.
pub fn write_parquet<W: Write>(
    columns: &[Column<'_>],
    metadata: &[(&str, &str)],
    options: &ParquetOptions,
    mut out: W,
) -> Result<u64> {
    let rows = check(columns, options)?;
    let io = |e: std::io::Error| Error::Io {
        path: "<parquet stream>".into(),
        source: e,
    };
    out.write_all(b"PAR1").map_err(io)?;
    let mut pos: u64 = 4;
    let mut groups: Vec<Vec<ChunkMeta>> = Vec::new();
    let max_page = columns
        .iter()
        .map(|c| c.data.plain_size(options.page_rows.min(rows.max(1))))
        .max()
        .unwrap_or(0);
    let mut page = Vec::with_capacity(max_page);
    let mut from = 0;
    while from < rows {
        let to = rows.min(from + options.row_group_rows);
        let mut chunks = Vec::with_capacity(columns.len());
        for c in columns {
            let offset = pos;
            let mut a = from;
            while a < to {
                let b = to.min(a + options.page_rows);
                page.clear();
                c.data.encode_plain(a, b, &mut page);
                let header = page_header(b - a, page.len())?;
                out.write_all(&header).map_err(io)?;
                out.write_all(&page).map_err(io)?;
                pos += (header.len() + page.len()) as u64;
                a = b;
            }
            chunks.push(ChunkMeta {
                offset,
                size: pos - offset,
                rows: to - from,
            });
        }
        groups.push(chunks);
        from = to;
    }
    let footer = file_metadata(columns, rows, &groups, metadata, &options.created_by)?;
    let len = u32::try_from(footer.len())
        .map_err(|_| Error::InvalidLog("Parquet: footer exceeds 4 GiB".into()))?;
    out.write_all(&footer).map_err(io)?;
    out.write_all(&len.to_le_bytes()).map_err(io)?;
    out.write_all(b"PAR1").map_err(io)?;
    out.flush().map_err(io)?;
    Ok(pos + footer.len() as u64 + 8)
}

/// [`write_parquet`] to `path`, atomically ([`atomic::write_atomic_unsynced`]: a
/// temporary file renamed over `path`; the caller syncs, once per experiment).
pub fn write_parquet_file_unsynced(
    path: &Path,
    columns: &[Column<'_>],
    metadata: &[(&str, &str)],
    options: &ParquetOptions,
) -> Result<()> {
    atomic::write_atomic_unsynced(path, |w| {
        write_parquet(columns, metadata, options, w)
            .map(|_| ())
            .map_err(|e| match e {
                Error::Io { source, .. } => Error::io(path, source),
                other => other,
            })
    })
}

/// The table's row count, or why it cannot be written.
fn check(columns: &[Column<'_>], options: &ParquetOptions) -> Result<usize> {
    if !(1..=MAX_PAGE_ROWS).contains(&options.page_rows) {
        return Err(Error::InvalidParameter {
            name: "page_rows",
            value: options.page_rows as f64,
            reason: "must be in 1..=2^27",
        });
    }
    if options.row_group_rows == 0 {
        return Err(Error::InvalidParameter {
            name: "row_group_rows",
            value: 0.0,
            reason: "must be >= 1",
        });
    }
    let Some(first) = columns.first() else {
        return Err(Error::InvalidLog("Parquet: a table needs a column".into()));
    };
    let rows = first.data.len();
    for (i, c) in columns.iter().enumerate() {
        if c.name.is_empty() {
            return Err(Error::InvalidLog(format!(
                "Parquet: column {i} has an empty name"
            )));
        }
        if columns[..i].iter().any(|d| d.name == c.name) {
            return Err(Error::InvalidLog(format!(
                "Parquet: column name {:?} repeats",
                c.name
            )));
        }
        if c.data.len() != rows {
            return Err(Error::InvalidLog(format!(
                "Parquet: column {:?} has {} rows, {:?} has {rows}",
                c.name,
                c.data.len(),
                first.name
            )));
        }
        if let ColumnData::DoubleGrid { rate_hz, .. } = c.data
            && !(rate_hz.is_finite() && rate_hz > 0.0)
        {
            return Err(Error::InvalidParameter {
                name: "rate_hz",
                value: rate_hz,
                reason: "must be finite and > 0",
            });
        }
    }
    Ok(rows)
}

/// A v1 data page's header (`PageHeader` with a `DataPageHeader`): `PLAIN` values, the
/// (absent) levels declared `RLE`, uncompressed.
fn page_header(values: usize, bytes: usize) -> Result<Vec<u8>> {
    let size = i32::try_from(bytes)
        .map_err(|_| Error::InvalidLog("Parquet: a page exceeds 2 GiB".into()))?;
    let values = i32::try_from(values)
        .map_err(|_| Error::InvalidLog("Parquet: a page exceeds i32 values".into()))?;
    let mut c = Compact::new();
    c.i32(1, 0); // type: DATA_PAGE
    c.i32(2, size); // uncompressed_page_size
    c.i32(3, size); // compressed_page_size
    c.begin(5); // data_page_header
    c.i32(1, values); // num_values
    c.i32(2, 0); // encoding: PLAIN
    c.i32(3, 3); // definition_level_encoding: RLE
    c.i32(4, 3); // repetition_level_encoding: RLE
    c.end();
    c.end();
    Ok(c.buf)
}

/// The `FileMetaData` footer (Thrift compact).
fn file_metadata(
    columns: &[Column<'_>],
    rows: usize,
    groups: &[Vec<ChunkMeta>],
    metadata: &[(&str, &str)],
    created_by: &str,
) -> Result<Vec<u8>> {
    let mut c = Compact::new();
    c.i32(1, 1); // version
    // schema: the root group, then one REQUIRED leaf per column
    c.list(2, ct::STRUCT, columns.len() + 1);
    c.begin_element();
    c.binary(4, b"schema");
    c.i32(
        5,
        i32::try_from(columns.len())
            .map_err(|_| Error::InvalidLog("Parquet: too many columns".into()))?,
    );
    c.end();
    for col in columns {
        c.begin_element();
        c.i32(1, col.data.physical_type());
        c.i32(3, 0); // repetition_type: REQUIRED
        c.binary(4, col.name.as_bytes());
        c.end();
    }
    c.i64(3, to_i64(rows, "num_rows")?);
    c.list(4, ct::STRUCT, groups.len());
    for (g, chunks) in groups.iter().enumerate() {
        c.begin_element();
        c.list(1, ct::STRUCT, chunks.len());
        for (col, m) in columns.iter().zip(chunks) {
            c.begin_element();
            c.i64(2, 0); // file_offset: no ColumnMetaData outside the footer
            c.begin(3); // meta_data
            c.i32(1, col.data.physical_type());
            c.list(2, ct::I32, 1);
            c.zigzag(0); // encodings: [PLAIN]
            c.list(3, ct::BINARY, 1);
            c.binary_value(col.name.as_bytes()); // path_in_schema
            c.i32(4, 0); // codec: UNCOMPRESSED
            c.i64(5, to_i64(m.rows, "num_values")?);
            c.i64(6, to_i64(m.size, "total_uncompressed_size")?);
            c.i64(7, to_i64(m.size, "total_compressed_size")?);
            c.i64(9, to_i64(m.offset, "data_page_offset")?);
            c.end();
            c.end();
        }
        let size: u64 = chunks.iter().map(|m| m.size).sum();
        let group_rows = chunks.first().map_or(0, |m| m.rows);
        c.i64(2, to_i64(size, "total_byte_size")?);
        c.i64(3, to_i64(group_rows, "num_rows")?);
        c.i64(
            5,
            to_i64(chunks.first().map_or(0, |m| m.offset), "file_offset")?,
        );
        c.i64(6, to_i64(size, "total_compressed_size")?);
        if let Ok(ordinal) = i16::try_from(g) {
            c.i16(7, ordinal);
        }
        c.end();
    }
    let units: Vec<(String, &str)> = columns
        .iter()
        .map(|col| (format!("{}.unit", col.name), col.unit.as_str()))
        .collect();
    c.list(5, ct::STRUCT, units.len() + metadata.len());
    for (k, v) in units
        .iter()
        .map(|(k, v)| (k.as_str(), *v))
        .chain(metadata.iter().copied())
    {
        c.begin_element();
        c.binary(1, k.as_bytes());
        c.binary(2, v.as_bytes());
        c.end();
    }
    c.binary(6, created_by.as_bytes());
    c.end();
    Ok(c.buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny(created_by: &str) -> Vec<u8> {
        let x = [1.5];
        let b = [true];
        let columns = [
            Column::new("x", "m", ColumnData::Double(&x)),
            Column::new("b", "1", ColumnData::Boolean(&b)),
        ];
        let options = ParquetOptions {
            created_by: created_by.into(),
            ..ParquetOptions::default()
        };
        let mut out = Vec::new();
        let n = write_parquet(&columns, &[("k", "v")], &options, &mut out).unwrap();
        assert_eq!(n, out.len() as u64);
        out
    }

    /// The exact bytes of a one-row, two-column file, derived by hand from
    /// `parquet.thrift` and the Thrift compact protocol (field header = delta << 4 | type:
    /// i16 4, i32 5, i64 6, binary 8, list 9, struct 12; integers zigzag varints; lists
    /// `size << 4 | element type`; a struct ends with 0).
    #[test]
    fn a_tiny_file_is_byte_for_byte_the_hand_derived_one() {
        let bytes = tiny("t");
        #[rustfmt::skip]
        let page_x: Vec<u8> = [
            &[0x15, 0x00, // type DATA_PAGE (0)
              0x15, 0x10, // uncompressed_page_size 8 (zigzag 16)
              0x15, 0x10, // compressed_page_size 8
              0x2C,       // field 5 (delta 2), struct: DataPageHeader
              0x15, 0x02, //   num_values 1
              0x15, 0x00, //   encoding PLAIN
              0x15, 0x06, //   definition_level_encoding RLE (3)
              0x15, 0x06, //   repetition_level_encoding RLE
              0x00,       //   end DataPageHeader
              0x00][..],  // end PageHeader (17 bytes)
            &1.5f64.to_le_bytes(),
        ].concat();
        #[rustfmt::skip]
        let page_b: Vec<u8> = vec![
            0x15, 0x00, 0x15, 0x02, 0x15, 0x02, // DATA_PAGE, 1 byte, 1 byte
            0x2C, 0x15, 0x02, 0x15, 0x00, 0x15, 0x06, 0x15, 0x06, 0x00, 0x00,
            0x01, // one true, least significant bit first
        ];
        let mut footer: Vec<u8> = Vec::new();
        #[rustfmt::skip]
        footer.extend_from_slice(&[
            0x15, 0x02,             // 1 version 1
            0x19, 0x3C,             // 2 schema: list of 3 structs
              0x48, 6, b's', b'c', b'h', b'e', b'm', b'a', // 4 name (delta 4)
              0x15, 0x04,           // 5 num_children 2
              0x00,
              0x15, 0x0A,           // 1 type DOUBLE (5)
              0x25, 0x00,           // 3 repetition_type REQUIRED (delta 2)
              0x18, 1, b'x',        // 4 name
              0x00,
              0x15, 0x00,           // 1 type BOOLEAN (0)
              0x25, 0x00,
              0x18, 1, b'b',
              0x00,
            0x16, 0x02,             // 3 num_rows 1
            0x19, 0x1C,             // 4 row_groups: list of 1 struct
              0x19, 0x2C,           // 1 columns: list of 2 structs
                0x26, 0x00,         // 2 file_offset 0 (delta 2)
                0x1C,               // 3 meta_data
                  0x15, 0x0A,       // 1 type DOUBLE
                  0x19, 0x15, 0x00, // 2 encodings [PLAIN]
                  0x19, 0x18, 1, b'x', // 3 path_in_schema ["x"]
                  0x15, 0x00,       // 4 codec UNCOMPRESSED
                  0x16, 0x02,       // 5 num_values 1
                  0x16, 0x32,       // 6 total_uncompressed_size 25 (17 + 8)
                  0x16, 0x32,       // 7 total_compressed_size 25
                  0x26, 0x08,       // 9 data_page_offset 4 (delta 2)
                  0x00,
                0x00,
                0x26, 0x00,
                0x1C,
                  0x15, 0x00,       // BOOLEAN
                  0x19, 0x15, 0x00,
                  0x19, 0x18, 1, b'b',
                  0x15, 0x00,
                  0x16, 0x02,
                  0x16, 0x24,       // 18 bytes (17 + 1)
                  0x16, 0x24,
                  0x26, 0x3A,       // data_page_offset 29 (4 + 25)
                  0x00,
                0x00,
              0x16, 0x56,           // 2 total_byte_size 43
              0x16, 0x02,           // 3 num_rows 1
              0x26, 0x08,           // 5 file_offset 4 (delta 2)
              0x16, 0x56,           // 6 total_compressed_size 43
              0x14, 0x00,           // 7 ordinal 0 (i16)
              0x00,
            0x19, 0x3C,             // 5 key_value_metadata: list of 3 structs
              0x18, 6, b'x', b'.', b'u', b'n', b'i', b't', 0x18, 1, b'm', 0x00,
              0x18, 6, b'b', b'.', b'u', b'n', b'i', b't', 0x18, 1, b'1', 0x00,
              0x18, 1, b'k', 0x18, 1, b'v', 0x00,
            0x18, 1, b't',          // 6 created_by "t"
            0x00,
        ]);
        let mut want = b"PAR1".to_vec();
        want.extend_from_slice(&page_x);
        want.extend_from_slice(&page_b);
        want.extend_from_slice(&footer);
        want.extend_from_slice(&(footer.len() as u32).to_le_bytes());
        want.extend_from_slice(b"PAR1");
        assert_eq!(bytes, want);
    }

    #[test]
    fn long_fields_and_lists_use_the_long_forms() {
        let mut c = Compact::new();
        c.i64(1, -1); // zigzag 1
        c.i32(20, 300); // delta 19 > 15: type byte, zigzag id 40, zigzag 600 = 0xD8 0x04
        c.list(21, ct::I32, 15); // size 15: 0xF5 then varint 15
        assert_eq!(
            c.buf,
            vec![0x16, 0x01, 0x05, 40, 0xD8, 0x04, 0x19, 0xF5, 15]
        );
    }

    #[test]
    fn booleans_pack_per_page_lsb_first() {
        let f: Vec<bool> = (0..11).map(|i| i % 3 == 0).collect();
        let mut out = Vec::new();
        ColumnData::Boolean(&f).encode_plain(0, 11, &mut out);
        // rows 0, 3, 6, 9 true: 0b0100_1001, then 0b0000_0010
        assert_eq!(out, vec![0b0100_1001, 0b0000_0010]);
        out.clear();
        ColumnData::Boolean(&f).encode_plain(3, 11, &mut out);
        assert_eq!(out, vec![0b0100_1001]);
    }

    #[test]
    fn bad_tables_are_errors() {
        let a = [1.0, 2.0];
        let b = [true];
        let opts = ParquetOptions::default();
        let sink = std::io::sink();
        let e = write_parquet(
            &[
                Column::new("a", "m", ColumnData::Double(&a)),
                Column::new("b", "1", ColumnData::Boolean(&b)),
            ],
            &[],
            &opts,
            sink,
        )
        .unwrap_err();
        assert!(e.to_string().contains("has 1 rows"), "{e}");
        let twice = [
            Column::new("a", "m", ColumnData::Double(&a)),
            Column::new("a", "m", ColumnData::Double(&a)),
        ];
        assert!(write_parquet(&twice, &[], &opts, std::io::sink()).is_err());
        assert!(write_parquet(&[], &[], &opts, std::io::sink()).is_err());
        let one = [Column::new("a", "m", ColumnData::Double(&a))];
        for bad in [
            ParquetOptions {
                page_rows: 0,
                ..opts.clone()
            },
            ParquetOptions {
                row_group_rows: 0,
                ..opts.clone()
            },
        ] {
            assert!(write_parquet(&one, &[], &bad, std::io::sink()).is_err());
        }
        let grid = [Column::new(
            "t",
            "s",
            ColumnData::DoubleGrid {
                start: 0.0,
                rate_hz: 0.0,
                len: 2,
            },
        )];
        assert!(write_parquet(&grid, &[], &opts, std::io::sink()).is_err());
    }

    #[test]
    fn row_groups_and_pages_cover_every_row_once() {
        let v: Vec<f64> = (0..1000).map(f64::from).collect();
        let columns = [Column::new("v", "1", ColumnData::Double(&v))];
        let opts = ParquetOptions {
            row_group_rows: 300,
            page_rows: 70,
            ..ParquetOptions::default()
        };
        let mut out = Vec::new();
        write_parquet(&columns, &[], &opts, &mut out).unwrap();
        // every value's bytes appear in order between the page headers
        let mut at = 4;
        let mut next = 0u32;
        while next < 1000 {
            let needle = f64::from(next).to_le_bytes();
            let found = out[at..].windows(8).position(|w| w == needle).unwrap();
            at += found + 8;
            next += 1;
        }
        let empty: [f64; 0] = [];
        let mut out = Vec::new();
        write_parquet(
            &[Column::new("v", "1", ColumnData::Double(&empty))],
            &[],
            &opts,
            &mut out,
        )
        .unwrap();
        assert_eq!(&out[..4], b"PAR1");
    }
}
