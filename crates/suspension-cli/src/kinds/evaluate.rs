//! `kind = "evaluate"`: chosen designs of the chapter-5 study run again
//! ([`suspension_design::evaluate`]) in every scenario of `study` (the same table as
//! `[experiment.optimise.suspension]`), beside the reference design. A design is given as
//! explicit gains (`x`), a row of an optimisation's `front.csv` (`front`, `row`) or a named
//! design of a scenario's `summary.json` (`summary`, `pick`: `knee`, `asf`,
//! `pseudo_weights`, `best_j1`, `best_j2`); this file reads those files and writes, per
//! scenario in `DIR/<name>/<scenario>/`, `indices.csv`, `histories.csv` / `histories.svg`
//! (chassis acceleration, normal forces, travels, velocities), `element_forces.svg` and the
//! dyno curves `dyno_<element>.csv` / `.svg` (N against mm or mm/s) and
//! `virtual_experiments.toml` (each design as a `virtual-experiment` on its suspension with
//! the scenario's knees; plain designs only), and `designs.toml` (every design as a
//! fragment this kind reads back). With `study.space` (the richer design space) a design
//! is the ten gains then the extra variables, read from a richer-space `front.csv` by
//! column name.

use std::path::PathBuf;

use bike_planar::scenario::{Design, N_VARIABLES};
use serde::{Deserialize, Serialize};
use serde_json::json;
use suspension_design::DesignSettings;
use suspension_design::evaluate::{
    DesignOutcome, design_fragment, design_from_front_csv, design_from_summary,
};

use crate::RunContext;
use crate::error::KindError;

/// `[experiment.evaluate]` settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// The designs to run (at least one).
    pub designs: Vec<DesignSpec>,
    /// Every n-th sample in `histories.csv` (default 1: every sample).
    pub history_every: usize,
    /// The study whose scenarios the designs run in: the keys of
    /// `[experiment.optimise.suspension]` (default: its defaults). Give the optimisation's
    /// own table to reproduce its fronts exactly.
    pub study: DesignSettings,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            designs: Vec::new(),
            history_every: 1,
            study: DesignSettings::default(),
        }
    }
}

/// One design: exactly one of `x`, `front` (with `row`) or `summary` (with `pick`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// Its name in the outputs (default: `x<k>`, `<front folder> row <row>`,
    /// `<summary folder>.<pick>`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The ten gains `[k1, k2, c1, ..., c8]`, finite and > 0; with the study's richer
    /// design space (`study.space`) followed by its extra variables in order (`p1, p2`,
    /// `d1, d2`, `b1, b2` of the options on; finite).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x: Option<Vec<f64>>,
    /// A `front.csv` of `kind = "optimise"`, `problem = "suspension"` (relative to the
    /// config's folder); of a richer-space run when `study.space` is its table.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub front: Option<PathBuf>,
    /// The row of `front`, counting data rows from 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub row: Option<usize>,
    /// A scenario's `summary.json` of that optimisation (relative to the config's folder).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub summary: Option<PathBuf>,
    /// The design of `summary`: `knee`, `asf`, `pseudo_weights`, `best_j1` or `best_j2`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pick: Option<String>,
}

const PICKS: [&str; 5] = ["knee", "asf", "pseudo_weights", "best_j1", "best_j2"];

