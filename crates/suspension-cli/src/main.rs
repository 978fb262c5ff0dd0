//! `suspension`: runs batches of suspension-engineering experiments from TOML configs.
//!
//! ```text
//! suspension run [CONFIG.toml...] [--out DIR] [--jobs N] [--fresh]
//! suspension validate CONFIG.toml...
//! suspension report DIR
//! suspension run CONFIG.toml... --shard K/N --out DIR   # one of N parts (issue 20)
//! suspension collect DIR... --out STUDY                 # merge shards: STUDY/study.csv
//! suspension slurm CONFIG.toml... --shards N --out DIR [--submit]
//! ```
//!
//! Each config holds `[[experiment]]` tables with a unique `name`, a `kind` and the kind's
//! settings in a sub-table named after the kind (see `docs/config.md`). `run` writes, per
//! experiment, `DIR/<name>/summary.json`, CSV tables, SVG plots and `config.resolved.toml`
//! (every setting, defaults filled in). Without a config, `run` runs the built-in
//! quickstart (`configs/quickstart.toml`, compiled in).
//!
//! This crate only wires the library crates together; the computation lives in them.

#![warn(missing_docs)]

mod collect;
mod config;
mod error;
mod interrupt;
mod kinds;
mod output;
mod pages;
mod provenance;
mod shard;
mod slurm;
mod sweep;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use core_math::budget::Limits;

use crate::config::Loaded;
use crate::error::CliError;
use crate::output::ExperimentDir;

/// The built-in default experiments, run by `suspension run` without a config.
const QUICKSTART: &str = include_str!("../../../configs/quickstart.toml");

#[derive(Debug, Parser)]
#[command(
    name = "suspension",
    version,
    about = "Off-road motorcycle suspension engineering: run experiments from TOML configs",
    long_about = "Runs batches of experiments (road synthesis and analysis, telemetry statistics, \
                  multi-objective optimisation, ...) described by TOML configs, and writes each \
                  experiment's summary.json, CSV tables and SVG plots. See docs/config.md."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run every experiment of the given configs (the built-in quickstart when none is given).
    Run {
        /// Config files (TOML, one or more `[[experiment]]` tables each).
        configs: Vec<PathBuf>,
        /// Output folder; each experiment writes into `DIR/<name>/`.
        #[arg(long, short, default_value = "out")]
        out: PathBuf,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long, short)]
        jobs: Option<usize>,
        /// Ignore checkpoints of earlier interrupted runs and start afresh.
        #[arg(long)]
        fresh: bool,
        /// Do not write `report.html` per experiment and `index.html` per run folder.
        #[arg(long)]
        no_report: bool,
        #[command(flatten)]
        budget: BudgetArgs,
        /// Run only shard K of N (`--shard 2/8`): experiment i (0-based, config order) is in
        /// shard i mod N + 1; writes `DIR/shard-K-of-N.json` for `collect`.
        #[arg(long, value_parser = shard::parse)]
        shard: Option<shard::Shard>,
    },
    /// Draw `report.html` again for an experiment folder, or for every experiment of a run
    /// folder and its `index.html`, from the files alone (nothing is run).
    Report {
        /// An experiment folder (holding `summary.json`) or a run folder (`--out` of a run).
        dir: PathBuf,
    },
    /// Check configs without running them: syntax, unknown keys, values, unique names,
    /// the resource budget.
    Validate {
        /// Config files.
        #[arg(required = true)]
        configs: Vec<PathBuf>,
        #[command(flatten)]
        budget: BudgetArgs,
    },
    /// Merge the folders of a sharded run (`run --shard K/N`) into one study folder with
    /// `study.csv`; reports missing or failed shards with the experiments they held.
    Collect {
        /// Folders the shards wrote into (their `--out`).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// The study folder (may be one of the DIRs).
        #[arg(long, short)]
        out: PathBuf,
    },
    /// Write a Slurm job array (one shard per array task) and a collect job after it;
    /// `--submit` submits them with sbatch.
    Slurm {
        /// Config files.
        #[arg(required = true)]
        configs: Vec<PathBuf>,
        #[command(flatten)]
        args: slurm::SlurmArgs,
        #[command(flatten)]
        budget: BudgetArgs,
    },
}

