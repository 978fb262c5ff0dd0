//! Whole runs: reproducibility for any thread count, checkpoint/resume equal to the
//! uninterrupted run, failing evaluations, constraint domination on problems with known
//! fronts, termination reasons, initial designs, and the errors a run can return.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use optim_nsga2::problems::{TestProblem, TestProblemKind};
use optim_nsga2::{
    Checkpoint, CheckpointSink, Control, Error, EvaluationError, GenerationLog, GenerationReport,
    Individual, NoObserver, Nsga2, Nsga2Result, Nsga2Settings, Problem, StallIndicator,
    StallSettings, Termination,
};

fn settings(population_size: usize, max_generations: usize, seed: u64) -> Nsga2Settings {
    Nsga2Settings {
        population_size,
        max_generations: Some(max_generations),
        seed,
        ..Default::default()
    }
}

fn nsga2(s: Nsga2Settings) -> Nsga2 {
    Nsga2::new(s.check().expect("valid settings"))
}

/// Every bit of an individual, for exact comparisons (NaN-safe): the serialised checkpoint
/// form, which writes each f64 with the digits that read back to the same bits.
fn bits<S>(i: &Individual<S>) -> String {
    serde_json::to_string(i).unwrap()
}

fn assert_identical<S, T>(a: &Nsga2Result<S>, b: &Nsga2Result<T>) {
    assert_eq!(a.generation, b.generation);
    assert_eq!(a.evaluations, b.evaluations);
    assert_eq!(a.failed_evaluations, b.failed_evaluations);
    assert_eq!(a.termination, b.termination);
    assert_eq!(a.population.len(), b.population.len());
    for (k, (x, y)) in a.population.iter().zip(&b.population).enumerate() {
        assert_eq!(bits(x), bits(y), "individual {k} differs");
    }
}

/// ZDT1 whose evaluation time varies with x, so that two threads finish in a varying
/// order (work stealing); the values are those of ZDT1.
struct UnevenZdt1(TestProblem);

impl Problem for UnevenZdt1 {
    type Side = ();
    fn bounds(&self) -> Vec<(f64, f64)> {
        self.0.bounds()
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64], f: &mut [f64], g: &mut [f64]) -> Result<(), EvaluationError> {
        let spins = (x[1] * 20_000.0) as u64;
        let mut acc = 0u64;
        for k in 0..spins {
            acc = std::hint::black_box(acc.wrapping_add(k));
        }
        std::hint::black_box(acc);
        self.0.evaluate(x, f, g)
    }
}

#[test]
fn one_and_two_threads_give_identical_bits() {
    let problem = UnevenZdt1(TestProblem::new(TestProblemKind::Zdt1));
    let algo = nsga2(Nsga2Settings {
        hypervolume_reference: Some(vec![1.1, 1.1]),
        ..settings(40, 30, 11)
    });
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| algo.run(&problem).unwrap())
    };
    let one = run(1);
    let two = run(2);
    assert_identical(&one, &two);
    // And the serial path agrees with both.
    let serial = nsga2(Nsga2Settings {
        parallel: false,
        hypervolume_reference: Some(vec![1.1, 1.1]),
        ..settings(40, 30, 11)
    })
    .run(&problem)
    .unwrap();
    assert_identical(&one, &serial);
    // A different seed gives a different run (the comparison above is not vacuous).
    let other = nsga2(settings(40, 30, 12)).run(&problem).unwrap();
    assert_ne!(bits(&other.population[0]), bits(&one.population[0]));
}

#[test]
fn resume_from_any_generation_equals_the_uninterrupted_run() {
    for (kind, n, g) in [
        (TestProblemKind::Zdt3, 24, 20),
        (TestProblemKind::Constr, 21, 15), // odd N, constraints
        (TestProblemKind::Dtlz2, 16, 12),  // three objectives
    ] {
        let problem = TestProblem::new(kind);
        let algo = nsga2(Nsga2Settings {
            stall: Some(StallSettings {
                indicator: StallIndicator::Spread,
                window: 4,
                tolerance: 1e-12, // tracked (the history is in the checkpoint) but not met
            }),
            ..settings(n, g, 5)
        });
        let saved = Mutex::new(Vec::new());
        let mut sink = |c: &Checkpoint| -> std::io::Result<()> {
            saved
                .lock()
                .unwrap()
                .push(c.to_json().map_err(std::io::Error::other)?);
            Ok(())
        };
        let full = algo
            .run_with(&problem, &mut NoObserver, Some(&mut sink))
            .unwrap();
        let saved = saved.into_inner().unwrap();
        assert_eq!(saved.len(), g + 1, "{kind}: one checkpoint per generation");
        for k in [0, 1, g / 2, g - 1, g] {
            let checkpoint = Checkpoint::from_json(&saved[k]).unwrap();
            assert_eq!(checkpoint.generation, k);
            let resumed = algo
                .resume(&problem, &checkpoint, &mut NoObserver, None)
                .unwrap();
            assert_identical(&full, &resumed);
        }
    }
}

