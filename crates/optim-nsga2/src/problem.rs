//! The problem interface: bounds, objective and constraint counts, and an evaluation that
//! may fail for one design.
//!
//! All objectives are **minimised**. Constraints are written $g_j(x) \le 0$ (satisfied when
//! non-positive, as in pymoo); the total violation of a design is
//! $\mathrm{CV}(x) = \sum_j \max(0, g_j(x))$, and a design is feasible when
//! $\mathrm{CV}(x) = 0$ (Deb et al. 2002, Sec. VI, constraint domination).
//!
//! An evaluation that returns [`Err`], panics, or leaves a non-finite objective or constraint
//! marks that one individual as *failed*: it is infeasible with
//! $\mathrm{CV} = +\infty$, so every evaluated design dominates it, and the run goes on.
//!
//! # Side outputs
//!
//! An evaluation may return more than the numbers NSGA-II ranks on: its `Ok` value, of the
//! problem's type [`Problem::Side`] (a simulation's secondary results, say), is kept with
//! the individual ([`Individual::side`](crate::Individual::side)) through survival, into the
//! result and its front, so nothing has to be evaluated again after the run. Problems
//! without side outputs use `type Side = ();`. Side outputs are not part of a
//! [`Checkpoint`](crate::Checkpoint) (its format is unchanged); a resumed run evaluates
//! the individuals restored from the checkpoint that are still in the final population
//! once more, for their side outputs only (their objectives stay those of the checkpoint).

use std::fmt;

/// A multi-objective minimisation problem over real variables with box bounds.
///
/// `Sync` because individuals are evaluated in parallel (rayon) when the settings ask for
/// it; `evaluate` must then be a pure function of `x` for the run to be reproducible.
///
/// ```
/// use optim_nsga2::{EvaluationError, Problem};
/// /// Schaffer's problem N.1: f1 = x^2, f2 = (x - 2)^2.
/// struct Schaffer;
/// impl Problem for Schaffer {
///     type Side = ();
///     fn bounds(&self) -> Vec<(f64, f64)> { vec![(-10.0, 10.0)] }
///     fn num_objectives(&self) -> usize { 2 }
///     fn evaluate(&self, x: &[f64], f: &mut [f64], _g: &mut [f64]) -> Result<(), EvaluationError> {
///         f[0] = x[0] * x[0];
///         f[1] = (x[0] - 2.0) * (x[0] - 2.0);
///         Ok(())
///     }
/// }
/// let mut f = [0.0; 2];
/// Schaffer.evaluate(&[1.0], &mut f, &mut []).unwrap();
/// assert_eq!(f, [1.0, 1.0]);
/// ```
pub trait Problem: Sync {
    /// What an evaluation returns besides its objectives and constraints (module docs);
    /// `()` for none.
    type Side: Send;

    /// Lower and upper bound of each variable, `(lower, upper)` with `lower <= upper`
    /// (equal bounds fix the variable). Its length is the number of variables. Called once
    /// per run.
    fn bounds(&self) -> Vec<(f64, f64)>;

    /// Number of objectives (all minimised), at least 1.
    fn num_objectives(&self) -> usize;

    /// Number of constraints $g_j(x) \le 0$. Default 0.
    fn num_constraints(&self) -> usize {
        0
    }

    /// Evaluates the design `x` (length: the number of variables), writing the objectives
    /// into `objectives` (length [`num_objectives`](Problem::num_objectives)) and the
    /// constraint values into `constraints` (length
    /// [`num_constraints`](Problem::num_constraints)). Both buffers arrive filled with NaN:
    /// an entry left unwritten counts as a failed evaluation.
    ///
    /// Return `Err` when this design cannot be evaluated (a simulation that diverges): the
    /// individual becomes infeasible and the run continues. The `Ok` value is the design's
    /// side output, kept with the individual (module docs). `evaluate` must be a pure
    /// function of `x`: a resumed run may call it again for a design it has seen.
    fn evaluate(
        &self,
        x: &[f64],
        objectives: &mut [f64],
        constraints: &mut [f64],
    ) -> Result<Self::Side, EvaluationError>;
}

impl<P: Problem + ?Sized> Problem for &P {
    type Side = P::Side;
    fn bounds(&self) -> Vec<(f64, f64)> {
        (**self).bounds()
    }
    fn num_objectives(&self) -> usize {
        (**self).num_objectives()
    }
    fn num_constraints(&self) -> usize {
        (**self).num_constraints()
    }
    fn evaluate(
        &self,
        x: &[f64],
        f: &mut [f64],
        g: &mut [f64],
    ) -> Result<P::Side, EvaluationError> {
        (**self).evaluate(x, f, g)
    }
}

/// Why one evaluation failed (kept with the individual as its `failure`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EvaluationError {
    /// Human-readable reason.
    pub message: String,
}

impl EvaluationError {
    /// An evaluation failure with the given reason.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
        }
    }
}

impl fmt::Display for EvaluationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for EvaluationError {}

impl From<String> for EvaluationError {
    fn from(message: String) -> Self {
        Self { message }
    }
}

impl From<&str> for EvaluationError {
    fn from(message: &str) -> Self {
        Self::new(message)
    }
}