/// The resource budget every experiment's settings are checked against before it runs.
#[derive(Debug, Clone, clap::Args)]
struct BudgetArgs {
    /// Memory limit per experiment: a size with a unit (`8GiB`, `512MiB`, `2G`; a bare
    /// number is GiB). Default 4GiB. An experiment's `max_memory_gib` overrides it.
    #[arg(long, value_parser = parse_memory)]
    max_memory: Option<u64>,
    /// Work limit per experiment [operations, ~1e9 per second of one core]. Default 1e12.
    /// An experiment's `max_work` overrides it.
    #[arg(long, value_parser = parse_work)]
    max_work: Option<u64>,
}

impl BudgetArgs {
    /// The flags as given, for the runs a `slurm` script starts.
    fn pass_on(&self) -> Vec<String> {
        let mut v = Vec::new();
        if let Some(m) = self.max_memory {
            v.extend(["--max-memory".to_string(), format!("{m}B")]);
        }
        if let Some(w) = self.max_work {
            v.extend(["--max-work".to_string(), w.to_string()]);
        }
        v
    }

    fn limits(&self) -> Limits {
        let d = Limits::default();
        Limits {
            memory: self.max_memory.unwrap_or(d.memory),
            work: self.max_work.unwrap_or(d.work),
        }
    }
}

/// `8GiB`, `512MiB`, `2G`, `1.5T`, `4096K`, `123B`; a bare number is GiB.
fn parse_memory(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == 'E'))
        .unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let v: f64 = number
        .parse()
        .map_err(|_| format!("`{text}` is not a size (e.g. 8GiB, 512MiB)"))?;
    let scale = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "g" | "gb" | "gib" => (1u64 << 30) as f64,
        "b" => 1.0,
        "k" | "kb" | "kib" => 1024.0,
        "m" | "mb" | "mib" => (1u64 << 20) as f64,
        "t" | "tb" | "tib" => (1u64 << 40) as f64,
        u => return Err(format!("unknown unit `{u}` (use B, KiB, MiB, GiB or TiB)")),
    };
    if !(v.is_finite() && v > 0.0) {
        return Err(format!("`{text}` must be a size > 0"));
    }
    Ok(core_math::budget::saturate(v * scale))
}

/// A positive number of operations (`1e13`).
fn parse_work(text: &str) -> Result<u64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(core_math::budget::saturate(v)),
        _ => Err(format!(
            "`{text}` is not a number of operations > 0 (e.g. 1e13)"
        )),
    }
}

/// The most worker threads `--jobs` gets: 4 per core (more only adds switching; 10,000
/// threads or `--jobs 18446744073709551615` made the process hang, issue 15).
fn max_jobs() -> usize {
    4 * std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// What a kind's runner gets besides its settings.
pub struct RunContext<'a> {
    /// The experiment's output folder.
    pub dir: ExperimentDir,
    /// Resume from checkpoints in `dir` when they exist.
    pub resume: bool,
    /// Progress display (hidden when stderr is not a terminal).
    pub progress: &'a indicatif::MultiProgress,
    /// The config file's folder, against which relative input paths are resolved.
    pub config_dir: PathBuf,
    /// Write `report.html` (and the run's `index.html`).
    pub report: bool,
    /// The experiment's resource limits (for sizes known only once an input is read).
    pub limits: Limits,
    /// The input files read, as the config gave them and as resolved (recorded by
    /// [`RunContext::input`] for the provenance and the rerunnable resolved config).
    pub inputs: std::sync::Mutex<Vec<provenance::Input>>,
    /// Everything that determines the run: the resolved experiment (kind, every setting)
    /// and the tool version. Checkpoints carry it; a resume with another is refused.
    pub fingerprint: serde_json::Value,
}

