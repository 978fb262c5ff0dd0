//! The experiment kinds: each has a settings section `[experiment.<kind>]` (all keys
//! optional, documented defaults) and a runner that writes its outputs and returns the
//! headline numbers for `summary.json`.

use core_math::budget::{Cost, Limits};
use serde::{Deserialize, Serialize};

use crate::RunContext;
use crate::config::Loaded;
use crate::error::{CliError, KindError};

pub mod convert;
pub mod estimate;
pub mod evaluate;
pub mod index_study;
pub mod optimise;
pub mod quarter_car;
pub mod road;
pub mod telemetry;
pub mod uncertainty;
pub mod virtual_experiment;

impl RunContext<'_> {
    /// An input file's path: as given when absolute, else relative to the config's folder
    /// (`Path::join` keeps an absolute path as it is).
    /// The path is remembered for the provenance (its size and SHA-256) and the rerunnable
    /// resolved config.
    pub fn input(&self, file: &std::path::Path) -> std::path::PathBuf {
        let p = self.config_dir.join(file);
        if let Ok(mut seen) = self.inputs.lock() {
            seen.push(crate::provenance::Input::new(file.to_path_buf(), p.clone()));
        }
        p
    }

    /// The provenance of the run so far: tool, commit, the resolved experiment's hash and
    /// every input file read until now (hashed once each; `crate::provenance`).
    pub fn provenance(&self) -> crate::provenance::Provenance {
        let empty = serde_json::Value::Null;
        let experiment = self.fingerprint.get("experiment").unwrap_or(&empty);
        match self.inputs.lock() {
            Ok(inputs) => crate::provenance::Provenance::of(experiment, &inputs),
            Err(_) => crate::provenance::Provenance::of(experiment, &[]),
        }
    }

    /// [`RunContext::fingerprint`] plus the SHA-256 of every input file read so far (key
    /// `inputs`, by path as written; absent when the run has read none, so that checkpoints
    /// of runs without inputs are those of earlier versions): what a checkpoint records
    /// and a resume must match (issue 15: "input file hashes").
    pub fn run_fingerprint(&self) -> serde_json::Value {
        let mut f = self.fingerprint.clone();
        let inputs = self.provenance().inputs;
        if !inputs.is_empty()
            && let serde_json::Value::Object(m) = &mut f
        {
            let hashes: serde_json::Map<String, serde_json::Value> = inputs
                .into_iter()
                .map(|i| (i.path, serde_json::Value::String(i.sha256)))
                .collect();
            m.insert("inputs".into(), serde_json::Value::Object(hashes));
        }
        f
    }

    /// The MCAP options `options` with this run's provenance as the file's provenance
    /// record: every MCAP an experiment writes carries it (issue 15).
    pub fn mcap_options(
        &self,
        options: ::telemetry::mcap_log::McapOptions,
    ) -> ::telemetry::mcap_log::McapOptions {
        ::telemetry::mcap_log::McapOptions {
            provenance: self.provenance().to_metadata(),
            ..options
        }
    }

    /// A progress bar of this experiment counting `unit`s (its total set by the library
    /// through [`core_math::progress::Progress::start`]); hidden when stderr is not a
    /// terminal, removed when dropped.
    pub fn bar(&self, unit: &str) -> Bar {
        let bar = self.progress.add(indicatif::ProgressBar::new(0));
        let template = format!("{{prefix}} [{{bar:30}}] {{pos}}/{{len}} {unit} {{eta}}");
        if let Ok(style) = indicatif::ProgressStyle::with_template(&template) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_prefix(
            self.dir
                .path()
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
        );
        Bar(bar)
    }

    /// The resolved config `text` (TOML) with every relative input path the run read
    /// re-based on the experiment's output folder, so that `suspension run
    /// DIR/<name>/config.resolved.toml` reruns from anywhere (issue 15: the paths were
    /// resolved against the output folder and missed). Only strings the kind asked for
    /// through [`RunContext::input`] are changed; absolute paths stay as they are.
    pub fn rebased(&self, text: &str) -> String {
        let Ok(inputs) = self.inputs.lock() else {
            return text.to_string();
        };
        let Ok(mut doc) = text.parse::<toml::Table>() else {
            return text.to_string();
        };
        let out =
            std::path::absolute(self.dir.path()).unwrap_or_else(|_| self.dir.path().to_path_buf());
        let map: Vec<(String, String)> = inputs
            .iter()
            .filter(|i| i.given.is_relative())
            .filter_map(|i| {
                let abs = std::path::absolute(&i.resolved).ok()?;
                Some((i.given.to_str()?.to_string(), relative_path(&out, &abs)?))
            })
            .collect();
        if map.is_empty() {
            return text.to_string();
        }
        fn walk(v: &mut toml::Value, map: &[(String, String)]) {
            match v {
                toml::Value::String(s) => {
                    if let Some((_, to)) = map.iter().find(|(from, _)| from == s) {
                        *s = to.clone();
                    }
                }
                toml::Value::Array(a) => a.iter_mut().for_each(|x| walk(x, map)),
                toml::Value::Table(t) => t.iter_mut().for_each(|(_, x)| walk(x, map)),
                _ => {}
            }
        }
        for (_, v) in doc.iter_mut() {
            walk(v, &map);
        }
        toml::to_string(&doc).unwrap_or_else(|_| text.to_string())
    }
}

