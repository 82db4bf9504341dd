//! Code shared by the examples, the benchmarks and the tests.
pub mod exact_plant;
pub mod margins;
pub mod posture;
