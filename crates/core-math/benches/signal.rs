//! Criterion benchmarks of `core_math::signal` on one lap of the thesis data: 88,000 samples
//! (55 s at 1600 Hz) of seeded Gaussian noise.
//!
//! Groups: `sos_88k` (a 4-section ISO 2631-like cascade, causal slice and streaming, and
//! zero-phase; reference: SciPy `sosfilt` takes about 0.65 ms for W_k), `fir_lowpass_88k`
//! (the 20/40 Hz, 60 dB Kaiser lowpass: causal, streaming, aligned, zero-phase),
//! `fir_differentiator_88k`, `leaky_integrator_88k`, and `design` (the one-off designs).
//!
//! Run: `CARGO_TARGET_DIR=/work/main/target cargo bench -p core-math --bench signal`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use core_math::rng::RandomStream;
use core_math::signal::{
    AnalogBiquad, DifferentiatorSpec, LeakyIntegrator, LowpassSpec, Padding, Sos, design,
};
use criterion::{Criterion, criterion_group, criterion_main};
use std::f64::consts::{SQRT_2, TAU};
use std::hint::black_box;
use std::time::Duration;

const FS: f64 = 1600.0;
const N: usize = 88_000;

fn signal() -> Vec<f64> {
    let mut r = RandomStream::new(2020, 1);
    (0..N).map(|_| r.normal()).collect()
}

/// ISO 2631-1 W_k structure (high-pass 0.4 Hz, low-pass 100 Hz, a-v transition 12.5 Hz,
/// upward step 2.37 / 3.35 Hz), each section prewarped at its own corner.
fn wk_like() -> Sos {
    let w = |f: f64| TAU * f;
    let (w3, w4, w5, w6) = (w(12.5), w(12.5), w(2.37), w(3.35));
    let k = (w5 / w6).powi(2);
    let analog = [
        (AnalogBiquad::highpass(0.4, 1.0 / SQRT_2).unwrap(), 0.4),
        (AnalogBiquad::lowpass(100.0, 1.0 / SQRT_2).unwrap(), 100.0),
        (
            AnalogBiquad {
                b0: 1.0,
                b1: 1.0 / w3,
                b2: 0.0,
                a0: 1.0,
                a1: 1.0 / (0.63 * w4),
                a2: 1.0 / (w4 * w4),
            },
            12.5,
        ),
        (
            AnalogBiquad {
                b0: k,
                b1: k / (0.91 * w5),
                b2: k / (w5 * w5),
                a0: 1.0,
                a1: 1.0 / (0.91 * w6),
                a2: 1.0 / (w6 * w6),
            },
            3.35,
        ),
    ];
    let sections = analog
        .iter()
        .map(|(a, f0)| a.bilinear(FS, Some(*f0)).unwrap())
        .collect();
    Sos::new(sections, 1.0, FS).unwrap()
}

fn bench_sos(c: &mut Criterion) {
    let x = signal();
    let sos = wk_like();
    let mut g = c.benchmark_group("sos_88k");
    g.bench_function("causal_slice_4_sections", |b| {
        b.iter(|| sos.filter(black_box(&x)).unwrap())
    });
    let mut y = vec![0.0; N];
    g.bench_function("causal_stream_block_4_sections", |b| {
        b.iter(|| {
            let mut s = sos.stream();
            s.process_slice(black_box(&x), &mut y).unwrap();
            black_box(y[N - 1])
        })
    });
    g.bench_function("causal_stream_per_sample_4_sections", |b| {
        b.iter(|| {
            let mut s = sos.stream();
            let mut acc = 0.0;
            for &v in black_box(&x) {
                acc += s.process(v).unwrap();
            }
            black_box(acc)
        })
    });
    g.bench_function("filtfilt_4_sections", |b| {
        b.iter(|| sos.filtfilt(black_box(&x)).unwrap())
    });
    g.finish();
}

fn bench_fir(c: &mut Criterion) {
    let x = signal();
    let lp = design::kaiser_lowpass(&LowpassSpec::thesis_preprocessing())
        .unwrap()
        .fir;
    let df = design::kaiser_differentiator(&DifferentiatorSpec::thesis_preprocessing())
        .unwrap()
        .fir;
    let mut g = c.benchmark_group("fir_lowpass_88k");
    g.bench_function(format!("causal_{}_taps", lp.len()), |b| {
        b.iter(|| lp.filter(black_box(&x)).unwrap())
    });
    let mut y = vec![0.0; N];
    g.bench_function(format!("causal_stream_block_{}_taps", lp.len()), |b| {
        b.iter(|| {
            let mut s = lp.stream();
            s.process_slice(black_box(&x), &mut y).unwrap();
            black_box(y[N - 1])
        })
    });
    g.bench_function(format!("aligned_{}_taps", lp.len()), |b| {
        b.iter(|| lp.filter_aligned(black_box(&x), Padding::Odd).unwrap())
    });
    g.bench_function(format!("filtfilt_{}_taps", lp.len()), |b| {
        b.iter(|| lp.filtfilt(black_box(&x)).unwrap())
    });
    g.finish();

    let mut g = c.benchmark_group("fir_differentiator_88k");
    g.bench_function(format!("causal_{}_taps", df.len()), |b| {
        b.iter(|| df.filter(black_box(&x)).unwrap())
    });
    g.bench_function(format!("aligned_{}_taps", df.len()), |b| {
        b.iter(|| df.filter_aligned(black_box(&x), Padding::Odd).unwrap())
    });
    g.finish();
}

fn bench_integrator(c: &mut Criterion) {
    let x = signal();
    let li = LeakyIntegrator::thesis(FS).unwrap();
    let (h1, h2) = (li.single(), li.double());
    let mut g = c.benchmark_group("leaky_integrator_88k");
    g.bench_function("h1", |b| b.iter(|| h1.filter(black_box(&x)).unwrap()));
    g.bench_function("h2", |b| b.iter(|| h2.filter(black_box(&x)).unwrap()));
    g.finish();
}

fn bench_design(c: &mut Criterion) {
    let mut g = c.benchmark_group("design");
    let lps = LowpassSpec::thesis_preprocessing();
    let ds = DifferentiatorSpec::thesis_preprocessing();
    g.bench_function("kaiser_lowpass_20_40_60dB", |b| {
        b.iter(|| design::kaiser_lowpass(black_box(&lps)).unwrap())
    });
    g.bench_function("kaiser_differentiator_20_40", |b| {
        b.iter(|| design::kaiser_differentiator(black_box(&ds)).unwrap())
    });
    g.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(30)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench_sos, bench_fir, bench_integrator, bench_design
}
criterion_main!(benches);
