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
            for d in imported.diagnostics.into_sorted() {
                eprintln!("{}", source.locate(&d));
            }
            super::emit(
                outputs,
                Some(&args.output),
                &write_document(&imported.document),
            )
        }
        Err(diags) => {
            for d in diags.into_sorted() {
                eprintln!("{}", source.locate(&d));
            }
            ExitCode::from(1)
        }
    }
}
