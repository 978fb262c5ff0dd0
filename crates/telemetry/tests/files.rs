//! The path-based entry points: atomic writes, and errors that name the file.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use std::path::{Path, PathBuf};

use telemetry::csv_log::{self, CsvConfig};
use telemetry::mcap_log::{self, McapOptions};
use telemetry::{Channel, Error, Log};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("telemetry-files-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// 16,000 samples of 15 channels at 1600 Hz (10 s), the size the dependencies doc measured.
fn lap() -> Log {
    let n = 16_000;
    let channels = (0..15)
        .map(|k| {
            let name = if k < 10 {
                format!("s{k}")
            } else {
                format!("truth/f{k}")
            };
            let samples = (0..n)
                .map(|i| (f64::from(i) * 0.01 * f64::from(k + 1)).sin() * 100.0)
                .collect();
            Channel::new(name, "m", samples)
        })
        .collect();
    Log::new(1600.0, 0, channels).unwrap()
}

#[test]
fn truncated_mcap_file_names_file_and_offset() {
    let log = lap();
    let path = scratch("lap.mcap");
    mcap_log::write_mcap_file(&log, &path, &McapOptions::default()).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    // zstd: the dependencies doc measured about 1.9 MB for this shape of data; ours is
    // smoother, so smaller. Plain JSON would be about 6 MB.
    assert!(bytes.len() < 4_000_000, "{} bytes", bytes.len());
    let cut = scratch("lap-cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let e = mcap_log::read_mcap_file(&cut).unwrap_err();
    assert!(matches!(e, Error::Format { .. }), "{e}");
    let s = e.to_string();
    assert!(s.starts_with(&cut.display().to_string()), "{s}");
    assert!(e.offset().unwrap() <= (bytes.len() / 2) as u64, "{s}");
}

#[test]
fn mcap_file_round_trip_of_a_lap() {
    let log = lap();
    let path = scratch("lap2.mcap");
    mcap_log::write_mcap_file(&log, &path, &McapOptions::default()).unwrap();
    assert_eq!(mcap_log::read_mcap_file(&path).unwrap(), log);
}

#[test]
fn csv_file_errors_name_the_file() {
    let path = scratch("bad.csv");
    std::fs::write(&path, "time [s],fork [m]\n0,0.01\n0.001,NaN\n").unwrap();
    let e = csv_log::read_csv_file(&path, &CsvConfig::default()).unwrap_err();
    let s = e.to_string();
    assert!(s.starts_with(&path.display().to_string()), "{s}");
    assert!(s.contains("line 3") && s.contains("\"fork [m]\""), "{s}");
    let e = csv_log::read_csv_file(&scratch("absent.csv"), &CsvConfig::default()).unwrap_err();
    assert!(matches!(e, Error::Io { .. }));
}

#[test]
fn csv_file_round_trip_replaces_atomically() {
    let path = scratch("lap.csv");
    std::fs::write(&path, "old").unwrap();
    let log = lap();
    csv_log::write_csv_file(&log, &path).unwrap();
    let back = csv_log::read_csv_file(&path, &CsvConfig::default()).unwrap();
    assert_eq!(back, log);
}

/// The MCAP files earlier versions wrote (JSON profile, `fixtures/laps/*.mcap`, issue 6) still
/// read, and the same logs written with the protobuf profile read back equal (double) or within
/// half an f32 ulp of every value (single, the relative bound $2^{-24}$ of round to nearest).
#[test]
fn fixture_laps_of_earlier_versions_read_and_convert_to_protobuf() {
    use telemetry::mcap_log::{McapEncoding, McapPrecision};
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/laps");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "mcap") {
            continue;
        }
        n += 1;
        let bytes = std::fs::read(&path).unwrap();
        let encodings: Vec<String> = mcap::MessageStream::new(&bytes)
            .unwrap()
            .take(1)
            .map(|m| m.unwrap().channel.message_encoding.clone())
            .collect();
        assert_eq!(encodings, ["json"], "{}", path.display());
        let log = mcap_log::read_mcap_file(&path).unwrap();
        assert!(
            log.len() > 1000 && log.channels().len() >= 13,
            "{}",
            path.display()
        );
        let proto = mcap_log::to_mcap_bytes(&log, &McapOptions::default()).unwrap();
        assert_eq!(mcap_log::read_mcap_bytes(&proto).unwrap(), log);
        let single = McapOptions {
            encoding: McapEncoding::Protobuf,
            precision: McapPrecision::Single,
            ..McapOptions::default()
        };
        let back =
            mcap_log::read_mcap_bytes(&mcap_log::to_mcap_bytes(&log, &single).unwrap()).unwrap();
        assert_eq!(back.metadata, log.metadata);
        for (a, b) in back.channels().iter().zip(log.channels()) {
            assert_eq!((&a.name, &a.unit), (&b.name, &b.unit));
            for (x, y) in a.samples.iter().zip(&b.samples) {
                assert!(
                    (x - y).abs() <= y.abs() * 2f64.powi(-24),
                    "{}: {x} {y}",
                    a.name
                );
            }
        }
    }
    assert_eq!(n, 5);
}