fn report(errors: &[CliError]) {
    for e in errors {
        eprintln!("error: {e}");
    }
    eprintln!(
        "{} error{} found",
        errors.len(),
        if errors.len() == 1 { "" } else { "s" }
    );
}

fn load_or_builtin(
    configs: &[PathBuf],
    limits: &Limits,
    out: &std::path::Path,
) -> Result<Vec<Loaded>, Vec<CliError>> {
    if configs.is_empty() {
        // The built-in copy is labelled with the file it was compiled from - in the source
        // tree it was built from when that still exists, so that its relative paths (the
        // fixture lap) resolve from any working directory (issue 15) - else
        // `configs/quickstart.toml` relative to the working directory.
        let compiled = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/quickstart.toml");
        let label = if std::path::Path::new(compiled).is_file() {
            PathBuf::from(compiled)
        } else {
            PathBuf::from("configs/quickstart.toml")
        };
        eprintln!("no config given: running the built-in copy of configs/quickstart.toml");
        let mut exps = config::parse(&label, QUICKSTART.to_string()).map_err(|e| vec![e])?;
        // Without the source tree the fixture lap is missing: the estimate step then reads
        // the virtual experiment this quickstart has just run (self-contained).
        let dir = label.parent().map(PathBuf::from).unwrap_or_default();
        for l in &mut exps {
            if let Some(e) = l.config.estimate.as_mut()
                && !e.file.is_absolute()
                && !dir.join(&e.file).is_file()
            {
                let own = std::path::absolute(out.join("quickstart-virtual-test1/virtual.mcap"))
                    .unwrap_or_else(|_| out.join("quickstart-virtual-test1/virtual.mcap"));
                eprintln!(
                    "note: {} not found: `{}` estimates the quickstart's own virtual test 1 ({})",
                    dir.join(&e.file).display(),
                    l.config.name,
                    own.display()
                );
                e.file = own;
            }
        }
        let errors: Vec<CliError> = exps
            .iter()
            .flat_map(|l| l.config.validate(l, limits))
            .collect();
        if errors.is_empty() {
            Ok(exps)
        } else {
            Err(errors)
        }
    } else {
        config::load(configs, limits)
    }
}

