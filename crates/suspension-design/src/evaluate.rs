//! Running chosen designs again (issue 19, `kind = "evaluate"`): a design from a front, a
//! named pick or explicit gains, simulated in a scenario of the study beside the reference
//! design $x = 1$, with its time histories, its indices and its spring and damper curves
//! in dyno form.
//!
//! **Exactly the optimiser's numbers.** A scenario is prepared as the optimisation prepares
//! it ([`DesignStudy::prepare`]: the same knees, the same reference indices) and a design
//! is simulated by the same [`Manoeuvre::simulate`] and scored by the same
//! [`Manoeuvre::objectives`] as [`crate::SuspensionProblem`], so a design read back from a
//! `front.csv` (numbers written in shortest round-trip form) gives its front's $J_1, J_2$
//! bit for bit.
//!
//! **The richer design space** ([`crate::space`], [`crate::richer`]): with the study's
//! `space` on, a design is the ten gains followed by the extra variables; the scenario is
//! prepared on the space's reference suspension ([`DesignStudy::prepare_space`]) and the
//! extras applied by the optimiser's own [`crate::richer::space_manoeuvre`], so a
//! richer-space front row reproduces its $J_1, J_2$ bit for bit too. The damper histories
//! are then the damping force with the extras (`ElementExtras::damping_force`: position
//! factor, friction), the dyno curves each design's own springs and its dampers at
//! mid-stroke ([`crate::space::curves_of`]).
//!
//! **Histories** ([`Histories`]): over the manoeuvre window at the scenario's sample rate,
//! the chassis vertical acceleration $\ddot z_s$ \[m/s^2\], the normal forces $N_f, N_r$
//! \[N\], fork and shock travel \[m\] and velocity \[m/s\] (compression positive), and the
//! force of each spring and damper element at that travel or velocity \[N\]
//! (`Spring::force`, `QuadriLinearDamper::force` of the design's suspension; the fork's on
//! the fork, the shock's on the shock).
//!
//! **Indices**: $J_1, J_2$ (eq. 5.2.8-5.2.9) and, in physical units, rms4 of $\ddot z_s$
//! \[m/s^2\] and rms8 of $N_f + N_r$ \[N\] ([`metrics::means::rms4`],
//! [`metrics::objectives::j2_reference`]).
//!
//! **Dyno form** ([`dyno_curves`]): the curves of [`crate::space::curves`] with travel in
//! mm and velocity in mm/s, force in N, as a damper dyno prints them.
//!
//! **Design fragments**: a design as the TOML table `[[experiment.evaluate.designs]]`
//! with its name and gains, which `evaluate` reads back ([`design_fragment`]), and as a
//! `virtual-experiment` experiment on that suspension ([`virtual_experiment_fragment`]:
//! `bike_planar::experiment::SuspensionDesignConfig`, gains and knees).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use bike_planar::scenario::{
    Design, Manoeuvre, N_VARIABLES, Objectives, Run, Trace, VARIABLE_NAMES,
};
use serde::Serialize;

use crate::error::{Error, Result};
use crate::picks::{PICK_NAMES, PhysicalValue, physical};
use crate::problem::StudyScenario;
use crate::richer::{space_manoeuvre, split_design};
use crate::settings::DesignStudy;
use crate::space::{Curve, SpaceOptions, curves, curves_of, variables};

/// The time histories of one completed run (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Histories {
    /// The simulated signals (time, $\ddot z_s$, $N_f$, $N_r$, travels, velocities, speed).
    pub trace: Trace,
    /// Fork spring force at the fork travel \[N\].
    pub front_spring_force: Vec<f64>,
    /// Fork damper force at the fork velocity \[N\].
    pub front_damper_force: Vec<f64>,
    /// Shock spring force at the shock travel \[N\].
    pub rear_spring_force: Vec<f64>,
    /// Shock damper force at the shock velocity \[N\].
    pub rear_damper_force: Vec<f64>,
}

/// The indices of a feasible design.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Indices {
    /// $J_1$, $J_2$, bottom-outs and stroke used, as the optimiser scores them.
    #[serde(flatten)]
    pub objectives: Objectives,
    /// rms4 of the chassis vertical acceleration \[m/s^2\].
    pub rms4_chassis_acceleration_m_s2: f64,
    /// rms8 of $N_f + N_r$ \[N\].
    pub rms8_normal_force_n: f64,
}

