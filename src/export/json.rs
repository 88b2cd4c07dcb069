//! The model as JSON: the file format's own types serialised (the same types the JSON Schema
//! `schemas/model.schema.json` is generated from), so the output validates against it.

use crate::format::Document;

pub fn to_json(document: &Document) -> Result<String, serde_json::Error> {
    let mut text = serde_json::to_string_pretty(document)?;
    text.push('\n');
    Ok(text)
}
