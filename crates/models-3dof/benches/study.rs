//! Benchmarks of the index study (thesis 2.3): one run of each excitation at the study's
//! tolerances (rtol 1e-6, atol 1e-8, 1600 Hz output, elastic rider, zeta 0.42), and the
//! whole default study (4 excitations x 20 ratios x 2 rider variants) end to end on one
//! thread, including the road synthesis of `check()`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use models_3dof::study::{RiderVariant, StudySettings, run_one, run_study};

fn one_run(c: &mut Criterion) {
    let params = StudySettings::default().check().unwrap();
    let mut g = c.benchmark_group("study_one_run");
    for (i, e) in params.excitations.iter().enumerate() {
        g.bench_function(e.settings.name.as_str(), |b| {
            b.iter(|| run_one(black_box(&params), i, RiderVariant::Elastic, 0.42).unwrap())
        });
    }
    g.finish();
}

fn whole_study(c: &mut Criterion) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("study_whole");
    g.sample_size(10);
    g.bench_function("default_one_thread", |b| {
        b.iter(|| {
            pool.install(|| {
                let p = StudySettings::default().check().unwrap();
                run_study(black_box(&p)).unwrap()
            })
        })
    });
    g.finish();
}

criterion_group!(benches, one_run, whole_study);
criterion_main!(benches);
