//! `kind = "optimise"`: multi-objective optimisation with NSGA-II (`optim-nsga2`).
//! `problem` names a test problem (ZDT1-4, ZDT6, DTLZ1-2, SRN, CONSTR, BNH), or
//! `"suspension"`: the suspension optimisation of thesis chapter 5 ([`suspension`]).
//!
//! A checkpoint is written atomically to `DIR/<name>/checkpoint.json` at most every 2 s,
//! after the last generation and when the run is stopped by SIGINT/SIGTERM (the library
//! hands it to this shell's sink; it touches no file). It carries the library's state, the
//! generation log so far and the run's fingerprint (the resolved experiment: kind, problem,
//! every setting). `suspension run` resumes from it - bit for bit the uninterrupted result,
//! `generations.csv` and `generations.json` included - and refuses the checkpoint of
//! another run, naming the first setting that differs (only the termination criteria,
//! `parallel` and the resource limits may change, to extend a run); `--fresh` starts over.
//! **What an interruption loses:** SIGINT/SIGTERM nothing (the generation in progress
//! finishes, its checkpoint is written, the process exits with an error saying so); a
//! `kill -9` or a crash at most the last ~2 s of generations, which the resumed run
//! recomputes; a power cut at most everything since the last durable write (checkpoints
//! are not fsync'ed while running; the final one is).

use std::path::PathBuf;

use optim_nsga2::indicators::{hypervolume, igd};
use optim_nsga2::problems::{TestProblem, parse_front_csv};
use optim_nsga2::{
    Checkpoint, Control, GenerationReport, GenerationSummary, Nsga2, Nsga2Result, Nsga2Settings,
    Problem,
};
use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::RunContext;
use crate::error::KindError;
use crate::output::ExperimentDir;
use report::{Table, json_number};

pub mod space;
pub mod suspension;

/// `[experiment.optimise]` settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// Test problem name (`zdt1`, ..., `dtlz2`, `srn`, `constr`, `bnh`).
    pub problem: String,
    /// Number of design variables (default: the problem's standard, e.g. 30 for ZDT1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub variables: Option<usize>,
    /// Number of objectives (DTLZ only; default 3 for DTLZ, 2 otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub objectives: Option<usize>,
    /// Reference front CSV (relative to the config's folder). Default: the jMetal front of
    /// the problem in `reference_front_dir`, when there is one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_front: Option<PathBuf>,
    /// Folder of the jMetal reference fronts (relative to the config's folder).
    pub reference_front_dir: PathBuf,
    /// Hypervolume reference point (default 1.1 per objective, as the pymoo comparison).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hypervolume_reference: Option<Vec<f64>>,
    /// The algorithm's settings (population, seed, operators, budget, stall).
    pub nsga2: Nsga2Settings,
    /// Settings of `problem = "suspension"` (thesis chapter 5; default: its defaults).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub suspension: Option<suspension::Settings>,
}

impl Default for Settings {
    /// ZDT1 at pymoo's budget: population 100, 25,000 evaluations, SBX p 0.9 eta 20,
    /// polynomial mutation eta 20 with probability 1/n.
    fn default() -> Self {
        Self {
            problem: "zdt1".into(),
            variables: None,
            objectives: None,
            reference_front: None,
            reference_front_dir: PathBuf::from("../../shared/data/nsga2/reference_fronts"),
            hypervolume_reference: None,
            nsga2: Nsga2Settings {
                max_evaluations: Some(25_000),
                ..Nsga2Settings::default()
            },
            suspension: None,
        }
    }
}

impl Settings {
    fn problem(&self) -> Result<TestProblem, optim_nsga2::Error> {
        TestProblem::named(&self.problem, self.variables, self.objectives)
    }

    fn reference_point(&self, m: usize) -> Vec<f64> {
        self.hypervolume_reference
            .clone()
            .unwrap_or_else(|| vec![1.1; m])
    }

