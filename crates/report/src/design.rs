//! The files of the chapter-5 suspension study ([`suspension_design`]). Per scenario
//! ([`scenario_artifacts`], in the scenario's folder): `front.csv` (the designs of the
//! first front with $J_1$, $J_2$, bottom-outs and the stroke used), `front.svg`,
//! `correlation.csv` and `correlation.svg` (the Pearson matrix of variables and
//! objectives over the front, 5.3), `gains.csv` (each gain's meaning, reference value and
//! unit, and its mean and spread over the front in gain and physical units), and the spring
//! and damper curves (`spring_front.csv/.svg`, ...). Across the scenarios
//! ([`cross_artifacts`]): `fronts.svg` (Fig. 5.3.4), `cross_correlations.csv` (each
//! variable's correlation with $J_1$ and $J_2$ per scenario) and `cross_evaluation.csv`
//! (each scenario's best designs evaluated in the others). For the all-scenarios run
//! ([`give_up_artifacts`], in its `combined/` folder): `give_up.csv` and `give_up.svg`, what
//! each scenario gives up for the combined pick. For the richer-space study
//! ([`suspension_design::richer`]): per scenario [`space_scenario_artifacts`]
//! (`population.csv`, `front.csv`: the ten gains and the extra variables, `J1`, `J2`), across
//! the scenarios [`space_cross_artifacts`] (`transfers.csv`: each scenario's best designs run
//! in the others; `front_transfers.csv`: each whole front run in the others).

use bike_planar::scenario::{Objectives, VARIABLE_NAMES};
use optim_nsga2::Individual;
use suspension_design::analysis::TransferOutcome;
use suspension_design::richer::{FrontTransfer, SpaceFront, SpaceTransfer};
use suspension_design::{CrossScenario, ScenarioAnalysis};

use crate::{Artifacts, Figure, FrontView, Plot, Series, Table, View};

/// The files of one scenario (see the module docs).
pub fn scenario_artifacts(a: &ScenarioAnalysis) -> Artifacts {
    let name = &a.scenario.name;
    let front = &a.front;
    let side = |f: fn(&Objectives) -> f64| -> Vec<f64> {
        front
            .iter()
            .map(|i| i.side.as_ref().map_or(f64::NAN, f))
            .collect()
    };
    let at = |v: &[f64], j: usize| v.get(j).copied().unwrap_or(f64::NAN);
    let mut ft = Table::new();
    for (j, n) in VARIABLE_NAMES.iter().enumerate() {
        ft = ft.column(n, front.iter().map(|i| at(&i.x, j)).collect());
    }
    let ft = ft
        .column("J1", front.iter().map(|i| at(&i.objectives, 0)).collect())
        .column("J2", front.iter().map(|i| at(&i.objectives, 1)).collect())
        .column("bottom_outs", side(|o| o.bottom_outs as f64))
        .column("front_stroke_used", side(|o| o.front_stroke_used))
        .column("rear_stroke_used", side(|o| o.rear_stroke_used));
    let front_plot = Plot::new(
        &format!("{name}: Pareto front (J < 1 improves on the reference)"),
        "J1 (comfort, rms4 of chassis vertical acceleration / reference)",
        "J2 (road holding, rms8 of Nf + Nr / reference)",
    )
    .with(Series::points(
        "front",
        front
            .iter()
            .map(|i| (at(&i.objectives, 0), at(&i.objectives, 1)))
            .collect(),
    ))
    .with(Series::points("reference design", vec![(1.0, 1.0)]));
    let mut correlation = Table::new().text_column("variable", a.columns.clone());
    for (j, c) in a.columns.iter().enumerate() {
        correlation = correlation.column(c, a.correlation.iter().map(|r| at(r, j)).collect());
    }
    let v = &a.variables;
    let gains = Table::new()
        .text_column("variable", v.iter().map(|v| v.name.to_string()).collect())
        .text_column("meaning", v.iter().map(|v| v.meaning.clone()).collect())
        .column(
            "reference_value",
            v.iter().map(|v| v.reference_value).collect(),
        )
        .text_column("unit", v.iter().map(|v| v.unit.to_string()).collect())
        .column("mean_gain", (0..v.len()).map(|j| at(&a.means, j)).collect())
        .column(
            "std_gain",
            (0..v.len()).map(|j| at(&a.std_devs, j)).collect(),
        )
        .column(
            "mean_value",
            v.iter()
                .enumerate()
                .map(|(j, v)| at(&a.means, j) * v.reference_value)
                .collect(),
        );
    let mut out = Artifacts::new()
        .table("front.csv", ft)
        .figure("front.svg", front_plot)
        .table("correlation.csv", correlation)
        .figure(
            "correlation.svg",
            Figure::Heatmap {
                title: format!("{name}: correlation over the front"),
                names: a.columns.clone(),
                matrix: a.correlation.clone(),
            },
        )
        .table("gains.csv", gains);
    for c in &a.curves {
        let mut t = Table::new().column("x", c.x.clone());
        let mut plot = Plot::new(
            &format!("{name}: {} (force)", c.element),
            c.x_label,
            "force [N]",
        );
        for (n, f) in &c.forces {
            plot = plot.with(Series::line(
                n,
                c.x.iter().copied().zip(f.iter().copied()).collect(),
            ));
            t = t.column(&n.replace(' ', "_"), f.clone());
        }
        out = out
            .table(format!("{}.csv", c.element), t)
            .figure(format!("{}.svg", c.element), plot);
    }
    out.view("front explorer", View::Front(front_view(a)))
}

