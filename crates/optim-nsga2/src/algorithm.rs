//! The NSGA-II generation loop: initial population, selection, variation, parallel
//! evaluation, survival, observers, checkpoints and termination.
//!
//! # One generation (Deb et al. 2002, Sec. III-C)
//!
//! 1. **Selection.** Binary tournaments on the parents $P_t$ ($N$ individuals): the lower
//!    rank wins, then the larger crowding distance, then a fair coin (the crowded-comparison
//!    operator $\prec_n$). Contestants are taken in pairs from successive random permutations
//!    of the population, as Deb's C code does with its two shuffled arrays.
//! 2. **Variation.** Each pair of winners gives two children by SBX; each child is mutated
//!    by polynomial mutation ([`operators`](crate::operators)); $N$ children in all (an odd
//!    $N$ drops the last pair's second child). With
//!    [`eliminate_duplicates`](crate::Nsga2Settings::eliminate_duplicates) (the default, as
//!    pymoo), a child whose design equals a parent's or an earlier child's is replaced by the
//!    child of a new mating (up to 100 attempts) - an addition to Deb's code, which keeps
//!    duplicates.
//! 3. **Evaluation** of the $N$ children, in parallel on the current rayon pool when
//!    [`parallel`](crate::Nsga2Settings::parallel) is set.
//! 4. **Survival.** $R_t = P_t \cup Q_t$ is sorted into fronts under constraint domination
//!    ([`sorting`](crate::sorting)); fronts enter $P_{t+1}$ whole while they fit, the front
//!    that does not fit is cut by decreasing crowding distance (ties by position). The rank
//!    and crowding distance computed in $R_t$ are those the next tournaments use.
//!
//! Generation 0 is the initial population: the given designs first, then uniform random
//! designs in the bounds; it is ranked and crowded on its own.
//!
//! # Reproducibility
//!
//! No generator is shared between tasks. Every random decision draws from its own
//! [`RandomStream`] of the run's seed, with the id
//! `stream_id(&[generation, index, purpose])`: the initial design `index`, the tournaments of
//! a generation (`index` 0), the crossover of pair `index`, the mutation of child `index`,
//! attempt `a` at replacing duplicate child `index` (`[generation, index, purpose, a]`).
//! Evaluations write only their own individual. Hence the result depends on the seed alone,
//! not on the number of threads or the order they run in, and the state between generations
//! is just the population and a few counters: a [`Checkpoint`] restores it exactly.

use std::panic::{AssertUnwindSafe, catch_unwind};

use core_math::rng::{RandomStream, stream_id};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::checkpoint::{Checkpoint, CheckpointSink, real, real_vec};
use crate::error::{Error, Result};
use crate::indicators::{generalized_spread, hypervolume, spread};
use crate::nsga3::{associate, hyperplane_normalisation, niching};
use crate::operators::{polynomial_mutation, sbx};
use crate::problem::Problem;
use crate::settings::{
    Algorithm, Nsga2Params, Nsga2Settings, ReferenceDirectionSettings, StallIndicator,
};
use crate::sorting::Sorter;

const PURPOSE_INIT: u64 = 0;
const PURPOSE_SELECTION: u64 = 1;
const PURPOSE_CROSSOVER: u64 = 2;
const PURPOSE_MUTATION: u64 = 3;
const PURPOSE_REMATING: u64 = 4;
const PURPOSE_NICHING: u64 = 5;

/// Attempts to replace a duplicate child before it is kept as it is (pymoo's
/// `n_max_iterations` of its duplicate elimination is also 100).
const MAX_REMATINGS: u64 = 100;

/// One design with its evaluation and its standing in the population.
///
/// Serialised in checkpoints; non-finite numbers are written as the strings `"inf"`,
/// `"-inf"`, `"nan"` (see [`checkpoint`](crate::checkpoint)). `S` is the problem's
/// [`Problem::Side`] output; it is not serialised (a checkpoint holds `Individual<()>`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, bound(serialize = "", deserialize = ""))]
pub struct Individual<S = ()> {
    /// The design variables, inside the bounds.
    #[serde(with = "real_vec")]
    pub x: Vec<f64>,
    /// Objective values (minimised); NaN when the evaluation failed.
    #[serde(with = "real_vec")]
    pub objectives: Vec<f64>,
    /// Constraint values $g_j(x)$ (satisfied when $\le 0$); NaN when the evaluation failed.
    #[serde(with = "real_vec")]
    pub constraints: Vec<f64>,
    /// Total constraint violation $\sum_j \max(0, g_j)$: 0 when feasible, $+\infty$ when the
    /// evaluation failed.
    #[serde(with = "real")]
    pub violation: f64,
    /// Why the evaluation failed (an `Err` of the problem, a panic, a non-finite output);
    /// `None` when it succeeded.
    pub failure: Option<String>,
    /// Non-dominated rank (0 = first front) under constraint domination.
    pub rank: usize,
    /// Crowding distance within its front ($+\infty$ at the boundaries).
    #[serde(with = "real")]
    pub crowding: f64,
    /// The side output of the evaluation ([`Problem::Side`]); `None` when it failed (and
    /// in a checkpoint, which does not hold side outputs).
    #[serde(skip)]
    pub side: Option<S>,
}

impl<S> Individual<S> {
    fn empty(n_var: usize, n_obj: usize, n_con: usize) -> Self {
        Self {
            x: vec![0.0; n_var],
            objectives: vec![f64::NAN; n_obj],
            constraints: vec![f64::NAN; n_con],
            violation: f64::INFINITY,
            failure: None,
            rank: 0,
            crowding: 0.0,
            side: None,
        }
    }

    /// A feasible, unconstrained individual with the given variables and objectives (rank 0,
    /// no crowding, no side output): a design read back from a front file, or a test's.
    pub fn evaluated(x: Vec<f64>, objectives: Vec<f64>) -> Self {
        Self {
            x,
            objectives,
            constraints: Vec::new(),
            violation: 0.0,
            failure: None,
            rank: 0,
            crowding: 0.0,
            side: None,
        }
    }

