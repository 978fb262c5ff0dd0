//! Suspension elements: spring curves, the continuous quadri-linear damper and the rear
//! linkage (thesis 5.2.2 and 3.3).
//!
//! Sign convention: compression $z > 0$ and compression velocity $v > 0$; a force is
//! positive when it resists compression (pushes the wheel away from the chassis).
//!
//! - **Spring** ([`Spring`]): a curve times a gain $k$ (eq. 5.2.2, $f_e = k f(z)$), where the
//!   curve is either the eq. 5.2.1 form (linear spring plus a power-law gas/bump-stop end,
//!   after reference 25 of the thesis)
//!   $$ f(z) = k_s z + (F_M - k_s z_M)\\,\max\\!\Big(0, \frac{z - z_i}{z_M - z_i}\Big)^{n} $$
//!   or a measured table ([`core_math::linalg::Lookup1d`]); below full extension ($z < 0$) a
//!   top-out spring $k_{top} z$ acts instead.
//! - **Damper** ([`QuadriLinearDamper`]): the quadri-linear curve of eq. 5.2.3-5.2.4 made
//!   continuous (thesis-notes erratum 8): slope $C_{lo}$ up to the knee, $C_{hi}$ beyond, on
//!   each side, e.g. in compression $f = C_1 v$ for $0 < v \le v_1$ and
//!   $f = C_1 v_1 + C_2 (v - v_1)$ beyond.
//! - **Linkage** ([`Linkage`]): shock compression as a polynomial of the swingarm angle,
//!   $s(\alpha_r)$ (eq. 3.3.3 inverted, fitted by [`core_math::linalg::polyfit()`]); the rear
//!   suspension torque about the pivot follows by virtual work,
//!   $T_r = F_{shock}(s, \dot s)\\, s'(\alpha_r)$ with $\dot s = s'(\alpha_r)\dot\alpha_r$.
//!
//! - **Extras** ([`ElementExtras`], issue 19 item 5; thesis 6.2's future work), each off
//!   by default and, when off, not evaluated at all (results bit for bit as without):
//!   - smooth Coulomb friction ([`Friction`]) $F = F_c \tanh(v / v_\varepsilon)$ added to
//!     the damper force;
//!   - position-dependent damping ([`PositionDamping`]): the damper force times
//!     $m(z) = \max\big(0, 1 + d\,(2\,\mathrm{clamp}(z / z_M, 0, 1) - 1)\big)$, softer in
//!     the first half of the stroke and harder in the second for $d > 0$ (a bottom-out
//!     cone / position-sensitive valving), $m \equiv 1$ for $d = 0$;
//!   - a parallel inerter (Smith 2002, *Synthesis of mechanical networks: the inerter*,
//!     IEEE TAC 47(10)) of inertance $b$ \[kg\]: $F = b\,(\ddot x_1 - \ddot x_2)$ along the
//!     element, here $F = b\,\ddot z$ on the fork and $F = b\,\ddot s$ on the shock. It
//!     stores the kinetic energy $\tfrac12 b \dot z^2$, so in the forward model it adds
//!     to the mass matrix (`crate::forward`): $M_{z_f z_f} \mathrel{+}= b_f$ and, through
//!     the linkage $s(\alpha_r)$, $M_{\alpha_r\alpha_r} \mathrel{+}= b_r s'^2$ with the
//!     velocity term $b_r s' s'' \dot\alpha_r^2$ (Lagrange's equation of
//!     $T = \tfrac12 b_r (s'\dot\alpha_r)^2$).
//!
//! ```
//! use bike_planar::suspension::QuadriLinearDamper;
//! let d = QuadriLinearDamper::thesis_front().check().unwrap();
//! // continuous at the compression knee v1 = 0.5 m/s: C1 v1 = 1460 * 0.5
//! assert!((d.force(0.5) - 730.0).abs() < 1e-9);
//! assert!((d.force(0.6) - (730.0 + 808.0 * 0.1)).abs() < 1e-9);
//! ```

use core_math::linalg::{Extrapolation, Lookup1d, Polynomial, polyfit};
use serde::{Deserialize, Serialize};

