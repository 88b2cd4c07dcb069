use model_tool::format::{json_schema, xml_schema};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Write the schema here (atomically) instead of printing it.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// The XML Schema (XSD 1.0, `schemas/model.xsd`) for XML editors and validators, instead of
    /// the JSON Schema.
    #[arg(long)]
    xsd: bool,
}

pub fn run(args: Args) -> ExitCode {
    match super::outputs(&[], args.output.as_deref().as_slice(), &[]) {
        Ok(outputs) => super::emit(
            outputs,
            args.output.as_deref(),
            &if args.xsd {
                xml_schema()
            } else {
                json_schema()
            },
        ),
        Err(code) => code,
    }
}
