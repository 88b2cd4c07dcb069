//! Every XML example in docs/format.md validates: the complete model as it stands, and each
//! fragment when it replaces the element of the same kind and name in that model.

mod common;

use model_tool::load_model_text;

#[test]
fn every_example_in_the_format_reference_validates() {
    for (name, text) in common::format_examples::documents() {
        let loaded = load_model_text(&name, text.clone());
        let problems: Vec<String> = loaded.located().iter().map(|l| l.to_string()).collect();
        assert!(
            loaded.model.is_some() && problems.is_empty(),
            "{name}:\n{}\n---\n{text}",
            problems.join("\n")
        );
    }
}
