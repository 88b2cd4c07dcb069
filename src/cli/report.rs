use super::EXIT_USAGE;
use model_tool::report::directory::html_files;
use model_tool::report::html::Scenario;
use model_tool::simulation::Simulation;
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
    for (name, path) in &models {
        let (model, _, _) = match super::load(path) {
            Ok(m) => m,
            Err(code) => return code,
        };
        let targets = match super::simulate::targets(&model, &args.targets) {
            Ok(t) => t,
            Err(code) => return code,
        };
        let simulation = match Simulation::run(&model, &targets.targets, args.gravity) {
            Ok(s) => s,
            Err(e) => {
                targets.report(path, &e);
                return ExitCode::from(1);
            }
        };
        loaded.push((*name, model, simulation));
    }
    let scenarios: Vec<Scenario> = loaded
        .iter()
        .map(|(name, model, simulation)| Scenario {
            name,
            model,
            simulation,
        })
        .collect();
    let provenance =
        match super::provenance(serde_json::json!({ "gravity": args.gravity }), &inputs) {
            Ok(p) => p,
            Err(code) => return code,
        };
    let files = match html_files(&scenarios, Some(&provenance)) {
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
