//! The design space (thesis 5.2.2, eq. 5.2.13-5.2.15): the meaning and units of each
//! variable, the bounds, and the optimal curves in physical units (Figs. 5.3.1-5.3.3).
//!
//! $x = [k_1, k_2, c_1, \dots, c_8]$ ([`bike_planar::scenario::Design`]) are gains on the
//! reference suspension: $k_1, k_2$ on the fork and shock elastic curves ($f_e = k f(z)$,
//! eq. 5.2.2), $c_1..c_4$ on the fork damper's slopes (compression low, compression high,
//! rebound low, rebound high speed) and $c_5..c_8$ on the shock's. The bounds are
//! $1 - h_k \le k_i \le 1 + h_k$ and $1 - h_c \le c_i \le 1 + h_c$ with the thesis'
//! $h_k = 0.1$ (eq. 5.2.14) and $h_c = 0.2$ (eq. 5.2.15) ([`bounds`]).
//!
//! # A richer design space (issue 19 item 5; thesis 6.2)
//!
//! [`SpaceSettings`] (the `[experiment.optimise.suspension.space]` table) adds, each option
//! off by default, the elements of [`bike_planar::suspension::ElementExtras`] to the
//! suspension, and extra design variables after the ten gains ([`SpaceOptions::variables`],
//! in this order when present):
//!
//! - `friction`: Coulomb friction $F_c\tanh(v/v_\varepsilon)$ in fork and shock, fixed
//!   parameters (not variables): the study's *reference* suspension has it, so $J_1, J_2$
//!   are against the reference design with friction. Defaults (assumptions; the thesis
//!   and the shared data give no friction values): fork 40 N, shock 30 N, $v_\varepsilon$
//!   0.01 m/s;
//! - `progressive_range` $h_p$: variables `p1`, `p2`, gains on the progressive end of the
//!   fork and shock springs (eq. 5.2.1: $F_M \to k z_M + p\,(F_M - k z_M)$, 1 the reference,
//!   0 a linear spring), bounds $[1 - h_p, 1 + h_p]$;
//! - `position_damping_range` $h_d$: variables `d1`, `d2`, the slopes of the position factor
//!   $m(z) = 1 + d\,(2 z / z_M - 1)$ on fork and shock damping, bounds $[-h_d, h_d]$,
//!   0 the reference;
//! - `inerter_max_kg` $[b_{f,max}, b_{r,max}]$: variables `b1` (fork, along the fork) and
//!   `b2` (shock, in shock coordinates) \[kg\], bounds $[0, b_{max}]$, 0 the reference
//!   (Smith 2002).
//!
//! The reference values of the extra variables reproduce the plain suspension bit for bit
//! (test), so the reference design still evaluates to $J_1 = J_2 = 1$.

use bike_planar::scenario::{Design, N_VARIABLES, SuspensionSet, VARIABLE_NAMES};
use bike_planar::suspension::{Friction, PositionDamping, QuadriLinearDamper, Spring, SpringCurve};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Half-width of the spring-gain bounds by default: +-10 % (eq. 5.2.14).
pub const DEFAULT_SPRING_RANGE: f64 = 0.1;
/// Half-width of the damping-gain bounds by default: +-20 % (eq. 5.2.15).
pub const DEFAULT_DAMPER_RANGE: f64 = 0.2;

/// The box $[1 - h, 1 + h]$ of each variable: `spring_range` $h_k$ for $k_1, k_2$,
/// `damper_range` $h_c$ for $c_1..c_8$ (eq. 5.2.14-5.2.15; the one source of the bounds).
pub fn bounds(spring_range: f64, damper_range: f64) -> Vec<(f64, f64)> {
    (0..N_VARIABLES)
        .map(|i| {
            let h = if i < 2 { spring_range } else { damper_range };
            (1.0 - h, 1.0 + h)
        })
        .collect()
}

/// What one design variable scales, in physical terms.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// `k1` .. `c8`.
    pub name: &'static str,
    /// What it scales, e.g. `fork compression low-speed slope`.
    pub meaning: String,
    /// The reference suspension's value of that quantity, in `unit`.
    pub reference_value: f64,
    /// `N/m` (spring rates) or `N s/m` (damping slopes).
    pub unit: &'static str,
}

