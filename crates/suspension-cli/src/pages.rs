//! The report pages (issue 17): after each experiment `report-data.json` (what its page
//! draws, with the run's provenance) and `report.html`, after each run the folder's
//! `index.html`; and `suspension report DIR`, which draws them again from the files alone.

use std::path::Path;

use serde_json::{Value, json};

use crate::RunContext;
use crate::config::Loaded;
use crate::error::CliError;
use crate::provenance::{COMMIT, Provenance, sha256_bytes};

/// The file beside `report.html` that holds the page's data and provenance.
pub const DATA_FILE: &str = "report-data.json";

/// The provenance table of one experiment's report: the run's [`Provenance`] (tool,
/// commit, resolved config and input hashes, as in `summary.json`), the command line, the
/// config file with the SHA-256 of its text, and the plotting library's version.
pub fn provenance(l: &Loaded, run: &Provenance) -> Vec<(String, String)> {
    let mut p = run.rows();
    p.extend([
        (
            "command".to_string(),
            std::env::args().collect::<Vec<_>>().join(" "),
        ),
        ("config".to_string(), l.source.path.display().to_string()),
        (
            "config file sha256".to_string(),
            sha256_bytes(l.source.text.as_bytes()),
        ),
        (
            "experiment".to_string(),
            format!("#{} of its config", l.index + 1),
        ),
    ]);
    p.push(("uPlot".to_string(), report::html::UPLOT_VERSION.to_string()));
    p
}

/// Writes `report-data.json` (always: `suspension report` draws the page from it) and,
/// unless the run was asked for `--no-report`, `report.html`; `run` is the provenance
/// written into `summary.json`.
pub fn write_experiment(
    l: &Loaded,
    ctx: &RunContext<'_>,
    run: &Provenance,
    summary: &Value,
    resolved: &str,
) -> Result<(), CliError> {
    let cfg = &l.config;
    let provenance = provenance(l, run);
    let data = report::html::report_data(&ctx.dir.written());
    let saved = json!({
        "name": cfg.name,
        "kind": cfg.kind.as_str(),
        "provenance": provenance,
        "data": data,
    });
    let text = serde_json::to_string(&saved).map_err(|e| CliError::Json {
        path: ctx.dir.file(DATA_FILE),
        message: e.to_string(),
    })?;
    ctx.dir.write_text(DATA_FILE, &text)?;
    if ctx.report {
        let html = page(
            &cfg.name,
            cfg.kind.as_str(),
            summary,
            resolved,
            &provenance,
            &data,
        )
        .map_err(|e| CliError::run(&cfg.name, e))?;
        ctx.dir.write_text("report.html", &html)?;
    }
    Ok(())
}

fn page(
    name: &str,
    kind: &str,
    summary: &Value,
    config: &str,
    provenance: &[(String, String)],
    data: &Value,
) -> Result<String, report::Error> {
    report::html::experiment_html(&report::html::ReportPage {
        name,
        kind,
        summary,
        config,
        provenance,
        data,
    })
}

/// Writes `out/index.html`: every experiment of the run with a link to its report and its
/// first headline numbers (read back from each `summary.json`; an experiment that failed
/// is listed without numbers).
pub fn write_index(out: &Path, experiments: &[(String, String)]) -> Result<(), CliError> {
    let entries: Vec<report::html::IndexEntry> = experiments
        .iter()
        .map(|(name, kind)| {
            let summary = read_json(&out.join(name).join("summary.json")).unwrap_or(Value::Null);
            report::html::IndexEntry {
                name: name.clone(),
                kind: kind.clone(),
                headline: report::html::headline(&summary, 4),
            }
        })
        .collect();
    let title = format!("suspension run: {}", out.display());
    // replaced atomically, not synced (issue 16): a view of the folders, which are synced,
    // and drawn again by `suspension report`
    let p = out.join("index.html");
    telemetry::atomic::replace_unsynced(&p, report::html::index_html(&title, &entries).as_bytes())?;
    Ok(())
}

fn read_json(path: &Path) -> Option<Value> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

fn read_error(path: &Path, e: impl std::fmt::Display) -> CliError {
    CliError::run(
        &path.display().to_string(),
        format!("cannot read {}: {e}", path.display()),
    )
}