/// What a design gives in a scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum DesignOutcome {
    /// Feasible, with its indices.
    Feasible(Indices),
    /// Infeasible (flip, stroke far exceeded, integration stopped), with the reason.
    Infeasible {
        /// Why.
        infeasible: String,
    },
}

/// One design evaluated in one scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignEvaluation {
    /// The design's name (`reference` for $x = 1$).
    pub name: String,
    /// The gains.
    pub x: Design,
    /// By variable name: gain, physical value, unit.
    pub physical: BTreeMap<&'static str, PhysicalValue>,
    /// The extra variables of the richer design space by name (`p1`, `d1`, `b1`, ...;
    /// [`crate::space::ExtraVariable`]), empty for the plain study.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub extra: BTreeMap<&'static str, f64>,
    /// Indices or the reason it is infeasible.
    pub outcome: DesignOutcome,
    /// The histories of a feasible run.
    #[serde(skip)]
    pub histories: Option<Histories>,
}

/// The designs of one scenario, the reference first.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioEvaluation {
    /// The scenario's name.
    pub scenario: String,
    /// The reference design, then the given ones, in order.
    pub designs: Vec<DesignEvaluation>,
    /// Spring and damper curves of the same designs in dyno form ([`dyno_curves`]).
    pub dyno: Vec<Curve>,
    /// The scenario's knee velocities $[v_1, v_2, v_3, v_4]$ \[m/s\].
    pub knees: [f64; 4],
    /// Whether the designs are plain (the ten gains on the plain reference suspension),
    /// so that a `virtual-experiment` fragment ([`virtual_experiment_fragment`]: gains and
    /// knees only) runs them; false on the richer space (friction, extra variables).
    pub plain: bool,
}

/// Simulates the design `x` (the ten gains, then one value per extra variable of
/// `options`) in `scenario` and scores it against the scenario's reference, as the
/// optimiser does (module docs; the manoeuvre of [`crate::richer::space_manoeuvre`], as
/// [`crate::richer::evaluate_space`]). Errors: the wrong number of values, a gain not
/// finite and > 0, an extra value the elements reject, a lower layer's error.
pub fn evaluate_design(
    scenario: &StudyScenario,
    options: &SpaceOptions,
    name: &str,
    x: &[f64],
) -> Result<DesignEvaluation> {
    let (gains, extra) = split_design(options, x)?;
    let m = space_manoeuvre(scenario, options, extra)?;
    let m: &Manoeuvre = &m;
    let variables = variables(scenario.manoeuvre.suspension());
    let physical = physical(&gains, &variables);
    let (outcome, histories) = match m.simulate(&gains)? {
        Run::Infeasible(i) => (
            DesignOutcome::Infeasible {
                infeasible: i.to_string(),
            },
            None,
        ),
        Run::Completed(trace) => {
            let objectives = m.objectives(&trace, &scenario.reference)?;
            let indices = Indices {
                objectives,
                rms4_chassis_acceleration_m_s2: metrics::means::rms4(&trace.chassis_acceleration)?,
                rms8_normal_force_n: metrics::objectives::j2_reference(
                    &trace.normal_front,
                    &trace.normal_rear,
                )?,
            };
            let s = m.suspension().with_design(&gains)?;
            let map = |v: &[f64], f: &dyn Fn(f64) -> f64| v.iter().map(|&z| f(z)).collect();
            let damping = |e: &bike_planar::suspension::ElementExtras,
                           d: &bike_planar::suspension::QuadriLinearDamper,
                           z: &[f64],
                           v: &[f64]|
             -> Vec<f64> {
                z.iter()
                    .zip(v)
                    .map(|(&z, &v)| e.damping_force(d.force(v), z, v))
                    .collect()
            };
            let h = Histories {
                front_spring_force: map(&trace.front_travel, &|z| s.front_spring.force(z)),
                front_damper_force: damping(
                    &s.extras[0],
                    &s.front_damper,
                    &trace.front_travel,
                    &trace.front_velocity,
                ),
                rear_spring_force: map(&trace.rear_travel, &|z| s.rear_spring.force(z)),
                rear_damper_force: damping(
                    &s.extras[1],
                    &s.rear_damper,
                    &trace.rear_travel,
                    &trace.rear_velocity,
                ),
                trace,
            };
            (DesignOutcome::Feasible(indices), Some(h))
        }
    };
    Ok(DesignEvaluation {
        name: name.to_string(),
        x: gains,
        physical,
        extra: options
            .variables
            .iter()
            .map(|v| v.name)
            .zip(extra.iter().copied())
            .collect(),
        outcome,
        histories,
    })
}