/// The variables of `reference` (the linear part of each spring curve, the eight slopes).
pub fn variables(reference: &SuspensionSet) -> Vec<Variable> {
    let rate = |sp: &Spring| sp.force(0.01) / 0.01;
    let slopes = |q: &QuadriLinearDamper| {
        [
            q.compression_low,
            q.compression_high,
            q.rebound_low,
            q.rebound_high,
        ]
    };
    let mut v = vec![
        (
            "fork spring rate (linear part)".to_string(),
            rate(&reference.front_spring),
            "N/m",
        ),
        (
            "shock spring rate (linear part)".to_string(),
            rate(&reference.rear_spring),
            "N/m",
        ),
    ];
    for (side, c) in [
        ("fork", slopes(&reference.front_damper)),
        ("shock", slopes(&reference.rear_damper)),
    ] {
        for (k, what) in [
            "compression low-speed",
            "compression high-speed",
            "rebound low-speed",
            "rebound high-speed",
        ]
        .iter()
        .enumerate()
        {
            v.push((format!("{side} {what} slope"), c[k], "N s/m"));
        }
    }
    v.into_iter()
        .zip(VARIABLE_NAMES)
        .map(|((meaning, reference_value, unit), name)| Variable {
            name,
            meaning,
            reference_value,
            unit,
        })
        .collect()
}

/// One element's force curve for several suspensions (Figs. 5.3.1-5.3.3).
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// `spring_front`, `spring_rear`, `damper_front` or `damper_rear`.
    pub element: &'static str,
    /// Axis label of `x`, with its unit.
    pub x_label: &'static str,
    /// Travel \[m\] or velocity \[m/s\], 201 points.
    pub x: Vec<f64>,
    /// `(name, force [N] at each x)` per suspension, the reference first.
    pub forces: Vec<(String, Vec<f64>)>,
}

/// The spring curves (force vs travel over the stroke) and damper curves (force vs velocity
/// over +-2 m/s) of `reference` and of each named design applied to it. Errors: a design
/// gain not finite and > 0.
pub fn curves(reference: &SuspensionSet, designs: &[(&str, Design)]) -> Result<Vec<Curve>> {
    let mut sets = vec![("reference".to_string(), reference.clone())];
    for (n, d) in designs {
        sets.push((n.to_string(), reference.with_design(d)?));
    }
    Ok(curves_of(&sets))
}

/// The curves of [`curves`] for whole suspensions `(name, set)` (the first one's strokes
/// set the travel axes). A damper's curve is its damping force at mid-stroke
/// (`ElementExtras::damping_force`: with friction its $F_c \tanh(v/v_\varepsilon)$ added,
/// position-dependent damping's factor 1 there; with no extras the damper's own force,
/// bit for bit); an inerter adds no force at constant velocity.
pub fn curves_of(sets: &[(String, SuspensionSet)]) -> Vec<Curve> {
    let Some((_, first)) = sets.first() else {
        return Vec::new();
    };
    type Force = fn(&SuspensionSet, f64) -> f64;
    let elements: [(&str, &str, f64, f64, Force); 4] = [
        (
            "spring_front",
            "fork compression [m]",
            0.0,
            first.front_stroke,
            |s, z| s.front_spring.force(z),
        ),
        (
            "spring_rear",
            "shock compression [m]",
            0.0,
            first.rear_stroke,
            |s, z| s.rear_spring.force(z),
        ),
        ("damper_front", "fork velocity [m/s]", -2.0, 2.0, |s, v| {
            s.extras[0].damping_force(s.front_damper.force(v), 0.5 * s.front_stroke, v)
        }),
        ("damper_rear", "shock velocity [m/s]", -2.0, 2.0, |s, v| {
            s.extras[1].damping_force(s.rear_damper.force(v), 0.5 * s.rear_stroke, v)
        }),
    ];
    elements
        .into_iter()
        .map(|(element, x_label, lo, hi, f)| {
            let x: Vec<f64> = (0..=200)
                .map(|i| lo + (hi - lo) * i as f64 / 200.0)
                .collect();
            let forces = sets
                .iter()
                .map(|(n, s)| (n.clone(), x.iter().map(|&v| f(s, v)).collect()))
                .collect();
            Curve {
                element,
                x_label,
                x,
                forces,
            }
        })
        .collect()
}

/// Friction of fork and shock (key `space.friction`; module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrictionSettings {
    /// Fork Coulomb force \[N\] (default 40, an assumption: module docs), >= 0.
    pub fork_n: f64,
    /// Shock Coulomb force \[N\] (default 30, an assumption), >= 0.
    pub shock_n: f64,
    /// Smoothing velocity $v_\varepsilon$ \[m/s\] (default 0.01), > 0.
    pub velocity_scale_m_s: f64,
}

impl Default for FrictionSettings {
    fn default() -> Self {
        Self {
            fork_n: 40.0,
            shock_n: 30.0,
            velocity_scale_m_s: 0.01,
        }
    }
}

