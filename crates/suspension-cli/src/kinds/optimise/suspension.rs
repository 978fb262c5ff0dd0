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
    let mut summary = json!({
        "problem": "suspension",
        "seed": settings.seed,
        "variables": VARIABLE_NAMES,
        "scenarios": per,
        "cross_scenario": serde_json::to_value(&cross)?,
    });
    // issue 19 item 6: the routine rule, only when asked (existing summaries unchanged)
    if study.damping_ratios {
        let r = suspension_design::ratios::ratio_study(&done, &study.bike)?;
        summary["damping_ratios"] = serde_json::to_value(&r)?;
    }
    if let Some(c) = combined(&study, base, &done, ctx)? {
        summary["combined"] = c;
    }
    if let Some(r) = robust(&study, base, &done, ctx)? {
        summary["robust"] = r;
    }
    Ok(summary)
}

/// The robust runs of `[experiment.optimise.suspension.robust]` in
/// `DIR/robust/<scenario>/` (issue 19): each scenario optimised on the statistic over its
/// road seeds, and - with `fresh_seeds` - the single-seed front and the robust front
/// checked on the fresh seeds ([`suspension_design::robust`]).
fn robust(
    study: &suspension_design::DesignStudy,
    base: &Nsga2Settings,
    done: &[suspension_design::ScenarioAnalysis],
    ctx: &RunContext<'_>,
) -> Result<Option<serde_json::Value>, KindError> {
    use suspension_design::robust::{RobustProblem, fresh_seed_check};
    let Some(r) = &study.robust else {
        return Ok(None);
    };
    let settings = study.nsga2_settings(base);
    let nsga2 = Nsga2::new(settings.check()?);
    let mut per = serde_json::Map::new();
    for (i, single) in done.iter().enumerate() {
        let name = study.scenarios[i].0.clone();
        let dir = ctx.dir.sub("robust").sub(&name);
        let in_robust = |e: KindError| e.context(format!("robust {name}"));
        let scenario = study
            .prepare_robust(i, &r.seeds)
            .map_err(|e| in_robust(e.into()))?;
        let problem = RobustProblem {
            scenario: &scenario,
            statistic: r.statistic,
            bounds: study.bounds.clone(),
            max_bottom_outs: study.max_bottom_outs,
        };
        let result = super::solve(&nsga2, &settings, &problem, &dir, ctx).map_err(in_robust)?;
        let front = result.pareto_front();
        let files = Artifacts::new()
            .table(
                "population.csv",
                population_table(&result.population, &VARIABLE_NAMES, &["J1", "J2"]),
            )
            .table(
                "front.csv",
                population_table(
                    &front.iter().map(|i| (*i).clone()).collect::<Vec<_>>(),
                    &VARIABLE_NAMES,
                    &["J1", "J2"],
                ),
            );
        dir.write_artifacts(&files)?;
        let pairs = |f: &mut dyn Iterator<Item = (&[f64], &[f64])>| -> Vec<(Vec<f64>, [f64; 2])> {
            f.map(|(x, o)| (x.to_vec(), [o[0], o[1]])).collect()
        };
        let robust_front = pairs(
            &mut front
                .iter()
                .map(|i| (i.x.as_slice(), i.objectives.as_slice())),
        );
        let mut s = json!({
            "seeds": r.seeds,
            "statistic": serde_json::to_value(r.statistic)?,
            "front_size": front.len(),
            "evaluations": result.evaluations,
            "failed_evaluations": result.failed_evaluations,
            "termination": result.termination.to_string(),
        });
        if !r.fresh_seeds.is_empty() {
            let fresh = study
                .prepare_robust(i, &r.fresh_seeds)
                .map_err(|e| in_robust(e.into()))?;
            let single_front = pairs(
                &mut single
                    .front
                    .iter()
                    .map(|i| (i.x.as_slice(), i.objectives.as_slice())),
            );
            s["fresh_seeds"] = json!({
                "single_seed_front": serde_json::to_value(fresh_seed_check(&single_front, &fresh, r.statistic))?,
                "robust_front": serde_json::to_value(fresh_seed_check(&robust_front, &fresh, r.statistic))?,
            });
        }
        dir.write_json("summary.json", &s)?;
        per.insert(name, s);
    }
    Ok(Some(serde_json::Value::Object(per)))
}

/// The all-scenarios run of `[experiment.optimise.suspension.combined]` in `DIR/combined/`
/// (issue 19): its population and front, and what each scenario gives up for the
/// combined pick against its own best ([`suspension_design::combined`]) in the summary,
/// `give_up.csv` and `give_up.svg` ([`report::design::give_up_artifacts`]).
fn combined(
    study: &suspension_design::DesignStudy,
    base: &Nsga2Settings,
    done: &[suspension_design::ScenarioAnalysis],
    ctx: &RunContext<'_>,
) -> Result<Option<serde_json::Value>, KindError> {
    use suspension_design::combined::{combined_pick, give_up};
    let scenarios: Vec<_> = done.iter().map(|a| a.scenario.clone()).collect();
    let (Some(problem), Some(settings)) = (
        study.combined_problem(&scenarios),
        study.combined_nsga2_settings(base),
    ) else {
        return Ok(None);
    };
    let dir = ctx.dir.sub("combined");
    let in_combined = |e: KindError| e.context("combined");
    let nsga2 = Nsga2::new(settings.check()?);
    let result = super::solve(&nsga2, &settings, &problem, &dir, ctx).map_err(in_combined)?;
    let names = problem.params.objective_names(&scenarios);
    let front: Vec<_> = result.pareto_front().into_iter().cloned().collect();
    let front_f: Vec<Vec<f64>> = front.iter().map(|i| i.objectives.clone()).collect();
    let pick = combined_pick(&front_f).map_err(|e| in_combined(e.into()))?;
    let own_best: Vec<(f64, f64)> = done
        .iter()
        .map(|a| (a.summary.best_j1.j1, a.summary.best_j2.j2))
        .collect();
    let scenario_names: Vec<String> = scenarios.iter().map(|s| s.name.clone()).collect();
    let pick_side = front[pick].side.clone().unwrap_or_default();
    let losses =
        give_up(&scenario_names, &own_best, &pick_side).map_err(|e| in_combined(e.into()))?;
    let files = Artifacts::new()
        .table(
            "population.csv",
            population_table(
                &result.population,
                &VARIABLE_NAMES,
                &names.iter().map(String::as_str).collect::<Vec<_>>(),
            ),
        )
        .table(
            "front.csv",
            population_table(
                &front,
                &VARIABLE_NAMES,
                &names.iter().map(String::as_str).collect::<Vec<_>>(),
            ),
        );
    dir.write_artifacts(&files.extend(report::design::give_up_artifacts(&losses)))?;
    let summary = json!({
        "objectives": names,
        "algorithm": settings.algorithm.to_string(),
        "weights": problem.params.weights(),
        "front_size": front.len(),
        "evaluations": result.evaluations,
        "failed_evaluations": result.failed_evaluations,
        "termination": result.termination.to_string(),
        "pick": { "x": front[pick].x, "objectives": front_f[pick] },
        "give_up": serde_json::to_value(&losses)?,
    });
    dir.write_json("summary.json", &summary)?;
    Ok(Some(summary))
}