/// A sink that keeps only the latest checkpoint, as the CLI's file does (in memory: the
/// library touches no files).
#[derive(Default)]
struct LatestSink(Option<String>);

impl CheckpointSink for LatestSink {
    fn save(&mut self, checkpoint: &Checkpoint) -> std::io::Result<()> {
        self.0 = Some(checkpoint.to_json().map_err(std::io::Error::other)?);
        Ok(())
    }
}

#[test]
fn latest_checkpoint_resumes_and_extends_a_run() {
    let problem = TestProblem::new(TestProblemKind::Zdt2);
    // A run "killed" after generation 6 (its last checkpoint kept) ...
    let mut sink = LatestSink::default();
    nsga2(settings(20, 6, 9))
        .run_with(&problem, &mut NoObserver, Some(&mut sink))
        .unwrap();
    // ... resumed with a larger budget equals the run that was given it from the start.
    let longer = nsga2(settings(20, 14, 9));
    let checkpoint = Checkpoint::from_json(sink.0.as_deref().unwrap()).unwrap();
    assert_eq!(checkpoint.generation, 6);
    let mut log = GenerationLog::default();
    let resumed = longer
        .resume(&problem, &checkpoint, &mut log, None)
        .unwrap();
    assert_identical(&longer.run(&problem).unwrap(), &resumed);
    let generations: Vec<usize> = log.rows.iter().map(|r| r.generation).collect();
    assert_eq!(generations, (7..=14).collect::<Vec<_>>());
    // Malformed text is a run-time error.
    let e = Checkpoint::from_json("{").unwrap_err();
    assert!(matches!(e, Error::CheckpointFormat(_)) && !e.is_parameter_error());
}

/// ZDT1 whose side output is the design's g-function value (as a simulation's secondary
/// results), and a counter of evaluations.
struct WithSide(TestProblem, AtomicUsize);

