//! One scenario ready to optimise, and the NSGA-II problem on it.
//!
//! [`DesignStudy::prepare`] builds the scenario's [`Manoeuvre`] with the study's knees (for
//! the CDF rule: the reference design's run first, then its quantiles) and the reference
//! indices of the design $x = 1$ that normalise $J_1$ and $J_2$ (eq. 5.2.8-5.2.9).
//! [`SuspensionProblem`] is that manoeuvre as an [`optim_nsga2::Problem`] with objectives
//! $[J_1, J_2]$, the optional constraint $g = n_{bottom} - n_{max} \le 0$, and the design's
//! [`Objectives`] (bottom-outs, stroke used) as its side output, so the front needs no
//! second simulation. An infeasible design (flip, stroke far exceeded, integration stopped)
//! is a failed evaluation: infeasible for NSGA-II, counted in the run's failures.

use bike_planar::scenario::{
    Design, Manoeuvre, ManoeuvreConfig, Objectives, Outcome, REFERENCE_DESIGN, ReferenceIndices,
    Run,
};
use optim_nsga2::decision::DecisionParams;
use optim_nsga2::{EvaluationError, Problem};

use crate::error::{Error, Result};
use crate::knees::{KneeRule, cdf_knees};
use crate::settings::DesignStudy;

/// Where a scenario's knees came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KneeSource {
    /// Given (a preset or explicit values).
    Fixed,
    /// The CDF rule on this scenario's reference run.
    Cdf,
}

impl KneeSource {
    /// `"fixed"` or `"cdf"`.
    pub fn as_str(&self) -> &'static str {
        match self {
            KneeSource::Fixed => "fixed",
            KneeSource::Cdf => "cdf",
        }
    }
}

/// A scenario of the study with its knees and reference indices.
#[derive(Debug, Clone)]
pub struct StudyScenario {
    /// Its name (output folder).
    pub name: String,
    /// Its settings.
    pub config: ManoeuvreConfig,
    /// The manoeuvre with the study's knees on the reference suspension.
    pub manoeuvre: Manoeuvre,
    /// Where the knees came from.
    pub knee_source: KneeSource,
    /// The reference indices (design $x = 1$).
    pub reference: ReferenceIndices,
    /// How a design is picked from this scenario's front (the study's rules).
    pub picks: DecisionParams,
}

impl DesignStudy {
    /// Scenario `index` with its knees and reference. Errors: the reference design
    /// infeasible, the CDF rule not fitting the reference run, a lower layer's error.
    /// Panics never: an index out of range is an [`Error::Parameter`].
    pub fn prepare(&self, index: usize) -> Result<StudyScenario> {
        let Some((name, cfg)) = self.scenarios.get(index) else {
            return Err(Error::parameter(
                format!("scenarios[{index}]"),
                "no such scenario",
            ));
        };
        self.prepare_config(name, cfg)
    }

    /// A scenario of the given settings (not necessarily one of the study's: another road
    /// seed, say), prepared as [`prepare`](Self::prepare) does.
    pub fn prepare_config(&self, name: &str, cfg: &ManoeuvreConfig) -> Result<StudyScenario> {
        let name = &name.to_string();
        let base = Manoeuvre::new(&self.bike, self.suspension.clone(), cfg)?;
        let (knees, knee_source) = match self.knees {
            KneeRule::Fixed(v) => (v, KneeSource::Fixed),
            KneeRule::Cdf => {
                let Run::Completed(tr) = base.simulate(&REFERENCE_DESIGN)? else {
                    return Err(Error::ReferenceInfeasible);
                };
                let v = cdf_knees(&tr).map_err(|e| Error::CdfKnees(Box::new(e)))?;
                (v, KneeSource::Cdf)
            }
        };
        let manoeuvre = base.with_suspension(base.suspension().with_knees(knees)?)?;
        let reference = manoeuvre.reference()?;
        Ok(StudyScenario {
            name: name.clone(),
            config: cfg.clone(),
            manoeuvre,
            knee_source,
            reference,
            picks: self.picks.clone(),
        })
    }

    /// The NSGA-II problem of a prepared scenario.
    pub fn problem<'a>(&self, scenario: &'a StudyScenario) -> SuspensionProblem<'a> {
        SuspensionProblem {
            manoeuvre: &scenario.manoeuvre,
            reference: scenario.reference,
            bounds: self.bounds.clone(),
            max_bottom_outs: self.max_bottom_outs,
        }
    }
}

/// A manoeuvre's design evaluation as an [`optim_nsga2::Problem`] (module docs).
#[derive(Debug, Clone)]
pub struct SuspensionProblem<'a> {
    /// The manoeuvre (reference suspension with the knees).
    pub manoeuvre: &'a Manoeuvre,
    /// The normalisation of $J_1, J_2$.
    pub reference: ReferenceIndices,
    /// The bounds of the ten gains.
    pub bounds: Vec<(f64, f64)>,
    /// The bottom-out constraint, if any.
    pub max_bottom_outs: Option<usize>,
}

