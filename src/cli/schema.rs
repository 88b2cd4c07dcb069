use super::EXIT_USAGE;
use model_tool::format::json_schema;
use model_tool::output::write_atomic;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Write the schema here (atomically) instead of printing it.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

pub fn run(args: Args) -> ExitCode {
    let schema = json_schema();
    match args.output {
        None => {
            print!("{schema}");
            ExitCode::SUCCESS
        }
        Some(path) => match write_atomic(&path, schema.as_bytes()) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("{}: error: cannot write: {e}", path.display());
                ExitCode::from(EXIT_USAGE)
            }
        },
    }
}
