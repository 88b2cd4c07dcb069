//! How the maximal-force posture slides along its family as the muscle parameters move, and
//! what that does to the fibre lengths.
//!
//! The force's maximum along the family moves its parameter σ* with the muscle parameters p:
//! at an interior, smooth maximum F_σ(σ*, p) = 0, so dσ*/dp = −F_σp / F_σσ (implicit function
//! theorem). The maximal force does not feel the slide (envelope theorem), but the fibre lengths
//! there do: dl̃/dp = ∂l̃/∂p + (dl̃/dσ)·dσ*/dp, and the fit's fibre-length penalties need the
//! whole of it (without the slide their Jacobian missed terms as large as the rest, and the
//! fit stalled where it could not predict them). The derivatives along σ are central
//! differences over ±STEP on the family; at a maximum pinned at a family end or at a jump of
//! the force (a muscle's activation switching) the posture does not slide.

use super::MuscleInExercise;
use super::gradient::force_gradient;
use crate::model::Model;

/// The step along the family for the derivatives in σ.
pub const STEP: f64 = 1e-4;

#[derive(Clone, Debug, PartialEq)]
pub struct Slide {
    /// dl̃_i/dσ per muscle at the maximum.
    pub fibre_per_sigma: Vec<f64>,
    /// d(gain_i)/dσ per muscle at the maximum.
    pub gain_per_sigma: Vec<f64>,
    /// dF_i/dσ per muscle (its own tendon force, N) at the maximum.
    pub force_per_sigma: Vec<f64>,
    /// dσ*/dLom and dσ*/dLst per muscle.
    pub sigma_per_parameter: Vec<(f64, f64)>,
}

/// The slide of an interior maximum from the exercise at σ* − STEP, σ*, σ* + STEP (force and
/// muscles at each); `None` where the maximum is not smooth there: the activations differ
/// between the three, or the force is not concave across them.
pub fn slide(model: &Model, at: [(f64, &[MuscleInExercise]); 3]) -> Option<Slide> {
    let [(f_minus, minus), (f_mid, _), (f_plus, plus)] = at;
    let same_activations = minus
        .iter()
        .zip(plus)
        .zip(at[1].1)
        .all(|((a, b), c)| a.activation == b.activation && b.activation == c.activation);
    let curvature = (f_plus - 2.0 * f_mid + f_minus) / (STEP * STEP);
    // A NaN curvature (a failed side) counts as not concave.
    if !same_activations || curvature.is_nan() || curvature >= 0.0 {
        return None;
    }
    let (g_minus, g_plus) = (force_gradient(model, minus), force_gradient(model, plus));
    let sigma_per_parameter = g_minus
        .iter()
        .zip(&g_plus)
        .map(|(a, b)| {
            let cross = |x: f64, y: f64| -(y - x) / (2.0 * STEP) / curvature;
            (
                cross(a.optimal_fiber_length, b.optimal_fiber_length),
                cross(a.tendon_slack_length, b.tendon_slack_length),
            )
        })
        .collect();
    let fibre_per_sigma = minus
        .iter()
        .zip(plus)
        .map(|(a, b)| {
            (b.state.normalized_fiber_length - a.state.normalized_fiber_length) / (2.0 * STEP)
        })
        .collect();
    let gain_per_sigma = minus
        .iter()
        .zip(plus)
        .map(|(a, b)| (b.gain - a.gain) / (2.0 * STEP))
        .collect();
    let force_per_sigma = minus
        .iter()
        .zip(plus)
        .map(|(a, b)| (b.state.force - a.state.force) / (2.0 * STEP))
        .collect();
    Some(Slide {
        fibre_per_sigma,
        gain_per_sigma,
        force_per_sigma,
        sigma_per_parameter,
    })
}