    /// The same individual without its side output (as a checkpoint holds it).
    pub fn without_side(&self) -> Individual {
        Individual {
            x: self.x.clone(),
            objectives: self.objectives.clone(),
            constraints: self.constraints.clone(),
            violation: self.violation,
            failure: self.failure.clone(),
            rank: self.rank,
            crowding: self.crowding,
            side: None,
        }
    }

    /// Copies everything but the side output from `other`, reusing this one's buffers;
    /// the side output becomes `None`.
    fn restore_from(&mut self, other: &Individual) {
        self.x.clone_from(&other.x);
        self.objectives.clone_from(&other.objectives);
        self.constraints.clone_from(&other.constraints);
        self.violation = other.violation;
        self.failure.clone_from(&other.failure);
        self.rank = other.rank;
        self.crowding = other.crowding;
        self.side = None;
    }

    /// `true` when the evaluation succeeded and no constraint is violated.
    pub fn is_feasible(&self) -> bool {
        self.violation == 0.0
    }

    /// `true` when the evaluation failed.
    pub fn failed(&self) -> bool {
        self.failure.is_some()
    }
}

/// Why a run stopped. A status, not an error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Termination {
    /// The generation reached `max_generations`.
    MaxGenerations,
    /// Another generation would exceed `max_evaluations`.
    MaxEvaluations,
    /// The stall criterion was met.
    Stalled {
        /// The indicator watched.
        indicator: StallIndicator,
        /// The relative change between the means of the last two windows (below the
        /// tolerance).
        relative_change: f64,
    },
    /// An observer returned [`Control::Stop`].
    Stopped,
}

impl std::fmt::Display for Termination {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Termination::MaxGenerations => f.write_str("max_generations"),
            Termination::MaxEvaluations => f.write_str("max_evaluations"),
            Termination::Stalled { .. } => f.write_str("stalled"),
            Termination::Stopped => f.write_str("stopped"),
        }
    }
}

/// What an observer wants after a generation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Go on.
    Continue,
    /// Stop now; the result's termination is [`Termination::Stopped`] (the checkpoint of
    /// this generation is written first, so the run can be resumed).
    Stop,
}

/// The per-generation numbers of a run, owned and serialisable (a log row).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenerationSummary {
    /// Generation (0 = the initial population).
    pub generation: usize,
    /// Evaluations so far, failed ones included.
    pub evaluations: usize,
    /// Failed evaluations so far.
    pub failed_evaluations: usize,
    /// Size of the feasible first front.
    pub front_size: usize,
    /// Number of feasible individuals in the population.
    pub feasible: usize,
    /// Hypervolume of the feasible first front at `hypervolume_reference`, when set and the
    /// problem has at most [`MAX_LOG_HYPERVOLUME_OBJECTIVES`] objectives (`None` beyond:
    /// the exact hypervolume is exponential in the objectives, seconds to hours per
    /// generation for 8-16 of them).
    pub hypervolume: Option<f64>,
    /// Smallest value of each objective over the feasible individuals (`None` when none
    /// is feasible).
    pub best_objectives: Option<Vec<f64>>,
}

/// The most objectives for which a generation's log carries the exact hypervolume
/// ([`GenerationSummary::hypervolume`]) and a hypervolume stall criterion is accepted: 4
/// (HSO on 100 points in 4-D is milliseconds; in 8-D and more it is seconds to hours per
/// generation, issue 15). Beyond, the log leaves the hypervolume out; compute it once on
/// the final front if wanted.
pub const MAX_LOG_HYPERVOLUME_OBJECTIVES: usize = 4;

/// What an [`Observer`] sees after each generation (`S`: the problem's side output).
#[derive(Debug)]
pub struct GenerationReport<'a, S = ()> {
    /// The numbers of this generation.
    pub summary: GenerationSummary,
    /// The population after survival (ranks and crowding distances set).
    pub population: &'a [Individual<S>],
}

/// Receives a report after every generation (including generation 0) and may stop the run.
///
/// Closures `FnMut(&GenerationReport<S>) -> Control` are observers.
pub trait Observer<S = ()> {
    /// Called after generation `report.summary.generation`.
    fn on_generation(&mut self, report: &GenerationReport<'_, S>) -> Control;
}

impl<S, F: FnMut(&GenerationReport<'_, S>) -> Control> Observer<S> for F {
    fn on_generation(&mut self, report: &GenerationReport<'_, S>) -> Control {
        self(report)
    }
}

/// An observer that does nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl<S> Observer<S> for NoObserver {
    fn on_generation(&mut self, _: &GenerationReport<'_, S>) -> Control {
        Control::Continue
    }
}

/// An observer that keeps every [`GenerationSummary`] (the per-generation log).
#[derive(Debug, Clone, Default)]
pub struct GenerationLog {
    /// One row per generation seen.
    pub rows: Vec<GenerationSummary>,
}

impl<S> Observer<S> for GenerationLog {
    fn on_generation(&mut self, report: &GenerationReport<'_, S>) -> Control {
        self.rows.push(report.summary.clone());
        Control::Continue
    }
}

/// The outcome of a run (`S`: the problem's side output, kept with each individual).
#[derive(Debug, Clone)]
pub struct Nsga2Result<S = ()> {
    /// The final population, ranked and crowded, with the side output of every
    /// individual whose evaluation succeeded.
    pub population: Vec<Individual<S>>,
    /// The last generation made (0 = the initial population).
    pub generation: usize,
    /// Evaluations made, failed ones included.
    pub evaluations: usize,
    /// Failed evaluations.
    pub failed_evaluations: usize,
    /// Why the run stopped.
    pub termination: Termination,
}