use crate::{Error, Result};

fn param(name: &'static str, value: f64, ok: bool, reason: &'static str) -> Result<()> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(Error::Parameter {
            name,
            value,
            reason,
        })
    }
}

/// The elastic curve of a spring.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum SpringCurve {
    /// Thesis eq. 5.2.1: linear spring plus a power-law end.
    Progressive {
        /// Linear rate $k_s$ \[N/m\].
        rate: f64,
        /// Force at full stroke $F_M$ \[N\] (must be >= rate * stroke).
        max_force: f64,
        /// Full stroke $z_M$ \[m\].
        stroke: f64,
        /// Compression at which the progressive end starts $z_i$ \[m\], $0 \le z_i < z_M$.
        progressive_start: f64,
        /// Exponent $n \ge 1$ of the power-law end.
        exponent: f64,
    },
    /// A measured force-compression table (compression \[m\] -> force \[N\]); its
    /// extrapolation must not be `error` (the model evaluates it everywhere).
    Table(Lookup1d),
}

/// A spring: curve times gain, with a top-out spring below full extension.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spring {
    /// The elastic curve $f(z)$.
    pub curve: SpringCurve,
    /// Gain $k$ on the curve (eq. 5.2.2), dimensionless; 1 reproduces the curve.
    pub gain: f64,
    /// Top-out stiffness for $z < 0$ \[N/m\] (0 disables it).
    pub top_out_rate: f64,
}

impl Spring {
    /// A linear spring of rate `rate` \[N/m\] (eq. 5.2.1 with the progressive end at full
    /// force, $F_M = k_s z_M$), no top-out.
    pub fn linear(rate: f64) -> Self {
        Self {
            curve: SpringCurve::Progressive {
                rate,
                max_force: rate,
                stroke: 1.0,
                progressive_start: 0.0,
                exponent: 1.0,
            },
            gain: 1.0,
            top_out_rate: 0.0,
        }
    }

    /// Validates the spring (rules in the field docs; the gain must be >= 0).
    pub fn check(self) -> Result<Self> {
        param(
            "spring.gain",
            self.gain,
            self.gain >= 0.0,
            "must be finite and >= 0",
        )?;
        param(
            "spring.top_out_rate",
            self.top_out_rate,
            self.top_out_rate >= 0.0,
            "must be finite and >= 0",
        )?;
        match &self.curve {
            SpringCurve::Progressive {
                rate,
                max_force,
                stroke,
                progressive_start,
                exponent,
            } => {
                param(
                    "spring.rate",
                    *rate,
                    *rate >= 0.0,
                    "must be finite and >= 0",
                )?;
                param(
                    "spring.stroke",
                    *stroke,
                    *stroke > 0.0,
                    "must be finite and > 0",
                )?;
                param(
                    "spring.progressive_start",
                    *progressive_start,
                    *progressive_start >= 0.0 && *progressive_start < *stroke,
                    "must satisfy 0 <= z_i < stroke",
                )?;
                param(
                    "spring.max_force",
                    *max_force,
                    *max_force >= rate * stroke,
                    "must be >= rate * stroke",
                )?;
                param(
                    "spring.exponent",
                    *exponent,
                    *exponent >= 1.0,
                    "must be >= 1",
                )?;
            }
            SpringCurve::Table(t) => {
                if t.extrapolation() == Extrapolation::Error {
                    return Err(Error::Parameter {
                        name: "spring.curve.extrapolation",
                        value: f64::NAN,
                        reason: "a spring table must extrapolate (clamp, linear or constant)",
                    });
                }
            }
        }
        Ok(self)
    }