/// The richer design space (`[experiment.optimise.suspension.space]`, module docs); every
/// option off by default.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpaceSettings {
    /// Coulomb friction in fork and shock (fixed parameters; default none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<FrictionSettings>,
    /// Half-width $h_p$ of the progressive-end gains `p1`, `p2` (default none: no such
    /// variables), in $(0, 1]$.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub progressive_range: Option<f64>,
    /// Half-width $h_d$ of the position-damping slopes `d1`, `d2` (default none), in
    /// $(0, 1]$.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position_damping_range: Option<f64>,
    /// Largest inertances $[b_{f,max}, b_{r,max}]$ \[kg\] of `b1`, `b2` (default none),
    /// each finite and > 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inerter_max_kg: Option<[f64; 2]>,
}

/// One extra design variable (after the ten gains).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExtraVariable {
    /// `p1`, `p2`, `d1`, `d2`, `b1`, `b2`.
    pub name: &'static str,
    /// What it sets.
    pub meaning: &'static str,
    /// Its unit (`-` or `kg`).
    pub unit: &'static str,
    /// Its value on the reference suspension (the plain one).
    pub reference: f64,
    /// Its bounds.
    pub bounds: (f64, f64),
}

/// The checked [`SpaceSettings`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SpaceOptions {
    /// Friction, if any.
    pub friction: Option<FrictionSettings>,
    /// The extra variables, in order.
    pub variables: Vec<ExtraVariable>,
}

impl SpaceSettings {
    /// True when every option is off (the plain ten-gain study).
    pub fn is_off(&self) -> bool {
        *self == Self::default()
    }

    /// The number of extra design variables the options add (2 per range option, before
    /// the check).
    pub fn extra_variables(&self) -> usize {
        2 * (usize::from(self.progressive_range.is_some())
            + usize::from(self.position_damping_range.is_some())
            + usize::from(self.inerter_max_kg.is_some()))
    }

    /// Checks every option. Errors: [`Error::Parameter`] with the key `space.<option>`.
    pub fn check(&self) -> Result<SpaceOptions> {
        if let Some(f) = &self.friction {
            for (k, v, strict) in [
                ("fork_n", f.fork_n, false),
                ("shock_n", f.shock_n, false),
                ("velocity_scale_m_s", f.velocity_scale_m_s, true),
            ] {
                if !(v.is_finite() && (v > 0.0 || (!strict && v == 0.0))) {
                    return Err(Error::parameter(
                        format!("space.friction.{k}"),
                        format!(
                            "{v} must be finite and {}",
                            if strict { "> 0" } else { ">= 0" }
                        ),
                    ));
                }
            }
        }
        let mut variables = Vec::new();
        for (key, h) in [
            ("progressive_range", self.progressive_range),
            ("position_damping_range", self.position_damping_range),
        ] {
            if let Some(h) = h
                && !(h.is_finite() && h > 0.0 && h <= 1.0)
            {
                return Err(Error::parameter(
                    format!("space.{key}"),
                    format!("{h} must be in (0, 1]"),
                ));
            }
        }
        if let Some(h) = self.progressive_range {
            for (name, meaning) in [
                (
                    "p1",
                    "fork spring: gain on the progressive end F_M - k z_M (eq. 5.2.1)",
                ),
                (
                    "p2",
                    "shock spring: gain on the progressive end F_M - k z_M (eq. 5.2.1)",
                ),
            ] {
                variables.push(ExtraVariable {
                    name,
                    meaning,
                    unit: "-",
                    reference: 1.0,
                    bounds: (1.0 - h, 1.0 + h),
                });
            }
        }
        if let Some(h) = self.position_damping_range {
            for (name, meaning) in [
                (
                    "d1",
                    "fork damping: position slope d of 1 + d (2 z / z_M - 1)",
                ),
                (
                    "d2",
                    "shock damping: position slope d of 1 + d (2 s / s_M - 1)",
                ),
            ] {
                variables.push(ExtraVariable {
                    name,
                    meaning,
                    unit: "-",
                    reference: 0.0,
                    bounds: (-h, h),
                });
            }
        }
        if let Some(b) = self.inerter_max_kg {
            for (i, (name, meaning)) in [
                ("b1", "fork inerter inertance (along the fork)"),
                ("b2", "shock inerter inertance (in shock coordinates)"),
            ]
            .into_iter()
            .enumerate()
            {
                if !(b[i].is_finite() && b[i] > 0.0) {
                    return Err(Error::parameter(
                        format!("space.inerter_max_kg[{i}]"),
                        format!("{} must be finite and > 0", b[i]),
                    ));
                }
                variables.push(ExtraVariable {
                    name,
                    meaning,
                    unit: "kg",
                    reference: 0.0,
                    bounds: (0.0, b[i]),
                });
            }
        }
        Ok(SpaceOptions {
            friction: self.friction,
            variables,
        })
    }
}

impl SpaceOptions {
    /// True when nothing is added to the plain study.
    pub fn is_off(&self) -> bool {
        self.friction.is_none() && self.variables.is_empty()
    }

