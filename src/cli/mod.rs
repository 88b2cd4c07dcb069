//! Subcommands. Exit codes: 0 success, 1 the input is invalid or the job failed, 2 usage or I/O,
//! 3 a fit that did not converge (its best point printed, no model written).

mod export;
mod export_params;
mod fit;
mod fit_batch;
mod import;
mod inspect;
mod report;
mod schema;
mod simulate;
mod validate;

use clap::{Parser, Subcommand, ValueEnum};
use model_tool::output::Outputs;
use model_tool::report::provenance::Provenance;
use std::path::Path;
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
    /// Muscle lengths and moment arms per pose.
    Inspect(inspect::Args),
    /// Read an OpenSim .osim model into the model-tool format (every part it cannot express is a warning).
    Import(import::Args),
    /// Simulate the target exercises: maximal-force postures, activations, forces.
    Simulate(simulate::Args),
    /// Fit every muscle's Lom and Lst to the measured strengths; write the model back with only
    /// those numbers changed.
    Fit(fit::Args),
    /// Fit many models, one per row of a jobs table, in parallel; write each job's fitted model
    /// and JSON in its own folder and a summary.csv.
    FitBatch(fit_batch::Args),
    /// Write the model for other tools: OpenSim 4.6 .osim, JSON, or a CSV of the muscle
    /// parameters.
    Export(export::Args),
    /// Write the model's Lom, Lst and Fom into the same-named muscles of an existing OpenSim
    /// model, changing nothing else in that file.
    ExportParams(export_params::Args),
    /// Write an HTML report with figures (SVG) and the thesis-format tables.
    Report(report::Args),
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
        Command::Inspect(a) => inspect::run(a),
        Command::Import(a) => import::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Fit(a) => fit::run(a),
        Command::FitBatch(a) => fit_batch::run(a),
        Command::Export(a) => export::run(a),
        Command::ExportParams(a) => export_params::run(a),
        Command::Report(a) => report::run(a),
    }
}

/// Loads and compiles a model, printing every diagnostic on stderr; the exit code on failure.
pub fn load(
    path: &std::path::Path,
) -> Result<
    (
        model_tool::model::Model,
        model_tool::format::Document,
        model_tool::diagnostic::SourceFile,
    ),
    ExitCode,
> {
    let loaded = match model_tool::load_model(path) {
        Ok(l) => l,
        Err(e) => {
            eprintln!("{}: error: {e}", path.display());
            return Err(ExitCode::from(EXIT_USAGE));
        }
    };
    for l in loaded.located() {
        eprintln!("{l}");
    }
    loaded.into_model().map_err(|_| ExitCode::from(1))
}

/// Reads a table file (targets, poses, reference lengths) with `read`, printing its problems
/// at their line and column: exit 2 when the file cannot be read, 1 when it has errors. The
/// file comes back too, to place later messages about its rows.
pub fn read_table_file<T>(
    path: &std::path::Path,
    read: impl FnOnce(
        &model_tool::diagnostic::SourceFile,
        &mut model_tool::diagnostic::Diagnostics,
    ) -> Option<T>,
) -> Result<(T, model_tool::diagnostic::SourceFile), ExitCode> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        eprintln!("{}: error: cannot read: {e}", path.display());
        ExitCode::from(EXIT_USAGE)
    })?;
    let source = model_tool::diagnostic::SourceFile::new(path.display().to_string(), text);
    let mut diags = model_tool::diagnostic::Diagnostics::default();
    let out = read(&source, &mut diags);
    for d in diags.into_sorted() {
        eprintln!("{}", source.locate(&d));
    }
    out.map(|t| (t, source)).ok_or(ExitCode::from(1))
}

/// The outputs of a command that reads `inputs`, with the output files `files` and folders
/// `folders` checked before any work: none may be an input, and each must be writable. A problem
/// is printed and is exit 2.
pub fn outputs(inputs: &[&Path], files: &[&Path], folders: &[&Path]) -> Result<Outputs, ExitCode> {
    checked(Outputs::new(inputs), files, folders)
}

/// `outputs` with the checks made on a given `Outputs` (`fit --in-place`'s).
pub fn checked(outputs: Outputs, files: &[&Path], folders: &[&Path]) -> Result<Outputs, ExitCode> {
    let file_checks = files.iter().map(|f| outputs.check_file(f).map(|_| ()));
    let folder_checks = folders
        .iter()
        .map(|d| outputs.check_directory(d).map(|_| ()));
    for check in file_checks.chain(folder_checks) {
        if let Err(e) = check {
            eprintln!("error: {e}");
            return Err(ExitCode::from(EXIT_USAGE));
        }
    }
    Ok(outputs)
}

/// Commits the staged outputs, printing each path written on stderr when `announce`.
pub fn commit(outputs: Outputs, announce: bool) -> ExitCode {
    match outputs.commit() {
        Ok(written) => {
            if announce {
                for path in written {
                    eprintln!("wrote {}", path.display());
                }
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(EXIT_USAGE)
        }
    }
}

/// Prints `text`, or stages it for `output` and commits.
pub fn emit(mut outputs: Outputs, output: Option<&Path>, text: &str) -> ExitCode {
    match output {
        None => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Some(path) => match outputs.stage_file(path, text.as_bytes()) {
            Ok(()) => commit(outputs, false),
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(EXIT_USAGE)
            }
        },
    }
}

/// The provenance of this run: the command line as given, `options`, the hashes of `inputs`.
pub fn provenance(options: serde_json::Value, inputs: &[&Path]) -> Result<Provenance, ExitCode> {
    Provenance::new(std::env::args().collect(), options, inputs).map_err(|e| {
        eprintln!("error: cannot read an input again to hash it: {e}");
        ExitCode::from(EXIT_USAGE)
    })
}

/// Exit code for usage and I/O problems.
pub const EXIT_USAGE: u8 = 2;
