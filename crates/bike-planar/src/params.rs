//! Parameters of the planar motorcycle: the serde config [`BikeConfig`] (defaults = the
//! virtual experiment of thesis Table 3.2.2) and its checked form [`Bike`].
//!
//! Geometry follows the MBSymba frames of thesis App. B (erratum 10 of the thesis notes):
//! ground axes x forward, z downward; the rear contact point of the nominal (uncompressed,
//! level) configuration is the origin; the chassis centre of mass sits `b` ahead of it and
//! `h` above it; the rear axle is at $(-b, h - R_r)$ and the front axle at $(w - b, h - R_f)$
//! in the chassis frame; the swingarm pivot is `l_r` from the rear axle at the angle
//! $\alpha_{r0}$ above the chassis x axis.
//!
//! ```
//! use bike_planar::params::BikeConfig;
//! let bike = BikeConfig::default().check().unwrap();
//! assert_eq!(bike.config().wheelbase, 1.35); // Table 3.2.2
//! ```

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// The unchecked parameter set (mirrors a TOML table). Defaults: thesis Table 3.2.2
/// ("Motorcycle parameters of virtual experiment") unless stated otherwise per field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BikeConfig {
    /// Rear wheel mass $m_1$ \[kg\]. Table 3.2.2: 18.
    pub rear_wheel_mass: f64,
    /// Swingarm mass $m_2$ \[kg\]. Table 3.2.2 gives none and the App. B Maple code makes the
    /// swingarm massless (`make_BODY(T__2, 0, 0, I__2, 0)`): 0.
    pub swingarm_mass: f64,
    /// Chassis mass $m_3$ (frame, engine, tank) \[kg\]. Table 3.2.2: 81.
    pub chassis_mass: f64,
    /// Front wheel mass $m_4$ (wheel and unsprung fork) \[kg\]. Table 3.2.2: 12.
    pub front_wheel_mass: f64,
    /// Rider mass \[kg\] (not part of the bike's mass matrix; used by presets and the
    /// equilibrium checks). Table 3.2.2: 75.
    pub rider_mass: f64,
    /// Rear wheel spin inertia $I_1$ \[kg m^2\]. Table 3.2.2: 0.7.
    pub rear_wheel_inertia: f64,
    /// Swingarm pitch inertia about its centre of mass $I_2$ \[kg m^2\]. Table 3.2.2: 0.8.
    pub swingarm_inertia: f64,
    /// Chassis pitch inertia about its centre of mass $I_3$ \[kg m^2\]. Table 3.2.2: 21.
    pub chassis_inertia: f64,
    /// Front wheel spin inertia $I_4$ \[kg m^2\]. Table 3.2.2: 0.5.
    pub front_wheel_inertia: f64,
    /// Wheelbase $w$ \[m\]. Table 3.2.2: 1.35.
    pub wheelbase: f64,
    /// Height of the chassis centre of mass above ground $h$ \[m\]. Table 3.2.2: 0.59.
    pub com_height: f64,
    /// Horizontal distance of the chassis centre of mass ahead of the rear axle $b$ \[m\].
    /// Table 3.2.2: 0.77.
    pub com_from_rear: f64,
    /// Rear wheel radius $R_r$ \[m\]. Table 3.2.2: 0.30.
    pub rear_radius: f64,
    /// Front wheel radius $R_f$ \[m\]. Table 3.2.2: 0.30.
    pub front_radius: f64,
    /// Swingarm length, rear axle to pivot $l_r$ \[m\]. Table 3.2.2: 0.59.
    pub swingarm_length: f64,
    /// Swingarm centre of mass from the pivot $l_s$ \[m\]. Table 3.2.2: 0.28.
    pub swingarm_com: f64,
    /// Swingarm angle of the nominal configuration $\alpha_{r0}$ (pivot above the axle) \[rad\].
    /// Table 3.2.2: 0.25.
    pub swingarm_angle0: f64,
    /// Caster angle $\epsilon$ \[rad\]. Table 3.2.2: 0.40.
    pub caster: f64,
    /// Foot-peg in the chassis frame $(x_{3p}, z_{3p})$ from the chassis centre of mass
    /// \[m\] (x forward, z down). Table 3.2.2: (-0.2, 0.14).
    pub footpeg: [f64; 2],
    /// Handlebar in the chassis frame $(x_{3h}, z_{3h})$ \[m\]. Table 3.2.2: (0.10, -0.70).
    pub handlebar: [f64; 2],
    /// Linear front suspension stiffness \[N/m\]. Table 3.2.2: 9800.
    pub fork_stiffness: f64,
    /// Linear front suspension damping \[N s/m\]. Table 3.2.2: 533.
    pub fork_damping: f64,
    /// Rear suspension torsional stiffness about the pivot \[N m/rad\]. Table 3.2.2: 4836
    /// (printed "N/rad").
    pub rear_torsional_stiffness: f64,
    /// Rear suspension torsional damping \[N m s/rad\]. Table 3.2.2: 236 (printed "Ns/rad").
    pub rear_torsional_damping: f64,
    /// Gravitational acceleration \[m/s^2\] (9.81, the value used throughout the thesis).
    pub gravity: f64,
}

