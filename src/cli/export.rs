use model_tool::export::osim::{MuscleClass, Options, Wrap};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum To {
    /// A complete OpenSim 4.6 model.
    Osim,
    /// The whole model as JSON (validates against `model-tool schema`).
    Json,
    /// One row per muscle: Lom, Lst with bounds, Fom, volume, pennation.
    Csv,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum WrapArg {
    /// Scholz2015GeometryPath on ContactCylinder/ContactSphere: exact geodesics.
    Scholz,
    /// WrapCylinder/WrapSphere with PathWrap: what most OpenSim models use.
    Classic,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MuscleArg {
    Thelen2003,
    Millard2012,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The model file.
    model: PathBuf,
    /// The format to write.
    #[arg(long)]
    to: To,
    /// The file to write (atomically).
    #[arg(short, long)]
    output: PathBuf,
    /// How obstacles become OpenSim paths (osim only).
    #[arg(long, value_enum, default_value = "scholz")]
    wrap: WrapArg,
    /// The OpenSim muscle class (osim only).
    #[arg(long, value_enum, default_value = "thelen2003")]
    muscle: MuscleArg,
}

pub fn run(args: Args) -> ExitCode {
    let outputs = match super::outputs(&[&args.model], &[&args.output], &[]) {
        Ok(o) => o,
        Err(code) => return code,
    };
    let (model, document, _) = match super::load(&args.model) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let text = match args.to {
        To::Osim => {
            let options = Options {
                wrap: match args.wrap {
                    WrapArg::Scholz => Wrap::Scholz,
                    WrapArg::Classic => Wrap::Classic,
                },
                muscle: match args.muscle {
                    MuscleArg::Thelen2003 => MuscleClass::Thelen2003,
                    MuscleArg::Millard2012 => MuscleClass::Millard2012,
                },
            };
            match model_tool::export::osim::export(&model, &options) {
                Ok(osim) => {
                    for w in &osim.warnings {
                        eprintln!("{}: warning: {w}", args.model.display());
                    }
                    osim.text
                }
                Err(e) => {
                    eprintln!("{}: error: {e}", args.model.display());
                    return ExitCode::from(1);
                }
            }
        }
        To::Json => match model_tool::export::json::to_json(&document) {
            Ok(t) => t,
            Err(e) => {
                eprintln!(
                    "{}: error: cannot write the model as JSON: {e}",
                    args.model.display()
                );
                return ExitCode::from(1);
            }
        },
        To::Csv => model_tool::export::csv::to_csv(&model),
    };
    super::emit(outputs, Some(&args.output), &text)
}
