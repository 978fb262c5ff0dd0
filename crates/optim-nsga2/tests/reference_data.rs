//! Tests against third-party data in `../shared/data/nsga2/` (skipped, saying so, when the
//! folder is absent): hypervolume known answers of the jMetal reference fronts, and NSGA-II
//! against pymoo 0.6.2 at pymoo's budget over 11 seeds, NSGA-III against pymoo's NSGA3 on
//! DTLZ1-2 (`fixtures/nsga3/`).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use std::path::{Path, PathBuf};

use optim_nsga2::indicators::{gd, hypervolume, igd, spread};
use optim_nsga2::problems::{TestProblem, TestProblemKind, parse_front_csv};
use optim_nsga2::{Nsga2, Nsga2Settings};
use rayon::prelude::*;

fn data_dir() -> Option<PathBuf> {
    workspace_tests::shared_data(env!("CARGO_MANIFEST_DIR"), "nsga2")
}

fn front(dir: &Path, file: &str) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(dir.join("reference_fronts").join(file)).unwrap();
    parse_front_csv(&text).unwrap()
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// `../shared/data/README.md`, "Known answers": exact 2-D sweeps of the jMetal fronts,
/// printed to six decimals, so they hold to 5e-7 (half a unit of the last digit); jMetal's
/// own `PISAHypervolumeTest` asserts ZDT1 = 0.6661 within 1e-4.
#[test]
fn hypervolume_of_the_reference_fronts() {
    let Some(dir) = data_dir() else { return };
    for (file, at_1, at_1_1) in [
        ("ZDT1.csv", 0.666160, 0.876160),
        ("ZDT2.csv", 0.332834, 0.542834),
        ("ZDT3.csv", 1.044032, 1.331369),
        ("ZDT4.csv", 0.666177, 0.876177),
        ("ZDT6.csv", 0.325624, 0.507546),
    ] {
        let f = front(&dir, file);
        let hv1 = hypervolume(&f, &[1.0, 1.0]).unwrap();
        let hv11 = hypervolume(&f, &[1.1, 1.1]).unwrap();
        assert!((hv1 - at_1).abs() < 5e-7, "{file}: {hv1} vs {at_1}");
        assert!((hv11 - at_1_1).abs() < 5e-7, "{file}: {hv11} vs {at_1_1}");
        // Each reference front is non-dominated: GD to itself is 0 and its hypervolume
        // approaches the continuous value from below (ZDT1, ZDT4: 2/3 at (1, 1)).
        assert_eq!(gd(&f, &f).unwrap(), 0.0);
    }
    assert!((hypervolume(&front(&dir, "ZDT1.csv"), &[1.0, 1.0]).unwrap() - 0.6661).abs() < 1e-4);
}

/// The 3-objective fronts (9,901 and 10,000 points) lie on the continuous fronts, so their
/// hypervolume is below the continuous one: DTLZ1 (simplex sum f = 1/2), reference
/// (1, 1, 1): 1 - (1/2)^3/6 = 0.979167; DTLZ2 (unit sphere), reference (1.1, 1.1, 1.1):
/// 1.1^3 - pi/6 = 0.807401. That upper bound is exact; how far below a sampled front lies
/// depends on its sampling (measured: DTLZ1 0.58 %, DTLZ2 1.22 %), so the lower bounds
/// (1 % and 2 %) only guard against regressions. The exactness of the 3-D sweep itself is
/// checked in the unit tests of `indicators` (against slicing, on these fronts, and against a
/// brute-force grid).
#[test]
fn hypervolume_of_the_three_objective_fronts() {
    let Some(dir) = data_dir() else { return };
    let hv = hypervolume(&front(&dir, "DTLZ1.3D.csv"), &[1.0; 3]).unwrap();
    let exact = 1.0 - 0.125 / 6.0;
    println!("DTLZ1.3D: {hv} vs continuous {exact}");
    assert!(
        hv < exact && hv > exact * (1.0 - 0.01),
        "DTLZ1: {hv} vs {exact}"
    );
    let hv = hypervolume(&front(&dir, "DTLZ2.3D.csv"), &[1.1; 3]).unwrap();
    let exact = 1.1f64.powi(3) - std::f64::consts::PI / 6.0;
    println!("DTLZ2.3D: {hv} vs continuous {exact}");
    assert!(
        hv < exact && hv > exact * (1.0 - 0.02),
        "DTLZ2: {hv} vs {exact}"
    );
}

