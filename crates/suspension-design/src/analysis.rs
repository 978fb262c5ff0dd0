//! After the runs (thesis 5.3): per scenario the front sorted by $J_1$, the gains' mean and
//! standard deviation over it, the Pearson correlation matrix of $[x, J_1, J_2]$
//! ([`optim_nsga2::analysis`]), the best designs, the picked designs ([`crate::picks`]) and
//! the optimal curves; across scenarios
//! the variables that matter ($|r(x_j, J_1)| > 0.7$, the thesis' threshold), the agreement
//! of two scenarios' correlation patterns (Pearson of their variable-$J_1$ correlation
//! vectors over the variables where both are finite; negative: moving along one front
//! towards comfort needs changes that move the other away from it) and the **design
//! transfer**: each scenario's best-$J_1$ and best-$J_2$ designs evaluated in the others.

use std::collections::BTreeMap;

use bike_planar::scenario::{Design, N_VARIABLES, Objectives, Outcome, VARIABLE_NAMES};
use optim_nsga2::analysis::analyse;
use optim_nsga2::{Individual, Nsga2Result};
use serde::Serialize;

use crate::error::{Error, Result};
use crate::picks::{Picks, pick};
use crate::problem::StudyScenario;
use crate::space::{Curve, Variable, curves, variables};

/// The thesis' threshold of an important variable: $|r(x_j, J_1)| > 0.7$.
pub const IMPORTANCE_THRESHOLD: f64 = 0.7;

/// One design's objectives and gains (a summary entry).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BestDesign {
    /// $J_1$.
    pub j1: f64,
    /// $J_2$.
    pub j2: f64,
    /// The gains.
    pub x: Design,
}

/// Correlations of the variables with the objectives over the front.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Correlations {
    /// $r(x_j, J_1)$ by variable name (NaN for a constant variable).
    pub j1: BTreeMap<&'static str, f64>,
    /// $r(x_j, J_2)$ by variable name.
    pub j2: BTreeMap<&'static str, f64>,
    /// $r(J_1, J_2)$.
    pub j1_j2: f64,
}

/// The reference indices in physical units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReferenceSummary {
    /// rms4 of the chassis vertical acceleration \[m/s^2\].
    pub rms4_chassis_acceleration_m_s2: f64,
    /// rms8 of $N_f + N_r$ \[N\].
    pub rms8_normal_force_n: f64,
}

/// The summary of one scenario's optimisation (serialises to its `summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScenarioSummary {
    /// The scenario's name.
    pub scenario: String,
    /// Its kind (`braking`, `acceleration`, `whoops`).
    pub kind: &'static str,
    /// The design of least $J_1$ on the front.
    pub best_j1: BestDesign,
    /// The design of least $J_2$ on the front.
    pub best_j2: BestDesign,
    /// Designs on the feasible first front.
    pub front_size: usize,
    /// Mean gain over the front by variable.
    pub gain_mean: BTreeMap<&'static str, f64>,
    /// Sample standard deviation of the gains over the front (NaN with one design).
    pub gain_std: BTreeMap<&'static str, f64>,
    /// Variable-objective correlations.
    pub correlations: Correlations,
    /// Evaluations made.
    pub evaluations: usize,
    /// Failed (infeasible) evaluations.
    pub infeasible: usize,
    /// Last generation.
    pub generations: usize,
    /// Why the run stopped.
    pub termination: String,
    /// The knees $[v_1, v_2, v_3, v_4]$ \[m/s\].
    pub knees_m_s: [f64; 4],
    /// `fixed` or `cdf`.
    pub knee_source: &'static str,
    /// The reference indices.
    pub reference: ReferenceSummary,
    /// The manoeuvre window \[s\].
    pub window_s: [f64; 2],
    /// The designs picked from the front (knee, ASF, pseudo-weights; [`crate::picks`]).
    pub picks: Picks,
}