impl<S> Nsga2Result<S> {
    /// The feasible first front of the final population (the approximation of the Pareto
    /// front), in population order.
    pub fn pareto_front(&self) -> Vec<&Individual<S>> {
        self.population
            .iter()
            .filter(|i| i.rank == 0 && i.is_feasible())
            .collect()
    }

    /// Objective vectors of [`pareto_front`](Self::pareto_front).
    pub fn front_objectives(&self) -> Vec<Vec<f64>> {
        self.pareto_front()
            .into_iter()
            .map(|i| i.objectives.clone())
            .collect()
    }
}

/// The NSGA-II algorithm with its parameters.
///
/// ```
/// use optim_nsga2::{Nsga2, Nsga2Settings, indicators::hypervolume};
/// use optim_nsga2::problems::{TestProblem, TestProblemKind};
/// let params = Nsga2Settings { population_size: 40, max_generations: Some(200), seed: 7,
///                              ..Default::default() }.check()?;
/// let result = Nsga2::new(params).run(&TestProblem::new(TestProblemKind::Zdt1))?;
/// assert_eq!(result.evaluations, 40 * 201);
/// let hv = hypervolume(&result.front_objectives(), &[1.1, 1.1])?;
/// assert!(hv > 0.8, "{hv}"); // the true front has 0.876
/// # Ok::<(), optim_nsga2::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Nsga2 {
    params: Nsga2Params,
}

impl Nsga2 {
    /// The algorithm with validated parameters.
    pub fn new(params: Nsga2Params) -> Self {
        Self { params }
    }

    /// Its parameters.
    pub fn params(&self) -> &Nsga2Params {
        &self.params
    }

    /// Runs to termination without observer or checkpoints.
    ///
    /// Errors: parameter errors only (a problem with invalid bounds, initial designs that do
    /// not fit it, a hypervolume reference of the wrong length).
    pub fn run<P: Problem + ?Sized>(&self, problem: &P) -> Result<Nsga2Result<P::Side>> {
        self.run_with(problem, &mut NoObserver, None)
    }

    /// Runs to termination, reporting every generation to `observer` and, when given,
    /// handing a [`Checkpoint`] of every generation to `checkpoints` (before the
    /// termination test, so the last generation is saved too).
    ///
    /// Errors: the parameter errors of [`run`](Self::run), and
    /// [`Error::CheckpointWrite`] when the sink fails.
    pub fn run_with<P: Problem + ?Sized>(
        &self,
        problem: &P,
        observer: &mut dyn Observer<P::Side>,
        mut checkpoints: Option<&mut dyn CheckpointSink>,
    ) -> Result<Nsga2Result<P::Side>> {
        let mut engine = Engine::new(problem, &self.params)?;
        let mut state = engine.initialise();
        let stop = engine.after_generation(&mut state, observer, checkpoints.as_deref_mut())?;
        engine.drive(state, stop, observer, checkpoints)
    }

    /// Continues the run that wrote `checkpoint` and gives, bit for bit, the result the
    /// uninterrupted run would have given (with the same termination settings).
    ///
    /// The problem, seed, population size and variation operators (probabilities,
    /// distribution indices, duplicate elimination) must be those of the checkpoint
    /// ([`Error::CheckpointMismatch`] otherwise); the termination settings, `parallel` and
    /// the observer may differ (to extend a run). The stall history is kept when the stall indicator and
    /// hypervolume reference are unchanged, and restarts otherwise. Generations after the
    /// checkpoint are reported and checkpointed as in [`run_with`](Self::run_with).
    pub fn resume<P: Problem + ?Sized>(
        &self,
        problem: &P,
        checkpoint: &Checkpoint,
        observer: &mut dyn Observer<P::Side>,
        checkpoints: Option<&mut dyn CheckpointSink>,
    ) -> Result<Nsga2Result<P::Side>> {
        let mut engine = Engine::new(problem, &self.params)?;
        let state = engine.restore(checkpoint)?;
        engine.drive(state, false, observer, checkpoints)
    }
}

/// What changes from one generation to the next, besides the population.
#[derive(Debug, Clone)]
struct State {
    generation: usize,
    evaluations: usize,
    failed_evaluations: usize,
    stall_history: Vec<f64>,
}

/// The run's fixed data and reusable buffers.
struct Engine<'p, P: Problem + ?Sized> {
    problem: &'p P,
    settings: &'p Nsga2Settings,
    bounds: Vec<(f64, f64)>,
    n_obj: usize,
    n_con: usize,
    mutation_probability: f64,
    /// `[0, N)`: the parents; `[N, 2N)`: the offspring.
    pool: Vec<Individual<P::Side>>,
    /// Receives the survivors, then is swapped with `pool`.
    spare: Vec<Individual<P::Side>>,
    sorter: Sorter,
    flat_f: Vec<f64>,
    cv: Vec<f64>,
    rank: Vec<usize>,
    dist: Vec<f64>,
    selected: Vec<usize>,
    taken: Vec<bool>,
    last_front: Vec<usize>,
    contestants: Vec<usize>,
    /// Second child of the last pair when N is odd, and of re-matings (discarded).
    odd_child: Vec<f64>,
    /// Hashes of the parents' and accepted children's designs (duplicate elimination).
    hashes: Vec<u64>,
    /// NSGA-III's reference directions (empty for NSGA-II).
    directions: Vec<Vec<f64>>,
}

/// A binary tournament between two members of the population.
type Tournament<S> = fn(&[Individual<S>], usize, usize, &mut RandomStream) -> usize;

/// Bounds, number of objectives and of constraints of a problem that can be optimised.
type Shape = (Vec<(f64, f64)>, usize, usize);

