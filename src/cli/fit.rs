use super::EXIT_USAGE;
use model_tool::fit::bounded_lm::Settings;
use model_tool::fit::objective::Kind;
use model_tool::fit::selection::select;
use model_tool::format::patch::{MuscleParameter, ParameterChange, patch_muscle_parameters};
use model_tool::report::fit::{to_json, to_tables};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Table,
    Json,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The model file.
    model: PathBuf,
    /// The measured exercises: exercise,protocol,force_n,elevation_rad,protraction_rad[,weight].
    targets: PathBuf,
    /// Write the fitted model here (atomically); default `<model stem>.fitted.xml` beside the
    /// model.
    #[arg(short, long, conflicts_with = "in_place")]
    output: Option<PathBuf>,
    /// Overwrite the model file with the fitted one (atomically).
    #[arg(long)]
    in_place: bool,
    /// The exercises that enter the objective: names and globs, comma-separated (`elev_*,dep_*`).
    /// All are still simulated and reported.
    #[arg(long)]
    exercises: Option<String>,
    /// `table`: the thesis's Tables 5–8 and 10 for the run, then the fitted model's tables;
    /// `json`: everything, for scripts.
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
    /// Include gravity (the load cell is otherwise taken as tared with the arm relaxed).
    #[arg(long)]
    gravity: bool,
    /// Write the model even when the solver did not converge.
    #[arg(long)]
    allow_unconverged: bool,
}

fn default_output(model: &Path) -> PathBuf {
    let stem = model
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".into());
    model.with_file_name(format!("{stem}.fitted.xml"))
}

pub fn run(args: Args) -> ExitCode {
    let (model, _, source) = match super::load(&args.model) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let targets = match super::simulate::targets(&model, &args.targets) {
        Ok(t) => t,
        Err(code) => return code,
    };
    let names: Vec<&str> = targets.iter().map(|t| t.exercise.as_str()).collect();
    let fitted = match &args.exercises {
        None => (0..targets.len()).collect(),
        Some(list) => match select(list, &names) {
            Ok(f) => f,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(EXIT_USAGE);
            }
        },
    };
    if fitted.is_empty() {
        eprintln!(
            "{}: error: the targets list no exercise",
            args.targets.display()
        );
        return ExitCode::from(1);
    }
    let fit =
        match model_tool::fit::fit(&model, &targets, &fitted, args.gravity, Settings::default()) {
            Ok(f) => f,
            Err(e) => {
                eprintln!("{}: error: {e}", args.model.display());
                return ExitCode::from(1);
            }
        };
    if !fit.outcome.converged && !args.allow_unconverged {
        eprintln!(
            "{}: error: the fit did not converge in {} iterations (Σ|error| {:.1} %); nothing written (--allow-unconverged writes it anyway)",
            args.model.display(),
            fit.outcome.iterations,
            fit.fitted.total_abs_error_pct()
        );
        return ExitCode::from(1);
    }
    let changes: Vec<ParameterChange> = fit
        .variables
        .iter()
        .zip(&fit.outcome.x)
        .map(|(v, &x)| ParameterChange {
            muscle: model.muscles[v.muscle].name.clone(),
            parameter: match v.kind {
                Kind::OptimalFiberLength => MuscleParameter::OptimalFiberLength,
                Kind::TendonSlackLength => MuscleParameter::TendonSlackLength,
            },
            value: x,
        })
        .collect();
    let text = match patch_muscle_parameters(&source.text, &changes) {
        Ok(t) => t,
        Err(e) => {
            eprintln!(
                "{}: error: cannot write the fitted values back: {e}",
                args.model.display()
            );
            return ExitCode::from(1);
        }
    };
    let out = if args.in_place {
        args.model.clone()
    } else {
        args.output
            .clone()
            .unwrap_or_else(|| default_output(&args.model))
    };
    if let Err(e) = model_tool::output::write_atomic(&out, text.as_bytes()) {
        eprintln!("{}: error: cannot write: {e}", out.display());
        return ExitCode::from(EXIT_USAGE);
    }
    let report = match args.format {
        Format::Table => to_tables(&model, &fit),
        Format::Json => to_json(&model, &fit),
    };
    super::emit(None, &report)
}
