use super::EXIT_USAGE;
use model_tool::diagnostic::{Diagnostics, SourceFile};
use model_tool::export::params::{read_map, write_params};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The model whose Lom, Lst and Fom are written.
    model: PathBuf,
    /// The OpenSim model to write them into (it is read, never changed).
    #[arg(long)]
    into: PathBuf,
    /// Where to write the result (atomically).
    #[arg(short, long)]
    output: PathBuf,
    /// A CSV `muscle,osim_muscle` naming the .osim muscle for each of ours named differently.
    #[arg(long)]
    map: Option<PathBuf>,
}

fn read(path: &PathBuf) -> Result<SourceFile, ExitCode> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(SourceFile::new(path.display().to_string(), text)),
        Err(e) => {
            eprintln!("{}: error: cannot read: {e}", path.display());
            Err(ExitCode::from(EXIT_USAGE))
        }
    }
}

pub fn run(args: Args) -> ExitCode {
    let mut inputs = vec![args.model.as_path(), args.into.as_path()];
    inputs.extend(args.map.as_deref());
    let outputs = match super::outputs(&inputs, &[&args.output], &[]) {
        Ok(o) => o,
        Err(code) => return code,
    };
    let (model, _, _) = match super::load(&args.model) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let map = match &args.map {
        None => Vec::new(),
        Some(path) => {
            let source = match read(path) {
                Ok(s) => s,
                Err(code) => return code,
            };
            let mut diags = Diagnostics::default();
            let map = read_map(&source, &model, &mut diags);
            for d in diags.into_sorted() {
                eprintln!("{}", source.locate(&d));
            }
            match map {
                Some(m) => m,
                None => return ExitCode::from(1),
            }
        }
    };
    let osim = match read(&args.into) {
        Ok(s) => s,
        Err(code) => return code,
    };
    let written = match write_params(&model, &osim.text, &map) {
        Ok(w) => w,
        Err(diags) => {
            for d in &diags {
                eprintln!("{}", osim.locate(d));
            }
            return ExitCode::from(1);
        }
    };
    if written.matched.is_empty() {
        eprintln!(
            "{}: error: none of the model's muscles is in this file (names differ? --map names them); nothing written",
            args.into.display()
        );
        return ExitCode::from(1);
    }
    if !written.ours_unmatched.is_empty() {
        eprintln!(
            "{}: warning: {} of the model's muscles are not in {}: {}",
            args.model.display(),
            written.ours_unmatched.len(),
            args.into.display(),
            written.ours_unmatched.join(", ")
        );
    }
    if !written.theirs_unmatched.is_empty() {
        let shown: Vec<&str> = written
            .theirs_unmatched
            .iter()
            .take(12)
            .map(String::as_str)
            .collect();
        let more = written.theirs_unmatched.len() - shown.len();
        eprintln!(
            "{}: note: {} of its muscles left as they were: {}{}",
            args.into.display(),
            written.theirs_unmatched.len(),
            shown.join(", "),
            if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            }
        );
    }
    for (ours, theirs) in &map {
        if !written
            .matched
            .iter()
            .any(|(o, t)| o == ours && t == theirs)
        {
            eprintln!(
                "warning: the map's '{ours}' -> '{theirs}' matched nothing in {}",
                args.into.display()
            );
        }
    }
    super::emit(outputs, Some(&args.output), &written.text)
}