fn validate_problem<P: Problem + ?Sized>(problem: &P) -> Result<Shape> {
    let bounds = problem.bounds();
    if bounds.is_empty() {
        return Err(Error::InvalidProblem("the problem has no variables".into()));
    }
    for (i, &(lo, hi)) in bounds.iter().enumerate() {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(Error::InvalidProblem(format!(
                "bounds of variable {i} are [{lo}, {hi}]: need finite lower <= upper"
            )));
        }
    }
    let n_obj = problem.num_objectives();
    if n_obj == 0 {
        return Err(Error::InvalidProblem(
            "the problem has no objectives".into(),
        ));
    }
    Ok((bounds, n_obj, problem.num_constraints()))
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> &str {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s
    } else {
        "non-string panic payload"
    }
}

/// Evaluates one individual, turning every kind of failure into an infeasible individual.
fn evaluate<P: Problem + ?Sized>(problem: &P, ind: &mut Individual<P::Side>) {
    ind.objectives.fill(f64::NAN);
    ind.constraints.fill(f64::NAN);
    ind.side = None;
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        problem.evaluate(&ind.x, &mut ind.objectives, &mut ind.constraints)
    }));
    let failure = match outcome {
        Ok(Ok(side)) => {
            if let Some(j) = ind.objectives.iter().position(|v| !v.is_finite()) {
                Some(format!("objective {j} is {}", ind.objectives[j]))
            } else {
                ind.side = Some(side);
                ind.constraints
                    .iter()
                    .position(|v| !v.is_finite())
                    .map(|j| format!("constraint {j} is {}", ind.constraints[j]))
            }
        }
        Ok(Err(e)) => Some(e.message),
        Err(payload) => Some(format!("evaluation panicked: {}", panic_message(&*payload))),
    };
    match failure {
        None => {
            ind.violation = ind.constraints.iter().fold(0.0, |acc, g| acc + g.max(0.0));
            ind.failure = None;
        }
        Some(message) => {
            ind.objectives.fill(f64::NAN);
            ind.constraints.fill(f64::NAN);
            ind.violation = f64::INFINITY;
            ind.failure = Some(message);
            ind.side = None;
        }
    }
}

/// The side output of a restored individual (resumed runs only): `x` evaluated again into
/// scratch buffers, its objectives and constraints left as they are. `None` when the
/// evaluation fails now (it cannot for a pure problem that succeeded before).
fn recompute_side<P: Problem + ?Sized>(problem: &P, ind: &mut Individual<P::Side>) {
    if ind.failed() || ind.side.is_some() {
        return;
    }
    let mut f = vec![f64::NAN; ind.objectives.len()];
    let mut g = vec![f64::NAN; ind.constraints.len()];
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        problem.evaluate(&ind.x, &mut f, &mut g)
    }));
    ind.side = match outcome {
        Ok(Ok(side)) => Some(side),
        _ => None,
    };
}

/// NSGA-III's tournament (pymoo's `comp_by_cv_then_random`): two feasible contestants are
/// decided by a coin, otherwise the smaller violation wins, a coin on ties.
fn tournament_cv_then_random<S>(
    pop: &[Individual<S>],
    a: usize,
    b: usize,
    rng: &mut RandomStream,
) -> usize {
    let (va, vb) = (pop[a].violation, pop[b].violation);
    if va != vb {
        return if va < vb { a } else { b };
    }
    if rng.bernoulli(0.5) { a } else { b }
}

/// The crowded-comparison tournament: lower rank, then larger crowding, then a coin.
fn tournament<S>(pop: &[Individual<S>], a: usize, b: usize, rng: &mut RandomStream) -> usize {
    let (ia, ib) = (&pop[a], &pop[b]);
    if ia.rank != ib.rank {
        return if ia.rank < ib.rank { a } else { b };
    }
    if ia.crowding != ib.crowding {
        return if ia.crowding > ib.crowding { a } else { b };
    }
    if rng.bernoulli(0.5) { a } else { b }
}

/// Whether a child is mutated (`mutation_individual_probability` `p`): always for `p = 1`
/// without a draw (so the streams of the default are those of before the setting), else a
/// draw of the child's stream.
fn mutates(p: f64, rng: &mut RandomStream) -> bool {
    p >= 1.0 || rng.bernoulli(p)
}

