//! # models-3dof: the vertical rider-chassis-wheel model of thesis chapter 2
//!
//! Three bodies - rider, chassis, wheel - on three springs and dampers, displacements
//! positive downward, gravity included, with bottoming and top-out springs and a tyre that
//! only pushes, all switched by the saturation function of App. A.1 (thesis 2.2.1,
//! eq. 2.2.1-2.2.14, parameters Table A.3.1). See [`model`] for the equations.
//!
//! ```
//! use models_3dof::{params::ThreeDofConfig, model};
//! let p = ThreeDofConfig::default().check().unwrap();
//! let y = model::static_equilibrium(&p);
//! // tyre compression = weight / k_t, to the saturation tails (0.03 %)
//! assert!((y[2] / (93.0 * 9.81 / 150_000.0) - 1.0).abs() < 5e-4);
//! ```

#![warn(missing_docs)]

pub mod model;
pub mod params;
pub mod quarter_car;
pub mod simulate;
pub mod study;

/// Errors of `models-3dof`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter outside its admissible range.
    #[error("invalid parameter {name} = {value}: {reason}")]
    Parameter {
        /// Config key.
        name: &'static str,
        /// Value given.
        value: f64,
        /// The rule broken.
        reason: &'static str,
    },
    /// A setting a study's `check` rejects: its key (as in the settings struct) and why.
    #[error("{key}: {message}")]
    Setting {
        /// Config key.
        key: &'static str,
        /// What is wrong.
        message: String,
    },
    /// An error of the numerical foundation.
    #[error(transparent)]
    Math(#[from] core_math::Error),
}
