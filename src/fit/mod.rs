//! The parameter fit (design §4.7): Lom and Lst of every muscle so that the simulated maximal
//! exercise forces match the measured ones, each evaluation re-finding every exercise's
//! maximal-force posture.

pub mod bounded_lm;
pub mod objective;
pub mod selection;

use crate::format::targets::Target;
use crate::model::Model;
use crate::report::simulation::{Simulation, SimulationError};
use bounded_lm::{Outcome, Settings, minimize};
use objective::{Variable, residuals, set, values, variables};

/// A finished fit: the model with the fitted values, and the simulations before and after.
#[derive(Clone, Debug)]
pub struct Fit {
    pub model: Model,
    pub variables: Vec<Variable>,
    /// Indices of the fitted exercises among the simulation's.
    pub fitted_exercises: Vec<usize>,
    pub initial: Simulation,
    pub fitted: Simulation,
    pub outcome: Outcome,
}

/// Fits every muscle's Lom and Lst to the exercises `fitted` (indices into `targets`); all
/// targets are simulated and reported.
pub fn fit(
    model: &Model,
    targets: &[Target],
    fitted: &[usize],
    gravity: bool,
    settings: Settings,
) -> Result<Fit, SimulationError> {
    let initial = Simulation::run(model, targets, gravity)?;
    let vars = variables(model);
    let x0 = values(model, &vars);
    let (lo, hi): (Vec<f64>, Vec<f64>) = vars.iter().map(|v| (v.min, v.max)).unzip();
    let fitted_targets: Vec<Target> = fitted.iter().map(|&i| targets[i].clone()).collect();
    // The posture families do not depend on the muscle parameters: traced once, each
    // evaluation re-finds the maxima along them.
    let families = Simulation::families(model, &fitted_targets, gravity)?;
    let all: Vec<usize> = (0..fitted_targets.len()).collect();
    let mut work = model.clone();
    let fitted_exercises = fitted.to_vec();
    let outcome = minimize(&x0, &lo, &hi, settings, |x| {
        set(&mut work, &vars, x);
        let s = Simulation::run_on(&work, &families, gravity).ok()?;
        Some(residuals(&work, &s, &all, &vars))
    });
    set(&mut work, &vars, &outcome.x);
    let fitted = Simulation::run(&work, targets, gravity)?;
    Ok(Fit {
        model: work,
        variables: vars,
        fitted_exercises,
        initial,
        fitted,
        outcome,
    })
}
