//! The optimisation on the richer design space (issue 19 item 5, thesis 6.2): the ten gains
//! plus the extra variables of [`crate::space::SpaceOptions`] (progressive spring ends,
//! position-dependent damping, inerters) on a reference suspension that may carry friction,
//! and the question the thesis asks of it - does it change the conflict between whoops and
//! braking/acceleration?
//!
//! [`SpaceProblem`] evaluates $x = [k_1, k_2, c_1..c_8, \text{extras}]$: the extras build
//! the suspension ([`crate::space::SpaceOptions::apply`]), the manoeuvre runs the ten gains
//! on it exactly as [`crate::SuspensionProblem`] does (objectives $[J_1, J_2]$ against the
//! scenario's reference design, the bottom-out constraint, infeasible runs as failed
//! evaluations). [`analyse_space`] keeps each front (sorted by $J_1$), its extremes and
//! means; [`space_transfers`] runs each scenario's best-$J_1$ and best-$J_2$ designs in
//! every other scenario - the same transfer measure as [`crate::cross_scenario`], so the
//! numbers compare with the plain run's directly - and [`front_transfers`] each whole
//! front (mean and worst objectives there, designs worse than the reference), which does
//! not hang on the two extremes of a front.

use bike_planar::scenario::{Design, Manoeuvre, N_VARIABLES, Objectives, Outcome};
use optim_nsga2::{EvaluationError, Individual, Nsga2Result, Problem};
use serde::Serialize;

use crate::analysis::TransferOutcome;
use crate::error::{Error, Result};
use crate::problem::StudyScenario;
use crate::settings::DesignStudy;
use crate::space::SpaceOptions;

impl DesignStudy {
    /// Scenario `index` prepared on the space's reference suspension (with its friction,
    /// if any; knees and reference indices as [`DesignStudy::prepare`]).
    pub fn prepare_space(&self, index: usize) -> Result<StudyScenario> {
        let study = DesignStudy {
            suspension: self.space.reference_suspension(&self.suspension),
            ..self.clone()
        };
        study.prepare(index)
    }

    /// The NSGA-II settings of the richer study: [`DesignStudy::nsga2_settings`] with the
    /// seeded reference design (`seed_reference`) extended by the extras' reference values.
    pub fn space_nsga2_settings(
        &self,
        base: &optim_nsga2::Nsga2Settings,
    ) -> optim_nsga2::Nsga2Settings {
        let mut s = self.nsga2_settings(base);
        let reference = self.space.reference_design();
        if self.seed_reference
            && let Some(x) = s.initial_designs.last_mut()
        {
            *x = reference;
        }
        s
    }

    /// The NSGA-II problem of a scenario prepared by [`DesignStudy::prepare_space`].
    pub fn space_problem<'a>(&'a self, scenario: &'a StudyScenario) -> SpaceProblem<'a> {
        SpaceProblem {
            scenario,
            options: &self.space,
            bounds: self.space.bounds(&self.bounds),
            max_bottom_outs: self.max_bottom_outs,
        }
    }
}

/// The gains and the extra values of `x` (ten gains, then one value per
/// [`SpaceOptions::variables`]). Errors: a design of the wrong length.
pub fn split_design<'x>(options: &SpaceOptions, x: &'x [f64]) -> Result<(Design, &'x [f64])> {
    let n = N_VARIABLES + options.variables.len();
    if x.len() != n {
        return Err(Error::parameter(
            "x",
            format!("{} values, expected {n}", x.len()),
        ));
    }
    let (gains, extra) = x.split_at(N_VARIABLES);
    let d: Design = gains
        .try_into()
        .map_err(|_| Error::parameter("x", "ten gains expected"))?;
    Ok((d, extra))
}

/// The manoeuvre of `scenario` with the extra values `extra` applied to its suspension
/// ([`SpaceOptions::apply`]); the scenario's own manoeuvre (borrowed, bit for bit the
/// plain study) when the space has no extra variables. The ten gains are applied by the
/// manoeuvre's run. Errors: a value the elements reject, a lower layer's error.
pub fn space_manoeuvre<'s>(
    scenario: &'s StudyScenario,
    options: &SpaceOptions,
    extra: &[f64],
) -> Result<std::borrow::Cow<'s, Manoeuvre>> {
    if options.variables.is_empty() {
        return Ok(std::borrow::Cow::Borrowed(&scenario.manoeuvre));
    }
    let sus = options.apply(scenario.manoeuvre.suspension(), extra)?;
    Ok(std::borrow::Cow::Owned(
        scenario.manoeuvre.with_suspension(sus)?,
    ))
}

