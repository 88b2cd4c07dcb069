//! The `model-tool` command line: parse arguments, call the library, print. No mechanics here.

mod cli;

use clap::Parser;
use std::process::ExitCode;

/// The exit code of a command stopped by SIGINT or SIGTERM (128 + SIGINT, as shells report).
const EXIT_INTERRUPTED: i32 = 130;

fn main() -> ExitCode {
    // Interrupted, a command leaves its outputs complete or absent: staged ones are removed
    // (after a commit under way, which holds them) and nothing else is touched.
    let _ = ctrlc::set_handler(|| model_tool::output::remove_staged_and_exit(EXIT_INTERRUPTED));
    let args = cli::Cli::parse();
    cli::run(args)
}
