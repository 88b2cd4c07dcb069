//! The format-preserving patch: new values for named muscles' parameters written into the
//! original text, every other byte (comments, order, indentation, untouched numbers) unchanged.
//!
//! `fit` writes its results with this, so that a diff of input and output shows only the fitted
//! numbers.

use super::write::format_number;
use super::xml::{self, Element};
use crate::diagnostic::{Diagnostics, Span};
use std::fmt;

/// A muscle value that can be patched: the text of the element of this name in `<Muscle>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MuscleParameter {
    OptimalFiberLength,
    TendonSlackLength,
    Volume,
    MaxIsometricForce,
}

impl MuscleParameter {
    pub fn element_name(self) -> &'static str {
        match self {
            MuscleParameter::OptimalFiberLength => "optimal_fiber_length",
            MuscleParameter::TendonSlackLength => "tendon_slack_length",
            MuscleParameter::Volume => "volume",
            MuscleParameter::MaxIsometricForce => "max_isometric_force",
        }
    }
}

/// One new value.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterChange {
    pub muscle: String,
    pub parameter: MuscleParameter,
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

impl fmt::Display for MuscleParameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.element_name())
    }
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
        let element = change.parameter.element_name();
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
        let el =
            muscle
                .children_named(element)
                .next()
                .ok_or_else(|| PatchError::NoSuchParameter {
                    muscle: change.muscle.clone(),
                    element,
                })?;
        let span = match el.text_span {
            Some(s) if el.text_is_plain => s,
            _ => {
                return Err(PatchError::NotPlain {
                    muscle: change.muscle.clone(),
                    element,
                });
            }
        };
        if edits.iter().any(|(s, _)| *s == span) {
            return Err(PatchError::Twice {
                muscle: change.muscle.clone(),
                element,
            });
        }
        let unchanged = text[span.start..span.end].parse::<f64>().ok() == Some(change.value);
        if !unchanged {
            edits.push((span, format_number(change.value)));
        }
    }
    Ok(splice(text, edits))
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