impl DesignStudy {
    /// Scenario `index` prepared as for the optimisation (on the richer space's reference
    /// suspension when `space` is on, [`DesignStudy::prepare_space`]), the reference design
    /// and each of `designs` (name, the ten gains then the space's extra values) evaluated
    /// in it, and their dyno curves. Errors: the scenario cannot be prepared, a design of
    /// the wrong length, a gain not finite and > 0, an extra value the elements reject, a
    /// name used twice or `reference` (the name of $x = 1$).
    pub fn evaluate_designs(
        &self,
        index: usize,
        designs: &[(String, Vec<f64>)],
    ) -> Result<ScenarioEvaluation> {
        let n = N_VARIABLES + self.space.variables.len();
        for (k, (name, x)) in designs.iter().enumerate() {
            if name == "reference" || designs[..k].iter().any(|(m, _)| m == name) {
                return Err(Error::parameter(
                    format!("designs[{k}]"),
                    format!("the name `{name}` is taken (names are unique, `reference` is x = 1)"),
                ));
            }
            if x.len() != n {
                return Err(Error::parameter(
                    format!("designs[{k}].x"),
                    format!(
                        "{} values, expected {n} ({})",
                        x.len(),
                        self.space.names().join(", ")
                    ),
                ));
            }
        }
        let scenario = self.prepare_space(index)?;
        let options = &self.space;
        let reference = options.reference_design();
        let mut out = vec![evaluate_design(
            &scenario,
            options,
            "reference",
            &reference,
        )?];
        for (name, x) in designs {
            out.push(evaluate_design(&scenario, options, name, x)?);
        }
        let base = scenario.manoeuvre.suspension();
        let mut sets = vec![("reference".to_string(), base.clone())];
        for (name, x) in designs {
            let (gains, extra) = split_design(options, x)?;
            let with_extras = space_manoeuvre(&scenario, options, extra)?;
            sets.push((name.clone(), with_extras.suspension().with_design(&gains)?));
        }
        Ok(ScenarioEvaluation {
            scenario: scenario.name.clone(),
            dyno: dyno_form(curves_of(&sets)),
            knees: base.knees(),
            plain: options.is_off(),
            designs: out,
        })
    }
}

/// The spring curves (force against travel, mm) and damper curves (force against velocity,
/// mm/s, +-2000 mm/s) of `reference` and each design, in N: [`curves`] in dyno units.
/// Errors: a gain not finite and > 0.
pub fn dyno_curves(
    reference: &bike_planar::scenario::SuspensionSet,
    designs: &[(&str, Design)],
) -> Result<Vec<Curve>> {
    Ok(dyno_form(curves(reference, designs)?))
}

/// Curves of [`curves_of`] with travel in mm and velocity in mm/s.
fn dyno_form(curves: Vec<Curve>) -> Vec<Curve> {
    curves
        .into_iter()
        .map(|c| Curve {
            x_label: match c.element {
                "spring_front" => "fork travel [mm]",
                "spring_rear" => "shock travel [mm]",
                "damper_front" => "fork velocity [mm/s]",
                _ => "shock velocity [mm/s]",
            },
            x: c.x.iter().map(|v| v * 1000.0).collect(),
            ..c
        })
        .collect()
}

/// The design of row `row` (data rows from 0) of a `front.csv` of the optimisation: the
/// columns `names` in order (the header names them; [`VARIABLE_NAMES`] for the plain study,
/// [`crate::space::SpaceOptions::names`] for the richer space). Errors
/// ([`Error::Parameter`] at `row` or `front`): no such row, a missing column, a value that
/// is not a number.
pub fn design_from_front_csv(text: &str, row: usize, names: &[&str]) -> Result<Vec<f64>> {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| Error::parameter("front", "the file is empty"))?
        .split(',')
        .map(str::trim)
        .collect();
    let columns = names
        .iter()
        .map(|n| {
            header
                .iter()
                .position(|h| h == n)
                .ok_or_else(|| Error::parameter("front", format!("no column `{n}`")))
        })
        .collect::<Result<Vec<usize>>>()?;
    let count = text.lines().filter(|l| !l.trim().is_empty()).count() - 1;
    let line = lines.nth(row).ok_or_else(|| {
        Error::parameter("row", format!("{row}: the front has {count} rows (from 0)"))
    })?;
    let cells: Vec<&str> = line.split(',').map(str::trim).collect();
    columns
        .iter()
        .zip(names)
        .map(|(&c, n)| {
            cells
                .get(c)
                .and_then(|v| v.parse::<f64>().ok())
                .ok_or_else(|| Error::parameter("row", format!("row {row}: `{n}` is not a number")))
        })
        .collect()
}