impl Problem for WithSide {
    type Side = (f64, Vec<f64>);
    fn bounds(&self) -> Vec<(f64, f64)> {
        self.0.bounds()
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn evaluate(
        &self,
        x: &[f64],
        f: &mut [f64],
        g: &mut [f64],
    ) -> Result<Self::Side, EvaluationError> {
        self.1.fetch_add(1, Ordering::Relaxed);
        self.0.evaluate(x, f, g)?;
        Ok((f[1] / (1.0 - (f[0] / f[1]).sqrt()), x.to_vec()))
    }
}

/// Side outputs travel with their individuals through survival (each one is that of its
/// own design), do not change the run (same bits as without them), and a resumed run
/// recomputes them for the restored survivors only (its objectives stay the checkpoint's).
#[test]
fn side_outputs_stay_with_their_individuals_and_survive_a_resume() {
    let plain = TestProblem::new(TestProblemKind::Zdt1);
    let problem = WithSide(plain.clone(), Default::default());
    let algo = nsga2(settings(20, 8, 4));
    let full = algo.run(&problem).unwrap();
    assert_eq!(problem.1.load(Ordering::Relaxed), full.evaluations);
    assert_identical(&algo.run(&plain).unwrap(), &full);
    for i in &full.population {
        let (_, x) = i.side.as_ref().unwrap();
        assert_eq!(x, &i.x);
    }
    let mut sink = LatestSink::default();
    nsga2(settings(20, 5, 4))
        .run_with(&problem, &mut NoObserver, Some(&mut sink))
        .unwrap();
    let checkpoint = Checkpoint::from_json(sink.0.as_deref().unwrap()).unwrap();
    let before = problem.1.load(Ordering::Relaxed);
    let resumed = algo
        .resume(&problem, &checkpoint, &mut NoObserver, None)
        .unwrap();
    let extra = problem.1.load(Ordering::Relaxed) - before;
    // 3 generations of 20, plus at most the 20 restored survivors once more
    assert!((60..=80).contains(&extra), "{extra}");
    for (a, b) in full.population.iter().zip(&resumed.population) {
        assert_eq!(bits(a), bits(b));
        assert_eq!(
            a.side.as_ref().unwrap().0.to_bits(),
            b.side.as_ref().unwrap().0.to_bits()
        );
        assert_eq!(b.side.as_ref().unwrap().1, b.x);
    }
}

#[test]
fn a_failing_sink_stops_the_run_with_an_error() {
    let problem = TestProblem::new(TestProblemKind::Zdt1);
    let mut sink = |c: &Checkpoint| -> std::io::Result<()> {
        if c.generation == 2 {
            Err(std::io::Error::other("disk full"))
        } else {
            Ok(())
        }
    };
    let e = nsga2(settings(8, 5, 1))
        .run_with(&problem, &mut NoObserver, Some(&mut sink))
        .unwrap_err();
    assert!(
        matches!(e, Error::CheckpointWrite { generation: 2, .. }),
        "{e}"
    );
}

#[test]
fn checkpoints_of_another_run_are_refused() {
    let problem = TestProblem::new(TestProblemKind::Zdt1);
    let saved = Mutex::new(None);
    let mut sink = |c: &Checkpoint| -> std::io::Result<()> {
        *saved.lock().unwrap() = Some(c.clone());
        Ok(())
    };
    nsga2(settings(8, 3, 1))
        .run_with(&problem, &mut NoObserver, Some(&mut sink))
        .unwrap();
    let c = saved.into_inner().unwrap().unwrap();
    let mismatch = |algo: Nsga2, p: &dyn Problem<Side = ()>| match algo.resume(
        &p,
        &c,
        &mut NoObserver,
        None,
    ) {
        Err(Error::CheckpointMismatch(msg)) => msg,
        other => panic!("expected a mismatch, got {other:?}"),
    };
    assert!(mismatch(nsga2(settings(8, 3, 2)), &problem).contains("seed"));
    assert!(mismatch(nsga2(settings(12, 3, 1)), &problem).contains("population_size"));
    let eta = Nsga2Settings {
        crossover_eta: 15.0,
        ..settings(8, 3, 1)
    };
    assert!(mismatch(nsga2(eta), &problem).contains("crossover_eta"));
    let keep_duplicates = Nsga2Settings {
        eliminate_duplicates: false,
        ..settings(8, 3, 1)
    };
    assert!(mismatch(nsga2(keep_duplicates), &problem).contains("eliminate_duplicates"));
    assert!(
        mismatch(
            nsga2(settings(8, 3, 1)),
            &TestProblem::new(TestProblemKind::Zdt4)
        )
        .contains("problem")
    );
    // Tampered contents are a format error.
    let mut bad = c.clone();
    bad.population[0].x[0] = 2.0; // outside [0, 1]
    let e = nsga2(settings(8, 3, 1))
        .resume(&problem, &bad, &mut NoObserver, None)
        .unwrap_err();
    assert!(matches!(e, Error::CheckpointFormat(_)), "{e}");
    let mut bad = c.clone();
    bad.population.pop();
    let e = nsga2(settings(8, 3, 1))
        .resume(&problem, &bad, &mut NoObserver, None)
        .unwrap_err();
    assert!(matches!(e, Error::CheckpointFormat(_)), "{e}");
    let mut bad = c;
    bad.version = 99;
    let e = nsga2(settings(8, 3, 1))
        .resume(&problem, &bad, &mut NoObserver, None)
        .unwrap_err();
    assert!(matches!(e, Error::CheckpointFormat(_)), "{e}");
    assert!(matches!(
        Checkpoint::from_json("{ not json"),
        Err(Error::CheckpointFormat(_))
    ));
}

/// ZDT1 that fails in three ways: `Err` when x2 > 0.8, a NaN objective when x3 > 0.8, and a
/// panic for the one design whose x1 is exactly 0.123 (given as an initial design).
struct Fragile {
    inner: TestProblem,
    calls: AtomicUsize,
}

impl Problem for Fragile {
    type Side = ();
    fn bounds(&self) -> Vec<(f64, f64)> {
        self.inner.bounds()
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64], f: &mut [f64], g: &mut [f64]) -> Result<(), EvaluationError> {
        self.calls.fetch_add(1, Ordering::Relaxed);
        if x[0] == 0.123 {
            panic!("solver blew up");
        }
        if x[1] > 0.8 {
            return Err("simulation diverged".into());
        }
        self.inner.evaluate(x, f, g)?;
        if x[2] > 0.8 {
            f[1] = f64::NAN;
        }
        Ok(())
    }
}

#[test]
fn failing_evaluations_are_infeasible_and_the_run_goes_on() {
    let problem = Fragile {
        inner: TestProblem::with_dimensions(TestProblemKind::Zdt1, 5, 2).unwrap(),
        calls: AtomicUsize::new(0),
    };
    let mut explosive = vec![0.5; 5];
    explosive[0] = 0.123;
    let mut gen0: Vec<Individual> = Vec::new();
    let mut observer = |r: &GenerationReport<'_>| {
        if r.summary.generation == 0 {
            gen0 = r.population.to_vec();
        }
        Control::Continue
    };
    let result = nsga2(Nsga2Settings {
        initial_designs: vec![explosive],
        ..settings(40, 40, 3)
    })
    .run_with(&problem, &mut observer, None)
    .unwrap();
    assert_eq!(result.evaluations, problem.calls.load(Ordering::Relaxed));
    // Generation 0 holds all three kinds of failure (40 random designs: P(x2 > 0.8) = 0.2).
    let reasons: Vec<&str> = gen0.iter().filter_map(|i| i.failure.as_deref()).collect();
    assert!(
        reasons
            .iter()
            .any(|r| r.contains("panicked: solver blew up")),
        "{reasons:?}"
    );
    assert!(reasons.contains(&"simulation diverged"), "{reasons:?}");
    assert!(
        reasons.iter().any(|r| r.contains("objective 1 is NaN")),
        "{reasons:?}"
    );
    for i in gen0.iter().filter(|i| i.failed()) {
        assert_eq!(i.violation, f64::INFINITY);
        assert!(!i.is_feasible());
        assert!(i.objectives.iter().all(|v| v.is_nan()));
    }
    // Failed individuals rank behind every evaluated one.
    let worst_ok = gen0
        .iter()
        .filter(|i| !i.failed())
        .map(|i| i.rank)
        .max()
        .unwrap();
    assert!(
        gen0.iter()
            .filter(|i| i.failed())
            .all(|i| i.rank > worst_ok)
    );
    // The run went on; failures were counted; the final front holds none of them and has
    // escaped the failing region.
    assert!(result.failed_evaluations >= reasons.len());
    assert_eq!(result.termination, Termination::MaxGenerations);
    let front = result.pareto_front();
    assert!(!front.is_empty());
    assert!(
        front
            .iter()
            .all(|i| !i.failed() && i.x[1] <= 0.8 && i.x[2] <= 0.8)
    );
}

