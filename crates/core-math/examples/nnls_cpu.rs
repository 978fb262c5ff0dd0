//! CPU-time measurement of the fixed-size NNLS solves on the benchmark's 256 estimator
//! problems (the same problems as `benches/nnls.rs`, group `nnls_estimator_10x5`).
//!
//! Criterion measures wall time, which on a shared machine includes the time the thread
//! waits for a core. This example reads the thread's own CPU time from
//! `/proc/thread-self/schedstat` (Linux) and reports the best of 15 rounds of 200 x 256
//! solves, which is what a solve costs when it has the core. A debug build (CI runs every
//! example with `cargo run --example`) does 3 rounds of 20 x 256, a second or so: its
//! numbers say only that the example runs; measure with `--release`.
//!
//! Run: `cargo run --release -p core-math --example nnls_cpu`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

#[path = "../tests/nnls_support/mod.rs"]
mod nnls_support;
use core_math::nnls::{NnlsOptions, nnls_fixed, nnls_fixed_warm};
use core_math::rng::{RandomStream, stream_id};
use nnls_support::{estimator_problem, perturb};
use std::hint::black_box;
/// The calling thread's CPU time \[ns\] (first field of `/proc/thread-self/schedstat`).
fn cpu_ns() -> u64 {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat")
        .expect("/proc/thread-self/schedstat (Linux only)");
    s.split_whitespace()
        .next()
        .and_then(|v| v.parse().ok())
        .expect("schedstat starts with the CPU time in ns")
}
fn main() {
    let opts = NnlsOptions::default();
    let mut rng = RandomStream::new(3110, stream_id(&[0]));
    let samples: Vec<_> = (0..256)
        .map(|_| {
            let (a0, b0) = estimator_problem(&mut rng);
            let x_prev = nnls_fixed(&a0, &b0, &opts).unwrap().x;
            let (a, b) = perturb(&mut rng, &a0, &b0, 1e-3);
            (a, b, x_prev)
        })
        .collect();
    // (rounds, repetitions per round): the full measurement in release, a quick run in debug
    let (rounds, reps) = if cfg!(debug_assertions) {
        (3, 20)
    } else {
        (15, 200)
    };
    for name in ["cold", "warm"] {
        let (mut best, mut best_wall) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..rounds {
            let (t0, w0) = (cpu_ns(), std::time::Instant::now());
            for _ in 0..reps {
                for s in &samples {
                    let r = if name == "warm" {
                        nnls_fixed_warm(black_box(&s.0), black_box(&s.1), &s.2, &opts)
                    } else {
                        nnls_fixed(black_box(&s.0), black_box(&s.1), &opts)
                    };
                    black_box(r.unwrap());
                }
            }
            let per_solve = reps as f64 * 256.0;
            let cpu = cpu_ns() - t0;
            best_wall = best_wall.min(w0.elapsed().as_nanos() as f64 / per_solve);
            // the kernel updates a running thread's CPU time at scheduler ticks: a round
            // shorter than a tick may read 0 and is not a measurement
            if cpu > 0 {
                best = best.min(cpu as f64 / per_solve);
            }
        }
        if best.is_finite() {
            println!("{name}: {best:.1} ns (min over {rounds} runs, CPU time)");
        } else {
            println!(
                "{name}: {best_wall:.1} ns (min over {rounds} runs, wall time: every round was \
                 shorter than the CPU clock's tick)"
            );
        }
    }
}
