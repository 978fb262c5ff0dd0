//! The provenance of an experiment's outputs (issue 15, item 6): which tool, built from
//! which commit, wrote them from which resolved config and which input files.
//!
//! One [`Provenance`] per experiment, written
//!
//! - into `summary.json` under the key `provenance` (`tool`, `commit`, `config_sha256`,
//!   `inputs`: one `{path, bytes, sha256}` per input file read, in the order first read);
//! - into every MCAP the experiment writes, as a metadata record named
//!   [`telemetry::mcap_log::PROVENANCE_METADATA_NAME`] ([`Provenance::to_metadata`]);
//! - into the report's provenance table (`report-data.json`, `report.html`), with the
//!   command line and the config file's path and hash.
//!
//! `config_sha256` is the SHA-256 of the resolved experiment (every setting with its default
//! filled in, input paths as written in the config) as compact JSON with sorted keys: the
//! form the checkpoints compare ([`crate::RunContext::run_fingerprint`]). It does not
//! depend on the output folder or the working directory, so two runs of the same
//! experiment on the same inputs carry the same provenance but for the commit when the
//! binary differs. A rerun into a folder that already holds a `summary.json` compares the
//! two and names what changed (config, inputs, tool, commit); `scripts/check-outputs.sh`
//! builds with `SUSPENSION_BUILD_COMMIT` fixed so that its manifest compares behaviour, not
//! the commit (`build.rs`).

use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// The commit the binary was built from (`build.rs`: `git rev-parse HEAD`, `-dirty` with
/// local changes to tracked files, `unknown` outside git, or `SUSPENSION_BUILD_COMMIT`).
pub const COMMIT: &str = env!("SUSPENSION_COMMIT");

/// The tool and its version.
pub const TOOL: &str = concat!("suspension ", env!("CARGO_PKG_VERSION"));

/// SHA-256 of a file, hex, read in 64 KiB blocks.
pub fn sha256_file(path: &Path) -> std::io::Result<String> {
    let mut f = std::fs::File::open(path)?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        h.update(&buf[..n]);
    }
    Ok(hex(&h.finalize()))
}