impl Default for BikeConfig {
    fn default() -> Self {
        Self {
            rear_wheel_mass: 18.0,
            swingarm_mass: 0.0,
            chassis_mass: 81.0,
            front_wheel_mass: 12.0,
            rider_mass: 75.0,
            rear_wheel_inertia: 0.7,
            swingarm_inertia: 0.8,
            chassis_inertia: 21.0,
            front_wheel_inertia: 0.5,
            wheelbase: 1.35,
            com_height: 0.59,
            com_from_rear: 0.77,
            rear_radius: 0.30,
            front_radius: 0.30,
            swingarm_length: 0.59,
            swingarm_com: 0.28,
            swingarm_angle0: 0.25,
            caster: 0.40,
            footpeg: [-0.2, 0.14],
            handlebar: [0.10, -0.70],
            fork_stiffness: 9800.0,
            fork_damping: 533.0,
            rear_torsional_stiffness: 4836.0,
            rear_torsional_damping: 236.0,
            gravity: 9.81,
        }
    }
}

/// `Err` naming `name` unless `value` is finite and > 0 (the rule of every config check).
pub(crate) fn positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::Parameter {
            name,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// `Err` naming `name` unless `value` is finite and >= 0.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::Parameter {
            name,
            value,
            reason: "must be finite and >= 0",
        })
    }
}

fn finite(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::Parameter {
            name,
            value,
            reason: "must be finite",
        })
    }
}

impl BikeConfig {
    /// The virtual-experiment preset of thesis Table 3.2.2 (same as `default()`).
    pub fn virtual_experiment() -> Self {
        Self::default()
    }

    /// Validates the parameters and returns the checked [`Bike`].
    ///
    /// Rules: masses of the chassis and both wheels > 0, swingarm and rider masses >= 0;
    /// inertias >= 0 with the chassis inertia > 0; lengths and radii > 0; the centre of
    /// mass lies between the axles ($0 < b < w$); $l_s \le l_r$; angles finite with
    /// $|\epsilon| < \pi/2$; stiffness and damping >= 0; gravity > 0; every value finite.
    pub fn check(&self) -> Result<Bike> {
        positive("rear_wheel_mass", self.rear_wheel_mass)?;
        non_negative("swingarm_mass", self.swingarm_mass)?;
        positive("chassis_mass", self.chassis_mass)?;
        positive("front_wheel_mass", self.front_wheel_mass)?;
        non_negative("rider_mass", self.rider_mass)?;
        non_negative("rear_wheel_inertia", self.rear_wheel_inertia)?;
        non_negative("swingarm_inertia", self.swingarm_inertia)?;
        positive("chassis_inertia", self.chassis_inertia)?;
        non_negative("front_wheel_inertia", self.front_wheel_inertia)?;
        positive("wheelbase", self.wheelbase)?;
        positive("com_height", self.com_height)?;
        positive("com_from_rear", self.com_from_rear)?;
        if self.com_from_rear >= self.wheelbase {
            return Err(Error::Parameter {
                name: "com_from_rear",
                value: self.com_from_rear,
                reason: "must be < wheelbase (centre of mass between the axles)",
            });
        }
        positive("rear_radius", self.rear_radius)?;
        positive("front_radius", self.front_radius)?;
        positive("swingarm_length", self.swingarm_length)?;
        non_negative("swingarm_com", self.swingarm_com)?;
        if self.swingarm_com > self.swingarm_length {
            return Err(Error::Parameter {
                name: "swingarm_com",
                value: self.swingarm_com,
                reason: "must be <= swingarm_length",
            });
        }
        finite("swingarm_angle0", self.swingarm_angle0)?;
        finite("caster", self.caster)?;
        if self.caster.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(Error::Parameter {
                name: "caster",
                value: self.caster,
                reason: "must satisfy |caster| < pi/2",
            });
        }
        finite("footpeg[0]", self.footpeg[0])?;
        finite("footpeg[1]", self.footpeg[1])?;
        finite("handlebar[0]", self.handlebar[0])?;
        finite("handlebar[1]", self.handlebar[1])?;
        non_negative("fork_stiffness", self.fork_stiffness)?;
        non_negative("fork_damping", self.fork_damping)?;
        non_negative("rear_torsional_stiffness", self.rear_torsional_stiffness)?;
        non_negative("rear_torsional_damping", self.rear_torsional_damping)?;
        positive("gravity", self.gravity)?;
        Ok(Bike::from_checked(self.clone()))
    }
}

