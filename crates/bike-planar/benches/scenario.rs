//! Criterion benchmark of one design evaluation per scenario of thesis 5.2.1
//! (`bike_planar::scenario`): the reference design simulated and its J1, J2 computed, with
//! the scenario defaults (1 s run-in, Dopri5 rtol 1e-4, atol 1e-6, 500 Hz output).
//!
//! - `scenario/braking`: 10 -> 4 m/s in 2 s on class D (3 s simulated);
//! - `scenario/acceleration`: 7.2 -> 11.1 m/s in 1 s on class C (2 s);
//! - `scenario/whoops-0.2`: ten 0.2 m whoops at 13.4 -> 10.2 -> 12.2 m/s with the pitch aid
//!   (4.2 s).
//!
//! Run: `cargo bench -p bike-planar --bench scenario`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use std::hint::black_box;

use bike_planar::params::BikeConfig;
use bike_planar::scenario::{
    Manoeuvre, ManoeuvreConfig, ManoeuvreKind, REFERENCE_DESIGN, SuspensionSet,
};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench_scenarios(c: &mut Criterion) {
    let bike = BikeConfig::default().check().expect("preset is valid");
    let mut g = c.benchmark_group("scenario");
    g.sample_size(20);
    for (name, kind) in [
        ("braking", ManoeuvreKind::Braking),
        ("acceleration", ManoeuvreKind::Acceleration),
        ("whoops-0.2", ManoeuvreKind::Whoops),
    ] {
        let sc = Manoeuvre::new(
            &bike,
            SuspensionSet::reference(&bike),
            &ManoeuvreConfig::new(kind),
        )
        .expect("scenario");
        let reference = sc.reference().expect("reference feasible");
        g.bench_function(name, |b| {
            b.iter(|| {
                sc.evaluate(black_box(&REFERENCE_DESIGN), &reference)
                    .expect("evaluation")
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_scenarios);
criterion_main!(benches);
