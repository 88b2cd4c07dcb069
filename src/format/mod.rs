//! The model file format: types, reading with diagnostics, writing, and the format-preserving
//! patch. See `docs/format.md`.

pub mod document;
pub mod jobs;
pub mod patch;
pub mod poses;
pub mod read;
pub mod reference_lengths;
pub mod spanned;
pub mod table;
pub mod targets;
pub mod value;
pub mod write;
pub mod xml;
pub mod xsd;

pub use document::Document;
pub use read::read_document;
pub use write::write_document;
pub use xsd::xml_schema;

/// The JSON Schema of the format, generated from the same types the reader fills.
pub fn json_schema() -> String {
    let schema = schemars::schema_for!(Document);
    let mut s = serde_json::to_string_pretty(&schema).expect("a schema serialises");
    s.push('\n');
    s
}