/// Runs the gains and extras `x` in `scenario` (module docs). Errors: a design of the
/// wrong length or with an invalid value, a lower layer's error.
pub fn evaluate_space(
    scenario: &StudyScenario,
    options: &SpaceOptions,
    x: &[f64],
) -> Result<Outcome> {
    let (d, extra) = split_design(options, x)?;
    Ok(space_manoeuvre(scenario, options, extra)?.evaluate(&d, &scenario.reference)?)
}

/// A scenario's design evaluation on the richer space as an [`optim_nsga2::Problem`].
#[derive(Debug, Clone)]
pub struct SpaceProblem<'a> {
    /// The scenario (prepared with [`DesignStudy::prepare_space`]).
    pub scenario: &'a StudyScenario,
    /// The space.
    pub options: &'a SpaceOptions,
    /// Bounds of the gains, then of the extra variables.
    pub bounds: Vec<(f64, f64)>,
    /// The bottom-out constraint, if any.
    pub max_bottom_outs: Option<usize>,
}

impl Problem for SpaceProblem<'_> {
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
        let outcome = evaluate_space(self.scenario, self.options, x)
            .map_err(|e| EvaluationError::new(e.to_string()))?;
        crate::problem::score(outcome, self.max_bottom_outs, f, g)
    }
}

/// A design of the richer space with its objectives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpaceDesign {
    /// $J_1$.
    pub j1: f64,
    /// $J_2$.
    pub j2: f64,
    /// The variables (gains, then extras).
    pub x: Vec<f64>,
}

/// One scenario's front on the richer space.
#[derive(Debug, Clone, Serialize)]
pub struct SpaceFront {
    /// The scenario's name.
    pub scenario: String,
    /// Variable names (gains, then extras).
    pub variables: Vec<&'static str>,
    /// Least $J_1$ on the front.
    pub best_j1: SpaceDesign,
    /// Least $J_2$ on the front.
    pub best_j2: SpaceDesign,
    /// Designs on the front.
    pub front_size: usize,
    /// Mean of each variable over the front.
    pub mean: Vec<f64>,
    /// Evaluations made.
    pub evaluations: usize,
    /// Failed (infeasible) evaluations.
    pub infeasible: usize,
    /// The feasible first front sorted by $J_1$.
    #[serde(skip)]
    pub front: Vec<Individual<Objectives>>,
}

/// The front of `result` (the run on `scenario`). Errors: [`Error::EmptyFront`].
pub fn analyse_space(
    scenario: &StudyScenario,
    options: &SpaceOptions,
    result: &Nsga2Result<Objectives>,
) -> Result<SpaceFront> {
    let (front, best2) = crate::analysis::sorted_front(result)?;
    let (first, best2) = (&front[0], &front[best2]);
    let d = |i: &Individual<Objectives>| SpaceDesign {
        j1: i.objectives[0],
        j2: i.objectives[1],
        x: i.x.clone(),
    };
    let n = first.x.len();
    let mean = (0..n)
        .map(|j| front.iter().map(|i| i.x[j]).sum::<f64>() / front.len() as f64)
        .collect();
    Ok(SpaceFront {
        scenario: scenario.name.clone(),
        variables: options.names(),
        best_j1: d(first),
        best_j2: d(best2),
        front_size: front.len(),
        mean,
        evaluations: result.evaluations,
        infeasible: result.failed_evaluations,
        front,
    })
}

/// Every ordered pair (front of scenario $a$, scenario $b$), $a \ne b$, $a$ outer (`done[i]`
/// the front of `scenarios[i]`). Errors: the two slices of different lengths.
fn ordered_pairs<'a>(
    scenarios: &'a [StudyScenario],
    done: &'a [SpaceFront],
) -> Result<Vec<(&'a SpaceFront, &'a StudyScenario)>> {
    if scenarios.len() != done.len() {
        return Err(Error::parameter(
            "scenarios",
            "one front per scenario expected",
        ));
    }
    Ok(done
        .iter()
        .enumerate()
        .flat_map(|(a, fa)| {
            scenarios
                .iter()
                .enumerate()
                .filter(move |(b, _)| *b != a)
                .map(move |(_, sb)| (fa, sb))
        })
        .collect())
}

