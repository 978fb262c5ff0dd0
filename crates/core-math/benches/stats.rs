//! Criterion benchmarks of `core_math::stats` and `core_math::linalg`, with seeded inputs:
//! quantiles and the ECDF of an 88,000-sample signal (55 s at 1600 Hz, a suspension-velocity
//! log of thesis App. C), a Pearson matrix of 100 x 12 (a Pareto front of thesis 5.3),
//! lookup-table evaluation, a degree-5 polynomial fit, and the Lyapunov / H2 solve of the
//! single-wheel station (n = 4, thesis 5.1.2).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use std::hint::black_box;

use core_math::linalg::{Extrapolation, Interpolation, Lookup1d, h2_norm, lyapunov, polyfit};
use core_math::rng::RandomStream;
use core_math::stats::{Ecdf, pearson_matrix, quantile, quantiles};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, dmatrix};

/// A coloured-noise "suspension velocity" signal: first-order lowpass of white noise.
fn velocity_signal(n: usize) -> Vec<f64> {
    let mut s = RandomStream::new(2020, 1);
    let mut v = 0.0;
    (0..n)
        .map(|_| {
            v = 0.97 * v + 0.05 * s.normal();
            v
        })
        .collect()
}

fn bench_quantiles(c: &mut Criterion) {
    let x = velocity_signal(88_000);
    let mut g = c.benchmark_group("stats_88k");
    g.bench_function("quantile_p0.25_select", |b| {
        b.iter(|| quantile(black_box(&x), black_box(0.25)).unwrap())
    });
    g.bench_function("quantiles_quartiles_sort", |b| {
        b.iter(|| quantiles(black_box(&x), &[0.25, 0.5, 0.75]).unwrap())
    });
    g.bench_function("ecdf_build", |b| {
        b.iter(|| Ecdf::new(black_box(&x)).unwrap())
    });
    let cdf = Ecdf::new(&x).unwrap();
    let probes: Vec<f64> = (0..1000).map(|i| -0.5 + i as f64 * 1e-3).collect();
    g.bench_function("ecdf_eval_x1000", |b| {
        b.iter(|| probes.iter().map(|&p| cdf.eval(black_box(p))).sum::<f64>())
    });
    g.bench_function("ecdf_quantile", |b| {
        b.iter(|| cdf.quantile(black_box(0.75)).unwrap())
    });
    g.finish();
}

fn bench_pearson(c: &mut Criterion) {
    let mut s = RandomStream::new(7, 2);
    let cols: Vec<Vec<f64>> = (0..12)
        .map(|_| (0..100).map(|_| s.normal()).collect())
        .collect();
    let refs: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
    let mut g = c.benchmark_group("pearson");
    g.bench_function("matrix_100x12", |b| {
        b.iter(|| pearson_matrix(black_box(&refs)).unwrap())
    });
    g.finish();
}

fn bench_lookup(c: &mut Criterion) {
    // a 41-knot spring curve over 0.3 m of travel
    let x: Vec<f64> = (0..41).map(|i| 0.3 * i as f64 / 40.0).collect();
    let y: Vec<f64> = x
        .iter()
        .map(|&z| {
            20_000.0 * z
                + if z > 0.2 {
                    4e6 * (z - 0.2).powi(3)
                } else {
                    0.0
                }
        })
        .collect();
    let lin = Lookup1d::new(
        x.clone(),
        y.clone(),
        Interpolation::Linear,
        Extrapolation::Linear,
    )
    .unwrap();
    let pch = Lookup1d::new(x, y, Interpolation::Pchip, Extrapolation::Linear).unwrap();
    let mut s = RandomStream::new(3, 3);
    let random: Vec<f64> = (0..1000).map(|_| s.uniform_range(-0.01, 0.31)).collect();
    let sweep: Vec<f64> = (0..1000)
        .map(|i| 0.15 + 0.1 * (i as f64 * 0.01).sin())
        .collect();
    let mut g = c.benchmark_group("lookup_41_knots");
    g.bench_function("linear_eval_random_x1000", |b| {
        b.iter(|| {
            random
                .iter()
                .map(|&q| lin.eval(black_box(q)).unwrap())
                .sum::<f64>()
        })
    });
    g.bench_function("pchip_eval_random_x1000", |b| {
        b.iter(|| {
            random
                .iter()
                .map(|&q| pch.eval(black_box(q)).unwrap())
                .sum::<f64>()
        })
    });
    g.bench_function("linear_eval_sweep_x1000", |b| {
        b.iter(|| {
            sweep
                .iter()
                .map(|&q| lin.eval(black_box(q)).unwrap())
                .sum::<f64>()
        })
    });
    g.bench_function("linear_eval_near_sweep_x1000", |b| {
        b.iter(|| {
            let mut hint = 0;
            sweep
                .iter()
                .map(|&q| lin.eval_near(black_box(q), &mut hint).unwrap())
                .sum::<f64>()
        })
    });
    g.finish();
}

