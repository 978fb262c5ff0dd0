//! Criterion benchmarks of `rider`.
//!
//! Groups: `rider_a_derivative` (one state-derivative evaluation of rider A, the cost inside a
//! forward model's right-hand side, over 256 seeded states and chassis motions; and rider B's
//! forces for comparison), `rider_a_simulate_1s` (one second of rider A driven by a seeded
//! bumpy chassis motion, Dopri5 at rtol 1e-6, output at 1600 Hz: by a closure and by a
//! 1600 Hz [`ChassisSeries`]).
//!
//! Run: `CARGO_TARGET_DIR=/work/target-wt-rider cargo bench -p rider --bench rider`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use core_math::rng::RandomStream;
use criterion::{Criterion, criterion_group, criterion_main};
use rider::{ChassisMotion, ChassisSeries, Rider, RiderA, RiderAConfig, RiderBConfig};
use std::f64::consts::TAU;
use std::hint::black_box;
use std::time::Duration;

const FS: f64 = 1600.0;

/// A bumpy chassis: vertical acceleration from five seeded sinusoids (1-12 Hz, up to
/// ~1 g), pitch oscillation 0.05 rad at 2 Hz, forward acceleration 1 m/s^2.
struct Bumps {
    amp: [f64; 5],
    freq: [f64; 5],
    phase: [f64; 5],
}

impl Bumps {
    fn new() -> Self {
        let mut r = RandomStream::new(2020, 5);
        let mut b = Bumps {
            amp: [0.0; 5],
            freq: [0.0; 5],
            phase: [0.0; 5],
        };
        for i in 0..5 {
            b.amp[i] = r.uniform_range(0.5, 2.0);
            b.freq[i] = r.uniform_range(1.0, 12.0);
            b.phase[i] = r.uniform_range(0.0, TAU);
        }
        b
    }

    fn at(&self, a: &RiderA, t: f64) -> ChassisMotion {
        let mut z_dd = 0.0;
        for i in 0..5 {
            z_dd += self.amp[i] * (TAU * self.freq[i] * t + self.phase[i]).sin();
        }
        let w = TAU * 2.0;
        a.chassis_motion(1.0, z_dd, 0.05 * (w * t).sin(), 0.05 * w * (w * t).cos())
    }
}

fn bench_derivative(c: &mut Criterion) {
    let a = RiderAConfig::default().check().unwrap();
    let b = RiderBConfig::default().check().unwrap();
    let mut r = RandomStream::new(2020, 6);
    let y0 = a.nominal_state();
    let cases: Vec<_> = (0..256)
        .map(|_| {
            let y = [
                y0[0] + r.uniform_range(-0.05, 0.05),
                y0[1] + r.uniform_range(-0.05, 0.05),
                r.uniform_range(-1.0, 1.0),
                r.uniform_range(-1.0, 1.0),
            ];
            let m = a.chassis_motion(
                r.uniform_range(-5.0, 5.0),
                r.uniform_range(-10.0, 10.0),
                r.uniform_range(-0.3, 0.3),
                r.uniform_range(-2.0, 2.0),
            );
            (y, m)
        })
        .collect();
    let mut g = c.benchmark_group("rider_a_derivative");
    g.bench_function("rider_a_derivative_x256", |bch| {
        bch.iter(|| {
            let mut acc = 0.0;
            for (y, m) in &cases {
                let d = a.derivative(black_box(y), black_box(m));
                acc += d[2] + d[3];
            }
            acc
        })
    });
    g.bench_function("rider_b_forces_x256", |bch| {
        bch.iter(|| {
            let mut acc = 0.0;
            for (y, m) in &cases {
                let f = b.forces(black_box(y), black_box(m));
                acc += f.l_z + f.a_x;
            }
            acc
        })
    });
    g.finish();
}

fn bench_simulate(c: &mut Criterion) {
    let a = RiderAConfig::default().check().unwrap();
    let bumps = Bumps::new();
    let series = ChassisSeries::new(
        0.0,
        1.0 / FS,
        (0..=1600).map(|k| bumps.at(&a, k as f64 / FS)).collect(),
    )
    .unwrap();
    let settings = RiderA::default_settings();
    let y0 = a.nominal_state();
    let mut g = c.benchmark_group("rider_a_simulate_1s");
    g.bench_function("closure_1600hz_out", |bch| {
        bch.iter(|| {
            a.simulate(
                |t| bumps.at(&a, t),
                (0.0, 1.0),
                black_box(&y0),
                1.0 / FS,
                settings,
            )
            .unwrap()
        })
    });
    g.bench_function("series_1600hz", |bch| {
        bch.iter(|| {
            a.simulate(
                |t| series.at(t),
                (0.0, 1.0),
                black_box(&y0),
                1.0 / FS,
                settings,
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    targets = bench_derivative, bench_simulate
}
criterion_main!(benches);
