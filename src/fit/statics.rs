//! The static method's forces as the fit sees them (docs/fit.md, the static method): each
//! exercise's largest static force over the points of its traced family, with the least-effort
//! pattern there and the derivatives of both in every Lom and Lst.
//!
//! The equilibrium at each traced point depends on the posture alone, so it is built once per
//! fit; an evaluation re-solves the muscles' force ranges, and the largest-force programme only
//! where its bound from the previous evaluation's multipliers can beat the best (`Hints`,
//! `bound.rs`). The force is
//! the maximum over the traced points, not refined between them as `simulate` does: a traced
//! point is generically not a change of the programme's optimal vertex, so the held posture's
//! derivatives are exact there, where the refined maximum sits on such a change (a kink in the
//! parameters). The maximum over points has kinks only where the best point changes; the
//! restarts get past them (docs/fit.md has the figures, and the refined forces' difference).

use crate::exercise::statics::StaticPosture;
use crate::exercise::statics::bound;
use crate::exercise::statics::equilibrium::Equilibrium;
use crate::exercise::statics::programme::{self, Largest, Pattern};
use crate::exercise::statics::sensitivity::{self, BoundDerivatives};
use crate::exercise::{ExerciseError, Simulator};
use crate::format::targets::Target;
use crate::model::Model;
use crate::muscle::FibreAtForce;
use crate::simulation::SimulationError;
use nalgebra::DMatrix;
use rayon::prelude::*;

/// One exercise's traced family with the equilibrium at each point (none where a path's end is
/// inside its obstacle or the programme cannot be set up).
#[derive(Clone, Debug)]
pub struct StaticFamily {
    pub target: Target,
    /// The traced postures, rad.
    pub postures: Vec<Vec<f64>>,
    pub points: Vec<Option<Equilibrium>>,
}

/// The families of `targets` and their equilibria, each protocol's stabilised joints held.
pub fn families(
    model: &Model,
    targets: &[Target],
    gravity: bool,
) -> Result<Vec<StaticFamily>, SimulationError> {
    let sim = Simulator::new(model, gravity).map_err(SimulationError::DefaultPose)?;
    crate::parallel::try_map(targets, |t| {
        let family = sim.traced(t)?;
        let protocol = family.protocol;
        let stabilised = &model.protocols[protocol].stabilised;
        let points = family
            .trace
            .points
            .iter()
            .map(|p| sim.equilibrium_at(protocol, stabilised, &p.q).ok())
            .collect();
        Ok(StaticFamily {
            target: t.clone(),
            postures: family.trace.points.iter().map(|p| p.q.clone()).collect(),
            points,
        })
    })
}

/// An exercise's best traced point with `model`'s parameters.
#[derive(Clone, Debug)]
pub struct Peak {
    pub target: Target,
    /// The traced point.
    pub point: usize,
    pub posture: StaticPosture,
    pub pattern: Pattern,
    /// Per muscle, the fibre at the pattern's force.
    pub fibres: Vec<FibreAtForce>,
    pub bounds: Vec<BoundDerivatives>,
    /// dF*/dp per parameter (2k Lom, 2k + 1 Lst of muscle k).
    pub force_derivatives: Vec<f64>,
    /// dF_m/dp of the pattern: row m, column p.
    pub pattern_derivatives: DMatrix<f64>,
}

impl Peak {
    /// Muscle `i`'s share of its force range, (F_i − P_i)/(A_i − P_i): the activation where
    /// the force is linear in it (a rigid tendon), and what the least-effort pattern minimises.
    pub fn share(&self, i: usize) -> f64 {
        let b = &self.posture.bounds;
        (self.pattern.muscle_forces[i] - b.passive[i]) / programme::span(b, i)
    }
}

/// Per family and traced point, the multipliers of its last solved programme: they bound the
/// point's force under new parameters, so a scan solves only the points that can be best
/// (`bound.rs`).
#[derive(Clone, Debug)]
pub struct Hints {
    largest: Vec<Vec<Option<Largest>>>,
    /// Per family and point, the multipliers that proved it infeasible when last solved.
    infeasible: Vec<Vec<Option<Vec<f64>>>>,
}

impl Hints {
    /// No multipliers yet for any point of `families`.
    pub fn new(families: &[StaticFamily]) -> Hints {
        Hints {
            largest: families
                .iter()
                .map(|f| vec![None; f.points.len()])
                .collect(),
            infeasible: families
                .iter()
                .map(|f| vec![None; f.points.len()])
                .collect(),
        }
    }
}

/// Every family's peak with `model`'s parameters, `hints` kept for the next call.
pub fn peaks(
    model: &Model,
    families: &[StaticFamily],
    hints: &mut Hints,
) -> Result<Vec<Peak>, SimulationError> {
    // As `crate::parallel::try_map`, each family with its own multipliers.
    let peaks: Vec<_> = families
        .par_iter()
        .zip(hints.largest.par_iter_mut())
        .zip(hints.infeasible.par_iter_mut())
        .map(|((f, h), i)| peak(model, f, h, i))
        .collect();
    peaks.into_iter().collect()
}

fn peak(
    model: &Model,
    family: &StaticFamily,
    hints: &mut [Option<Largest>],
    infeasible: &mut [Option<Vec<f64>>],
) -> Result<Peak, SimulationError> {
    let exercise = &family.target.exercise;
    let failed = |reason: String| {
        SimulationError::Exercise(ExerciseError::Static {
            exercise: exercise.clone(),
            reason,
        })
    };
    // The equilibria are borrowed for the scan; the best point's programme is built once.
    let points: Vec<Option<&Equilibrium>> = family.points.iter().map(Option::as_ref).collect();
    let scan = bound::scan(model, &points, hints, infeasible);
    let best = scan.best.map(|b| {
        let k = b.point;
        (
            k,
            b.posture(&family.postures[k], points[k].expect("a solved point")),
        )
    });
    let first_error = scan.first_error;
    let Some((point, posture)) = best else {
        return Err(failed(first_error.map_or_else(
            || "no traced posture of the family has a static equilibrium".to_string(),
            |e| e.to_string(),
        )));
    };
    let eq = &posture.equilibrium;
    let pattern = programme::least_effort(eq, &posture.bounds, &posture.largest)
        .map_err(|e| failed(e.to_string()))?;
    let bounds = sensitivity::bound_derivatives(model, eq);
    let force_derivatives = sensitivity::largest_derivatives(&posture.largest, &bounds);
    let pattern_derivatives = sensitivity::pattern_derivatives(
        eq,
        &posture.bounds,
        &pattern,
        &bounds,
        &posture.largest,
        &force_derivatives,
    );
    let fibres = sensitivity::fibres(model, eq, &pattern);
    Ok(Peak {
        target: family.target.clone(),
        point,
        posture,
        pattern,
        fibres,
        bounds,
        force_derivatives,
        pattern_derivatives,
    })
}
