//! A reference musculotendon lengths file, `muscle,exercise,musculotendon_length_m`: another
//! model's lengths of the same muscles at the same exercises, for the fit's rescaled starting
//! point (docs/method.md §7; `models/reference/` has the thesis's).

use super::table::{self, read_table};
use crate::diagnostic::{Diagnostics, Severity, SourceFile, Span, expected_one_of};

/// One muscle's reference musculotendon length at one exercise.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceLength {
    pub muscle: String,
    pub exercise: String,
    /// m, > 0.
    pub length: f64,
}

const COLUMNS: [&str; 3] = ["muscle", "exercise", "musculotendon_length_m"];

/// Reads reference lengths for a model with `muscles`, simulated at `exercises`; every problem
/// is reported; `None` if any error. A row for an exercise not simulated is a warning and left
/// out (the file may cover more exercises than a targets file selects); an unknown muscle is an
/// error (a reference meant for another model).
pub fn read_reference_lengths(
    source: &SourceFile,
    muscles: &[&str],
    exercises: &[&str],
    diags: &mut Diagnostics,
) -> Option<Vec<ReferenceLength>> {
    let before = diags.items.len();
    let errors = |diags: &Diagnostics| {
        diags.items[before..]
            .iter()
            .any(|d| d.severity == Severity::Error)
    };
    let t = read_table(source, diags)?;
    table::check_columns(&t, &COLUMNS, "a reference lengths column", diags);
    for required in COLUMNS {
        if t.column(required).is_none() {
            diags.error(
                Span::at(0),
                format!("missing column '{required}'; a reference lengths file has muscle,exercise,musculotendon_length_m"),
            );
        }
    }
    if errors(diags) {
        return None;
    }
    let (cm, ce, cl) = (
        t.column("muscle")?,
        t.column("exercise")?,
        t.column("musculotendon_length_m")?,
    );
    let mut out: Vec<ReferenceLength> = Vec::new();
    for row in t.rows.iter().filter(|r| r.fields.len() == t.header.len()) {
        let (m, e, l) = (&row.fields[cm], &row.fields[ce], &row.fields[cl]);
        let length = table::number(l, "musculotendon_length_m", diags);
        if let Some(v) = length
            && v <= 0.0
        {
            diags.error(
                Span::at(l.at),
                format!("column 'musculotendon_length_m': must be > 0 m, found {v}"),
            );
            continue;
        }
        if !muscles.contains(&m.text.as_str()) {
            diags.error(
                Span::at(m.at),
                format!(
                    "the model has no muscle '{}'; {}",
                    m.text,
                    expected_one_of(&m.text, muscles)
                ),
            );
            continue;
        }
        if !exercises.contains(&e.text.as_str()) {
            diags.warning(
                Span::at(e.at),
                format!(
                    "exercise '{}' is not among the targets; its row is left out",
                    e.text
                ),
            );
            continue;
        }
        if out
            .iter()
            .any(|o| o.muscle == m.text && o.exercise == e.text)
        {
            diags.error(
                Span::at(m.at),
                format!(
                    "muscle '{}' at exercise '{}' is listed twice",
                    m.text, e.text
                ),
            );
            continue;
        }
        if let Some(length) = length {
            out.push(ReferenceLength {
                muscle: m.text.clone(),
                exercise: e.text.clone(),
                length,
            });
        }
    }
    if t.rows.is_empty() {
        diags.error(Span::at(0), "no lengths: the file has a header but no rows");
    }
    (!errors(diags)).then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> (Option<Vec<ReferenceLength>>, Vec<String>) {
        let source = SourceFile::new("ref.csv", text);
        let mut diags = Diagnostics::default();
        let out = read_reference_lengths(&source, &["rmn", "ltdt"], &["ret_back"], &mut diags);
        let messages = diags
            .into_sorted()
            .iter()
            .map(|d| source.locate(d).to_string())
            .collect();
        (out, messages)
    }

    #[test]
    fn rows_are_read_and_an_exercise_not_simulated_is_left_out_with_a_warning() {
        let (out, messages) = read(
            "# source: a comment\nmuscle,exercise,musculotendon_length_m\nrmn,ret_back,0.12\nltdt,pro_back,0.3\n",
        );
        assert_eq!(
            out.unwrap(),
            vec![ReferenceLength {
                muscle: "rmn".into(),
                exercise: "ret_back".into(),
                length: 0.12
            }]
        );
        assert_eq!(
            messages,
            vec![
                "ref.csv:4:6: warning: exercise 'pro_back' is not among the targets; its row is left out"
            ]
        );
    }

    #[test]
    fn bad_rows_are_errors_at_their_field() {
        let (out, messages) = read(
            "muscle,exercise,musculotendon_length_m\nrnm,ret_back,0.12\nrmn,ret_back,-1\nrmn,ret_back,x\nltdt,ret_back,0.3\nltdt,ret_back,0.3\n",
        );
        assert!(out.is_none());
        assert_eq!(messages.len(), 4, "{messages:?}");
        assert!(
            messages[0].starts_with("ref.csv:2:1: error: the model has no muscle 'rnm'"),
            "{messages:?}"
        );
        assert!(
            messages[1]
                .starts_with("ref.csv:3:14: error: column 'musculotendon_length_m': must be > 0 m"),
            "{messages:?}"
        );
        assert!(
            messages[2].starts_with("ref.csv:4:14: error:"),
            "{messages:?}"
        );
        assert!(
            messages[3].starts_with(
                "ref.csv:6:1: error: muscle 'ltdt' at exercise 'ret_back' is listed twice"
            ),
            "{messages:?}"
        );
    }

    #[test]
    fn a_missing_column_is_named() {
        let (out, messages) = read("muscle,exercise\nrmn,ret_back\n");
        assert!(out.is_none());
        assert!(
            messages
                .iter()
                .any(|m| m.contains("missing column 'musculotendon_length_m'")),
            "{messages:?}"
        );
    }
}
