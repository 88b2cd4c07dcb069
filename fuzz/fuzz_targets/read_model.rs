//! Reading never panics, whatever the bytes; a document that reads cleanly writes and reads back
//! equal; the patch never panics.
#![no_main]

use libfuzzer_sys::fuzz_target;
use model_tool::diagnostic::Diagnostics;
use model_tool::format::patch::{MuscleParameter, ParameterChange, patch_muscle_parameters};
use model_tool::format::{read_document, write_document};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let loaded = model_tool::load_model_text("fuzz.xml", text.to_string());
    for d in &loaded.diagnostics {
        let _ = loaded.source.locate(d);
    }
    let mut diags = Diagnostics::default();
    if let Some(doc) = read_document(text, &mut diags)
        && !diags.has_errors()
    {
        let written = write_document(&doc);
        let mut again = Diagnostics::default();
        let back = read_document(&written, &mut again).expect("written document reads");
        assert!(!again.has_errors(), "{:?}\n{written}", again.items);
        assert_eq!(back, doc, "{written}");
        if let Some(m) = doc.muscles.as_ref().and_then(|m| m.muscles.first()) {
            let change = ParameterChange {
                muscle: m.name.value.clone(),
                parameter: MuscleParameter::OptimalFiberLength,
                value: 0.123,
            };
            let _ = patch_muscle_parameters(text, &[change]);
        }
    }
});
