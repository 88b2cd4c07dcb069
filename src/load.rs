//! Reading a model file from disk or text to a compiled `Model`, with every diagnostic.

use crate::diagnostic::{Diagnostic, Diagnostics, Located, SourceFile};
use crate::format::{Document, read_document};
use crate::model::{Model, compile};
use std::path::Path;

/// What reading one file gave: the source (for positions), all diagnostics, and the document
/// and model when they could be built.
#[derive(Debug)]
pub struct Loaded {
    pub source: SourceFile,
    pub diagnostics: Vec<Diagnostic>,
    pub document: Option<Document>,
    pub model: Option<Model>,
}

impl Loaded {
    pub fn located(&self) -> Vec<Located> {
        self.diagnostics
            .iter()
            .map(|d| self.source.locate(d))
            .collect()
    }

    /// The model, or every error as `FILE:LINE:COL: error: …` lines.
    pub fn into_model(self) -> Result<(Model, Document, SourceFile), LoadError> {
        match (self.model, self.document) {
            (Some(m), Some(d)) => Ok((m, d, self.source)),
            _ => Err(LoadError::Invalid(
                self.diagnostics
                    .iter()
                    .map(|d| self.source.locate(d))
                    .collect(),
            )),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("cannot read {path}: {message}")]
    Io { path: String, message: String },
    #[error("{}", .0.iter().map(|l| l.to_string()).collect::<Vec<_>>().join("\n"))]
    Invalid(Vec<Located>),
}

/// Reads and compiles `text` named `name` (used in positions).
pub fn load_model_text(name: &str, text: String) -> Loaded {
    let source = SourceFile::new(name, text);
    let mut diags = Diagnostics::default();
    let document = read_document(&source.text, &mut diags);
    let model = match &document {
        Some(d) if !diags.has_errors() => compile(d, &mut diags),
        Some(d) => {
            // Still report the meaning problems alongside the shape ones.
            compile(d, &mut diags);
            None
        }
        None => None,
    };
    Loaded {
        source,
        diagnostics: diags.into_sorted(),
        document,
        model,
    }
}

/// Reads a file (refusing files over the size limit before reading them whole).
pub fn load_model(path: &Path) -> Result<Loaded, LoadError> {
    let name = path.display().to_string();
    let io = |e: std::io::Error| LoadError::Io {
        path: name.clone(),
        message: e.to_string(),
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if meta.is_dir() {
        return Err(LoadError::Io {
            path: name,
            message: "is a directory, not a model file".into(),
        });
    }
    let limit = crate::format::read::MAX_FILE_BYTES as u64;
    if meta.len() > limit {
        return Err(LoadError::Io {
            path: name,
            message: format!(
                "file is {:.1} MiB, larger than the {} MiB limit for model files",
                meta.len() as f64 / 1048576.0,
                limit / 1048576
            ),
        });
    }
    let bytes = std::fs::read(path).map_err(io)?;
    let text = String::from_utf8(bytes).map_err(|e| LoadError::Io {
        path: name.clone(),
        message: format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ),
    })?;
    Ok(load_model_text(&name, text))
}