    /// Spring force at compression `z` \[m\] -> \[N\].
    pub fn force(&self, z: f64) -> f64 {
        if z < 0.0 {
            return self.top_out_rate * z;
        }
        let f = match &self.curve {
            SpringCurve::Progressive {
                rate,
                max_force,
                stroke,
                progressive_start,
                exponent,
            } => {
                let t = ((z - progressive_start) / (stroke - progressive_start)).max(0.0);
                let end = max_force - rate * stroke;
                // skip the power where it is 0 or exact (linear springs, before z_i)
                let p = if end == 0.0 || t == 0.0 {
                    0.0
                } else if *exponent == 1.0 {
                    t
                } else {
                    t.powf(*exponent)
                };
                rate * z + end * p
            }
            SpringCurve::Table(t) => t.eval(z).unwrap_or(f64::NAN),
        };
        self.gain * f
    }

    /// Elastic energy stored from 0 to `z` \[J\] by Simpson's rule on 64 panels (exact for
    /// the linear part; used by energy checks).
    pub fn energy(&self, z: f64) -> f64 {
        let n = 64;
        let h = z / n as f64;
        let mut s = self.force(0.0) + self.force(z);
        for i in 1..n {
            let w = if i % 2 == 1 { 4.0 } else { 2.0 };
            s += w * self.force(i as f64 * h);
        }
        s * h / 3.0
    }
}

/// The quadri-linear damper of thesis 5.2.2, continuous (erratum 8).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuadriLinearDamper {
    /// Low-speed compression slope ($C_1$ front, $C_5$ rear) \[N s/m\].
    pub compression_low: f64,
    /// High-speed compression slope ($C_2$, $C_6$) \[N s/m\].
    pub compression_high: f64,
    /// Rebound low-speed slope ($C_3$, $C_7$) \[N s/m\].
    pub rebound_low: f64,
    /// Rebound high-speed slope ($C_4$, $C_8$) \[N s/m\].
    pub rebound_high: f64,
    /// Compression knee velocity ($v_1$, $v_3$) \[m/s\], > 0.
    pub compression_knee: f64,
    /// Rebound knee velocity ($v_2$, $v_4$) \[m/s\], < 0.
    pub rebound_knee: f64,
    /// Gain on the whole curve (the optimisation's damping gain), dimensionless.
    pub gain: f64,
}

impl QuadriLinearDamper {
    /// Front reference damper of thesis Fig. 5.2.7: $C_{1..4}$ = 1460, 808, 1155, 693 N s/m,
    /// $v_1 = 0.5$, $v_2 = -0.1$ m/s (thesis-notes, known answers).
    pub fn thesis_front() -> Self {
        Self {
            compression_low: 1460.0,
            compression_high: 808.0,
            rebound_low: 1155.0,
            rebound_high: 693.0,
            compression_knee: 0.5,
            rebound_knee: -0.1,
            gain: 1.0,
        }
    }

    /// Rear reference damper of thesis Fig. 5.2.7: $C_{5..8}$ = 6393, 2677, 8388, 3866 N s/m,
    /// $v_3 = 0.6$, $v_4 = -1.3$ m/s (shock velocity).
    pub fn thesis_rear() -> Self {
        Self {
            compression_low: 6393.0,
            compression_high: 2677.0,
            rebound_low: 8388.0,
            rebound_high: 3866.0,
            compression_knee: 0.6,
            rebound_knee: -1.3,
            gain: 1.0,
        }
    }

    /// A linear damper of coefficient `c` \[N s/m\].
    pub fn linear(c: f64) -> Self {
        Self {
            compression_low: c,
            compression_high: c,
            rebound_low: c,
            rebound_high: c,
            compression_knee: 1.0,
            rebound_knee: -1.0,
            gain: 1.0,
        }
    }

    /// Validates: slopes and gain finite and >= 0, compression knee > 0, rebound knee < 0.
    pub fn check(self) -> Result<Self> {
        for (n, v) in [
            ("damper.compression_low", self.compression_low),
            ("damper.compression_high", self.compression_high),
            ("damper.rebound_low", self.rebound_low),
            ("damper.rebound_high", self.rebound_high),
            ("damper.gain", self.gain),
        ] {
            param(n, v, v >= 0.0, "must be finite and >= 0")?;
        }
        param(
            "damper.compression_knee",
            self.compression_knee,
            self.compression_knee > 0.0,
            "must be finite and > 0",
        )?;
        param(
            "damper.rebound_knee",
            self.rebound_knee,
            self.rebound_knee < 0.0,
            "must be finite and < 0",
        )?;
        Ok(self)
    }

