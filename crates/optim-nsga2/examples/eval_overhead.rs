//! Overhead of the generation loop next to expensive evaluations: ZDT1 whose evaluation
//! busy-waits 1 ms (a stand-in for a simulation), population 100, on rayon pools of 1 and 2
//! threads. The ideal is evaluations x 1 ms / threads; the overhead is the excess. Also
//! checks that both runs give the same bits. By default 500 evaluations (generations 0-4),
//! one run per pool (a second or two, also in debug: CI runs every example); `full` makes
//! it 2,000 evaluations (generations 0-19) and the median of 3 runs.
//!
//! ```sh
//! cargo run --release -p optim-nsga2 --example eval_overhead [sleep] [full]
//! ```
//!
//! The evaluation busy-waits by default (it occupies a core, like a simulation); `sleep`
//! makes it sleep instead (it then needs no core, so other jobs on the machine disturb the
//! measurement less, but the timer's slack adds to every call). The time of the same run
//! with free evaluations (the loop alone) is printed too. Timings on a machine shared with
//! other jobs are upper bounds.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

use std::time::{Duration, Instant};

use optim_nsga2::problems::{TestProblem, TestProblemKind};
use optim_nsga2::{EvaluationError, Nsga2, Nsga2Settings, Problem};

struct Slow(TestProblem, bool);

impl Problem for Slow {
    type Side = ();
    fn bounds(&self) -> Vec<(f64, f64)> {
        self.0.bounds()
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64], f: &mut [f64], g: &mut [f64]) -> Result<(), EvaluationError> {
        if self.1 {
            std::thread::sleep(Duration::from_millis(1));
        } else {
            let t = Instant::now();
            while t.elapsed() < Duration::from_millis(1) {
                std::hint::spin_loop();
            }
        }
        self.0.evaluate(x, f, g)
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sleep = std::env::args().any(|a| a == "sleep");
    let (evaluations, repeats) = if std::env::args().any(|a| a == "full") {
        (2_000, 3)
    } else {
        (500, 1)
    };
    let problem = Slow(TestProblem::new(TestProblemKind::Zdt1), sleep);
    let settings = Nsga2Settings {
        population_size: 100,
        max_evaluations: Some(evaluations),
        seed: 3,
        ..Default::default()
    };
    let nsga2 = Nsga2::new(settings.check()?);
    let t = Instant::now();
    nsga2.run(&problem.0)?;
    println!(
        "the loop alone (free evaluations): {:.1} ms; evaluations {}",
        t.elapsed().as_secs_f64() * 1e3,
        if sleep {
            "sleep 1 ms"
        } else {
            "busy-wait 1 ms"
        }
    );
    let mut fronts = Vec::new();
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        let mut times = Vec::new();
        for _ in 0..repeats {
            let t = Instant::now();
            let result = pool.install(|| nsga2.run(&problem))?;
            times.push(t.elapsed().as_secs_f64());
            fronts.push(result.front_objectives());
            assert_eq!(result.evaluations, evaluations);
        }
        times.sort_by(f64::total_cmp);
        let ideal = evaluations as f64 * 1e-3 / threads as f64;
        let median = times[repeats / 2];
        println!(
            "{threads} thread(s): median {median:.3} s over {repeats} run(s) of {evaluations} evaluations, ideal {ideal:.3} s, overhead {:+.1} %",
            100.0 * (median / ideal - 1.0)
        );
    }
    let same = fronts.windows(2).all(|w| {
        w[0].len() == w[1].len()
            && w[0]
                .iter()
                .flatten()
                .zip(w[1].iter().flatten())
                .all(|(a, b)| a.to_bits() == b.to_bits())
    });
    println!("identical fronts for 1 and 2 threads: {same}");
    Ok(())
}