/// Every `CURVE_STEP`-th point of a spring or damper curve in the front explorer (201
/// points per curve: 41 are smooth at that size and keep the page small).
const CURVE_STEP: usize = 5;

/// The front explorer of a scenario: gains and objectives of every design of the front,
/// and per design its spring and damper curves beside the reference's.
fn front_view(a: &ScenarioAnalysis) -> FrontView {
    let at = |v: &[f64], j: usize| v.get(j).copied().unwrap_or(f64::NAN);
    let reference = a.scenario.manoeuvre.suspension();
    let details = a
        .front
        .iter()
        .map(|i| {
            let Ok(d) = <[f64; bike_planar::scenario::N_VARIABLES]>::try_from(i.x.as_slice())
            else {
                return Vec::new();
            };
            suspension_design::space::curves(reference, &[("design", d)])
                .map(|cs| {
                    cs.iter()
                        .map(|c| {
                            let mut p = Plot::new(
                                &format!("{} (force)", c.element),
                                c.x_label,
                                "force [N]",
                            );
                            for (n, f) in &c.forces {
                                let pts =
                                    c.x.iter()
                                        .zip(f)
                                        .step_by(CURVE_STEP)
                                        .map(|(x, y)| (*x, *y))
                                        .collect();
                                p = p.with(Series::line(n, pts));
                            }
                            p
                        })
                        .collect()
                })
                .unwrap_or_default()
        })
        .collect();
    FrontView {
        title: format!(
            "{}: Pareto front (gains; J < 1 improves on the reference)",
            a.scenario.name
        ),
        columns: VARIABLE_NAMES
            .iter()
            .map(|n| n.to_string())
            .chain(["J1".to_string(), "J2".to_string()])
            .collect(),
        rows: a
            .front
            .iter()
            .map(|i| {
                (0..VARIABLE_NAMES.len())
                    .map(|j| at(&i.x, j))
                    .chain([at(&i.objectives, 0), at(&i.objectives, 1)])
                    .collect()
            })
            .collect(),
        axes: (VARIABLE_NAMES.len(), VARIABLE_NAMES.len() + 1),
        details,
        reference: vec![(1.0, 1.0)],
    }
}

/// The files across the scenarios `done` (see the module docs).
pub fn cross_artifacts(done: &[ScenarioAnalysis], cross: &CrossScenario) -> Artifacts {
    let at = |v: &[f64], j: usize| v.get(j).copied().unwrap_or(f64::NAN);
    let mut plot = Plot::new(
        "Pareto fronts of the scenarios (Fig. 5.3.4)",
        "J1 (comfort)",
        "J2 (road holding)",
    );
    for d in done {
        let points = d
            .front
            .iter()
            .map(|i| (at(&i.objectives, 0), at(&i.objectives, 1)))
            .collect();
        plot = plot.with(Series::points(&d.scenario.name, points));
    }
    plot = plot.with(Series::points("reference design", vec![(1.0, 1.0)]));
    let names: Vec<String> = VARIABLE_NAMES.iter().map(|n| n.to_string()).collect();
    let mut corr = Table::new().text_column("variable", names);
    for d in done {
        let n = &d.scenario.name;
        corr = corr
            .column(&format!("{n}_corr_j1"), d.corr_j1())
            .column(&format!("{n}_corr_j2"), d.corr_j2());
    }
    let t = &cross.transfers;
    let (j1, j2): (Vec<f64>, Vec<f64>) = t
        .iter()
        .map(|t| match t.outcome {
            TransferOutcome::Feasible { j1, j2 } => (j1, j2),
            _ => (f64::NAN, f64::NAN),
        })
        .unzip();
    let evaluation = Table::new()
        .text_column(
            "design_from",
            t.iter().map(|t| t.design_from.clone()).collect(),
        )
        .text_column(
            "evaluated_in",
            t.iter().map(|t| t.evaluated_in.clone()).collect(),
        )
        .column("J1", j1)
        .column("J2", j2);
    Artifacts::new()
        .figure("fronts.svg", plot)
        .table("cross_correlations.csv", corr)
        .table("cross_evaluation.csv", evaluation)
}

