//! Small dense linear algebra: least-squares polynomial fits, 1-D lookup tables and the
//! continuous Lyapunov equation (with the $\mathcal H_2$ norm built on it).
//!
//! | item | method | thesis use |
//! | --- | --- | --- |
//! | [`polyfit`](fn@polyfit), [`Polynomial`] | Householder QR of a centred and scaled Vandermonde matrix | rear linkage $\alpha_r(z_r)$ and its first two derivatives, eq. 3.3.3-3.3.4 |
//! | [`Lookup1d`] | linear or PCHIP interpolation, explicit [`Extrapolation`] | measured spring curves (Fig. 5.2.6, eq. 5.2.2), leverage-ratio tables |
//! | [`lyapunov`](fn@lyapunov), [`h2_norm`] | symmetric Kronecker form solved by LU with complete pivoting | $\lVert H \rVert_2^2 = \operatorname{tr}(C L C^T)$, $A L + L A^T + B B^T = 0$, eq. 5.1.8 |
//!
//! Each submodule's docs ([`polyfit`](mod@polyfit), [`lookup`], [`lyapunov`](mod@lyapunov))
//! state the method, its cost and its sources; the items are re-exported here.
//!
//! ```
//! use core_math::linalg::{polyfit, Lookup1d, Extrapolation, h2_norm};
//! use nalgebra::DMatrix;
//! // exact quadratic through three points
//! let fit = polyfit(&[0.0, 1.0, 2.0], &[1.0, 2.0, 5.0], 2)?;
//! assert!((fit.polynomial.eval(3.0) - 10.0).abs() < 1e-12);
//! // a spring curve, clamped outside the measured travel
//! let spring = Lookup1d::linear(vec![0.0, 0.1, 0.2], vec![0.0, 1500.0, 4000.0], Extrapolation::Clamp)?;
//! assert_eq!(spring.eval(0.15)?, 2750.0);
//! // H2 norm of 1/(s + 2): sqrt(1 / (2 * 2))
//! let a = DMatrix::from_element(1, 1, -2.0);
//! let b = DMatrix::from_element(1, 1, 1.0);
//! assert!((h2_norm(&a, &b, &b)? - 0.5).abs() < 1e-15);
//! # Ok::<(), core_math::Error>(())
//! ```

pub mod lookup;
pub mod lyapunov;
pub mod polyfit;

pub use lookup::{Extrapolation, Interpolation, Lookup1d, Lookup1dSpec};
pub use lyapunov::{LYAPUNOV_MAX_ORDER, Lyapunov, h2_norm, lyapunov};
pub use polyfit::{MAX_DEGREE as POLYFIT_MAX_DEGREE, PolyFit, Polynomial, polyfit};
