//! The rescaled starting point (docs/method.md §7): the model's Lom and Lst of each muscle scaled by
//! the ratio of its musculotendon lengths to a reference model's at the same exercises, so
//! that a muscle whose line is shorter here than in the model its parameters came from starts
//! with its fibres at the same normalised length. The volume is kept (Fom follows from it).
//!
//! The ratio is the mean over the exercises of L_here/L_reference, L_here at the initial
//! model's maximal-force postures; only the fitted parameters are scaled (the write-back
//! changes nothing else), each kept within its bounds.

use super::objective::Variable;
use crate::format::reference_lengths::ReferenceLength;
use crate::model::Model;
use crate::simulation::Simulation;

/// The start a fit's first run takes.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum Start {
    /// The model's values.
    #[default]
    Model,
    /// The model's values rescaled against these reference lengths.
    Rescaled(Vec<ReferenceLength>),
}

/// A rescaled start: per muscle the ratio (`None`: no reference length at any simulated
/// exercise, kept as it was) and the exercises it is a mean over, and the start simulated.
#[derive(Clone, Debug)]
pub struct Rescaling {
    pub ratios: Vec<Option<Ratio>>,
    /// The model at the start (the fitted parameters rescaled).
    pub model: Model,
    pub simulation: Simulation,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ratio {
    /// Mean of L_here/L_reference.
    pub ratio: f64,
    /// Over how many exercises.
    pub exercises: usize,
}

/// Each muscle's ratio of its musculotendon lengths in `initial` (the model's simulation) to
/// the reference's.
pub fn ratios(
    model: &Model,
    initial: &Simulation,
    reference: &[ReferenceLength],
) -> Vec<Option<Ratio>> {
    model
        .muscles
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let each: Vec<f64> = initial
                .exercises
                .iter()
                .filter_map(|e| {
                    reference
                        .iter()
                        .find(|r| r.muscle == m.name && r.exercise == e.exercise)
                        .map(|r| e.muscles[i].length / r.length)
                })
                .collect();
            (!each.is_empty()).then(|| Ratio {
                ratio: each.iter().sum::<f64>() / each.len() as f64,
                exercises: each.len(),
            })
        })
        .collect()
}

/// The fitted variables' start values: the model's, times their muscle's ratio, within bounds.
pub fn start_values(model: &Model, variables: &[Variable], ratios: &[Option<Ratio>]) -> Vec<f64> {
    variables
        .iter()
        .map(|v| {
            let value = v.kind.of(&model.muscles[v.muscle]).value;
            let ratio = ratios[v.muscle].map_or(1.0, |r| r.ratio);
            (value * ratio).clamp(v.min, v.max)
        })
        .collect()
}