    /// The memory and work of the run (issue 15), estimated by `optim-nsga2` (test
    /// problems: ~20 operations per variable per evaluation) or `suspension-design`.
    pub fn cost(&self) -> core_math::budget::Cost {
        if self.problem == "suspension" {
            // scenario keys live in [experiment.optimise.suspension], nsga2 beside it
            let mut cost = self
                .suspension
                .clone()
                .unwrap_or_default()
                .cost(&self.nsga2);
            for item in &mut cost.items {
                item.keys = item
                    .keys
                    .split(", ")
                    .map(|k| {
                        if k.starts_with("nsga2.") {
                            k.to_string()
                        } else {
                            format!("suspension.{k}")
                        }
                    })
                    .collect::<Vec<_>>()
                    .join(", ");
            }
            return cost;
        }
        let Ok(p) = self.problem() else {
            return core_math::budget::Cost::new(); // check() names the problem
        };
        let (n, m) = (p.bounds().len(), p.num_objectives());
        let mut s = self.nsga2.clone();
        s.hypervolume_reference = Some(vec![1.1; m]);
        s.cost(n, m, p.num_constraints(), 20.0 * n as f64)
            .prefixed("nsga2")
    }

    /// Checks every value; returns the offending key and why.
    pub fn check(&self) -> Result<(), (String, String)> {
        if self.problem == "suspension" {
            suspension::check(&self.suspension.clone().unwrap_or_default())?;
            let mut s = self.nsga2.clone();
            s.hypervolume_reference = Some(vec![1.1, 1.1]);
            s.check()
                .map_err(|e| ("nsga2".to_string(), e.to_string()))?;
            return Ok(());
        }
        if self.suspension.is_some() {
            return Err((
                "suspension".into(),
                format!("given, but problem = \"{}\"", self.problem),
            ));
        }
        for (key, v) in [
            ("variables", self.variables),
            ("objectives", self.objectives),
        ] {
            if let Some(v) = v
                && v > TestProblem::MAX_DIMENSION
            {
                return Err((
                    key.into(),
                    format!("{v}: at most {} (issue 15)", TestProblem::MAX_DIMENSION),
                ));
            }
        }
        let p = self
            .problem()
            .map_err(|e| ("problem".to_string(), e.to_string()))?;
        let m = p.num_objectives();
        let r = self.reference_point(m);
        if r.len() != m || r.iter().any(|v| !v.is_finite()) {
            return Err((
                "hypervolume_reference".into(),
                format!("needs {m} finite values, got {r:?}"),
            ));
        }
        let mut s = self.nsga2.clone();
        s.hypervolume_reference = Some(r);
        s.check()
            .map_err(|e| ("nsga2".to_string(), e.to_string()))?;
        Ok(())
    }
}

