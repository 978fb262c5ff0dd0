//! Sweeps: an `[experiment.sweep]` table expands one experiment into many (issue 20).
//!
//! ```toml
//! [experiment.sweep]
//! grid = { "excitations[0].class" = ["B", "D"], "excitations[0].speed_m_s" = [10.0, 20.0] }
//! zip = { "damping_ratios.start" = [0.2, 0.4], "damping_ratios.stop" = [0.2, 0.4] }
//! labels = { "damping_ratios.start" = "zeta", "damping_ratios.stop" = "" }
//! seeds = [1, 2, 3]          # seed_key = "road.seed" when the settings have several seeds
//! [experiment.sweep.random]
//! samples = 16
//! seed = 7
//! latin_hypercube = true
//! keys = { "model.k_s" = { distribution = "log-uniform", low = 1e4, high = 4e4 } }
//! ```
//!
//! Keys are dotted paths *within the kind's settings section* (`model.k_s` is
//! `[experiment.index-study.model] k_s`), array elements as `name[i]`. The expanded
//! experiments are the Cartesian product of the blocks present - the grid (itself the
//! product of its keys), the zip rows (row `i` takes element `i` of every key, equal
//! lengths), the random samples ([`core_math::sampling`], independent or a Latin hypercube,
//! from `seed`) and the seeds - in that nesting order, the last key of each block fastest;
//! keys within a block in alphabetical order (TOML tables are unordered).
//!
//! Each point is the base experiment with the values set into its resolved settings (every
//! default filled in), deserialised again through the kind's schema and checked by the
//! kind's `check()`, so a key that does not exist or a value of the wrong type or range is
//! an error naming the sweep key.
//!
//! # Names and folders
//!
//! A point is named `<name>/<label>=<value>,<label>=<value>,...`, which is also its output
//! folder (`DIR/<name>/<point>/`): the label of a key is its shortest dotted suffix unique
//! among the sweep's keys (`model.k_s` -> `k_s`; `[i]` written `.i`) unless `labels` sets
//! one (an empty label leaves the key out of the name); numbers are written in Rust's
//! shortest round-trip form (random values rounded to 5 significant digits in the name
//! only, the exact value is in `config.resolved.toml` and `study.csv`), strings as they are,
//! arrays joined by `+`, a table of scalars as its values in key order joined by `-` (a
//! scenario `{ kind = "whoops", whoops_amplitude = 0.2 }` is `whoops-0.2`), any other table
//! by its position in the values (`#0`, `#1`, ...); every byte outside `A-Z a-z 0-9 . _ + -` of a label or value is
//! written `%XX` (percent-encoding), so the folder name is portable (Linux, macOS, Windows)
//! and a point's name is unique when its values are.

use std::collections::BTreeMap;

use core_math::sampling::{Design, Marginal};
use serde::{Deserialize, Serialize};

use crate::config::Loaded;
use crate::error::CliError;
use crate::kinds::ExperimentConfig;

/// The most experiments one sweep may expand into (a typo like `samples = 1e9` is refused
/// before anything is allocated).
pub const MAX_POINTS: usize = 1_000_000;

/// `[experiment.sweep]`: how one experiment expands into many (module docs).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepConfig {
    /// Cartesian product: key -> values.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub grid: BTreeMap<String, Vec<toml::Value>>,
    /// Zipped lists (equal lengths): key -> values.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub zip: BTreeMap<String, Vec<toml::Value>>,
    /// Random samples.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub random: Option<RandomSweep>,
    /// Replicates: the seed key takes each of these values.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub seeds: Vec<u64>,
    /// The key the `seeds` set (default: the one key named `seed` in the settings).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed_key: Option<String>,
    /// Name labels of keys (default: shortest unique suffix; `""` leaves a key out).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub labels: BTreeMap<String, String>,
}

/// `[experiment.sweep.random]`: `samples` points of the marginals `keys`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomSweep {
    /// Number of samples (>= 1).
    pub samples: usize,
    /// Seed of the design (default 0).
    #[serde(default)]
    pub seed: u64,
    /// A Latin hypercube instead of independent samples (default false).
    #[serde(default)]
    pub latin_hypercube: bool,
    /// key -> marginal (`distribution = "uniform" | "log-uniform" | "normal"`).
    pub keys: BTreeMap<String, Marginal>,
}

