use super::EXIT_USAGE;
use model_tool::fit::rescale::Start;
use model_tool::fit::selection::select;
use model_tool::fit::{Options, Progress, write_back};
use model_tool::format::reference_lengths::{ReferenceLength, read_reference_lengths};
use model_tool::model::MuscleParameter;
use model_tool::output::Outputs;
use model_tool::report::directory::{fit_files, static_fit_files};
use model_tool::report::fit::{to_json_value, to_tables};
use model_tool::report::provenance::Provenance;
use model_tool::report::simulation::pretty;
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
    /// Whole searches: the first from the start values (the model's, or the rescaled start), the
    /// others (in parallel) from draws
    /// with every parameter moved by up to ±30 %; the best is kept, and the spread of those
    /// within 1 % of its cost says which parameters the measurements determine.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..))]
    starts: u16,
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
    /// models (index.html with SVG figures, determination.svg the parameters over the starts)
    /// into this directory (created if missing).
    #[arg(long)]
    report: Option<PathBuf>,
    /// The exercise method (docs/method.md §6, §8) for this run, overriding the protocols'
    /// `method` attribute (which must then be one for all the targets).
    #[arg(long, value_enum)]
    method: Option<super::simulate::Method>,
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
    .map(|(r, _)| r)
}

fn default_output(model: &Path) -> PathBuf {
    let stem = model
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".into());
    model.with_file_name(format!("{stem}.fitted.xml"))
}

pub fn run(args: Args) -> ExitCode {
    let out = if args.in_place {
        args.model.clone()
    } else {
        args.output
            .clone()
            .unwrap_or_else(|| default_output(&args.model))
    };
    // Every output checked before the work: none is an input (but --in-place's model), each
    // can be written.
    let mut inputs = vec![args.model.as_path(), args.targets.as_path()];
    inputs.extend(args.rescale.as_deref());
    let mut outputs = Outputs::new(&inputs);
    if args.in_place {
        outputs = outputs.replacing(&args.model);
    }
    let outputs = match super::checked(outputs, &[&out], args.report.as_deref().as_slice()) {
        Ok(o) => o,
        Err(code) => return code,
    };
    let (model, _, source) = match super::load(&args.model) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let read = match super::simulate::targets(&model, &args.targets) {
        Ok(t) => t,
        Err(code) => return code,
    };
    let targets = &read.targets;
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
        starts: usize::from(args.starts),
        seed: args.seed,
        parameters,
        start,
        ..Options::default()
    };
    options.solver.max_iterations = args.max_iterations;
    let method = match super::simulate::method_of(&model, targets, args.method) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{}: error: {e}", args.targets.display());
            return ExitCode::from(1);
        }
    };
    let is_static = method == model_tool::format::document::Method::Static;
    if is_static && args.rescale.is_some() {
        eprintln!(
            "error: --rescale is not available with the static method (its reference lengths are taken at the thesis method's maximal-force postures); fit without it"
        );
        return ExitCode::from(EXIT_USAGE);
    }
    let bar = progress_bar(options.restarts + 1, options.starts);
    let report_progress = |p: Progress| {
        if let Some(bar) = &bar {
            if p.starts > 1 {
                bar.set_length(p.starts as u64);
                bar.set_position(p.starts_done as u64);
                bar.set_message(format!("best Σ|error| {:.1} %", p.best_total_abs_error_pct));
                return;
            }
            bar.set_length(p.runs as u64);
            bar.set_position(p.run as u64 + 1);
            bar.set_message(format!(
                "{}best Σ|error| {:.1} %",
                if p.polishing { "polish, " } else { "" },
                p.best_total_abs_error_pct
            ));
        }
    };
    if is_static {
        let result = model_tool::fit::fit_static(
            &model,
            targets,
            &fitted,
            args.gravity,
            &options,
            &report_progress,
        );
        let (fit, provenance) = match finished(result, &bar, &read, &args, &inputs, "static") {
            Ok(f) => f,
            Err(code) => return code,
        };
        let report = match args.format {
            Format::Table => model_tool::report::static_fit::to_tables(&model, &fit),
            Format::Json => {
                let mut json = model_tool::report::static_fit::to_json_value(&model, &fit);
                provenance.add_to(&mut json);
                pretty(&json)
            }
        };
        let error = fit.fitted.total_abs_error_pct();
        let stage_report = |outputs: &mut Outputs| {
            let Some(dir) = &args.report else {
                return Ok(());
            };
            let files = static_fit_files(&model, &fit, Some(&provenance));
            outputs.stage_directory(dir, &files).map_err(|e| {
                eprintln!("error: {e}");
                ExitCode::from(EXIT_USAGE)
            })
        };
        return finish(
            &args,
            &out,
            outputs,
            &source.text,
            &fit,
            error,
            report,
            stage_report,
        );
    }
    let result = model_tool::fit::fit(
        &model,
        targets,
        &fitted,
        args.gravity,
        &options,
        &report_progress,
    );
    let (fit, provenance) = match finished(result, &bar, &read, &args, &inputs, "thesis") {
        Ok(f) => f,
        Err(code) => return code,
    };
    let tables = to_tables(&model, &fit);
    let mut json = to_json_value(&model, &fit);
    provenance.add_to(&mut json);
    let json = pretty(&json);
    let report = match args.format {
        Format::Table => tables,
        Format::Json => json,
    };
    let error = fit.fitted.total_abs_error_pct();
    let stage_report = |outputs: &mut Outputs| {
        let Some(dir) = &args.report else {
            return Ok(());
        };
        let files = fit_files(&model, &fit, Some(&provenance)).map_err(|e| {
            eprintln!("error: {e}");
            ExitCode::from(1)
        })?;
        outputs.stage_directory(dir, &files).map_err(|e| {
            eprintln!("error: {e}");
            ExitCode::from(EXIT_USAGE)
        })
    };
    finish(
        &args,
        &out,
        outputs,
        &source.text,
        &fit,
        error,
        report,
        stage_report,
    )
}

