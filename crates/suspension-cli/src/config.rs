//! Loading experiment configs: TOML files holding `[[experiment]]` tables.
//!
//! Every error names the file, the line and the key: syntax and schema errors (unknown keys,
//! wrong types, unknown kinds) come from the TOML parser with their span; semantic errors
//! (non-physical values, duplicate names) are located by [`Source::locate`].

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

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
}

impl Source {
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
        let lines: Vec<&str> = self.text.lines().collect();
        let starts: Vec<usize> = lines
            .iter()
            .enumerate()
            .filter(|(_, l)| l.trim_start().starts_with("[[experiment]]"))
            .map(|(i, _)| i)
            .collect();
        let Some(&start) = starts.get(index) else {
            return 1;
        };
        let end = starts.get(index + 1).copied().unwrap_or(lines.len());
        let (section, leaf) = match key.rsplit_once('.') {
            Some((s, l)) => (Some(format!("experiment.{s}")), l),
            None => (None, key),
        };
        let mut current: Option<String> = None;
        for (i, l) in lines.iter().enumerate().take(end).skip(start) {
            if let Some(h) = header_name(l) {
                current = if h == "experiment" { None } else { Some(h) };
                continue;
            }
            if current == section
                && let Some((k, _)) = l.split_once('=')
                && k.trim().trim_matches('"') == leaf
            {
                return i + 1;
            }
        }
        start + 1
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
}

impl Loaded {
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
    let source = Arc::new(Source {
        path: path.to_path_buf(),
        text,
    });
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
            rendered: e.to_string(),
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
        })
        .collect())
}

/// Loads and validates every experiment of every file. All problems found are returned
/// (not only the first), so one `validate` shows everything to fix.
pub fn load(paths: &[PathBuf]) -> Result<Vec<Loaded>, Vec<CliError>> {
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
    let mut seen: BTreeMap<String, (PathBuf, usize)> = BTreeMap::new();
    for l in &all {
        let name = &l.config.name;
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
            || name.starts_with('.')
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
        errors.extend(l.config.validate(l));
    }
    if errors.is_empty() {
        Ok(all)
    } else {
        Err(errors)
    }
}
