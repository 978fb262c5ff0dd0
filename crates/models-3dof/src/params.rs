//! Parameters of the 3-DOF model: the serde config mirroring the TOML (Table A.3.1 defaults)
//! and the checked parameter type the model takes.

use serde::{Deserialize, Serialize};

use crate::Error;

/// Standard gravity [m/s^2].
pub const G: f64 = 9.81;

/// The 3-DOF model's settings as written in a config (thesis Table A.3.1 by default).
///
/// Displacements are positive downward; compressions positive (thesis 2.2.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ThreeDofConfig {
    /// Rider mass on the front end, m_r \[kg\].
    pub m_r: f64,
    /// Chassis mass on the front end, m_c \[kg\].
    pub m_c: f64,
    /// Wheel (unsprung) mass, m_w \[kg\].
    pub m_w: f64,
    /// Rider stiffness, k_r [N/m].
    pub k_r: f64,
    /// Suspension stiffness, k_s [N/m].
    pub k_s: f64,
    /// Tyre stiffness, k_t [N/m].
    pub k_t: f64,
    /// Rider damping, c_r [Ns/m].
    pub c_r: f64,
    /// Suspension damping, c_s [Ns/m]. Ignored when `damping_ratio` is given.
    pub c_s: f64,
    /// Tyre damping, c_t [Ns/m].
    pub c_t: f64,
    /// Suspension damping ratio zeta of eq. 2.2.16 [-]; when set, c_s = 2 zeta sqrt(k_s (m_c + m_r)).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<f64>,
    /// Bottoming and top-out stiffness factor n (n^b = n^e = n, App. A.3) [-].
    pub n: f64,
    /// Maximum rider compression z_rM \[m\].
    pub z_rm: f64,
    /// Maximum suspension compression (stroke) z_sM \[m\].
    pub z_sm: f64,
    /// Maximum tyre compression z_tM \[m\].
    pub z_tm: f64,
    /// Saturation width y_0 \[m\] (App. A.1; 98 % of the switch within 10 y_0).
    pub y0: f64,
    /// Gravity [m/s^2].
    pub g: f64,
    /// Rider rigidly attached to the chassis (the thesis' sensitivity check): one body of
    /// mass m_r + m_c, no rider spring.
    pub rigid_rider: bool,
}

impl Default for ThreeDofConfig {
    /// Thesis Table A.3.1 (KTM SX-450 2017 front end).
    fn default() -> Self {
        Self {
            m_r: 24.0,
            m_c: 57.0,
            m_w: 12.0,
            k_r: 26464.0,
            k_s: 15961.0,
            k_t: 150000.0,
            c_r: 483.0,
            c_s: 966.0,
            c_t: 100.0,
            damping_ratio: None,
            n: 50.0,
            z_rm: 0.3,
            z_sm: 0.3,
            z_tm: 0.1,
            y0: 1e-4,
            g: G,
            rigid_rider: false,
        }
    }
}

/// Checked parameters of the 3-DOF model. Build with [`ThreeDofConfig::check`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThreeDofParams {
    /// Rider mass \[kg\].
    pub m_r: f64,
    /// Chassis mass \[kg\].
    pub m_c: f64,
    /// Wheel mass \[kg\].
    pub m_w: f64,
    /// Rider stiffness [N/m].
    pub k_r: f64,
    /// Suspension stiffness [N/m].
    pub k_s: f64,
    /// Tyre stiffness [N/m].
    pub k_t: f64,
    /// Rider damping [Ns/m].
    pub c_r: f64,
    /// Suspension damping [Ns/m].
    pub c_s: f64,
    /// Tyre damping [Ns/m].
    pub c_t: f64,
    /// Bottoming / top-out factor [-].
    pub n: f64,
    /// Maximum rider compression \[m\].
    pub z_rm: f64,
    /// Maximum suspension compression \[m\].
    pub z_sm: f64,
    /// Maximum tyre compression \[m\].
    pub z_tm: f64,
    /// Saturation width \[m\].
    pub y0: f64,
    /// Gravity [m/s^2].
    pub g: f64,
    /// Rider rigidly attached to the chassis.
    pub rigid_rider: bool,
}

