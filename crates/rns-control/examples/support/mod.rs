//! Code shared by the examples and the benchmarks.
pub mod exact_plant;