#[test]
fn a_problem_that_always_fails_still_terminates() {
    struct Broken;
    impl Problem for Broken {
        type Side = ();
        fn bounds(&self) -> Vec<(f64, f64)> {
            vec![(0.0, 1.0); 3]
        }
        fn num_objectives(&self) -> usize {
            2
        }
        fn evaluate(&self, _: &[f64], _: &mut [f64], _: &mut [f64]) -> Result<(), EvaluationError> {
            Err(EvaluationError::new("no licence"))
        }
    }
    let mut log = GenerationLog::default();
    let result = nsga2(Nsga2Settings {
        hypervolume_reference: Some(vec![1.0, 1.0]),
        ..settings(8, 4, 0)
    })
    .run_with(&Broken, &mut log, None)
    .unwrap();
    assert_eq!(result.failed_evaluations, 40);
    assert!(result.pareto_front().is_empty());
    assert!(
        result
            .population
            .iter()
            .all(|i| i.failure.as_deref() == Some("no licence"))
    );
    let last = log.rows.last().unwrap();
    assert_eq!((last.front_size, last.feasible), (0, 0));
    assert_eq!(last.best_objectives, None);
    assert_eq!(last.hypervolume, Some(0.0));
}

/// Largest and mean distance (objective space) from each point of `front` to the densely
/// sampled `truth`.
fn distances_to(front: &[Vec<f64>], truth: &[Vec<f64>]) -> (f64, f64) {
    let d: Vec<f64> = front
        .iter()
        .map(|a| {
            truth
                .iter()
                .map(|t| ((a[0] - t[0]).powi(2) + (a[1] - t[1]).powi(2)).sqrt())
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    (
        d.iter().copied().fold(0.0, f64::max),
        d.iter().sum::<f64>() / d.len() as f64,
    )
}

/// CONSTR (Deb 2001): the Pareto front is f2 = (7 - 9 f1)/f1 on [7/18, 2/3] (constraint g1
/// active, x2 = 6 - 9 x1) and f2 = 1/f1 on [2/3, 1] (x2 = 0). Without constraint domination
/// the front would be f2 = 1/f1 throughout, below the constrained front for f1 < 2/3; no
/// feasible point can lie below the true front.
#[test]
fn constraint_domination_finds_the_constr_front() {
    let problem = TestProblem::new(TestProblemKind::Constr);
    let result = nsga2(settings(100, 150, 21)).run(&problem).unwrap();
    let front = result.pareto_front();
    assert!(front.len() >= 90, "front size {}", front.len());
    let curve = |f1: f64| {
        if f1 < 2.0 / 3.0 {
            (7.0 - 9.0 * f1) / f1
        } else {
            1.0 / f1
        }
    };
    for i in &front {
        assert!(i.is_feasible() && i.constraints.iter().all(|g| *g <= 0.0));
        let (f1, f2) = (i.objectives[0], i.objectives[1]);
        assert!(
            f1 >= 7.0 / 18.0 - 1e-12,
            "f1 = {f1} below the feasible front's start"
        );
        // Feasible points cannot beat the front (up to rounding of the objectives: 1e-12).
        assert!(f2 >= curve(f1) - 1e-12, "({f1}, {f2}) below the front");
    }
    // Converged: the true front sampled every 3e-5 in f1 (sampling error < 3e-4 in
    // distance). Measured over seeds 21-23 at 150 and 1,000 generations: mean distance
    // 0.9e-3 - 1.3e-3, largest 5e-3 - 1.2e-2 (points near the kink at f1 = 2/3, where the
    // front is steep); the bounds are about 4 and 2.5 times those.
    let truth: Vec<Vec<f64>> = (0..=20_000)
        .map(|k| {
            let f1 = 7.0 / 18.0 + (1.0 - 7.0 / 18.0) * f64::from(k) / 20_000.0;
            vec![f1, curve(f1)]
        })
        .collect();
    let (largest, mean) = distances_to(&result.front_objectives(), &truth);
    assert!(
        mean < 5e-3 && largest < 3e-2,
        "mean {mean}, largest {largest}"
    );
    let lo = front
        .iter()
        .map(|i| i.objectives[0])
        .fold(f64::INFINITY, f64::min);
    let hi = front.iter().map(|i| i.objectives[0]).fold(0.0, f64::max);
    assert!(lo < 0.42 && hi > 0.98, "front spans f1 in [{lo}, {hi}]");
    assert!(front.iter().filter(|i| i.objectives[0] < 2.0 / 3.0).count() >= 20);
}

/// SRN (Srinivas & Deb 1994). f1 + f2 = (x1 + 2.5)^2 - 1/4, so x1 = -2.5 (x2 in [2.5,
/// 14.79]) is the often-quoted Pareto set; the front continues along the active constraints:
/// g2 (x1 = 3 x2 - 10, x2 in [2.5, 3.7], down to the smallest feasible f1 = 2 + 8.1 = 10.1)
/// and g1 (the circle of radius 15, up to f1 = 223). Without g2 no front point would have
/// f1 < 22.25 (x1 = -2.5, x2 = 1).
#[test]
fn constraint_domination_finds_the_srn_front() {
    let problem = TestProblem::new(TestProblemKind::Srn);
    let result = nsga2(settings(100, 150, 4)).run(&problem).unwrap();
    let front = result.pareto_front();
    assert!(front.len() >= 90, "front size {}", front.len());
    for i in &front {
        assert!(i.is_feasible() && i.constraints.iter().all(|g| *g <= 0.0));
        let (f1, f2) = (i.objectives[0], i.objectives[1]);
        assert!(f1 + f2 >= -0.25 - 1e-9, "f1 + f2 = {}", f1 + f2);
        assert!(f1 >= 10.1 - 1e-9, "f1 = {f1} below the feasible minimum");
    }
    // The three parts of the true front, sampled 2,000 times each, non-dominated samples
    // kept (spacing below 0.2 in objective space).
    let mut samples = Vec::new();
    let (mut f, mut g) = ([0.0; 2], [0.0; 2]);
    let phi0 = std::f64::consts::PI - (14.79f64 / 15.0).asin();
    for k in 0..=2_000 {
        let t = f64::from(k) / 2_000.0;
        for x in [
            [-2.5, 2.5 + 12.29 * t],
            [3.0 * (2.5 + 1.2 * t) - 10.0, 2.5 + 1.2 * t],
            [
                15.0 * (phi0 + (2.1 - phi0) * t).cos(),
                15.0 * (phi0 + (2.1 - phi0) * t).sin(),
            ],
        ] {
            problem.evaluate(&x, &mut f, &mut g).unwrap();
            samples.push(f.to_vec());
        }
    }
    let ranks = optim_nsga2::sorting::non_dominated_ranks(&samples, None).unwrap();
    let truth: Vec<Vec<f64>> = samples
        .into_iter()
        .zip(ranks)
        .filter(|(_, r)| *r == 0)
        .map(|(p, _)| p)
        .collect();
    // Measured over seeds 4-6: mean distance 0.22-0.28, largest 1.5-2.7, on a front about
    // 300 long; the bounds are about 3.5 and 2 times those.
    let (largest, mean) = distances_to(&result.front_objectives(), &truth);
    assert!(
        mean < 1.0 && largest < 6.0,
        "mean {mean}, largest {largest}"
    );
    let lo = front
        .iter()
        .map(|i| i.objectives[0])
        .fold(f64::INFINITY, f64::min);
    let hi = front.iter().map(|i| i.objectives[0]).fold(0.0, f64::max);
    assert!(lo < 11.0 && hi > 215.0, "front spans f1 in [{lo}, {hi}]");
    assert!(front.iter().filter(|i| i.objectives[0] < 22.25).count() >= 3);
}

#[test]
fn termination_reasons_and_counters() {
    let problem = TestProblem::new(TestProblemKind::Zdt1);
    let r = nsga2(settings(10, 7, 0)).run(&problem).unwrap();
    assert_eq!(
        (r.generation, r.evaluations, r.termination),
        (7, 80, Termination::MaxGenerations)
    );
    let by_evals = Nsga2Settings {
        max_evaluations: Some(1_050),
        ..settings(100, 1_000, 0)
    };
    let r = nsga2(by_evals).run(&problem).unwrap();
    assert_eq!(
        (r.generation, r.evaluations, r.termination),
        (9, 1_000, Termination::MaxEvaluations)
    );
    // pymoo's budget: 250 populations of 100 = 25,000 evaluations exactly.
    let pymoo = Nsga2Settings {
        max_evaluations: Some(25_000),
        max_generations: None,
        ..settings(100, 0, 0)
    };
    let r = nsga2(pymoo)
        .run(&TestProblem::with_dimensions(TestProblemKind::Zdt1, 2, 2).unwrap())
        .unwrap();
    assert_eq!((r.generation, r.evaluations), (249, 25_000));
    let mut stop_at_3 = |r: &GenerationReport<'_>| {
        if r.summary.generation == 3 {
            Control::Stop
        } else {
            Control::Continue
        }
    };
    let r = nsga2(settings(10, 50, 0))
        .run_with(&problem, &mut stop_at_3, None)
        .unwrap();
    assert_eq!((r.generation, r.termination), (3, Termination::Stopped));
}

#[test]
fn a_stalled_front_stops_the_run() {
    // ZDT2 converges within a few hundred generations; then the hypervolume only jitters
    // (about 3e-4 relative from one generation to the next with N = 40), and the means of
    // two windows of 20 generations agree within 1e-4.
    let s = Nsga2Settings {
        hypervolume_reference: Some(vec![1.1, 1.1]),
        stall: Some(StallSettings {
            indicator: StallIndicator::Hypervolume,
            window: 20,
            tolerance: 1e-4,
        }),
        ..settings(40, 5_000, 2)
    };
    let mut log = GenerationLog::default();
    let r = nsga2(s)
        .run_with(&TestProblem::new(TestProblemKind::Zdt2), &mut log, None)
        .unwrap();
    let Termination::Stalled {
        indicator,
        relative_change,
    } = r.termination
    else {
        panic!("expected a stall, got {:?}", r.termination);
    };
    assert_eq!(indicator, StallIndicator::Hypervolume);
    assert!(
        r.generation >= 40 && r.generation < 5_000,
        "{}",
        r.generation
    );
    // The criterion is what the log shows, and the front had converged: ZDT2's front has
    // HV 0.5428 at this reference point; 40 points reach about 0.52.
    let hv: Vec<f64> = log
        .rows
        .iter()
        .map(|row| row.hypervolume.unwrap())
        .collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (previous, recent) = (
        mean(&hv[hv.len() - 40..hv.len() - 20]),
        mean(&hv[hv.len() - 20..]),
    );
    assert_eq!(relative_change, (recent - previous).abs() / previous);
    assert!(relative_change < 1e-4);
    assert!(recent > 0.5, "{recent}");
    // A spread criterion (gamultiobj's choice) also stops a converged run.
    let s = Nsga2Settings {
        stall: Some(StallSettings {
            window: 20,
            tolerance: 1e-3,
            ..Default::default()
        }),
        ..settings(40, 5_000, 2)
    };
    let r = nsga2(s)
        .run(&TestProblem::new(TestProblemKind::Zdt1))
        .unwrap();
    assert!(
        matches!(
            r.termination,
            Termination::Stalled {
                indicator: StallIndicator::Spread,
                ..
            }
        ),
        "{:?}",
        r.termination
    );
}

#[test]
fn generation_log_reports_every_generation() {
    let mut log = GenerationLog::default();
    let r = nsga2(Nsga2Settings {
        hypervolume_reference: Some(vec![1.1, 1.1]),
        ..settings(20, 10, 8)
    })
    .run_with(&TestProblem::new(TestProblemKind::Zdt1), &mut log, None)
    .unwrap();
    assert_eq!(log.rows.len(), 11);
    for (g, row) in log.rows.iter().enumerate() {
        assert_eq!(
            (row.generation, row.evaluations, row.feasible),
            (g, 20 * (g + 1), 20)
        );
        assert!(row.front_size >= 1 && row.hypervolume.unwrap() >= 0.0);
    }
    // The last row describes the result.
    let last = log.rows.last().unwrap();
    assert_eq!(last.front_size, r.pareto_front().len());
    let best_f1 = r
        .population
        .iter()
        .map(|i| i.objectives[0])
        .fold(f64::INFINITY, f64::min);
    assert_eq!(last.best_objectives.as_ref().unwrap()[0], best_f1);
    let hv = optim_nsga2::indicators::hypervolume(&r.front_objectives(), &[1.1, 1.1]).unwrap();
    assert_eq!(last.hypervolume, Some(hv));
}

#[test]
fn initial_designs_enter_generation_zero() {
    let designs = vec![vec![0.0; 30], vec![1.0; 30]];
    let mut first: Vec<Vec<f64>> = Vec::new();
    let mut observer = |r: &GenerationReport<'_>| {
        if r.summary.generation == 0 {
            first = r.population.iter().map(|i| i.x.clone()).collect();
        }
        Control::Continue
    };
    let s = Nsga2Settings {
        initial_designs: designs.clone(),
        ..settings(10, 2, 0)
    };
    nsga2(s)
        .run_with(
            &TestProblem::new(TestProblemKind::Zdt1),
            &mut observer,
            None,
        )
        .unwrap();
    for d in &designs {
        assert!(
            first.contains(d),
            "initial design missing from generation 0"
        );
    }
    // Designs that do not fit the problem are parameter errors naming the design.
    let problem = TestProblem::new(TestProblemKind::Zdt1);
    let wrong_len = Nsga2Settings {
        initial_designs: vec![vec![0.5; 29]],
        ..settings(10, 2, 0)
    };
    let e = nsga2(wrong_len).run(&problem).unwrap_err();
    assert!(
        matches!(e, Error::InvalidInitialDesign { index: 0, .. }),
        "{e}"
    );
    let mut outside = vec![0.5; 30];
    outside[4] = 1.5;
    let s = Nsga2Settings {
        initial_designs: vec![vec![0.5; 30], outside],
        ..settings(10, 2, 0)
    };
    let e = nsga2(s).run(&problem).unwrap_err();
    assert!(
        e.to_string().contains("initial design 1") && e.to_string().contains("variable 4"),
        "{e}"
    );
}