/// The design (`x`: the gains, and the extra variables of a richer-space summary) of a
/// named design in a scenario's `summary.json` of the optimisation: `best_j1`, `best_j2`,
/// or a pick (`knee`, `asf`, `pseudo_weights`; plain study only). Errors
/// ([`Error::Parameter`] at `pick`): an unknown name, a front without a knee, a summary
/// without that design, fewer than ten numbers.
pub fn design_from_summary(summary: &serde_json::Value, pick: &str) -> Result<Vec<f64>> {
    let node = match pick {
        "best_j1" | "best_j2" => &summary[pick],
        "asf" | "pseudo_weights" => &summary["picks"][pick]["design"],
        "knee" => &summary["picks"]["knee"],
        _ => {
            return Err(Error::parameter(
                "pick",
                format!(
                    "`{pick}`: expected best_j1, best_j2, {}",
                    PICK_NAMES.join(", ")
                ),
            ));
        }
    };
    if node.is_null() {
        return Err(Error::parameter(
            "pick",
            format!(
                "the summary has no `{pick}` design (a front without a knee, or an older summary)"
            ),
        ));
    }
    let x: Vec<f64> = node["x"]
        .as_array()
        .map(|a| a.iter().filter_map(serde_json::Value::as_f64).collect())
        .unwrap_or_default();
    if x.len() < N_VARIABLES {
        return Err(Error::parameter(
            "pick",
            format!(
                "`{pick}`.x has {} numbers, expected at least {N_VARIABLES}",
                x.len()
            ),
        ));
    }
    Ok(x)
}

/// TOML basic-string text of `name` (quotes, backslashes and control characters escaped).
fn toml_string(name: &str) -> String {
    name.chars()
        .flat_map(|c| match c {
            '"' => vec!['\\', '"'],
            '\\' => vec!['\\', '\\'],
            c if c.is_control() => format!("\\u{:04X}", c as u32).chars().collect(),
            c => vec![c],
        })
        .collect()
}

fn toml_array(v: &[f64]) -> String {
    let mut s = String::from("[");
    for (j, v) in v.iter().enumerate() {
        let _ = write!(s, "{}{v:?}", if j > 0 { ", " } else { "" });
    }
    s.push(']');
    s
}

/// A design as a `kind = "virtual-experiment"` experiment (a whole `[[experiment]]` entry
/// named `<name>-virtual`, its `[experiment.virtual-experiment.suspension_design]` table
/// with the gains `x` and the `knees` \[m/s\] of the scenario it was evaluated in;
/// `bike_planar::experiment::SuspensionDesignConfig`), to append to a config: the thesis
/// 3.2 test 1 ride (the virtual experiment's defaults) on that suspension.
pub fn virtual_experiment_fragment(name: &str, x: &Design, knees: &[f64; 4]) -> String {
    let safe: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '-'
            }
        })
        .collect();
    format!(
        "[[experiment]]\nname = \"{}-virtual\"\nkind = \"virtual-experiment\"\n\n[experiment.virtual-experiment.suspension_design]\n# {}\nx = {}\nknees = {}\n",
        toml_string(&safe),
        VARIABLE_NAMES.join(", "),
        toml_array(x),
        toml_array(knees)
    )
}