/// A Python that imports `import`: `$env_var` or `target/<venv>/bin/python` (made by
/// `scripts/<installer>`, which `.ci/run` calls); otherwise the test is skipped, saying so
/// - except under `CI=true`, where it fails with `why` (the second reader is required).
fn python_importing(
    env_var: &str,
    venv: &str,
    import: &str,
    installer: &str,
    why: &str,
) -> Option<PathBuf> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let candidates = [
        std::env::var_os(env_var).map(PathBuf::from),
        Some(root.join("target").join(venv).join("bin/python")),
    ];
    for python in candidates.into_iter().flatten() {
        let ok = std::process::Command::new(&python)
            .args(["-c", &format!("import {import}")])
            .output()
            .is_ok_and(|o| o.status.success());
        if ok {
            return Some(python);
        }
    }
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("python with {import} not found (scripts/{installer}), and CI=true: {why}");
    }
    eprintln!("skipped: no python with {import} (scripts/{installer})");
    None
}

/// `python script path`, which must succeed; its standard output as JSON (what the
/// second-reader scripts print).
fn python_json(python: &Path, script: &Path, path: &Path) -> serde_json::Value {
    let out = std::process::Command::new(python)
        .arg(script)
        .arg(path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Foxglove's `mcap` reader with protobuf support (`scripts/install-mcap-python.sh`,
/// `$MCAP_PYTHON`).
fn python_with_mcap() -> Option<PathBuf> {
    python_importing(
        "MCAP_PYTHON",
        "venv-mcap",
        "mcap, mcap_protobuf, google.protobuf",
        "install-mcap-python.sh",
        "the protobuf profile must be decoded by a second reader",
    )
}

/// Issue 16, done when: the protobuf profile opens in Foxglove's data model. Foxglove's own
/// Python reader (`mcap` 1.6.0 with `mcap-protobuf-support`'s `DecoderFactory`) decodes
/// every message of files we write - at double and single precision, one chunk and many -
/// with the `FileDescriptorSet` of the file's schema records: as many messages as the
/// summary's statistics, every `timestamp` equal to the message's log time, and per field
/// as many values as samples, their sum ours (double: to 1e-12 relative, the order of the
/// sums differs; single: the f32 rounding, 2^-24 relative per value).
#[test]
fn foxglove_python_reader_decodes_every_message() {
    let Some(python) = python_with_mcap() else {
        return;
    };
    let script =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scripts/mcap_foxglove_check.py");
    // a real start time (not 1970), values of both signs
    let mut log = Log::new(
        1600.0,
        telemetry::log::VIRTUAL_EPOCH_NS,
        lap().channels().to_vec(),
    )
    .unwrap();
    log.metadata.insert("source".into(), "test".into());
    for (name, precision, chunk_size) in [
        ("double", mcap_log::McapPrecision::Double, 1 << 26),
        ("single", mcap_log::McapPrecision::Single, 1 << 26),
        ("single-small-chunks", mcap_log::McapPrecision::Single, 4096),
    ] {
        let path = scratch(&format!("foxglove-{name}.mcap"));
        let options = McapOptions {
            precision,
            chunk_size,
            ..McapOptions::default()
        };
        mcap_log::write_mcap_file(&log, &path, &options).unwrap();
        let r = python_json(&python, &script, &path);
        let topics = 2; // `/log` (s0..s9) and `/truth`
        assert_eq!(r["messages"], (topics * log.len()) as u64, "{name}: {r}");
        assert_eq!(r["statistics"], r["messages"], "{name}");
        assert_eq!(r["timestamp_mismatches"], 0, "{name}");
        assert_eq!(
            r["chunks"].as_u64().unwrap() > 1,
            chunk_size == 4096,
            "{name}: {}",
            r["chunks"]
        );
        for c in log.channels() {
            let key = match c.name.split_once('/') {
                Some((group, field)) => format!("/{group}.{field}"),
                None => format!("/log.{}", c.name),
            };
            let field = &r["fields"][&key];
            assert_eq!(field["count"], log.len() as u64, "{name}: {key}");
            let theirs = field["sum"].as_f64().unwrap();
            let ours: f64 = match precision {
                mcap_log::McapPrecision::Double => c.samples.iter().sum(),
                mcap_log::McapPrecision::Single => {
                    c.samples.iter().map(|&v| f64::from(v as f32)).sum()
                }
            };
            let scale: f64 = c.samples.iter().map(|v| v.abs()).sum();
            assert!(
                (theirs - ours).abs() <= 1e-12 * scale,
                "{name}: {key}: sum {theirs} (Python) vs {ours} (ours)"
            );
        }
    }
}

/// pyarrow (`scripts/install-pyarrow.sh`, `$PYARROW_PYTHON`).
fn python_with_pyarrow() -> Option<PathBuf> {
    python_importing(
        "PYARROW_PYTHON",
        "venv-pyarrow",
        "pyarrow.parquet",
        "install-pyarrow.sh",
        "our Parquet writer must be read back by an independent reader",
    )
}

fn hex(bytes: impl IntoIterator<Item = u8>) -> String {
    bytes.into_iter().map(|b| format!("{b:02x}")).collect()
}

/// Issue 21 item 4: our own Parquet writer (`telemetry::parquet`) read back by pyarrow
/// 26.0.1 (`scripts/parquet_check.py`), an independent implementation: a table of 2503 rows
/// (not a multiple of 8, so the last boolean byte is partial) in row groups of 1000 and
/// pages of 333 rows (pages not on byte boundaries of the booleans) with every column
/// type the writer has - a time grid, doubles with NaN (two payloads), infinities,
/// negative zero, subnormals and the extremes, floats scaled from doubles and given as
/// `f32` (NaN payload, negative zero), `i64` extremes, booleans - read row group by row
/// group and whole: the schema (names, physical and Arrow types, not nullable), the row
/// counts, `created_by`, the key/value metadata (units and the caller's pairs, non-ASCII
/// too), and every value bit for bit. Then an empty table (0 rows, no row groups).
#[test]
fn pyarrow_reads_our_parquet_bit_for_bit() {
    use telemetry::parquet::{Column, ColumnData, ParquetOptions, write_parquet_file_unsynced};
    let Some(python) = python_with_pyarrow() else {
        return;
    };
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scripts/parquet_check.py");
    let n = 2503usize;
    let specials = [
        f64::NAN,
        f64::from_bits(0x7ff8_0000_dead_beef),
        f64::from_bits(0xfff0_0000_0000_0001), // a negative signalling NaN
        f64::INFINITY,
        f64::NEG_INFINITY,
        -0.0,
        0.0,
        f64::MIN_POSITIVE / 4.0, // subnormal
        f64::MAX,
        f64::MIN,
        1e-300,
    ];
    let d: Vec<f64> = (0..n)
        .map(|i| {
            specials
                .get(i % 97)
                .copied()
                .unwrap_or((i as f64 * 0.37).sin() * 1e3)
        })
        .collect();
    let travel_m: Vec<f64> = (0..n).map(|i| 0.2 * (i as f64 * 0.01).sin()).collect();
    let f32s: Vec<f32> = (0..n)
        .map(|i| match i % 50 {
            0 => f32::from_bits(0x7fc0_1234),
            1 => -0.0,
            2 => f32::NEG_INFINITY,
            _ => (i as f32).sqrt(),
        })
        .collect();
    let ints: Vec<i64> = (0..n)
        .map(|i| match i % 4 {
            0 => i64::MIN,
            1 => i64::MAX,
            2 => -1,
            _ => i as i64 * 1_000_003,
        })
        .collect();
    let flags: Vec<bool> = (0..n).map(|i| (i * 7 + i / 13) % 3 == 0).collect();
    let (start, rate) = (12.5, 1000.0);
    let columns = [
        Column::new(
            "time_s",
            "s",
            ColumnData::DoubleGrid {
                start,
                rate_hz: rate,
                len: n,
            },
        ),
        Column::new("d", "m", ColumnData::Double(&d)),
        Column::new(
            "travel_mm",
            "mm",
            ColumnData::Float {
                values: &travel_m,
                scale: 1e3,
            },
        ),
        Column::new(
            "nan_f64_as_f32",
            "m",
            ColumnData::Float {
                values: &d,
                scale: 1.0,
            },
        ),
        Column::new("f", "µm", ColumnData::Float32(&f32s)),
        Column::new("i", "1", ColumnData::Int64(&ints)),
        Column::new("idle", "1", ColumnData::Boolean(&flags)),
    ];
    let options = ParquetOptions {
        row_group_rows: 1000,
        page_rows: 333,
        ..ParquetOptions::default()
    };
    let meta = [
        ("start_time_unix_ns", "1703329200123456789"),
        ("source", "tests/µ.SST"),
    ];
    let path = scratch("table.parquet");
    write_parquet_file_unsynced(&path, &columns, &meta, &options).unwrap();
    let run = |path: &std::path::Path| python_json(&python, &script, path);
    let r = run(&path);
    assert_eq!(r["num_rows"], n);
    assert_eq!(r["num_row_groups"], 3);
    assert_eq!(r["row_group_rows"], serde_json::json!([1000, 1000, 503]));
    assert_eq!(r["created_by"], options.created_by.as_str());
    let names: Vec<&str> = columns.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(r["order"], serde_json::json!(names));
    let md = r["metadata"].as_object().unwrap();
    assert_eq!(md.len(), columns.len() + meta.len(), "{md:?}");
    for c in &columns {
        assert_eq!(md[&format!("{}.unit", c.name)], c.unit.as_str());
    }
    for (k, v) in meta {
        assert_eq!(md[k], v);
    }
    let types = [
        ("time_s", "DOUBLE", "double"),
        ("d", "DOUBLE", "double"),
        ("travel_mm", "FLOAT", "float"),
        ("nan_f64_as_f32", "FLOAT", "float"),
        ("f", "FLOAT", "float"),
        ("i", "INT64", "int64"),
        ("idle", "BOOLEAN", "bool"),
    ];
    for (name, physical, arrow) in types {
        let c = &r["columns"][name];
        assert_eq!(c["physical_type"], physical, "{name}");
        assert_eq!(c["arrow_type"], arrow, "{name}");
        assert_eq!(c["nullable"], false, "{name}");
        assert_eq!(c["null_count"], 0, "{name}");
        assert_eq!(c["same_as_whole_read"], true, "{name}");
    }
    let want_time = hex((0..n).flat_map(|i| (start + i as f64 / rate).to_le_bytes()));
    assert_eq!(r["columns"]["time_s"]["hex"], want_time.as_str());
    assert_eq!(
        r["columns"]["d"]["hex"],
        hex(d.iter().flat_map(|x| x.to_le_bytes())).as_str()
    );
    assert_eq!(
        r["columns"]["travel_mm"]["hex"],
        hex(travel_m
            .iter()
            .flat_map(|x| ((1e3 * x) as f32).to_le_bytes()))
        .as_str()
    );
    assert_eq!(
        r["columns"]["nan_f64_as_f32"]["hex"],
        hex(d.iter().flat_map(|&x| (x as f32).to_le_bytes())).as_str()
    );
    assert_eq!(
        r["columns"]["f"]["hex"],
        hex(f32s.iter().flat_map(|x| x.to_le_bytes())).as_str()
    );
    assert_eq!(
        r["columns"]["i"]["hex"],
        hex(ints.iter().flat_map(|x| x.to_le_bytes())).as_str()
    );
    assert_eq!(r["columns"]["idle"]["values"], serde_json::json!(flags));

    // an empty table: a valid file of no row groups
    let none: [f64; 0] = [];
    let no_flags: [bool; 0] = [];
    let path = scratch("empty.parquet");
    write_parquet_file_unsynced(
        &path,
        &[
            Column::new("x", "m", ColumnData::Double(&none)),
            Column::new("b", "1", ColumnData::Boolean(&no_flags)),
        ],
        &[],
        &ParquetOptions::default(),
    )
    .unwrap();
    let r = run(&path);
    assert_eq!(r["num_rows"], 0);
    assert_eq!(r["num_row_groups"], 0);
    assert_eq!(r["columns"]["x"]["physical_type"], "DOUBLE");
    assert_eq!(r["columns"]["x"]["hex"], "");
    assert_eq!(r["columns"]["b"]["values"], serde_json::json!([]));
}