#[test]
fn invalid_problems_are_parameter_errors() {
    struct Bad(Vec<(f64, f64)>, usize);
    impl Problem for Bad {
        type Side = ();
        fn bounds(&self) -> Vec<(f64, f64)> {
            self.0.clone()
        }
        fn num_objectives(&self) -> usize {
            self.1
        }
        fn evaluate(&self, _: &[f64], f: &mut [f64], _: &mut [f64]) -> Result<(), EvaluationError> {
            f.fill(0.0);
            Ok(())
        }
    }
    let algo = nsga2(settings(8, 2, 0));
    for (p, what) in [
        (Bad(vec![], 2), "no variables"),
        (Bad(vec![(0.0, f64::NAN)], 2), "variable 0"),
        (Bad(vec![(0.0, 1.0), (2.0, 1.0)], 2), "variable 1"),
        (Bad(vec![(0.0, 1.0)], 0), "no objectives"),
    ] {
        let e = algo.run(&p).unwrap_err();
        assert!(
            e.is_parameter_error() && e.to_string().contains(what),
            "{e}"
        );
    }
    let wrong_ref = nsga2(Nsga2Settings {
        hypervolume_reference: Some(vec![1.0; 3]),
        ..settings(8, 2, 0)
    });
    let e = wrong_ref
        .run(&TestProblem::new(TestProblemKind::Zdt1))
        .unwrap_err();
    assert!(e.to_string().contains("hypervolume_reference"), "{e}");
}

