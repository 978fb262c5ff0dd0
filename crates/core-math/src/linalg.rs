//! Module `linalg`: being written.
