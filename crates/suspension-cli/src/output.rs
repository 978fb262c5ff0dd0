//! Writing results: atomically (temporary file in the same directory, then rename), so an
//! interrupted run never leaves a half-written `summary.json`, table or plot behind.

use std::io::Write;
use std::path::{Path, PathBuf};

use std::sync::{Arc, Mutex, PoisonError};

use report::{Artifacts, Table};

use crate::error::CliError;

/// Writes one line to standard output. `false` when it cannot be written: a pipe whose
/// reader has gone (`suspension validate ... | head`) ends the listing quietly, where
/// `println!` panicked; any other error is said on stderr once. The caller stops printing.
pub fn print_line(args: std::fmt::Arguments<'_>) -> bool {
    let mut out = std::io::stdout().lock();
    match out.write_fmt(args).and_then(|()| out.write_all(b"\n")) {
        Ok(()) => true,
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => false,
        Err(e) => {
            eprintln!("error: cannot write to standard output: {e}");
            false
        }
    }
}

/// Writes `bytes` to `path` atomically with the workspace's one atomic writer,
/// [`telemetry::atomic::write_atomic`] (a sibling temporary file is written, synced and
/// renamed over `path`). Creates the parent directory if needed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|source| CliError::Write {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    telemetry::atomic::write_atomic(path, |w| {
        w.write_all(bytes).map_err(|source| telemetry::Error::Io {
            path: path.to_path_buf(),
            source,
        })
    })?;
    Ok(())
}

/// The output folder of one experiment, `DIR/<name>/`.
///
/// Its files are written atomically (a temporary file renamed over the target: a killed run
/// leaves each file complete or absent) but not synced one by one; [`ExperimentDir::finish`]
/// syncs them all and the folders once, then writes the completion marker (`summary.json`)
/// synced (`telemetry::atomic::sync_files_and_dir`, issue 16: one fsync per file cost 80 ms
/// of a 150 ms telemetry run). It also remembers the documents written through
/// [`ExperimentDir::write_artifacts`] (by it and by its [`ExperimentDir::sub`] folders),
/// from which `report.html` is built.
#[derive(Debug, Clone)]
pub struct ExperimentDir {
    path: PathBuf,
    /// This folder relative to the experiment's folder (`""` or `braking/`).
    prefix: String,
    /// The documents written through `write_artifacts`.
    written: Arc<Mutex<Artifacts>>,
    /// Files written so far and not yet synced (shared with the sub-folders).
    unsynced: Arc<Mutex<Vec<PathBuf>>>,
}

impl ExperimentDir {
    /// The folder `root/name` (created on first write).
    pub fn new(root: &Path, name: &str) -> Self {
        Self {
            path: root.join(name),
            prefix: String::new(),
            written: Arc::default(),
            unsynced: Arc::default(),
        }
    }

    /// The sub-folder `name` of this folder, sharing its lists of written documents and
    /// unsynced files.
    pub fn sub(&self, name: &str) -> Self {
        Self {
            path: self.path.join(name),
            prefix: format!("{}{name}/", self.prefix),
            written: Arc::clone(&self.written),
            unsynced: Arc::clone(&self.unsynced),
        }
    }

    /// The documents written so far through [`ExperimentDir::write_artifacts`], named
    /// relative to the experiment's folder.
    pub fn written(&self) -> Artifacts {
        self.written.lock().map(|w| w.clone()).unwrap_or_default()
    }

    /// Syncs every file written through this folder (and its sub-folders) and each of
    /// their folders once, then writes `marker` as pretty JSON (like
    /// [`ExperimentDir::write_json`]) synced, and syncs the folder again: once the marker
    /// is on disk, so is every file before it.
    pub fn finish(&self, marker: &str, value: &serde_json::Value) -> Result<PathBuf, CliError> {
        let files =
            std::mem::take(&mut *self.unsynced.lock().unwrap_or_else(PoisonError::into_inner));
        std::fs::create_dir_all(&self.path).map_err(|source| CliError::Write {
            path: self.path.clone(),
            source,
        })?;
        telemetry::atomic::sync_files_and_dir(&files, &self.path)?;
        let mut folders: Vec<&Path> = files.iter().filter_map(|f| f.parent()).collect();
        folders.sort();
        folders.dedup();
        for d in folders.into_iter().filter(|d| *d != self.path) {
            telemetry::atomic::sync_files_and_dir(&[], d)?;
        }
        let mut text = serde_json::to_string_pretty(value).map_err(|e| CliError::Json {
            path: self.file(marker),
            message: e.to_string(),
        })?;
        text.push('\n');
        let p = self.file(marker);
        write_atomic(&p, text.as_bytes())?;
        telemetry::atomic::sync_files_and_dir(&[], &self.path)?;
        Ok(p)
    }

