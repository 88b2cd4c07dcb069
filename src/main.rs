//! The `model-tool` command line: parse arguments, call the library, print. No mechanics here.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    cli::run(args)
}