fn run(
    configs: &[PathBuf],
    out: PathBuf,
    jobs: Option<usize>,
    fresh: bool,
    limits: &Limits,
    write_report: bool,
    shard: Option<shard::Shard>,
) -> ExitCode {
    let experiments = match load_or_builtin(configs, limits, &out) {
        Ok(e) => e,
        Err(errors) => {
            report(&errors);
            return ExitCode::from(2);
        }
    };
    let (experiments, manifest) = match shard {
        None => (experiments, None),
        Some(s) => match shard::begin(experiments, s, &out) {
            Ok((mine, m)) => (mine, Some(m)),
            Err(e) => {
                report(&[e]);
                return ExitCode::from(1);
            }
        },
    };
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(j) = jobs {
        if j == 0 {
            eprintln!("error: --jobs must be at least 1");
            return ExitCode::from(2);
        }
        let cap = max_jobs();
        let j = if j > cap {
            eprintln!(
                "note: --jobs {j} capped at {cap} (4 threads per core of this machine; more only \
                 adds switching)"
            );
            cap
        } else {
            j
        };
        builder = builder.num_threads(j);
    }
    let pool = match builder.build() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: cannot start {jobs:?} worker threads: {e}");
            return ExitCode::from(2);
        }
    };
    let progress = indicatif::MultiProgress::with_draw_target(
        indicatif::ProgressDrawTarget::stderr_with_hz(10),
    );
    let mut failed = 0usize;
    for (i, l) in experiments.iter().enumerate() {
        let name = &l.config.name;
        let started = Instant::now();
        let ctx = RunContext {
            dir: ExperimentDir::new(&out, name),
            resume: !fresh,
            progress: &progress,
            config_dir: l
                .source
                .path
                .parent()
                .map(PathBuf::from)
                .unwrap_or_else(|| PathBuf::from(".")),
            report: write_report,
            limits: l.config.limits(limits),
            inputs: std::sync::Mutex::default(),
            fingerprint: serde_json::json!({
                "tool": concat!("suspension ", env!("CARGO_PKG_VERSION")),
                "experiment": serde_json::to_value(l.config.resolved()).unwrap_or_default(),
            }),
        };
        // The run owns its folder: a second concurrent run into it fails here at once
        // (issue 15), and temporaries left by killed runs are removed.
        let _lock = match telemetry::atomic::DirLock::acquire(ctx.dir.path()) {
            Ok((lock, stale)) => {
                if stale > 0 {
                    eprintln!(
                        "{}: removed {stale} temporary file{} of an interrupted run",
                        ctx.dir.path().display(),
                        if stale == 1 { "" } else { "s" }
                    );
                }
                lock
            }
            Err(e) => {
                failed += 1;
                eprintln!("error: experiment `{name}`: {e}");
                continue;
            }
        };
        let result = pool.install(|| kinds::run_experiment(l, &ctx));
        match result {
            Ok(()) => eprintln!(
                "{name} ({}): done in {:.2} s -> {}",
                l.config.kind.as_str(),
                started.elapsed().as_secs_f64(),
                ctx.dir.file("summary.json").display()
            ),
            Err(e) => {
                failed += 1;
                eprintln!("error: {e}");
            }
        }
        // A signal stopped the run (its checkpoint is saved): start nothing more, and
        // leave a shard's manifest `running`, so collect names what is left to resubmit.
        if let Some(code) = interrupt::stop_code() {
            let left = experiments.len() - i - 1;
            eprintln!(
                "interrupted: {left} experiment{} not started{}",
                if left == 1 { "" } else { "s" },
                if manifest.is_some() {
                    "; the shard stays `running` (resubmit it to finish)"
                } else {
                    ""
                }
            );
            return ExitCode::from(code);
        }
    }
    let listed: Vec<(String, String)> = experiments
        .iter()
        .map(|l| (l.config.name.clone(), l.config.kind.as_str().to_string()))
        .collect();
    // a shard's index would list only its own experiments (and race the other shards')
    if write_report
        && manifest.is_none()
        && let Err(e) = pages::write_index(&out, &listed)
    {
        eprintln!("error: {e}");
        failed += 1;
    }
    if let Some(m) = manifest
        && let Err(e) = shard::finish(m, &out)
    {
        eprintln!("error: {e}");
        failed += 1;
    }
    if failed > 0 {
        eprintln!("{failed} of {} experiments failed", experiments.len());
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    interrupt::install();
    match cli.command {
        Command::Run {
            configs,
            out,
            jobs,
            fresh,
            no_report,
            budget,
            shard,
        } => run(
            &configs,
            out,
            jobs,
            fresh,
            &budget.limits(),
            !no_report,
            shard,
        ),
        Command::Report { dir } => match pages::rebuild(&dir) {
            Ok(n) => {
                eprintln!(
                    "{n} page{} written in {}",
                    if n == 1 { "" } else { "s" },
                    dir.display()
                );
                ExitCode::SUCCESS
            }
            Err(errors) => {
                report(&errors);
                ExitCode::from(1)
            }
        },
        Command::Validate { configs, budget } => match config::load(&configs, &budget.limits()) {
            Ok(exps) => {
                sweep::print_validation(&exps);
                ExitCode::SUCCESS
            }
            Err(errors) => {
                report(&errors);
                ExitCode::from(2)
            }
        },
        Command::Collect { dirs, out } => collect::collect(&dirs, &out),
        Command::Slurm {
            configs,
            args,
            budget,
        } => match config::load(&configs, &budget.limits()) {
            Ok(exps) => slurm::slurm(&configs, &args, exps.len(), &budget.pass_on()),
            Err(errors) => {
                report(&errors);
                ExitCode::from(2)
            }
        },
    }
}
