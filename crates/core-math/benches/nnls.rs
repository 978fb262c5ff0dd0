//! Criterion benchmarks of `core_math::nnls` (being written).
fn main() {}
