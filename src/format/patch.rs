//! The format-preserving patch: new values for named muscles' parameters written into the
//! original text, every other byte (comments, order, indentation, untouched numbers) unchanged.
//!
//! `fit` writes its results with this, so that a diff of input and output shows only the fitted
//! numbers.

use super::write::format_number;
use super::xml::{self, Element};
use crate::diagnostic::{Diagnostics, Span};

/// One new value: the text of `<element>` in the named `<Muscle>`.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterChange {
    pub muscle: String,
    /// The element's name, e.g. `optimal_fiber_length`.
    pub element: &'static str,
    pub value: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PatchError {
    #[error("the text is not a readable model: {0}")]
    Unreadable(String),
    #[error("no muscle named '{0}' in the file")]
    NoSuchMuscle(String),
    #[error("muscle '{muscle}' has no <{element}> element to change")]
    NoSuchParameter {
        muscle: String,
        element: &'static str,
    },
    #[error(
        "muscle '{muscle}': the text of <{element}> is split by a comment or reference, so it cannot be replaced exactly"
    )]
    NotPlain {
        muscle: String,
        element: &'static str,
    },
    #[error("muscle '{muscle}': new {element} {value} is not a finite number")]
    NotFinite {
        muscle: String,
        element: &'static str,
        value: f64,
    },
    #[error("muscle '{muscle}': {element} is changed twice")]
    Twice {
        muscle: String,
        element: &'static str,
    },
}

/// Applies `changes` to `text`. A value equal to the one already written keeps its text.
pub fn patch_muscle_parameters(
    text: &str,
    changes: &[ParameterChange],
) -> Result<String, PatchError> {
    let mut diags = Diagnostics::default();
    let root = xml::parse(text, &mut diags).ok_or_else(|| {
        PatchError::Unreadable(
            diags
                .items
                .first()
                .map(|d| d.message.clone())
                .unwrap_or_default(),
        )
    })?;
    let muscles: Vec<&Element> = root
        .children_named("Muscles")
        .flat_map(|s| s.children_named("Muscle"))
        .collect();
    let mut edits: Vec<(Span, String)> = Vec::new();
    for change in changes {
        let element = change.element;
        if !change.value.is_finite() {
            return Err(PatchError::NotFinite {
                muscle: change.muscle.clone(),
                element,
                value: change.value,
            });
        }
        let muscle = muscles
            .iter()
            .find(|m| {
                m.attribute("name")
                    .is_some_and(|a| a.value == change.muscle)
            })
            .ok_or_else(|| PatchError::NoSuchMuscle(change.muscle.clone()))?;
        let edit = number_edit(text, muscle, element, change.value).map_err(|e| match e {
            NumberEditError::Missing => PatchError::NoSuchParameter {
                muscle: change.muscle.clone(),
                element,
            },
            NumberEditError::NotPlain(_) => PatchError::NotPlain {
                muscle: change.muscle.clone(),
                element,
            },
        })?;
        if let Some((span, new)) = edit {
            if edits.iter().any(|(s, _)| *s == span) {
                return Err(PatchError::Twice {
                    muscle: change.muscle.clone(),
                    element,
                });
            }
            edits.push((span, new));
        }
    }
    Ok(splice(text, edits))
}

/// Why a number could not be written into an element's child.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NumberEditError {
    /// The element has no child of that name.
    Missing,
    /// The child's text is split by a comment or reference, or empty (its span, for messages).
    NotPlain(Span),
}

/// The edit that makes the text of `parent`'s first `<tag>` child read `value` (in `text`, the
/// document `parent` was parsed from): `None` when it already reads as that number, so an
/// unchanged value keeps its text byte for byte.
pub fn number_edit(
    text: &str,
    parent: &Element,
    tag: &str,
    value: f64,
) -> Result<Option<(Span, String)>, NumberEditError> {
    let child = parent
        .children_named(tag)
        .next()
        .ok_or(NumberEditError::Missing)?;
    match child.text_span {
        Some(span) if child.text_is_plain => {
            let same = text[span.start..span.end].trim().parse::<f64>().ok() == Some(value);
            Ok((!same).then(|| (span, format_number(value))))
        }
        _ => Err(NumberEditError::NotPlain(child.value_span())),
    }
}

/// `text` with each span replaced by its new text (spans must not overlap).
pub fn splice(text: &str, mut edits: Vec<(Span, String)>) -> String {
    edits.sort_by_key(|(s, _)| s.start);
    let mut out = String::with_capacity(text.len() + 16 * edits.len());
    let mut at = 0;
    for (span, new) in edits {
        out.push_str(&text[at..span.start]);
        out.push_str(&new);
        at = span.end;
    }
    out.push_str(&text[at..]);
    out
}
