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
use report::fronts::population_table;
use report::{Artifacts, json_number};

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
    let mut singles = Vec::new();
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
        singles.push(result);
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
    if let Some(r) = robust(&study, base, &done, &singles, ctx)? {
        summary["robust"] = r;
    }
    Ok(summary)
}

/// The robust runs of `[experiment.optimise.suspension.robust]` in
/// `DIR/robust/<scenario>/` (issue 19): each scenario optimised on the statistic over its
/// road seeds, and - with `fresh_seeds` - the single-seed front and the robust front
/// checked on the fresh seeds ([`suspension_design::robust`]). A scenario whose robust run
/// would repeat its single-seed run (`singles[i]`; the road does not depend on the seed,
/// [`suspension_design::DesignStudy::robust_repeats_single_seed`]) is not run again: its
/// single-seed population and front are written as the robust ones, the summary says so
/// (`reused_single_seed_run`, `evaluations` 0: none made for it); the fresh-seed check
/// is made as for any scenario.
fn robust(
    study: &suspension_design::DesignStudy,
    base: &Nsga2Settings,
    done: &[suspension_design::ScenarioAnalysis],
    singles: &[optim_nsga2::Nsga2Result<bike_planar::scenario::Objectives>],
    ctx: &RunContext<'_>,
) -> Result<Option<serde_json::Value>, KindError> {
    use suspension_design::robust::{RobustProblem, fresh_seed_check};
    let Some(r) = &study.robust else {
        return Ok(None);
    };
    let settings = study.nsga2_settings(base);
    let nsga2 = Nsga2::new(settings.check()?);
    let mut per = serde_json::Map::new();
    for (i, (single, single_run)) in done.iter().zip(singles).enumerate() {
        let name = study.scenarios[i].0.clone();
        let dir = ctx.dir.sub("robust").sub(&name);
        let in_robust = |e: KindError| e.context(format!("robust {name}"));
        let reused = study.robust_repeats_single_seed(i);
        let columns = ["J1", "J2"];
        let (population, front_table, robust_front, evaluations, failed, termination) = if reused {
            let (population, front, pairs) = run_tables(single_run, &columns);
            (
                population,
                front,
                pairs,
                0,
                0,
                single_run.termination.to_string(),
            )
        } else {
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
            let (population, front, pairs) = run_tables(&result, &columns);
            (
                population,
                front,
                pairs,
                result.evaluations,
                result.failed_evaluations,
                result.termination.to_string(),
            )
        };
        let files = Artifacts::new()
            .table("population.csv", population)
            .table("front.csv", front_table);
        dir.write_artifacts(&files)?;
        let mut s = json!({
            "seeds": r.seeds,
            "statistic": serde_json::to_value(r.statistic)?,
            "front_size": robust_front.len(),
            "evaluations": evaluations,
            "failed_evaluations": failed,
            "termination": termination,
        });
        if reused {
            // issue 19: the robust run would repeat the single-seed run bit for bit
            s["reused_single_seed_run"] = json!(true);
        }
        if !r.fresh_seeds.is_empty() {
            let fresh = study
                .prepare_robust(i, &r.fresh_seeds)
                .map_err(|e| in_robust(e.into()))?;
            let single_front = pairs(&single.front);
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

/// A design of a front and its two objectives, `(x, [J1, J2])`.
type FrontPair = (Vec<f64>, [f64; 2]);

/// The population and front tables of a run and its front's `(x, [J1, J2])` pairs.
fn run_tables<S: Clone>(
    run: &optim_nsga2::Nsga2Result<S>,
    columns: &[&str],
) -> (report::Table, report::Table, Vec<FrontPair>) {
    let front: Vec<_> = run.pareto_front().into_iter().cloned().collect();
    (
        population_table(&run.population, &VARIABLE_NAMES, columns),
        population_table(&front, &VARIABLE_NAMES, columns),
        pairs(&front),
    )
}

/// `(x, [J1, J2])` of each design of a front (what the fresh-seed check takes).
fn pairs<S>(front: &[optim_nsga2::Individual<S>]) -> Vec<FrontPair> {
    front
        .iter()
        .map(|i| (i.x.clone(), [i.objectives[0], i.objectives[1]]))
        .collect()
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
    use suspension_design::combined::{combined_pick, give_up, minimax_pick};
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
    // the design giving up least where it gives up most (issue 19), over each design's
    // per-scenario objectives (its side output, also for weighted track shares)
    let per_scenario: Vec<Vec<f64>> = front
        .iter()
        .map(|i| i.side.iter().flatten().flat_map(|o| [o.j1, o.j2]).collect())
        .collect();
    let (minimax, max_loss) =
        minimax_pick(&per_scenario, &own_best).map_err(|e| in_combined(e.into()))?;
    let minimax_side = front[minimax].side.clone().unwrap_or_default();
    let minimax_losses =
        give_up(&scenario_names, &own_best, &minimax_side).map_err(|e| in_combined(e.into()))?;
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
        "minimax_pick": {
            "x": front[minimax].x,
            "objectives": front_f[minimax],
            "max_loss_percent": json_number(max_loss),
        },
        "minimax_give_up": serde_json::to_value(&minimax_losses)?,
    });
    dir.write_json("summary.json", &summary)?;
    Ok(Some(summary))
}