impl Problem for SuspensionProblem<'_> {
    type Side = Objectives;
    fn bounds(&self) -> Vec<(f64, f64)> {
        self.bounds.clone()
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        usize::from(self.max_bottom_outs.is_some())
    }
    fn evaluate(
        &self,
        x: &[f64],
        f: &mut [f64],
        g: &mut [f64],
    ) -> std::result::Result<Objectives, EvaluationError> {
        let outcome = self
            .manoeuvre
            .evaluate(&gains(x)?, &self.reference)
            .map_err(|e| EvaluationError::new(e.to_string()))?;
        score(outcome, self.max_bottom_outs, f, g)
    }
}

/// The ten gains of `x`; another length is a failed evaluation (every problem of the study
/// takes its design through here).
pub fn gains(x: &[f64]) -> std::result::Result<Design, EvaluationError> {
    x.try_into()
        .map_err(|_| EvaluationError::new(format!("{} variables, expected 10", x.len())))
}

/// The objectives of a feasible `outcome`; an infeasible one is a failed evaluation,
/// `infeasible<place>: <reason>` (`place()` e.g. ` in braking`, empty for one scenario).
pub fn feasible(
    outcome: Outcome,
    place: impl FnOnce() -> String,
) -> std::result::Result<Objectives, EvaluationError> {
    match outcome {
        Outcome::Feasible(o) => Ok(o),
        Outcome::Infeasible(i) => Err(EvaluationError::new(format!("infeasible{}: {i}", place()))),
    }
}

/// The bottom-out constraint $g = n_{bottom} - n_{max} \le 0$ into `g[0]`, when there is
/// one (`max_bottom_outs`).
pub fn bottom_out_constraint(bottom_outs: usize, max_bottom_outs: Option<usize>, g: &mut [f64]) {
    if let Some(m) = max_bottom_outs {
        g[0] = bottom_outs as f64 - m as f64;
    }
}

/// The $[J_1, J_2]$ problems' mapping of one run's `outcome` ([`SuspensionProblem`],
/// [`crate::richer::SpaceProblem`]): objectives $[J_1, J_2]$ into `f`, the bottom-out
/// constraint into `g`, the [`Objectives`] as the side output; an infeasible run is a
/// failed evaluation (`infeasible: <reason>`).
pub fn score(
    outcome: Outcome,
    max_bottom_outs: Option<usize>,
    f: &mut [f64],
    g: &mut [f64],
) -> std::result::Result<Objectives, EvaluationError> {
    let o = feasible(outcome, String::new)?;
    f[0] = o.j1;
    f[1] = o.j2;
    bottom_out_constraint(o.bottom_outs, max_bottom_outs, g);
    Ok(o)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::DesignSettings;
    use bike_planar::scenario::{ManoeuvreKind, N_VARIABLES};

    /// The adaptor: objectives [J1, J2] (the reference gives [1, 1]), the bottom-out
    /// constraint g = bottom-outs - max, the side output, an infeasible design as a failed
    /// evaluation.
    #[test]
    fn adaptor_maps_objectives_constraint_side_and_infeasibility() {
        let s = DesignSettings {
            scenarios: vec![ManoeuvreConfig {
                whoops_count: 3,
                settle_time: 0.3,
                ..ManoeuvreConfig::new(ManoeuvreKind::Whoops)
            }],
            max_bottom_outs: Some(0),
            ..Default::default()
        };
        let study = s.check().unwrap();
        let sc = study.prepare(0).unwrap();
        assert!(study.prepare(1).is_err());
        assert_eq!(sc.knee_source, KneeSource::Fixed);
        let p = study.problem(&sc);
        assert_eq!(p.num_constraints(), 1);
        assert_eq!(p.bounds()[0], (0.9, 1.1));
        assert_eq!(p.bounds()[2], (0.8, 1.2));
        let (mut f, mut g) = ([f64::NAN; 2], [f64::NAN; 1]);
        let side = p.evaluate(&[1.0; N_VARIABLES], &mut f, &mut g).unwrap();
        assert_eq!(f, [1.0, 1.0]);
        assert_eq!((side.j1, side.j2), (1.0, 1.0));
        assert_eq!(g[0], side.bottom_outs as f64);
        let mut x = [0.05; N_VARIABLES];
        x[0] = 0.02;
        x[1] = 0.02;
        let e = p.evaluate(&x, &mut f, &mut g).unwrap_err();
        assert!(e.message.starts_with("infeasible"), "{e}");
        assert!(p.evaluate(&[1.0; 3], &mut f, &mut g).is_err());
    }
}