/// SHA-256 of bytes, hex.
pub fn sha256_bytes(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

fn hex(bytes: &[u8]) -> String {
    use std::fmt::Write as _;
    bytes.iter().fold(String::new(), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

/// One input file asked for by a kind ([`crate::RunContext::input`]): the path as the
/// config gave it, as resolved against the config's folder, and its hash, computed once
/// when first needed.
#[derive(Debug)]
pub struct Input {
    /// As written in the config.
    pub given: PathBuf,
    /// Resolved against the config's folder.
    pub resolved: PathBuf,
    hashed: OnceLock<Option<InputFile>>,
}

impl Input {
    /// An input not hashed yet.
    pub fn new(given: PathBuf, resolved: PathBuf) -> Self {
        Self {
            given,
            resolved,
            hashed: OnceLock::new(),
        }
    }

    /// Its size and SHA-256 (`None` when it cannot be read: a kind may record a path and
    /// then find it missing, such as an optional reference front).
    pub fn file(&self) -> Option<&InputFile> {
        self.hashed
            .get_or_init(|| {
                let bytes = std::fs::metadata(&self.resolved).ok()?.len();
                let sha256 = sha256_file(&self.resolved).ok()?;
                Some(InputFile {
                    path: self.given.display().to_string(),
                    bytes,
                    sha256,
                })
            })
            .as_ref()
    }
}

/// An input file in the provenance.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct InputFile {
    /// The path as written in the config.
    pub path: String,
    /// Size \[bytes\].
    pub bytes: u64,
    /// SHA-256, hex.
    pub sha256: String,
}

/// Who wrote an experiment's outputs from what (the module docs).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Provenance {
    /// `suspension <version>`.
    pub tool: String,
    /// [`COMMIT`].
    pub commit: String,
    /// SHA-256 of the resolved experiment (module docs).
    pub config_sha256: String,
    /// Every readable input file, once, in the order first read.
    pub inputs: Vec<InputFile>,
}

impl Provenance {
    /// The provenance of a run whose resolved experiment is `experiment` (JSON) and which
    /// has read `inputs` so far.
    pub fn of(experiment: &serde_json::Value, inputs: &[Input]) -> Self {
        let mut files: Vec<InputFile> = Vec::new();
        let mut seen: Vec<&Path> = Vec::new();
        for i in inputs {
            if seen.contains(&i.resolved.as_path()) {
                continue;
            }
            seen.push(&i.resolved);
            if let Some(f) = i.file() {
                files.push(f.clone());
            }
        }
        Self {
            tool: TOOL.to_string(),
            commit: COMMIT.to_string(),
            config_sha256: sha256_bytes(experiment.to_string().as_bytes()),
            inputs: files,
        }
    }

    /// As MCAP metadata (string keys and values): `tool`, `commit`, `config_sha256`, and per
    /// input `input.<k>.path`, `input.<k>.bytes`, `input.<k>.sha256` (k from 0).
    pub fn to_metadata(&self) -> BTreeMap<String, String> {
        let mut m = BTreeMap::from([
            ("tool".to_string(), self.tool.clone()),
            ("commit".to_string(), self.commit.clone()),
            ("config_sha256".to_string(), self.config_sha256.clone()),
        ]);
        for (k, f) in self.inputs.iter().enumerate() {
            m.insert(format!("input.{k}.path"), f.path.clone());
            m.insert(format!("input.{k}.bytes"), f.bytes.to_string());
            m.insert(format!("input.{k}.sha256"), f.sha256.clone());
        }
        m
    }

    /// Rows of the report's provenance table.
    pub fn rows(&self) -> Vec<(String, String)> {
        let mut rows = vec![
            ("tool".to_string(), self.tool.clone()),
            ("commit".to_string(), self.commit.clone()),
            (
                "resolved config sha256".to_string(),
                self.config_sha256.clone(),
            ),
        ];
        for f in &self.inputs {
            rows.push((
                format!("input {}", f.path),
                format!("{} bytes, sha256 {}", f.bytes, f.sha256),
            ));
        }
        rows
    }

    /// What differs from an `earlier` provenance, in words (empty when nothing does).
    pub fn differences(&self, earlier: &Provenance) -> Vec<String> {
        let mut d = Vec::new();
        if self.config_sha256 != earlier.config_sha256 {
            d.push("the resolved config".to_string());
        }
        // Inputs by path as written; a file read under another path with the same content
        // (a rerun of `config.resolved.toml`, whose paths are re-based) is no change.
        for f in &self.inputs {
            match earlier.inputs.iter().find(|e| e.path == f.path) {
                Some(e) if e.sha256 != f.sha256 => d.push(format!("input {}", f.path)),
                Some(_) => {}
                None if earlier.inputs.iter().any(|e| e.sha256 == f.sha256) => {}
                None => d.push(format!("input {} (new)", f.path)),
            }
        }
        for e in &earlier.inputs {
            let read = self
                .inputs
                .iter()
                .any(|f| f.path == e.path || f.sha256 == e.sha256);
            if !read {
                d.push(format!("input {} (no longer read)", e.path));
            }
        }
        if self.tool != earlier.tool {
            d.push(format!("the tool ({} -> {})", earlier.tool, self.tool));
        }
        if self.commit != earlier.commit {
            d.push(format!(
                "the commit ({} -> {})",
                earlier.commit, self.commit
            ));
        }
        d
    }

    /// The provenance recorded in a `summary.json` (`None` when the file, or its
    /// `provenance` key, is missing or not ours).
    pub fn of_summary(path: &Path) -> Option<Self> {
        let text = std::fs::read_to_string(path).ok()?;
        let v: serde_json::Value = serde_json::from_str(&text).ok()?;
        serde_json::from_value(v.get("provenance")?.clone()).ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hashes_each_input_once_and_names_what_changed() {
        let dir = std::env::temp_dir().join(format!("suspension-prov-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = dir.join("a.csv");
        std::fs::write(&a, b"abc").unwrap();
        let input = |p: &Path| Input::new(PathBuf::from("a.csv"), p.to_path_buf());
        let exp = serde_json::json!({"name": "x", "kind": "road"});
        // read twice, plus a missing file: listed once, the missing one left out
        let p = Provenance::of(
            &exp,
            &[
                input(&a),
                input(&a),
                Input::new("b.csv".into(), dir.join("b.csv")),
            ],
        );
        assert_eq!(p.inputs.len(), 1);
        assert_eq!(p.inputs[0].bytes, 3);
        // SHA-256("abc"), FIPS 180-2 appendix B.1
        assert_eq!(
            p.inputs[0].sha256,
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        assert_eq!(
            p.config_sha256,
            sha256_bytes(br#"{"kind":"road","name":"x"}"#)
        );
        assert!(p.differences(&p).is_empty());
        std::fs::write(&a, b"abd").unwrap();
        let changed = Provenance::of(&serde_json::json!({"name": "y"}), &[input(&a)]);
        assert_eq!(
            changed.differences(&p),
            vec!["the resolved config".to_string(), "input a.csv".to_string()]
        );
        let m = p.to_metadata();
        assert_eq!(m["input.0.path"], "a.csv");
        assert_eq!(m["input.0.bytes"], "3");
        assert_eq!(m["tool"], TOOL);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