    /// Damping force at compression velocity `v` \[m/s\] -> \[N\] (continuous, odd-signed:
    /// resists the motion).
    pub fn force(&self, v: f64) -> f64 {
        let f = if v >= 0.0 {
            if v <= self.compression_knee {
                self.compression_low * v
            } else {
                self.compression_low * self.compression_knee
                    + self.compression_high * (v - self.compression_knee)
            }
        } else if v > self.rebound_knee {
            self.rebound_low * v
        } else {
            self.rebound_low * self.rebound_knee + self.rebound_high * (v - self.rebound_knee)
        };
        self.gain * f
    }
}

/// Smooth Coulomb friction of a suspension element (seals and bushings; thesis 6.2):
/// $F = F_c \tanh(v / v_\varepsilon)$, resisting compression velocity $v$.
///
/// The thesis gives no friction values. The defaults of the study (`suspension-design`'s
/// `space`) are stated there as assumptions; this type takes any $F_c \ge 0$,
/// $v_\varepsilon > 0$.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Friction {
    /// Coulomb force $F_c$ \[N\] (the level reached for $|v| \gg v_\varepsilon$), >= 0.
    pub force: f64,
    /// Smoothing velocity $v_\varepsilon$ \[m/s\] (76 % of $F_c$ at $v_\varepsilon$), > 0.
    pub velocity_scale: f64,
}

impl Friction {
    /// Validates: force finite and >= 0, velocity scale finite and > 0.
    pub fn check(self) -> Result<Self> {
        param(
            "friction.force",
            self.force,
            self.force >= 0.0,
            "must be finite and >= 0",
        )?;
        param(
            "friction.velocity_scale",
            self.velocity_scale,
            self.velocity_scale > 0.0,
            "must be finite and > 0",
        )?;
        Ok(self)
    }

    /// Friction force at compression velocity `v` \[m/s\] -> \[N\].
    #[inline]
    pub fn force(&self, v: f64) -> f64 {
        self.force * (v / self.velocity_scale).tanh()
    }
}

/// Position-dependent damping: the damper force times
/// $m(z) = \max(0, 1 + d\,(2\,\mathrm{clamp}(z/z_M, 0, 1) - 1))$ (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PositionDamping {
    /// Slope $d$ \[-\]: the factor is $1 - d$ at full extension and $1 + d$ at full stroke.
    pub slope: f64,
    /// Stroke $z_M$ \[m\] of the element (fork or shock), > 0.
    pub stroke: f64,
}

impl PositionDamping {
    /// Validates: slope finite, stroke finite and > 0.
    pub fn check(self) -> Result<Self> {
        param("position_damping.slope", self.slope, true, "must be finite")?;
        param(
            "position_damping.stroke",
            self.stroke,
            self.stroke > 0.0,
            "must be finite and > 0",
        )?;
        Ok(self)
    }

    /// The factor $m(z)$ at compression `z` \[m\].
    #[inline]
    pub fn factor(&self, z: f64) -> f64 {
        (1.0 + self.slope * (2.0 * (z / self.stroke).clamp(0.0, 1.0) - 1.0)).max(0.0)
    }
}

/// The optional elements of one suspension end beyond its spring and damper (module docs);
/// `Default` is all off.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ElementExtras {
    /// Coulomb friction (none by default).
    pub friction: Option<Friction>,
    /// Position-dependent damping (none by default).
    pub position_damping: Option<PositionDamping>,
    /// Inertance $b$ of a parallel inerter \[kg\] (0: none). On the rear it acts on the
    /// shock, in shock coordinates.
    pub inerter: f64,
}

impl ElementExtras {
    /// True when every option is off (the element is its spring and damper).
    pub fn is_off(&self) -> bool {
        self.friction.is_none() && self.position_damping.is_none() && self.inerter == 0.0
    }