#[test]
fn fixed_variables_odd_populations_and_no_duplicates() {
    struct Sphere2;
    impl Problem for Sphere2 {
        type Side = ();
        fn bounds(&self) -> Vec<(f64, f64)> {
            vec![(-1.0, 1.0), (0.25, 0.25), (-1.0, 1.0)]
        }
        fn num_objectives(&self) -> usize {
            2
        }
        fn evaluate(&self, x: &[f64], f: &mut [f64], _: &mut [f64]) -> Result<(), EvaluationError> {
            f[0] = (x[0] - 1.0).powi(2) + x[2] * x[2];
            f[1] = (x[0] + 1.0).powi(2) + x[2] * x[2];
            Ok(())
        }
    }
    let r = nsga2(settings(7, 30, 3)).run(&Sphere2).unwrap();
    assert_eq!((r.population.len(), r.evaluations), (7, 7 * 31));
    assert!(r.population.iter().all(|i| i.x[1] == 0.25));
    // Duplicate elimination (the default): no two designs of the population are equal.
    for (a, i) in r.population.iter().enumerate() {
        for j in &r.population[a + 1..] {
            assert_ne!(i.x, j.x);
        }
    }
}

fn nsga3_settings(population_size: usize, max_generations: usize, seed: u64) -> Nsga2Settings {
    Nsga2Settings {
        algorithm: optim_nsga2::Algorithm::Nsga3,
        crossover_probability: 1.0,
        crossover_eta: 30.0,
        ..settings(population_size, max_generations, seed)
    }
}

