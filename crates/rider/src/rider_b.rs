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
//! **Through the centre of mass** (an extension, not in the thesis; off by default). Eq.
//! 4.3.11 fixes the resultant $(-m_r\ddot x_s, m_r g)$ and puts its horizontal part at the
//! handlebar, so its line of action runs at handlebar height. A rider who does not rotate
//! ($\ddot\theta_B \approx 0$, the rigid-body counterpart of eq. 4.3.1 and 4.3.8) carries the
//! resultant through the centre of mass $G$ instead: the moment of the peg and bar forces about
//! $G$ vanishes. With [`RiderBConfig::com_from_peg`] $= d = (d_x, d_z)$, the offset of $G$ from
//! the foot-peg P in ground axes ($x$ forward, $z$ down; a rider standing upright keeps it
//! whatever the pitch), $A_z = 0$ and $L_z = m_r g$ as in eq. 4.3.11, the moment balance
//! $(P - G)\times L + (H - G)\times A = 0$ gives the legs' share of the horizontal force,
//!
//! $$ L_x = -m_r\ddot x_s\Big(1 - \frac{d_z}{h}\Big) + \frac{d_x\, m_r g}{h}, \qquad
//!    A_x = -m_r\ddot x_s - L_x, $$
//!
//! with $h = H_z - P_z$ the height of the handlebar H over the peg in ground axes (negative:
//! $z$ is down). The resultant, and so eq. 4.3.6 and 4.3.10, are unchanged; eq. 4.3.11 is the
//! special case $d = (0, h)$, a centre of mass over the peg at handlebar height. The thesis'
//! virtual experiment (thesis 3.2) has a point rider "over the foot-peg and rearwards of the
//! handlebar", whose forces pass through it exactly: with its $d$ the estimator sees the
//! experiment's moment (`docs/validation/estimator.md`).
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
    /// Offset $d = (d_x, d_z)$ \[m\] of the rider's centre of mass from the foot-peg, in
    /// ground axes ($x$ forward, $z$ down: a centre of mass 0.74 m above the pegs is
    /// `[0.0, -0.74]`). When set, the resultant acts through it (module docs, "Through the
    /// centre of mass"); unset (the default), eq. 4.3.11 as the thesis gives it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub com_from_peg: Option<[f64; 2]>,
}

impl Default for RiderBConfig {
    fn default() -> Self {
        Self {
            mass: 75.0,
            gravity: STANDARD_GRAVITY,
            com_from_peg: None,
        }
    }
}

impl RiderBConfig {
    /// The checked rider, or the error naming the first bad value.
    pub fn check(&self) -> Result<RiderB> {
        check_positive("rider_b.mass", self.mass)?;
        check_positive("rider_b.gravity", self.gravity)?;
        if let Some(d) = self.com_from_peg {
            core_math::error::check_finite("rider_b.com_from_peg", &d)?;
            if d[1] >= 0.0 {
                return Err(core_math::Error::InvalidParameter {
                    name: "rider_b.com_from_peg[1]",
                    value: d[1],
                    reason: "the centre of mass must be above the foot-peg (z is down: < 0)",
                }
                .into());
            }
        }
        Ok(RiderB {
            mass: self.mass,
            gravity: self.gravity,
            com: self.com_from_peg,
        })
    }
}

/// Rider B of thesis eq. 4.3.11 (checked parameters; build with [`RiderBConfig::check`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RiderB {
    mass: f64,
    gravity: f64,
    com: Option<[f64; 2]>,
}

/// Below this handlebar height over the peg \[m\] the moment balance is not used (the split
/// would divide by almost zero): eq. 4.3.11 instead.
const MIN_BAR_HEIGHT: f64 = 1e-3;

impl RiderB {
    /// The forces of eq. 4.3.11 for a chassis forward acceleration `x_dd` \[m/s^2\], zero
    /// when `airborne`. Ignores [`RiderBConfig::com_from_peg`]; see [`RiderB::forces_with`].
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

    /// The forces with the resultant through the centre of mass when
    /// [`RiderBConfig::com_from_peg`] is set (module docs), else those of eq. 4.3.11.
    /// `bar_height` is $h = H_z - P_z$ \[m\], the handlebar's offset from the peg along the
    /// downward ground axis (negative); below 1 mm in magnitude eq. 4.3.11 is used.
    #[inline]
    pub fn forces_with(&self, x_dd: f64, bar_height: f64, airborne: bool) -> RiderForces {
        let mut f = self.forces_from(x_dd, airborne);
        if let (Some([dx, dz]), false) = (self.com, airborne)
            && bar_height.abs() >= MIN_BAR_HEIGHT
        {
            let (share, weight) = Self::leg_split(dx, dz, bar_height);
            let r_x = f.a_x;
            f.l_x = share * r_x + weight * f.l_z;
            f.a_x = r_x - f.l_x;
        }
        f
    }

    /// $(1 - d_z/h,\; d_x/h)$: the legs' share of the horizontal resultant and their
    /// horizontal force per newton of weight.
    #[inline]
    fn leg_split(dx: f64, dz: f64, h: f64) -> (f64, f64) {
        (1.0 - dz / h, dx / h)
    }

    /// The legs' share of the inertial term $-m_r\ddot x_s$ and their horizontal force from
    /// the weight \[N\] at a handlebar height `bar_height` over the peg (see
    /// [`RiderB::forces_with`]): `(0, 0)` for eq. 4.3.11. For a forward model that solves the
    /// inertial term with the acceleration.
    pub fn leg_share(&self, bar_height: f64) -> (f64, f64) {
        match self.com {
            Some([dx, dz]) if bar_height.abs() >= MIN_BAR_HEIGHT => {
                let (share, w) = Self::leg_split(dx, dz, bar_height);
                (share, w * self.mass * self.gravity)
            }
            _ => (0.0, 0.0),
        }
    }

