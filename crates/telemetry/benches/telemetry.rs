//! Benchmarks of the log formats (issue 3 target: an SST file of 500 k records decoded in
//! under 20 ms). Seeded synthetic inputs; run with
//! `cargo bench -p telemetry --bench telemetry`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use telemetry::csv_log::{self, CsvConfig};
use telemetry::mcap_log::{self, McapOptions};
use telemetry::sufni::SensorCalibration;
use telemetry::{Channel, LeverageRatio, Log, SstRecording, SufniSetup};

/// SplitMix64: a seeded stream for the synthetic inputs.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

/// 500 k records of random-walk counts in 0..=500, as real rides look.
fn sst_bytes() -> Vec<u8> {
    let mut rng = Rng(42);
    let n = 500_000;
    let (mut f, mut s) = (100i32, 60i32);
    let (mut fork, mut shock) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for _ in 0..n {
        f = (f + (rng.next() % 7) as i32 - 3).clamp(0, 500);
        s = (s + (rng.next() % 5) as i32 - 2).clamp(0, 360);
        fork.push(f as u16);
        shock.push(s as u16);
    }
    SstRecording::from_counts(1000, 1_688_747_710, Some(fork), Some(shock))
        .unwrap()
        .to_bytes()
}

fn setup() -> SufniSetup {
    // The Clash setup of the shared data's notes.txt, with a linear leverage ratio.
    let w: Vec<f64> = (0..=174).map(|k| f64::from(k) / 1000.0).collect();
    let r: Vec<f64> = (0..=174).map(|k| 3.18 - 0.0047 * f64::from(k)).collect();
    SufniSetup {
        front: Some(SensorCalibration::IsoscelesTriangle {
            arm_m: 0.1349375,
            max_m: 0.23415625,
        }),
        rear: Some(SensorCalibration::Triangle {
            arm1_m: 0.0989,
            arm2_m: 0.2028,
            max_m: 0.230,
        }),
        head_angle_rad: 63.5f64.to_radians(),
        fork_stroke_m: 0.180,
        shock_stroke_m: 0.065,
        linkage: Some(LeverageRatio::new(w, r).unwrap()),
    }
}

/// 16,000 samples x 15 channels at 1600 Hz: noisy signals (full-precision decimals).
fn lap() -> Log {
    let mut rng = Rng(7);
    let n = 16_000;
    let channels = (0..15)
        .map(|k| {
            let name = if k < 10 {
                format!("sensor_{k}")
            } else {
                format!("truth/force_{k}")
            };
            let samples = (0..n)
                .map(|i| {
                    let noise = (rng.next() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                    (f64::from(i) * 0.003 * f64::from(k + 1)).sin() * 50.0 + noise
                })
                .collect();
            Channel::new(name, "m/s^2", samples)
        })
        .collect();
    Log::new(1600.0, 0, channels).unwrap()
}

fn bench_sst(c: &mut Criterion) {
    let bytes = sst_bytes();
    let setup = setup();
    let mut g = c.benchmark_group("sst");
    g.bench_function("decode_500k", |b| {
        b.iter(|| SstRecording::decode(black_box(&bytes)).unwrap())
    });
    let rec = SstRecording::decode(&bytes).unwrap();
    g.bench_function("travel_only_500k", |b| {
        b.iter(|| black_box(&rec).to_log(&setup).unwrap())
    });
    g.bench_function("decode_and_travel_500k", |b| {
        b.iter(|| {
            SstRecording::decode(black_box(&bytes))
                .unwrap()
                .to_log(&setup)
                .unwrap()
        })
    });
    g.finish();
}

fn bench_mcap(c: &mut Criterion) {
    let log = lap();
    let opts = McapOptions::default();
    let bytes = mcap_log::to_mcap_bytes(&log, &opts).unwrap();
    eprintln!("mcap 16000x15 zstd: {} bytes", bytes.len());
    let plain = mcap_log::to_mcap_bytes(
        &log,
        &McapOptions {
            compression: mcap_log::McapCompression::None,
            ..McapOptions::default()
        },
    )
    .unwrap();
    eprintln!("mcap 16000x15 uncompressed: {} bytes", plain.len());
    let mut g = c.benchmark_group("mcap");
    g.sample_size(20);
    g.bench_function("write_16000x15_zstd", |b| {
        b.iter(|| mcap_log::to_mcap_bytes(black_box(&log), &opts).unwrap())
    });
    g.bench_function("read_16000x15_zstd", |b| {
        b.iter(|| mcap_log::read_mcap_bytes(black_box(&bytes)).unwrap())
    });
    g.finish();
}

fn bench_csv(c: &mut Criterion) {
    let log = lap();
    let mut bytes = Vec::new();
    csv_log::write_csv(&log, &mut bytes).unwrap();
    eprintln!("csv 16000x15: {} bytes", bytes.len());
    let cfg = CsvConfig::default();
    let mut g = c.benchmark_group("csv");
    g.sample_size(20);
    g.bench_function("read_16000x15", |b| {
        b.iter(|| csv_log::read_csv_bytes(black_box(&bytes), &cfg).unwrap())
    });
    g.bench_function("write_16000x15", |b| {
        b.iter(|| {
            let mut out = Vec::with_capacity(bytes.len());
            csv_log::write_csv(black_box(&log), &mut out).unwrap();
            out
        })
    });
    g.finish();
}

criterion_group!(benches, bench_sst, bench_mcap, bench_csv);
criterion_main!(benches);
