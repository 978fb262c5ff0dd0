//! Criterion benchmarks of `core_math::stats` (being written).
fn main() {}
