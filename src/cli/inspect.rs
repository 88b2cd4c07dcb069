use model_tool::format::poses::read_poses;
use model_tool::inspect::{inspect, to_csv, to_json, warnings};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Csv,
    Json,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The model file.
    model: PathBuf,
    /// Poses to evaluate: a CSV with a header of coordinate names (rad) and an optional `pose`
    /// label column. Without it, the default pose with the constraints solved.
    #[arg(long)]
    poses: Option<PathBuf>,
    /// `csv`: one row per pose and muscle; `json`: the same plus the path points.
    #[arg(long, value_enum, default_value = "csv")]
    format: Format,
    /// Write here (atomically) instead of standard output.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

pub fn run(args: Args) -> ExitCode {
    let mut inputs = vec![args.model.as_path()];
    inputs.extend(args.poses.as_deref());
    let outputs = match super::outputs(&inputs, args.output.as_deref().as_slice(), &[]) {
        Ok(o) => o,
        Err(code) => return code,
    };
    let (model, _, _) = match super::load(&args.model) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let poses = match &args.poses {
        None => None,
        Some(path) => {
            let names: Vec<&str> = model.coordinates.iter().map(|c| c.name.as_str()).collect();
            match super::read_table_file(path, |source, diags| read_poses(source, &names, diags)) {
                Ok(p) => Some(p),
                Err(code) => return code,
            }
        }
    };
    let results = match inspect(&model, poses.as_ref().map(|(p, _)| p.as_slice())) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{}: error: {e}", args.model.display());
            return ExitCode::from(1);
        }
    };
    if let Some((given, source)) = &poses {
        for w in warnings(&model, given, &results) {
            eprintln!("{}", source.locate(&w));
        }
    }
    let text = match args.format {
        Format::Csv => to_csv(&model, &results),
        Format::Json => to_json(&model, &results),
    };
    super::emit(outputs, args.output.as_deref(), &text)
}
