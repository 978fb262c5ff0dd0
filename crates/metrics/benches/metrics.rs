//! Criterion benchmarks of `metrics` (written below).
fn main() {}
