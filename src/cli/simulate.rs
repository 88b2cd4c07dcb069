use model_tool::format::targets::read_targets;
use model_tool::report::simulation::{pretty, to_csv, to_json_value, to_poses_csv, to_tables};
use model_tool::simulation::{Simulation, SimulationError};
use model_tool::static_simulation::StaticSimulation;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Table,
    Json,
    Csv,
    Poses,
}

/// `--method`: the format's methods, as a command-line value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    Thesis,
    Static,
}

impl From<Method> for model_tool::format::document::Method {
    fn from(m: Method) -> Self {
        match m {
            Method::Thesis => Self::Thesis,
            Method::Static => Self::Static,
        }
    }
}

/// The method of a run: `chosen`, else the targets' protocols' one; an error naming the
/// protocols, and the option that settles it, when they differ.
pub fn method_of(
    model: &model_tool::model::Model,
    targets: &[model_tool::format::targets::Target],
    chosen: Option<Method>,
) -> Result<model_tool::format::document::Method, String> {
    model_tool::simulation::method_of(model, targets, chosen.map(Into::into))
        .map_err(|e| format!("{e}; choose one for the run with --method"))
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The model file.
    model: PathBuf,
    /// The measured exercises: exercise,protocol,force_n,elevation_rad,protraction_rad[,weight].
    targets: PathBuf,
    /// `table`: the thesis's tables for this model; `json`: everything, for scripts; `csv`: one
    /// row per exercise; `poses`: the maximal-force postures as a pose file for `inspect --poses`.
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
    /// Include gravity (the load cell is otherwise taken as tared with the arm relaxed).
    #[arg(long)]
    gravity: bool,
    /// How the maximal force is found, for every exercise of this run: `thesis` (constrained
    /// accelerations) or `static` (static equilibrium, the thorax only pushing). Without it,
    /// each protocol's `method`, which must then be one for all the targets.
    #[arg(long, value_enum)]
    method: Option<Method>,
    /// Write here (atomically) instead of standard output.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

/// A targets file read for a model: the targets and the file, to place messages at its rows.
pub struct Targets {
    pub targets: Vec<model_tool::format::targets::Target>,
    pub source: model_tool::diagnostic::SourceFile,
}

impl Targets {
    /// Prints `e`, a simulation's failure: at the targets row of the exercise it is about, else
    /// against the model file.
    pub fn report(&self, model: &std::path::Path, e: &SimulationError) {
        let row = match e {
            SimulationError::Exercise(x) => {
                self.targets.iter().find(|t| t.exercise == x.exercise())
            }
            SimulationError::DefaultPose(_) | SimulationError::Interrupted => None,
        };
        match row {
            Some(t) => {
                let at = model_tool::diagnostic::Diagnostic::error(
                    model_tool::diagnostic::Span::at(t.at),
                    format!("{e} (model {})", model.display()),
                );
                eprintln!("{}", self.source.locate(&at));
            }
            None => eprintln!("{}: error: {e}", model.display()),
        }
    }
}

/// Reads a targets file for `model`, printing its diagnostics; the exit code on failure.
pub fn targets(
    model: &model_tool::model::Model,
    path: &std::path::Path,
) -> Result<Targets, ExitCode> {
    let protocols: Vec<&str> = model.protocols.iter().map(|p| p.name.as_str()).collect();
    super::read_table_file(path, |source, diags| {
        read_targets(source, &protocols, diags)
    })
    .map(|(targets, source)| Targets { targets, source })
}

pub fn run(args: Args) -> ExitCode {
    let outputs = match super::outputs(
        &[&args.model, &args.targets],
        args.output.as_deref().as_slice(),
        &[],
    ) {
        Ok(o) => o,
        Err(code) => return code,
    };
    let (model, _, _) = match super::load(&args.model) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let targets = match targets(&model, &args.targets) {
        Ok(t) => t,
        Err(code) => return code,
    };
    let method = match method_of(&model, &targets.targets, args.method) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{}: error: {e}", args.model.display());
            return ExitCode::from(1);
        }
    };
    if method == model_tool::format::document::Method::Static {
        return run_static(args, outputs, &model, &targets);
    }
    let simulation = match Simulation::run(&model, &targets.targets, args.gravity) {
        Ok(s) => s,
        Err(e) => {
            targets.report(&args.model, &e);
            return ExitCode::from(1);
        }
    };
    let text = match args.format {
        Format::Table => to_tables(&model, &simulation),
        Format::Json => {
            match json_with_provenance(to_json_value(&model, &simulation), &args, "thesis") {
                Ok(text) => text,
                Err(code) => return code,
            }
        }
        Format::Csv => to_csv(&model, &simulation),
        Format::Poses => to_poses_csv(&model, &simulation),
    };
    super::emit(outputs, args.output.as_deref(), &text)
}

/// `simulate` by the static method.
fn run_static(
    args: Args,
    outputs: super::Outputs,
    model: &model_tool::model::Model,
    targets: &Targets,
) -> ExitCode {
    use model_tool::report::statics;
    let simulation = match StaticSimulation::run(model, &targets.targets, args.gravity) {
        Ok(s) => s,
        Err(e) => {
            targets.report(&args.model, &e);
            return ExitCode::from(1);
        }
    };
    let text = match args.format {
        Format::Table => statics::to_tables(model, &simulation),
        Format::Json => {
            match json_with_provenance(statics::to_json_value(model, &simulation), &args, "static")
            {
                Ok(text) => text,
                Err(code) => return code,
            }
        }
        Format::Csv => statics::to_csv(model, &simulation),
        Format::Poses => statics::to_poses_csv(model, &simulation),
    };
    super::emit(outputs, args.output.as_deref(), &text)
}

/// `json` with the run's provenance (its options: gravity and `method`), pretty-printed.
fn json_with_provenance(
    mut json: serde_json::Value,
    args: &Args,
    method: &str,
) -> Result<String, ExitCode> {
    let options = serde_json::json!({ "gravity": args.gravity, "method": method });
    let p = super::provenance(options, &[&args.model, &args.targets])?;
    p.add_to(&mut json);
    Ok(pretty(&json))
}