/// One design run in another scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpaceTransfer {
    /// `<scenario>.best_j1` or `<scenario>.best_j2`.
    pub design_from: String,
    /// The scenario it was run in.
    pub evaluated_in: String,
    /// Its objectives there.
    pub outcome: TransferOutcome,
}

/// Each scenario's best-$J_1$ and best-$J_2$ designs in every other scenario (`done[i]` the
/// front of `scenarios[i]`). Errors: the two slices of different lengths, a lower layer's
/// error.
pub fn space_transfers(
    scenarios: &[StudyScenario],
    done: &[SpaceFront],
    options: &SpaceOptions,
) -> Result<Vec<SpaceTransfer>> {
    let mut out = Vec::new();
    for (fa, sb) in ordered_pairs(scenarios, done)? {
        for (what, x) in [("best_j1", &fa.best_j1.x), ("best_j2", &fa.best_j2.x)] {
            out.push(SpaceTransfer {
                design_from: format!("{}.{what}", fa.scenario),
                evaluated_in: sb.name.clone(),
                outcome: TransferOutcome::from(evaluate_space(sb, options, x)?),
            });
        }
    }
    Ok(out)
}

/// A whole front run in another scenario: how much of it keeps its gains there (a measure
/// of the conflict that does not hang on the two extremes of a thin front).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrontTransfer {
    /// The scenario whose front is run.
    pub front_of: String,
    /// The scenario it is run in.
    pub evaluated_in: String,
    /// Designs on that front.
    pub designs: usize,
    /// Of them, infeasible in `evaluated_in`.
    pub infeasible: usize,
    /// Mean $J_1$ of the feasible ones there (NaN when none).
    pub mean_j1: f64,
    /// Mean $J_2$ there.
    pub mean_j2: f64,
    /// Largest $J_1$ there.
    pub worst_j1: f64,
    /// Largest $J_2$ there.
    pub worst_j2: f64,
    /// Feasible designs worse than the reference there in $J_1$ or $J_2$ ($J > 1$).
    pub worse_than_reference: usize,
}

