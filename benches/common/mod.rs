//! What the benchmarks share: the default model and its Garner & Shim targets.
#![allow(dead_code)]

use model_tool::diagnostic::{Diagnostics, SourceFile};
use model_tool::format::targets::Target;
use model_tool::model::Model;

pub fn default_model() -> Model {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/shoulder_girdle.xml"
    ))
    .unwrap();
    model_tool::load_model_text("shoulder_girdle.xml", text)
        .model
        .expect("the default model is valid")
}

pub fn garner_shim_targets(m: &Model) -> Vec<Target> {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/targets/garner_shim_male.csv"
    ))
    .unwrap();
    let protocols: Vec<&str> = m.protocols.iter().map(|p| p.name.as_str()).collect();
    model_tool::format::targets::read_targets(
        &SourceFile::new("garner_shim_male.csv", text),
        &protocols,
        &mut Diagnostics::default(),
    )
    .unwrap()
}