/// What each scenario gives up for the combined pick ([`suspension_design::combined::give_up`],
/// issue 19): `give_up.csv` (per scenario its own best $J_1$ and $J_2$, the pick's values
/// there and the losses in per cent of the own best) and `give_up.svg` (the two losses of
/// each scenario as bars side by side, scenarios numbered as the rows of the table).
pub fn give_up_artifacts(losses: &[suspension_design::combined::GiveUp]) -> Artifacts {
    use suspension_design::combined::GiveUp;
    let col = |f: fn(&GiveUp) -> f64| -> Vec<f64> { losses.iter().map(f).collect() };
    let table = Table::new()
        .text_column(
            "scenario",
            losses.iter().map(|g| g.scenario.clone()).collect(),
        )
        .column("best_J1", col(|g| g.best_j1))
        .column("best_J2", col(|g| g.best_j2))
        .column("pick_J1", col(|g| g.pick_j1))
        .column("pick_J2", col(|g| g.pick_j2))
        .column("J1_loss_percent", col(|g| g.j1_loss_percent))
        .column("J2_loss_percent", col(|g| g.j2_loss_percent));
    let at = |f: fn(&GiveUp) -> f64, dx: f64| -> Vec<(f64, f64)> {
        losses
            .iter()
            .enumerate()
            .map(|(i, g)| ((i + 1) as f64 + dx, f(g)))
            .collect()
    };
    let mut plot = Plot::new(
        "What each scenario gives up for the combined pick",
        "scenario",
        "loss against its own best [%]",
    )
    .with_bars(
        crate::plot::Bars::new("J1 (comfort)", at(|g| g.j1_loss_percent, -0.2), 0.35).colored(0),
    )
    .with_bars(
        crate::plot::Bars::new("J2 (road holding)", at(|g| g.j2_loss_percent, 0.2), 0.35)
            .colored(1),
    );
    for (i, g) in losses.iter().enumerate() {
        plot = plot.with_note(format!("{} = {}", i + 1, g.scenario));
    }
    Artifacts::new()
        .table("give_up.csv", table)
        .figure("give_up.svg", plot)
}

/// The files of one scenario of the richer-space study (in the scenario's folder):
/// `population.csv` (the final population) and `front.csv` (the feasible first front sorted
/// by $J_1$), each with one column per variable of `front.variables` (the ten gains, then
/// the extra variables) and `J1`, `J2`.
pub fn space_scenario_artifacts<S>(population: &[Individual<S>], front: &SpaceFront) -> Artifacts {
    let names = &front.variables;
    Artifacts::new()
        .table(
            "population.csv",
            crate::fronts::population_table(population, names, &["J1", "J2"]),
        )
        .table(
            "front.csv",
            crate::fronts::population_table(&front.front, names, &["J1", "J2"]),
        )
}

