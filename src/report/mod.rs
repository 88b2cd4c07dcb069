//! Results for people and scripts: the simulation's and the fit's JSON, CSV and thesis-format
//! tables.

pub mod figures;
pub mod fit;
pub mod html;
pub mod simulation;