/// The path of `to` relative to the folder `from` (both absolute, not resolved through
/// symbolic links): `../../fixtures/lap.mcap`. `None` when they share no root.
fn relative_path(from: &std::path::Path, to: &std::path::Path) -> Option<String> {
    use std::path::Component;
    fn norm(p: &std::path::Path) -> Vec<Component<'_>> {
        let mut v: Vec<Component<'_>> = Vec::new();
        for c in p.components() {
            match c {
                Component::CurDir => {}
                Component::ParentDir if matches!(v.last(), Some(Component::Normal(_))) => {
                    v.pop();
                }
                c => v.push(c),
            }
        }
        v
    }
    let (a, b) = (norm(from), norm(to));
    if a.first() != b.first() {
        return None;
    }
    let common = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut rel = std::path::PathBuf::new();
    for _ in common..a.len() {
        rel.push("..");
    }
    for c in &b[common..] {
        rel.push(c.as_os_str());
    }
    Some(rel.to_string_lossy().replace('\\', "/"))
}

/// A progress bar fed by a library computation ([`RunContext::bar`]).
pub struct Bar(indicatif::ProgressBar);

impl core_math::progress::Progress for Bar {
    fn start(&self, total: u64) {
        self.0.set_length(total);
        self.0.set_position(0);
    }
    fn advance(&self, n: u64) {
        self.0.inc(n);
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.0.finish_and_clear();
    }
}

/// `Err((key, "v must be finite and > 0"))` unless `v` is: the shared rule of the kinds'
/// `check` functions.
pub(crate) fn finite_pos(key: &str, v: f64) -> Result<(), (String, String)> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err((key.into(), format!("{v} must be finite and > 0")))
    }
}

