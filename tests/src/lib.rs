//! Workspace-level tests (a member crate, as rerun does: a virtual manifest compiles no root
//! `tests/` folder by itself).
//!
//! What they guard: that `docs/architecture.md` tells the truth about the house - every crate
//! under `crates/` is in its layer table and marked as existing, every crate marked as
//! existing is there, and every member opts into the workspace lints and package settings.
//! Cross-crate integration tests join here as the crates they join land.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

#[cfg(test)]
mod architecture {
    use std::collections::BTreeSet;
    use std::path::{Path, PathBuf};

    fn root() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .parent()
            .expect("tests/ sits in the workspace root")
            .to_path_buf()
    }

    /// Rows of the layer table: `| \`crate\` | layer | status | ...`.
    fn table_rows() -> Vec<(String, String)> {
        let text = std::fs::read_to_string(root().join("docs/architecture.md"))
            .expect("docs/architecture.md exists");
        text.lines()
            .filter_map(|l| {
                let cells: Vec<&str> = l.split('|').map(str::trim).collect();
                // ["", "`name`", layer, status, ...]
                if cells.len() < 5 {
                    return None;
                }
                let name = cells[1].strip_prefix('`')?.strip_suffix('`')?;
                let status = cells[3];
                if status == "exists" || status == "planned" {
                    Some((name.to_string(), status.to_string()))
                } else {
                    None
                }
            })
            .collect()
    }

    fn crate_dirs() -> BTreeSet<String> {
        std::fs::read_dir(root().join("crates"))
            .expect("crates/ exists")
            .filter_map(|e| e.ok())
            .filter(|e| e.path().join("Cargo.toml").is_file())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect()
    }

    #[test]
    fn every_planned_crate_of_the_design_is_in_the_table() {
        let names: BTreeSet<String> = table_rows().into_iter().map(|(n, _)| n).collect();
        for required in [
            "core-math",
            "metrics",
            "road",
            "models-3dof",
            "bike-planar",
            "rider",
            "estimator",
            "optim-nsga2",
            "telemetry",
            "suspension-cli",
        ] {
            assert!(
                names.contains(required),
                "{required} missing from docs/architecture.md"
            );
        }
    }

    #[test]
    fn table_status_matches_crates_folder() {
        let rows = table_rows();
        let dirs = crate_dirs();
        for (name, status) in &rows {
            assert_eq!(
                status == "exists",
                dirs.contains(name),
                "docs/architecture.md says `{name}` is {status}, crates/{name} exists: {}",
                dirs.contains(name)
            );
        }
        for d in &dirs {
            assert!(
                rows.iter().any(|(n, _)| n == d),
                "crates/{d} is not in docs/architecture.md"
            );
        }
    }

    #[test]
    fn every_member_uses_workspace_settings() {
        let mut manifests: Vec<PathBuf> = crate_dirs()
            .into_iter()
            .map(|d| root().join("crates").join(d).join("Cargo.toml"))
            .collect();
        manifests.push(root().join("tests/Cargo.toml"));
        for m in manifests {
            let text = std::fs::read_to_string(&m).expect("manifest readable");
            for needle in ["edition.workspace = true", "rust-version.workspace = true"] {
                assert!(text.contains(needle), "{} lacks `{needle}`", m.display());
            }
            assert!(
                text.contains("[lints]\nworkspace = true"),
                "{} does not opt into [workspace.lints]",
                m.display()
            );
        }
    }
}
