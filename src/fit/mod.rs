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
//!
//! With `starts` above 1 the whole search runs again from further starts, each the model's
//! values with every parameter moved by a uniform random factor within ±START_SPREAD (each
//! start its own seeded stream), in parallel; the best is kept, and the spread of the others
//! shows which parameters the measurements leave free (`identifiability.rs`).

pub mod identifiability;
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
use identifiability::{Identifiability, Spreads, identifiability, spreads};
use nalgebra::{DMatrix, DVector};
use objective::{Variable, residuals, set, values, variables};
use rayon::prelude::*;
use rescale::{Rescaling, Start, ratios, start_values};
use std::sync::Mutex;

/// The polish's iteration budget, in multiples of a run's (seed 4's all-12 polish needs 1277).
pub const POLISH_BUDGET: usize = 40;
/// One polish run's iterations, in multiples of a run's: a run still going then is restarted
/// from where it stopped with its damping afresh (as one run of 1200 iterations, the all-12
/// polish of seeds 7, 8 and 10 did not converge; in runs of 300 it converges in 316–476).
pub const POLISH_SEGMENT: usize = 5;
/// Draws of a restart's kick before a start that cannot be simulated is kept as the run.
pub const KICK_DRAWS: usize = 8;
/// Largest relative change of a parameter in a further start's draw: twice a restart's kick,
/// so that the starts reach basins the restarts of one search do not.
pub const START_SPREAD: f64 = 0.3;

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
    /// Whole searches, the first from `start`, the others from draws around it (at least 1).
    pub starts: usize,
    /// Raised from another thread to stop the fit (its result is then
    /// `SimulationError::Interrupted`).
    pub interrupt: Interrupt,
}

/// A flag that stops a fit: once raised, every search ends at its next evaluation and the fit
/// returns `SimulationError::Interrupted` (the Python package raises it on Ctrl-C). It is not
/// part of what a fit computes, so any two compare equal.
#[derive(Clone, Debug, Default)]
pub struct Interrupt(Option<std::sync::Arc<std::sync::atomic::AtomicBool>>);

impl Interrupt {
    /// An interrupt raised through `flag`.
    pub fn new(flag: std::sync::Arc<std::sync::atomic::AtomicBool>) -> Interrupt {
        Interrupt(Some(flag))
    }

    pub fn raised(&self) -> bool {
        self.0
            .as_ref()
            .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
    }
}

impl PartialEq for Interrupt {
    fn eq(&self, _: &Self) -> bool {
        true
    }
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
            starts: 1,
            interrupt: Interrupt::default(),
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
    /// The best cost so far over all runs (of every start), and Σ|error %| over the fitted
    /// exercises there.
    pub best_cost: f64,
    pub best_total_abs_error_pct: f64,
    /// How many starts there are, and how many have finished.
    pub starts: usize,
    pub starts_done: usize,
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
    /// The best run's outcome (of the kept start).
    pub outcome: Outcome,
    /// Every run's outcome, in order (of the kept start).
    pub runs: Vec<Outcome>,
    pub options: Options,
    /// Every start's search, in order, and the one kept (the lowest cost; the first on a tie).
    pub starts: Vec<StartRun>,
    pub kept_start: usize,
    /// The parameters' spread over the starts near the best.
    pub spreads: Spreads,
    /// The combinations the residuals determine at the optimum.
    pub identifiability: Identifiability,
}

/// One start's whole search.
#[derive(Clone, Debug, PartialEq)]
pub struct StartRun {
    /// Its best run's outcome.
    pub outcome: Outcome,
    pub runs: Vec<Outcome>,
    /// Σ|error %| over the fitted exercises at its best point (the objective's evaluation).
    pub total_abs_error_pct: f64,
}

impl StartRun {
    pub fn iterations(&self) -> usize {
        self.runs.iter().map(|r| r.iterations).sum()
    }
    pub fn evaluations(&self) -> usize {
        self.runs.iter().map(|r| r.evaluations).sum()
    }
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

