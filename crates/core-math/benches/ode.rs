//! Criterion benchmarks of `core_math::ode` (being written).
fn main() {}