struct Summary {
    hv: f64,
    igd: f64,
    spread: Option<f64>,
}

/// Runs NSGA-II at pymoo's budget (population 100, 25,000 evaluations, SBX p 0.9 eta 20,
/// polynomial mutation eta 20 with probability 1/n: the defaults) for `seeds`, in parallel
/// over the seeds, and returns the median hypervolume at 1.1 per objective, IGD against the
/// reference front and Deb's spread (two objectives).
fn run_medians(
    kind: TestProblemKind,
    reference: &[Vec<f64>],
    seeds: std::ops::Range<u64>,
) -> Summary {
    let problem = TestProblem::new(kind);
    let r = vec![1.1; reference[0].len()];
    let runs: Vec<(f64, f64, Option<f64>)> = seeds
        .into_par_iter()
        .map(|seed| {
            let settings = Nsga2Settings {
                max_evaluations: Some(25_000),
                seed,
                parallel: false,
                ..Default::default()
            };
            let result = Nsga2::new(settings.check().unwrap()).run(&problem).unwrap();
            assert_eq!(result.evaluations, 25_000);
            let f = result.front_objectives();
            let s = (f[0].len() == 2).then(|| spread(&f, Some(reference)).unwrap());
            (hypervolume(&f, &r).unwrap(), igd(&f, reference).unwrap(), s)
        })
        .collect();
    let mut hv: Vec<f64> = runs.iter().map(|r| r.0).collect();
    let mut ig: Vec<f64> = runs.iter().map(|r| r.1).collect();
    let mut sp: Vec<f64> = runs.iter().filter_map(|r| r.2).collect();
    Summary {
        hv: median(&mut hv),
        igd: median(&mut ig),
        spread: (!sp.is_empty()).then(|| median(&mut sp)),
    }
}

