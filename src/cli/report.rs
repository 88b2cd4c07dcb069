use super::EXIT_USAGE;
use model_tool::report::directory::html_files;
use model_tool::report::html::Scenario;
use model_tool::report::static_html::{self, StaticScenario};
use model_tool::simulation::Simulation;
use model_tool::static_simulation::StaticSimulation;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The model file.
    model: PathBuf,
    /// The measured exercises (as for `simulate`).
    targets: PathBuf,
    /// The directory to write `index.html` and the SVG figures into (created if missing).
    #[arg(short, long)]
    output: PathBuf,
    /// A fitted model (e.g. from `fit`), reported beside MODEL.
    #[arg(long)]
    fitted: Option<PathBuf>,
    /// Include gravity (as for `simulate`).
    #[arg(long)]
    gravity: bool,
    /// The exercise method for this run (as for `simulate`): `static` writes the static
    /// method's `index.html` (activations as a heat map, contact forces).
    #[arg(long, value_enum)]
    method: Option<super::simulate::Method>,
}

pub fn run(args: Args) -> ExitCode {
    let mut inputs = vec![args.model.as_path(), args.targets.as_path()];
    inputs.extend(args.fitted.as_deref());
    let mut outputs = match super::outputs(&inputs, &[], &[&args.output]) {
        Ok(o) => o,
        Err(code) => return code,
    };
    let mut models = vec![("initial", args.model.clone())];
    if let Some(f) = &args.fitted {
        models.push(("fitted", f.clone()));
    }
    let mut loaded = Vec::new();
    let mut statics = Vec::new();
    for (name, path) in &models {
        let (model, _, _) = match super::load(path) {
            Ok(m) => m,
            Err(code) => return code,
        };
        let targets = match super::simulate::targets(&model, &args.targets) {
            Ok(t) => t,
            Err(code) => return code,
        };
        let method = match super::simulate::method_of(&model, &targets.targets, args.method) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("{}: error: {e}", args.targets.display());
                return ExitCode::from(1);
            }
        };
        if method == model_tool::format::document::Method::Static {
            match StaticSimulation::run(&model, &targets.targets, args.gravity) {
                Ok(s) => statics.push((*name, model, s)),
                Err(e) => {
                    targets.report(path, &e);
                    return ExitCode::from(1);
                }
            }
            continue;
        }
        let simulation = match Simulation::run(&model, &targets.targets, args.gravity) {
            Ok(s) => s,
            Err(e) => {
                targets.report(path, &e);
                return ExitCode::from(1);
            }
        };
        loaded.push((*name, model, simulation));
    }
    if !statics.is_empty() && !loaded.is_empty() {
        eprintln!(
            "error: the models' protocols use different methods; choose one for the run with --method"
        );
        return ExitCode::from(1);
    }
    // The thesis method's provenance stays as it was (its reports unchanged).
    let options = if statics.is_empty() {
        serde_json::json!({ "gravity": args.gravity })
    } else {
        serde_json::json!({ "gravity": args.gravity, "method": "static" })
    };
    let provenance = match super::provenance(options, &inputs) {
        Ok(p) => p,
        Err(code) => return code,
    };
    if !statics.is_empty() {
        let scenarios: Vec<StaticScenario> = statics
            .iter()
            .map(|(name, model, simulation)| StaticScenario {
                name,
                model,
                simulation,
            })
            .collect();
        let files = vec![(
            "index.html".to_string(),
            static_html::index(&scenarios, Some(&provenance), ""),
        )];
        if let Err(e) = outputs.stage_directory(&args.output, &files) {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_USAGE);
        }
        return super::commit(outputs, true);
    }
    let scenarios: Vec<Scenario> = loaded
        .iter()
        .map(|(name, model, simulation)| Scenario {
            name,
            model,
            simulation,
        })
        .collect();
    let files = match html_files(&scenarios, Some(&provenance), "") {
        Ok(files) => files,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    if let Err(e) = outputs.stage_directory(&args.output, &files) {
        eprintln!("error: {e}");
        return ExitCode::from(EXIT_USAGE);
    }
    super::commit(outputs, true)
}
