//! The parameter fit (docs/method.md §7): Lom and Lst of every muscle so that the simulated maximal
//! exercise forces match the measured ones, each evaluation re-finding every exercise's
//! maximal-force posture along its (once traced) posture family.
//!
//! Global strategy: bounded Levenberg–Marquardt from the model's values (or the rescaled start,
//! `rescale.rs`), then `restarts` more runs, each from the best point so far with every
//! parameter kicked by a uniform random factor within ±`kick` (a seeded xorshift generator: the
//! same seed gives the same fit), then, when the best run stopped on its iteration limit, the
//! polish (unkicked runs from there until one converges). The cost has kinks where an
//! exercise's winning posture switches between local maxima of its family, and a local solver
//! stalls at them; the kicks get it past (docs/fit.md has the figures).

pub mod objective;
pub mod rescale;
pub mod selection;
pub mod static_objective;
pub mod statics;
mod write_back;

pub use write_back::write_back;

use crate::exercise::{ExerciseResult, Family, ForceTables, Simulator};
use crate::format::targets::Target;
use crate::model::Model;
use crate::model::MuscleParameter;
use crate::numeric::bounded_lm::{Outcome, Settings, minimize};
use crate::numeric::random::XorShift;
use crate::simulation::{Simulation, SimulationError};
use crate::static_simulation::StaticSimulation;
use nalgebra::{DMatrix, DVector};
use objective::{Variable, residuals, set, values, variables};
use rescale::{Rescaling, Start, ratios, start_values};

/// The polish's iteration budget, in multiples of a run's (seed 4's all-12 polish needs 1277).
pub const POLISH_BUDGET: usize = 40;
/// One polish run's iterations, in multiples of a run's: a run still going then is restarted
/// from where it stopped with its damping afresh (as one run of 1200 iterations, the all-12
/// polish of seeds 7, 8 and 10 did not converge; in runs of 300 it converges in 316–476).
pub const POLISH_SEGMENT: usize = 5;
/// Draws of a restart's kick before a start that cannot be simulated is kept as the run.
pub const KICK_DRAWS: usize = 8;

/// How to fit.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    pub solver: Settings,
    /// Runs after the first, each from a kicked copy of the best point so far.
    pub restarts: usize,
    pub seed: u64,
    /// Largest relative change of a parameter in a kick.
    pub kick: f64,
    /// The parameter kinds fitted (of every muscle).
    pub parameters: Vec<MuscleParameter>,
    /// Where the first run starts.
    pub start: Start,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            // 60 iterations a run: runs that need more are rarely the best, and the best one
            // is polished to convergence.
            solver: Settings {
                max_iterations: 60,
                ..Settings::default()
            },
            restarts: 8,
            seed: 1,
            kick: 0.15,
            parameters: MuscleParameter::ALL.to_vec(),
            start: Start::Model,
        }
    }
}

/// Progress, reported after every evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// The run under way (0 = the first), and how many runs there are so far: the first and the
    /// restarts, then one more for each polish run as it starts.
    pub run: usize,
    pub runs: usize,
    /// Whether the run under way is a polish run.
    pub polishing: bool,
    /// The best cost so far over all runs, and Σ|error %| over the fitted exercises there.
    pub best_cost: f64,
    pub best_total_abs_error_pct: f64,
}

/// How the iterations of a fit were spent: the first run, the restarts, the polish.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Phases {
    pub first_run_iterations: usize,
    pub restarts: usize,
    pub restart_iterations: usize,
    pub polish_runs: usize,
    pub polish_iterations: usize,
    /// The most iterations the polish may take.
    pub polish_budget: usize,
}

/// A finished fit: the model with the fitted values, and the simulations before and after (by
/// the thesis method, `Simulation`, or the static one, `StaticSimulation`).
#[derive(Clone, Debug)]
pub struct Fit<S = Simulation> {
    pub model: Model,
    pub variables: Vec<Variable>,
    /// Indices of the fitted exercises among the simulation's.
    pub fitted_exercises: Vec<usize>,
    pub initial: S,
    /// The rescaled start, when the fit took one.
    pub rescaling: Option<Rescaling>,
    pub fitted: S,
    /// The best run's outcome.
    pub outcome: Outcome,
    /// Every run's outcome, in order.
    pub runs: Vec<Outcome>,
    pub options: Options,
}

