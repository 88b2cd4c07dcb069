//! The fit's objective as residuals with their exact Jacobian.
//!
//! Residuals: √w_e·(F_e − T_e)/T_e for each fitted exercise, where F_e is the maximal force at
//! the exercise's own optimal posture (re-found at every evaluation); then, for each fitted
//! exercise and muscle, PENALTY·(l̃ − clamp(l̃, 0.5, 1.5)): zero while the fibre stays within
//! half an optimal length of Lom, growing linearly (quadratically in the cost) beyond.
//!
//! Derivatives: ∂F_e/∂p by the envelope theorem (src/exercise/gradient.rs), exact. For the
//! penalty rows the fibre length's derivative is taken at the held posture; where a penalty is
//! active its posture dependence through q*(p) is left out (the posture maximises the force,
//! not the penalty), which only slows the solver there, never misleads its acceptance test
//! (steps are accepted on the true cost).

use crate::exercise::gradient::force_gradient;
use crate::format::targets::Target;
use crate::model::{Model, Muscle, Parameter};
use crate::muscle::ForceDerivatives;
use crate::report::simulation::Simulation;
use nalgebra::{DMatrix, DVector};

/// Weight of a fibre-length excursion beyond ±0.5 Lom against a relative force error.
pub const PENALTY: f64 = 1.0;
/// The band of normalised fibre lengths the penalty leaves free.
pub const FREE_FIBRE: (f64, f64) = (0.5, 1.5);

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

/// Residuals and Jacobian of `simulation` (of `model` at `variables`' values) for the
/// exercises `fitted` (indices into the simulation's exercises).
pub fn residuals(
    model: &Model,
    simulation: &Simulation,
    fitted: &[usize],
    variables: &[Variable],
) -> (DVector<f64>, DMatrix<f64>) {
    let muscles = model.muscles.len();
    let rows = fitted.len() * (1 + muscles);
    let mut r = DVector::zeros(rows);
    let mut j = DMatrix::zeros(rows, variables.len());
    for (k, &e) in fitted.iter().enumerate() {
        let result = &simulation.exercises[e];
        let target: &Target = &result.target;
        let w = target.weight.sqrt() / target.force;
        let gradient = force_gradient(model, result);
        r[k] = w * (result.force - target.force);
        for (c, v) in variables.iter().enumerate() {
            j[(k, c)] = w * v.kind.derivatives(&gradient[v.muscle]).0;
        }
        for (i, at) in result.muscles.iter().enumerate() {
            let row = fitted.len() + k * muscles + i;
            let l = at.state.normalized_fiber_length;
            let excess = l - l.clamp(FREE_FIBRE.0, FREE_FIBRE.1);
            if excess == 0.0 {
                continue;
            }
            r[row] = PENALTY * excess;
            for (c, v) in variables.iter().enumerate() {
                if v.muscle == i {
                    j[(row, c)] = PENALTY * v.kind.derivatives(&gradient[i]).1;
                }
            }
        }
    }
    (r, j)
}
