//! Module `signal`: being written.