    /// Of the kept start.
    pub fn iterations(&self) -> usize {
        self.starts[self.kept_start].iterations()
    }
    pub fn evaluations(&self) -> usize {
        self.starts[self.kept_start].evaluations()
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
    progress: &(dyn Fn(Progress) + Sync),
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
    let evaluator = {
        let (base, vars, families, ranges, in_fit) = (&work, &vars, &families, &ranges, &in_fit);
        move || -> Evaluate<'_> {
            let mut work = base.clone();
            // Each start its own copy: a family keeps the interpolants its searches build, and
            // what a search finds depends (at rounding level) on which evaluation built them, so
            // sharing them would let one start's timing change another's result.
            let families = families.clone();
            Box::new(move |x: &[f64]| {
                set(&mut work, vars, x);
                let exercises = evaluate(&work, &families, ranges, gravity)?;
                let (r, j) = residuals(&work, &exercises, in_fit, vars);
                let error = fitted
                    .iter()
                    .map(|&i| crate::simulation::error_pct(&exercises[i]).abs())
                    .sum();
                Ok((r, j, error))
            })
        }
    };
    let searched = search_starts(&first, &vars, options, &evaluator, progress)?;
    let mut work = work.clone();
    set(&mut work, &vars, &searched.best().outcome.x);
    let simulated = Simulation::run(&work, targets, gravity)?;
    Ok(searched.into_fit(work, vars, fitted, initial, rescaling, simulated, options))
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

/// The objective's evaluation with its own working state (one per start).
type Evaluate<'a> = Box<dyn FnMut(&[f64]) -> Evaluation + 'a>;
/// A fresh evaluation of the objective for each start.
type Evaluator<'a> = dyn Fn() -> Evaluate<'a> + Sync + 'a;

/// The starts' searches with what they show: the spreads and the optimum's combinations.
struct Searched {
    starts: Vec<StartRun>,
    kept: usize,
    spreads: Spreads,
    identifiability: Identifiability,
}

impl Searched {
    fn best(&self) -> &StartRun {
        &self.starts[self.kept]
    }