    /// Validates each option; the inertance must be finite and >= 0.
    pub fn check(self) -> Result<Self> {
        if let Some(f) = self.friction {
            f.check()?;
        }
        if let Some(p) = self.position_damping {
            p.check()?;
        }
        param(
            "inerter",
            self.inerter,
            self.inerter >= 0.0,
            "must be finite and >= 0",
        )?;
        Ok(self)
    }

    /// The damping force of the element with these extras, from the damper's own force
    /// `damper_force` \[N\] at compression `z` \[m\] and compression velocity `v` \[m/s\]:
    /// $m(z) f_d + F_c\tanh(v/v_\varepsilon)$; with every option off `damper_force`
    /// itself (no operation on it). The inerter is not a force of the state: it enters
    /// the mass matrix (module docs).
    #[inline]
    pub fn damping_force(&self, damper_force: f64, z: f64, v: f64) -> f64 {
        let mut f = damper_force;
        if let Some(p) = &self.position_damping {
            f *= p.factor(z);
        }
        if let Some(fr) = &self.friction {
            f += fr.force(v);
        }
        f
    }
}

/// Rear linkage: shock compression $s(\alpha_r)$ \[m\] as a polynomial of the swingarm
/// compression angle \[rad\].
#[derive(Debug, Clone, PartialEq)]
pub struct Linkage {
    shock: Polynomial,
}

impl Linkage {
    /// From a polynomial $s(\alpha_r)$.
    pub fn new(shock: Polynomial) -> Self {
        Self { shock }
    }

    /// Least-squares fit of degree `degree` to measured pairs (swingarm angle \[rad\],
    /// shock compression \[m\]). Errors: those of [`polyfit()`].
    pub fn fit(alpha: &[f64], shock: &[f64], degree: usize) -> Result<(Self, f64)> {
        let fit = polyfit(alpha, shock, degree)?;
        Ok((Self::new(fit.polynomial), fit.max_abs_residual))
    }

    /// $[s, s', s'']$ at $\alpha_r$ \[m, m/rad, m/rad^2\].
    pub fn shock(&self, alpha_r: f64) -> [f64; 3] {
        self.shock.eval_derivatives::<3>(alpha_r)
    }

