//! The design space (thesis 5.2.2, eq. 5.2.13-5.2.15): the meaning and units of each
//! variable, the bounds, and the optimal curves in physical units (Figs. 5.3.1-5.3.3).
//!
//! $x = [k_1, k_2, c_1, \dots, c_8]$ ([`bike_planar::scenario::Design`]) are gains on the
//! reference suspension: $k_1, k_2$ on the fork and shock elastic curves ($f_e = k f(z)$,
//! eq. 5.2.2), $c_1..c_4$ on the fork damper's slopes (compression low, compression high,
//! rebound low, rebound high speed) and $c_5..c_8$ on the shock's. The bounds are
//! $1 - h_k \le k_i \le 1 + h_k$ and $1 - h_c \le c_i \le 1 + h_c$ with the thesis'
//! $h_k = 0.1$ (eq. 5.2.14) and $h_c = 0.2$ (eq. 5.2.15) ([`bounds`]).

use bike_planar::scenario::{Design, N_VARIABLES, SuspensionSet, VARIABLE_NAMES};
use bike_planar::suspension::{QuadriLinearDamper, Spring};

use crate::error::Result;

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
    type Force = fn(&SuspensionSet, f64) -> f64;
    let elements: [(&str, &str, f64, f64, Force); 4] = [
        (
            "spring_front",
            "fork compression [m]",
            0.0,
            reference.front_stroke,
            |s, z| s.front_spring.force(z),
        ),
        (
            "spring_rear",
            "shock compression [m]",
            0.0,
            reference.rear_stroke,
            |s, z| s.rear_spring.force(z),
        ),
        ("damper_front", "fork velocity [m/s]", -2.0, 2.0, |s, v| {
            s.front_damper.force(v)
        }),
        ("damper_rear", "shock velocity [m/s]", -2.0, 2.0, |s, v| {
            s.rear_damper.force(v)
        }),
    ];
    Ok(elements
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
        .collect())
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