/// Everything one scenario's optimisation gives.
#[derive(Debug, Clone)]
pub struct ScenarioAnalysis {
    /// The scenario.
    pub scenario: StudyScenario,
    /// The feasible first front sorted by $J_1$, each design with its [`Objectives`].
    pub front: Vec<Individual<Objectives>>,
    /// Column names of the statistics: the variables, then `J1`, `J2`.
    pub columns: Vec<String>,
    /// Mean of each column over the front.
    pub means: Vec<f64>,
    /// Sample standard deviation of each column (NaN with one design).
    pub std_devs: Vec<f64>,
    /// Pearson correlation matrix of the columns.
    pub correlation: Vec<Vec<f64>>,
    /// The physical meaning of each variable.
    pub variables: Vec<Variable>,
    /// Spring and damper curves of the reference, best-$J_1$, best-$J_2$ and mean designs.
    pub curves: Vec<Curve>,
    /// The summary.
    pub summary: ScenarioSummary,
}

impl ScenarioAnalysis {
    /// $r(x_j, J_1)$ for each variable.
    pub fn corr_j1(&self) -> Vec<f64> {
        (0..N_VARIABLES)
            .map(|j| self.correlation[j][N_VARIABLES])
            .collect()
    }

    /// $r(x_j, J_2)$ for each variable.
    pub fn corr_j2(&self) -> Vec<f64> {
        (0..N_VARIABLES)
            .map(|j| self.correlation[j][N_VARIABLES + 1])
            .collect()
    }
}

fn design(x: &[f64]) -> Result<Design> {
    x.get(..N_VARIABLES)
        .and_then(|s| s.try_into().ok())
        .ok_or_else(|| Error::parameter("x", format!("{} values, expected {N_VARIABLES}", x.len())))
}

fn named(v: &[f64]) -> BTreeMap<&'static str, f64> {
    VARIABLE_NAMES
        .iter()
        .copied()
        .zip(v.iter().copied())
        .collect()
}

/// The feasible first front of a $[J_1, J_2]$ run sorted by $J_1$ (a stable sort: ties
/// in population order) and the position in it of the least-$J_2$ design (the first on
/// ties): the front of [`analyse_scenario`] and of [`crate::richer::analyse_space`].
/// Errors: [`Error::EmptyFront`].
pub fn sorted_front(
    result: &Nsga2Result<Objectives>,
) -> Result<(Vec<Individual<Objectives>>, usize)> {
    let mut front: Vec<Individual<Objectives>> =
        result.pareto_front().into_iter().cloned().collect();
    front.sort_by(|a, b| a.objectives[0].total_cmp(&b.objectives[0]));
    let best_j2 = front
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.objectives[1].total_cmp(&b.1.objectives[1]))
        .map(|(k, _)| k)
        .ok_or(Error::EmptyFront)?;
    Ok((front, best_j2))
}

/// The analysis of `result`, the run on `scenario`. Errors: [`Error::EmptyFront`].
pub fn analyse_scenario(
    scenario: StudyScenario,
    result: &Nsga2Result<Objectives>,
) -> Result<ScenarioAnalysis> {
    let (front, best_j2) = sorted_front(result)?;
    let (first, best_j2) = (&front[0], &front[best_j2]);
    let (means, std_devs, correlation) = if front.len() >= 2 {
        let a = analyse(front.iter())?;
        (a.means, a.std_devs, a.correlation)
    } else {
        let mut m = first.x.clone();
        m.extend(&first.objectives);
        (
            m,
            vec![f64::NAN; N_VARIABLES + 2],
            vec![vec![f64::NAN; N_VARIABLES + 2]; N_VARIABLES + 2],
        )
    };
    let best = |i: &Individual<Objectives>| -> Result<BestDesign> {
        Ok(BestDesign {
            j1: i.objectives[0],
            j2: i.objectives[1],
            x: design(&i.x)?,
        })
    };
    let (best_j1, best_j2) = (best(first)?, best(best_j2)?);
    let reference = scenario.manoeuvre.suspension();
    let curves = curves(
        reference,
        &[
            ("best J1", best_j1.x),
            ("best J2", best_j2.x),
            ("Pareto-front mean", design(&means)?),
        ],
    )?;
    let corr = |k: usize| -> Vec<f64> { (0..N_VARIABLES).map(|j| correlation[j][k]).collect() };
    let window = scenario.manoeuvre.window();
    let variables = variables(reference);
    let picks = pick(&scenario.picks, &front, &variables)?;
    let summary = ScenarioSummary {
        scenario: scenario.name.clone(),
        kind: scenario.config.kind.as_str(),
        best_j1,
        best_j2,
        front_size: front.len(),
        gain_mean: named(&means[..N_VARIABLES]),
        gain_std: named(&std_devs[..N_VARIABLES]),
        correlations: Correlations {
            j1: named(&corr(N_VARIABLES)),
            j2: named(&corr(N_VARIABLES + 1)),
            j1_j2: correlation[N_VARIABLES][N_VARIABLES + 1],
        },
        evaluations: result.evaluations,
        infeasible: result.failed_evaluations,
        generations: result.generation,
        termination: result.termination.to_string(),
        knees_m_s: reference.knees(),
        knee_source: scenario.knee_source.as_str(),
        reference: ReferenceSummary {
            rms4_chassis_acceleration_m_s2: scenario.reference.rms4_acceleration,
            rms8_normal_force_n: scenario.reference.rms8_normal_force,
        },
        window_s: [window.0, window.1],
        picks,
    };
    Ok(ScenarioAnalysis {
        variables,
        columns: VARIABLE_NAMES
            .iter()
            .map(|s| s.to_string())
            .chain(["J1".to_string(), "J2".to_string()])
            .collect(),
        scenario,
        front,
        means,
        std_devs,
        correlation,
        curves,
        summary,
    })
}

