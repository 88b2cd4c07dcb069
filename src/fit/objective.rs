//! The fit's objective as residuals with their exact Jacobian.
//!
//! Residuals, in this order, over every exercise simulated (the fitted ones and the others):
//! - √w_e·(F_e − T_e)/T_e for each fitted exercise (zero for the others), where F_e is the
//!   maximal force at the exercise's own optimal posture (re-found at every evaluation);
//! - for each exercise and muscle, PENALTY·max(0, l̃ − 1.5) (passive force kept
//!   realistic), and for an active muscle also PENALTY·ramp(gain)·min(0, l̃ − 0.5) (kept on
//!   the active part of the force–length curve; an inactive muscle short of the band is slack
//!   and carries nothing; the ramp from gain 0.01 to 0.05 keeps the cost continuous where a gain
//!   crosses the activation threshold);
//! - for each muscle, MEAN_PENALTY·(l̄ − clamp(l̄, 0.65, 1.35)) on its mean normalised fibre
//!   length over the exercises (the thesis's Table 10 ratio), so that no muscle works on
//!   average far from its optimal length (the band sits 0.05 inside the 0.6–1.4 the thesis
//!   reports its optimum within, because a soft penalty lets the mean overshoot its band a
//!   little).
//!
//! The penalties watch every exercise, not only the fitted ones: they are about the fitted
//! model being plausible wherever it is used (fitting elevation and depression alone let the
//! protraction postures' passive forces grow to 100 times the measured forces).
//!
//! Each is zero inside its band and grows linearly (quadratically in the cost) beyond.
//!
//! Derivatives: ∂F_e/∂p by the envelope theorem (src/exercise/gradient.rs), exact. For the
//! penalty rows the fibre length's derivative is taken at the held posture: at an interior
//! maximum the posture also slides along its family as the parameters move, which this leaves
//! out. Tried: a second-difference estimate of that slide (dσ*/dp = −F_σp/F_σσ) was only good
//! to 2–30 % (the force is once differentiable along the family, its curvature jumping where a
//! path's obstacle contact changes) and gave higher final costs with the restarts (seed 1:
//! 0.052 against 0.032), so the solver steers by the held-posture derivative and accepts steps
//! on the true cost.

use crate::exercise::gradient::force_gradient;
use crate::exercise::{ExerciseResult, NEGLIGIBLE_GAIN};
use crate::format::targets::Target;
use crate::model::{Model, Muscle, Parameter};
use crate::muscle::ForceDerivatives;
use nalgebra::{DMatrix, DVector};

/// Weight of a fibre-length excursion beyond ±0.5 Lom against a relative force error.
pub const PENALTY: f64 = 1.0;
/// The band of normalised fibre lengths the penalty leaves free.
pub const FREE_FIBRE: (f64, f64) = (0.5, 1.5);
/// Weight of a muscle's mean normalised fibre length beyond its band.
pub const MEAN_PENALTY: f64 = 10.0;
/// The band of mean normalised fibre lengths the penalty leaves free.
pub const FREE_MEAN_FIBRE: (f64, f64) = (0.65, 1.35);

/// Gains (N/N) over which the short-fibre penalty of an active muscle ramps in: from the
/// activation threshold to full weight.
pub const ACTIVE_RAMP: (f64, f64) = (NEGLIGIBLE_GAIN, 0.05);

/// 0 below the ramp, 1 above, linear between: how much a muscle's short-fibre penalty counts.
fn active_weight(gain: f64) -> f64 {
    ((gain - ACTIVE_RAMP.0) / (ACTIVE_RAMP.1 - ACTIVE_RAMP.0)).clamp(0.0, 1.0)
}

/// Which parameter a variable is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    OptimalFiberLength,
    TendonSlackLength,
}

impl Kind {
    pub fn of(self, m: &Muscle) -> &Parameter {
        match self {
            Kind::OptimalFiberLength => &m.optimal_fiber_length,
            Kind::TendonSlackLength => &m.tendon_slack_length,
        }
    }

    fn of_mut(self, m: &mut Muscle) -> &mut Parameter {
        match self {
            Kind::OptimalFiberLength => &mut m.optimal_fiber_length,
            Kind::TendonSlackLength => &mut m.tendon_slack_length,
        }
    }

