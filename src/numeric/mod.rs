//! Generic numerics, independent of the model: each takes its function as a closure.

pub mod bounded_lm;
pub mod brent;
pub mod random;