/// A checked parameter set with the derived constants of the kinematics. Build it with
/// [`BikeConfig::check`].
#[derive(Debug, Clone, PartialEq)]
pub struct Bike {
    pub(crate) c: BikeConfig,
    /// Swingarm pivot in the chassis frame \[m\].
    pub(crate) pivot: [f64; 2],
    /// Front axle of the uncompressed fork in the chassis frame \[m\].
    pub(crate) front_axle0: [f64; 2],
    /// Fork axis unit vector (compression direction is minus this) in the chassis frame.
    pub(crate) fork_axis: [f64; 2],
}

impl Bike {
    fn from_checked(c: BikeConfig) -> Self {
        let (s0, c0) = c.swingarm_angle0.sin_cos();
        let pivot = [
            -c.com_from_rear + c.swingarm_length * c0,
            c.com_height - c.rear_radius - c.swingarm_length * s0,
        ];
        let front_axle0 = [c.wheelbase - c.com_from_rear, c.com_height - c.front_radius];
        let (se, ce) = c.caster.sin_cos();
        Self {
            c,
            pivot,
            front_axle0,
            fork_axis: [se, ce],
        }
    }

    /// The parameters this bike was built from.
    pub fn config(&self) -> &BikeConfig {
        &self.c
    }

    /// $(\sin\epsilon, \cos\epsilon)$ of the caster angle: the fork axis (axle towards the
    /// steering head) in the chassis frame.
    pub fn caster_sin_cos(&self) -> (f64, f64) {
        (self.fork_axis[0], self.fork_axis[1])
    }

    /// Total mass of the four bodies (rider excluded) \[kg\].
    pub fn mass(&self) -> f64 {
        self.c.rear_wheel_mass
            + self.c.swingarm_mass
            + self.c.chassis_mass
            + self.c.front_wheel_mass
    }

    /// Swingarm pivot in the chassis frame, from the chassis centre of mass \[m\].
    pub fn pivot(&self) -> [f64; 2] {
        self.pivot
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_table_3_2_2_and_checks() {
        let b = BikeConfig::default().check().unwrap();
        // thesis Table 3.2.2: 81 + 18 + 12 kg
        assert_eq!(b.mass(), 111.0);
    }

    #[test]
    fn each_rule_rejects() {
        type Edit = fn(&mut BikeConfig);
        let cases: [(&str, Edit); 12] = [
            ("chassis_mass", |c| c.chassis_mass = 0.0),
            ("rear_wheel_mass", |c| c.rear_wheel_mass = f64::NAN),
            ("swingarm_mass", |c| c.swingarm_mass = -1.0),
            ("chassis_inertia", |c| c.chassis_inertia = 0.0),
            ("front_wheel_inertia", |c| c.front_wheel_inertia = -0.1),
            ("com_from_rear", |c| c.com_from_rear = 1.4),
            ("swingarm_com", |c| c.swingarm_com = 0.7),
            ("caster", |c| c.caster = 1.6),
            ("footpeg[1]", |c| c.footpeg[1] = f64::INFINITY),
            ("fork_damping", |c| c.fork_damping = -1.0),
            ("gravity", |c| c.gravity = 0.0),
            ("wheelbase", |c| c.wheelbase = -1.0),
        ];
        for (name, edit) in cases {
            let mut c = BikeConfig::default();
            edit(&mut c);
            match c.check() {
                Err(Error::Parameter { name: n, .. }) => assert_eq!(n, name),
                other => panic!("{name}: expected a parameter error, got {other:?}"),
            }
        }
    }

    #[test]
    fn unknown_keys_are_rejected() {
        let s = r#"{"wheelbase": 1.4, "wheel_base": 1.4}"#;
        assert!(serde_json::from_str::<BikeConfig>(s).is_err());
        let c: BikeConfig = serde_json::from_str(r#"{"wheelbase": 1.4}"#).unwrap();
        assert_eq!(c.wheelbase, 1.4);
        assert_eq!(c.chassis_mass, 81.0);
    }
}