/// Every scenario's whole front run in every other scenario ([`FrontTransfer`]; `done[i]`
/// the front of `scenarios[i]`). Errors: the two slices of different lengths, a lower
/// layer's error.
pub fn front_transfers(
    scenarios: &[StudyScenario],
    done: &[SpaceFront],
    options: &SpaceOptions,
) -> Result<Vec<FrontTransfer>> {
    let mut out = Vec::new();
    for (fa, sb) in ordered_pairs(scenarios, done)? {
        let mut js = Vec::new();
        let mut infeasible = 0;
        for i in &fa.front {
            match evaluate_space(sb, options, &i.x)? {
                Outcome::Feasible(o) => js.push((o.j1, o.j2)),
                Outcome::Infeasible(_) => infeasible += 1,
            }
        }
        let n = js.len() as f64;
        let (mean_j1, mean_j2) = if js.is_empty() {
            (f64::NAN, f64::NAN)
        } else {
            (
                js.iter().map(|j| j.0).sum::<f64>() / n,
                js.iter().map(|j| j.1).sum::<f64>() / n,
            )
        };
        out.push(FrontTransfer {
            front_of: fa.scenario.clone(),
            evaluated_in: sb.name.clone(),
            designs: fa.front.len(),
            infeasible,
            mean_j1,
            mean_j2,
            worst_j1: js.iter().map(|j| j.0).fold(f64::NAN, f64::max),
            worst_j2: js.iter().map(|j| j.1).fold(f64::NAN, f64::max),
            worse_than_reference: js.iter().filter(|j| j.0 > 1.0 || j.1 > 1.0).count(),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::DesignSettings;
    use crate::space::{FrictionSettings, SpaceSettings};
    use bike_planar::scenario::{ManoeuvreConfig, ManoeuvreKind};

    fn quick(kind: ManoeuvreKind) -> ManoeuvreConfig {
        ManoeuvreConfig {
            settle_time: 0.3,
            sample_rate: 200.0,
            whoops_count: 3,
            ..ManoeuvreConfig::new(kind)
        }
    }

    /// Issue 19's check: position dependence off (d = 0), inerters zero and progressive
    /// gains 1 reproduce today's results bit for bit - the reference design gives J1 = J2
    /// = 1 exactly and a non-reference design the plain problem's objectives and side
    /// output exactly; an extra variable away from its reference changes the result.
    #[test]
    fn extras_at_reference_reproduce_the_plain_study_bit_for_bit() {
        for kind in [ManoeuvreKind::Braking, ManoeuvreKind::Whoops] {
            let plain = DesignSettings {
                scenarios: vec![quick(kind)],
                ..Default::default()
            };
            let rich = DesignSettings {
                space: SpaceSettings {
                    progressive_range: Some(0.5),
                    position_damping_range: Some(0.5),
                    inerter_max_kg: Some([20.0, 200.0]),
                    ..Default::default()
                },
                ..plain.clone()
            };
            let (ps, rs) = (plain.check().unwrap(), rich.check().unwrap());
            assert_eq!(rs.space.variables.len(), 6);
            let (psc, rsc) = (ps.prepare(0).unwrap(), rs.prepare_space(0).unwrap());
            assert_eq!(psc.reference, rsc.reference);
            let (pp, rp) = (ps.problem(&psc), rs.space_problem(&rsc));
            assert_eq!(rp.bounds().len(), 16);
            let x: Vec<f64> = vec![1.05, 0.95, 0.9, 1.1, 0.85, 1.15, 1.2, 0.8, 0.95, 1.05];
            let mut xr = x.clone();
            xr.extend(rs.space.reference_design()[N_VARIABLES..].iter());
            assert_eq!(&xr[N_VARIABLES..], &[1.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
            let (mut fp, mut fr, mut g) = ([0.0; 2], [0.0; 2], [0.0; 0]);
            let sp = pp.evaluate(&x, &mut fp, &mut g).unwrap();
            let sr = rp.evaluate(&xr, &mut fr, &mut g).unwrap();
            assert_eq!(fp.map(f64::to_bits), fr.map(f64::to_bits), "{kind:?}");
            assert_eq!(sp, sr);
            let reference = rs.space.reference_design();
            rp.evaluate(&reference, &mut fr, &mut g).unwrap();
            assert_eq!(fr, [1.0, 1.0]);
            // the progressive end acts only beyond 2/3 of the stroke (not reached in
            // these short runs): p1 changes the curve there
            let sus = rs
                .space
                .apply(rsc.manoeuvre.suspension(), &[1.4, 1.0, 0.0, 0.0, 0.0, 0.0])
                .unwrap();
            let full = |s: &bike_planar::scenario::SuspensionSet| s.front_spring.force(0.3);
            let base = rsc.manoeuvre.suspension();
            // eq. 5.2.1 reference: F_M = 5/3 k z_M, so the end adds 0.4 x 2/3 k z_M more
            let k_zm = 9800.0 * 0.3;
            assert!((full(&sus) - full(base) - 0.4 * 2.0 / 3.0 * k_zm).abs() < 1e-9);
            assert_eq!(sus.front_spring.force(0.1), base.front_spring.force(0.1));
            // each damping or inerter extra away from its reference moves the objectives
            for (k, v) in [(12, 0.3), (13, -0.3), (14, 10.0), (15, 100.0)] {
                let mut y = xr.clone();
                y[k] = v;
                rp.evaluate(&y, &mut fr, &mut g).unwrap();
                assert_ne!(fr, fp, "variable {k}");
            }
            assert!(rp.evaluate(&x, &mut fr, &mut g).is_err()); // too short
        }
    }

    /// Friction of 0 N in both elements is the plain study (the term adds +-0 to the
    /// damper force, which leaves it as it is); friction on changes the reference run, and
    /// the reference design is still exactly J = 1 (the normalisation is the reference
    /// with friction).
    #[test]
    fn friction_moves_the_reference_and_normalises_to_one() {
        let plain = DesignSettings {
            scenarios: vec![quick(ManoeuvreKind::Braking)],
            ..Default::default()
        };
        let zero = DesignSettings {
            space: SpaceSettings {
                friction: Some(FrictionSettings {
                    fork_n: 0.0,
                    shock_n: 0.0,
                    ..Default::default()
                }),
                ..Default::default()
            },
            ..plain.clone()
        };
        let on = DesignSettings {
            space: SpaceSettings {
                friction: Some(FrictionSettings::default()),
                ..Default::default()
            },
            ..plain.clone()
        };
        let p = plain.check().unwrap().prepare(0).unwrap();
        let z = zero.check().unwrap().prepare_space(0).unwrap();
        assert_eq!(p.reference, z.reference);
        let study = on.check().unwrap();
        let f = study.prepare_space(0).unwrap();
        assert_ne!(p.reference, f.reference);
        let (mut obj, mut g) = ([0.0; 2], [0.0; 0]);
        study
            .space_problem(&f)
            .evaluate(&[1.0; N_VARIABLES], &mut obj, &mut g)
            .unwrap();
        assert_eq!(obj, [1.0, 1.0]);
    }

    /// A tiny run on two scenarios with an inerter variable: the front's extremes and
    /// means over 12 variables, the transfers of the extremes (2 per ordered pair) and of
    /// each whole front (one row per ordered pair, counts within the front's size).
    #[test]
    fn fronts_and_transfers_on_the_richer_space() {
        use optim_nsga2::{Nsga2, Nsga2Settings};
        let study = DesignSettings {
            scenarios: vec![
                quick(ManoeuvreKind::Braking),
                quick(ManoeuvreKind::Acceleration),
            ],
            space: SpaceSettings {
                inerter_max_kg: Some([10.0, 50.0]),
                ..Default::default()
            },
            seed_reference: true,
            ..Default::default()
        }
        .check()
        .unwrap();
        let s = study.space_nsga2_settings(&Nsga2Settings {
            population_size: 4,
            max_generations: Some(1),
            ..Default::default()
        });
        assert_eq!(s.initial_designs, vec![study.space.reference_design()]);
        let nsga2 = Nsga2::new(s.check().unwrap());
        let (mut scs, mut fronts) = (Vec::new(), Vec::new());
        for i in 0..2 {
            let sc = study.prepare_space(i).unwrap();
            let r = nsga2.run(&study.space_problem(&sc)).unwrap();
            let f = analyse_space(&sc, &study.space, &r).unwrap();
            assert_eq!(f.variables.len(), 12);
            assert_eq!(f.mean.len(), 12);
            assert!(f.best_j1.j1 <= f.best_j2.j1 && f.best_j2.j2 <= f.best_j1.j2);
            scs.push(sc);
            fronts.push(f);
        }
        let t = space_transfers(&scs, &fronts, &study.space).unwrap();
        assert_eq!(t.len(), 4);
        assert_eq!(t[0].design_from, "braking.best_j1");
        let w = front_transfers(&scs, &fronts, &study.space).unwrap();
        assert_eq!(w.len(), 2);
        for (row, f) in w.iter().zip(&fronts) {
            assert_eq!(row.designs, f.front_size);
            assert!(row.infeasible + row.worse_than_reference <= row.designs);
            assert!(row.worst_j1 >= row.mean_j1 && row.worst_j2 >= row.mean_j2);
        }
        assert!(front_transfers(&scs[..1], &fronts, &study.space).is_err());
    }

    /// Every option's rule, with its dotted key.
    #[test]
    fn space_rules_reject_with_keys() {
        let bad = |s: SpaceSettings| match s.check() {
            Err(Error::Parameter { key, .. }) => key,
            other => panic!("{other:?}"),
        };
        assert_eq!(
            bad(SpaceSettings {
                progressive_range: Some(0.0),
                ..Default::default()
            }),
            "space.progressive_range"
        );
        assert_eq!(
            bad(SpaceSettings {
                position_damping_range: Some(1.5),
                ..Default::default()
            }),
            "space.position_damping_range"
        );
        assert_eq!(
            bad(SpaceSettings {
                inerter_max_kg: Some([10.0, -1.0]),
                ..Default::default()
            }),
            "space.inerter_max_kg[1]"
        );
        assert_eq!(
            bad(SpaceSettings {
                friction: Some(FrictionSettings {
                    velocity_scale_m_s: 0.0,
                    ..Default::default()
                }),
                ..Default::default()
            }),
            "space.friction.velocity_scale_m_s"
        );
        assert!(SpaceSettings::default().is_off());
        assert!(SpaceSettings::default().check().unwrap().is_off());
    }
}
