//! Criterion benchmarks of `road`: synthesis (FFT and sum of sinusoids), Welch PSD, queries.
//!
//! Targets (issue 3): a 2 km class-D profile at 0.05 m in at most 1 ms (numpy inverse FFT
//! 0.4-0.8 ms; the direct sum of sinusoids 2 s).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use criterion::{Criterion, criterion_group, criterion_main};
use road::features::{Jump, Ramp, WhoopShape, Whoops};
use road::iso8608::{ClassBound, IsoClass, Psd};
use road::profile::Interpolation;
use road::spectrum::{WelchOptions, welch};
use road::synthesis::{FftSynthesizer, SynthesisSpec, synthesize_fft, synthesize_sines};
use road::track::{Section, Track};
use std::hint::black_box;

fn class_d() -> Psd {
    Psd::iso(IsoClass::D, ClassBound::GeometricMean, 2.0).unwrap()
}

fn synthesis(c: &mut Criterion) {
    let iso = SynthesisSpec::new(class_d(), 2000.0, 0.05).unwrap();
    let full = iso.clone().with_band(0.0, 10.0).unwrap();
    let mut g = c.benchmark_group("synthesis");
    g.bench_function("fft_2km_0.05m_iso_band_one_shot", |b| {
        b.iter(|| synthesize_fft(black_box(&iso), 42, 0).unwrap())
    });
    g.bench_function("fft_2km_0.05m_full_band_one_shot", |b| {
        b.iter(|| synthesize_fft(black_box(&full), 42, 0).unwrap())
    });
    let mut syn = FftSynthesizer::new(&full).unwrap();
    let mut out = vec![0.0; full.samples()];
    let mut seed = 0;
    g.bench_function("fft_2km_0.05m_full_band_prepared", |b| {
        b.iter(|| {
            seed += 1;
            syn.generate(seed, 0, black_box(&mut out)).unwrap()
        })
    });
    let small = SynthesisSpec::new(class_d(), 200.0, 0.05).unwrap();
    g.bench_function("sines_200m_0.05m_iso_band", |b| {
        b.iter(|| synthesize_sines(black_box(&small), 42, 0).unwrap())
    });
    g.sample_size(10);
    g.bench_function("sines_2km_0.05m_full_band", |b| {
        b.iter(|| synthesize_sines(black_box(&full), 42, 0).unwrap())
    });
    g.finish();
}

fn spectrum(c: &mut Criterion) {
    let spec = SynthesisSpec::new(class_d(), 2000.0, 0.05).unwrap();
    let road = synthesize_fft(&spec, 7, 0).unwrap();
    let mut g = c.benchmark_group("welch");
    for seg in [4096usize, 8192] {
        g.bench_function(format!("welch_40001_samples_seg{seg}"), |b| {
            b.iter(|| welch(black_box(road.z()), 0.05, &WelchOptions::new(seg)).unwrap())
        });
    }
    g.finish();
}

fn queries(c: &mut Criterion) {
    let spec = SynthesisSpec::new(class_d(), 500.0, 0.05).unwrap();
    let rough = synthesize_fft(&spec, 3, 0).unwrap();
    let cubic = rough.clone().with_interpolation(Interpolation::Cubic);
    let ramp = Ramp {
        length: 5.0,
        height: 1.5,
    };
    let track = Track::new(vec![
        Section::Flat { length: 20.0 },
        Section::Profile(rough.clone()),
        Section::Whoops(Whoops::new(10, 3.6, 0.2, WhoopShape::Sinusoidal).unwrap()),
        Section::Jump(Jump::gap(ramp, 10.0, ramp).unwrap()),
        Section::Profile(cubic.clone()),
    ])
    .unwrap();
    // 10,000 chainages spread over the track (a golden-ratio sequence, deterministic).
    let xs: Vec<f64> = (0..10_000)
        .map(|k| (k as f64 * 0.618_033_988_749_895).fract() * track.length())
        .collect();
    let mut g = c.benchmark_group("query");
    g.bench_function("track_z_10k_points", |b| {
        b.iter(|| xs.iter().map(|&x| track.z(black_box(x))).sum::<f64>())
    });
    g.bench_function("track_dz_dx_10k_points", |b| {
        b.iter(|| xs.iter().map(|&x| track.dz_dx(black_box(x))).sum::<f64>())
    });
    let px: Vec<f64> = xs.iter().map(|x| x % 500.0).collect();
    g.bench_function("profile_linear_z_10k_points", |b| {
        b.iter(|| px.iter().map(|&x| rough.z_at(black_box(x))).sum::<f64>())
    });
    g.bench_function("profile_cubic_z_10k_points", |b| {
        b.iter(|| px.iter().map(|&x| cubic.z_at(black_box(x))).sum::<f64>())
    });
    g.finish();
}

criterion_group!(benches, synthesis, spectrum, queries);
criterion_main!(benches);
