//! Diagnostics: what is wrong, where (a byte span in one source text), and how bad.
//!
//! Every layer that reads user input reports through these, so that `validate` can list every
//! problem as `FILE:LINE:COL: severity: message`.

use serde::Serialize;
use std::fmt;

/// A byte range `start..end` in one source text.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Span {
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub fn new(start: usize, end: usize) -> Self {
        Span { start, end }
    }

    /// The span of a stand-in for a value that failed to read; diagnostics there are dropped.
    pub const POISONED: Span = Span {
        start: usize::MAX,
        end: usize::MAX,
    };

    pub fn at(offset: usize) -> Self {
        Span::new(offset, offset)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Error,
    Warning,
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        })
    }
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    pub severity: Severity,
    pub span: Span,
    pub message: String,
}

impl Diagnostic {
    pub fn error(span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            span,
            message: message.into(),
        }
    }

    pub fn warning(span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            span,
            message: message.into(),
        }
    }
}

/// Collects diagnostics while a layer keeps going after the first problem.
#[derive(Debug, Default)]
pub struct Diagnostics {
    pub items: Vec<Diagnostic>,
}

impl Diagnostics {
    /// Records an error; one about a poisoned value (already reported) is dropped.
    pub fn error(&mut self, span: Span, message: impl Into<String>) {
        self.push(Diagnostic::error(span, message));
    }

    pub fn warning(&mut self, span: Span, message: impl Into<String>) {
        self.push(Diagnostic::warning(span, message));
    }

    fn push(&mut self, d: Diagnostic) {
        if d.span != Span::POISONED {
            self.items.push(d);
        }
    }

    pub fn has_errors(&self) -> bool {
        self.items.iter().any(|d| d.severity == Severity::Error)
    }

    /// Whether an error was added after the first `before` items.
    pub fn has_errors_since(&self, before: usize) -> bool {
        self.items[before..]
            .iter()
            .any(|d| d.severity == Severity::Error)
    }

    pub fn extend(&mut self, other: Diagnostics) {
        self.items.extend(other.items);
    }

    /// Sorted by position, then severity, with exact repeats removed: the order a reader expects.
    pub fn into_sorted(mut self) -> Vec<Diagnostic> {
        self.items.sort_by(|a, b| {
            (a.span.start, a.severity, &a.message).cmp(&(b.span.start, b.severity, &b.message))
        });
        self.items.dedup();
        self.items
    }
}

/// A named source text with its line starts, to turn byte offsets into line and column.
#[derive(Clone, Debug)]
pub struct SourceFile {
    pub name: String,
    pub text: String,
    line_starts: Vec<usize>,
}

/// One diagnostic placed in a file: what `--format json` prints.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Located {
    pub file: String,
    pub line: usize,
    pub column: usize,
    pub severity: Severity,
    pub message: String,
}

impl fmt::Display for Located {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}: {}",
            self.file, self.line, self.column, self.severity, self.message
        )
    }
}

impl SourceFile {
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Self {
        let text = text.into();
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        SourceFile {
            name: name.into(),
            text,
            line_starts,
        }
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let line = self.line_starts.partition_point(|&s| s <= offset) - 1;
        let start = self.line_starts[line];
        // An offset inside a multi-byte character counts as that character.
        let mut end = offset;
        while !self.text.is_char_boundary(end) {
            end -= 1;
        }
        let column = self.text[start..end].chars().count() + 1;
        (line + 1, column)
    }

    pub fn locate(&self, d: &Diagnostic) -> Located {
        let (line, column) = self.line_col(d.span.start);
        Located {
            file: self.name.clone(),
            line,
            column,
            severity: d.severity,
            message: d.message.clone(),
        }
    }
}

/// "did you mean `x`?" for a misspelt name, from the names that would be accepted.
pub fn suggestion<'a>(found: &str, expected: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let mut best: Option<(f64, &str)> = None;
    for candidate in expected {
        let score = strsim::jaro_winkler(&found.to_lowercase(), &candidate.to_lowercase());
        if score >= 0.8 && best.is_none_or(|(s, _)| score > s) {
            best = Some((score, candidate));
        }
    }
    best.map(|(_, c)| c)
}

/// A sentence tail listing what was expected, with a suggestion first when one is close.
pub fn expected_one_of(found: &str, expected: &[&str]) -> String {
    let list = expected
        .iter()
        .map(|e| format!("`{e}`"))
        .collect::<Vec<_>>()
        .join(", ");
    match suggestion(found, expected.iter().copied()) {
        Some(s) => format!("did you mean `{s}`? (expected one of {list})"),
        None if expected.is_empty() => "none is allowed here".to_string(),
        None => format!("expected one of {list}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_are_one_based_and_count_characters() {
        let f = SourceFile::new("x", "ab\ncdé\nf");
        assert_eq!(f.line_col(0), (1, 1));
        assert_eq!(f.line_col(1), (1, 2));
        assert_eq!(f.line_col(3), (2, 1));
        assert_eq!(f.line_col(8), (3, 1)); // 'é' is two bytes
        assert_eq!(f.line_col(100), (3, 2));
    }

    #[test]
    fn suggestions_pick_the_closest_name() {
        assert_eq!(suggestion("radiuss", ["radius", "length"]), Some("radius"));
        assert_eq!(
            suggestion("optimal_fibre_length", ["optimal_fiber_length", "volume"]),
            Some("optimal_fiber_length")
        );
        assert_eq!(suggestion("zzz", ["radius", "length"]), None);
    }
}
