//! The error type of `optim-nsga2`.
//!
//! Two kinds, kept apart as the house conventions ask (linfa's `ParamsError` / `Error`):
//!
//! - **parameter errors** - the run cannot start: a setting out of range, a problem whose
//!   bounds are not finite, an initial design outside the bounds, a checkpoint that belongs
//!   to another run, bad input to an indicator ([`Error::is_parameter_error`] is `true`);
//! - **run-time errors** - the run started but could not keep its promises: a checkpoint
//!   could not be stored by the sink, or is malformed.
//!
//! Outcomes of the optimisation itself (the budget is spent, the front stalled, an
//! evaluation failed) are not errors: they are the [`Termination`](crate::Termination) of the
//! result and the `failure` of an [`Individual`](crate::Individual).

/// Errors of `optim-nsga2`. Every variant names what was wrong.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Parameter error: a setting outside its admissible range.
    #[error("invalid setting {name} = {value}: {reason}")]
    InvalidSetting {
        /// The setting, as named in [`Nsga2Settings`](crate::Nsga2Settings).
        name: &'static str,
        /// The value given, formatted.
        value: String,
        /// The rule it breaks.
        reason: &'static str,
    },
    /// Parameter error: the problem cannot be optimised (no variables, no objectives,
    /// non-finite or inverted bounds, a test problem with impossible dimensions).
    #[error("invalid problem: {0}")]
    InvalidProblem(String),
    /// Parameter error: an initial design of the settings does not fit the problem.
    #[error("initial design {index}: {reason}")]
    InvalidInitialDesign {
        /// Position of the design in `initial_designs`.
        index: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// Parameter error: a checkpoint was offered to a run it does not belong to (another
    /// problem, seed, population size or variation operators).
    #[error("checkpoint does not belong to this run: {0}")]
    CheckpointMismatch(String),
    /// Parameter error: bad input to a numerical routine (an indicator, the set analysis).
    #[error(transparent)]
    Math(#[from] core_math::Error),
    /// Run-time error: a checkpoint sink failed after a generation.
    #[error("writing the checkpoint of generation {generation}: {source}")]
    CheckpointWrite {
        /// The generation whose checkpoint was lost.
        generation: usize,
        /// The sink's error.
        #[source]
        source: std::io::Error,
    },
    /// Run-time error: a checkpoint is not valid JSON of the documented format, or its
    /// contents are inconsistent (wrong lengths, values outside the bounds).
    #[error("malformed checkpoint: {0}")]
    CheckpointFormat(String),
}

impl Error {
    /// `true` for the errors that mean "the run cannot start with these inputs", `false` for
    /// the run-time errors (checkpoint I/O and format).
    pub fn is_parameter_error(&self) -> bool {
        matches!(
            self,
            Error::InvalidSetting { .. }
                | Error::InvalidProblem(_)
                | Error::InvalidInitialDesign { .. }
                | Error::CheckpointMismatch(_)
                | Error::Math(_)
        )
    }

    pub(crate) fn setting(
        name: &'static str,
        value: impl std::fmt::Debug,
        reason: &'static str,
    ) -> Self {
        Error::InvalidSetting {
            name,
            value: format!("{value:?}"),
            reason,
        }
    }
}

/// Result alias of `optim-nsga2`.
pub type Result<T> = std::result::Result<T, Error>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_and_runtime_errors_are_told_apart() {
        assert!(Error::setting("population_size", 1usize, "must be >= 4").is_parameter_error());
        assert!(Error::InvalidProblem("x".into()).is_parameter_error());
        assert!(Error::Math(core_math::Error::InvalidInput("x".into())).is_parameter_error());
        assert!(!Error::CheckpointFormat("x".into()).is_parameter_error());
        let io = Error::CheckpointWrite {
            generation: 3,
            source: std::io::Error::other("disk full"),
        };
        assert!(!io.is_parameter_error());
        assert_eq!(
            io.to_string(),
            "writing the checkpoint of generation 3: disk full"
        );
    }

    #[test]
    fn setting_error_names_setting_and_value() {
        let e = Error::setting("crossover_eta", -1.0, "must be finite and >= 0");
        assert_eq!(
            e.to_string(),
            "invalid setting crossover_eta = -1.0: must be finite and >= 0"
        );
    }
}
