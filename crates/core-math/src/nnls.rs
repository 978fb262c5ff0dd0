//! Module `nnls`: being written.
