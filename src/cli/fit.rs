use super::EXIT_USAGE;
use model_tool::fit::rescale::Start;
use model_tool::fit::selection::select;
use model_tool::fit::{Options, Progress, write_back};
use model_tool::format::reference_lengths::{ReferenceLength, read_reference_lengths};
use model_tool::model::MuscleParameter;
use model_tool::report::directory::fit_files;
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
    /// `table`: the thesis's Tables 5–10 for the run, then the fitted model's tables;
    /// `json`: everything, for scripts.
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
    /// Include gravity (the load cell is otherwise taken as tared with the arm relaxed).
    #[arg(long)]
    gravity: bool,
    /// Write the model even when the solver did not converge.
    #[arg(long)]
    allow_unconverged: bool,
    /// The parameters fitted, of every muscle: `lom` (optimal fibre length), `lst` (tendon
    /// slack length), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "lom,lst")]
    params: Vec<MuscleParameter>,
    /// Solver runs after the first, each from the best point so far with every parameter
    /// kicked by up to ±15 %.
    #[arg(long, default_value_t = Options::default().restarts)]
    restarts: usize,
    /// Seed of the kicks: the same seed gives the same fit, byte for byte.
    #[arg(long, default_value_t = Options::default().seed)]
    seed: u64,
    /// The most iterations of one solver run.
    #[arg(long, default_value_t = Options::default().solver.max_iterations)]
    max_iterations: usize,
    /// Start from the model's Lom and Lst rescaled per muscle by the mean ratio of its
    /// musculotendon lengths to those in this file (muscle,exercise,musculotendon_length_m; the
    /// thesis's are models/reference/white_thesis_musculotendon_lengths.csv), at the initial
    /// maximal-force postures; the volume is kept. Both starts are reported.
    #[arg(long, value_name = "LENGTHS.csv")]
    rescale: Option<PathBuf>,
    /// Also write the run's tables (fit.txt), JSON (fit.json), the fitted model's exercises
    /// (exercises.csv) and postures (poses.csv), and the HTML report of the initial and fitted
    /// models (index.html with SVG figures) into this directory (created if missing).
    #[arg(long)]
    report: Option<PathBuf>,
}

/// The reference lengths file, its problems printed.
fn reference_lengths(
    model: &model_tool::model::Model,
    exercises: &[&str],
    path: &Path,
) -> Result<Vec<ReferenceLength>, ExitCode> {
    let muscles: Vec<&str> = model.muscles.iter().map(|m| m.name.as_str()).collect();
    super::read_table_file(path, |source, diags| {
        read_reference_lengths(source, &muscles, exercises, diags)
    })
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
    let mut parameters: Vec<MuscleParameter> = Vec::new();
    for &p in &args.params {
        if !parameters.contains(&p) {
            parameters.push(p);
        }
    }
    let start = match &args.rescale {
        None => Start::Model,
        Some(path) => match reference_lengths(&model, &names, path) {
            Ok(r) => Start::Rescaled(r),
            Err(code) => return code,
        },
    };
    let mut options = Options {
        restarts: args.restarts,
        seed: args.seed,
        parameters,
        start,
        ..Options::default()
    };
    options.solver.max_iterations = args.max_iterations;
    let bar = progress_bar(options.restarts + 1);
    let mut report_progress = |p: Progress| {
        if let Some(bar) = &bar {
            bar.set_position(p.run as u64);
            bar.set_message(format!("best cost {:.5}", p.best_cost));
        }
    };
    let result = model_tool::fit::fit(
        &model,
        &targets,
        &fitted,
        args.gravity,
        &options,
        &mut report_progress,
    );
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    let fit = match result {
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
    let text = match write_back(&source.text, &fit) {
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
    let tables = to_tables(&model, &fit);
    let json = to_json(&model, &fit);
    if let Some(dir) = &args.report {
        let files = match fit_files(&model, &fit) {
            Ok(f) => f,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        };
        if let Err(e) = model_tool::output::write_files(dir, &files) {
            eprintln!("{}: error: cannot write the report: {e}", dir.display());
            return ExitCode::from(EXIT_USAGE);
        }
    }
    let report = match args.format {
        Format::Table => tables,
        Format::Json => json,
    };
    super::emit(None, &report)
}

/// A bar on stderr counting the solver runs, when stderr is a terminal.
fn progress_bar(runs: usize) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(runs as u64);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("fit {bar:30} run {pos}/{len} {msg} [{elapsed}]")
    {
        bar.set_style(style);
    }
    Some(bar)
}
