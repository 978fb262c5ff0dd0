//! Benchmarks of `optim-nsga2`: a whole run at pymoo's budget and the kernels of a
//! generation. Seeded inputs; one shared configuration.
//!
//! ```sh
//! cargo bench -p optim-nsga2 --bench nsga2
//! ```
//!
//! Targets: ZDT1 at 25,000 evaluations on one thread <= 50 ms (pymoo 0.6.2 takes about 1.2 s
//! on the same machine). NSGA-III on DTLZ2 at the pymoo comparison's budget (91 directions,
//! 22,750 evaluations) beside NSGA-II on the same problem. The evaluation-overhead check (1 ms evaluations, 2 threads) is the
//! example `eval_overhead`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use std::hint::black_box;
use std::time::Duration;

use core_math::rng::RandomStream;
use criterion::{Criterion, criterion_group, criterion_main};
use optim_nsga2::indicators::hypervolume;
use optim_nsga2::problems::{TestProblem, TestProblemKind};
use optim_nsga2::sorting::{crowding_distances, non_dominated_ranks};
use optim_nsga2::{Algorithm, Nsga2, Nsga2Settings, ReferenceDirectionSettings};

fn config() -> Criterion {
    Criterion::default()
        .sample_size(20)
        .measurement_time(Duration::from_secs(5))
        .warm_up_time(Duration::from_secs(1))
}

fn pymoo_budget(parallel: bool) -> Nsga2 {
    let settings = Nsga2Settings {
        population_size: 100,
        max_evaluations: Some(25_000),
        seed: 1,
        parallel,
        ..Default::default()
    };
    Nsga2::new(settings.check().expect("valid settings"))
}

fn runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("run");
    let zdt1 = TestProblem::new(TestProblemKind::Zdt1);
    let serial = pymoo_budget(false);
    g.bench_function("zdt1_25000_evaluations_serial", |b| {
        b.iter(|| black_box(serial.run(black_box(&zdt1)).expect("runs")))
    });
    let parallel = pymoo_budget(true);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    g.bench_function("zdt1_25000_evaluations_rayon_1_thread", |b| {
        b.iter(|| one.install(|| black_box(parallel.run(black_box(&zdt1)).expect("runs"))))
    });
    let dtlz2 = TestProblem::new(TestProblemKind::Dtlz2);
    g.bench_function("dtlz2_25000_evaluations_serial", |b| {
        b.iter(|| black_box(serial.run(black_box(&dtlz2)).expect("runs")))
    });
    // NSGA-III at the budget of fixtures/nsga3 (pymoo 0.6.2 took 6 s for this run and the
    // DTLZ1 one together, single seed, measured when the fixture was minted)
    let nsga3 = Nsga2::new(
        Nsga2Settings {
            algorithm: Algorithm::Nsga3,
            reference_directions: Some(ReferenceDirectionSettings::das_dennis(12)),
            population_size: 91,
            crossover_probability: 1.0,
            crossover_eta: 30.0,
            max_evaluations: Some(22_750),
            seed: 1,
            parallel: false,
            ..Default::default()
        }
        .check()
        .expect("valid settings"),
    );
    g.bench_function("nsga3_dtlz2_22750_evaluations_serial", |b| {
        b.iter(|| black_box(nsga3.run(black_box(&dtlz2)).expect("runs")))
    });
    g.finish();
}

/// `n` points of a noisy convex front in `m` objectives (seeded).
fn cloud(n: usize, m: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = RandomStream::new(seed, 0);
    (0..n)
        .map(|_| {
            let mut p: Vec<f64> = (0..m).map(|_| rng.uniform()).collect();
            let norm = p.iter().map(|v| v * v).sum::<f64>().sqrt();
            let noise = 1.0 + 0.2 * rng.uniform();
            p.iter_mut().for_each(|v| *v = *v / norm * noise);
            p
        })
        .collect()
}

fn kernels(c: &mut Criterion) {
    let mut g = c.benchmark_group("kernels");
    for m in [2, 3] {
        let pts = cloud(200, m, 7);
        g.bench_function(format!("non_dominated_ranks_200x{m}"), |b| {
            b.iter(|| black_box(non_dominated_ranks(black_box(&pts), None).expect("finite")))
        });
        g.bench_function(format!("crowding_200x{m}"), |b| {
            b.iter(|| black_box(crowding_distances(black_box(&pts)).expect("finite")))
        });
    }
    for (n, m) in [(100, 2), (100, 3), (10_000, 3), (100, 4)] {
        let pts = cloud(n, m, 8);
        let r = vec![1.3; m];
        g.bench_function(format!("hypervolume_{n}x{m}"), |b| {
            b.iter(|| black_box(hypervolume(black_box(&pts), &r).expect("finite")))
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = config();
    targets = runs, kernels
}
criterion_main!(benches);