/// A design as the TOML fragment `evaluate` reads (one `[[experiment.evaluate.designs]]`
/// table: `name` and the values `x` - the ten gains, then the richer space's extra
/// variables - with `names` in a comment, numbers in shortest round-trip form so they read
/// back bit for bit).
pub fn design_fragment(name: &str, x: &[f64], names: &[&str]) -> String {
    format!(
        "[[experiment.evaluate.designs]]\nname = \"{}\"\n# {}\nx = {}\n",
        toml_string(name),
        names.join(", "),
        toml_array(x)
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::DesignSettings;
    use bike_planar::scenario::{ManoeuvreConfig, ManoeuvreKind, REFERENCE_DESIGN};
    use optim_nsga2::{Nsga2, Nsga2Settings};

    fn quick_study() -> DesignStudy {
        DesignSettings {
            scenarios: vec![ManoeuvreConfig {
                settle_time: 0.3,
                sample_rate: 200.0,
                ..ManoeuvreConfig::new(ManoeuvreKind::Acceleration)
            }],
            ..Default::default()
        }
        .check()
        .unwrap()
    }

    /// The check: every design of a front, evaluated again, gives its front's J1
    /// and J2 bit for bit; so do its gains read back from the CSV text of the front and
    /// from the TOML fragment. The reference gives exactly 1, 1; the histories and element
    /// forces have one value per sample.
    #[test]
    fn front_designs_reproduce_their_objectives_exactly() {
        let study = quick_study();
        let s = Nsga2Settings {
            population_size: 6,
            max_generations: Some(1),
            ..Default::default()
        };
        let a = study
            .optimise(0, &Nsga2::new(study.nsga2_settings(&s).check().unwrap()))
            .unwrap();
        let mut designs = Vec::new();
        let mut csv = VARIABLE_NAMES.join(",") + ",J1,J2\n";
        for (k, i) in a.front.iter().enumerate() {
            designs.push((format!("front {k}"), i.x.clone()));
            let row: Vec<String> =
                i.x.iter()
                    .chain(&i.objectives)
                    .map(|v| format!("{v}"))
                    .collect();
            csv += &(row.join(",") + "\n");
        }
        let e = study.evaluate_designs(0, &designs).unwrap();
        assert_eq!(e.designs.len(), a.front.len() + 1);
        let j = |d: &DesignEvaluation| match &d.outcome {
            DesignOutcome::Feasible(i) => [i.objectives.j1, i.objectives.j2],
            DesignOutcome::Infeasible { infeasible } => panic!("{infeasible}"),
        };
        assert_eq!(j(&e.designs[0]), [1.0, 1.0]);
        for (k, i) in a.front.iter().enumerate() {
            assert_eq!(j(&e.designs[k + 1]).to_vec(), i.objectives, "front row {k}");
            let x = design_from_front_csv(&csv, k, &VARIABLE_NAMES).unwrap();
            assert_eq!(x, i.x);
            let frag: toml::Value =
                toml::from_str(&design_fragment("a \"b\"", &x, &VARIABLE_NAMES)).unwrap();
            let back = &frag["experiment"]["evaluate"]["designs"][0];
            assert_eq!(back["name"].as_str(), Some("a \"b\""));
            let xs: Vec<f64> = back["x"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_float().unwrap())
                .collect();
            assert_eq!(xs, i.x);
            let knees = bike_planar::scenario::SuspensionSet::reference(&study.bike).knees();
            let x: Design = x.as_slice().try_into().unwrap();
            let ve: toml::Value =
                toml::from_str(&virtual_experiment_fragment("front 0", &x, &knees)).unwrap();
            let table = &ve["experiment"][0]["virtual-experiment"]["suspension_design"];
            let back: bike_planar::experiment::SuspensionDesignConfig =
                table.clone().try_into().unwrap();
            assert_eq!((back.x, back.knees), (x, Some(knees)));
            assert_eq!(
                ve["experiment"][0]["name"].as_str(),
                Some("front-0-virtual")
            );
        }
        let h = e.designs[1].histories.as_ref().unwrap();
        let n = h.trace.t.len();
        assert!(n > 10);
        assert_eq!(
            (h.front_spring_force.len(), h.rear_damper_force.len()),
            (n, n)
        );
        assert_eq!(e.dyno.len(), 4);
        assert_eq!(e.dyno[2].x[200], 2000.0);
        assert_eq!(e.dyno[0].forces.len(), a.front.len() + 1);
        // the summary's named designs
        let summary = serde_json::to_value(&a.summary).unwrap();
        assert_eq!(
            design_from_summary(&summary, "best_j1").unwrap(),
            a.summary.best_j1.x
        );
        assert_eq!(
            design_from_summary(&summary, "asf").unwrap(),
            a.summary.picks.asf.design.x
        );
        assert!(design_from_summary(&summary, "median").is_err());
        assert!(design_from_front_csv(&csv, a.front.len(), &VARIABLE_NAMES).is_err());
        assert!(design_from_front_csv("J1,J2\n1,1\n", 0, &VARIABLE_NAMES).is_err());
        // names are unique and `reference` is taken; ten values for the plain study
        let one = REFERENCE_DESIGN.to_vec();
        let twice = [
            ("a".to_string(), one.clone()),
            ("a".to_string(), one.clone()),
        ];
        assert!(study.evaluate_designs(0, &twice).is_err());
        assert!(
            study
                .evaluate_designs(0, &[("reference".into(), one.clone())])
                .is_err()
        );
        let mut long = one;
        long.push(1.0);
        match study.evaluate_designs(0, &[("long".into(), long)]) {
            Err(Error::Parameter { key, .. }) => assert_eq!(key, "designs[0].x"),
            other => panic!("{other:?}"),
        }
        assert!(e.designs.iter().all(|d| d.extra.is_empty()));
    }

    /// Issue 19's check on the richer space: every design of a richer-space front (ten
    /// gains plus progressive ends, position damping and inerters, with friction in the
    /// reference suspension), evaluated again - as given, read back from the front's CSV
    /// text and from its TOML fragment - gives its front's J1 and J2 bit for bit; the
    /// reference design of the space gives exactly 1, 1; the extras are reported by name.
    #[test]
    fn richer_space_front_designs_reproduce_their_objectives_exactly() {
        use crate::richer::analyse_space;
        use crate::space::{FrictionSettings, SpaceSettings};
        let study = DesignSettings {
            scenarios: vec![ManoeuvreConfig {
                settle_time: 0.3,
                sample_rate: 200.0,
                ..ManoeuvreConfig::new(ManoeuvreKind::Braking)
            }],
            space: SpaceSettings {
                friction: Some(FrictionSettings::default()),
                progressive_range: Some(0.5),
                position_damping_range: Some(0.5),
                inerter_max_kg: Some([10.0, 50.0]),
            },
            ..Default::default()
        }
        .check()
        .unwrap();
        let names = study.space.names();
        assert_eq!(names.len(), 16);
        let s = study.space_nsga2_settings(&Nsga2Settings {
            population_size: 6,
            max_generations: Some(1),
            ..Default::default()
        });
        let nsga2 = Nsga2::new(s.check().unwrap());
        let sc = study.prepare_space(0).unwrap();
        let r = nsga2.run(&study.space_problem(&sc)).unwrap();
        let f = analyse_space(&sc, &study.space, &r).unwrap();
        // the front's CSV as the optimise kind writes it: the variables, then J1, J2
        let mut csv = names.join(",") + ",J1,J2\n";
        let mut designs = Vec::new();
        for (k, i) in f.front.iter().enumerate() {
            assert_eq!(i.x.len(), 16);
            let row: Vec<String> =
                i.x.iter()
                    .chain(&i.objectives)
                    .map(|v| format!("{v}"))
                    .collect();
            csv += &(row.join(",") + "\n");
            designs.push((format!("front {k}"), i.x.clone()));
        }
        let mut read_back = Vec::new();
        for (k, i) in f.front.iter().enumerate() {
            let x = design_from_front_csv(&csv, k, &names).unwrap();
            assert_eq!(x, i.x, "row {k}");
            let frag: toml::Value =
                toml::from_str(&design_fragment(&format!("toml {k}"), &x, &names)).unwrap();
            let xs: Vec<f64> = frag["experiment"]["evaluate"]["designs"][0]["x"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_float().unwrap())
                .collect();
            assert_eq!(xs, i.x);
            read_back.push((format!("toml {k}"), xs));
        }
        designs.extend(read_back);
        let e = study.evaluate_designs(0, &designs).unwrap();
        let j = |d: &DesignEvaluation| match &d.outcome {
            DesignOutcome::Feasible(i) => [i.objectives.j1, i.objectives.j2],
            DesignOutcome::Infeasible { infeasible } => panic!("{infeasible}"),
        };
        assert_eq!(j(&e.designs[0]), [1.0, 1.0]);
        let n = f.front.len();
        for (k, i) in f.front.iter().enumerate() {
            for d in [&e.designs[1 + k], &e.designs[1 + n + k]] {
                assert_eq!(
                    j(d).map(f64::to_bits).to_vec(),
                    i.objectives.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    "{}",
                    d.name
                );
                assert_eq!(d.extra.len(), 6);
                assert_eq!(d.extra["b1"], i.x[14]);
            }
        }
        // the dyno curves carry each design's own spring (progressive end) and the
        // friction of the reference suspension (a damper at rest still pulls F_c tanh 0 = 0)
        assert_eq!(e.dyno[0].forces.len(), 2 * n + 1);
        assert_eq!(e.dyno[2].forces[0].1[100], 0.0);
        assert!(e.dyno[2].forces[0].1[200] > 0.0);
        // the wrong number of values names the design
        match study.evaluate_designs(0, &[("short".into(), vec![1.0; N_VARIABLES])]) {
            Err(Error::Parameter { key, message }) => {
                assert_eq!(key, "designs[0].x");
                assert!(message.contains("expected 16"), "{message}");
            }
            other => panic!("{other:?}"),
        }
    }
}
