//! `problem = "suspension"` with `[experiment.optimise.suspension.space]` options on (issue
//! 19 item 5): the optimisation on the richer design space of
//! [`suspension_design::richer`]. Each scenario is one NSGA-II run in `DIR/<name>/<scenario>/`
//! (checkpointed as the plain study) writing `population.csv` and `front.csv` (the ten gains
//! and the extra variables, `J1`, `J2`) and `summary.json`; `transfers.csv` in `DIR/<name>/`
//! holds each scenario's best designs run in the others, `front_transfers.csv` each whole
//! front run in the others (mean and worst J1, J2 there, designs worse than the reference).

use optim_nsga2::{Nsga2, Nsga2Settings};
use report::{Artifacts, Table};
use serde_json::json;
use suspension_design::DesignStudy;
use suspension_design::analysis::TransferOutcome;
use suspension_design::richer::{analyse_space, front_transfers, space_transfers};

use crate::RunContext;
use crate::error::KindError;
use report::fronts::population_table;

/// Runs every scenario of `study` on its richer space; returns the experiment summary.
pub fn run(
    study: &DesignStudy,
    base: &Nsga2Settings,
    ctx: &RunContext<'_>,
) -> Result<serde_json::Value, KindError> {
    let settings = study.space_nsga2_settings(base);
    let nsga2 = Nsga2::new(settings.check()?);
    let names = study.space.names();
    let (mut scenarios, mut fronts, mut per) = (Vec::new(), Vec::new(), serde_json::Map::new());
    for i in 0..study.scenarios.len() {
        let name = study.scenarios[i].0.clone();
        let dir = ctx.dir.sub(&name);
        let in_scenario = |e: KindError| e.context(format!("scenario {name}"));
        let scenario = study.prepare_space(i).map_err(|e| in_scenario(e.into()))?;
        let result = super::solve(
            &nsga2,
            &settings,
            &study.space_problem(&scenario),
            &dir,
            ctx,
        )
        .map_err(in_scenario)?;
        let a =
            analyse_space(&scenario, &study.space, &result).map_err(|e| in_scenario(e.into()))?;
        let files = Artifacts::new()
            .table(
                "population.csv",
                population_table(&result.population, &names, &["J1", "J2"]),
            )
            .table(
                "front.csv",
                population_table(&a.front, &names, &["J1", "J2"]),
            );
        dir.write_artifacts(&files)?;
        let summary = serde_json::to_value(&a)?;
        dir.write_json("summary.json", &summary)?;
        per.insert(name, summary);
        scenarios.push(scenario);
        fronts.push(a);
    }
    let transfers = space_transfers(&scenarios, &fronts, &study.space)?;
    let (j1, j2, why): (Vec<f64>, Vec<f64>, Vec<String>) = transfers
        .iter()
        .map(|t| match &t.outcome {
            TransferOutcome::Feasible { j1, j2 } => (*j1, *j2, String::new()),
            TransferOutcome::Infeasible { infeasible } => (f64::NAN, f64::NAN, infeasible.clone()),
        })
        .fold((vec![], vec![], vec![]), |mut acc, (a, b, c)| {
            acc.0.push(a);
            acc.1.push(b);
            acc.2.push(c);
            acc
        });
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
    let whole = front_transfers(&scenarios, &fronts, &study.space)?;
    let col = |f: fn(&suspension_design::richer::FrontTransfer) -> f64| {
        whole.iter().map(f).collect::<Vec<f64>>()
    };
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
    ctx.dir.write_artifacts(
        &Artifacts::new()
            .table("transfers.csv", table)
            .table("front_transfers.csv", fronts_table),
    )?;
    Ok(json!({
        "problem": "suspension",
        "seed": settings.seed,
        "variables": names,
        "extra_variables": serde_json::to_value(&study.space.variables)?,
        "friction": serde_json::to_value(study.space.friction)?,
        "scenarios": per,
        "transfers": serde_json::to_value(&transfers)?,
        "front_transfers": serde_json::to_value(&whole)?,
    }))
}
