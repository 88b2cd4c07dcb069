//! Results for people and scripts: the simulation's JSON, CSV and thesis-format tables.

pub mod simulation;
