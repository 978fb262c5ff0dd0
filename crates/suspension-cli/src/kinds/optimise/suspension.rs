//! `problem = "suspension"`: the suspension optimisation of thesis chapter 5, wired from
//! [`suspension_design`]. Each scenario of `[experiment.optimise.suspension]` is one NSGA-II
//! run in `DIR/<name>/<scenario>/` with its own checkpoint (an interrupted run resumes
//! scenario by scenario); this file writes the front, statistics, curves and the
//! cross-scenario comparison the crate computes.

use std::fmt::Write as _;

use bike_planar::scenario::VARIABLE_NAMES;
use optim_nsga2::{Nsga2, Nsga2Settings};
use serde_json::json;
use suspension_design::{CrossScenario, ScenarioAnalysis, analyse_scenario, cross_scenario};

use crate::RunContext;
use crate::error::KindError;
use crate::output::{ExperimentDir, Table, format_number};
use crate::plot::{Plot, Series, heatmap_svg};

/// `[experiment.optimise.suspension]`: the crate's settings type.
pub type Settings = suspension_design::DesignSettings;

/// Checks the settings; the key is relative to the `optimise` table.
pub fn check(s: &Settings) -> Result<(), (String, String)> {
    s.check().map(|_| ()).map_err(|e| match e {
        suspension_design::Error::Parameter { key, message } => {
            (format!("suspension.{key}"), message)
        }
        e => ("suspension".into(), e.to_string()),
    })
}

/// Runs every scenario; returns the experiment summary.
pub fn run(
    s: &Settings,
    base: &Nsga2Settings,
    ctx: &RunContext<'_>,
) -> Result<serde_json::Value, KindError> {
    let study = s.check()?;
    let settings = study.nsga2_settings(base);
    let nsga2 = Nsga2::new(settings.check()?);
    let (mut done, mut per) = (Vec::new(), serde_json::Map::new());
    for i in 0..study.scenarios.len() {
        let name = study.scenarios[i].0.clone();
        let dir = ExperimentDir::new(ctx.dir.path(), &name);
        let in_scenario = |e: KindError| e.context(format!("scenario {name}"));
        let scenario = study.prepare(i).map_err(|e| in_scenario(e.into()))?;
        let result = super::solve(&nsga2, &settings, &study.problem(&scenario), &dir, ctx)
            .map_err(in_scenario)?;
        dir.write_csv(
            "population.csv",
            &super::population_table(&result.population, &VARIABLE_NAMES, &["J1", "J2"]),
        )?;
        let a = analyse_scenario(scenario, &result).map_err(|e| in_scenario(e.into()))?;
        write_scenario(&a, &dir)?;
        let summary = serde_json::to_value(&a.summary).map_err(|e| e.to_string())?;
        dir.write_json("summary.json", &summary)?;
        per.insert(name, summary);
        done.push(a);
    }
    let cross = cross_scenario(&done)?;
    write_cross(&done, &cross, ctx)?;
    Ok(json!({
        "problem": "suspension",
        "seed": settings.seed,
        "variables": VARIABLE_NAMES,
        "scenarios": per,
        "cross_scenario": serde_json::to_value(&cross).map_err(|e| e.to_string())?,
    }))
}

/// A CSV of labelled rows: header `corner,columns...`, then `label,values...`.
fn labelled_csv(corner: &str, columns: &[String], rows: &[(String, Vec<f64>)]) -> String {
    let mut csv = std::iter::once(corner.to_string())
        .chain(columns.iter().cloned())
        .collect::<Vec<_>>()
        .join(",");
    csv.push('\n');
    for (label, values) in rows {
        csv.push_str(label);
        for v in values {
            let _ = write!(csv, ",{}", format_number(*v));
        }
        csv.push('\n');
    }
    csv
}

