//! Knee velocities of the two quadri-linear dampers (thesis 5.2.2, eq. 5.2.5-5.2.7).
//!
//! $v = [v_1, v_2, v_3, v_4]$ \[m/s\]: fork compression, fork rebound, shock compression,
//! shock rebound. The sign rule: compression knees $v_1, v_3 > 0$, rebound knees
//! $v_2, v_4 < 0$. The presets are the thesis' reference knees
//! [`REFERENCE_KNEES`] $= [0.5, -0.1, 0.6, -1.3]$ m/s (Fig. 5.2.7) and its CDF knees
//! [`THESIS_CDF_KNEES`] $= [0.1, -0.18, 0.05, -0.14]$ m/s (Fig. 5.2.8); the CDF rule
//! ([`cdf_knees`]) puts each suspension's knees at the 0.75 and 0.25 quantiles of its
//! velocity in a reference run, $\hat F(v_{comp}) = 0.75$, $\hat F(v_{reb}) = 0.25$, so
//! that the four slopes are equally likely to act - the rule of
//! [`metrics::tuning::knee_velocities`], the one knee rule of the workspace.

use bike_planar::scenario::Trace;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The thesis' reference knees \[m/s\] (Fig. 5.2.7).
pub const REFERENCE_KNEES: [f64; 4] = [0.5, -0.1, 0.6, -1.3];

/// The thesis' CDF knees \[m/s\] (Fig. 5.2.8).
pub const THESIS_CDF_KNEES: [f64; 4] = [0.1, -0.18, 0.05, -0.14];

/// Where the knee velocities come from (the TOML value of `knees`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Knees {
    /// `"reference"`: [`REFERENCE_KNEES`]; `"thesis-cdf"`: [`THESIS_CDF_KNEES`];
    /// `"cdf"`: the CDF rule on this scenario's reference run ([`cdf_knees`]).
    Named(String),
    /// Explicit $[v_1, v_2, v_3, v_4]$ \[m/s\].
    Values([f64; 4]),
}

impl Default for Knees {
    fn default() -> Self {
        Knees::Named("reference".into())
    }
}

/// Checked knees: fixed values, or the CDF rule per scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum KneeRule {
    /// The same knees \[m/s\] in every scenario (sign rule checked).
    Fixed([f64; 4]),
    /// [`cdf_knees`] of each scenario's reference run.
    Cdf,
}

impl Knees {
    /// The rule, or [`Error::Parameter`] at key `knees` for an unknown name or knees that
    /// break the sign rule.
    pub fn check(&self) -> Result<KneeRule> {
        match self {
            Knees::Named(n) if n == "reference" => Ok(KneeRule::Fixed(REFERENCE_KNEES)),
            Knees::Named(n) if n == "thesis-cdf" => Ok(KneeRule::Fixed(THESIS_CDF_KNEES)),
            Knees::Named(n) if n == "cdf" => Ok(KneeRule::Cdf),
            Knees::Named(n) => Err(Error::parameter(
                "knees",
                format!(
                    "`{n}`: expected \"reference\", \"thesis-cdf\", \"cdf\" or [v1, v2, v3, v4]"
                ),
            )),
            Knees::Values(v) if signs_ok(v) => Ok(KneeRule::Fixed(*v)),
            Knees::Values(v) => Err(Error::parameter(
                "knees",
                format!("{v:?}: compression knees v1, v3 must be > 0, rebound knees v2, v4 < 0"),
            )),
        }
    }
}

/// The sign rule: $v_1, v_3 > 0$ and $v_2, v_4 < 0$ (NaN fails).
pub fn signs_ok(v: &[f64; 4]) -> bool {
    v[0] > 0.0 && v[2] > 0.0 && v[1] < 0.0 && v[3] < 0.0
}

/// Knees by the CDF rule from a reference trace: per suspension
/// [`metrics::tuning::knee_velocities`] (type-7 quantiles 0.75 and 0.25) of the fork and
/// shock velocities, as $[v_1, v_2, v_3, v_4]$ \[m/s\]. Errors: an empty or non-finite
/// trace ([`Error::Metrics`]), a quantile on the wrong side of zero ([`Error::KneeSign`]).
pub fn cdf_knees(tr: &Trace) -> Result<[f64; 4]> {
    let f = metrics::tuning::knee_velocities(&tr.front_velocity)?;
    let r = metrics::tuning::knee_velocities(&tr.rear_velocity)?;
    let v = [f.compression, f.rebound, r.compression, r.rebound];
    for (i, (&value, knee)) in v
        .iter()
        .zip(["knee v1", "knee v2", "knee v3", "knee v4"])
        .enumerate()
    {
        let ok = if i % 2 == 0 { value > 0.0 } else { value < 0.0 };
        if !ok {
            return Err(Error::KneeSign { knee, value });
        }
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_values_and_the_sign_rule() {
        assert_eq!(
            Knees::default().check().unwrap(),
            KneeRule::Fixed(REFERENCE_KNEES)
        );
        assert_eq!(
            Knees::Named("thesis-cdf".into()).check().unwrap(),
            KneeRule::Fixed(THESIS_CDF_KNEES)
        );
        assert_eq!(Knees::Named("cdf".into()).check().unwrap(), KneeRule::Cdf);
        assert!(Knees::Named("median".into()).check().is_err());
        let bad = Knees::Values([0.1, 0.1, 0.1, -0.1]).check().unwrap_err();
        assert!(
            matches!(bad, Error::Parameter { ref key, .. } if key == "knees"),
            "{bad}"
        );
        assert!(!signs_ok(&[0.1, -0.1, f64::NAN, -0.1]));
    }

    /// The CDF rule splits a velocity signal in quarters: a quarter of the samples above
    /// the compression knee (type-7 quantile, within one sample); a signal that never
    /// rebounds breaks the sign rule, named.
    #[test]
    fn cdf_rule_splits_in_quarters_and_checks_signs() {
        let v: Vec<f64> = (0..401).map(|i| (i as f64 * 0.1).sin()).collect();
        let tr = Trace {
            front_velocity: v.clone(),
            rear_velocity: v.iter().map(|x| 0.5 * x).collect(),
            ..Trace::default()
        };
        let k = cdf_knees(&tr).unwrap();
        assert!(signs_ok(&k), "{k:?}");
        let above = v.iter().filter(|&&x| x > k[0]).count() as f64;
        assert!((above - 0.25 * 401.0).abs() <= 1.25, "{above}");
        let tr = Trace {
            front_velocity: v.iter().map(|x| x.abs() + 0.01).collect(),
            ..tr
        };
        assert!(matches!(
            cdf_knees(&tr),
            Err(Error::KneeSign {
                knee: "knee v2",
                ..
            })
        ));
    }
}