fn bench_polyfit(c: &mut Criterion) {
    // swingarm angle vs shock position: 200 points, degree 5
    let z: Vec<f64> = (0..200).map(|i| 0.25 + 0.1 * i as f64 / 199.0).collect();
    let a: Vec<f64> = z.iter().map(|&z| 0.3 * (8.0 * (z - 0.25)).sin()).collect();
    let fit = polyfit(&z, &a, 5).unwrap();
    let mut g = c.benchmark_group("polyfit");
    g.bench_function("fit_200pts_deg5", |b| {
        b.iter(|| polyfit(black_box(&z), black_box(&a), 5).unwrap())
    });
    g.bench_function("eval_derivatives3_deg5", |b| {
        b.iter(|| fit.polynomial.eval_derivatives::<3>(black_box(0.31)))
    });
    g.finish();
}

fn bench_lyapunov(c: &mut Criterion) {
    // single-wheel station, thesis 5.1.2: m_c 81, m_w 12 kg, k_t 150 kN/m, k_s 15961 N/m
    let (m_c, m_w, k_t, k_s, cs) = (81.0, 12.0, 150_000.0, 15_961.0, 966.0);
    let a = dmatrix![
        0.0, 0.0, 1.0, -1.0;
        0.0, 0.0, 0.0, 1.0;
        -k_s / m_c, 0.0, -cs / m_c, cs / m_c;
        k_s / m_w, -k_t / m_w, cs / m_w, -cs / m_w
    ];
    let b = dmatrix![0.0; -1.0; 0.0; 0.0];
    let q = &b * b.transpose();
    let ca = dmatrix![-k_s / m_c, 0.0, -cs / m_c, cs / m_c];
    let mut g = c.benchmark_group("lyapunov_n4");
    g.bench_function("lyapunov", |bch| {
        bch.iter(|| lyapunov(black_box(&a), black_box(&q)).unwrap())
    });
    g.bench_function("h2_norm", |bch| {
        bch.iter(|| h2_norm(black_box(&a), black_box(&b), black_box(&ca)).unwrap())
    });
    // n = 12 for scale (a random stable system)
    let mut s = RandomStream::new(12, 12);
    let m = DMatrix::from_fn(12, 12, |_, _| s.uniform_range(-1.0, 1.0));
    let a12 = &m - DMatrix::identity(12, 12) * (m.norm() + 0.5);
    let q12 = DMatrix::identity(12, 12);
    g.bench_function("lyapunov_n12", |bch| {
        bch.iter_batched(
            || (a12.clone(), q12.clone()),
            |(a, q)| lyapunov(&a, &q).unwrap(),
            BatchSize::SmallInput,
        )
    });
    g.finish();
}

criterion_group!(
    benches,
    bench_quantiles,
    bench_pearson,
    bench_lookup,
    bench_polyfit,
    bench_lyapunov
);
criterion_main!(benches);
