//! `kind = "uncertainty"`: the uncertainty of a lap estimate (issue 20, item 4) - the
//! estimator run on one log under an ensemble of perturbed inputs (bike parameters, sensor
//! positions, sensor noise and bias, the rider model's parameters), with
//! [`estimator::ensemble`]. This file reads the log as `kind = "estimate"` does (the same
//! `[experiment.uncertainty.estimate]` keys, the same input checks, so the nominal summary
//! is the estimate kind's), runs the ensemble and, when `sobol_samples` > 0, the Sobol
//! indices, and writes:
//!
//! - `summary.json`: per lap summary number its nominal value, ensemble mean, standard
//!   deviation and 5/50/95 % quantiles (`numbers`), the factors and their spreads, and the
//!   Sobol first-order and total indices per number and factor with the sample size
//!   (`sobol`);
//! - `uncertainty.csv` (one row per summary number), `members.csv` (one row per member),
//!   `sobol.csv` (one row per number and factor);
//! - `spread.svg` (the 5-95 % range of each number in % of its nominal value) and
//!   `sobol.svg` (the indices per factor, a panel per number that varies).
//!
//! A kind of its own rather than a table on `estimate`: its outputs (statistics, no
//! per-sample forces), its cost (hundreds of estimates, budgeted by `validate`) and its
//! summary differ from the estimate's, and the estimate kind's outputs and resolved
//! configs stay as they are.

use estimator::ensemble::{
    EnsembleConfig, LapInputs, LapSensitivity, ensemble_lap_with, lap_sensitivity_with,
};
use estimator::{BikeConfig, ForwardConfig};
use report::json_number;
use serde::{Deserialize, Serialize};
use serde_json::json;

use super::estimate;
use crate::RunContext;
use crate::error::KindError;

/// `[experiment.uncertainty]` settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// The log and the plain estimate: the keys of `[experiment.estimate]` (its output keys
    /// `decimate`, `mcap_encoding`, `mcap_precision` are not used here).
    pub estimate: estimate::Settings,
    /// The ensemble: members, seed, Sobol sample size, spreads
    /// ([`estimator::ensemble::EnsembleConfig`]).
    pub ensemble: EnsembleConfig,
    /// Duration of the log the budget of `validate` assumes \[s\] (default 60); once the
    /// log is read, its own length is checked against the limits before anything runs.
    pub budget_lap_s: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            estimate: estimate::Settings::default(),
            ensemble: EnsembleConfig::default(),
            budget_lap_s: 60.0,
        }
    }
}

impl Settings {
    /// Validation: `(key, message)` of the first problem (keys relative to the
    /// `uncertainty` table).
    pub fn check(&self) -> Result<(), (String, String)> {
        self.estimate
            .check()
            .map_err(|(k, m)| (format!("estimate.{k}"), m))?;
        self.ensemble
            .check(&self.estimate.rider)
            .map_err(|e| match e.key() {
                Some(k) => (format!("ensemble.{k}"), e.to_string()),
                None => ("ensemble".to_string(), e.to_string()),
            })?;
        super::finite_pos("budget_lap_s", self.budget_lap_s)
    }

    /// The ensemble's cost on a log of `budget_lap_s` at `expected_rate_hz` (default 1600
    /// Hz) ([`EnsembleConfig::cost`]).
    pub fn cost(&self) -> core_math::budget::Cost {
        let rate = self.estimate.expected_rate_hz.unwrap_or(1600.0);
        self.ensemble
            .cost(self.budget_lap_s * rate)
            .prefixed("ensemble")
    }
}

/// Runs the study, writes the outputs, returns the summary.
pub fn run(s: &Settings, ctx: &RunContext<'_>) -> Result<serde_json::Value, KindError> {
    let e = &s.estimate;
    // the estimate kind's reading and input checks, so the nominal is its summary
    let (log, path, data, _) = estimate::load_inputs(e, ctx)?;
    let fs = log.sample_rate_hz();
    // the log's own length against the limits, before the ensemble runs
    s.ensemble
        .cost(log.len() as f64)
        .prefixed("uncertainty.ensemble")
        .check(&ctx.limits)
        .map_err(|x| format!("{}: {} samples: {x}", path.display(), log.len()))?;
    let bike = BikeConfig::virtual_experiment();
    let susp = ForwardConfig::from_bike(&bike.check()?).check()?;
    let lap = LapInputs {
        bike: &bike,
        suspension: &susp,
        rider: &e.rider,
        estimator: &e.estimator,
        preprocess: &e.preprocess,
        data: &data,
        summary: &e.summary,
    };
    let bar = ctx.bar("estimates");
    let ens = ensemble_lap_with(&lap, &s.ensemble, &bar)?;
    let sens = if s.ensemble.sobol_samples >= 2 {
        Some(lap_sensitivity_with(&lap, &s.ensemble, &bar)?)
    } else {
        None
    };
    drop(bar);
    ctx.dir
        .write_artifacts(&report::uncertainty::artifacts(&ens, sens.as_ref()))?;

    let factors: Vec<serde_json::Value> = s
        .ensemble
        .factors()
        .into_iter()
        .map(|(f, std)| json!({"key": f.key(), "std": json_number(std)}))
        .collect();
    let mut nums = serde_json::Map::new();
    for (name, sp) in &ens.spreads {
        nums.insert(
            (*name).to_string(),
            json!({
                "nominal": json_number(sp.nominal),
                "mean": json_number(sp.mean),
                "std": json_number(sp.std),
                "q05": json_number(sp.q05),
                "q50": json_number(sp.q50),
                "q95": json_number(sp.q95),
            }),
        );
    }
    let mut summary = json!({
        "file": path.display().to_string(),
        "records": log.len(),
        "sample_rate_hz": json_number(fs),
        "sensor_set": format!("{:?}", e.preprocess.set).to_lowercase(),
        "members": s.ensemble.members,
        "seed": s.ensemble.seed,
        "estimates": s.ensemble.runs(),
        "factors": factors,
        "numbers": nums,
    });
    if let Some(sens) = &sens {
        summary["sobol"] = sobol_json(sens);
    }
    Ok(summary)
}

/// The Sobol indices for `summary.json`: sample size, estimates, and per summary number the
/// first-order and total index of each factor (by its key; `null` when the number does not
/// vary).
fn sobol_json(sens: &LapSensitivity) -> serde_json::Value {
    let mut per = serde_json::Map::new();
    for (name, ix) in &sens.indices {
        let by_key = |v: &[f64]| -> serde_json::Map<String, serde_json::Value> {
            sens.factors
                .iter()
                .zip(v)
                .map(|(f, x)| (f.key().to_string(), json_number(*x)))
                .collect()
        };
        per.insert(
            (*name).to_string(),
            json!({
                "first_order": by_key(&ix.first_order),
                "total": by_key(&ix.total),
                "variance": json_number(ix.variance),
            }),
        );
    }
    let evaluations = sens.indices.values().next().map_or(0, |i| i.evaluations);
    json!({
        "samples": sens.samples,
        "evaluations": evaluations,
        "factors": sens.factors.iter().map(|f| f.key()).collect::<Vec<_>>(),
        "indices": per,
    })
}
