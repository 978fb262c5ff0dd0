//! Loading experiment configs: TOML files holding `[[experiment]]` tables.
//!
//! Every error names the file, the line and the key: syntax and schema errors (unknown keys,
//! wrong types, unknown kinds) come from the TOML parser with their span; semantic errors
//! (non-physical values, duplicate names) are located by [`Source::locate`].

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use core_math::budget::Limits;
use serde::Deserialize;

use crate::error::CliError;
use crate::kinds::ExperimentConfig;

/// A config file's text, kept to locate errors.
#[derive(Debug)]
pub struct Source {
    /// The path as given by the user.
    pub path: PathBuf,
    /// The file's text.
    pub text: String,
    /// Line index, built on the first [`Source::locate`] (so locating every experiment's
    /// keys is linear in the file, not quadratic: 16,000 experiments took 49 s, issue 15).
    index: std::sync::OnceLock<LineIndex>,
}

/// The lines of a config and where its `[[experiment]]` tables start (0-based lines).
#[derive(Debug)]
struct LineIndex {
    /// Per line: its table header (dotted, `None` when the line is no header) and the key
    /// of a `key = value` line.
    lines: Vec<Line>,
    /// First line of each experiment.
    starts: Vec<usize>,
}

#[derive(Debug)]
struct Line {
    header: Option<String>,
    /// The header is an array-of-tables one (`[[...]]`).
    array: bool,
    key: Option<String>,
}

impl LineIndex {
    fn new(text: &str) -> Self {
        let mut lines = Vec::new();
        let mut starts = Vec::new();
        for (i, l) in text.lines().enumerate() {
            let header = header_name(l);
            if header.as_deref() == Some("experiment") && l.trim_start().starts_with("[[") {
                starts.push(i);
            }
            let key = if header.is_none() {
                l.split_once('=')
                    .map(|(k, _)| k.trim().trim_matches('"').to_string())
                    .filter(|k| !k.is_empty() && !k.starts_with('#'))
            } else {
                None
            };
            let array = header.is_some() && l.trim_start().starts_with("[[");
            lines.push(Line { header, array, key });
        }
        Self { lines, starts }
    }
}

impl Source {
    /// A source of `text` read from `path`.
    pub fn new(path: PathBuf, text: String) -> Self {
        Self {
            path,
            text,
            index: std::sync::OnceLock::new(),
        }
    }

    /// 1-based line and column of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        (line, col)
    }

    /// The dotted key at a byte offset: the last table header before it plus the key on its
    /// line (empty when the offset is not on a `key = value` line or a header).
    pub fn key_at(&self, offset: usize) -> String {
        let offset = offset.min(self.text.len());
        let line_start = self.text[..offset].rfind('\n').map_or(0, |i| i + 1);
        let line = self.text[line_start..].lines().next().unwrap_or("");
        let mut table = String::new();
        for l in self.text[..line_start].lines() {
            if let Some(h) = header_name(l) {
                table = h;
            }
        }
        if let Some(h) = header_name(line) {
            return h;
        }
        match line.split_once('=') {
            Some((k, _)) if !k.trim().is_empty() && !k.trim_start().starts_with('#') => {
                let k = k.trim().trim_matches('"');
                if table.is_empty() {
                    k.to_string()
                } else {
                    format!("{table}.{k}")
                }
            }
            _ => table,
        }
    }

    /// 1-based line where experiment number `index` (0-based, in file order) sets `key`
    /// (dotted within the experiment, for example `optimise.population`), or the line of
    /// the experiment's `[[experiment]]` header when the key is not written (a default).
    pub fn locate(&self, index: usize, key: &str) -> usize {
        let idx = self.index.get_or_init(|| LineIndex::new(&self.text));
        let start = idx.starts.get(index).map_or(0, |s| s + 1);
        // An element of an array value (`space.inerter_max_kg[1]`) is on the array's line;
        // an array-of-tables entry (`scenarios[0]`) has its own header, found first.
        let element_of = key
            .strip_suffix(']')
            .and_then(|k| k.rsplit_once('['))
            .filter(|(_, n)| n.bytes().all(|b| b.is_ascii_digit()))
            .map(|(k, _)| k);
        self.find(index, key)
            .or_else(|| element_of.and_then(|k| self.find(index, k)))
            .unwrap_or(start.max(1))
    }

    /// The 1-based line where experiment `index` writes `key` (or the deepest written
    /// table holding it), `None` when neither is written.
    pub fn find(&self, index: usize, key: &str) -> Option<usize> {
        let idx = self.index.get_or_init(|| LineIndex::new(&self.text));
        let &start = idx.starts.get(index)?;
        let end = idx
            .starts
            .get(index + 1)
            .copied()
            .unwrap_or(idx.lines.len());
        // `road.band` is the key `band` in [experiment.road], or `road = { band = ... }`'s
        // line when written inline: the deepest written table that holds it.
        let parts: Vec<&str> = key.split('.').collect();
        let mut best: Option<(usize, usize)> = None; // (depth matched, line)
        let mut current: Vec<String> = Vec::new();
        // `[[experiment.optimise.suspension.scenarios]]` tables are `scenarios[0]`, ...
        let mut arrays: BTreeMap<String, usize> = BTreeMap::new();
        for (i, l) in idx.lines.iter().enumerate().take(end).skip(start) {
            if let Some(h) = &l.header {
                current = h
                    .strip_prefix("experiment")
                    .unwrap_or(h)
                    .split('.')
                    .filter(|p| !p.is_empty())
                    .map(str::to_string)
                    .collect();
                if l.array && i != start {
                    let n = arrays.entry(h.clone()).or_insert(0);
                    if let Some(last) = current.last_mut() {
                        *last = format!("{last}[{n}]");
                    }
                    *n += 1;
                }
                // a header naming the key's own table (`[experiment.optimise.nsga2]`)
                let depth = current.len();
                if depth <= parts.len()
                    && current.iter().zip(&parts).all(|(a, b)| a == b)
                    && depth == parts.len()
                    && best.is_none_or(|(d, _)| depth > d)
                {
                    best = Some((depth, i));
                }
                continue;
            }
            let Some(k) = &l.key else { continue };
            // a dotted key (`sensors.rate_hz = ...`) is the tables of its parts
            let written: Vec<&str> = current
                .iter()
                .map(String::as_str)
                .chain(k.split('.').map(|p| p.trim().trim_matches('"')))
                .collect();
            let d = written.len();
            if current.len() < parts.len()
                && d <= parts.len()
                && written.iter().zip(&parts).all(|(a, b)| a == b)
            {
                if best.is_none_or(|(b, _)| d > b) {
                    best = Some((d, i));
                }
                if d == parts.len() {
                    return Some(i + 1);
                }
            }
        }
        best.map(|(_, i)| i + 1)
    }
}

