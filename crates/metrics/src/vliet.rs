//! The Vliet indices for off-road motorcycle suspensions (thesis 2.1.1, eq. 2.1.8-2.1.10).
//!
//! Vliet \[33\] analysed a single-degree-of-freedom motorcycle and proposed two indices:
//!
//! - **stationary** (sinusoidal road of amplitude $z_0$), a weighted sum of the vertical
//!   displacement transmissibility at the natural frequency and at eight times it,
//!   $$ V_s = a_1 \frac{z_{\omega_n}}{z_0} + a_2 \frac{z_{8\omega_n}}{z_0}; \quad (2.1.8) $$
//! - **transient** (a landing), the peak force transmitted to the chassis against the
//!   optimal constant force that would absorb the impact's kinetic energy over the whole
//!   stroke in the first compression,
//!   $$ V_t = \frac{F_{max}}{F_{opt}}, \qquad F_{opt} = \frac{m v^2}{2 l_{max}}. \quad (2.1.9, 2.1.10) $$
//!
//! $V_t \ge 1$ for any suspension that stops the mass within the stroke ($F_{max} \ge F_{opt}$
//! by the work-energy theorem), with 1 the ideal. The peak force is taken as $\max|F_i|$ of a
//! force signal (streaming: [`crate::means::PowerMean`] of order $+\infty$).
//!
//! ```
//! use metrics::vliet::{optimal_force, vliet_transient};
//! let f_opt = optimal_force(100.0, 4.0, 0.3)?;          // 100 kg at 4 m/s, 0.3 m stroke
//! assert!((f_opt - 8000.0 / 3.0).abs() < 1e-9);
//! let force = [0.0, 1500.0, 4000.0, 2500.0];
//! assert!((vliet_transient(&force, f_opt)? - 1.5).abs() < 1e-12);
//! # Ok::<(), metrics::Error>(())
//! ```

use crate::error::{Result, check_finite_param, check_positive};
use crate::means::{Order, power_mean};

/// Optimal force of eq. 2.1.10, $F_{opt} = m v^2 / (2 l_{max})$ \[N\], for a mass `mass` kg
/// (> 0) landing at `impact_speed` m/s (finite; its sign is irrelevant) on a stroke
/// `max_stroke` m (> 0).
pub fn optimal_force(mass: f64, impact_speed: f64, max_stroke: f64) -> Result<f64> {
    check_positive("mass", mass)?;
    check_finite_param("impact_speed", impact_speed)?;
    check_positive("max_stroke", max_stroke)?;
    Ok(mass * impact_speed * impact_speed / (2.0 * max_stroke))
}

/// Transient Vliet index, eq. 2.1.9: $\max|F_i| / F_{opt}$ (dimensionless), for a force
/// signal in N and `optimal_force` in N (> 0, see [`optimal_force`]).
pub fn vliet_transient(force: &[f64], optimal_force: f64) -> Result<f64> {
    check_positive("optimal_force", optimal_force)?;
    let peak = power_mean(force, Order::Max, "vliet_transient: force")?;
    Ok(peak / optimal_force)
}

/// Stationary Vliet index, eq. 2.1.8: $a_1 z_{\omega_n}/z_0 + a_2 z_{8\omega_n}/z_0$
/// (dimensionless), from the response amplitudes `z_at_wn` and `z_at_8wn` \[m\] to a road of
/// amplitude `z0` \[m\] (> 0) and the weights `a1`, `a2` (finite).
pub fn vliet_stationary(a1: f64, a2: f64, z_at_wn: f64, z_at_8wn: f64, z0: f64) -> Result<f64> {
    check_finite_param("a1", a1)?;
    check_finite_param("a2", a2)?;
    check_finite_param("z_at_wn", z_at_wn)?;
    check_finite_param("z_at_8wn", z_at_8wn)?;
    check_positive("z0", z0)?;
    Ok((a1 * z_at_wn + a2 * z_at_8wn) / z0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// F_opt is the force that does work m v^2 / 2 over l_max (eq. 2.1.10): check the energy
    /// balance, and the index of a force that is exactly that constant is 1.
    #[test]
    fn optimal_force_balances_energy() {
        let (m, v, l) = (120.0, 5.5, 0.3);
        let f = optimal_force(m, v, l).unwrap();
        assert_relative_eq!(f * l, 0.5 * m * v * v, max_relative = 1e-15);
        assert_relative_eq!(optimal_force(m, -v, l).unwrap(), f);
        assert_relative_eq!(vliet_transient(&[f; 10], f).unwrap(), 1.0);
    }

    /// The undamped SDOF transmissibility is 1/|1 - r^2|: 1/63 at r = 8; at resonance it is
    /// infinite, so use a damped one, Q = 1/(2 zeta), zeta = 0.3 -> |H(w_n)| = sqrt(1 + 0.36)/0.6.
    #[test]
    fn stationary_index() {
        let zeta: f64 = 0.3;
        let z0 = 0.05;
        let t = |r: f64| {
            let num = 1.0 + (2.0 * zeta * r).powi(2);
            let den = (1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2);
            (num / den).sqrt()
        };
        let (z1, z8) = (t(1.0) * z0, t(8.0) * z0);
        let vs = vliet_stationary(1.0, 10.0, z1, z8, z0).unwrap();
        assert_relative_eq!(
            vs,
            1.36f64.sqrt() / 0.6 + 10.0 * t(8.0),
            max_relative = 1e-14
        );
        assert!(vliet_stationary(1.0, 1.0, 1.0, 1.0, 0.0).is_err());
        assert!(vliet_stationary(f64::NAN, 1.0, 1.0, 1.0, 1.0).is_err());
    }

    #[test]
    fn validation() {
        assert!(optimal_force(0.0, 1.0, 1.0).is_err());
        assert!(optimal_force(1.0, f64::INFINITY, 1.0).is_err());
        assert!(optimal_force(1.0, 1.0, -0.1).is_err());
        assert!(vliet_transient(&[], 1.0).is_err());
        assert!(vliet_transient(&[1.0], 0.0).is_err());
        assert!(vliet_transient(&[f64::NAN], 1.0).is_err());
    }
}
