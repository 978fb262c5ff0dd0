//! Criterion benchmarks of `bike-planar`.
//!
//! - `b1/fast`: the known-terms vector $b_1$ of eq. 3.1.3 per sample (`Bike::b1`), over
//!   1024 seeded samples (states within a motocross envelope) evaluated in turn; the
//!   figure is for the whole batch, divide by 1024 for one sample.
//! - `b1/matrices`: the same from the explicit matrices (`Bike::equations` then
//!   `Equations::b1`), for comparison.
//!
//! Run: `cargo bench -p bike-planar --bench bike`.

use std::hint::black_box;

use bike_planar::dynamics::{RiderForces, Sample};
use bike_planar::kinematics::Q;
use bike_planar::params::BikeConfig;
use core_math::rng::{RandomStream, stream_id};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

const SAMPLES: usize = 1024;

fn samples() -> Vec<Sample> {
    let mut rng = RandomStream::new(3113, stream_id(&[1]));
    let mut u = |lo: f64, hi: f64| rng.uniform_range(lo, hi);
    (0..SAMPLES)
        .map(|_| Sample {
            q: Q::new(
                u(0.0, 100.0),
                u(-0.1, 0.1),
                u(-0.3, 0.3),
                u(0.0, 0.3),
                u(0.0, 0.4),
            ),
            qd: Q::new(
                u(0.0, 20.0),
                u(-2.0, 2.0),
                u(-2.0, 2.0),
                u(-3.0, 3.0),
                u(-5.0, 5.0),
            ),
            qdd: Q::new(
                u(-10.0, 10.0),
                u(-30.0, 30.0),
                u(-20.0, 20.0),
                u(-50.0, 50.0),
                u(-80.0, 80.0),
            ),
            spin_acc: [u(-100.0, 100.0), u(-100.0, 100.0)],
            suspension: [u(0.0, 3000.0), u(0.0, 2000.0)],
            rider: RiderForces {
                peg: [u(-300.0, 300.0), u(0.0, 1500.0)],
                bar: [u(-300.0, 300.0), u(-300.0, 300.0)],
            },
        })
        .collect()
}

fn bench_b1(c: &mut Criterion) {
    let bike = BikeConfig::default().check().expect("preset is valid");
    let s = samples();
    let mut g = c.benchmark_group("b1");
    g.throughput(Throughput::Elements(SAMPLES as u64));
    g.bench_function("fast", |b| {
        b.iter(|| {
            let mut acc = Q::zeros();
            for x in &s {
                acc += bike.b1(black_box(x));
            }
            acc
        })
    });
    g.bench_function("matrices", |b| {
        b.iter(|| {
            let mut acc = Q::zeros();
            for x in &s {
                let x = black_box(x);
                let e = bike.equations(&x.q, &x.qd, x.spin_acc);
                acc += e.b1(&x.qdd, 9.81, x.suspension, &x.rider);
            }
            acc
        })
    });
    g.finish();
}

criterion_group!(benches, bench_b1);
criterion_main!(benches);
