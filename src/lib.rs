//! model-tool: OpenSim-style musculoskeletal models of the shoulder girdle.
//!
//! Data flows one way: `format` (XML text ↔ `Document`) → `model` (compiled, validated) → the
//! mechanics layers. `load` is the usual entry point.

pub mod diagnostic;
pub mod dynamics;
pub mod exercise;
pub mod export;
pub mod fit;
pub mod format;
pub mod import;
pub mod inspect;
pub mod kinematics;
pub mod load;
pub mod model;
pub mod muscle;
pub mod output;
pub mod path;
pub mod report;

pub use load::{LoadError, Loaded, load_model, load_model_text};