/// Runs (or resumes) the optimisation, writes the population, front, log, plot; returns
/// the summary.
pub fn run(
    s: &Settings,
    ctx: &RunContext<'_>,
) -> Result<serde_json::Value, crate::error::KindError> {
    if s.problem == "suspension" {
        return suspension::run(&s.suspension.clone().unwrap_or_default(), &s.nsga2, ctx);
    }
    let problem = s.problem()?;
    let m = problem.num_objectives();
    let reference = s.reference_point(m);
    let mut settings = s.nsga2.clone();
    settings.hypervolume_reference = Some(reference.clone());
    let nsga2 = Nsga2::new(settings.check()?);

    let result = solve(&nsga2, &settings, &problem, &ctx.dir, ctx)?;

    let n = problem.bounds().len();
    let mut front = result.front_objectives();
    front.sort_by(|a, b| a[0].total_cmp(&b[0]));
    // The exact hypervolume is exponential in the objectives: beyond 4 it is left out
    // (null), as in the generation log (issue 15).
    let hv = if m > optim_nsga2::MAX_LOG_HYPERVOLUME_OBJECTIVES {
        f64::NAN
    } else if front.is_empty() {
        0.0
    } else {
        hypervolume(&front, &reference)?
    };
    // Reference front.
    let ref_path = s
        .reference_front
        .clone()
        .or_else(|| {
            problem
                .reference_front_file()
                .map(|f| s.reference_front_dir.join(f))
        })
        .map(|p| ctx.input(&p));
    let ref_front = match &ref_path {
        Some(p) if p.is_file() => {
            let text = std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
            Some(parse_front_csv(&text).map_err(|e| format!("{}: {e}", p.display()))?)
        }
        Some(p) => {
            if s.reference_front.is_some() {
                return Err(format!("reference front {} not found", p.display()).into());
            }
            eprintln!(
                "note: no reference front at {} - IGD and the reference curve are left out",
                p.display()
            );
            None
        }
        None => None,
    };
    let igd_value = match (&ref_front, front.is_empty()) {
        (Some(r), false) => Some(igd(&front, r)?),
        _ => None,
    };
    let name = problem.kind().name();
    let files =
        report::fronts::artifacts(name, &result.population, n, &front, ref_front.as_deref());
    ctx.dir.write_artifacts(&files)?;

    Ok(json!({
        "problem": problem.kind().name(),
        "variables": n,
        "objectives": m,
        "seed": settings.seed,
        "hypervolume": json_number(hv),
        "hypervolume_reference": reference,
        "igd": igd_value.map(json_number),
        "reference_front": ref_path.filter(|p| p.is_file()).map(|p| p.display().to_string()),
        "generations": result.generation,
        "evaluations": result.evaluations,
        "failed_evaluations": result.failed_evaluations,
        "front_size": front.len(),
        "termination": result.termination.to_string(),
    }))
}

/// The checkpoint file of the CLI (`checkpoint.json`): the library's [`Checkpoint`] with
/// what the library does not know - the fingerprint of the run (every setting of the
/// experiment, resolved) and the generation log so far, so a resumed run's
/// `generations.csv` / `.json` are those of the uninterrupted run byte for byte (issue 15).
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RunCheckpoint {
    /// Always [`RUN_CHECKPOINT_FORMAT`].
    format: String,
    /// [`RUN_CHECKPOINT_VERSION`].
    version: u32,
    /// The resolved experiment (the kind, every setting) and the tool version.
    fingerprint: serde_json::Value,
    /// The generation log up to and including `nsga2.generation`.
    log: Vec<GenerationSummary>,
    /// The library's state.
    nsga2: Checkpoint,
}

const RUN_CHECKPOINT_FORMAT: &str = "suspension optimise checkpoint";
const RUN_CHECKPOINT_VERSION: u32 = 1;

/// How often a running optimisation rewrites its checkpoint: at most every 2 s (and after
/// the last generation, and on SIGINT/SIGTERM). A `kill -9` loses at most the last ~2 s of
/// generations; the resumed run recomputes them to the same result (issue 16: rewriting it
/// after every generation was ~40 % of a fast problem's CPU). The environment variable
/// `SUSPENSION_CHECKPOINT_INTERVAL_S` overrides it (tests).
fn checkpoint_interval() -> std::time::Duration {
    let s = std::env::var("SUSPENSION_CHECKPOINT_INTERVAL_S")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|v| v.is_finite() && *v >= 0.0)
        .unwrap_or(2.0);
    std::time::Duration::from_secs_f64(s)
}

/// Settings that may change between an interrupted run and its resumption: the
/// termination criteria (to extend a run), `parallel` (the result does not depend on it),
/// the resource limits.
const RESUMABLE_KEYS: [&str; 6] = [
    "max_generations",
    "max_evaluations",
    "stall",
    "parallel",
    "max_memory_gib",
    "max_work",
];

