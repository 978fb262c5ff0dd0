//! NSGA-II against pymoo 0.6.2 at pymoo's budget: population 100, 25,000 evaluations, SBX
//! (p 0.9, eta 20), polynomial mutation (eta 20, per-variable probability 1/n), 11 seeds.
//! Prints, per problem, the median hypervolume (reference point 1.1 in every objective) and
//! the median IGD against the jMetal reference front, with pymoo's medians where
//! `../shared/data/nsga2/pymoo/nsga2_pymoo_zdt1-3.json` has them. Seeds `first_seed ..
//! first_seed + seeds` (default 0..1, a quick look that runs in seconds in a debug build,
//! as CI runs every example; the comparison of the docs is 11 seeds, release):
//!
//! ```sh
//! cargo run --release -p optim-nsga2 --example pymoo_compare 11 0
//! ```
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use std::path::Path;
use std::time::Instant;

use optim_nsga2::indicators::{hypervolume, igd};
use optim_nsga2::problems::{TestProblem, TestProblemKind, parse_front_csv};
use optim_nsga2::{Nsga2, Nsga2Settings};
use rayon::prelude::*;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seeds: u64 = std::env::args().nth(1).map_or(Ok(1), |s| s.parse())?;
    let seed0: u64 = std::env::args().nth(2).map_or(Ok(0), |s| s.parse())?;
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/nsga2");
    if !data.is_dir() {
        println!("{} not found: nothing to compare against", data.display());
        return Ok(());
    }
    let pymoo: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(
        data.join("pymoo/nsga2_pymoo_zdt1-3.json"),
    )?)?;
    println!("{seeds} seeds, population 100, 25,000 evaluations; HV reference 1.1 per objective\n");
    println!(
        "| problem | HV median | pymoo HV | IGD median | pymoo IGD | front size | ms per run |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    for kind in [
        TestProblemKind::Zdt1,
        TestProblemKind::Zdt2,
        TestProblemKind::Zdt3,
        TestProblemKind::Zdt4,
        TestProblemKind::Zdt6,
        TestProblemKind::Dtlz1,
        TestProblemKind::Dtlz2,
    ] {
        let problem = TestProblem::new(kind);
        let file = problem
            .reference_front_file()
            .expect("these problems have fronts");
        let reference = parse_front_csv(&std::fs::read_to_string(
            data.join("reference_fronts").join(file),
        )?)?;
        let m = reference[0].len();
        let r = vec![1.1; m];
        let t0 = Instant::now();
        let runs: Vec<(f64, f64, usize)> = (seed0..seed0 + seeds)
            .into_par_iter()
            .map(|seed| {
                let params = Nsga2Settings {
                    population_size: 100,
                    max_evaluations: Some(25_000),
                    seed,
                    parallel: false,
                    ..Default::default()
                }
                .check()
                .expect("valid settings");
                let result = Nsga2::new(params).run(&problem).expect("valid problem");
                let front = result.front_objectives();
                (
                    hypervolume(&front, &r).expect("finite front"),
                    igd(&front, &reference).expect("non-empty front"),
                    front.len(),
                )
            })
            .collect();
        let ms =
            t0.elapsed().as_secs_f64() * 1e3 / seeds as f64 * rayon::current_num_threads() as f64;
        let mut hv: Vec<f64> = runs.iter().map(|r| r.0).collect();
        let mut ig: Vec<f64> = runs.iter().map(|r| r.1).collect();
        let mut sizes: Vec<f64> = runs.iter().map(|r| r.2 as f64).collect();
        let p = &pymoo[kind.name()];
        let pymoo_median = |key: &str| -> String {
            p[key].as_array().map_or("-".into(), |a| {
                let mut v: Vec<f64> = a.iter().filter_map(|x| x.as_f64()).collect();
                format!("{:.4}", median(&mut v))
            })
        };
        let pymoo_igd = p["igd"].as_array().map_or("-".into(), |a| {
            let mut v: Vec<f64> = a.iter().filter_map(|x| x.as_f64()).collect();
            format!("{:.3e}", median(&mut v))
        });
        println!(
            "| {} | {:.4} | {} | {:.3e} | {} | {:.0} | {:.1} |",
            kind.name().to_uppercase(),
            median(&mut hv),
            pymoo_median("hv_ref1.1"),
            median(&mut ig),
            pymoo_igd,
            median(&mut sizes),
            ms
        );
    }
    println!("\n(ms per run: wall time x threads / seeds, an upper bound of the one-thread time)");
    Ok(())
}
