//! The derivative of an exercise's maximal force with respect to every muscle's Lom and Lst.
//!
//! The maximal force is F(q*(p), p) over the posture family; the family does not depend on the
//! muscle parameters, so by the envelope theorem dF/dp = ∂F/∂p at q* — at an interior maximum
//! because ∂F/∂q vanishes along the family there, at a family end because the end is kinematic.
//! At q* the force is Σ gain·F_m with gains and activations fixed by the posture alone (design
//! §4.7), so each parameter enters through its own muscle only.

use super::MuscleInExercise;
use crate::model::{Model, Strength};
use crate::muscle::{ForceDerivatives, Unit};

/// ∂F_e/∂Lom and ∂F_e/∂Lst per muscle (N/m) of the exercise force at a posture with these
/// `muscles`, in the model's muscle order, with each muscle's own ∂l̃/∂Lom, ∂l̃/∂Lst at the
/// posture (the posture held).
pub fn force_gradient(model: &Model, muscles: &[MuscleInExercise]) -> Vec<ForceDerivatives> {
    muscle_force_derivatives(model, muscles)
        .into_iter()
        .zip(muscles)
        .map(|(d, at)| ForceDerivatives {
            optimal_fiber_length: at.gain * d.optimal_fiber_length,
            tendon_slack_length: at.gain * d.tendon_slack_length,
            ..d
        })
        .collect()
}

/// Each muscle's own force derivatives ∂F_m/∂Lom, ∂F_m/∂Lst (N/m) and ∂l̃/∂Lom, ∂l̃/∂Lst at the
/// posture held, in the model's muscle order.
pub fn muscle_force_derivatives(
    model: &Model,
    muscles: &[MuscleInExercise],
) -> Vec<ForceDerivatives> {
    model
        .muscles
        .iter()
        .zip(muscles)
        .map(|(muscle, at)| {
            let unit = Unit::of(muscle);
            let dfom_dlom = match muscle.strength {
                Strength::Volume(_) => -unit.max_isometric_force / unit.optimal_fiber_length,
                Strength::MaxIsometricForce(_) => 0.0,
            };
            unit.force_derivatives(at.length, at.activation.level(), &at.state, dfom_dlom)
        })
        .collect()
}