/// One scenario's front, statistics, gains in physical units and curves.
fn write_scenario(a: &ScenarioAnalysis, dir: &ExperimentDir) -> Result<(), KindError> {
    let name = &a.scenario.name;
    let (front, side) = (
        &a.front,
        |f: fn(&bike_planar::scenario::Objectives) -> f64| {
            a.front
                .iter()
                .map(|i| i.side.as_ref().map_or(f64::NAN, f))
                .collect()
        },
    );
    let mut ft = Table::new();
    for (j, n) in VARIABLE_NAMES.iter().enumerate() {
        ft = ft.column(n, front.iter().map(|i| i.x[j]).collect());
    }
    ft = ft
        .column("J1", front.iter().map(|i| i.objectives[0]).collect())
        .column("J2", front.iter().map(|i| i.objectives[1]).collect())
        .column("bottom_outs", side(|o| o.bottom_outs as f64))
        .column("front_stroke_used", side(|o| o.front_stroke_used))
        .column("rear_stroke_used", side(|o| o.rear_stroke_used));
    dir.write_csv("front.csv", &ft)?;
    let plot = Plot::new(
        &format!("{name}: Pareto front (J < 1 improves on the reference)"),
        "J1 (comfort, rms4 of chassis vertical acceleration / reference)",
        "J2 (road holding, rms8 of Nf + Nr / reference)",
    )
    .with(Series::points(
        "front",
        front
            .iter()
            .map(|i| (i.objectives[0], i.objectives[1]))
            .collect(),
    ))
    .with(Series::points("reference design", vec![(1.0, 1.0)]));
    dir.write_text("front.svg", &plot.to_svg()?)?;
    let rows: Vec<(String, Vec<f64>)> = a
        .columns
        .iter()
        .cloned()
        .zip(a.correlation.iter().cloned())
        .collect();
    dir.write_text(
        "correlation.csv",
        &labelled_csv("variable", &a.columns, &rows),
    )?;
    let title = format!("{name}: correlation over the front");
    dir.write_text(
        "correlation.svg",
        &heatmap_svg(&title, &a.columns, &a.correlation),
    )?;
    let mut gains =
        String::from("variable,meaning,reference_value,unit,mean_gain,std_gain,mean_value\n");
    for (j, v) in a.variables.iter().enumerate() {
        let (m, sd) = (a.means[j], format_number(a.std_devs[j]));
        let _ = writeln!(
            gains,
            "{},{},{},{},{m},{sd},{}",
            v.name,
            v.meaning,
            v.reference_value,
            v.unit,
            m * v.reference_value
        );
    }
    dir.write_text("gains.csv", &gains)?;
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
        dir.write_csv(&format!("{}.csv", c.element), &t)?;
        dir.write_text(&format!("{}.svg", c.element), &plot.to_svg()?)?;
    }
    Ok(())
}

/// The fronts in one plot (Fig. 5.3.4), the variable-objective correlations side by side
/// and the design transfers.
fn write_cross(
    done: &[ScenarioAnalysis],
    cross: &CrossScenario,
    ctx: &RunContext<'_>,
) -> Result<(), KindError> {
    let mut plot = Plot::new(
        "Pareto fronts of the scenarios (Fig. 5.3.4)",
        "J1 (comfort)",
        "J2 (road holding)",
    );
    for d in done {
        let points = d
            .front
            .iter()
            .map(|i| (i.objectives[0], i.objectives[1]))
            .collect();
        plot = plot.with(Series::points(&d.scenario.name, points));
    }
    plot = plot.with(Series::points("reference design", vec![(1.0, 1.0)]));
    ctx.dir.write_text("fronts.svg", &plot.to_svg()?)?;
    let columns: Vec<String> = done
        .iter()
        .flat_map(|d| {
            [
                format!("{}_corr_j1", d.scenario.name),
                format!("{}_corr_j2", d.scenario.name),
            ]
        })
        .collect();
    let (c1, c2): (Vec<_>, Vec<_>) = done.iter().map(|d| (d.corr_j1(), d.corr_j2())).unzip();
    let rows: Vec<(String, Vec<f64>)> = VARIABLE_NAMES
        .iter()
        .enumerate()
        .map(|(j, n)| {
            (
                n.to_string(),
                (0..done.len()).flat_map(|k| [c1[k][j], c2[k][j]]).collect(),
            )
        })
        .collect();
    ctx.dir.write_text(
        "cross_correlations.csv",
        &labelled_csv("variable", &columns, &rows),
    )?;
    let mut csv = String::from("design_from,evaluated_in,J1,J2\n");
    for t in &cross.transfers {
        let (j1, j2) = match t.outcome {
            suspension_design::analysis::TransferOutcome::Feasible { j1, j2 } => (j1, j2),
            _ => (f64::NAN, f64::NAN),
        };
        let _ = writeln!(
            csv,
            "{},{},{},{}",
            t.design_from,
            t.evaluated_in,
            format_number(j1),
            format_number(j2)
        );
    }
    ctx.dir.write_text("cross_evaluation.csv", &csv)?;
    Ok(())
}