impl<S> Fit<S> {
    /// The iterations of each phase.
    pub fn phases(&self) -> Phases {
        let restarts = self.options.restarts.min(self.runs.len().saturating_sub(1));
        let sum = |runs: &[Outcome]| runs.iter().map(|r| r.iterations).sum();
        let first = self.runs.first().map_or(0, |r| r.iterations);
        let polish = self.runs.get(1 + restarts..).unwrap_or(&[]);
        Phases {
            first_run_iterations: first,
            restarts,
            restart_iterations: sum(self.runs.get(1..1 + restarts).unwrap_or(&[])),
            polish_runs: polish.len(),
            polish_iterations: sum(polish),
            polish_budget: POLISH_BUDGET * self.options.solver.max_iterations,
        }
    }

    pub fn iterations(&self) -> usize {
        self.runs.iter().map(|r| r.iterations).sum()
    }
    pub fn evaluations(&self) -> usize {
        self.runs.iter().map(|r| r.evaluations).sum()
    }
}

/// Fits the chosen parameters of every muscle to the exercises `fitted` (indices into
/// `targets`); all targets are simulated and reported.
pub fn fit(
    model: &Model,
    targets: &[Target],
    fitted: &[usize],
    gravity: bool,
    options: &Options,
    progress: &mut dyn FnMut(Progress),
) -> Result<Fit, SimulationError> {
    let initial = Simulation::run(model, targets, gravity)?;
    let vars = fitted_variables(model, options);
    // The posture families do not depend on the muscle parameters: traced once, each
    // evaluation re-finds the maxima along them. Every target is simulated in the objective
    // (its penalties watch them all); only the fitted ones have force residuals.
    let families = Simulation::families(model, targets, gravity)?;
    // The muscles' forces are tabulated over the lengths the families span, afresh for each
    // evaluation's parameters, to scan the families (docs/fit.md).
    let ranges = ForceTables::ranges(model, &families);
    let in_fit: Vec<bool> = (0..targets.len()).map(|i| fitted.contains(&i)).collect();
    let mut work = model.clone();
    let rescaling = match &options.start {
        Start::Model => None,
        Start::Rescaled(reference) => {
            let ratios = ratios(model, &initial, reference);
            set(&mut work, &vars, &start_values(model, &vars, &ratios));
            Some(Rescaling {
                ratios,
                simulation: Simulation::run_on(&work, &families, gravity)?,
                model: work.clone(),
            })
        }
    };
    let first = values(&work, &vars);
    let (outcome, runs) = search(
        &first,
        &vars,
        options,
        &mut |x| {
            set(&mut work, &vars, x);
            let exercises = evaluate(&work, &families, &ranges, gravity)?;
            let (r, j) = residuals(&work, &exercises, &in_fit, &vars);
            let error = fitted
                .iter()
                .map(|&i| crate::simulation::error_pct(&exercises[i]).abs())
                .sum();
            Ok((r, j, error))
        },
        progress,
    )?;
    set(&mut work, &vars, &outcome.x);
    let simulated = Simulation::run(&work, targets, gravity)?;
    Ok(Fit {
        model: work,
        variables: vars,
        fitted_exercises: fitted.to_vec(),
        initial,
        rescaling,
        fitted: simulated,
        outcome,
        runs,
        options: options.clone(),
    })
}

/// The variables of the parameter kinds `options` fits, of every muscle.
fn fitted_variables(model: &Model, options: &Options) -> Vec<Variable> {
    variables(model)
        .into_iter()
        .filter(|v| options.parameters.contains(&v.kind))
        .collect()
}

/// One evaluation of a fit's objective: residuals, Jacobian and Σ|error %| over the fitted
/// exercises, or why the model cannot be simulated there.
type Evaluation = Result<(DVector<f64>, DMatrix<f64>, f64), SimulationError>;

