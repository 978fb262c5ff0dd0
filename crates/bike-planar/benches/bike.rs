//! Criterion benchmarks of `bike-planar`.
//!
//! - `b1/fast`: the known-terms vector $b_1$ of eq. 3.1.3 per sample (`Bike::b1`), over
//!   1024 seeded samples (states within a motocross envelope) evaluated in turn; the
//!   figure is for the whole batch, divide by 1024 for one sample.
//! - `b1/matrices`: the same from the explicit matrices (`Bike::equations` then
//!   `Equations::b1`), for comparison.
//!
//! - `forward/class_c_1s`: one second of the forward model (7 DOF, no rider) at 10 m/s on a
//!   seeded ISO 8608 class-C road, Dopri5 at rtol 1e-4, atol 1e-6, no output.
//! - `forward/class_c_1s_rider_b`: the same with rider B in the loop (`RiderBLoop`, its
//!   $-m_r\ddot x_s$ solved exactly) - the performance target (<= 1 ms).
//! - `forward/class_c_1s_rider_a`: the same with rider A coupled (`RiderACoupled`, 16
//!   states).
//!
//! Run: `cargo bench -p bike-planar --bench bike`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use std::hint::black_box;

use bike_planar::dynamics::Sample;
use bike_planar::kinematics::Q;
use bike_planar::params::BikeConfig;
use core_math::rng::{RandomStream, stream_id};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rider::RiderForces;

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
                l_x: u(-300.0, 300.0),
                l_z: u(0.0, 1500.0),
                a_x: u(-300.0, 300.0),
                a_z: u(-300.0, 300.0),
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

fn bench_forward(c: &mut Criterion) {
    use bike_planar::forward::{Coast, ForwardConfig, ForwardModel, NoRider};
    use core_math::ode::{Dopri5, Grid, NoOutput, Settings};
    use road::iso8608::IsoClass;
    use road::synthesis::IsoRoad;
    let bike = BikeConfig::default().check().expect("preset is valid");
    let cfg = ForwardConfig::from_bike(&bike).check().expect("valid");
    let road = IsoRoad::new(IsoClass::C, 40.0, 0.02, 11, 0);
    let z = road.synthesize().expect("road").z().to_vec();
    let profile = road::profile::Profile::uniform(-5.0, 0.02, z).expect("profile");
    let ode = Dopri5::new(Settings::new(1e-4, 1e-6)).expect("settings");
    let mut g = c.benchmark_group("forward");
    g.sample_size(20);
    g.bench_function("class_c_1s", |b| {
        b.iter(|| {
            let mut model =
                ForwardModel::new(&bike, &cfg, &profile, NoRider, Coast).expect("model");
            let y0 = model.resting_state(10.0);
            ode.integrate(&mut model, (0.0, 1.0), &y0, Grid::None, &mut NoOutput)
                .expect("run")
                .stats
        })
    });
    let rider_b = rider::RiderBConfig::default().check().expect("rider B");
    g.bench_function("class_c_1s_rider_b", |b| {
        b.iter(|| {
            let mut model = ForwardModel::new(
                &bike,
                &cfg,
                &profile,
                bike_planar::forward::RiderBLoop::new(rider_b),
                Coast,
            )
            .expect("model");
            let y0 = model.resting_state(10.0);
            ode.integrate(&mut model, (0.0, 1.0), &y0, Grid::None, &mut NoOutput)
                .expect("run")
                .stats
        })
    });
    let rider_a = rider::RiderAConfig::default().check().expect("rider A");
    let ode16 = Dopri5::new(Settings::new(1e-4, 1e-6)).expect("settings");
    g.bench_function("class_c_1s_rider_a", |b| {
        b.iter(|| {
            let mut model =
                bike_planar::rider_loop::RiderACoupled::new(&bike, &cfg, &profile, rider_a, Coast)
                    .expect("model");
            let y0 = model.resting_state(10.0);
            ode16
                .integrate(&mut model, (0.0, 1.0), &y0, Grid::None, &mut NoOutput)
                .expect("run")
                .stats
        })
    });
    g.finish();
}

criterion_group!(benches, bench_b1, bench_forward);
criterion_main!(benches);
