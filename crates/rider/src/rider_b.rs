//! Rider B, the simple rider of thesis 4.3.
//!
//! Observation of riders on whoops (thesis Fig. 4.3.1) shows the hip, near the rider's centre
//! of mass, at an almost constant height, $\Delta z_B \approx \dot z_B \approx \ddot z_B \approx 0$
//! (eq. 4.3.1-4.3.3), so Newton's law $m_r\ddot z_B = -L_z - A_z + m_r g$ (4.3.4) gives
//! $L_z + A_z = m_r g$ (4.3.6); the rider moves forward with the chassis,
//! $\ddot x_B \approx \ddot x_s$ (4.3.8), so $L_x + A_x = -m_r\ddot x_s$ (4.3.10). The legs take
//! the vertical force and the arms the horizontal one (4.3.11):
//!
//! $$ \mathbf f_{r,B} = [L_x, L_z, A_x, A_z] = [0,\; m_r g,\; -m_r\ddot x_s,\; 0]. $$
//!
//! **Airborne.** Section 4.3 is silent about flight; its assumption $\ddot z_B \approx 0$ fails
//! there, since rider and motorcycle fall together ($\ddot z_B = g$), and eq. 4.3.4 then gives
//! $L_z + A_z = 0$. Following issue 5, this crate sets all four forces to zero when *both*
//! wheels are off the ground ([`ChassisMotion::airborne`]); with one wheel on the ground the
//! forces are those of eq. 4.3.11.

use crate::error::Result;
use crate::{ChassisMotion, Rider, RiderForces, RiderState, STANDARD_GRAVITY};
use core_math::error::check_positive;

/// Unchecked configuration of [`RiderB`], as in a TOML file.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RiderBConfig {
    /// Rider mass $m_r$ \[kg\], > 0. Default 75 (thesis 4.4, Table 3.2.2).
    pub mass: f64,
    /// Gravity $g$ \[m/s^2\], > 0. Default 9.81.
    pub gravity: f64,
}

impl Default for RiderBConfig {
    fn default() -> Self {
        Self {
            mass: 75.0,
            gravity: STANDARD_GRAVITY,
        }
    }
}

impl RiderBConfig {
    /// The checked rider, or the error naming the first bad value.
    pub fn check(&self) -> Result<RiderB> {
        check_positive("rider_b.mass", self.mass)?;
        check_positive("rider_b.gravity", self.gravity)?;
        Ok(RiderB {
            mass: self.mass,
            gravity: self.gravity,
        })
    }
}

/// Rider B of thesis eq. 4.3.11 (checked parameters; build with [`RiderBConfig::check`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RiderB {
    mass: f64,
    gravity: f64,
}

impl RiderB {
    /// The forces for a chassis forward acceleration `x_dd` \[m/s^2\], zero when `airborne`.
    #[inline]
    pub fn forces_from(&self, x_dd: f64, airborne: bool) -> RiderForces {
        if airborne {
            return RiderForces::default();
        }
        RiderForces {
            l_x: 0.0,
            l_z: self.mass * self.gravity,
            a_x: -self.mass * x_dd,
            a_z: 0.0,
        }
    }

    /// Gravity \[m/s^2\].
    pub fn gravity(&self) -> f64 {
        self.gravity
    }
}

impl Rider for RiderB {
    fn mass(&self) -> f64 {
        self.mass
    }

    fn n_states(&self) -> usize {
        0
    }

    #[inline]
    fn forces(&self, _state: &RiderState, motion: &ChassisMotion) -> RiderForces {
        self.forces_from(motion.x_dd, motion.airborne())
    }

    fn derivative(&self, _state: &RiderState, _motion: &ChassisMotion) -> RiderState {
        [0.0; 4]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Each validation rule has a one-line test.
    #[test]
    fn mass_must_be_positive() {
        assert!(
            RiderBConfig {
                mass: 0.0,
                ..Default::default()
            }
            .check()
            .is_err()
        );
    }
    #[test]
    fn mass_must_be_finite() {
        assert!(
            RiderBConfig {
                mass: f64::NAN,
                ..Default::default()
            }
            .check()
            .is_err()
        );
    }
    #[test]
    fn gravity_must_be_positive() {
        assert!(
            RiderBConfig {
                gravity: -9.81,
                ..Default::default()
            }
            .check()
            .is_err()
        );
    }
    #[test]
    fn unknown_fields_are_rejected() {
        let r: std::result::Result<RiderBConfig, _> =
            serde_json::from_str(r#"{"mass": 70.0, "masss": 1.0}"#);
        assert!(r.is_err());
    }
    #[test]
    fn missing_fields_take_defaults() {
        let c: RiderBConfig = serde_json::from_str(r#"{"mass": 70.0}"#).unwrap();
        assert_eq!(c.gravity, STANDARD_GRAVITY);
        assert_eq!(c.mass, 70.0);
    }

    // Thesis eq. 4.3.11, exactly: [0, m g, -m xdd, 0].
    #[test]
    fn eq_4_3_11() {
        let b = RiderBConfig::default().check().unwrap();
        let f = b.forces_from(2.0, false);
        assert_eq!(f.as_array(), [0.0, 75.0 * 9.81, -150.0, 0.0]);
        assert_eq!(f.to_thesis_4_3(), f.as_array());
        assert_eq!(f.to_app_b_fr(), [-0.0, -75.0 * 9.81, 150.0, -0.0]);
    }
}
