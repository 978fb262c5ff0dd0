//! Criterion benchmarks of `core_math::signal` (being written).
fn main() {}
