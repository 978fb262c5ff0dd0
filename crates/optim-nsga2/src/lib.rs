//! # optim-nsga2: a fast, reproducible, resumable NSGA-II
//!
//! The elitist non-dominated sorting genetic algorithm NSGA-II of Deb, Pratap, Agarwal &
//! Meyarivan, "A fast and elitist multiobjective genetic algorithm: NSGA-II", IEEE
//! Transactions on Evolutionary Computation 6(2), 182-197, 2002, as Deb's reference C code
//! (v1.1.6) implements it for real variables:
//!
//! - fast non-dominated sorting into fronts under **constraint domination** (feasible
//!   first, then by total violation; Sec. VI), computed with ENS-SS ([`sorting`]);
//! - **crowding distance**: per-objective distances normalised by the front's range, summed
//!   and divided by the number of objectives, boundary points infinite;
//! - **binary tournaments** on rank, then crowding distance;
//! - **SBX crossover** (Deb & Agrawal 1995) and **polynomial mutation** (Deb & Goyal 1996),
//!   bounded forms ([`operators`]); defaults as pymoo's NSGA-II: crossover probability 0.9,
//!   $\eta_c = 20$, mutation $\eta_m = 20$ with per-variable probability $1/n$;
//! - elitist survival of the best $N$ of parents and offspring;
//! - one addition, pymoo's default: children that duplicate a design of the population are
//!   replaced before evaluation (`eliminate_duplicates = false` reproduces Deb's code).
//!
//! Around it, what users of the open alternatives miss ([`algorithm`]):
//!
//! - **the seed fixes the result, for any number of threads**: offspring are evaluated in
//!   parallel with rayon, and every random decision draws from its own counter-based stream
//!   ([`core_math::rng`]) named by (generation, individual, purpose);
//! - **checkpoints after every generation** in a documented JSON format, written atomically,
//!   and a **resume** that reproduces the uninterrupted run bit for bit ([`checkpoint`]);
//! - **failing evaluations** (an `Err`, a panic, a NaN) make that individual infeasible and
//!   the run goes on;
//! - initial designs, termination by generations, evaluations or a stalled front (reason
//!   reported), per-generation observers.
//!
//! Quality indicators ([`indicators`]): exact hypervolume (2-D sweep, 3-D sweep of Beume et
//! al. 2009, slicing beyond), IGD, GD, Deb's spread and the generalised spread. Test
//! problems ([`problems`]): ZDT1-4, ZDT6 (Zitzler, Deb & Thiele, Evolutionary Computation
//! 8(2), 2000), DTLZ1-2 (Deb, Thiele, Laumanns & Zitzler, CEC 2002), and the constrained
//! SRN, CONSTR and BNH. Analysis of a final set ([`analysis`]): the Pearson correlation
//! matrix of $[x, f(x)]$, means and standard deviations (thesis chapter 5).
//!
//! The crate knows nothing about motorcycles; the problem is a trait ([`Problem`]).
//! Settings are a serde struct ([`Nsga2Settings`]) for a TOML table, validated by
//! [`Nsga2Settings::check`].
//!
//! ```
//! use optim_nsga2::{Nsga2, Nsga2Settings, indicators::{hypervolume, igd}};
//! use optim_nsga2::problems::{TestProblem, TestProblemKind};
//!
//! let zdt2 = TestProblem::new(TestProblemKind::Zdt2);
//! let params = Nsga2Settings {
//!     population_size: 40,
//!     max_evaluations: Some(8_040), // generations 0-200
//!     seed: 42,
//!     ..Default::default()
//! }
//! .check()?;
//! let result = Nsga2::new(params).run(&zdt2)?;
//! println!("stopped: {} after {} evaluations", result.termination, result.evaluations);
//! let front = result.front_objectives();
//! let hv = hypervolume(&front, &[1.1, 1.1])?;
//! // The analytic front f2 = 1 - f1^2, sampled.
//! let truth: Vec<[f64; 2]> = (0..=100).map(|i| { let f1 = i as f64 / 100.0; [f1, 1.0 - f1 * f1] }).collect();
//! // 0.5428 for the whole front; 40 points after 200 generations reach about 0.52.
//! assert!(hv > 0.5 && igd(&front, &truth)? < 0.05, "hv {hv}");
//! # Ok::<(), optim_nsga2::Error>(())
//! ```

#![warn(missing_docs)]

pub mod algorithm;
pub mod analysis;
pub mod checkpoint;
pub mod decision;
pub mod error;
pub mod indicators;
pub mod nsga3;
pub mod operators;
pub mod problem;
pub mod problems;
pub mod refdirs;
pub mod settings;
pub mod sorting;

pub use algorithm::{
    Control, GenerationLog, GenerationReport, GenerationSummary, Individual,
    MAX_LOG_HYPERVOLUME_OBJECTIVES, NoObserver, Nsga2, Nsga2Result, Observer, Termination,
};
pub use checkpoint::{Checkpoint, CheckpointSink};
pub use decision::{DecisionParams, DecisionSettings, Decisions};
pub use error::{Error, Result};
pub use problem::{EvaluationError, Problem};
pub use settings::{
    Algorithm, Nsga2Params, Nsga2Settings, ReferenceDirectionSettings, StallIndicator,
    StallSettings,
};
