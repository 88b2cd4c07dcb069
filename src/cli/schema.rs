use model_tool::format::json_schema;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Write the schema here (atomically) instead of printing it.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

pub fn run(args: Args) -> ExitCode {
    match super::outputs(&[], args.output.as_deref().as_slice(), &[]) {
        Ok(outputs) => super::emit(outputs, args.output.as_deref(), &json_schema()),
        Err(code) => code,
    }
}
