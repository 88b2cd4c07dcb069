//! Other tools' formats: OpenSim 4.6 `.osim`, the model as JSON, the muscle parameters as CSV.

pub mod csv;
pub mod json;
pub mod osim;
pub mod params;