impl ThreeDofConfig {
    /// Validates the settings: masses, stiffnesses, strokes and y0 > 0, dampings and n >= 0,
    /// all finite; a damping ratio, when given, finite and >= 0.
    pub fn check(&self) -> Result<ThreeDofParams, Error> {
        let positive = [
            ("m_r", self.m_r),
            ("m_c", self.m_c),
            ("m_w", self.m_w),
            ("k_r", self.k_r),
            ("k_s", self.k_s),
            ("k_t", self.k_t),
            ("z_rm", self.z_rm),
            ("z_sm", self.z_sm),
            ("z_tm", self.z_tm),
            ("y0", self.y0),
            ("g", self.g),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::Parameter {
                    name,
                    value: v,
                    reason: "must be finite and > 0",
                });
            }
        }
        let non_negative = [
            ("c_r", self.c_r),
            ("c_s", self.c_s),
            ("c_t", self.c_t),
            ("n", self.n),
        ];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::Parameter {
                    name,
                    value: v,
                    reason: "must be finite and >= 0",
                });
            }
        }
        let c_s = match self.damping_ratio {
            Some(z) if !(z.is_finite() && z >= 0.0) => {
                return Err(Error::Parameter {
                    name: "damping_ratio",
                    value: z,
                    reason: "must be finite and >= 0",
                });
            }
            Some(z) => z * critical_damping(self.k_s, self.m_c + self.m_r),
            None => self.c_s,
        };
        Ok(ThreeDofParams {
            m_r: self.m_r,
            m_c: self.m_c,
            m_w: self.m_w,
            k_r: self.k_r,
            k_s: self.k_s,
            k_t: self.k_t,
            c_r: self.c_r,
            c_s,
            c_t: self.c_t,
            n: self.n,
            z_rm: self.z_rm,
            z_sm: self.z_sm,
            z_tm: self.z_tm,
            y0: self.y0,
            g: self.g,
            rigid_rider: self.rigid_rider,
        })
    }
}

/// Critical damping 2 sqrt(k m) [Ns/m] of a single mass m \[kg\] on a spring k [N/m]: the
/// denominator of eq. 2.2.16 with m = m_c + m_r.
pub fn critical_damping(k: f64, m: f64) -> f64 {
    2.0 * (k * m).sqrt()
}

impl ThreeDofParams {
    /// The suspension damping ratio of eq. 2.2.16, zeta = c_s / (2 sqrt(k_s (m_c + m_r))).
    pub fn damping_ratio(&self) -> f64 {
        self.c_s / critical_damping(self.k_s, self.m_c + self.m_r)
    }

    /// The same parameters with suspension damping set from a damping ratio (eq. 2.2.16).
    pub fn with_damping_ratio(mut self, zeta: f64) -> Self {
        self.c_s = zeta * critical_damping(self.k_s, self.m_c + self.m_r);
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Thesis 2.2.3: "with the typical parameters ... the damping ratio is 0.42" (Table A.3.1).
    #[test]
    fn table_a31_gives_zeta_042() {
        let p = ThreeDofConfig::default().check().unwrap();
        let z = p.damping_ratio();
        assert!((z - 0.42).abs() < 0.005, "zeta = {z}");
    }

    #[test]
    fn damping_ratio_overrides_c_s() {
        let c = ThreeDofConfig {
            damping_ratio: Some(0.2),
            ..Default::default()
        };
        let p = c.check().unwrap();
        assert!((p.damping_ratio() - 0.2).abs() < 1e-12);
    }

    #[test]
    fn each_rule_rejects() {
        let bad = |f: fn(&mut ThreeDofConfig)| {
            let mut c = ThreeDofConfig::default();
            f(&mut c);
            c.check().unwrap_err().to_string()
        };
        assert!(bad(|c| c.m_c = 0.0).contains("m_c"));
        assert!(bad(|c| c.k_t = f64::NAN).contains("k_t"));
        assert!(bad(|c| c.c_s = -1.0).contains("c_s"));
        assert!(bad(|c| c.y0 = -1e-4).contains("y0"));
        assert!(bad(|c| c.z_sm = 0.0).contains("z_sm"));
        assert!(bad(|c| c.damping_ratio = Some(-0.1)).contains("damping_ratio"));
        assert!(bad(|c| c.n = f64::INFINITY).contains("n"));
    }
}
