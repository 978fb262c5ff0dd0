//! Module `ode`: being written.