/// The runs of a fit from `first` (docs/method.md §7): the first run, the kicked restarts, and
/// the polish when the best run stopped on its iteration limit. The best outcome and every
/// run's; a point where the model cannot be simulated is a failed step, and when no evaluation
/// succeeds the fit fails with the first one's error.
fn search(
    first: &[f64],
    vars: &[Variable],
    options: &Options,
    evaluate: &mut dyn FnMut(&[f64]) -> Evaluation,
    progress: &mut dyn FnMut(Progress),
) -> Result<(Outcome, Vec<Outcome>), SimulationError> {
    let mut first_error: Option<SimulationError> = None;
    let (lo, hi): (Vec<f64>, Vec<f64>) = vars.iter().map(|v| (v.min, v.max)).unzip();
    let runs_total = 1 + options.restarts;
    let mut best: Option<Outcome> = None;
    let mut runs: Vec<Outcome> = Vec::with_capacity(runs_total + 1);
    let mut random = XorShift::new(options.seed);
    let mut best_error = f64::INFINITY;
    let mut solve = |start: &[f64], solver: Settings, run: usize, best_cost: f64| {
        let mut run_best = f64::INFINITY;
        minimize(start, &lo, &hi, solver, |x| {
            let (r, j, error) = match evaluate(x) {
                Ok(e) => e,
                Err(e) => {
                    first_error.get_or_insert(e);
                    return None;
                }
            };
            let cost = 0.5 * r.norm_squared();
            if cost < run_best.min(best_cost) {
                best_error = error;
            }
            run_best = run_best.min(cost);
            progress(Progress {
                run,
                runs: runs_total.max(run + 1),
                polishing: run >= runs_total,
                best_cost: best_cost.min(run_best),
                best_total_abs_error_pct: best_error,
            });
            Some((r, j))
        })
    };
    // The runs: the model's values (or the rescaled start), then the kicked restarts. A kick
    // whose start cannot be simulated (under the static method, a family no posture holds) is
    // drawn again, up to KICK_DRAWS times; its evaluation is counted in the run that follows.
    for run in 0..runs_total {
        let best_cost = best.as_ref().map_or(f64::INFINITY, |b| b.cost);
        let (mut draws, mut failed_evaluations) = (0, 0);
        let mut outcome = loop {
            draws += 1;
            let start: Vec<f64> = match &best {
                None => first.to_vec(),
                Some(b) => {
                    b.x.iter()
                        .zip(vars.iter())
                        .map(|(x, v)| {
                            (x * (1.0 + options.kick * random.symmetric())).clamp(v.min, v.max)
                        })
                        .collect()
                }
            };
            let outcome = solve(&start, options.solver, run, best_cost);
            let start_failed = outcome.iterations == 0 && !outcome.cost.is_finite();
            if best.is_none() || !start_failed || draws >= KICK_DRAWS {
                break outcome;
            }
            failed_evaluations += outcome.evaluations;
        };
        outcome.evaluations += failed_evaluations;
        runs.push(outcome.clone());
        if best.as_ref().is_none_or(|b| outcome.cost < b.cost) {
            best = Some(outcome);
        }
    }
    // When the best run stopped on its iteration limit, the polish: unkicked runs from where it
    // stopped, each of POLISH_SEGMENT times a run's iterations and starting its damping afresh,
    // until one converges or POLISH_BUDGET times a run's iterations are spent.
    let mut spent = 0;
    let budget = POLISH_BUDGET * options.solver.max_iterations;
    while let Some(b) = best.as_ref().filter(|b| !b.converged && spent < budget) {
        let mut solver = options.solver;
        solver.max_iterations =
            (POLISH_SEGMENT * options.solver.max_iterations).min(budget - spent);
        let outcome = solve(&b.x.clone(), solver, runs.len(), b.cost);
        spent += outcome.iterations.max(1);
        runs.push(outcome.clone());
        best = Some(outcome);
    }
    let best = best.expect("at least one run");
    if !best.cost.is_finite()
        && let Some(e) = first_error
    {
        return Err(e);
    }
    Ok((best, runs))
}