/// Which block of the sweep a key belongs to (for error messages: `sweep.grid.<key>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Block {
    Grid,
    Zip,
    Random,
    Seeds,
}

impl Block {
    fn key(self, key: &str) -> String {
        match self {
            Block::Grid => format!("sweep.grid.{key}"),
            Block::Zip => format!("sweep.zip.{key}"),
            Block::Random => format!("sweep.random.keys.{key}"),
            Block::Seeds => "sweep.seeds".to_string(),
        }
    }
}

/// One path segment of a settings key.
#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Field(String),
    Index(usize),
}

/// `model.k_s`, `excitations[0].class` as segments; `Err` on malformed paths.
fn parse_path(key: &str) -> Result<Vec<Seg>, String> {
    let mut segs = Vec::new();
    for part in key.split('.') {
        let (field, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if field.is_empty() {
            return Err(format!("`{key}` is not a dotted settings key"));
        }
        segs.push(Seg::Field(field.to_string()));
        while !rest.is_empty() {
            let close = rest
                .find(']')
                .ok_or_else(|| format!("`{key}`: unclosed `[`"))?;
            let idx: usize = rest[1..close]
                .parse()
                .map_err(|_| format!("`{key}`: `{}` is not an index", &rest[..=close]))?;
            segs.push(Seg::Index(idx));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return Err(format!("`{key}` is not a dotted settings key"));
            }
        }
    }
    Ok(segs)
}

/// Sets `value` at `segs` in `root`; intermediate tables must exist (a missing last field
/// is inserted, for the schema to accept or refuse).
fn set_path(root: &mut toml::Value, segs: &[Seg], value: toml::Value) -> Result<(), String> {
    let mut at = root;
    for (i, s) in segs.iter().enumerate() {
        let last = i + 1 == segs.len();
        at = match (s, at) {
            (Seg::Field(f), toml::Value::Table(t)) => {
                if last {
                    t.insert(f.clone(), value);
                    return Ok(());
                }
                t.get_mut(f)
                    .ok_or_else(|| format!("unknown key `{f}` (no such setting)"))?
            }
            (Seg::Index(n), toml::Value::Array(a)) => {
                let len = a.len();
                let slot = a.get_mut(*n).ok_or_else(|| {
                    format!("index [{n}] out of range (the list has {len} elements)")
                })?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            (Seg::Field(f), _) => return Err(format!("`{f}`: the setting above is not a table")),
            (Seg::Index(n), _) => return Err(format!("[{n}]: the setting is not a list")),
        };
    }
    Err("empty key".into())
}

/// Every dotted path to a key named `seed` in `v` (for the default `seed_key`).
fn seed_paths(v: &toml::Value, path: &str, out: &mut Vec<String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                if k == "seed" && x.is_integer() {
                    out.push(p.clone());
                }
                seed_paths(x, &p, out);
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                seed_paths(x, &format!("{path}[{i}]"), out);
            }
        }
        _ => {}
    }
}

/// The name form of a value (module docs: percent-encoded, random values rounded).
fn value_label(v: &toml::Value, rounded: bool, position: usize) -> String {
    match v {
        toml::Value::Float(f) if rounded => {
            format!("{}", core_math::stats::round_significant(*f, 5))
        }
        toml::Value::Float(f) => format!("{f}"),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::String(s) => s.clone(),
        toml::Value::Boolean(b) => b.to_string(),
        toml::Value::Array(a) => a
            .iter()
            .map(|x| value_label(x, rounded, position))
            .collect::<Vec<_>>()
            .join("+"),
        // a table of scalars (a scenario `{ kind = "whoops", whoops_amplitude = 0.2 }`):
        // its values in key order joined by `-` (`whoops-0.2`)
        toml::Value::Table(t) if !t.is_empty() && t.values().all(is_scalar) => {
            let mut entries: Vec<(&String, &toml::Value)> = t.iter().collect();
            entries.sort_by(|a, b| a.0.cmp(b.0));
            entries
                .iter()
                .map(|(_, x)| value_label(x, rounded, position))
                .collect::<Vec<_>>()
                .join("-")
        }
        // other tables and dates: by their position in the list
        _ => format!("#{position}"),
    }
}

/// A number, string or boolean (what a table's name label is made of).
fn is_scalar(v: &toml::Value) -> bool {
    matches!(
        v,
        toml::Value::Float(_)
            | toml::Value::Integer(_)
            | toml::Value::String(_)
            | toml::Value::Boolean(_)
    )
}

