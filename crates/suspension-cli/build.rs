//! Records the git commit the binary is built from (`SUSPENSION_COMMIT`, with `-dirty` when
//! tracked files differ from it) for the provenance table of `report.html` (issue 17).
//! Outside a git checkout (a crate tarball) it is `unknown`. `SUSPENSION_BUILD_COMMIT`, when
//! set at build time, replaces it: for packagers building from a tarball, and for
//! `scripts/check-outputs.sh`, whose manifest compares behaviour across commits (issue 15:
//! the commit is in every `summary.json` and MCAP).

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    println!("cargo:rerun-if-env-changed=SUSPENSION_BUILD_COMMIT");
    if let Ok(c) = std::env::var("SUSPENSION_BUILD_COMMIT") {
        println!("cargo:rustc-env=SUSPENSION_COMMIT={c}");
        return;
    }
    let commit = git(&["rev-parse", "HEAD"]).map_or_else(
        || "unknown".to_string(),
        |c| {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            if dirty { format!("{c}-dirty") } else { c }
        },
    );
    println!("cargo:rustc-env=SUSPENSION_COMMIT={commit}");
    // Rebuilt when HEAD moves (a commit, a checkout); not on every edit of the tree.
    for what in ["HEAD", "index"] {
        if let Some(p) = git(&["rev-parse", "--git-path", what]) {
            println!("cargo:rerun-if-changed={p}");
        }
    }
    if let Some(r) = git(&["symbolic-ref", "-q", "HEAD"])
        && let Some(p) = git(&["rev-parse", "--git-path", &r])
    {
        println!("cargo:rerun-if-changed={p}");
    }
    println!("cargo:rerun-if-changed=build.rs");
}