    /// Rear suspension torque about the pivot \[N m\] from the shock force law
    /// `shock_force(s, s_dot)` \[N\], at $(\alpha_r, \dot\alpha_r)$ (virtual work).
    pub fn torque(
        &self,
        alpha_r: f64,
        alpha_r_dot: f64,
        shock_force: impl Fn(f64, f64) -> f64,
    ) -> f64 {
        let [s, ds, _] = self.shock(alpha_r);
        shock_force(s, ds * alpha_r_dot) * ds
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn progressive_spring_reproduces_fig_5_2_5() {
        // Fig. 5.2.5: k = 1 kN/m, F_M = 0.5 kN, z_M = 0.3 m, z_i = 0.2 m: linear up to z_i,
        // F_M at full stroke for every exponent.
        for n in [1.0, 3.0] {
            let s = Spring {
                curve: SpringCurve::Progressive {
                    rate: 1000.0,
                    max_force: 500.0,
                    stroke: 0.3,
                    progressive_start: 0.2,
                    exponent: n,
                },
                gain: 1.0,
                top_out_rate: 0.0,
            }
            .check()
            .unwrap();
            assert!((s.force(0.1) - 100.0).abs() < 1e-12);
            assert!((s.force(0.2) - 200.0).abs() < 1e-12);
            assert!((s.force(0.3) - 500.0).abs() < 1e-9);
        }
    }

    #[test]
    fn spring_gain_top_out_and_table() {
        let mut s = Spring::linear(9800.0);
        s.gain = 1.1;
        s.top_out_rate = 1e5;
        let s = s.check().unwrap();
        assert!((s.force(0.1) - 1078.0).abs() < 1e-9);
        assert!((s.force(-0.01) + 1000.0).abs() < 1e-9);
        // energy of a linear spring: k z^2 / 2 (Simpson is exact for it)
        assert!((s.energy(0.1) - 0.5 * 9800.0 * 1.1 * 0.01).abs() < 1e-9);
        let t = Lookup1d::linear(
            vec![0.0, 0.1, 0.2],
            vec![0.0, 1000.0, 3000.0],
            Extrapolation::Linear,
        )
        .unwrap();
        let s = Spring {
            curve: SpringCurve::Table(t),
            gain: 2.0,
            top_out_rate: 0.0,
        }
        .check()
        .unwrap();
        assert!((s.force(0.15) - 4000.0).abs() < 1e-9);
        let t = Lookup1d::linear(vec![0.0, 0.1], vec![0.0, 1.0], Extrapolation::Error).unwrap();
        assert!(
            Spring {
                curve: SpringCurve::Table(t),
                gain: 1.0,
                top_out_rate: 0.0
            }
            .check()
            .is_err()
        );
    }

    #[test]
    fn spring_rules_reject() {
        let bad = |c: SpringCurve| {
            Spring {
                curve: c,
                gain: 1.0,
                top_out_rate: 0.0,
            }
            .check()
        };
        let base = |rate, max_force, stroke, zi, n| SpringCurve::Progressive {
            rate,
            max_force,
            stroke,
            progressive_start: zi,
            exponent: n,
        };
        assert!(bad(base(-1.0, 1.0, 0.3, 0.1, 1.0)).is_err());
        assert!(bad(base(1000.0, 100.0, 0.3, 0.1, 1.0)).is_err()); // F_M < k z_M
        assert!(bad(base(1000.0, 500.0, 0.3, 0.3, 1.0)).is_err()); // z_i = z_M
        assert!(bad(base(1000.0, 500.0, 0.0, 0.0, 1.0)).is_err());
        assert!(bad(base(1000.0, 500.0, 0.3, 0.1, 0.5)).is_err());
        assert!(
            Spring {
                gain: -1.0,
                ..Spring::linear(1.0)
            }
            .check()
            .is_err()
        );
        assert!(
            Spring {
                top_out_rate: f64::NAN,
                ..Spring::linear(1.0)
            }
            .check()
            .is_err()
        );
    }

    #[test]
    fn damper_rules_reject() {
        let d = QuadriLinearDamper::thesis_rear();
        assert!(
            QuadriLinearDamper {
                compression_knee: 0.0,
                ..d
            }
            .check()
            .is_err()
        );
        assert!(
            QuadriLinearDamper {
                rebound_knee: 0.1,
                ..d
            }
            .check()
            .is_err()
        );
        assert!(
            QuadriLinearDamper {
                rebound_high: -1.0,
                ..d
            }
            .check()
            .is_err()
        );
        assert!(
            QuadriLinearDamper {
                gain: f64::NAN,
                ..d
            }
            .check()
            .is_err()
        );
        assert!(d.check().is_ok());
    }

    #[test]
    fn damper_slopes_between_knees_are_the_thesis_c() {
        // slopes by finite differences inside each of the four segments equal C1..C8
        for (d, c) in [
            (
                QuadriLinearDamper::thesis_front(),
                [1460.0, 808.0, 1155.0, 693.0],
            ),
            (
                QuadriLinearDamper::thesis_rear(),
                [6393.0, 2677.0, 8388.0, 3866.0],
            ),
        ] {
            let slope = |v: f64| (d.force(v + 1e-6) - d.force(v - 1e-6)) / 2e-6;
            assert!((slope(0.5 * d.compression_knee) - c[0]).abs() < 1e-4);
            assert!((slope(d.compression_knee + 0.5) - c[1]).abs() < 1e-4);
            assert!((slope(0.5 * d.rebound_knee) - c[2]).abs() < 1e-4);
            assert!((slope(d.rebound_knee - 0.5) - c[3]).abs() < 1e-4);
        }
    }

    #[test]
    fn extras_off_are_the_damper_itself_and_rules_reject() {
        let off = ElementExtras::default();
        assert!(off.is_off());
        for v in [-2.0, -0.1, 0.0, 0.3, 1.7] {
            let f = QuadriLinearDamper::thesis_front().force(v);
            assert_eq!(off.damping_force(f, 0.1, v).to_bits(), f.to_bits());
        }
        // d = 0 is a factor of exactly 1 everywhere
        let p0 = PositionDamping {
            slope: 0.0,
            stroke: 0.3,
        };
        for z in [-0.1, 0.0, 0.15, 0.3, 0.5] {
            assert_eq!(p0.factor(z), 1.0);
        }
        let p = PositionDamping {
            slope: 0.5,
            stroke: 0.3,
        };
        assert_eq!(
            (p.factor(0.0), p.factor(0.15), p.factor(0.3)),
            (0.5, 1.0, 1.5)
        );
        assert_eq!(p.factor(1.0), 1.5); // clamped beyond the stroke
        let fr = Friction {
            force: 40.0,
            velocity_scale: 0.01,
        };
        // odd, saturating at F_c, 76 % at v_eps (tanh 1)
        assert_eq!(fr.force(0.0), 0.0);
        assert!((fr.force(1.0) - 40.0).abs() < 1e-9);
        assert!((fr.force(-0.01) + 40.0 * 1f64.tanh()).abs() < 1e-12);
        let e = ElementExtras {
            friction: Some(fr),
            position_damping: Some(p),
            inerter: 0.0,
        };
        assert!(!e.is_off());
        assert!((e.damping_force(100.0, 0.3, 1.0) - (150.0 + 40.0)).abs() < 1e-9);
        assert!(
            ElementExtras {
                inerter: 5.0,
                ..Default::default()
            }
            .check()
            .is_ok()
        );
        for bad in [
            ElementExtras {
                inerter: -1.0,
                ..Default::default()
            },
            ElementExtras {
                friction: Some(Friction {
                    force: -1.0,
                    velocity_scale: 0.01,
                }),
                ..Default::default()
            },
            ElementExtras {
                friction: Some(Friction {
                    force: 1.0,
                    velocity_scale: 0.0,
                }),
                ..Default::default()
            },
            ElementExtras {
                position_damping: Some(PositionDamping {
                    slope: f64::NAN,
                    stroke: 0.3,
                }),
                ..Default::default()
            },
            ElementExtras {
                position_damping: Some(PositionDamping {
                    slope: 0.1,
                    stroke: 0.0,
                }),
                ..Default::default()
            },
        ] {
            assert!(bad.check().is_err(), "{bad:?}");
        }
    }

    proptest! {
        /// Continuous everywhere (erratum 8): a jump at a knee would show as a difference
        /// of order C * v_knee across 2e-9 m/s; bound 1e-4 N (slopes < 1e4 N s/m).
        #[test]
        fn damper_is_continuous_and_dissipative(v in -3.0..3.0f64) {
            for d in [QuadriLinearDamper::thesis_front(), QuadriLinearDamper::thesis_rear()] {
                prop_assert!((d.force(v + 1e-9) - d.force(v - 1e-9)).abs() < 1e-4);
                prop_assert!(d.force(v) * v >= 0.0);
            }
        }

        /// The fitted linkage reproduces a known cubic and the torque equals the shock
        /// force times the motion ratio (virtual work: T dalpha = F ds).
        #[test]
        fn linkage_fit_and_virtual_work(a in 0.0..0.4f64, ad in -3.0..3.0f64) {
            let truth = |x: f64| 0.18 * x + 0.05 * x * x + 0.1 * x * x * x;
            let xs: Vec<f64> = (0..21).map(|i| i as f64 * 0.02).collect();
            let ys: Vec<f64> = xs.iter().map(|&x| truth(x)).collect();
            let (l, res) = Linkage::fit(&xs, &ys, 3).unwrap();
            prop_assert!(res < 1e-12);
            let [s, ds, _] = l.shock(a);
            prop_assert!((s - truth(a)).abs() < 1e-12);
            let h = 1e-6;
            let fd = (truth(a + h) - truth(a - h)) / (2.0 * h);
            prop_assert!((ds - fd).abs() < 1e-8);
            let k = 50_000.0;
            let t = l.torque(a, ad, |s, _| k * s);
            prop_assert!((t - k * s * ds).abs() < 1e-9 * (1.0 + t.abs()));
        }
    }
}
