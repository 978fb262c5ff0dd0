//! `problem = "suspension"`: the suspension optimisation of thesis chapter 5, wired from
//! [`suspension_design`]. Each scenario of `[experiment.optimise.suspension]` is one NSGA-II
//! run in `DIR/<name>/<scenario>/` with its own checkpoint (an interrupted run resumes
//! scenario by scenario); this file writes the front, statistics, curves and the
//! cross-scenario comparison the crate computes, as [`report::design`] lays them out.

use bike_planar::scenario::VARIABLE_NAMES;
use optim_nsga2::{Nsga2, Nsga2Settings};
use serde_json::json;
use suspension_design::{analyse_scenario, cross_scenario};

use crate::RunContext;
use crate::error::KindError;
use report::Artifacts;
use report::fronts::population_table;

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
    // issue 19 item 5: the richer design space has its own run (kinds/optimise/space.rs)
    if !study.space.is_off() {
        return super::space::run(&study, base, ctx);
    }
    let settings = study.nsga2_settings(base);
    let nsga2 = Nsga2::new(settings.check()?);
    let (mut done, mut per) = (Vec::new(), serde_json::Map::new());
    for i in 0..study.scenarios.len() {
        let name = study.scenarios[i].0.clone();
        let dir = ctx.dir.sub(&name);
        let in_scenario = |e: KindError| e.context(format!("scenario {name}"));
        let scenario = study.prepare(i).map_err(|e| in_scenario(e.into()))?;
        let result = super::solve(&nsga2, &settings, &study.problem(&scenario), &dir, ctx)
            .map_err(in_scenario)?;
        let pop = population_table(&result.population, &VARIABLE_NAMES, &["J1", "J2"]);
        let a = analyse_scenario(scenario, &result).map_err(|e| in_scenario(e.into()))?;
        let files = Artifacts::new()
            .table("population.csv", pop)
            .extend(report::design::scenario_artifacts(&a));
        dir.write_artifacts(&files)?;
        let summary = serde_json::to_value(&a.summary)?;
        dir.write_json("summary.json", &summary)?;
        per.insert(name, summary);
        done.push(a);
    }
    let cross = cross_scenario(&done)?;
    ctx.dir
        .write_artifacts(&report::design::cross_artifacts(&done, &cross))?;
    let mut out = json!({
        "problem": "suspension",
        "seed": settings.seed,
        "variables": VARIABLE_NAMES,
        "scenarios": per,
        "cross_scenario": serde_json::to_value(&cross)?,
    });
    // issue 19 item 6: the routine rule, only when asked (existing summaries unchanged)
    if study.damping_ratios {
        let r = suspension_design::ratios::ratio_study(&done, &study.bike)?;
        out["damping_ratios"] = serde_json::to_value(&r)?;
    }
    Ok(out)
}