fn header_name(line: &str) -> Option<String> {
    let t = line.trim();
    let inner = t
        .strip_prefix("[[")
        .and_then(|r| r.split_once("]]"))
        .map(|(h, _)| h)
        .or_else(|| {
            t.strip_prefix('[')
                .and_then(|r| r.split_once(']'))
                .map(|(h, _)| h)
        })?;
    Some(
        inner
            .split('.')
            .map(|p| p.trim().trim_matches('"'))
            .collect::<Vec<_>>()
            .join("."),
    )
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConfigFile {
    #[serde(default)]
    experiment: Vec<ExperimentConfig>,
}

/// One experiment as loaded, with where it came from.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The parsed settings.
    pub config: ExperimentConfig,
    /// The file it is in.
    pub source: Arc<Source>,
    /// Its position among the file's experiments (0-based).
    pub index: usize,
    /// The values set by its sweep, as (settings key within the kind's section, value), in
    /// the sweep's order; empty for an experiment without a sweep ([`crate::sweep`]).
    pub swept: Vec<(String, toml::Value)>,
}

impl Loaded {
    /// An error about several keys (comma-separated, dotted within the experiment), located
    /// at the first of them the config writes and naming that one.
    pub fn invalid_any(&self, keys: &str, message: impl std::fmt::Display) -> CliError {
        let list: Vec<&str> = keys.split(", ").collect();
        let key = list
            .iter()
            .find(|k| self.source.find(self.index, k).is_some())
            .or(list.first())
            .copied()
            .unwrap_or_default();
        self.invalid(key, message)
    }

    /// An error about `key` (dotted within the experiment) of this experiment.
    pub fn invalid(&self, key: &str, message: impl std::fmt::Display) -> CliError {
        CliError::Invalid {
            path: self.source.path.clone(),
            line: self.source.locate(self.index, key),
            experiment: self.config.name.clone(),
            key: key.to_string(),
            message: message.to_string(),
        }
    }
}

/// Parses one config text (the path is used in messages only).
pub fn parse(path: &Path, text: String) -> Result<Vec<Loaded>, CliError> {
    let source = Arc::new(Source::new(path.to_path_buf(), text));
    let file: ConfigFile = toml::from_str(&source.text).map_err(|e| {
        let (line, column, key) = match e.span() {
            Some(span) => {
                let (l, c) = source.line_col(span.start);
                (l, c, source.key_at(span.start))
            }
            None => (1, 1, String::new()),
        };
        CliError::Toml {
            path: source.path.clone(),
            line,
            column,
            key: if key.is_empty() {
                String::new()
            } else {
                format!("key `{key}`: ")
            },
            message: e.message().to_string(),
            rendered: snippet(&e.to_string()),
        }
    })?;
    Ok(file
        .experiment
        .into_iter()
        .enumerate()
        .map(|(index, config)| Loaded {
            config,
            source: Arc::clone(&source),
            index,
            swept: Vec::new(),
        })
        .collect())
}

