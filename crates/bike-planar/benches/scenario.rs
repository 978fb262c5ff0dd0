//! Criterion benchmark of one design evaluation per scenario of thesis 5.2.1
//! (`bike_planar::scenario`): the reference design simulated and its J1, J2 computed, with
//! the scenario defaults (1 s run-in, Dopri5 rtol 1e-4, atol 1e-6, 500 Hz output).
//!
//! - `scenario/braking`: 10 -> 4 m/s in 2 s on class D (3 s simulated);
//! - `scenario/acceleration`: 7.2 -> 11.1 m/s in 1 s on class C (2 s);
//! - `scenario/whoops-0.2`: ten 0.2 m whoops at 13.4 -> 10.2 -> 12.2 m/s with the pitch aid
//!   (4.2 s);
//! - `scenario/whoops-0.2-active`, `scenario/whoops-0.3-active`: the same whoops (0.2 and
//!   0.3 m) ridden by the active rider (issue 18: at most 2x `whoops-0.2`);
//! - `scenario/jump-active`: the default table top at 11 m/s, active rider;
//! - `scenario/whoops-0.3-active-450-38kW`: the 0.3 m whoops of the chapter-5 run on the 450
//!   (`configs/optimise-full-active-450.toml`: the 450 preset, its whoops rider
//!   `presets::mx450_whoops_rider`, 38 kW at the rear wheel, the thesis' speeds).
//!
//! Each case twice: group `scenario` in wall-clock time, group `scenario-cpu` in the
//! thread's CPU time (`/proc/thread-self/schedstat`, ns; wall-clock time where it cannot be
//! read), which a loaded machine (2 cores shared by several builds) disturbs far less.
//!
//! Run: `cargo bench -p bike-planar --bench scenario`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use std::hint::black_box;
use std::time::{Duration, Instant};

use bike_planar::params::BikeConfig;
use bike_planar::scenario::{
    Manoeuvre, ManoeuvreConfig, ManoeuvreKind, REFERENCE_DESIGN, RiderChoice, SuspensionSet,
};
use criterion::{Criterion, criterion_group, criterion_main};

/// CPU time of this thread so far \[ns\] (Linux: the first field of
/// `/proc/thread-self/schedstat`, time spent on the CPU), `None` where it cannot be read.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn bench_scenarios(c: &mut Criterion) {
    let bike = BikeConfig::default().check().expect("preset is valid");
    let active = |kind, a: f64| ManoeuvreConfig {
        whoops_amplitude: a,
        rider: RiderChoice::Active,
        ..ManoeuvreConfig::new(kind)
    };
    let cases = [
        ("braking", ManoeuvreConfig::new(ManoeuvreKind::Braking)),
        (
            "acceleration",
            ManoeuvreConfig::new(ManoeuvreKind::Acceleration),
        ),
        ("whoops-0.2", ManoeuvreConfig::new(ManoeuvreKind::Whoops)),
        ("whoops-0.2-active", active(ManoeuvreKind::Whoops, 0.2)),
        ("whoops-0.3-active", active(ManoeuvreKind::Whoops, 0.3)),
        ("jump-active", active(ManoeuvreKind::Jump, 0.2)),
    ];
    let mut scenarios: Vec<_> = cases
        .iter()
        .map(|(name, cfg)| {
            let sc = Manoeuvre::new(&bike, SuspensionSet::reference(&bike), cfg).expect("scenario");
            let reference = sc.reference().expect("reference feasible");
            (*name, sc, reference)
        })
        .collect();
    {
        use bike_planar::presets;
        let mx450 = presets::mx450().check().expect("preset is valid");
        let cfg = ManoeuvreConfig {
            whoops_amplitude: 0.3,
            rider: RiderChoice::Active,
            rider_mass: presets::MX450_RIDER_MASS,
            active_rider: Some(presets::mx450_whoops_rider()),
            drive_power: Some(presets::MX450_DRIVE_POWER),
            ..ManoeuvreConfig::new(ManoeuvreKind::Whoops)
        };
        let sc = Manoeuvre::new(&mx450, SuspensionSet::mx450(), &cfg).expect("scenario");
        let reference = sc.reference().expect("reference feasible");
        scenarios.push(("whoops-0.3-active-450-38kW", sc, reference));
    }
    let mut g = c.benchmark_group("scenario");
    g.sample_size(20);
    for (name, sc, reference) in &scenarios {
        g.bench_function(*name, |b| {
            b.iter(|| {
                sc.evaluate(black_box(&REFERENCE_DESIGN), reference)
                    .expect("evaluation")
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("scenario-cpu");
    g.sample_size(20);
    for (name, sc, reference) in &scenarios {
        g.bench_function(*name, |b| {
            b.iter_custom(|iters| {
                let (c0, w0) = (thread_cpu_ns(), Instant::now());
                for _ in 0..iters {
                    black_box(
                        sc.evaluate(black_box(&REFERENCE_DESIGN), reference)
                            .expect("evaluation"),
                    );
                }
                match (c0, thread_cpu_ns()) {
                    (Some(a), Some(b)) => Duration::from_nanos(b.saturating_sub(a)),
                    _ => w0.elapsed(),
                }
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_scenarios);
criterion_main!(benches);