/// NSGA-III keeps NSGA-II's promises: 1 thread, 2 threads and the serial path give the
/// same bits; a resume from any generation's checkpoint gives the uninterrupted run - on a
/// three-objective problem, and on a constrained one with an odd population (infeasible
/// fronts, cut in population order).
#[test]
fn nsga3_is_reproducible_for_any_thread_count_and_resumes_bit_for_bit() {
    use optim_nsga2::ReferenceDirectionSettings;
    for (kind, n, g, dirs) in [
        (TestProblemKind::Dtlz1, 28, 25, Some(6)), // 28 directions
        (TestProblemKind::Constr, 21, 20, None),   // default: p = 20, 21 directions
    ] {
        let problem = TestProblem::new(kind);
        let s = Nsga2Settings {
            reference_directions: dirs.map(ReferenceDirectionSettings::das_dennis),
            ..nsga3_settings(n, g, 9)
        };
        let algo = nsga2(s.clone());
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| algo.run(&problem).unwrap())
        };
        let one = run(1);
        assert_identical(&one, &run(2));
        let serial = nsga2(Nsga2Settings {
            parallel: false,
            ..s.clone()
        })
        .run(&problem)
        .unwrap();
        assert_identical(&one, &serial);
        // NSGA-III is not NSGA-II under another name
        let nsga2_run = nsga2(Nsga2Settings {
            algorithm: optim_nsga2::Algorithm::Nsga2,
            reference_directions: None,
            ..s.clone()
        })
        .run(&problem)
        .unwrap();
        assert_ne!(bits(&nsga2_run.population[3]), bits(&one.population[3]));

        let saved = Mutex::new(Vec::new());
        let mut sink = |c: &Checkpoint| -> std::io::Result<()> {
            saved
                .lock()
                .unwrap()
                .push(c.to_json().map_err(std::io::Error::other)?);
            Ok(())
        };
        let full = algo
            .run_with(&problem, &mut NoObserver, Some(&mut sink))
            .unwrap();
        assert_identical(&one, &full);
        let saved = saved.into_inner().unwrap();
        for k in [0, 1, g / 2, g] {
            let checkpoint = Checkpoint::from_json(&saved[k]).unwrap();
            let resumed = algo
                .resume(&problem, &checkpoint, &mut NoObserver, None)
                .unwrap();
            assert_identical(&full, &resumed);
        }
        // A checkpoint of the NSGA-III run is refused by NSGA-II, and the other way round.
        let checkpoint = Checkpoint::from_json(&saved[g / 2]).unwrap();
        let other = nsga2(Nsga2Settings {
            algorithm: optim_nsga2::Algorithm::Nsga2,
            reference_directions: None,
            ..s.clone()
        });
        match other.resume(&problem, &checkpoint, &mut NoObserver, None) {
            Err(Error::CheckpointMismatch(m)) => assert!(m.contains("algorithm"), "{m}"),
            r => panic!("expected a mismatch, got {:?}", r.map(|r| r.generation)),
        }
    }
}