/// The input files an experiment names, as (dotted key within the experiment, path): every
/// string setting named `file`, `*_file` or `reference_front`.
fn input_files(config: &ExperimentConfig) -> Vec<(String, PathBuf)> {
    fn walk(v: &serde_json::Value, path: &str, out: &mut Vec<(String, PathBuf)>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    let key = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    match x {
                        serde_json::Value::String(f)
                            if k == "file" || k.ends_with("_file") || k == "reference_front" =>
                        {
                            out.push((key, PathBuf::from(f)));
                        }
                        _ => walk(x, &key, out),
                    }
                }
            }
            serde_json::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    walk(x, &format!("{path}[{i}]"), out);
                }
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    if let Ok(v) = serde_json::to_value(config) {
        walk(&v, "", &mut out);
    }
    out
}

/// The source lines and carets of a TOML parser's rendering, without its heading and its
/// message (which the error prints once in front; issue 15: every parse error was printed
/// twice).
fn snippet(rendered: &str) -> String {
    rendered
        .lines()
        .filter(|l| {
            l.split_once('|').is_some_and(|(gutter, _)| {
                gutter
                    .chars()
                    .all(|c| c.is_ascii_digit() || c.is_whitespace())
            })
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Loads and validates every experiment of every file. All problems found are returned
/// (not only the first), so one `validate` shows everything to fix.
pub fn load(paths: &[PathBuf], limits: &Limits) -> Result<Vec<Loaded>, Vec<CliError>> {
    let mut errors = Vec::new();
    let mut all = Vec::new();
    for p in paths {
        let text = match std::fs::read_to_string(p) {
            Ok(t) => t,
            Err(source) => {
                errors.push(CliError::Read {
                    path: p.clone(),
                    source,
                });
                continue;
            }
        };
        match parse(p, text) {
            Ok(exps) => {
                if exps.is_empty() {
                    errors.push(CliError::Invalid {
                        path: p.clone(),
                        line: 1,
                        experiment: String::new(),
                        key: "experiment".into(),
                        message: "the file holds no [[experiment]] table".into(),
                    });
                }
                all.extend(exps)
            }
            Err(e) => errors.push(e),
        }
    }
    // Sweeps expand here, before names and settings are checked (issue 20).
    let (all, sweep_errors) = crate::sweep::expand(all);
    errors.extend(sweep_errors);
    let mut seen: BTreeMap<String, (PathBuf, usize)> = BTreeMap::new();
    // a sweep's folder `<name>/` holds its points: no other experiment may be named so
    let swept_bases: BTreeMap<&str, (PathBuf, usize)> = all
        .iter()
        .filter(|l| !l.swept.is_empty())
        .filter_map(|l| {
            let base = l.config.name.split('/').next()?;
            Some((
                base,
                (l.source.path.clone(), l.source.locate(l.index, "name")),
            ))
        })
        .collect();
    for l in all.iter().filter(|l| l.swept.is_empty()) {
        if let Some((p0, l0)) = swept_bases.get(l.config.name.as_str()) {
            errors.push(l.invalid(
                "name",
                format!(
                    "duplicate name: the sweep at {}:{l0} writes its points into this folder",
                    p0.display()
                ),
            ));
        }
    }
    for l in &all {
        let name = &l.config.name;
        // a swept experiment's name is `<name>/<point>`: the point part is made safe by
        // the expansion, the base name follows the rule
        let base = if l.swept.is_empty() {
            name.as_str()
        } else {
            name.split('/').next().unwrap_or_default()
        };
        if base.is_empty()
            || !base
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
            || base.starts_with('.')
        {
            errors.push(l.invalid(
                "name",
                "must be non-empty, of letters, digits, '-', '_' and '.', not starting with '.' (it names the output folder)",
            ));
        }
        let line = l.source.locate(l.index, "name");
        if let Some((p0, l0)) = seen.get(name) {
            errors.push(l.invalid(
                "name",
                format!("duplicate name: already used at {}:{l0}", p0.display()),
            ));
        } else {
            seen.insert(name.clone(), (l.source.path.clone(), line));
        }
        errors.extend(
            l.config
                .validate(l, limits)
                .into_iter()
                .map(|e| crate::sweep::attribute(l, e)),
        );
    }
    // Input files must exist (issue 15: `validate` passed configs whose inputs did not),
    // unless they lie in the output folder of an experiment of this batch (made by it).
    let names: std::collections::BTreeSet<&str> =
        all.iter().map(|l| l.config.name.as_str()).collect();
    for l in &all {
        let dir = l.source.path.parent().unwrap_or(Path::new(""));
        for (key, file) in input_files(&l.config) {
            // `join` keeps an absolute path as it is
            let path = dir.join(&file);
            let made_here = path
                .components()
                .any(|c| names.contains(c.as_os_str().to_string_lossy().as_ref()));
            if !made_here && !path.is_file() {
                errors.push(l.invalid(
                    &key,
                    format!("input file {} does not exist", path.display()),
                ));
            }
        }
    }
    if errors.is_empty() {
        Ok(all)
    } else {
        Err(errors)
    }
}