fn bits_equal(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

impl<'p, P: Problem + ?Sized> Engine<'p, P> {
    fn new(problem: &'p P, params: &'p Nsga2Params) -> Result<Self> {
        let settings = params.settings();
        let (bounds, n_obj, n_con) = validate_problem(problem)?;
        let n_var = bounds.len();
        for (index, d) in settings.initial_designs.iter().enumerate() {
            if d.len() != n_var {
                return Err(Error::InvalidInitialDesign {
                    index,
                    reason: format!("{} values for {n_var} variables", d.len()),
                });
            }
            if let Some(j) = d
                .iter()
                .zip(&bounds)
                .position(|(v, &(lo, hi))| !(lo..=hi).contains(v))
            {
                return Err(Error::InvalidInitialDesign {
                    index,
                    reason: format!(
                        "variable {j} = {} outside its bounds [{}, {}]",
                        d[j], bounds[j].0, bounds[j].1
                    ),
                });
            }
        }
        if let Some(st) = &settings.stall
            && st.indicator == StallIndicator::Hypervolume
            && n_obj > MAX_LOG_HYPERVOLUME_OBJECTIVES
        {
            return Err(Error::setting(
                "stall.indicator",
                st.indicator,
                "a hypervolume stall criterion needs at most 4 objectives (the exact \
                 hypervolume per generation is exponential in the objectives)",
            ));
        }
        if let Some(r) = &settings.hypervolume_reference
            && r.len() != n_obj
        {
            return Err(Error::setting(
                "hypervolume_reference",
                r,
                "needs one value per objective",
            ));
        }
        let n = settings.population_size;
        let directions = match settings.algorithm {
            Algorithm::Nsga2 => Vec::new(),
            Algorithm::Nsga3 => settings
                .reference_directions
                .unwrap_or_else(|| ReferenceDirectionSettings::for_population(n_obj, n))
                .directions(n_obj)?,
        };
        let make = || {
            (0..2 * n)
                .map(|_| Individual::empty(n_var, n_obj, n_con))
                .collect()
        };
        Ok(Self {
            problem,
            settings,
            mutation_probability: settings.mutation_probability.unwrap_or(1.0 / n_var as f64),
            bounds,
            n_obj,
            n_con,
            pool: make(),
            spare: make(),
            sorter: Sorter::default(),
            flat_f: Vec::with_capacity(2 * n * n_obj),
            cv: Vec::with_capacity(2 * n),
            rank: vec![0; 2 * n],
            dist: vec![0.0; 2 * n],
            selected: Vec::with_capacity(n),
            taken: vec![false; 2 * n],
            last_front: Vec::with_capacity(2 * n),
            contestants: Vec::with_capacity(4 * n + 4),
            odd_child: vec![0.0; n_var],
            hashes: Vec::with_capacity(2 * n),
            directions,
        })
    }

    fn n(&self) -> usize {
        self.settings.population_size
    }

    fn tournament(&self) -> Tournament<P::Side> {
        match self.settings.algorithm {
            Algorithm::Nsga2 => tournament,
            Algorithm::Nsga3 => tournament_cv_then_random,
        }
    }

    fn stream(&self, generation: usize, index: usize, purpose: u64) -> RandomStream {
        RandomStream::new(
            self.settings.seed,
            stream_id(&[generation as u64, index as u64, purpose]),
        )
    }

    /// Generation 0: given designs, then uniform random ones; evaluated, ranked, crowded.
    fn initialise(&mut self) -> State {
        let n = self.n();
        let designs = &self.settings.initial_designs;
        let (seed, bounds, problem) = (self.settings.seed, &self.bounds, self.problem);
        let init = |(i, ind): (usize, &mut Individual<P::Side>)| {
            if let Some(d) = designs.get(i) {
                ind.x.copy_from_slice(d);
            } else {
                let mut rng = RandomStream::new(seed, stream_id(&[0, i as u64, PURPOSE_INIT]));
                for (x, &(lo, hi)) in ind.x.iter_mut().zip(bounds) {
                    *x = rng.uniform_range(lo, hi);
                }
            }
            evaluate(problem, ind);
        };
        let parents = &mut self.pool[..n];
        if self.settings.parallel {
            parents.par_iter_mut().enumerate().for_each(init);
        } else {
            parents.iter_mut().enumerate().for_each(init);
        }
        let failed = parents.iter().filter(|i| i.failed()).count();
        self.rank_and_crowd(n);
        for i in 0..n {
            self.pool[i].rank = self.rank[i];
            self.pool[i].crowding = self.dist[i];
        }
        State {
            generation: 0,
            evaluations: n,
            failed_evaluations: failed,
            stall_history: Vec::new(),
        }
    }

    /// Sorts `pool[..count]` into fronts and crowds every front.
    fn rank_and_crowd(&mut self, count: usize) {
        self.flat_f.clear();
        self.cv.clear();
        for ind in &self.pool[..count] {
            self.flat_f.extend_from_slice(&ind.objectives);
            self.cv.push(ind.violation);
        }
        self.sorter
            .sort(&self.flat_f, self.n_obj, &self.cv, &mut self.rank[..count]);
        for k in 0..self.sorter.fronts().len() {
            self.sorter
                .crowd_front(k, &self.flat_f, self.n_obj, &mut self.dist);
        }
    }

    /// Makes generation `state.generation + 1`.
    fn step(&mut self, state: &mut State) {
        let n = self.n();
        let generation = state.generation + 1;
        let s = self.settings;

        // Selection: contestants from successive permutations of the parents.
        let mut sel = self.stream(generation, 0, PURPOSE_SELECTION);
        let pairs = n.div_ceil(2);
        self.contestants.clear();
        while self.contestants.len() < 4 * pairs {
            let start = self.contestants.len();
            self.contestants.extend(0..n);
            sel.shuffle(&mut self.contestants[start..]);
        }
        let tournament = self.tournament();
        let (parents, offspring) = self.pool.split_at_mut(n);
        for k in 0..pairs {
            let c = &self.contestants[4 * k..4 * k + 4];
            let a = tournament(parents, c[0], c[1], &mut sel);
            let b = tournament(parents, c[2], c[3], &mut sel);
            let mut rng = RandomStream::new(
                s.seed,
                stream_id(&[generation as u64, k as u64, PURPOSE_CROSSOVER]),
            );
            let (pa, pb) = (&parents[a].x, &parents[b].x);
            let i = 2 * k;
            if i + 1 < n {
                let (left, right) = offspring.split_at_mut(i + 1);
                sbx(
                    pa,
                    pb,
                    &mut left[i].x,
                    &mut right[0].x,
                    &self.bounds,
                    s.crossover_probability,
                    s.crossover_eta,
                    &mut rng,
                );
            } else {
                sbx(
                    pa,
                    pb,
                    &mut offspring[i].x,
                    &mut self.odd_child,
                    &self.bounds,
                    s.crossover_probability,
                    s.crossover_eta,
                    &mut rng,
                );
            }
        }

        // Mutation, each child on its own stream.
        let (bounds, problem) = (&self.bounds, self.problem);
        let (pm, eta_m) = (self.mutation_probability, s.mutation_eta);
        for (i, child) in offspring.iter_mut().enumerate() {
            let mut rng = RandomStream::new(
                s.seed,
                stream_id(&[generation as u64, i as u64, PURPOSE_MUTATION]),
            );
            if mutates(s.mutation_individual_probability, &mut rng) {
                polynomial_mutation(&mut child.x, bounds, pm, eta_m, &mut rng);
            }
        }
        if s.eliminate_duplicates {
            self.replace_duplicates(generation);
        }

        // Evaluation, in parallel when asked: each evaluation writes its own individual.
        let offspring = &mut self.pool[n..];
        if s.parallel {
            offspring.par_iter_mut().for_each(|c| evaluate(problem, c));
        } else {
            offspring.iter_mut().for_each(|c| evaluate(problem, c));
        }
        state.evaluations += n;
        state.failed_evaluations += offspring.iter().filter(|i| i.failed()).count();

        match s.algorithm {
            Algorithm::Nsga2 => self.survive(),
            Algorithm::Nsga3 => self.survive_nsga3(generation),
        }
        state.generation = generation;
    }

    /// Replaces every child whose design equals a parent's or an earlier child's by a child
    /// of a new mating (two tournaments with random contestants, SBX, mutation) on the stream
    /// `[generation, child, PURPOSE_REMATING, attempt]`, up to [`MAX_REMATINGS`] attempts
    /// (pymoo's duplicate elimination, in `x`, exact).
    fn replace_duplicates(&mut self, generation: usize) {
        let n = self.n();
        let s = self.settings;
        // A cheap multiply-rotate hash of the bits (+0.0 folds -0.0 into 0.0, which compare
        // equal); equal hashes are confirmed by comparing the designs.
        let hash = |x: &[f64]| {
            x.iter().fold(0x6A09_E667_F3BC_C909u64, |h, v| {
                (h ^ (v + 0.0).to_bits())
                    .wrapping_mul(0x9E37_79B9_7F4A_7C15)
                    .rotate_left(29)
            })
        };
        let tournament = self.tournament();
        let (parents, offspring) = self.pool.split_at_mut(n);
        self.hashes.clear();
        self.hashes.extend(parents.iter().map(|p| hash(&p.x)));
        for i in 0..n {
            let mut attempt = 0;
            loop {
                let h = hash(&offspring[i].x);
                let x = &offspring[i].x;
                let duplicate = self.hashes[..n]
                    .iter()
                    .zip(parents.iter())
                    .any(|(&hp, p)| hp == h && p.x == *x)
                    || self.hashes[n..]
                        .iter()
                        .zip(offspring[..i].iter())
                        .any(|(&hc, c)| hc == h && c.x == *x);
                if !duplicate || attempt == MAX_REMATINGS {
                    self.hashes.push(h);
                    break;
                }
                attempt += 1;
                let mut rng = RandomStream::new(
                    s.seed,
                    stream_id(&[generation as u64, i as u64, PURPOSE_REMATING, attempt]),
                );
                let a = tournament(parents, rng.index(n), rng.index(n), &mut rng);
                let b = tournament(parents, rng.index(n), rng.index(n), &mut rng);
                sbx(
                    &parents[a].x,
                    &parents[b].x,
                    &mut offspring[i].x,
                    &mut self.odd_child,
                    &self.bounds,
                    s.crossover_probability,
                    s.crossover_eta,
                    &mut rng,
                );
                if mutates(s.mutation_individual_probability, &mut rng) {
                    polynomial_mutation(
                        &mut offspring[i].x,
                        &self.bounds,
                        self.mutation_probability,
                        s.mutation_eta,
                        &mut rng,
                    );
                }
            }
        }
    }

    /// Environmental selection of N survivors from the 2N of the pool.
    fn survive(&mut self) {
        let n = self.n();
        self.rank_and_crowd(2 * n);
        self.selected.clear();
        for k in 0..self.sorter.fronts().len() {
            let front = &self.sorter.fronts()[k];
            let room = n - self.selected.len();
            if front.len() <= room {
                self.selected.extend_from_slice(front);
            } else {
                self.last_front.clear();
                self.last_front.extend_from_slice(front);
                let dist = &self.dist;
                self.last_front
                    .sort_unstable_by(|&a, &b| dist[b].total_cmp(&dist[a]).then(a.cmp(&b)));
                self.selected.extend_from_slice(&self.last_front[..room]);
            }
            if self.selected.len() == n {
                break;
            }
        }
        self.place_survivors();
    }

    /// NSGA-III's environmental selection of N survivors from the 2N of the pool
    /// ([`nsga3`](crate::nsga3) module docs, "Survival").
    fn survive_nsga3(&mut self, generation: usize) {
        let n = self.n();
        self.rank_and_crowd(2 * n);
        self.selected.clear();
        let mut last = None;
        for (k, front) in self.sorter.fronts().iter().enumerate() {
            if front.len() <= n - self.selected.len() {
                self.selected.extend_from_slice(front);
                if self.selected.len() == n {
                    break;
                }
            } else {
                last = Some(k);
                break;
            }
        }
        if let Some(k) = last {
            self.last_front.clear();
            self.last_front.extend_from_slice(&self.sorter.fronts()[k]);
            let room = n - self.selected.len();
            if !self.pool[self.last_front[0]].is_feasible() {
                // An infeasible front (one violation): cut in population order.
                self.last_front.sort_unstable();
                self.selected.extend_from_slice(&self.last_front[..room]);
            } else {
                let pool = &self.pool[..2 * n];
                let feasible: Vec<&[f64]> = pool
                    .iter()
                    .filter(|i| i.is_feasible())
                    .map(|i| i.objectives.as_slice())
                    .collect();
                let first: Vec<&[f64]> = self.sorter.fronts()[0]
                    .iter()
                    .map(|&i| pool[i].objectives.as_slice())
                    .collect();
                let plane = hyperplane_normalisation(&feasible, &first);
                let members: Vec<&[f64]> = self
                    .selected
                    .iter()
                    .chain(&self.last_front)
                    .map(|&i| pool[i].objectives.as_slice())
                    .collect();
                let (niche, distance) = associate(&members, &self.directions, &plane.normalisation);
                let before = self.selected.len();
                let mut count = vec![0usize; self.directions.len()];
                for &j in &niche[..before] {
                    count[j] += 1;
                }
                let mut rng = self.stream(generation, 0, PURPOSE_NICHING);
                let picks = niching(
                    room,
                    &mut count,
                    &niche[before..],
                    &distance[before..],
                    &mut rng,
                );
                let chosen: Vec<usize> = picks.iter().map(|&p| self.last_front[p]).collect();
                self.selected.extend_from_slice(&chosen);
            }
        }
        self.place_survivors();
    }

    /// Moves `selected` into the parents' slots, ranks and crowding distances with them.
    fn place_survivors(&mut self) {
        let n = self.n();
        // Move survivors into `spare[..n]` and the rest into `spare[n..]` (swaps only: the
        // buffers of every individual are reused).
        self.taken.fill(false);
        for (slot, &i) in self.selected.iter().enumerate() {
            std::mem::swap(&mut self.spare[slot], &mut self.pool[i]);
            self.spare[slot].rank = self.rank[i];
            self.spare[slot].crowding = self.dist[i];
            self.taken[i] = true;
        }
        let mut slot = n;
        for i in 0..2 * n {
            if !self.taken[i] {
                std::mem::swap(&mut self.spare[slot], &mut self.pool[i]);
                slot += 1;
            }
        }
        std::mem::swap(&mut self.pool, &mut self.spare);
    }

    /// Report, stall history, observer, checkpoint. Returns `true` when the observer asks to
    /// stop.
    fn after_generation(
        &mut self,
        state: &mut State,
        observer: &mut dyn Observer<P::Side>,
        checkpoints: Option<&mut (dyn CheckpointSink + '_)>,
    ) -> Result<bool> {
        let n = self.n();
        let parents = &self.pool[..n];
        let front: Vec<&[f64]> = parents
            .iter()
            .filter(|i| i.rank == 0 && i.is_feasible())
            .map(|i| i.objectives.as_slice())
            .collect();
        let feasible = parents.iter().filter(|i| i.is_feasible()).count();
        let best_objectives = (feasible > 0).then(|| {
            (0..self.n_obj)
                .map(|o| {
                    parents
                        .iter()
                        .filter(|i| i.is_feasible())
                        .map(|i| i.objectives[o])
                        .fold(f64::INFINITY, f64::min)
                })
                .collect()
        });
        let hv = self
            .settings
            .hypervolume_reference
            .as_ref()
            .filter(|_| self.n_obj <= MAX_LOG_HYPERVOLUME_OBJECTIVES)
            .map(|r| hypervolume(&front, r).unwrap_or(f64::NAN));
        if let Some(st) = &self.settings.stall {
            let value = match st.indicator {
                StallIndicator::Hypervolume => hv.unwrap_or(f64::NAN),
                StallIndicator::Spread => if self.n_obj == 2 {
                    spread(&front, None::<&[&[f64]]>)
                } else {
                    generalized_spread(&front, None::<&[&[f64]]>)
                }
                .unwrap_or(f64::NAN),
            };
            state.stall_history.push(value);
            let keep = 2 * st.window;
            if state.stall_history.len() > keep {
                let excess = state.stall_history.len() - keep;
                state.stall_history.drain(..excess);
            }
        }
        let report = GenerationReport {
            summary: GenerationSummary {
                generation: state.generation,
                evaluations: state.evaluations,
                failed_evaluations: state.failed_evaluations,
                front_size: front.len(),
                feasible,
                hypervolume: hv,
                best_objectives,
            },
            population: parents,
        };
        let stop = observer.on_generation(&report) == Control::Stop;
        if let Some(sink) = checkpoints {
            let checkpoint = self.checkpoint(state);
            sink.save(&checkpoint)
                .map_err(|source| Error::CheckpointWrite {
                    generation: state.generation,
                    source,
                })?;
        }
        Ok(stop)
    }

    fn termination(&self, state: &State, stop: bool) -> Option<Termination> {
        let s = self.settings;
        if stop {
            return Some(Termination::Stopped);
        }
        if s.max_generations.is_some_and(|g| state.generation >= g) {
            return Some(Termination::MaxGenerations);
        }
        if s.max_evaluations
            .is_some_and(|e| state.evaluations + self.n() > e)
        {
            return Some(Termination::MaxEvaluations);
        }
        if let Some(st) = &s.stall
            && state.stall_history.len() == 2 * st.window
            // An indicator that is 0 (no front inside the reference box, coincident points)
            // or undefined (fewer than two points) measures nothing: no stall.
            && state.stall_history.iter().all(|v| v.is_finite() && *v > 0.0)
        {
            let (previous, recent) = state.stall_history.split_at(st.window);
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
            let (m_previous, m_recent) = (mean(previous), mean(recent));
            let change = (m_recent - m_previous).abs() / m_previous;
            let last = recent[st.window - 1];
            let spread_ok = st.indicator != StallIndicator::Spread || last <= m_recent;
            if change < st.tolerance && spread_ok {
                return Some(Termination::Stalled {
                    indicator: st.indicator,
                    relative_change: change,
                });
            }
        }
        None
    }

    fn drive(
        &mut self,
        mut state: State,
        mut stop: bool,
        observer: &mut dyn Observer<P::Side>,
        mut checkpoints: Option<&mut (dyn CheckpointSink + '_)>,
    ) -> Result<Nsga2Result<P::Side>> {
        loop {
            if let Some(termination) = self.termination(&state, stop) {
                let n = self.n();
                let mut population = std::mem::take(&mut self.pool);
                population.truncate(n);
                // Individuals restored from a checkpoint have no side output yet.
                let problem = self.problem;
                if self.settings.parallel {
                    population
                        .par_iter_mut()
                        .for_each(|i| recompute_side(problem, i));
                } else {
                    population
                        .iter_mut()
                        .for_each(|i| recompute_side(problem, i));
                }
                return Ok(Nsga2Result {
                    population,
                    generation: state.generation,
                    evaluations: state.evaluations,
                    failed_evaluations: state.failed_evaluations,
                    termination,
                });
            }
            self.step(&mut state);
            stop = self.after_generation(&mut state, observer, checkpoints.as_deref_mut())?;
        }
    }

    fn checkpoint(&self, state: &State) -> Checkpoint {
        Checkpoint {
            format: crate::checkpoint::CHECKPOINT_FORMAT.to_string(),
            version: crate::checkpoint::CHECKPOINT_VERSION,
            settings: self.settings.clone(),
            mutation_probability: self.mutation_probability,
            bounds: self.bounds.clone(),
            num_objectives: self.n_obj,
            num_constraints: self.n_con,
            generation: state.generation,
            evaluations: state.evaluations,
            failed_evaluations: state.failed_evaluations,
            stall_history: state.stall_history.clone(),
            population: self.pool[..self.n()]
                .iter()
                .map(Individual::without_side)
                .collect(),
        }
    }

    /// Loads a checkpoint into the pool after checking it belongs to this run.
    fn restore(&mut self, c: &Checkpoint) -> Result<State> {
        use crate::checkpoint::{CHECKPOINT_FORMAT, CHECKPOINT_VERSION};
        let format = |msg: String| Err(Error::CheckpointFormat(msg));
        let mismatch = |msg: String| Err(Error::CheckpointMismatch(msg));
        if c.format != CHECKPOINT_FORMAT || c.version != CHECKPOINT_VERSION {
            return format(format!(
                "format {:?} version {}, expected {CHECKPOINT_FORMAT:?} version {CHECKPOINT_VERSION}",
                c.format, c.version
            ));
        }
        let bounds_bits =
            |b: &[(f64, f64)]| -> Vec<f64> { b.iter().flat_map(|&(l, h)| [l, h]).collect() };
        if !bits_equal(&bounds_bits(&c.bounds), &bounds_bits(&self.bounds))
            || c.num_objectives != self.n_obj
            || c.num_constraints != self.n_con
        {
            return mismatch(format!(
                "the checkpoint is of a problem with {} variables, {} objectives, {} constraints \
                 (or other bounds); this problem has {}, {}, {}",
                c.bounds.len(),
                c.num_objectives,
                c.num_constraints,
                self.bounds.len(),
                self.n_obj,
                self.n_con
            ));
        }
        let (a, b) = (&c.settings, self.settings);
        let same = |x: f64, y: f64| x.to_bits() == y.to_bits();
        for (name, equal) in [
            ("algorithm", a.algorithm == b.algorithm),
            (
                "reference_directions",
                a.reference_directions == b.reference_directions,
            ),
            ("population_size", a.population_size == b.population_size),
            ("seed", a.seed == b.seed),
            (
                "crossover_probability",
                same(a.crossover_probability, b.crossover_probability),
            ),
            ("crossover_eta", same(a.crossover_eta, b.crossover_eta)),
            (
                "mutation_probability",
                same(c.mutation_probability, self.mutation_probability),
            ),
            ("mutation_eta", same(a.mutation_eta, b.mutation_eta)),
            (
                "eliminate_duplicates",
                a.eliminate_duplicates == b.eliminate_duplicates,
            ),
        ] {
            if !equal {
                return mismatch(format!("{name} differs from the checkpoint's"));
            }
        }
        let n = self.n();
        if c.population.len() != n {
            return format(format!(
                "{} individuals, population_size is {n}",
                c.population.len()
            ));
        }
        // N evaluations for the initial population and N per generation since: counters
        // that do not fit are a corrupt file (found by fuzzing: evaluations = u64::MAX
        // overflowed the next generation's count)
        let expected = c.generation.checked_add(1).and_then(|g| g.checked_mul(n));
        if expected != Some(c.evaluations) || c.failed_evaluations > c.evaluations {
            return format(format!(
                "generation {}, {} evaluations ({} failed): expected {n} per generation",
                c.generation, c.evaluations, c.failed_evaluations
            ));
        }
        for (i, ind) in c.population.iter().enumerate() {
            if ind.x.len() != self.bounds.len()
                || ind.objectives.len() != self.n_obj
                || ind.constraints.len() != self.n_con
            {
                return format(format!(
                    "individual {i}: vector lengths do not fit the problem"
                ));
            }
            if !ind
                .x
                .iter()
                .zip(&self.bounds)
                .all(|(v, &(lo, hi))| (lo..=hi).contains(v))
            {
                return format(format!("individual {i}: a variable outside its bounds"));
            }
            let consistent = match &ind.failure {
                Some(_) => ind.violation == f64::INFINITY,
                None => {
                    ind.objectives
                        .iter()
                        .chain(&ind.constraints)
                        .all(|v| v.is_finite())
                        && ind.violation.to_bits()
                            == ind
                                .constraints
                                .iter()
                                .fold(0.0, |acc: f64, g| acc + g.max(0.0))
                                .to_bits()
                }
            };
            if !consistent || ind.crowding.is_nan() || ind.crowding < 0.0 {
                return format(format!(
                    "individual {i}: objectives, violation or crowding inconsistent"
                ));
            }
        }
        for (slot, ind) in self.pool.iter_mut().zip(&c.population) {
            slot.restore_from(ind);
        }
        let same_stall_indicator = a.stall.map(|s| s.indicator) == b.stall.map(|s| s.indicator)
            && a.hypervolume_reference == b.hypervolume_reference;
        let mut stall_history = if same_stall_indicator {
            c.stall_history.clone()
        } else {
            Vec::new()
        };
        if let Some(st) = &b.stall
            && stall_history.len() > 2 * st.window
        {
            let excess = stall_history.len() - 2 * st.window;
            stall_history.drain(..excess);
        }
        Ok(State {
            generation: c.generation,
            evaluations: c.evaluations,
            failed_evaluations: c.failed_evaluations,
            stall_history,
        })
    }
}