    /// The gradient's entry for this parameter: (∂F/∂p, ∂l̃/∂p).
    fn derivatives(self, d: &ForceDerivatives) -> (f64, f64) {
        match self {
            Kind::OptimalFiberLength => (d.optimal_fiber_length, d.fiber_per_optimal_fiber_length),
            Kind::TendonSlackLength => (d.tendon_slack_length, d.fiber_per_tendon_slack_length),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    pub muscle: usize,
    pub kind: Kind,
    pub min: f64,
    pub max: f64,
}

/// Lom and Lst of every muscle, with the model's bounds or, where it has none, Lom within
/// ×0.25…×4 of its value and Lst within 0.0001 m…max(0.25 m, 2×its value) (docs/model.md).
pub fn variables(model: &Model) -> Vec<Variable> {
    let mut out = Vec::with_capacity(2 * model.muscles.len());
    for (i, m) in model.muscles.iter().enumerate() {
        let lom = m.optimal_fiber_length;
        out.push(Variable {
            muscle: i,
            kind: Kind::OptimalFiberLength,
            min: lom.min.unwrap_or(0.25 * lom.value),
            max: lom.max.unwrap_or(4.0 * lom.value),
        });
        let lst = m.tendon_slack_length;
        out.push(Variable {
            muscle: i,
            kind: Kind::TendonSlackLength,
            min: lst.min.unwrap_or(0.0001),
            max: lst.max.unwrap_or((2.0 * lst.value).max(0.25)),
        });
    }
    out
}

/// The values of `variables` in `model`.
pub fn values(model: &Model, variables: &[Variable]) -> Vec<f64> {
    variables
        .iter()
        .map(|v| v.kind.of(&model.muscles[v.muscle]).value)
        .collect()
}

/// Writes `x` into `model`.
pub fn set(model: &mut Model, variables: &[Variable], x: &[f64]) {
    for (v, &value) in variables.iter().zip(x) {
        v.kind.of_mut(&mut model.muscles[v.muscle]).value = value;
    }
}

/// Residuals and Jacobian of the exercises' results (of `model` at `variables'` values). Only
/// the exercises marked in `fitted` have a force residual (a zero row otherwise); the
/// fibre-length penalties watch every exercise, since the fitted model is meant for all of
/// them.
pub fn residuals(
    model: &Model,
    exercises: &[ExerciseResult],
    fitted: &[bool],
    variables: &[Variable],
) -> (DVector<f64>, DMatrix<f64>) {
    let muscles = model.muscles.len();
    let n = exercises.len();
    let rows = n * (1 + muscles) + muscles;
    let mut r = DVector::zeros(rows);
    let mut j = DMatrix::zeros(rows, variables.len());
    // Per muscle: the mean normalised fibre length and its derivative per variable.
    let mut mean = vec![0.0; muscles];
    let mut mean_derivative = DMatrix::<f64>::zeros(muscles, variables.len());
    let share = 1.0 / n.max(1) as f64;
    for (k, result) in exercises.iter().enumerate() {
        let target: &Target = &result.target;
        let w = target.weight.sqrt() / target.force;
        let gradient = force_gradient(model, result);
        if fitted[k] {
            r[k] = w * (result.force - target.force);
            for (c, v) in variables.iter().enumerate() {
                j[(k, c)] = w * v.kind.derivatives(&gradient[v.muscle]).0;
            }
        }
        // dl̃_i/dp_c at the held posture: the muscle's own parameters only.
        let fibre = |i: usize, c: usize| {
            let v = &variables[c];
            if v.muscle == i {
                v.kind.derivatives(&gradient[i]).1
            } else {
                0.0
            }
        };
        for (i, at) in result.muscles.iter().enumerate() {
            let l = at.state.normalized_fiber_length;
            mean[i] += share * l;
            for c in 0..variables.len() {
                mean_derivative[(i, c)] += share * fibre(i, c);
            }
            // Long, any muscle's passive force would be unrealistic. Short, only an active
            // one matters (an inactive one is slack and carries nothing); its weight ramps in
            // with the gain so that a gain crossing the activation threshold does not make
            // the cost jump.
            let (excess, weight) = if l > FREE_FIBRE.1 {
                (l - FREE_FIBRE.1, PENALTY)
            } else if l < FREE_FIBRE.0 {
                (l - FREE_FIBRE.0, PENALTY * active_weight(at.gain))
            } else {
                (0.0, 0.0)
            };
            if excess == 0.0 || weight == 0.0 {
                continue;
            }
            let row = n + k * muscles + i;
            r[row] = weight * excess;
            for c in 0..variables.len() {
                j[(row, c)] = weight * fibre(i, c);
            }
        }
    }
    for (i, &l) in mean.iter().enumerate() {
        let excess = l - l.clamp(FREE_MEAN_FIBRE.0, FREE_MEAN_FIBRE.1);
        if excess == 0.0 {
            continue;
        }
        let row = n * (1 + muscles) + i;
        r[row] = MEAN_PENALTY * excess;
        for c in 0..variables.len() {
            j[(row, c)] = MEAN_PENALTY * mean_derivative[(i, c)];
        }
    }
    (r, j)
}