    /// The names of all variables: the ten gains, then the extra ones.
    pub fn names(&self) -> Vec<&'static str> {
        VARIABLE_NAMES
            .iter()
            .copied()
            .chain(self.variables.iter().map(|v| v.name))
            .collect()
    }

    /// The bounds of all variables: `gains` (the ten gains' bounds) then the extra ones.
    pub fn bounds(&self, gains: &[(f64, f64)]) -> Vec<(f64, f64)> {
        gains
            .iter()
            .copied()
            .chain(self.variables.iter().map(|v| v.bounds))
            .collect()
    }

    /// The reference design of the extended space: the ten gains 1, each extra variable
    /// at its reference value.
    pub fn reference_design(&self) -> Vec<f64> {
        let mut x = vec![1.0; N_VARIABLES];
        x.extend(self.variables.iter().map(|v| v.reference));
        x
    }

    /// The study's reference suspension: `plain` with the friction, if any (the extra
    /// variables at their reference values change nothing).
    pub fn reference_suspension(&self, plain: &SuspensionSet) -> SuspensionSet {
        let mut s = plain.clone();
        if let Some(f) = self.friction {
            s.extras[0].friction = Some(Friction {
                force: f.fork_n,
                velocity_scale: f.velocity_scale_m_s,
            });
            s.extras[1].friction = Some(Friction {
                force: f.shock_n,
                velocity_scale: f.velocity_scale_m_s,
            });
        }
        s
    }

    /// The suspension of the extra variables `extra` (one value per [`Self::variables`])
    /// applied to `reference` (the study's reference suspension; the ten gains are applied
    /// by the manoeuvre). A variable at its reference value leaves the suspension as it is
    /// (bit for bit). Errors: the wrong number of values, a value the elements reject.
    pub fn apply(&self, reference: &SuspensionSet, extra: &[f64]) -> Result<SuspensionSet> {
        if extra.len() != self.variables.len() {
            return Err(Error::parameter(
                "space",
                format!(
                    "{} extra variables, expected {}",
                    extra.len(),
                    self.variables.len()
                ),
            ));
        }
        let mut s = reference.clone();
        for (v, &value) in self.variables.iter().zip(extra) {
            if value == v.reference {
                continue;
            }
            match v.name {
                "p1" | "p2" => {
                    let spring = if v.name == "p1" {
                        &mut s.front_spring
                    } else {
                        &mut s.rear_spring
                    };
                    if let SpringCurve::Progressive {
                        rate,
                        max_force,
                        stroke,
                        ..
                    } = &mut spring.curve
                    {
                        let linear = *rate * *stroke;
                        *max_force = linear + value * (*max_force - linear);
                    }
                }
                "d1" => {
                    s.extras[0].position_damping = Some(PositionDamping {
                        slope: value,
                        stroke: s.front_stroke,
                    })
                }
                "d2" => {
                    s.extras[1].position_damping = Some(PositionDamping {
                        slope: value,
                        stroke: s.rear_stroke,
                    })
                }
                "b1" => s.extras[0].inerter = value,
                "b2" => s.extras[1].inerter = value,
                _ => {}
            }
        }
        Ok(s.check()?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bike_planar::params::BikeConfig;

    #[test]
    fn thesis_bounds_and_physical_variables() {
        let b = bounds(DEFAULT_SPRING_RANGE, DEFAULT_DAMPER_RANGE);
        assert_eq!(
            (b[0], b[1], b[2], b[9]),
            ((0.9, 1.1), (0.9, 1.1), (0.8, 1.2), (0.8, 1.2))
        );
        let bike = BikeConfig::default().check().unwrap();
        let v = variables(&SuspensionSet::reference(&bike));
        assert_eq!(v.len(), N_VARIABLES);
        // Table 3.2.2 fork rate; Fig. 5.2.7 front compression low-speed slope
        assert!((v[0].reference_value - 9800.0).abs() < 1e-6, "{:?}", v[0]);
        assert_eq!(
            (v[2].name, v[2].reference_value, v[2].unit),
            ("c1", 1460.0, "N s/m")
        );
        assert_eq!(v[9].meaning, "shock rebound high-speed slope");
    }

    #[test]
    fn curves_scale_with_the_design() {
        let bike = BikeConfig::default().check().unwrap();
        let r = SuspensionSet::reference(&bike);
        let mut x = [1.0; N_VARIABLES];
        x[0] = 1.1;
        let c = curves(&r, &[("stiff", x)]).unwrap();
        assert_eq!(c.len(), 4);
        let (ref_f, stiff) = (&c[0].forces[0].1, &c[0].forces[1].1);
        assert_eq!(stiff[100], 1.1 * ref_f[100]);
        assert_eq!(c[2].forces[0].1, c[2].forces[1].1); // dampers unchanged
        x[3] = 0.0;
        assert!(curves(&r, &[("bad", x)]).is_err());
    }
}