/// Draws `dir/report.html` again from the folder's files: `summary.json` (required),
/// `config.resolved.toml`, and `report-data.json` when it is there; without it (a run of an
/// older version) the page shows the folder's SVG files as images. Returns the kind.
fn rebuild_experiment(dir: &Path, name: &str) -> Result<String, CliError> {
    let sp = dir.join("summary.json");
    let text = std::fs::read_to_string(&sp).map_err(|e| read_error(&sp, e))?;
    let summary: Value = serde_json::from_str(&text).map_err(|e| CliError::Json {
        path: sp.clone(),
        message: e.to_string(),
    })?;
    let kind = summary["kind"].as_str().unwrap_or("").to_string();
    let config = std::fs::read_to_string(dir.join("config.resolved.toml")).unwrap_or_default();
    let dp = dir.join(DATA_FILE);
    let (provenance, data) = match read_json(&dp) {
        Some(saved) => {
            let provenance: Vec<(String, String)> =
                serde_json::from_value(saved["provenance"].clone()).unwrap_or_default();
            (provenance, saved["data"].clone())
        }
        None if dp.exists() => {
            return Err(CliError::Json {
                path: dp,
                message: "not the JSON `suspension run` writes".into(),
            });
        }
        None => (
            vec![(
                "note".to_string(),
                format!("{DATA_FILE} missing: the folder's SVG files are shown as images"),
            )],
            fallback_data(dir),
        ),
    };
    let mut provenance = provenance;
    provenance.push((
        "page drawn by".to_string(),
        format!(
            "suspension {} ({COMMIT}), `suspension report`",
            env!("CARGO_PKG_VERSION")
        ),
    ));
    let html = page(name, &kind, &summary, &config, &provenance, &data)
        .map_err(|e| CliError::run(name, e))?;
    crate::output::write_atomic(&dir.join("report.html"), html.as_bytes())?;
    Ok(kind)
}

/// The data of a folder without `report-data.json`: every SVG (also in sub-folders) as an
/// image section, every file listed.
fn fallback_data(dir: &Path) -> Value {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if let Ok(rel) = p.strip_prefix(dir) {
                let rel = rel.to_string_lossy().replace('\\', "/");
                if rel != "report.html" && !rel.contains(".tmp-") {
                    files.push(rel);
                }
            }
        }
    }
    files.sort();
    let sections: Vec<Value> = files
        .iter()
        .filter(|f| f.ends_with(".svg"))
        .map(|f| json!({"heading": f, "image": f}))
        .collect();
    json!({"version": 1, "sections": sections, "files": files})
}

/// `suspension report DIR`: an experiment folder (it holds `summary.json`) gets its
/// `report.html` again; a run folder gets every experiment's and its `index.html`.
/// Returns the number of pages written.
pub fn rebuild(dir: &Path) -> Result<usize, Vec<CliError>> {
    if is_experiment(dir) {
        let name = dir
            .file_name()
            .map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into());
        return rebuild_experiment(dir, &name)
            .map(|_| 1)
            .map_err(|e| vec![e]);
    }
    let mut names = Vec::new();
    find_experiments(dir, "", 0, &mut names);
    names.sort();
    if names.is_empty() {
        return Err(vec![CliError::run(
            &dir.display().to_string(),
            format!(
                "{} holds no experiment (no folder with summary.json and config.resolved.toml)",
                dir.display()
            ),
        )]);
    }
    let mut done = Vec::new();
    let mut errors = Vec::new();
    for n in &names {
        match rebuild_experiment(&dir.join(n), n) {
            Ok(kind) => done.push((n.clone(), kind)),
            Err(e) => errors.push(e),
        }
    }
    if let Err(e) = write_index(dir, &done) {
        errors.push(e);
    }
    if errors.is_empty() {
        Ok(done.len() + 1)
    } else {
        Err(errors)
    }
}

/// An experiment's folder holds `summary.json` and `config.resolved.toml` (a scenario's
/// sub-folder of an optimisation holds only the first).
fn is_experiment(dir: &Path) -> bool {
    dir.join("summary.json").is_file() && dir.join("config.resolved.toml").is_file()
}

/// The experiment folders under `dir` (relative, `/`-separated: a sweep's points are
/// `name/label=value,...`), at most four folders deep.
fn find_experiments(dir: &Path, prefix: &str, depth: usize, out: &mut Vec<String>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if !p.is_dir() {
            continue;
        }
        let name = format!("{prefix}{}", e.file_name().to_string_lossy());
        if is_experiment(&p) {
            out.push(name);
        } else if depth < 4 {
            find_experiments(&p, &format!("{name}/"), depth + 1, out);
        }
    }
}