/// What every experiment kind provides: its settings section `[experiment.<KEY>]` (a serde
/// type with documented defaults, usually the domain crate's own config type), a check of
/// those settings, and a runner that writes the kind's outputs into the experiment folder
/// and returns the headline numbers for `summary.json`.
///
/// Each kind is a zero-sized marker implementing this trait; the `kinds!` macro lists them once and
/// generates the `kind` enum, the config struct and every dispatch from that one list.
pub trait ExperimentKind {
    /// The `[experiment.<KEY>]` settings.
    type Settings: Default + Clone + std::fmt::Debug + Serialize + serde::de::DeserializeOwned;
    /// Problems with the settings, as (dotted key within the section, message); `Ok` when
    /// the experiment can run. Checks every nested config (bike, road, preprocessing, ...).
    fn check(s: &Self::Settings) -> Result<(), (String, String)>;
    /// The memory and work the settings imply, estimated by the domain crate from the
    /// settings alone (issue 15; keys within the section). Default: nothing worth
    /// counting (kinds whose size is set by an input file).
    fn cost(_s: &Self::Settings) -> Cost {
        Cost::new()
    }
    /// Runs the experiment.
    fn run(s: &Self::Settings, ctx: &RunContext<'_>) -> Result<serde_json::Value, KindError>;
}

/// The one list of kinds: `Variant = "key" => marker type, settings field;`. Generates [`Kind`],
/// [`ExperimentConfig`] (one optional settings section per kind, named by the kind's key)
/// and the dispatch of `validate`, `resolved` and `run`.
macro_rules! kinds {
    ($( $(#[$doc:meta])* $variant:ident = $key:literal => $marker:ty, $field:ident; )*) => {
        /// The kind of an experiment (`kind = "..."` in the config).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
        pub enum Kind {
            $( $(#[$doc])* #[serde(rename = $key)] $variant, )*
        }

        impl Kind {
            /// The name used in configs.
            pub fn as_str(&self) -> &'static str {
                match self {
                    $( Kind::$variant => $key, )*
                }
            }
        }

        /// One `[[experiment]]` table. The kind's settings live in the sub-table named after
        /// the kind; a missing sub-table means all defaults.
        #[derive(Debug, Clone, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct ExperimentConfig {
            /// Unique name; the output folder.
            pub name: String,
            /// What to run.
            pub kind: Kind,
            /// Memory limit of this experiment \[GiB\] (default: `--max-memory`, 4 GiB):
            /// the run is refused before it starts when its settings imply more.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub max_memory_gib: Option<f64>,
            /// Work limit of this experiment \[operations, ~1e9 per second of one core\]
            /// (default: `--max-work`, 1e12).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub max_work: Option<f64>,
            /// `[experiment.sweep]`: expands the experiment into many (issue 20,
            /// [`crate::sweep`]); `None` once expanded.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub sweep: Option<crate::sweep::SweepConfig>,
            $(
                #[doc = concat!("Settings of `kind = \"", $key, "\"` (see `docs/config.md`).")]
                #[serde(default, rename = $key, skip_serializing_if = "Option::is_none")]
                pub $field: Option<<$marker as ExperimentKind>::Settings>,
            )*
        }

        impl ExperimentConfig {
            /// The settings sections given, as (config key, kind) pairs.
            fn sections(&self) -> Vec<(&'static str, Kind)> {
                let mut s = Vec::new();
                $( if self.$field.is_some() { s.push(($key, Kind::$variant)); } )*
                s
            }

            /// The check of the kind's settings (defaults when the section is absent).
            fn check_kind(&self) -> Result<(), (String, String)> {
                match self.kind {
                    $( Kind::$variant => <$marker as ExperimentKind>::check(
                        &self.$field.clone().unwrap_or_default()), )*
                }
            }

            /// The config with the kind's section filled with its defaults (for
            /// `config.resolved.toml`).
            pub fn resolved(&self) -> Self {
                let mut r = self.clone();
                match self.kind {
                    $( Kind::$variant => { r.$field.get_or_insert_with(Default::default); } )*
                }
                r
            }

            /// The kind's cost estimate (keys prefixed with the section name).
            pub fn cost(&self) -> Cost {
                match self.kind {
                    $( Kind::$variant => <$marker as ExperimentKind>::cost(
                        &self.$field.clone().unwrap_or_default()).prefixed($key), )*
                }
            }

            /// Runs the kind on its settings (defaults when the section is absent).
            fn run_kind(&self, ctx: &RunContext<'_>) -> Result<serde_json::Value, KindError> {
                match self.kind {
                    $( Kind::$variant => <$marker as ExperimentKind>::run(
                        &self.$field.clone().unwrap_or_default(), ctx), )*
                }
            }
        }
    };
}

kinds! {
    /// Single-wheel-station H2 optimum (thesis 5.1.2) and in-plane coupling indices (5.1.3).
    QuarterCar = "quarter-car" => QuarterCarKind, quarter_car;
    /// Generate or load a road profile; PSD, ISO class and waviness (2.2.2, A.2).
    Road = "road" => RoadKind, road;
    /// Load a suspension log; histograms, velocity CDF and knees, bottom-outs, airtime.
    Telemetry = "telemetry" => TelemetryKind, telemetry;
    /// Multi-objective optimisation with NSGA-II (test problems and the chapter-5 suspension).
    Optimise = "optimise" => OptimiseKind, optimise;
    /// The index study of thesis chapter 2 (2.2.2-2.3) on the 3-DOF model.
    IndexStudy = "index-study" => IndexStudyKind, index_study;
    /// Contact forces from a sensor log (thesis chapter 3).
    Estimate = "estimate" => EstimateKind, estimate;
    /// A virtual experiment of thesis 3.2 (sensors and ground truth as MCAP).
    VirtualExperiment = "virtual-experiment" => VirtualExperimentKind, virtual_experiment;
    #[doc = "Chosen chapter-5 designs run again beside the reference (issue 19)."] Evaluate = "evaluate" => EvaluateKind, evaluate;
    #[doc = "A suspension log (SST, CSV, MCAP) written as MCAP for Foxglove (issue 21)."] Convert = "convert" => ConvertKind, convert;
    /// The uncertainty of a lap estimate under perturbed inputs (issue 20).
    Uncertainty = "uncertainty" => UncertaintyKind, uncertainty;
}

/// `impl ExperimentKind` for a marker whose module has `Settings`, `check` and `run`.
macro_rules! marker {
    ($marker:ident, $module:ident, $check:expr) => {
        marker!($marker, $module, $check, |_| Cost::new());
    };
    ($marker:ident, $module:ident, $check:expr, $cost:expr) => {
        #[doc = concat!("The `", stringify!($module), "` kind (module [`", stringify!($module), "`]).")]
        pub struct $marker;
        impl ExperimentKind for $marker {
            type Settings = $module::Settings;
            fn check(s: &Self::Settings) -> Result<(), (String, String)> {
                ($check)(s)
            }
            fn cost(s: &Self::Settings) -> Cost {
                ($cost)(s)
            }
            fn run(
                s: &Self::Settings,
                ctx: &RunContext<'_>,
            ) -> Result<serde_json::Value, KindError> {
                $module::run(s, ctx)
            }
        }
    };
}

marker!(
    QuarterCarKind,
    quarter_car,
    quarter_car::Settings::check,
    |s: &quarter_car::Settings| s.0.cost()
);
marker!(RoadKind, road, road::check, road::Settings::cost);
marker!(TelemetryKind, telemetry, telemetry::Settings::check);
marker!(ConvertKind, convert, convert::Settings::check);
marker!(
    OptimiseKind,
    optimise,
    optimise::Settings::check,
    optimise::Settings::cost
);
marker!(
    IndexStudyKind,
    index_study,
    index_study::check,
    index_study::Settings::cost
);
marker!(EstimateKind, estimate, estimate::Settings::check);
marker!(EvaluateKind, evaluate, evaluate::Settings::check);
marker!(
    UncertaintyKind,
    uncertainty,
    uncertainty::Settings::check,
    uncertainty::Settings::cost
);
marker!(
    VirtualExperimentKind,
    virtual_experiment,
    virtual_experiment::check,
    virtual_experiment::Settings::cost
);

impl ExperimentConfig {
    /// The limits of this experiment: its own `max_memory_gib` / `max_work` when set,
    /// else `defaults` (the command line's, or 4 GiB and 1e12 operations).
    pub fn limits(&self, defaults: &Limits) -> Limits {
        Limits {
            memory: self.max_memory_gib.map_or(defaults.memory, |g| {
                core_math::budget::saturate(g * (1u64 << 30) as f64)
            }),
            work: self
                .max_work
                .map_or(defaults.work, core_math::budget::saturate),
        }
    }

    /// `Err` naming the keys and the estimate when the settings imply more memory or work
    /// than `limits` allow (before anything is checked further, synthesised or run).
    pub fn check_budget(&self, limits: &Limits) -> Result<(), (String, String)> {
        for (key, v) in [
            ("max_memory_gib", self.max_memory_gib),
            ("max_work", self.max_work),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && v > 0.0)
            {
                return Err((key.into(), format!("{v} must be finite and > 0")));
            }
        }
        self.cost()
            .check(&self.limits(limits))
            .map_err(|e| (e.keys.clone(), e.to_string()))
    }

    /// Every problem with this experiment's settings (empty when it can run), the resource
    /// budget ([`ExperimentConfig::check_budget`]) first.
    pub fn validate(&self, l: &Loaded, limits: &Limits) -> Vec<CliError> {
        let mut errors = Vec::new();
        if let Err((keys, message)) = self.check_budget(limits) {
            errors.push(l.invalid_any(&keys, message));
            return errors;
        }
        for (key, kind) in self.sections() {
            if kind != self.kind {
                errors.push(l.invalid(
                    key,
                    format!(
                        "settings section [experiment.{key}] given, but kind = \"{}\"",
                        self.kind.as_str()
                    ),
                ));
            }
        }
        if let Err((key, message)) = self.check_kind() {
            let key = if key.is_empty() {
                self.kind.as_str().to_string()
            } else {
                format!("{}.{key}", self.kind.as_str())
            };
            errors.push(l.invalid(&key, message));
        }
        errors
    }
}

/// Runs one experiment: the kind's runner, then `summary.json` and `config.resolved.toml`.
pub fn run_experiment(l: &Loaded, ctx: &RunContext<'_>) -> Result<(), CliError> {
    let cfg = l.config.resolved();
    let name = &cfg.name;
    // The outputs of an earlier run in this folder, to say what differs (issue 15).
    let earlier = crate::provenance::Provenance::of_summary(&ctx.dir.file("summary.json"));
    let mut summary = cfg.run_kind(ctx).map_err(|m| CliError::run(name, m))?;
    let provenance = ctx.provenance();
    if let Some(e) = earlier {
        let d = provenance.differences(&e);
        if !d.is_empty() {
            eprintln!(
                "note: {}: replacing the outputs of an earlier run (changed: {})",
                ctx.dir.path().display(),
                d.join(", ")
            );
        }
    }
    if let serde_json::Value::Object(map) = &mut summary {
        map.insert("name".into(), serde_json::Value::String(name.clone()));
        map.insert(
            "kind".into(),
            serde_json::Value::String(cfg.kind.as_str().into()),
        );
        map.insert(
            "provenance".into(),
            serde_json::to_value(&provenance).unwrap_or_default(),
        );
    }
    #[derive(Serialize)]
    struct One<'a> {
        experiment: [&'a ExperimentConfig; 1],
    }
    let resolved = toml::to_string(&One { experiment: [&cfg] })
        .map_err(|e| CliError::run(name, format!("cannot serialise the resolved config: {e}")))?;
    let resolved = ctx.rebased(&resolved);
    ctx.dir.write_text("config.resolved.toml", &resolved)?;
    crate::pages::write_experiment(l, ctx, &provenance, &summary, &resolved)?;
    // The completion marker, after one sync of every file written (issue 16).
    ctx.dir.finish("summary.json", &summary)?;
    Ok(())
}
