//! The integration tests of `models-3dof`, one test binary (issue 14: one binary per crate links
//! once instead of once per file). Every `tests/*.rs` file is a module here; the workspace
//! test `architecture::every_integration_test_file_is_compiled` checks that none is left
//! out (`autotests = false` in the manifest).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

mod study_accuracy;
mod study_findings;
mod study_sweep;
