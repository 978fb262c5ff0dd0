//! `problem = "suspension"` with `[experiment.optimise.suspension.space]` options on (issue
//! 19 item 5): the optimisation on the richer design space of
//! [`suspension_design::richer`]. Each scenario is one NSGA-II run in `DIR/<name>/<scenario>/`
//! (checkpointed as the plain study) writing `population.csv` and `front.csv` (the ten gains
//! and the extra variables, `J1`, `J2`) and `summary.json`; `transfers.csv` in `DIR/<name>/`
//! holds each scenario's best designs run in the others, `front_transfers.csv` each whole
//! front run in the others (mean and worst J1, J2 there, designs worse than the reference);
//! the tables are laid out by [`report::design`], this module only writes them.

use optim_nsga2::{Nsga2, Nsga2Settings};
use report::design::{space_cross_artifacts, space_scenario_artifacts};
use serde_json::json;
use suspension_design::DesignStudy;
use suspension_design::richer::{analyse_space, front_transfers, space_transfers};

use crate::RunContext;
use crate::error::KindError;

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
        dir.write_artifacts(&space_scenario_artifacts(&result.population, &a))?;
        let summary = serde_json::to_value(&a)?;
        dir.write_json("summary.json", &summary)?;
        per.insert(name, summary);
        scenarios.push(scenario);
        fronts.push(a);
    }
    let transfers = space_transfers(&scenarios, &fronts, &study.space)?;
    let whole = front_transfers(&scenarios, &fronts, &study.space)?;
    ctx.dir
        .write_artifacts(&space_cross_artifacts(&transfers, &whole))?;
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