/// The first dotted key where two fingerprints differ (`None`: the same run), ignoring
/// [`RESUMABLE_KEYS`].
fn differing_key(a: &serde_json::Value, b: &serde_json::Value, path: &str) -> Option<String> {
    use serde_json::Value;
    let join = |k: &str| {
        if path.is_empty() {
            k.to_string()
        } else {
            format!("{path}.{k}")
        }
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter()
                .filter(|k| !RESUMABLE_KEYS.contains(&k.as_str()))
                .find_map(|k| match (x.get(k), y.get(k)) {
                    (Some(u), Some(v)) => differing_key(u, v, &join(k)),
                    _ => Some(join(k)),
                })
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (u, v))| differing_key(u, v, &format!("{path}[{i}]"))),
        _ if a == b => None,
        _ => Some(if path.is_empty() {
            "(the run)".into()
        } else {
            path.to_string()
        }),
    }
}

/// Runs or resumes NSGA-II on `problem`, checkpointing to `dir/checkpoint.json` (at most
/// every [`checkpoint_interval`], after the last generation and on SIGINT/SIGTERM, with
/// the generation log and the run's fingerprint) and writing `generations.json` /
/// `generations.csv` into `dir`. A checkpoint of another run (any setting but the
/// termination criteria differs) is refused, naming the key.
pub(crate) fn solve<P: Problem>(
    nsga2: &Nsga2,
    settings: &Nsga2Settings,
    problem: &P,
    dir: &ExperimentDir,
    ctx: &RunContext<'_>,
) -> Result<Nsga2Result<P::Side>, KindError> {
    let checkpoint_path = dir.file("checkpoint.json");
    std::fs::create_dir_all(dir.path()).map_err(|e| format!("{}: {e}", dir.path().display()))?;
    let fresh = "(run with --fresh to start over)";
    let at = checkpoint_path.display();
    // What the checkpoint records and a resume must match: the settings and the inputs.
    let fingerprint = ctx.run_fingerprint();
    let resumed_from: Option<RunCheckpoint> = if ctx.resume && checkpoint_path.is_file() {
        let text = std::fs::read_to_string(&checkpoint_path)
            .map_err(|e| format!("{at}: reading checkpoint: {e} {fresh}"))?;
        let cp: RunCheckpoint = serde_json::from_str(&text).map_err(|e| {
            format!("{at}: not a checkpoint of this version of suspension: {e} {fresh}")
        })?;
        if cp.format != RUN_CHECKPOINT_FORMAT || cp.version != RUN_CHECKPOINT_VERSION {
            return Err(format!(
                "{at}: checkpoint format {:?} version {} is not {RUN_CHECKPOINT_FORMAT:?} \
                 version {RUN_CHECKPOINT_VERSION} {fresh}",
                cp.format, cp.version
            )
            .into());
        }
        if let Some(key) = differing_key(&cp.fingerprint, &fingerprint, "") {
            return Err(format!(
                "{at}: the checkpoint is of another run: `{key}` differs (only the \
                 termination settings may change to extend a run) {fresh}"
            )
            .into());
        }
        Some(cp)
    } else {
        None
    };

    // Generations are numbered as in the summary: 0 is the initial population, the bar
    // ends at `gen G/G` for `max_generations = G` (issue 17: it showed `gen 7/7` for 6).
    let total = settings
        .max_generations
        .map(|g| g as u64)
        .or(settings
            .max_evaluations
            .map(|e| (e / settings.population_size.max(1)).saturating_sub(1) as u64))
        .unwrap_or(0);
    let bar = ctx.progress.add(indicatif::ProgressBar::new(total));
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] gen {pos}/{len} {msg}")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(
        dir.path()
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
    );
    // The log: the earlier part of a resumed run, then this invocation's generations.
    let log = std::cell::RefCell::new(
        resumed_from
            .as_ref()
            .map(|cp| {
                let mut l = cp.log.clone();
                l.retain(|r| r.generation <= cp.nsga2.generation);
                l
            })
            .unwrap_or_default(),
    );
    let interrupt = crate::interrupt::Guard::new();
    let mut observer = |r: &GenerationReport<'_, P::Side>| {
        bar.set_position(r.summary.generation as u64);
        if let Some(hv) = r.summary.hypervolume {
            bar.set_message(format!("HV {hv:.4}"));
        }
        let mut log = log.borrow_mut();
        log.retain(|x| x.generation < r.summary.generation);
        log.push(r.summary.clone());
        if interrupt.requested() {
            Control::Stop
        } else {
            Control::Continue
        }
    };
    let interval = checkpoint_interval();
    let mut last_write: Option<std::time::Instant> = None;
    let mut latest: Option<Checkpoint> = None;
    let file_text = |cp: &Checkpoint| -> Result<String, String> {
        let log = log.borrow();
        let run = RunCheckpoint {
            format: RUN_CHECKPOINT_FORMAT.into(),
            version: RUN_CHECKPOINT_VERSION,
            fingerprint: fingerprint.clone(),
            log: log
                .iter()
                .filter(|r| r.generation <= cp.generation)
                .cloned()
                .collect(),
            nsga2: cp.clone(),
        };
        serde_json::to_string(&run).map_err(|e| e.to_string())
    };
    let mut sink = |cp: &Checkpoint| -> std::io::Result<()> {
        // Replaced atomically but not fsync'ed (`replace_unsynced`: an fsync costs ~10 ms);
        // the last one is written again durably at the end.
        if last_write.is_none_or(|t| t.elapsed() >= interval) {
            let text = file_text(cp).map_err(std::io::Error::other)?;
            telemetry::atomic::replace_unsynced(&checkpoint_path, text.as_bytes())
                .map_err(std::io::Error::other)?;
            last_write = Some(std::time::Instant::now());
        }
        latest = Some(cp.clone());
        Ok(())
    };
    let result = match &resumed_from {
        Some(cp) => nsga2
            .resume(problem, &cp.nsga2, &mut observer, Some(&mut sink))
            .map_err(|e| {
                format!(
                    "cannot resume from {}: {e} {fresh}",
                    checkpoint_path.display()
                )
            })?,
        None => nsga2.run_with(problem, &mut observer, Some(&mut sink))?,
    };
    bar.finish_and_clear();
    if let Some(cp) = &latest {
        // the last checkpoint: replaced atomically now, synced with the experiment's other
        // files by `ExperimentDir::finish` (one sync per experiment, issue 16); when the
        // run stops here (interrupted), synced at once
        let text = file_text(cp)?;
        dir.write_text("checkpoint.json", &text)?;
        if interrupt.requested() {
            crate::output::write_atomic(&checkpoint_path, text.as_bytes())?;
        }
    }
    if interrupt.requested() {
        let g = latest.as_ref().map_or(0, |c| c.generation);
        return Err(format!(
            "interrupted: stopped after generation {g}, checkpoint saved to {} - run the same \
             command again to resume",
            checkpoint_path.display()
        )
        .into());
    }
    drop(interrupt);
    if let Some(cp) = &resumed_from {
        eprintln!(
            "{}: resumed from the checkpoint of generation {}",
            dir.path().display(),
            cp.nsga2.generation
        );
    }

    let full_log = log.into_inner();
    let json = serde_json::to_string_pretty(&full_log).map_err(|e| e.to_string())?;
    dir.write_text("generations.json", &json)?;
    let column = |f: fn(&GenerationSummary) -> f64| full_log.iter().map(f).collect();
    dir.write_csv(
        "generations.csv",
        &Table::new()
            .column("generation", column(|r| r.generation as f64))
            .column("evaluations", column(|r| r.evaluations as f64))
            .column("front_size", column(|r| r.front_size as f64))
            .column("hypervolume", column(|r| r.hypervolume.unwrap_or(f64::NAN))),
    )?;
    dir.write_artifacts(&report::fronts::convergence(&full_log))?;

    Ok(result)
}
