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

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    Thesis,
    Static,
}

impl Method {
    pub fn of(m: model_tool::format::document::Method) -> Self {
        match m {
            model_tool::format::document::Method::Thesis => Method::Thesis,
            model_tool::format::document::Method::Static => Method::Static,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Method::Thesis => "thesis",
            Method::Static => "static",
        }
    }
}

/// The method of a run: `chosen`, else the targets' protocols' one; an error naming the
/// protocols when they differ.
pub fn method_of(
    model: &model_tool::model::Model,
    targets: &[model_tool::format::targets::Target],
    chosen: Option<Method>,
) -> Result<Method, String> {
    if let Some(m) = chosen {
        return Ok(m);
    }
    let mut methods: Vec<(Method, &str)> = Vec::new();
    for t in targets {
        if let Some(p) = model.protocols.iter().find(|p| p.name == t.protocol) {
            let m = Method::of(p.method);
            if !methods.iter().any(|(x, _)| *x == m) {
                methods.push((m, &p.name));
            }
        }
    }
    match methods.as_slice() {
        [] => Ok(Method::Thesis),
        [(m, _)] => Ok(*m),
        many => Err(format!(
            "the targets' protocols use different methods ({}); choose one for the run with --method",
            many.iter()
                .map(|(m, p)| format!("'{p}' {}", m.name()))
                .collect::<Vec<_>>()
                .join(", ")
        )),
    }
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
            SimulationError::DefaultPose(_) => None,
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
    if method == Method::Static {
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
            let options = serde_json::json!({ "gravity": args.gravity, "method": "thesis" });
            match super::provenance(options, &[&args.model, &args.targets]) {
                Ok(p) => {
                    let mut json = to_json_value(&model, &simulation);
                    p.add_to(&mut json);
                    pretty(&json)
                }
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
            let options = serde_json::json!({ "gravity": args.gravity, "method": "static" });
            match super::provenance(options, &[&args.model, &args.targets]) {
                Ok(p) => {
                    let mut json = statics::to_json_value(model, &simulation);
                    p.add_to(&mut json);
                    pretty(&json)
                }
                Err(code) => return code,
            }
        }
        Format::Csv => statics::to_csv(model, &simulation),
        Format::Poses => statics::to_poses_csv(model, &simulation),
    };
    super::emit(outputs, args.output.as_deref(), &text)
}
