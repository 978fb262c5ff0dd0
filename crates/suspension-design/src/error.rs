//! The error type of `suspension-design`.

/// Errors of `suspension-design`: a setting out of range (with its key), or a lower layer's
/// error kept whole.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Parameter error: `key` (dotted, relative to the settings table, e.g.
    /// `scenarios[1]` or `knees`) is not acceptable.
    #[error("{key}: {message}")]
    Parameter {
        /// Dotted key inside the settings table.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A knee velocity on the wrong side of zero (compression knees $v_1, v_3 > 0$, rebound
    /// knees $v_2, v_4 < 0$), from the CDF rule of a reference run.
    #[error(
        "invalid parameter {knee} = {value}: the velocity quantile is on the wrong side of zero"
    )]
    KneeSign {
        /// `knee v1` .. `knee v4`.
        knee: &'static str,
        /// The quantile \[m/s\].
        value: f64,
    },
    /// The CDF knee rule does not fit a scenario's reference run.
    #[error(
        "CDF knees: {0} (this scenario's velocity distribution does not fit the rule; give knees explicitly)"
    )]
    CdfKnees(#[source] Box<Error>),
    /// The reference design cannot be simulated to the end in a scenario.
    #[error("the reference design is infeasible with the reference knees")]
    ReferenceInfeasible,
    /// An optimisation ended without a feasible design on its front.
    #[error("no feasible design on the final front")]
    EmptyFront,
    /// From `bike-planar` (the manoeuvres, the suspension elements).
    #[error(transparent)]
    Bike(#[from] bike_planar::Error),
    /// From `metrics` (the knee rule).
    #[error(transparent)]
    Metrics(#[from] metrics::Error),
    /// From `optim-nsga2` (settings, the front analysis).
    #[error(transparent)]
    Optimiser(#[from] optim_nsga2::Error),
}

impl Error {
    pub(crate) fn parameter(key: impl Into<String>, message: impl std::fmt::Display) -> Self {
        Error::Parameter {
            key: key.into(),
            message: message.to_string(),
        }
    }
}

/// Result alias of `suspension-design`.
pub type Result<T> = std::result::Result<T, Error>;
