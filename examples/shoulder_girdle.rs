//! Regenerates `models/shoulder_girdle.xml` from `models/sources/das4_v4.osim` (the recipe is
//! `src/default_model.rs`). Run from the project root: `cargo run --example shoulder_girdle`.

use std::process::ExitCode;

fn main() -> ExitCode {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let das3 = match std::fs::read_to_string(root.join("models/sources/das4_v4.osim")) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("models/sources/das4_v4.osim: error: {e}");
            return ExitCode::from(2);
        }
    };
    match model_tool::default_model::shoulder_girdle(&das3) {
        Ok(text) => match model_tool::output::write_atomic(
            &root.join("models/shoulder_girdle.xml"),
            text.as_bytes(),
        ) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("models/shoulder_girdle.xml: error: {e}");
                ExitCode::from(2)
            }
        },
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}