/// The files across the scenarios of the richer-space study (in the study's folder):
/// `transfers.csv` (`design_from`, `evaluated_in`, `J1`, `J2`, and `infeasible`: why the
/// design failed there, empty when it did not; `J1`, `J2` are NaN then) and
/// `front_transfers.csv` (`front_of`, `evaluated_in`, `designs`, `infeasible`, `mean_J1`,
/// `mean_J2`, `worst_J1`, `worst_J2`, `worse_than_reference`; see [`FrontTransfer`]).
pub fn space_cross_artifacts(transfers: &[SpaceTransfer], whole: &[FrontTransfer]) -> Artifacts {
    let (mut j1, mut j2, mut why) = (Vec::new(), Vec::new(), Vec::new());
    for t in transfers {
        match &t.outcome {
            TransferOutcome::Feasible { j1: a, j2: b } => {
                j1.push(*a);
                j2.push(*b);
                why.push(String::new());
            }
            TransferOutcome::Infeasible { infeasible } => {
                j1.push(f64::NAN);
                j2.push(f64::NAN);
                why.push(infeasible.clone());
            }
        }
    }
    let table = Table::new()
        .text_column(
            "design_from",
            transfers.iter().map(|t| t.design_from.clone()).collect(),
        )
        .text_column(
            "evaluated_in",
            transfers.iter().map(|t| t.evaluated_in.clone()).collect(),
        )
        .column("J1", j1)
        .column("J2", j2)
        .text_column("infeasible", why);
    let col = |f: fn(&FrontTransfer) -> f64| whole.iter().map(f).collect::<Vec<f64>>();
    let fronts_table = Table::new()
        .text_column(
            "front_of",
            whole.iter().map(|t| t.front_of.clone()).collect(),
        )
        .text_column(
            "evaluated_in",
            whole.iter().map(|t| t.evaluated_in.clone()).collect(),
        )
        .column("designs", col(|t| t.designs as f64))
        .column("infeasible", col(|t| t.infeasible as f64))
        .column("mean_J1", col(|t| t.mean_j1))
        .column("mean_J2", col(|t| t.mean_j2))
        .column("worst_J1", col(|t| t.worst_j1))
        .column("worst_J2", col(|t| t.worst_j2))
        .column(
            "worse_than_reference",
            col(|t| t.worse_than_reference as f64),
        );
    Artifacts::new()
        .table("transfers.csv", table)
        .table("front_transfers.csv", fronts_table)
}

#[cfg(test)]
mod tests {
    use super::*;
    use suspension_design::combined::GiveUp;

    /// The give-up table has one row per scenario with the losses of the combined
    /// pick, and the figure one bar per scenario and objective.
    #[test]
    fn give_up_table_and_figure() {
        let g = |s: &str, l1: f64, l2: f64| GiveUp {
            scenario: s.into(),
            best_j1: 0.8,
            best_j2: 0.9,
            pick_j1: 0.8 * (1.0 + l1 / 100.0),
            pick_j2: 0.9 * (1.0 + l2 / 100.0),
            j1_loss_percent: l1,
            j2_loss_percent: l2,
        };
        let a = give_up_artifacts(&[g("braking", 2.0, 0.5), g("whoops-0.2", 7.5, 1.5)]);
        let files = a.render().unwrap();
        let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["give_up.csv", "give_up.svg"]);
        let csv: Vec<&str> = files[0].1.lines().collect();
        assert_eq!(
            csv[0],
            "scenario,best_J1,best_J2,pick_J1,pick_J2,J1_loss_percent,J2_loss_percent"
        );
        assert_eq!(csv.len(), 3);
        assert!(csv[2].starts_with("whoops-0.2,0.8,0.9,"), "{}", csv[2]);
        assert!(csv[2].ends_with(",7.5,1.5"), "{}", csv[2]);
        let svg = &files[1].1;
        assert!(svg.contains("2 = whoops-0.2"));
        assert!(svg.contains("J2 (road holding)"));
    }

    /// The richer-space cross tables: one row per transfer, an infeasible one with NaN
    /// objectives and its reason, and one row per whole-front transfer with the counts.
    #[test]
    fn space_cross_tables() {
        let t = |from: &str, outcome| SpaceTransfer {
            design_from: from.into(),
            evaluated_in: "whoops-0.2".into(),
            outcome,
        };
        let transfers = [
            t(
                "braking.best_j1",
                TransferOutcome::Feasible { j1: 1.25, j2: 0.5 },
            ),
            t(
                "braking.best_j2",
                TransferOutcome::Infeasible {
                    infeasible: "flip".into(),
                },
            ),
        ];
        let whole = [FrontTransfer {
            front_of: "braking".into(),
            evaluated_in: "whoops-0.2".into(),
            designs: 4,
            infeasible: 1,
            mean_j1: 0.75,
            mean_j2: 1.5,
            worst_j1: 1.0,
            worst_j2: 2.0,
            worse_than_reference: 2,
        }];
        let files = space_cross_artifacts(&transfers, &whole).render().unwrap();
        let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["transfers.csv", "front_transfers.csv"]);
        assert_eq!(
            files[0].1,
            "design_from,evaluated_in,J1,J2,infeasible\n\
             braking.best_j1,whoops-0.2,1.25,0.5,\n\
             braking.best_j2,whoops-0.2,NaN,NaN,flip\n"
        );
        assert_eq!(
            files[1].1,
            "front_of,evaluated_in,designs,infeasible,mean_J1,mean_J2,worst_J1,worst_J2,\
             worse_than_reference\nbraking,whoops-0.2,4,1,0.75,1.5,1,2,2\n"
        );
    }
}
