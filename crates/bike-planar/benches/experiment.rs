//! Criterion benchmarks of the virtual sensors and experiments.
//!
//! - `sensors/measure`: the thirteen ideal sensor values of thesis Table 3.3.3 from
//!   $(q, \dot q, \ddot q, \dot\theta)$ (`Sensors::measure`), over 1024 seeded states in turn;
//!   the figure is for the whole batch, divide by 1024 for one sample.
//! - `experiment/thesis_test_1_5s`: thesis 3.2 test 1 (5 s, rider B in the loop, 1600 Hz
//!   dense output, default tolerances 1e-6 / 1e-8, 1.5 s settling, truth and ideal
//!   sensors per sample, no noise).
//!
//! Run: `cargo bench -p bike-planar --bench experiment`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use std::hint::black_box;

use bike_planar::experiment::VirtualExperiment;
use bike_planar::kinematics::Q;
use bike_planar::params::BikeConfig;
use bike_planar::sensors::{SensorLayout, Sensors};
use core_math::rng::{RandomStream, stream_id};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

const SAMPLES: usize = 1024;

fn bench(c: &mut Criterion) {
    let bike = BikeConfig::default().check().unwrap();
    let sensors = Sensors::new(&bike, &SensorLayout::default()).unwrap();
    let mut rng = RandomStream::new(77, stream_id(&[2]));
    let mut u = |lo: f64, hi: f64| rng.uniform_range(lo, hi);
    let states: Vec<(Q, Q, Q, [f64; 2])> = (0..SAMPLES)
        .map(|_| {
            (
                Q::new(
                    u(0.0, 100.0),
                    u(-0.1, 0.1),
                    u(-0.3, 0.3),
                    u(0.0, 0.3),
                    u(0.0, 0.4),
                ),
                Q::new(
                    u(0.0, 20.0),
                    u(-2.0, 2.0),
                    u(-2.0, 2.0),
                    u(-3.0, 3.0),
                    u(-5.0, 5.0),
                ),
                Q::new(
                    u(-10.0, 10.0),
                    u(-50.0, 50.0),
                    u(-30.0, 30.0),
                    u(-100.0, 100.0),
                    u(-100.0, 100.0),
                ),
                [u(0.0, 60.0), u(0.0, 60.0)],
            )
        })
        .collect();
    let mut g = c.benchmark_group("sensors");
    g.throughput(Throughput::Elements(SAMPLES as u64));
    g.bench_function("measure", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for (q, qd, qdd, spin) in &states {
                acc += sensors.measure(black_box(q), qd, qdd, *spin).0[0];
            }
            acc
        })
    });
    g.finish();

    let scenario = VirtualExperiment::thesis_test(1).unwrap();
    let mut g = c.benchmark_group("experiment");
    g.sample_size(10);
    g.bench_function("thesis_test_1_5s", |b| {
        b.iter(|| black_box(scenario.run().unwrap()).len())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