/// A transferred design's outcome in another scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum TransferOutcome {
    /// Feasible there, with its objectives (against that scenario's reference).
    Feasible {
        /// $J_1$.
        j1: f64,
        /// $J_2$.
        j2: f64,
    },
    /// Infeasible there, with the reason.
    Infeasible {
        /// Why.
        infeasible: String,
    },
}

impl From<Outcome> for TransferOutcome {
    /// The objectives of a feasible run, the reason of an infeasible one.
    fn from(o: Outcome) -> Self {
        match o {
            Outcome::Feasible(o) => TransferOutcome::Feasible { j1: o.j1, j2: o.j2 },
            Outcome::Infeasible(i) => TransferOutcome::Infeasible {
                infeasible: i.to_string(),
            },
        }
    }
}

/// One design of one scenario evaluated in another.
#[derive(Debug, Clone, PartialEq)]
pub struct Transfer {
    /// `<scenario>.best_j1` or `<scenario>.best_j2`.
    pub design_from: String,
    /// The scenario it is evaluated in.
    pub evaluated_in: String,
    /// What it gives there.
    pub outcome: TransferOutcome,
}

/// The cross-scenario analysis (serialises to the summary's `cross_scenario`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrossScenario {
    /// Per scenario, the variables with $|r(x_j, J_1)| >$ [`IMPORTANCE_THRESHOLD`].
    pub important_variables_j1: BTreeMap<String, Vec<&'static str>>,
    /// `a~b`: Pearson of the two scenarios' variable-$J_1$ correlation vectors.
    pub correlation_pattern_agreement: BTreeMap<String, f64>,
    /// `<from>.<best_j1|best_j2> in <to>`: the transfers.
    pub best_designs_elsewhere: BTreeMap<String, TransferOutcome>,
    /// The transfers in order (scenario from, scenario to, best J1 then J2).
    #[serde(skip)]
    pub transfers: Vec<Transfer>,
}