    /// The centre-of-mass offset from the peg, when the resultant acts through it.
    pub fn com_from_peg(&self) -> Option<[f64; 2]> {
        self.com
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
        self.forces_with(
            motion.x_dd,
            motion.bar.pos[1] - motion.peg.pos[1],
            motion.airborne(),
        )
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

    fn with_com(d: [f64; 2]) -> RiderB {
        RiderBConfig {
            com_from_peg: Some(d),
            ..Default::default()
        }
        .check()
        .unwrap()
    }

    #[test]
    fn com_must_be_finite_and_above_the_peg() {
        for d in [
            [f64::NAN, -0.7],
            [0.0, f64::INFINITY],
            [0.0, 0.0],
            [0.0, 0.3],
        ] {
            let c = RiderBConfig {
                com_from_peg: Some(d),
                ..Default::default()
            };
            assert!(c.check().is_err(), "{d:?}");
        }
    }

    #[test]
    fn com_round_trips_and_defaults_to_none() {
        let c: RiderBConfig = serde_json::from_str(r#"{"com_from_peg": [0.05, -0.8]}"#).unwrap();
        assert_eq!(c.com_from_peg, Some([0.05, -0.8]));
        let d: RiderBConfig = serde_json::from_str("{}").unwrap();
        assert_eq!(d.com_from_peg, None);
        // unset, it is not written (configs stay as the user wrote them)
        assert!(!serde_json::to_string(&d).unwrap().contains("com"));
    }

    // Eq. 4.3.11 is the rider whose centre of mass is over the peg at handlebar height:
    // d = (0, h) gives exactly [0, m g, -m xdd, 0] (the leg share 1 - d_z/h is 0).
    #[test]
    fn com_over_the_peg_at_bar_height_is_eq_4_3_11() {
        let h = -0.84;
        let b = with_com([0.0, h]);
        for xdd in [-3.0, 0.0, 2.5] {
            let f = b.forces_with(xdd, h, false);
            assert_eq!(f.as_array(), b.forces_from(xdd, false).as_array());
        }
        assert_eq!(b.leg_share(h), (0.0, 0.0));
    }

    // The defining property, checked at random: the resultant is eq. 4.3.6 / 4.3.10's and the
    // moment of the peg and bar forces about the centre of mass G = P + d vanishes,
    // (P - G) x L + (H - G) x A = 0 with u x v = u_x v_z - u_z v_x, for a handlebar at any
    // offset from the peg (pitch included). Tolerance 1e-9 N m: a few roundings of ~1e3 N m
    // terms.
    proptest::proptest! {
        #[test]
        fn com_balance_zero_moment_about_g(
            dx in -0.3f64..0.3, dz in -1.2f64..-0.3, xdd in -8.0f64..8.0,
            hx in -0.2f64..0.6, hz in -1.0f64..-0.5,
        ) {
            let b = with_com([dx, dz]);
            let p = [-0.2, 0.14];
            let bar = [p[0] + hx, p[1] + hz];
            let g = [p[0] + dx, p[1] + dz];
            let f = b.forces_with(xdd, bar[1] - p[1], false);
            let (fx, fz) = f.total();
            proptest::prop_assert!((fx + 75.0 * xdd).abs() < 1e-9);
            proptest::prop_assert!((fz - 75.0 * 9.81).abs() < 1e-9);
            proptest::prop_assert_eq!(f.a_z, 0.0);
            let cross = |u: [f64; 2], v: [f64; 2]| u[0] * v[1] - u[1] * v[0];
            let m = cross([p[0] - g[0], p[1] - g[1]], [f.l_x, f.l_z])
                + cross([bar[0] - g[0], bar[1] - g[1]], [f.a_x, f.a_z]);
            proptest::prop_assert!(m.abs() < 1e-9, "moment about G {m}");
            // the trait path reads the same handlebar height from the chassis motion
            let motion = ChassisMotion::from_pitch(xdd, 0.0, 0.0, 0.0, p, bar);
            proptest::prop_assert_eq!(Rider::forces(&b, &[0.0; 4], &motion), f);
        }
    }

    // Worked numbers: G 0.74 m over the peg, handlebar 0.84 m over it, braking at 2 m/s^2:
    // the legs carry 1 - 0.74/0.84 = 11.9 % of the 150 N inertial force; a centre of mass
    // 5 cm ahead of the peg adds d_x m g / h = 0.05 * 735.75 / -0.84 = -43.8 N at the peg.
    #[test]
    fn com_balance_worked_example() {
        let f = with_com([0.0, -0.74]).forces_with(-2.0, -0.84, false);
        assert!((f.l_x - 150.0 * 0.1 / 0.84).abs() < 1e-12);
        assert!((f.a_x - 150.0 * 0.74 / 0.84).abs() < 1e-12);
        let g = with_com([0.05, -0.74]).forces_with(0.0, -0.84, false);
        assert!((g.l_x - 0.05 * 75.0 * 9.81 / -0.84).abs() < 1e-12);
        assert!((g.a_x + g.l_x).abs() < 1e-12);
        // airborne: nothing, whatever the centre of mass
        assert_eq!(
            with_com([0.05, -0.74]).forces_with(-2.0, -0.84, true),
            RiderForces::default()
        );
        // a handlebar level with the peg cannot balance a moment: eq. 4.3.11
        let b = with_com([0.05, -0.74]);
        assert_eq!(b.forces_with(-2.0, 0.0, false), b.forces_from(-2.0, false));
    }
}