/// A fit's result with its provenance, the progress bar cleared; a failure reported at the
/// targets' rows.
fn finished<S>(
    result: Result<model_tool::fit::Fit<S>, model_tool::simulation::SimulationError>,
    bar: &Option<indicatif::ProgressBar>,
    read: &super::simulate::Targets,
    args: &Args,
    inputs: &[&Path],
    method: &str,
) -> Result<(model_tool::fit::Fit<S>, Provenance), ExitCode> {
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let fit = result.map_err(|e| {
        read.report(&args.model, &e);
        ExitCode::from(1)
    })?;
    let options =
        model_tool::report::provenance::fit_options(&fit, &read.targets, args.gravity, method);
    let provenance = super::provenance(options, inputs)?;
    Ok((fit, provenance))
}

/// The end of every fit: an unconverged one says so (and without --allow-unconverged prints
/// its best point and writes nothing); the fitted model is staged, then what `stage_more`
/// stages, all committed together, and the report printed.
#[allow(clippy::too_many_arguments)]
fn finish<S>(
    args: &Args,
    out: &Path,
    mut outputs: Outputs,
    text: &str,
    fit: &model_tool::fit::Fit<S>,
    error: f64,
    report: String,
    stage_more: impl FnOnce(&mut Outputs) -> Result<(), ExitCode>,
) -> ExitCode {
    if !fit.outcome.converged {
        eprintln!("{}", unconverged(fit, error, args.allow_unconverged));
        if !args.allow_unconverged {
            print!("{report}");
            return ExitCode::from(EXIT_UNCONVERGED);
        }
    }
    let text = match write_back(text, fit) {
        Ok(t) => t,
        Err(e) => {
            eprintln!(
                "{}: error: cannot write the fitted values back: {e}",
                args.model.display()
            );
            return ExitCode::from(1);
        }
    };
    if let Err(e) = outputs.stage_file(out, text.as_bytes()) {
        eprintln!("error: {e}");
        return ExitCode::from(EXIT_USAGE);
    }
    if let Err(code) = stage_more(&mut outputs) {
        return code;
    }
    let code = super::commit(outputs, true);
    if code == ExitCode::SUCCESS {
        print!("{report}");
    }
    code
}

/// Exit code of a fit that did not converge (its best point printed, nothing written).
pub const EXIT_UNCONVERGED: u8 = 3;

/// What an unconverged fit did, phase by phase, and what to try.
fn unconverged<S>(fit: &model_tool::fit::Fit<S>, error: f64, written: bool) -> String {
    let p = fit.phases();
    let polish = if p.polish_runs == 0 {
        "no polish".to_string()
    } else {
        format!(
            "the polish {} iterations in {} runs (its budget is {})",
            p.polish_iterations, p.polish_runs, p.polish_budget
        )
    };
    format!(
        "{}: the fit did not converge: the first run took {} iterations, {} restarts {}, {polish}; the best point found (Σ|error| {:.1} %) is printed{}. Try a larger --max-iterations (each run's limit, now {}; the polish gets {}×) or more --restarts (now {}){}",
        if written { "warning" } else { "error" },
        p.first_run_iterations,
        p.restarts,
        p.restart_iterations,
        error,
        if written {
            " and written (--allow-unconverged)"
        } else {
            ", and no model is written"
        },
        fit.options.solver.max_iterations,
        model_tool::fit::POLISH_BUDGET,
        fit.options.restarts,
        if written {
            ""
        } else {
            "; --allow-unconverged writes the best point"
        }
    )
}

/// A bar on stderr counting the solver runs (with several starts, the starts finished), when
/// stderr is a terminal.
fn progress_bar(runs: usize, starts: usize) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let (length, template) = if starts > 1 {
        (
            starts,
            "fit {bar:30} starts done {pos}/{len} {msg} [{elapsed}, ETA {eta}]",
        )
    } else {
        (runs, "fit {bar:30} run {pos}/{len} {msg} [{elapsed}]")
    };
    let bar = indicatif::ProgressBar::new(length as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template(template) {
        bar.set_style(style);
    }
    Some(bar)
}
