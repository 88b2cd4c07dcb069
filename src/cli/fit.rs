use super::EXIT_USAGE;
use model_tool::fit::objective::Kind;
use model_tool::fit::rescale::Start;
use model_tool::fit::selection::select;
use model_tool::fit::{Options, Progress};
use model_tool::format::patch::{MuscleParameter, ParameterChange, patch_muscle_parameters};
use model_tool::format::reference_lengths::{ReferenceLength, read_reference_lengths};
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
    /// The parameters fitted, of every muscle: `lom` (optimal fibre length), `lst` (tendon
    /// slack length), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "lom,lst")]
    params: Vec<Param>,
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

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Param {
    Lom,
    Lst,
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
    let mut parameters: Vec<Kind> = Vec::new();
    for p in &args.params {
        let kind = match p {
            Param::Lom => Kind::OptimalFiberLength,
            Param::Lst => Kind::TendonSlackLength,
        };
        if !parameters.contains(&kind) {
            parameters.push(kind);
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
    let tables = to_tables(&model, &fit);
    let json = to_json(&model, &fit);
    if let Some(dir) = &args.report
        && let Err(code) = write_report(dir, &model, &fit, &tables, &json)
    {
        return code;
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

/// The run's files in `dir`, each written atomically.
fn write_report(
    dir: &Path,
    initial: &model_tool::model::Model,
    fit: &model_tool::fit::Fit,
    tables: &str,
    json: &str,
) -> Result<(), ExitCode> {
    use model_tool::report::html::{Scenario, report};
    if let Err(e) = std::fs::create_dir_all(dir) {
        eprintln!(
            "{}: error: cannot create the report directory: {e}",
            dir.display()
        );
        return Err(ExitCode::from(EXIT_USAGE));
    }
    // The HTML report of the run (docs/report.md): the initial model, the rescaled start when
    // the fit took one, and the fitted model.
    let mut scenarios = vec![Scenario {
        name: "initial",
        model: initial,
        simulation: &fit.initial,
    }];
    if let Some(r) = &fit.rescaling {
        scenarios.push(Scenario {
            name: "rescaled_start",
            model: &r.model,
            simulation: &r.simulation,
        });
    }
    scenarios.push(Scenario {
        name: "fitted",
        model: &fit.model,
        simulation: &fit.fitted,
    });
    let html = match report(&scenarios) {
        Ok((files, _)) => files,
        Err(e) => {
            eprintln!("error: cannot draw the report's figures: {e}");
            return Err(ExitCode::from(1));
        }
    };
    let mut files = vec![
        ("fit.txt".to_string(), tables.to_string()),
        ("fit.json".to_string(), json.to_string()),
        (
            "exercises.csv".to_string(),
            model_tool::report::simulation::to_csv(&fit.model, &fit.fitted),
        ),
        (
            "poses.csv".to_string(),
            model_tool::report::simulation::to_poses_csv(&fit.model, &fit.fitted),
        ),
    ];
    // The figures, then index.html last, so an index never points at a missing file.
    files.extend(html.iter().skip(1).cloned());
    files.extend(html.into_iter().take(1));
    for (name, text) in files {
        let path = dir.join(&name);
        if let Err(e) = model_tool::output::write_atomic(&path, text.as_bytes()) {
            eprintln!("{}: error: cannot write: {e}", path.display());
            return Err(ExitCode::from(EXIT_USAGE));
        }
    }
    Ok(())
}
