//! The integration tests of `core-math`, one test binary (issue 14: one binary per crate links
//! once instead of once per file). Every `tests/*.rs` file is a module here; the workspace
//! test `architecture::every_integration_test_file_is_compiled` checks that none is left
//! out (`autotests = false` in the manifest).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is a failed check

mod linalg_lookup;
mod linalg_lyapunov;
mod linalg_polyfit;
mod nnls_properties;
mod nnls_scipy;
mod nnls_support;
mod ode_accuracy;
mod ode_events_status;
mod signal_fir;
mod signal_iir;
mod stats_props;
