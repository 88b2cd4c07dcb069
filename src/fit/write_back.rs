//! A fit's values written back into the text of the model file it started from: only the
//! fitted numbers change, every other byte (comments, order, layout) stays as it was.

use super::Fit;
use crate::format::patch::{ParameterChange, PatchError, patch_muscle_parameters};

/// `text` (the model file the fit's model was read from) with the fitted Lom and Lst.
pub fn write_back<S>(text: &str, fit: &Fit<S>) -> Result<String, PatchError> {
    let changes: Vec<ParameterChange> = fit
        .variables
        .iter()
        .zip(&fit.outcome.x)
        .map(|(v, &x)| ParameterChange {
            muscle: fit.model.muscles[v.muscle].name.clone(),
            element: v.kind.element_name(),
            value: x,
        })
        .collect();
    patch_muscle_parameters(text, &changes)
}
