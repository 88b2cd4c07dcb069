//! Subcommands. Exit codes: 0 success, 1 the input is invalid or the job failed, 2 usage or I/O.

mod schema;
mod validate;

use clap::{Parser, Subcommand, ValueEnum};
use std::process::ExitCode;

/// Musculoskeletal models of the human shoulder girdle: validate, inspect, simulate, fit, export.
#[derive(Parser, Debug)]
#[command(name = "model-tool", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Check model files; report every problem as FILE:LINE:COL.
    Validate(validate::Args),
    /// Print the JSON Schema of the model format.
    Schema(schema::Args),
}

/// Output format of commands that print results.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TextOrJson {
    Text,
    Json,
}

pub fn run(cli: Cli) -> ExitCode {
    match cli.command {
        Command::Validate(a) => validate::run(a),
        Command::Schema(a) => schema::run(a),
    }
}

/// Exit code for usage and I/O problems.
pub const EXIT_USAGE: u8 = 2;