/// Importance, pattern agreement and design transfer across `done` (module docs). Errors:
/// a lower layer's error of a transfer simulation.
pub fn cross_scenario(done: &[ScenarioAnalysis]) -> Result<CrossScenario> {
    let mut out = CrossScenario {
        important_variables_j1: BTreeMap::new(),
        correlation_pattern_agreement: BTreeMap::new(),
        best_designs_elsewhere: BTreeMap::new(),
        transfers: Vec::new(),
    };
    for d in done {
        let v = VARIABLE_NAMES
            .iter()
            .zip(d.corr_j1())
            .filter(|(_, c)| c.abs() > IMPORTANCE_THRESHOLD)
            .map(|(n, _)| *n)
            .collect();
        out.important_variables_j1
            .insert(d.scenario.name.clone(), v);
    }
    for (a, da) in done.iter().enumerate() {
        for (b, db) in done.iter().enumerate() {
            let (na, nb) = (&da.scenario.name, &db.scenario.name);
            if b > a {
                let (x, y): (Vec<f64>, Vec<f64>) = da
                    .corr_j1()
                    .into_iter()
                    .zip(db.corr_j1())
                    .filter(|(p, q)| p.is_finite() && q.is_finite())
                    .unzip();
                let r = core_math::stats::pearson(&x, &y).unwrap_or(f64::NAN);
                out.correlation_pattern_agreement
                    .insert(format!("{na}~{nb}"), r);
            }
            if a == b {
                continue;
            }
            for (what, x) in [
                ("best_j1", &da.summary.best_j1.x),
                ("best_j2", &da.summary.best_j2.x),
            ] {
                let outcome = TransferOutcome::from(
                    db.scenario.manoeuvre.evaluate(x, &db.scenario.reference)?,
                );
                out.best_designs_elsewhere
                    .insert(format!("{na}.{what} in {nb}"), outcome.clone());
                out.transfers.push(Transfer {
                    design_from: format!("{na}.{what}"),
                    evaluated_in: nb.clone(),
                    outcome,
                });
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::DesignSettings;
    use bike_planar::scenario::{ManoeuvreConfig, ManoeuvreKind};
    use optim_nsga2::{Nsga2, Nsga2Settings};

    /// Two short scenarios, a tiny budget: the front is sorted by J1 and carries every
    /// design's side output (no second simulation), the summary's best designs are the
    /// front's extremes, and each scenario's two best designs are transferred to the other
    /// (2 x 2 transfers, in order), with the pattern agreement keyed `a~b`.
    #[test]
    fn front_summary_and_transfers() {
        let quick = |kind| ManoeuvreConfig {
            settle_time: 0.3,
            sample_rate: 200.0,
            whoops_count: 2,
            ..ManoeuvreConfig::new(kind)
        };
        let study = DesignSettings {
            scenarios: vec![
                quick(ManoeuvreKind::Acceleration),
                quick(ManoeuvreKind::Whoops),
            ],
            ..Default::default()
        }
        .check()
        .unwrap();
        let s = Nsga2Settings {
            population_size: 6,
            max_generations: Some(1),
            ..Default::default()
        };
        let nsga2 = Nsga2::new(study.nsga2_settings(&s).check().unwrap());
        let done: Vec<ScenarioAnalysis> =
            (0..2).map(|i| study.optimise(i, &nsga2).unwrap()).collect();
        for a in &done {
            assert!(
                a.front
                    .windows(2)
                    .all(|w| w[0].objectives[0] <= w[1].objectives[0])
            );
            for i in &a.front {
                let o = i.side.unwrap();
                assert_eq!((o.j1, o.j2), (i.objectives[0], i.objectives[1]));
            }
            assert_eq!(a.summary.best_j1.j1, a.front[0].objectives[0]);
            let min_j2 = a
                .front
                .iter()
                .map(|i| i.objectives[1])
                .fold(f64::INFINITY, f64::min);
            assert_eq!(a.summary.best_j2.j2, min_j2);
            assert_eq!(a.summary.front_size, a.front.len());
            assert_eq!(a.columns.len(), N_VARIABLES + 2);
            assert_eq!(a.curves.len(), 4);
            let asf = &a.summary.picks.asf.design;
            assert_eq!(a.front[asf.front_index].objectives, [asf.j1, asf.j2]);
        }
        let cross = cross_scenario(&done).unwrap();
        let names: Vec<(&str, &str)> = cross
            .transfers
            .iter()
            .map(|t| (t.design_from.as_str(), t.evaluated_in.as_str()))
            .collect();
        assert_eq!(
            names,
            [
                ("acceleration.best_j1", "whoops-0.2"),
                ("acceleration.best_j2", "whoops-0.2"),
                ("whoops-0.2.best_j1", "acceleration"),
                ("whoops-0.2.best_j2", "acceleration"),
            ]
        );
        assert_eq!(cross.best_designs_elsewhere.len(), 4);
        assert!(
            cross
                .correlation_pattern_agreement
                .contains_key("acceleration~whoops-0.2")
        );
        assert_eq!(cross.important_variables_j1.len(), 2);
    }
}
