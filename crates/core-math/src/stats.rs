//! Module `stats`: being written.
