//! The error type of `rider`: bad configuration, named precisely.
//!
//! Checks of the layer below (a non-finite value, a non-positive parameter, invalid ODE
//! settings) are `core_math::Error` values wrapped in [`Error::Core`]. The variant added here
//! is the one only a rider can have: a posture whose static equilibrium cannot be solved.
//! Numerical outcomes of a simulation (a step-size underflow, a non-finite state reached
//! because the rider geometry degenerated) are a [`core_math::ode::Status`] on the run, not
//! errors.

/// Errors of `rider`. Every variant names what was wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Bad input detected by a `core-math` check (a NaN parameter, a stiffness <= 0, invalid
    /// integrator settings, an output grid out of order).
    #[error(transparent)]
    Core(#[from] core_math::Error),
    /// The nominal posture of rider A cannot be in static equilibrium: a limb of zero
    /// length, a singular moment balance, or a spring whose free length would be <= 0.
    #[error("rider A posture: {0}")]
    Posture(String),
}

/// Result alias of `rider`.
pub type Result<T> = std::result::Result<T, Error>;