    /// The folder's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Path of a file in the folder.
    pub fn file(&self, name: &str) -> PathBuf {
        self.path.join(name)
    }

    /// Creates the folder, writes the file `name` with `write` (atomically, unsynced) and
    /// remembers it for the one sync of [`ExperimentDir::finish`].
    fn write_file(
        &self,
        name: &str,
        write: impl FnOnce(&Path) -> Result<(), CliError>,
    ) -> Result<PathBuf, CliError> {
        let p = self.file(name);
        std::fs::create_dir_all(&self.path).map_err(|source| CliError::Write {
            path: self.path.clone(),
            source,
        })?;
        write(&p)?;
        let mut unsynced = self.unsynced.lock().unwrap_or_else(PoisonError::into_inner);
        if !unsynced.contains(&p) {
            unsynced.push(p.clone());
        }
        Ok(p)
    }

    /// Writes a text file atomically (synced by [`ExperimentDir::finish`]).
    pub fn write_text(&self, name: &str, text: &str) -> Result<PathBuf, CliError> {
        self.write_file(name, |p| {
            telemetry::atomic::replace_unsynced(p, text.as_bytes())?;
            Ok(())
        })
    }

    /// Writes an MCAP log into the folder, atomically, synced by [`ExperimentDir::finish`].
    pub fn write_mcap(
        &self,
        name: &str,
        log: &telemetry::Log,
        options: &telemetry::mcap_log::McapOptions,
    ) -> Result<PathBuf, CliError> {
        self.write_file(name, |p| {
            telemetry::mcap_log::write_mcap_file_unsynced(log, p, options)?;
            Ok(())
        })
    }

    /// Writes a file atomically by streaming into it (`fill` gets a buffered writer),
    /// synced by [`ExperimentDir::finish`]: for outputs too large to hold in memory first
    /// (the telemetry kind's full-rate `timeseries.csv`, issue 21).
    pub fn write_with(
        &self,
        name: &str,
        fill: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
    ) -> Result<PathBuf, CliError> {
        let p = self.write_file(name, |p| {
            telemetry::atomic::write_atomic_unsynced(p, |w| {
                fill(w).map_err(|source| telemetry::Error::Io {
                    path: p.to_path_buf(),
                    source,
                })
            })?;
            Ok(())
        })?;
        // listed among the written files (report.html links it) by name only: its text
        // is not kept
        if let Ok(mut w) = self.written.lock() {
            w.files.push((
                format!("{}{name}", self.prefix),
                report::Document::Text(String::new()),
            ));
        }
        Ok(p)
    }

    /// Writes pretty-printed JSON atomically (keys in sorted order: deterministic).
    pub fn write_json(&self, name: &str, value: &serde_json::Value) -> Result<PathBuf, CliError> {
        let mut text = serde_json::to_string_pretty(value).map_err(|e| CliError::Json {
            path: self.file(name),
            message: e.to_string(),
        })?;
        text.push('\n');
        self.write_text(name, &text)
    }

    /// Writes every document of a study ([`report::Artifacts`]) into the folder.
    pub fn write_artifacts(
        &self,
        files: &report::Artifacts,
    ) -> Result<(), crate::error::KindError> {
        for (name, doc) in &files.files {
            self.write_text(name, &doc.render()?)?;
        }
        if let Ok(mut w) = self.written.lock() {
            let named = files
                .files
                .iter()
                .map(|(n, d)| (format!("{}{n}", self.prefix), d.clone()));
            w.files.extend(named);
            let views = files
                .views
                .iter()
                .map(|(n, v)| (format!("{}{n}", self.prefix), v.clone()));
            w.views.extend(views);
        }
        Ok(())
    }

    /// Writes a CSV table of equally long columns, with a header row. Numbers are written
    /// with Rust's shortest round-trip representation (they read back bit for bit).
    pub fn write_csv(&self, name: &str, table: &Table) -> Result<PathBuf, CliError> {
        self.write_text(name, &table.to_csv())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("suspension-out-{}", std::process::id()));
        let p = dir.join("a/b.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "two");
        let leftovers: Vec<_> = std::fs::read_dir(p.parent().unwrap())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
            .collect();
        assert!(leftovers.is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
