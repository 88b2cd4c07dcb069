use super::EXIT_USAGE;
use model_tool::diagnostic::SourceFile;
use model_tool::format::write_document;
use model_tool::import::osim::{ImportOptions, import_osim};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The OpenSim model (.osim).
    file: PathBuf,
    /// Where to write the model-tool model (atomically).
    #[arg(short, long)]
    output: PathBuf,
    /// Make this body the ground (e.g. `thorax` for DAS3), dropping its joints to OpenSim's ground.
    #[arg(long)]
    ground: Option<String>,
}

pub fn run(args: Args) -> ExitCode {
    let outputs = match super::outputs(&[&args.file], &[&args.output], &[]) {
        Ok(o) => o,
        Err(code) => return code,
    };
    let text = match std::fs::read_to_string(&args.file) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{}: error: cannot read: {e}", args.file.display());
            return ExitCode::from(EXIT_USAGE);
        }
    };
    let source = SourceFile::new(args.file.display().to_string(), text);
    match import_osim(
        &source.text,
        &ImportOptions {
            ground: args.ground,
        },
    ) {
        Ok(imported) => {
            let warnings = imported.diagnostics.into_sorted();
            for d in &warnings {
                eprintln!("{}", source.locate(d));
            }
            let text = write_document(&imported.document);
            let code = super::emit(outputs, Some(&args.output), &text);
            if code == ExitCode::SUCCESS {
                eprintln!(
                    "{}",
                    summary(&imported.document, warnings.len(), &args.output)
                );
                let written = model_tool::load_model_text(&args.output.display().to_string(), text);
                if written.model.is_none() {
                    eprintln!("{}", not_valid(&written));
                }
            }
            code
        }
        Err(diags) => {
            for d in diags.into_sorted() {
                eprintln!("{}", source.locate(&d));
            }
            ExitCode::from(1)
        }
    }
}

/// One line: what was imported, and how many warnings.
fn summary(d: &model_tool::format::Document, warnings: usize, output: &std::path::Path) -> String {
    let muscles = d.muscles.as_ref().map_or(0, |m| m.muscles.len());
    format!(
        "imported into {}: {} bodies, {} joints, {} coordinates, {} muscles; {warnings} warning{} (each above, with its place in the .osim file)",
        output.display(),
        d.bodies.len(),
        d.joints.len(),
        d.coordinates.len(),
        muscles,
        if warnings == 1 { "" } else { "s" }
    )
}

/// When the written model does not validate: the first reasons, and what a model needs that
/// OpenSim files do not have.
fn not_valid(written: &model_tool::load::Loaded) -> String {
    let errors: Vec<String> = written
        .located()
        .into_iter()
        .filter(|l| l.severity == model_tool::diagnostic::Severity::Error)
        .map(|l| format!("  {l}"))
        .collect();
    let shown = errors.len().min(5);
    format!(
        "the written model does not validate yet ({} error{}; `model-tool validate` lists them all):\n{}\nFix those in the written file; to simulate or fit it, it also needs what OpenSim files have no counterpart for: a <Constraints> section for a scapulothoracic contact and <Protocols> for the exercises (docs/format.md, \"<Protocol name effort>\", shows how to write one).",
        errors.len(),
        if errors.len() == 1 { "" } else { "s" },
        errors[..shown].join("\n")
    )
}