/// NSGA-III finds the constrained CONSTR front (feasible points only, on or above the
/// known front) and spreads over it.
#[test]
fn nsga3_handles_constraints() {
    let problem = TestProblem::new(TestProblemKind::Constr);
    let result = nsga2(nsga3_settings(100, 150, 21)).run(&problem).unwrap();
    let front = result.pareto_front();
    assert!(front.len() >= 90, "front size {}", front.len());
    for i in &front {
        assert!(i.is_feasible());
        let (f1, f2) = (i.objectives[0], i.objectives[1]);
        let curve = if f1 < 2.0 / 3.0 {
            (7.0 - 9.0 * f1) / f1
        } else {
            1.0 / f1
        };
        assert!(f1 >= 7.0 / 18.0 - 1e-12 && f2 >= curve - 1e-12);
        // within 5 % of the front: converged (a loose bound; NSGA-II's test is tighter)
        assert!(f2 <= curve * 1.05 + 0.05, "({f1}, {f2}) far from the front");
    }
}

/// Settings that NSGA-III rejects, each naming its key.
#[test]
fn nsga3_settings_are_checked() {
    use optim_nsga2::ReferenceDirectionSettings;
    let with = |r: ReferenceDirectionSettings, algorithm| Nsga2Settings {
        algorithm,
        reference_directions: Some(r),
        ..settings(20, 5, 0)
    };
    let e = with(
        ReferenceDirectionSettings::das_dennis(4),
        optim_nsga2::Algorithm::Nsga2,
    )
    .check()
    .unwrap_err();
    assert!(e.to_string().contains("reference_directions"), "{e}");
    let e = with(
        ReferenceDirectionSettings::das_dennis(0),
        optim_nsga2::Algorithm::Nsga3,
    )
    .check()
    .unwrap_err();
    assert!(
        e.to_string().contains("reference_directions.partitions"),
        "{e}"
    );
    let e = with(
        ReferenceDirectionSettings {
            inner_scaling: 0.0,
            ..ReferenceDirectionSettings::das_dennis(3)
        },
        optim_nsga2::Algorithm::Nsga3,
    )
    .check()
    .unwrap_err();
    assert!(e.to_string().contains("inner_scaling"), "{e}");
    // Too many directions for the problem: a parameter error when the run starts.
    let huge = nsga2(with(
        ReferenceDirectionSettings::das_dennis(1000),
        optim_nsga2::Algorithm::Nsga3,
    ));
    let e = huge
        .run(&TestProblem::new(TestProblemKind::Dtlz2))
        .unwrap_err();
    assert!(
        e.is_parameter_error() && e.to_string().contains("partitions"),
        "{e}"
    );
    // TOML/serde form of the brief: algorithm = "nsga3", reference_directions = { partitions = 12 }
    let s: Nsga2Settings = serde_json::from_str(
        r#"{ "algorithm": "nsga3", "reference_directions": { "partitions": 12 }, "max_generations": 1 }"#,
    )
    .unwrap();
    assert_eq!(s.reference_directions.unwrap().partitions, 12);
    assert_eq!(s.reference_directions.unwrap().inner_scaling, 0.5);
    assert!(
        serde_json::from_str::<Nsga2Settings>(r#"{ "reference_directions": { "partitons": 12 } }"#)
            .is_err()
    );
    // NSGA-II settings serialise without the new keys (configs and checkpoints unchanged)
    let json = serde_json::to_string(&settings(20, 5, 0)).unwrap();
    assert!(!json.contains("algorithm") && !json.contains("reference_directions"));
}