    #[allow(clippy::too_many_arguments)]
    fn into_fit<S>(
        self,
        model: Model,
        variables: Vec<Variable>,
        fitted: &[usize],
        initial: S,
        rescaling: Option<Rescaling>,
        simulated: S,
        options: &Options,
    ) -> Fit<S> {
        let best = self.best().clone();
        Fit {
            model,
            variables,
            fitted_exercises: fitted.to_vec(),
            initial,
            rescaling,
            fitted: simulated,
            outcome: best.outcome,
            runs: best.runs,
            options: options.clone(),
            starts: self.starts,
            kept_start: self.kept,
            spreads: self.spreads,
            identifiability: self.identifiability,
        }
    }
}

/// The seed of start `k`'s stream: the fit's seed for the first, so that one start is the
/// search as it always was.
pub fn start_seed(seed: u64, k: usize) -> u64 {
    seed ^ (k as u64).wrapping_mul(0xD1B5_4A32_D192_ED03)
}

/// `options.starts` whole searches, the first from `first`, the others from draws around it,
/// run in parallel (each independent of the others and of the thread it runs on, so the
/// result does not depend on the thread count); the one with the lowest cost is kept (the
/// first on a tie), and the Jacobian the solver ended with at its optimum gives the singular
/// values `identifiability` reports. The fit fails when the first start finds no point that
/// can be simulated.
fn search_starts(
    first: &[f64],
    vars: &[Variable],
    options: &Options,
    evaluator: &Evaluator,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Searched, SimulationError> {
    let starts = options.starts.max(1);
    // (starts finished, best cost, Σ|error| there) over every start, for the progress.
    let shared = Mutex::new((0usize, f64::INFINITY, f64::NAN));
    let results: Vec<(StartRun, Option<SimulationError>)> = (0..starts)
        .into_par_iter()
        .map(|k| {
            let mut evaluate = evaluator();
            let from = if k == 0 {
                First::Point(first)
            } else {
                First::Drawn(first)
            };
            let report = |p: Progress| {
                let mut s = shared.lock().unwrap_or_else(|e| e.into_inner());
                if p.best_cost < s.1 {
                    s.1 = p.best_cost;
                    s.2 = p.best_total_abs_error_pct;
                }
                progress(Progress {
                    best_cost: s.1,
                    best_total_abs_error_pct: s.2,
                    starts,
                    starts_done: s.0,
                    ..p
                });
            };
            let result = search(
                from,
                start_seed(options.seed, k),
                vars,
                options,
                &mut *evaluate,
                &report,
            );
            shared.lock().unwrap_or_else(|e| e.into_inner()).0 += 1;
            result
        })
        .collect();
    if options.interrupt.raised() {
        return Err(SimulationError::Interrupted);
    }
    let mut runs = Vec::with_capacity(starts);
    let mut first_error = None;
    for (run, error) in results {
        if runs.is_empty() {
            first_error = error;
        }
        runs.push(run);
    }
    let mut kept = 0;
    for (k, run) in runs.iter().enumerate() {
        if run.outcome.cost < runs[kept].outcome.cost {
            kept = k;
        }
    }
    if !runs[kept].outcome.cost.is_finite()
        && let Some(e) = first_error
    {
        return Err(e);
    }
    let costs: Vec<f64> = runs.iter().map(|r| r.outcome.cost).collect();
    let points: Vec<Vec<f64>> = runs.iter().map(|r| r.outcome.x.clone()).collect();
    let spreads = spreads(&costs, &points);
    let best = &runs[kept].outcome;
    let identifiability = match &best.jacobian {
        Some(j) => identifiability(j, &best.x, vars),
        None => identifiability(&DMatrix::zeros(0, vars.len()), &best.x, vars),
    };
    Ok(Searched {
        starts: runs,
        kept,
        spreads,
        identifiability,
    })
}

/// Where a search's first run starts.
#[derive(Clone, Copy)]
enum First<'a> {
    /// Here.
    Point(&'a [f64]),
    /// At a draw around here, every parameter within ±START_SPREAD, drawn again (as a kick
    /// is) while it cannot be simulated.
    Drawn(&'a [f64]),
}

/// `x` with every variable moved by a uniform random factor within ±`spread`, kept in bounds.
fn kicked(x: &[f64], vars: &[Variable], spread: f64, random: &mut XorShift) -> Vec<f64> {
    x.iter()
        .zip(vars.iter())
        .map(|(x, v)| (x * (1.0 + spread * random.symmetric())).clamp(v.min, v.max))
        .collect()
}

/// The runs of one search (docs/method.md §7): the first run, the kicked restarts (drawn from
/// the stream of `seed`), and the polish when the best run stopped on its iteration limit. Its
/// best outcome and every run's; a point where the model cannot be simulated is a failed step,
/// and when no evaluation succeeds the first one's error comes with the (infinite-cost) result.
fn search(
    first: First,
    seed: u64,
    vars: &[Variable],
    options: &Options,
    evaluate: &mut dyn FnMut(&[f64]) -> Evaluation,
    progress: &dyn Fn(Progress),
) -> (StartRun, Option<SimulationError>) {
    let mut first_error: Option<SimulationError> = None;
    let (lo, hi): (Vec<f64>, Vec<f64>) = vars.iter().map(|v| (v.min, v.max)).unzip();
    let runs_total = 1 + options.restarts;
    let mut best: Option<Outcome> = None;
    let mut runs: Vec<Outcome> = Vec::with_capacity(runs_total + 1);
    let mut random = XorShift::new(seed);
    let mut best_error = f64::INFINITY;
    let mut solve = |start: &[f64], solver: Settings, run: usize, best_cost: f64| {
        let mut run_best = f64::INFINITY;
        minimize(start, &lo, &hi, solver, |x| {
            if options.interrupt.raised() {
                return None;
            }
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
                starts: 1,
                starts_done: 0,
            });
            Some((r, j))
        })
    };
    // The runs: the first (from the model's values, the rescaled start or a draw), then the
    // kicked restarts. A draw whose start cannot be simulated (under the static method, a
    // family no posture holds) is drawn again, up to KICK_DRAWS times; its evaluation is
    // counted in the run that follows.
    for run in 0..runs_total {
        if run > 0 && options.interrupt.raised() {
            break;
        }
        let best_cost = best.as_ref().map_or(f64::INFINITY, |b| b.cost);
        let (mut draws, mut failed_evaluations) = (0, 0);
        let mut outcome = loop {
            draws += 1;
            let (start, drawn) = match (&best, first) {
                (None, First::Point(x)) => (x.to_vec(), false),
                (None, First::Drawn(x)) => (kicked(x, vars, START_SPREAD, &mut random), true),
                (Some(b), _) => (kicked(&b.x, vars, options.kick, &mut random), true),
            };
            let outcome = solve(&start, options.solver, run, best_cost);
            let start_failed = outcome.iterations == 0 && !outcome.cost.is_finite();
            if !drawn || !start_failed || draws >= KICK_DRAWS {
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
    while let Some(b) = best
        .as_ref()
        .filter(|b| !b.converged && spent < budget && !options.interrupt.raised())
    {
        let mut solver = options.solver;
        solver.max_iterations =
            (POLISH_SEGMENT * options.solver.max_iterations).min(budget - spent);
        let outcome = solve(&b.x.clone(), solver, runs.len(), b.cost);
        spent += outcome.iterations.max(1);
        runs.push(outcome.clone());
        best = Some(outcome);
    }
    let best = best.expect("at least one run");
    let error = (!best.cost.is_finite()).then_some(first_error).flatten();
    (
        StartRun {
            outcome: best,
            runs,
            total_abs_error_pct: best_error,
        },
        error,
    )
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
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Fit<StaticSimulation>, SimulationError> {
    let initial = StaticSimulation::run(model, targets, gravity)?;
    let vars = fitted_variables(model, options);
    let families = statics::families(model, targets, gravity)?;
    let in_fit: Vec<bool> = (0..targets.len()).map(|i| fitted.contains(&i)).collect();
    let first = values(model, &vars);
    let evaluator = {
        let (vars, families, in_fit) = (&vars, &families, &in_fit);
        move || -> Evaluate<'_> {
            let mut work = model.clone();
            let mut hints = statics::Hints::new(families);
            Box::new(move |x: &[f64]| {
                set(&mut work, vars, x);
                let peaks = statics::peaks(&work, families, &mut hints)?;
                let (r, j) = static_objective::residuals(&work, &peaks, in_fit, vars);
                let error = fitted
                    .iter()
                    .map(|&i| {
                        let p = &peaks[i];
                        ((p.posture.largest.force - p.target.force) / p.target.force * 100.0).abs()
                    })
                    .sum();
                Ok((r, j, error))
            })
        }
    };
    let searched = search_starts(&first, &vars, options, &evaluator, progress)?;
    let mut work = model.clone();
    set(&mut work, &vars, &searched.best().outcome.x);
    let simulated = StaticSimulation::run(&work, targets, gravity)?;
    Ok(searched.into_fit(work, vars, fitted, initial, None, simulated, options))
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
    Ok(crate::parallel::try_map(families, |f| {
        sim.maximum_with(f, tables.as_ref())
    })?)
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
        let (best, error) = search(
            First::Point(&[0.8]),
            options.seed,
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
            &|_| {},
        );
        assert!(error.is_none());
        let runs = &best.runs;
        assert_eq!(runs.len(), 7);
        assert!(runs.iter().all(|r| r.cost.is_finite()), "{runs:?}");
        assert!(failures > 0, "no kick went upward");
        assert_eq!(runs.iter().map(|r| r.evaluations).sum::<usize>(), calls);
        assert!(best.outcome.cost < 1e-20);
    }

    /// A known answer: residuals that see x₀ and x₁ only through their product (and x₂ by
    /// itself). Every start reaches zero cost, so all are near the best; they agree on x₂ and on
    /// x₀x₁ but not on x₀ or x₁ apart, which are flagged; at the optimum exactly one combination,
    /// (ln x₀ − ln x₁)/√2, is undetermined.
    #[test]
    fn a_product_of_two_parameters_is_found_undetermined() {
        let var = |muscle| Variable {
            muscle,
            kind: MuscleParameter::OptimalFiberLength,
            min: 0.1,
            max: 10.0,
        };
        let vars = [var(0), var(1), var(2)];
        let options = Options {
            restarts: 0,
            starts: 8,
            ..Options::default()
        };
        let evaluator = || -> Evaluate<'static> {
            Box::new(|x: &[f64]| {
                let r = DVector::from_vec(vec![x[0] * x[1] - 2.0, x[2] - 3.0]);
                let j = DMatrix::from_row_slice(2, 3, &[x[1], x[0], 0.0, 0.0, 0.0, 1.0]);
                Ok((r, j, 0.0))
            })
        };
        let s = search_starts(&[1.0, 1.0, 1.0], &vars, &options, &evaluator, &|_| {}).unwrap();
        assert_eq!(s.starts.len(), 8);
        assert_eq!(s.spreads.near_best.len(), 8, "{:?}", s.starts);
        for run in &s.starts {
            let x = &run.outcome.x;
            assert!(
                (x[0] * x[1] - 2.0).abs() < 1e-6 && (x[2] - 3.0).abs() < 1e-6,
                "{x:?}"
            );
        }
        let determined: Vec<bool> = s
            .spreads
            .parameters
            .iter()
            .map(|p| p.determined())
            .collect();
        assert_eq!(determined, [false, false, true]);
        let id = &s.identifiability;
        assert_eq!(id.off_bound, [0, 1, 2]);
        assert_eq!(id.determined, 2);
        let null = &id.undetermined[0].components;
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert_eq!(null.len(), 2, "{null:?}");
        assert!((null[0].1.abs() - h).abs() < 1e-9 && (null[1].1.abs() - h).abs() < 1e-9);
        assert!(null[0].1 * null[1].1 < 0.0, "opposite signs: {null:?}");
    }
}
