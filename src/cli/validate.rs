use super::{EXIT_USAGE, TextOrJson};
use model_tool::diagnostic::{Located, Severity};
use model_tool::load_model;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Model files (.xml).
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// `text`: one line per problem and a summary per valid file; `json`: an array of
    /// {file,line,column,severity,message}.
    #[arg(long, value_enum, default_value = "text")]
    format: TextOrJson,
}

pub fn run(args: Args) -> ExitCode {
    let mut all: Vec<Located> = Vec::new();
    let mut invalid = false;
    let mut io_failed = false;
    for path in &args.files {
        let loaded = match load_model(path) {
            Ok(l) => l,
            Err(e) => {
                eprintln!("{}: error: {e}", path.display());
                io_failed = true;
                continue;
            }
        };
        let located = loaded.located();
        let ok = loaded.model.is_some();
        invalid |= !ok;
        if args.format == TextOrJson::Text {
            for l in &located {
                println!("{l}");
            }
            if let Some(m) = &loaded.model {
                let warnings = located
                    .iter()
                    .filter(|l| l.severity == Severity::Warning)
                    .count();
                let note = match warnings {
                    0 => String::new(),
                    1 => " (1 warning)".into(),
                    n => format!(" ({n} warnings)"),
                };
                println!("{}: ok{note} — {}", path.display(), m.summary());
            }
        }
        all.extend(located);
    }
    if args.format == TextOrJson::Json {
        println!(
            "{}",
            serde_json::to_string_pretty(&all).expect("diagnostics serialise")
        );
    }
    if io_failed {
        ExitCode::from(EXIT_USAGE)
    } else if invalid {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