fn folder_name(p: &std::path::Path) -> String {
    p.parent()
        .and_then(|d| d.file_name())
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

impl DesignSpec {
    /// Checks the design of a study whose designs have `values` numbers (ten gains, then
    /// the richer space's extras).
    fn check(&self, k: usize, values: usize) -> Result<(), (String, String)> {
        let key = |f: &str| format!("designs[{k}].{f}");
        let given = [
            self.x.is_some(),
            self.front.is_some(),
            self.summary.is_some(),
        ];
        if given.iter().filter(|g| **g).count() != 1 {
            return Err((
                format!("designs[{k}]"),
                "give exactly one of `x`, `front` (with `row`) or `summary` (with `pick`)".into(),
            ));
        }
        if let Some(x) = &self.x
            && (x.len() != values
                || x.iter().any(|v| !v.is_finite())
                || x[..N_VARIABLES].iter().any(|v| *v <= 0.0))
        {
            return Err((
                key("x"),
                format!(
                    "{x:?}: needs {values} values: {N_VARIABLES} gains, finite and > 0{}",
                    if values > N_VARIABLES {
                        ", then the space's extra variables, finite"
                    } else {
                        ""
                    }
                ),
            ));
        }
        if self.front.is_some() != self.row.is_some() {
            return Err((key("row"), "`front` and `row` go together".into()));
        }
        if self.summary.is_some() != self.pick.is_some() {
            return Err((key("pick"), "`summary` and `pick` go together".into()));
        }
        if let Some(p) = &self.pick
            && !PICKS.contains(&p.as_str())
        {
            return Err((
                key("pick"),
                format!("`{p}`: expected one of {}", PICKS.join(", ")),
            ));
        }
        Ok(())
    }

    fn name(&self, k: usize) -> String {
        if let Some(n) = &self.name {
            return n.clone();
        }
        match (&self.front, self.row, &self.summary, &self.pick) {
            (Some(f), Some(r), _, _) => format!("{} row {r}", folder_name(f)),
            (_, _, Some(s), Some(p)) => format!("{}.{p}", folder_name(s)),
            _ => format!("x{k}"),
        }
    }

    /// The design's values (the columns `names` of a front), reading `front` or `summary`
    /// relative to `base`.
    fn resolve(&self, base: &std::path::Path, names: &[&str]) -> Result<Vec<f64>, KindError> {
        let read = |p: &PathBuf| -> Result<String, KindError> {
            let p = base.join(p);
            std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()).into())
        };
        let at = |p: &PathBuf, e: suspension_design::Error| -> KindError {
            KindError::from(e).context(base.join(p).display().to_string())
        };
        if let Some(x) = &self.x {
            return Ok(x.clone());
        }
        if let (Some(f), Some(row)) = (&self.front, self.row) {
            return design_from_front_csv(&read(f)?, row, names).map_err(|e| at(f, e));
        }
        if let (Some(s), Some(pick)) = (&self.summary, &self.pick) {
            let text = read(s)?;
            let v: serde_json::Value = serde_json::from_str(&text)
                .map_err(|e| format!("{}: {e}", base.join(s).display()))?;
            return design_from_summary(&v, pick).map_err(|e| at(s, e));
        }
        Err("a design needs `x`, `front` or `summary`".into())
    }
}

impl Settings {
    /// Checks every value; returns the offending key and why.
    pub fn check(&self) -> Result<(), (String, String)> {
        if self.designs.is_empty() {
            return Err(("designs".into(), "give at least one design".into()));
        }
        let study = self.study.check().map_err(|e| match e {
            suspension_design::Error::Parameter { key, message } => {
                (format!("study.{key}"), message)
            }
            e => ("study".into(), e.to_string()),
        })?;
        let values = N_VARIABLES + study.space.variables.len();
        let mut names = Vec::new();
        for (k, d) in self.designs.iter().enumerate() {
            d.check(k, values)?;
            let n = d.name(k);
            if n == "reference" || names.contains(&n) {
                return Err((
                    format!("designs[{k}].name"),
                    format!("`{n}` is taken (names are unique, `reference` is x = 1)"),
                ));
            }
            names.push(n);
        }
        if self.history_every == 0 {
            return Err(("history_every".into(), "must be at least 1".into()));
        }
        Ok(())
    }
}