/// The fit under the static method: the same objective's shape and solver, each exercise's
/// force the largest static force over its traced family (`statics.rs`). The simulations
/// before and after are full static simulations (refined between the traced points).
pub fn fit_static(
    model: &Model,
    targets: &[Target],
    fitted: &[usize],
    gravity: bool,
    options: &Options,
    progress: &mut dyn FnMut(Progress),
) -> Result<Fit<StaticSimulation>, SimulationError> {
    let initial = StaticSimulation::run(model, targets, gravity)?;
    let vars = fitted_variables(model, options);
    let families = statics::families(model, targets, gravity)?;
    let mut hints = statics::Hints::new(&families);
    let in_fit: Vec<bool> = (0..targets.len()).map(|i| fitted.contains(&i)).collect();
    let mut work = model.clone();
    let first = values(&work, &vars);
    let (outcome, runs) = search(
        &first,
        &vars,
        options,
        &mut |x| {
            set(&mut work, &vars, x);
            let peaks = statics::peaks(&work, &families, &mut hints)?;
            let (r, j) = static_objective::residuals(&work, &peaks, &in_fit, &vars);
            let error = fitted
                .iter()
                .map(|&i| {
                    let p = &peaks[i];
                    ((p.posture.largest.force - p.target.force) / p.target.force * 100.0).abs()
                })
                .sum();
            Ok((r, j, error))
        },
        progress,
    )?;
    set(&mut work, &vars, &outcome.x);
    let simulated = StaticSimulation::run(&work, targets, gravity)?;
    Ok(Fit {
        model: work,
        variables: vars,
        fitted_exercises: fitted.to_vec(),
        initial,
        rescaling: None,
        fitted: simulated,
        outcome,
        runs,
        options: options.clone(),
    })
}

/// Every family's maximum with `model`'s parameters: one evaluation of the objective's forces.
fn evaluate(
    model: &Model,
    families: &[Family],
    ranges: &[(f64, f64)],
    gravity: bool,
) -> Result<Vec<ExerciseResult>, SimulationError> {
    let sim = Simulator::new(model, gravity).map_err(SimulationError::DefaultPose)?;
    let tables = ForceTables::new(model, ranges);
    Ok(families
        .iter()
        .map(|f| sim.maximum_with(f, tables.as_ref()))
        .collect::<Result<_, _>>()?)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A restart whose kicked start cannot be evaluated is drawn again: on r = x − 1 (one
    /// variable in [0.5, 2]) that fails wherever x > 1, every restart from the optimum x = 1 kicks
    /// upward half the time, and each still runs from a start that evaluates; the failed draws'
    /// evaluations are counted.
    #[test]
    fn a_kick_that_cannot_be_evaluated_is_drawn_again() {
        let vars = [Variable {
            muscle: 0,
            kind: MuscleParameter::OptimalFiberLength,
            min: 0.5,
            max: 2.0,
        }];
        let options = Options {
            restarts: 6,
            ..Options::default()
        };
        let (mut calls, mut failures) = (0, 0);
        let (best, runs) = search(
            &[0.8],
            &vars,
            &options,
            &mut |x| {
                calls += 1;
                if x[0] > 1.0 + 1e-12 {
                    failures += 1;
                    return Err(SimulationError::Exercise(
                        crate::exercise::ExerciseError::Static {
                            exercise: "elev_lo".into(),
                            reason: "no posture holds".into(),
                        },
                    ));
                }
                let r = DVector::from_element(1, x[0] - 1.0);
                let j = DMatrix::from_element(1, 1, 1.0);
                Ok((r, j, (x[0] - 1.0).abs() * 100.0))
            },
            &mut |_| {},
        )
        .unwrap();
        assert_eq!(runs.len(), 7);
        assert!(runs.iter().all(|r| r.cost.is_finite()), "{runs:?}");
        assert!(failures > 0, "no kick went upward");
        assert_eq!(runs.iter().map(|r| r.evaluations).sum::<usize>(), calls);
        assert!(best.cost < 1e-20);
    }
}