/// Percent-encodes every byte outside `A-Z a-z 0-9 . _ + -`.
pub fn encode(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for b in s.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_' | b'+' | b'-') {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// The labels of `keys`: the shortest dotted suffix unique among them.
fn short_labels(keys: &[String]) -> Vec<String> {
    let parts: Vec<Vec<String>> = keys
        .iter()
        .map(|k| {
            k.replace('[', ".")
                .replace(']', "")
                .split('.')
                .map(str::to_string)
                .collect()
        })
        .collect();
    parts
        .iter()
        .map(|p| {
            for n in 1..=p.len() {
                let suffix = &p[p.len() - n..];
                let clashes = parts
                    .iter()
                    .filter(|q| q.len() >= n && &q[q.len() - n..] == suffix)
                    .count();
                if clashes == 1 {
                    return suffix.join(".");
                }
            }
            p.join(".")
        })
        .collect()
}

/// One expanded point: (sweep key, value, block) assignments, and its name suffix.
#[derive(Debug, Clone)]
struct Point {
    values: Vec<(String, toml::Value)>,
    name: String,
}

/// A key of the sweep with its block, path and label.
#[derive(Debug)]
struct Axis {
    key: String,
    block: Block,
    segs: Vec<Seg>,
    label: String,
}

/// The points of `sweep` over the base settings `section` (the kind's resolved section),
/// or the errors as (dotted key within the experiment, message).
fn points(
    sweep: &SweepConfig,
    section: &toml::Value,
) -> Result<(Vec<Axis>, Vec<Point>), (String, String)> {
    let mut axes: Vec<Axis> = Vec::new();
    let mut push = |key: &str, block: Block| -> Result<(), (String, String)> {
        let segs = parse_path(key).map_err(|m| (block.key(key), m))?;
        if axes.iter().any(|a| a.key == key) {
            return Err((block.key(key), "the key is swept twice".into()));
        }
        axes.push(Axis {
            key: key.to_string(),
            block,
            segs,
            label: String::new(),
        });
        Ok(())
    };
    for k in sweep.grid.keys() {
        push(k, Block::Grid)?;
    }
    for k in sweep.zip.keys() {
        push(k, Block::Zip)?;
    }
    if let Some(r) = &sweep.random {
        for k in r.keys.keys() {
            push(k, Block::Random)?;
        }
    }
    if !sweep.seeds.is_empty() {
        let key = match &sweep.seed_key {
            Some(k) => k.clone(),
            None => {
                let mut found = Vec::new();
                seed_paths(section, "", &mut found);
                match found.as_slice() {
                    [one] => one.clone(),
                    _ => {
                        return Err((
                            "sweep.seeds".into(),
                            format!(
                                "the settings have {} integer keys named `seed` ({}): set \
                                 sweep.seed_key",
                                found.len(),
                                found.join(", ")
                            ),
                        ));
                    }
                }
            }
        };
        push(&key, Block::Seeds)?;
    } else if sweep.seed_key.is_some() {
        return Err(("sweep.seed_key".into(), "given without `seeds`".to_string()));
    }
    if axes.is_empty() {
        return Err((
            "sweep".into(),
            "the sweep sets nothing: give grid, zip, random or seeds".into(),
        ));
    }
    for k in sweep.labels.keys() {
        if !axes.iter().any(|a| &a.key == k) {
            return Err((
                format!("sweep.labels.{k}"),
                "labels a key that is not swept".into(),
            ));
        }
    }
    let auto = short_labels(&axes.iter().map(|a| a.key.clone()).collect::<Vec<_>>());
    for (a, l) in axes.iter_mut().zip(auto) {
        a.label = match sweep.labels.get(&a.key) {
            Some(l) => encode(l),
            None => encode(&l),
        };
    }

    // the values of each block: a list of rows (each row a list of values, axes in order)
    let mut blocks: Vec<Vec<Vec<toml::Value>>> = Vec::new();
    for (k, v) in &sweep.grid {
        if v.is_empty() {
            return Err((Block::Grid.key(k), "no values".into()));
        }
        blocks.push(v.iter().map(|x| vec![x.clone()]).collect());
    }
    if !sweep.zip.is_empty() {
        let lens: Vec<usize> = sweep.zip.values().map(Vec::len).collect();
        let n = lens[0];
        if n == 0 || lens.iter().any(|&l| l != n) {
            return Err((
                "sweep.zip".into(),
                format!(
                    "zipped lists must be non-empty and equally long: lengths {}",
                    sweep
                        .zip
                        .iter()
                        .map(|(k, v)| format!("{k} {}", v.len()))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        blocks.push(
            (0..n)
                .map(|i| sweep.zip.values().map(|v| v[i].clone()).collect())
                .collect(),
        );
    }
    if let Some(r) = &sweep.random {
        if r.samples == 0 || r.samples > MAX_POINTS {
            return Err((
                "sweep.random.samples".into(),
                format!("{} must be in 1..={MAX_POINTS}", r.samples),
            ));
        }
        if r.keys.is_empty() {
            return Err(("sweep.random.keys".into(), "no keys".into()));
        }
        let marginals: Vec<Marginal> = r.keys.values().copied().collect();
        for (k, m) in r.keys.iter() {
            m.check()
                .map_err(|e| (Block::Random.key(k), e.to_string()))?;
        }
        let design = if r.latin_hypercube {
            Design::LatinHypercube
        } else {
            Design::Independent
        };
        let x = core_math::sampling::sample(&marginals, r.samples, r.seed, design)
            .map_err(|e| ("sweep.random".to_string(), e.to_string()))?;
        blocks.push(
            x.into_iter()
                .map(|row| row.into_iter().map(toml::Value::Float).collect())
                .collect(),
        );
    }
    if !sweep.seeds.is_empty() {
        let mut rows = Vec::new();
        for &s in &sweep.seeds {
            let v = i64::try_from(s).map_err(|_| {
                (
                    "sweep.seeds".to_string(),
                    format!("{s} does not fit a TOML integer"),
                )
            })?;
            rows.push(vec![toml::Value::Integer(v)]);
        }
        blocks.push(rows);
    }
    let mut count: usize = 1;
    for b in &blocks {
        count = count
            .checked_mul(b.len())
            .filter(|&c| c <= MAX_POINTS)
            .ok_or_else(|| {
                (
                    "sweep".to_string(),
                    format!("expands into more than {MAX_POINTS} experiments"),
                )
            })?;
    }
    // odometer over the blocks, the last fastest
    let mut out = Vec::with_capacity(count);
    let mut idx = vec![0usize; blocks.len()];
    for _ in 0..count {
        let mut values = Vec::with_capacity(axes.len());
        let mut parts = Vec::new();
        let mut a = 0;
        for (b, &i) in blocks.iter().zip(&idx) {
            for v in &b[i] {
                let axis = &axes[a];
                if !axis.label.is_empty() {
                    parts.push(format!(
                        "{}={}",
                        axis.label,
                        encode(&value_label(v, axis.block == Block::Random, i))
                    ));
                }
                values.push((axis.key.clone(), v.clone()));
                a += 1;
            }
        }
        out.push(Point {
            values,
            name: parts.join(","),
        });
        for (d, b) in idx.iter_mut().zip(&blocks).rev() {
            *d += 1;
            if *d < b.len() {
                break;
            }
            *d = 0;
        }
    }
    Ok((axes, out))
}

/// The kind's section of a resolved config as a TOML value.
fn section_of(cfg: &ExperimentConfig) -> Result<(toml::Value, &'static str), String> {
    let key = cfg.kind.as_str();
    let v = toml::Value::try_from(cfg.resolved()).map_err(|e| e.to_string())?;
    let s = v
        .get(key)
        .cloned()
        .unwrap_or(toml::Value::Table(toml::Table::new()));
    Ok((s, key))
}

/// The most errors reported per swept experiment (the same mistake repeats in every point).
const MAX_ERRORS_PER_SWEEP: usize = 10;

/// Expands every experiment that has a sweep into its points (the others pass through as
/// they are); errors name the sweep key.
pub fn expand(all: Vec<Loaded>) -> (Vec<Loaded>, Vec<CliError>) {
    let mut out = Vec::with_capacity(all.len());
    let mut errors = Vec::new();
    for mut l in all {
        let Some(sweep) = l.config.sweep.take() else {
            out.push(l);
            continue;
        };
        let base = l.clone();
        let (section, kind_key) = match section_of(&l.config) {
            Ok(s) => s,
            Err(m) => {
                errors.push(base.invalid("sweep", m));
                continue;
            }
        };
        let (axes, points) = match points(&sweep, &section) {
            Ok(p) => p,
            Err((key, m)) => {
                errors.push(base.invalid(&key, m));
                continue;
            }
        };
        let full = match toml::Value::try_from(l.config.resolved()) {
            Ok(v) => v,
            Err(e) => {
                errors.push(base.invalid("sweep", e.to_string()));
                continue;
            }
        };
        // each key alone with its first value: a wrong key or type is named once, exactly
        let mut bad_key = false;
        if let Some(first) = points.first() {
            for (axis, (_, v)) in axes.iter().zip(&first.values) {
                let mut probe = full.clone();
                let mut segs = vec![Seg::Field(kind_key.to_string())];
                segs.extend(axis.segs.iter().cloned());
                let r = set_path(&mut probe, &segs, v.clone()).and_then(|()| {
                    probe
                        .try_into::<ExperimentConfig>()
                        .map(|_| ())
                        .map_err(|e| e.message().to_string())
                });
                if let Err(m) = r {
                    errors.push(base.invalid(
                        &axis.block.key(&axis.key),
                        format!("{} = {v}: {m}", axis.key),
                    ));
                    bad_key = true;
                }
            }
        }
        if bad_key {
            continue;
        }
        let mut reported = 0usize;
        let mut failing = 0usize;
        for p in points {
            let mut v = full.clone();
            let mut result = Ok(());
            for (axis, (_, x)) in axes.iter().zip(&p.values) {
                let mut segs = vec![Seg::Field(kind_key.to_string())];
                segs.extend(axis.segs.iter().cloned());
                if let Err(m) = set_path(&mut v, &segs, x.clone()) {
                    result = Err((
                        axis.block.key(&axis.key),
                        format!("{} = {x}: {m}", axis.key),
                    ));
                    break;
                }
            }
            let name = format!("{}/{}", base.config.name, p.name);
            let cfg = result.and_then(|()| {
                v.try_into::<ExperimentConfig>()
                    .map_err(|e| ("sweep".to_string(), e.message().to_string()))
            });
            match cfg {
                Ok(mut c) => {
                    c.name = name;
                    let mut point = base.clone();
                    point.config = c;
                    point.swept = p.values;
                    out.push(point);
                }
                Err((key, m)) => {
                    failing += 1;
                    if reported < MAX_ERRORS_PER_SWEEP {
                        reported += 1;
                        errors.push(base.invalid(&key, format!("point {name}: {m}")));
                    }
                }
            }
        }
        if failing > reported {
            errors.push(base.invalid(
                "sweep",
                format!("... and {} more points fail", failing - reported),
            ));
        }
    }
    (out, errors)
}

/// For an expanded experiment, an error of the kind's check about a swept key is an error
/// about the sweep key: its key becomes `sweep.<block>.<key>` and the message names the
/// point's value. Other errors get the point's name (they are in the base settings).
pub fn attribute(l: &Loaded, e: CliError) -> CliError {
    if l.swept.is_empty() {
        return e;
    }
    match e {
        CliError::Invalid {
            path,
            line,
            experiment,
            key,
            message,
        } => {
            let kind = l.config.kind.as_str();
            let within = key.strip_prefix(kind).and_then(|k| k.strip_prefix('.'));
            let hit = l
                .swept
                .iter()
                .find(|(k, _)| within.is_some_and(|w| w == k || w.starts_with(&format!("{k}."))));
            match hit {
                Some((k, v)) => CliError::Invalid {
                    path,
                    line: l.source.locate(l.index, "sweep"),
                    experiment,
                    key: "sweep".into(),
                    message: format!("swept key `{k}` = {v}: {message}"),
                },
                None => CliError::Invalid {
                    path,
                    line,
                    experiment,
                    key,
                    message,
                },
            }
        }
        e => e,
    }
}

/// The swept values of an experiment as CSV cells (numbers in shortest round-trip form).
pub fn cell(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => format!("{f}"),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::String(s) => s.clone(),
        toml::Value::Boolean(b) => b.to_string(),
        other => other.to_string(),
    }
}

/// `validate`'s report: one line per unswept experiment (as before), one per swept
/// experiment with its count and resource estimate (the largest single experiment, which
/// bounds a worker's memory, and the total work), and the total.
pub fn print_validation(exps: &[Loaded]) {
    use crate::output::print_line;
    let mut i = 0;
    let mut total_work = 0f64;
    while i < exps.len() {
        let l = &exps[i];
        let cost = l.config.cost();
        total_work += cost.work() as f64;
        if l.swept.is_empty() {
            if !print_line(format_args!(
                "ok: {} ({}) in {} (estimated {}, {:.1e} operations)",
                l.config.name,
                l.config.kind.as_str(),
                l.source.path.display(),
                core_math::budget::format_bytes(cost.bytes()),
                cost.work() as f64
            )) {
                return;
            }
            i += 1;
            continue;
        }
        // the points of one swept experiment are consecutive (same file and index)
        let mut j = i + 1;
        let mut peak = cost.bytes();
        let mut work = cost.work() as f64;
        while j < exps.len()
            && !exps[j].swept.is_empty()
            && exps[j].index == l.index
            && std::sync::Arc::ptr_eq(&exps[j].source, &l.source)
        {
            let c = exps[j].config.cost();
            peak = peak.max(c.bytes());
            work += c.work() as f64;
            total_work += c.work() as f64;
            j += 1;
        }
        let base = l.config.name.split('/').next().unwrap_or_default();
        if !print_line(format_args!(
            "ok: {base} ({}) in {}: sweep of {} experiments (estimated {} for the largest, \
             {:.1e} operations in all)",
            l.config.kind.as_str(),
            l.source.path.display(),
            j - i,
            core_math::budget::format_bytes(peak),
            work
        )) {
            return;
        }
        i = j;
    }
    print_line(format_args!(
        "{} experiment{}, {:.1e} operations in all (~{:.0} core-seconds at 1e9 per second)",
        exps.len(),
        if exps.len() == 1 { "" } else { "s" },
        total_work,
        total_work / 1e9
    ));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> toml::Value {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn paths_parse_fields_and_indices() {
        assert_eq!(
            parse_path("excitations[2].class").unwrap(),
            vec![
                Seg::Field("excitations".into()),
                Seg::Index(2),
                Seg::Field("class".into())
            ]
        );
        assert!(parse_path("a..b").is_err());
        assert!(parse_path("a[x]").is_err());
        assert!(parse_path("a[1").is_err());
    }

    #[test]
    fn set_path_names_what_is_missing() {
        let mut v = table("a = { b = 1 }\nl = [1, 2]");
        set_path(&mut v, &parse_path("a.b").unwrap(), toml::Value::Integer(5)).unwrap();
        assert_eq!(v["a"]["b"].as_integer(), Some(5));
        let e = set_path(&mut v, &parse_path("l[5]").unwrap(), 1.into()).unwrap_err();
        assert!(e.contains("out of range"), "{e}");
        let e = set_path(&mut v, &parse_path("x.y").unwrap(), 1.into()).unwrap_err();
        assert!(e.contains("unknown key `x`"), "{e}");
    }

    #[test]
    fn labels_are_shortest_unique_suffixes() {
        let k = |s: &[&str]| s.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        assert_eq!(
            short_labels(&k(&["model.k_s", "model.c_s", "road.seed"])),
            k(&["k_s", "c_s", "seed"])
        );
        assert_eq!(
            short_labels(&k(&["e[0].class", "e[1].class"])),
            k(&["0.class", "1.class"])
        );
        assert_eq!(encode("a b/c=é"), "a%20b%2Fc%3D%C3%A9");
    }

    fn sweep(text: &str) -> SweepConfig {
        toml::from_str(text).unwrap()
    }

    /// Counts and names of grid x zip x random x seeds (the nesting order, last fastest).
    #[test]
    fn expansion_counts_and_names() {
        let section = table("[model]\nk_s = 1.0\nc_s = 2.0\n[road]\nseed = 0\nclass = 'B'");
        let s = sweep(
            "grid = { 'model.k_s' = [1.0, 2.5], 'road.class' = ['B', 'D'] }\n\
             zip = { 'model.c_s' = [10, 20, 30] }\nseeds = [4, 5]",
        );
        let (_, p) = points(&s, &section).unwrap();
        assert_eq!(p.len(), 2 * 2 * 3 * 2);
        assert_eq!(p[0].name, "k_s=1,class=B,c_s=10,seed=4");
        assert_eq!(p[1].name, "k_s=1,class=B,c_s=10,seed=5");
        assert_eq!(p[2].name, "k_s=1,class=B,c_s=20,seed=4");
        assert_eq!(p[23].name, "k_s=2.5,class=D,c_s=30,seed=5");
        let mut names: Vec<&str> = p.iter().map(|x| x.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 24);

        let s = sweep(
            "labels = { 'model.c_s' = '' }\n[random]\nsamples = 5\nseed = 3\n\
             latin_hypercube = true\n[random.keys]\n\
             'model.k_s' = { distribution = 'log-uniform', low = 1e4, high = 4e4 }\n\
             'model.c_s' = { distribution = 'normal', mean = 900.0, std = 50.0 }",
        );
        let (_, p) = points(&s, &section).unwrap();
        assert_eq!(p.len(), 5);
        for x in &p {
            assert!(x.name.starts_with("k_s="), "{}", x.name);
            assert!(!x.name.contains("c_s"), "{}", x.name);
            let k = x.values[1].1.as_float().unwrap();
            assert!((1e4..4e4).contains(&k));
        }
        // deterministic: the same seed gives the same points
        let (_, q) = points(&s, &section).unwrap();
        assert_eq!(
            p.iter().map(|x| &x.name).collect::<Vec<_>>(),
            q.iter().map(|x| &x.name).collect::<Vec<_>>()
        );
    }

    /// A grid over a list of tables (issue 19: the robust study, one scenario per point):
    /// each value a list of one table, named by the table's values in key order; a table
    /// holding a table or a list keeps its position.
    #[test]
    fn a_list_of_tables_is_swept_and_named_by_its_values() {
        let section =
            table("[suspension]\nknees = 'reference'\nscenarios = [{ kind = 'braking' }]");
        let s: SweepConfig = toml::from_str(
            "[grid]\n'suspension.scenarios' = [[{ kind = 'braking' }], \
             [{ whoops_amplitude = 0.2, kind = 'whoops' }], [{ kind = 'jump', jump = { type = 'jump' } }], \
             [{ kind = 'braking' }, { kind = 'jump' }]]",
        )
        .unwrap();
        let (axes, p) = points(&s, &section).unwrap();
        assert_eq!(axes[0].label, "scenarios");
        let names: Vec<&str> = p.iter().map(|x| x.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "scenarios=braking",
                "scenarios=whoops-0.2",
                "scenarios=%232",
                "scenarios=braking+jump"
            ]
        );
        // the value set is the list of tables as written
        let mut v = section.clone();
        set_path(
            &mut v,
            &parse_path("suspension.scenarios").unwrap(),
            p[1].values[0].1.clone(),
        )
        .unwrap();
        assert_eq!(
            v["suspension"]["scenarios"][0]["kind"].as_str(),
            Some("whoops")
        );
        assert_eq!(
            v["suspension"]["scenarios"].as_array().map(Vec::len),
            Some(1)
        );
    }

    #[test]
    fn expansion_errors_name_the_sweep_key() {
        let section = table("[model]\nk_s = 1.0\n[a]\nseed = 1\n[b]\nseed = 2");
        let e = points(
            &sweep("zip = { 'model.k_s' = [1.0], x = [1, 2] }"),
            &section,
        )
        .unwrap_err();
        assert_eq!(e.0, "sweep.zip");
        let e = points(&sweep("seeds = [1]"), &section).unwrap_err();
        assert!(e.1.contains("a.seed, b.seed"), "{e:?}");
        assert!(points(&sweep("seeds = [1]\nseed_key = 'a.seed'"), &section).is_ok());
        let e = points(&sweep("grid = { 'model.k_s' = [] }"), &section).unwrap_err();
        assert_eq!(e.0, "sweep.grid.model.k_s");
        let e = points(&sweep(""), &section).unwrap_err();
        assert_eq!(e.0, "sweep");
        let e = points(
            &sweep("[random]\nsamples = 2\nkeys = { k = { distribution = 'log-uniform', low = -1.0, high = 1.0 } }"),
            &section,
        )
        .unwrap_err();
        assert_eq!(e.0, "sweep.random.keys.k");
        let e = points(&sweep("grid = { a = [1] }\nlabels = { b = 'x' }"), &section).unwrap_err();
        assert_eq!(e.0, "sweep.labels.b");
    }
}