/// Runs every design in every scenario and writes the outputs.
pub fn run(s: &Settings, ctx: &RunContext<'_>) -> Result<serde_json::Value, KindError> {
    let study = s.study.check()?;
    let names = study.space.names();
    let mut designs = Vec::new();
    for (k, d) in s.designs.iter().enumerate() {
        for f in [&d.front, &d.summary].into_iter().flatten() {
            ctx.input(f); // for the report's provenance
        }
        let x = d
            .resolve(&ctx.config_dir, &names)
            .map_err(|e| e.context(format!("designs[{k}]")))?;
        designs.push((d.name(k), x));
    }
    let fragments: String = designs
        .iter()
        .map(|(n, x)| design_fragment(n, x, &names))
        .collect::<Vec<_>>()
        .join("\n");
    ctx.dir.write_text("designs.toml", &fragments)?;
    let mut per = serde_json::Map::new();
    for i in 0..study.scenarios.len() {
        let name = study.scenarios[i].0.clone();
        let e = study
            .evaluate_designs(i, &designs)
            .map_err(|e| KindError::from(e).context(format!("scenario {name}")))?;
        for d in &e.designs {
            if let DesignOutcome::Infeasible { infeasible } = &d.outcome {
                eprintln!("{name}: design `{}` is infeasible: {infeasible}", d.name);
            }
        }
        let files = report::evaluate::scenario_artifacts(&e, s.history_every);
        ctx.dir.sub(&name).write_artifacts(&files)?;
        let outcomes: serde_json::Map<String, serde_json::Value> = e
            .designs
            .iter()
            .map(|d| serde_json::to_value(&d.outcome).map(|v| (d.name.clone(), v)))
            .collect::<Result<_, _>>()?;
        per.insert(name, serde_json::Value::Object(outcomes));
    }
    let variables = suspension_design::space::variables(
        &bike_planar::scenario::SuspensionSet::reference(&study.bike),
    );
    let listed: Vec<serde_json::Value> = designs
        .iter()
        .map(|(n, x)| {
            // every design has its N_VARIABLES gains first (evaluate_designs checked it)
            let (gains, extra) = x.split_at(N_VARIABLES.min(x.len()));
            let gains: Design = gains.try_into().unwrap_or([f64::NAN; N_VARIABLES]);
            let physical = suspension_design::picks::physical(&gains, &variables);
            let mut v = json!({ "name": n, "x": x, "physical": physical });
            if !extra.is_empty() {
                v["extra"] = json!(
                    names[N_VARIABLES..]
                        .iter()
                        .zip(extra)
                        .map(|(k, v)| (k.to_string(), *v))
                        .collect::<std::collections::BTreeMap<_, _>>()
                );
            }
            v
        })
        .collect();
    Ok(json!({
        "designs": listed,
        "scenarios": per,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use bike_planar::scenario::{ManoeuvreConfig, ManoeuvreKind, VARIABLE_NAMES};

    #[test]
    fn settings_rules() {
        let one = |d: DesignSpec| Settings {
            designs: vec![d],
            ..Default::default()
        };
        assert_eq!(Settings::default().check().unwrap_err().0, "designs");
        let ok = one(DesignSpec {
            x: Some(vec![1.0; N_VARIABLES]),
            ..Default::default()
        });
        assert!(ok.check().is_ok());
        let bad = |d: DesignSpec| one(d).check().unwrap_err().0;
        assert_eq!(bad(DesignSpec::default()), "designs[0]");
        assert_eq!(
            bad(DesignSpec {
                x: Some(vec![1.0; 3]),
                ..Default::default()
            }),
            "designs[0].x"
        );
        assert_eq!(
            bad(DesignSpec {
                front: Some("f.csv".into()),
                ..Default::default()
            }),
            "designs[0].row"
        );
        assert_eq!(
            bad(DesignSpec {
                summary: Some("s.json".into()),
                pick: Some("median".into()),
                ..Default::default()
            }),
            "designs[0].pick"
        );
        // default names are distinct (x0, x1); given ones must be too
        let mut two = ok.clone();
        two.designs.push(two.designs[0].clone());
        assert!(two.check().is_ok());
        for d in &mut two.designs {
            d.name = Some("soft".into());
        }
        assert_eq!(two.check().unwrap_err().0, "designs[1].name");
        two.designs[1].name = Some("reference".into());
        assert_eq!(two.check().unwrap_err().0, "designs[1].name");
        let mut s = ok.clone();
        s.history_every = 0;
        assert_eq!(s.check().unwrap_err().0, "history_every");
        let mut s = ok;
        s.study.spring_range = 2.0;
        assert_eq!(s.check().unwrap_err().0, "study.spring_range");
        assert!(toml::from_str::<Settings>("[[designs]]\nxx = [1]\n").is_err());
    }

    /// The check end to end: an optimisation writes its front, `evaluate` reads
    /// rows of that `front.csv` and the summary's picks and reproduces the front's J1, J2
    /// bit for bit (numbers in the CSVs are shortest round-trip text).
    #[test]
    fn evaluate_of_a_front_row_reproduces_its_objectives() {
        let root = std::env::temp_dir().join(format!("evaluate-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let progress =
            indicatif::MultiProgress::with_draw_target(indicatif::ProgressDrawTarget::hidden());
        let study = DesignSettings {
            scenarios: vec![ManoeuvreConfig {
                settle_time: 0.3,
                sample_rate: 200.0,
                ..ManoeuvreConfig::new(ManoeuvreKind::Acceleration)
            }],
            ..Default::default()
        };
        let opt = crate::kinds::optimise::Settings {
            problem: "suspension".into(),
            nsga2: optim_nsga2::Nsga2Settings {
                population_size: 6,
                max_generations: Some(1),
                ..Default::default()
            },
            suspension: Some(study.clone()),
            ..Default::default()
        };
        let ctx = |name: &str| RunContext {
            dir: crate::output::ExperimentDir::new(&root, name),
            resume: false,
            progress: &progress,
            config_dir: root.clone(),
            report: false,
            limits: Default::default(),
            inputs: Default::default(),
            fingerprint: serde_json::Value::Null,
        };
        crate::kinds::optimise::run(&opt, &ctx("opt")).unwrap();
        let front = std::fs::read_to_string(root.join("opt/acceleration/front.csv")).unwrap();
        let rows: Vec<Vec<f64>> = front
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        let mut designs: Vec<DesignSpec> = (0..rows.len())
            .map(|r| DesignSpec {
                front: Some("opt/acceleration/front.csv".into()),
                row: Some(r),
                ..Default::default()
            })
            .collect();
        designs.push(DesignSpec {
            summary: Some("opt/acceleration/summary.json".into()),
            pick: Some("asf".into()),
            ..Default::default()
        });
        let s = Settings {
            designs,
            history_every: 4,
            study,
        };
        s.check().unwrap();
        let summary = run(&s, &ctx("eval")).unwrap();
        let sc = &summary["scenarios"]["acceleration"];
        assert_eq!(sc["reference"]["j1"].as_f64(), Some(1.0));
        for (r, row) in rows.iter().enumerate() {
            let got = &sc[format!("acceleration row {r}")];
            // J1, J2 follow the ten gains in front.csv
            assert_eq!(got["j1"].as_f64(), Some(row[N_VARIABLES]), "row {r}");
            assert_eq!(got["j2"].as_f64(), Some(row[N_VARIABLES + 1]), "row {r}");
        }
        let opt_summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(root.join("opt/acceleration/summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(
            sc["acceleration.asf"]["j1"],
            opt_summary["picks"]["asf"]["design"]["j1"]
        );
        for f in [
            "designs.toml",
            "acceleration/indices.csv",
            "acceleration/histories.csv",
            "acceleration/histories.svg",
            "acceleration/element_forces.svg",
            "acceleration/dyno_damper_front.csv",
            "acceleration/dyno_spring_rear.svg",
            "acceleration/virtual_experiments.toml",
        ] {
            assert!(root.join("eval").join(f).is_file(), "{f}");
        }
        // designs.toml reads back as this kind's designs
        #[derive(Deserialize)]
        struct Back {
            experiment: BackExp,
        }
        #[derive(Deserialize)]
        struct BackExp {
            evaluate: Settings,
        }
        let text = std::fs::read_to_string(root.join("eval/designs.toml")).unwrap();
        let back: Back = toml::from_str(&text).unwrap();
        let x0 = back.experiment.evaluate.designs[0].x.clone().unwrap();
        assert_eq!(x0, rows[0][..N_VARIABLES].to_vec());
        assert_eq!(VARIABLE_NAMES.len(), x0.len());
        // virtual_experiments.toml is a valid config of virtual experiments on the designs
        let path = root.join("eval/acceleration/virtual_experiments.toml");
        let loaded = crate::config::parse(&path, std::fs::read_to_string(&path).unwrap()).unwrap();
        assert_eq!(loaded.len(), rows.len() + 1);
        for l in &loaded {
            assert!(
                l.config.validate(l, &Default::default()).is_empty(),
                "{}",
                l.config.name
            );
        }
        let _ = std::fs::remove_dir_all(&root);
    }

    /// Issue 19: a row of a richer-space run's `front.csv` (ten gains and the extra
    /// variables) and its `designs.toml` fragment are evaluable with the same `space`
    /// table, and reproduce the front's J1, J2 bit for bit; a plain front is refused with
    /// the missing column, and no `virtual_experiments.toml` is written (a virtual
    /// experiment cannot carry the extras).
    #[test]
    fn evaluate_of_a_richer_space_front_row_reproduces_its_objectives() {
        let root = std::env::temp_dir().join(format!("evaluate-space-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let progress =
            indicatif::MultiProgress::with_draw_target(indicatif::ProgressDrawTarget::hidden());
        let study = DesignSettings {
            scenarios: vec![ManoeuvreConfig {
                settle_time: 0.3,
                sample_rate: 200.0,
                ..ManoeuvreConfig::new(ManoeuvreKind::Braking)
            }],
            space: suspension_design::space::SpaceSettings {
                position_damping_range: Some(0.5),
                inerter_max_kg: Some([10.0, 50.0]),
                ..Default::default()
            },
            ..Default::default()
        };
        let opt = crate::kinds::optimise::Settings {
            problem: "suspension".into(),
            nsga2: optim_nsga2::Nsga2Settings {
                population_size: 6,
                max_generations: Some(1),
                ..Default::default()
            },
            suspension: Some(study.clone()),
            ..Default::default()
        };
        let ctx = |name: &str| RunContext {
            dir: crate::output::ExperimentDir::new(&root, name),
            resume: false,
            progress: &progress,
            config_dir: root.clone(),
            report: false,
            limits: Default::default(),
            inputs: Default::default(),
            fingerprint: serde_json::Value::Null,
        };
        crate::kinds::optimise::run(&opt, &ctx("opt")).unwrap();
        let front = std::fs::read_to_string(root.join("opt/braking/front.csv")).unwrap();
        let rows: Vec<Vec<f64>> = front
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        let n = N_VARIABLES + 4;
        let designs: Vec<DesignSpec> = (0..rows.len())
            .map(|r| DesignSpec {
                front: Some("opt/braking/front.csv".into()),
                row: Some(r),
                ..Default::default()
            })
            .collect();
        let s = Settings {
            designs,
            history_every: 4,
            study: study.clone(),
        };
        s.check().unwrap();
        let summary = run(&s, &ctx("eval")).unwrap();
        let sc = &summary["scenarios"]["braking"];
        assert_eq!(sc["reference"]["j1"].as_f64(), Some(1.0));
        for (r, row) in rows.iter().enumerate() {
            let got = &sc[format!("braking row {r}")];
            assert_eq!(got["j1"].as_f64(), Some(row[n]), "row {r}");
            assert_eq!(got["j2"].as_f64(), Some(row[n + 1]), "row {r}");
            assert_eq!(
                summary["designs"][r]["extra"]["b2"].as_f64(),
                Some(row[n - 1])
            );
        }
        assert!(!root.join("eval/braking/virtual_experiments.toml").exists());
        // designs.toml reads back as explicit designs, and gives the same numbers
        #[derive(Deserialize)]
        struct Back {
            experiment: BackExp,
        }
        #[derive(Deserialize)]
        struct BackExp {
            evaluate: Settings,
        }
        let text = std::fs::read_to_string(root.join("eval/designs.toml")).unwrap();
        let mut back: Back = toml::from_str(&text).unwrap();
        back.experiment.evaluate.study = study.clone();
        back.experiment.evaluate.check().unwrap();
        let again = run(&back.experiment.evaluate, &ctx("again")).unwrap();
        assert_eq!(again["scenarios"], summary["scenarios"]);
        // explicit values of the wrong length name the key
        let short = Settings {
            designs: vec![DesignSpec {
                x: Some(vec![1.0; N_VARIABLES]),
                ..Default::default()
            }],
            study: study.clone(),
            ..Default::default()
        };
        assert_eq!(short.check().unwrap_err().0, "designs[0].x");
        // a richer study cannot read a plain front: it has no column `d1`
        let plain_front = root.join("plain.csv");
        std::fs::write(
            &plain_front,
            "k1,k2,c1,c2,c3,c4,c5,c6,c7,c8,J1,J2\n1,1,1,1,1,1,1,1,1,1,1,1\n",
        )
        .unwrap();
        let wrong = Settings {
            designs: vec![DesignSpec {
                front: Some("plain.csv".into()),
                row: Some(0),
                ..Default::default()
            }],
            study,
            ..Default::default()
        };
        let e = run(&wrong, &ctx("wrong")).unwrap_err().to_string();
        assert!(e.contains("no column `d1`"), "{e}");
        let _ = std::fs::remove_dir_all(&root);
    }
}