/// The claim of the crate: at pymoo's budget, over 11 seeds (0-10, the first eleven, not
/// chosen), the median hypervolume on ZDT1-3 is at least pymoo 0.6.2's median and the median
/// IGD at most pymoo's. Deterministic (the seeds fix the runs), so no tolerance: the
/// comparison is of the numbers.
///
/// Honest context, from `cargo run --release -p optim-nsga2 --example pymoo_compare 11 <k>`
/// for the seed blocks 11-21, 22-32 and 33-43: the hypervolume medians were at or above
/// pymoo's in every block, the IGD medians scattered around pymoo's (ZDT1 4.81e-3 - 4.92e-3
/// against 4.83e-3, ZDT3 5.26e-3 - 5.43e-3 against 5.27e-3). The two implementations are on
/// par; the margin on IGD is within seed-to-seed noise.
#[test]
fn at_least_as_good_as_pymoo_on_zdt1_to_3() {
    let Some(dir) = data_dir() else { return };
    let pymoo: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("pymoo/nsga2_pymoo_zdt1-3.json")).unwrap(),
    )
    .unwrap();
    let pymoo_median = |problem: &str, key: &str| {
        let mut v: Vec<f64> = pymoo[problem][key]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(v.len(), 11);
        median(&mut v)
    };
    let mut failures = Vec::new();
    for kind in [
        TestProblemKind::Zdt1,
        TestProblemKind::Zdt2,
        TestProblemKind::Zdt3,
    ] {
        let reference = front(
            &dir,
            &TestProblem::new(kind).reference_front_file().unwrap(),
        );
        let ours = run_medians(kind, &reference, 0..11);
        let (p_hv, p_igd) = (
            pymoo_median(kind.name(), "hv_ref1.1"),
            pymoo_median(kind.name(), "igd"),
        );
        println!(
            "{kind}: HV {:.5} (pymoo {p_hv:.5}), IGD {:.4e} (pymoo {p_igd:.4e}), spread {:.3}",
            ours.hv,
            ours.igd,
            ours.spread.unwrap()
        );
        if ours.hv < p_hv {
            failures.push(format!("{kind}: median HV {} < pymoo's {p_hv}", ours.hv));
        }
        if ours.igd > p_igd {
            failures.push(format!("{kind}: median IGD {} > pymoo's {p_igd}", ours.igd));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// The other problems, reported (`--nocapture`) with floors that only say "converged": the
/// median hypervolume at 1.1 per objective reaches 97 % of the reference front's (100
/// points against 1,000 lose about 0.5 % on the ZDT fronts; ZDT4's 21^9 local fronts and
/// ZDT6's biased density are the hard parts) - for DTLZ2, 100 points on a sphere octant
/// reach about 87 % of the continuous 0.8074, so its floor is 85 % of that.
#[test]
fn converges_on_zdt4_zdt6_dtlz1_dtlz2() {
    let Some(dir) = data_dir() else { return };
    for (kind, floor) in [
        (TestProblemKind::Zdt4, 0.97),
        (TestProblemKind::Zdt6, 0.97),
        (TestProblemKind::Dtlz1, 0.97),
        (TestProblemKind::Dtlz2, 0.85),
    ] {
        let problem = TestProblem::new(kind);
        let reference = front(&dir, &problem.reference_front_file().unwrap());
        let m = reference[0].len();
        let front_hv = if kind == TestProblemKind::Dtlz2 {
            1.1f64.powi(3) - std::f64::consts::PI / 6.0
        } else {
            hypervolume(&reference, &vec![1.1; m]).unwrap()
        };
        let ours = run_medians(kind, &reference, 0..11);
        println!(
            "{kind}: median HV {:.4} ({:.1} % of {front_hv:.4}), IGD {:.3e}",
            ours.hv,
            100.0 * ours.hv / front_hv,
            ours.igd
        );
        assert!(
            ours.hv > floor * front_hv,
            "{kind}: {} vs {front_hv}",
            ours.hv
        );
    }
}

/// `fixtures/nsga3/pymoo_nsga3.json`: pymoo 0.6.2's NSGA-III on DTLZ1/DTLZ2 (re-minted by
/// `fixtures/nsga3/regenerate.sh`; committed, so only the reference fronts need
/// `../shared/data`).
fn pymoo_nsga3() -> serde_json::Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/nsga3/pymoo_nsga3.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// NSGA-III against pymoo 0.6.2's `NSGA3` at the same settings and budget: Das-Dennis
/// directions with 12 partitions (91, pymoo's list), population 91, SBX p 1 eta 30,
/// polynomial mutation eta 20 as pymoo's `PM(eta=20)` does it (each child mutated with
/// probability 0.9, then each variable with 1/n: `mutation_individual_probability = 0.9`;
/// with every child mutated, a setting pymoo's run did not have, our DTLZ2 median HV was
/// 0.74312, below pymoo's smallest 0.74350), DTLZ1 (7 variables) for 400 populations and DTLZ2 (12) for
/// 250 (Deb & Jain 2014, Table III), seeds 0-10 for both. The claim: our median IGD (to
/// the jMetal front) is at most pymoo's largest over its 11 seeds and our median
/// hypervolume at 1.1 per objective at least pymoo's smallest - within pymoo's seed
/// spread, or better. Both sides score the whole feasible first front of the final
/// population. Deterministic (the seeds fix the runs): no tolerance. First, our IGD and
/// hypervolume of pymoo's own seed-0 front equal pymoo's numbers to 1e-12 relative (the
/// same definitions; the rest is summation order).
#[test]
fn nsga3_within_pymoo_spread_on_dtlz1_dtlz2() {
    use optim_nsga2::{Algorithm, Problem, ReferenceDirectionSettings};
    let pymoo = pymoo_nsga3();
    let Some(dir) = data_dir() else { return };
    let r = floats(&pymoo["hypervolume_reference"]);
    let mut failures = Vec::new();
    for (kind, name) in [
        (TestProblemKind::Dtlz1, "dtlz1"),
        (TestProblemKind::Dtlz2, "dtlz2"),
    ] {
        let p = &pymoo["problems"][name];
        let reference = front(
            &dir,
            &TestProblem::new(kind).reference_front_file().unwrap(),
        );
        let seed0: Vec<Vec<f64>> = p["seed0_front"]
            .as_array()
            .unwrap()
            .iter()
            .map(floats)
            .collect();
        let (their_igd, their_hv) = (floats(&p["front_igd"]), floats(&p["front_hv"]));
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        assert!(
            close(igd(&seed0, &reference).unwrap(), their_igd[0]),
            "{name}: IGD definition"
        );
        assert!(
            close(hypervolume(&seed0, &r).unwrap(), their_hv[0]),
            "{name}: HV definition"
        );

        let problem = TestProblem::new(kind);
        assert_eq!(
            problem.bounds().len() as u64,
            p["variables"].as_u64().unwrap()
        );
        let evaluations = p["evaluations"].as_u64().unwrap() as usize;
        let runs: Vec<(f64, f64)> = (0..11u64)
            .into_par_iter()
            .map(|seed| {
                let settings = Nsga2Settings {
                    algorithm: Algorithm::Nsga3,
                    reference_directions: Some(ReferenceDirectionSettings::das_dennis(12)),
                    population_size: 91,
                    crossover_probability: 1.0,
                    crossover_eta: 30.0,
                    mutation_eta: 20.0,
                    mutation_individual_probability: 0.9,
                    max_evaluations: Some(evaluations),
                    seed,
                    parallel: false,
                    ..Default::default()
                };
                let result = Nsga2::new(settings.check().unwrap()).run(&problem).unwrap();
                assert_eq!(result.evaluations, evaluations);
                let f = result.front_objectives();
                (igd(&f, &reference).unwrap(), hypervolume(&f, &r).unwrap())
            })
            .collect();
        let mut ours_igd: Vec<f64> = runs.iter().map(|v| v.0).collect();
        let mut ours_hv: Vec<f64> = runs.iter().map(|v| v.1).collect();
        let (lo_igd, hi_igd) = (
            their_igd.iter().copied().fold(f64::INFINITY, f64::min),
            their_igd.iter().copied().fold(0.0, f64::max),
        );
        let (lo_hv, hi_hv) = (
            their_hv.iter().copied().fold(f64::INFINITY, f64::min),
            their_hv.iter().copied().fold(0.0, f64::max),
        );
        let (m_igd, m_hv) = (median(&mut ours_igd), median(&mut ours_hv));
        println!(
            "{name}: ours IGD median {m_igd:.5e} (range {:.5e} - {:.5e}), pymoo {:.5e} \
             ({lo_igd:.5e} - {hi_igd:.5e}); HV median {m_hv:.6} ({:.6} - {:.6}), pymoo {:.6} \
             ({lo_hv:.6} - {hi_hv:.6})",
            ours_igd[0],
            ours_igd[10],
            median(&mut their_igd.clone()),
            ours_hv[0],
            ours_hv[10],
            median(&mut their_hv.clone()),
        );
        if m_igd > hi_igd {
            failures.push(format!("{name} IGD"));
            println!("{name}: median IGD {m_igd} > pymoo's largest {hi_igd}");
        }
        if m_hv < lo_hv {
            failures.push(format!("{name} HV"));
            println!("{name}: median HV {m_hv} < pymoo's smallest {lo_hv}");
        }
    }
    // Issue 19's DTLZ2 HV gap (our median 0.74312 below pymoo's smallest 0.74350) was
    // measured with a mutation pymoo's run did not have: its PM leaves 10 % of the children
    // unmutated (`prob=0.9`), ours mutated every child. At pymoo's setting our median is
    // 0.74356, within its spread - narrowly. Open (docs/validation/optimisation.md): pymoo
    // itself is insensitive to that setting (0.74399 with prob=1), ours is not.
    assert!(
        failures.is_empty(),
        "comparisons outside pymoo's seed spread: {failures:?}"
    );
}
