//! Our muscle parameters written into somebody's own OpenSim model, changing nothing else in
//! it: every element with a `name` attribute and an `<optimal_fiber_length>` child is a muscle
//! (whatever its class); where its name (or the name `--map` gives it) is one of ours, the text
//! of its `<max_isometric_force>`, `<optimal_fiber_length>` and `<tendon_slack_length>` is
//! replaced by ours, byte for byte in place, and the rest of the file is left as it was.

use crate::diagnostic::{Diagnostic, Diagnostics, Span};
use crate::format::patch::{NumberEditError, number_edit, splice};
use crate::format::xml::{self, Element};
use crate::model::Model;

/// The result: the new text, and which muscles matched and which did not.
#[derive(Clone, Debug, PartialEq)]
pub struct Written {
    pub text: String,
    /// (ours, theirs) for every muscle written.
    pub matched: Vec<(String, String)>,
    /// Our muscles with no counterpart in the file.
    pub ours_unmatched: Vec<String>,
    /// The file's muscles that none of ours maps to.
    pub theirs_unmatched: Vec<String>,
}

/// The file's muscle elements, in document order.
fn muscles(root: &Element) -> Vec<&Element> {
    let mut out = Vec::new();
    let mut stack = vec![root];
    while let Some(e) = stack.pop() {
        if e.attribute("name").is_some()
            && e.children_named("optimal_fiber_length").next().is_some()
        {
            out.push(e);
            continue;
        }
        stack.extend(e.children.iter().rev());
    }
    out
}

/// Writes `model`'s Fom, Lom and Lst into the muscles of `osim` (the text of a `.osim` file).
/// `map` gives (our name, their name) pairs for muscles named differently. Problems (unreadable
/// XML, a value that is not plain text) are diagnostics with positions in `osim`.
pub fn write_params(
    model: &Model,
    osim: &str,
    map: &[(String, String)],
) -> Result<Written, Vec<Diagnostic>> {
    let mut diags = Diagnostics::default();
    let Some(root) = xml::parse(osim, &mut diags) else {
        return Err(diags.into_sorted());
    };
    let theirs = muscles(&root);
    let ours_for = |their: &str| -> Option<usize> {
        let name = map
            .iter()
            .find(|(_, t)| t == their)
            .map_or(their, |(o, _)| o.as_str());
        model.muscle_index(name)
    };
    let mut edits: Vec<(Span, String)> = Vec::new();
    let mut matched = Vec::new();
    let mut theirs_unmatched = Vec::new();
    for element in &theirs {
        let their = element.attribute("name").map_or("", |a| a.value.as_str());
        let Some(i) = ours_for(their) else {
            theirs_unmatched.push(their.to_string());
            continue;
        };
        let m = &model.muscles[i];
        for (tag, value) in [
            ("max_isometric_force", m.max_isometric_force()),
            ("optimal_fiber_length", m.optimal_fiber_length.value),
            ("tendon_slack_length", m.tendon_slack_length.value),
        ] {
            match number_edit(osim, element, tag, value) {
                Ok(edit) => edits.extend(edit),
                Err(NumberEditError::Missing) => diags.error(
                    element.span,
                    format!("muscle '{their}' has no <{tag}> to write {} into", m.name),
                ),
                Err(NumberEditError::NotPlain(span)) => diags.error(
                    span,
                    format!(
                        "muscle '{their}': <{tag}> is not a plain number here (a comment, reference or nothing inside); expected a number to replace"
                    ),
                ),
            }
        }
        matched.push((m.name.clone(), their.to_string()));
    }
    if diags.has_errors() {
        return Err(diags.into_sorted());
    }
    let ours_unmatched = model
        .muscles
        .iter()
        .filter(|m| !matched.iter().any(|(o, _)| o == &m.name))
        .map(|m| m.name.clone())
        .collect();
    Ok(Written {
        text: splice(osim, edits),
        matched,
        ours_unmatched,
        theirs_unmatched,
    })
}

/// Reads a names map: a CSV with columns `muscle` (ours) and `osim_muscle` (theirs). Each of
/// our names must be a muscle of `model`; a name twice on either side is an error.
pub fn read_map(
    source: &crate::diagnostic::SourceFile,
    model: &Model,
    diags: &mut Diagnostics,
) -> Option<Vec<(String, String)>> {
    let before = diags.items.len();
    let t = crate::format::table::read_table(source, diags)?;
    let (Some(co), Some(ct)) = (t.column("muscle"), t.column("osim_muscle")) else {
        diags.error(
            Span::at(0),
            "a names map has the columns muscle,osim_muscle (our name, the .osim file's name)",
        );
        return None;
    };
    let mut out: Vec<(String, String)> = Vec::new();
    for row in &t.rows {
        let (Some(o), Some(th)) = (row.fields.get(co), row.fields.get(ct)) else {
            diags.error(
                Span::at(row.at),
                "expected a value in each of muscle,osim_muscle",
            );
            continue;
        };
        if model.muscle_index(&o.text).is_none() {
            let names: Vec<&str> = model.muscles.iter().map(|m| m.name.as_str()).collect();
            diags.error(
                Span::at(o.at),
                format!(
                    "column 'muscle': the model has no muscle '{}'{}",
                    o.text,
                    crate::diagnostic::suggestion(&o.text, names.iter().copied())
                        .map(|s| format!("; did you mean '{s}'?"))
                        .unwrap_or_default()
                ),
            );
        } else if out.iter().any(|(a, _)| *a == o.text) {
            diags.error(
                Span::at(o.at),
                format!("muscle '{}' is mapped twice", o.text),
            );
        } else if out.iter().any(|(_, b)| *b == th.text) {
            diags.error(
                Span::at(th.at),
                format!("'{}' is the target of two of our muscles", th.text),
            );
        } else {
            out.push((o.text.clone(), th.text.clone()));
        }
    }
    let failed = diags.items[before..]
        .iter()
        .any(|d| d.severity == crate::diagnostic::Severity::Error);
    (!failed).then_some(out)
}
