//! The simulation of a set of target exercises: each one's maximal-force posture and force, and
//! the thorax's force on the scapular contact points there. `report` turns it into tables, JSON
//! and CSV; `fit` runs it inside its objective.

use crate::exercise::{ExerciseError, ExerciseResult, Family, Simulator};
use crate::format::document::Method;
use crate::format::targets::Target;
use crate::kinematics::ConstraintError;
use crate::model::Model;

/// The result of simulating every target.
#[derive(Clone, Debug)]
pub struct Simulation {
    pub model: String,
    pub exercises: Vec<ExerciseResult>,
    /// Per exercise, the normal force (N, positive pushing) on each contact point of the
    /// model's constraints (src/exercise/contact.rs).
    pub contacts: Vec<Vec<f64>>,
}

impl Simulation {
    /// Simulates every target (in the file's order; the exercises are independent and run in
    /// parallel, each the same whatever thread it runs on).
    pub fn run(
        model: &Model,
        targets: &[Target],
        gravity: bool,
    ) -> Result<Simulation, SimulationError> {
        Self::run_on(model, &Self::families(model, targets, gravity)?, gravity)
    }

    /// The traced posture families of `targets` (geometry only: they hold for any muscle
    /// parameters of this model).
    pub fn families(
        model: &Model,
        targets: &[Target],
        gravity: bool,
    ) -> Result<Vec<Family>, SimulationError> {
        let sim = Simulator::new(model, gravity).map_err(SimulationError::DefaultPose)?;
        Ok(crate::parallel::try_map(targets, |t| sim.family(t))?)
    }

    /// Simulates every family's exercise with `model`'s muscle parameters; the same as
    /// [`Simulation::run`] on the families' targets when `model` has the geometry they were
    /// traced with.
    pub fn run_on(
        model: &Model,
        families: &[Family],
        gravity: bool,
    ) -> Result<Simulation, SimulationError> {
        let sim = Simulator::new(model, gravity).map_err(SimulationError::DefaultPose)?;
        let exercises = crate::parallel::try_map(families, |f| sim.maximum(f))?;
        let contacts = exercises
            .iter()
            .map(|e| sim.contact_forces(e))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Simulation {
            model: model.name.clone(),
            exercises,
            contacts,
        })
    }

    /// Σ |error %| (the thesis's TOTAL row).
    pub fn total_abs_error_pct(&self) -> f64 {
        self.exercises.iter().map(|e| error_pct(e).abs()).sum()
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    #[error("the model's default pose: {0}")]
    DefaultPose(ConstraintError),
    #[error(transparent)]
    Exercise(#[from] ExerciseError),
    /// A fit stopped by its `Interrupt`.
    #[error("interrupted")]
    Interrupted,
}

/// (constraint, point) names of every contact point, in the order of `Simulation::contacts`.
pub fn contact_points(model: &Model) -> impl Iterator<Item = (&str, &str)> {
    model.constraints.iter().flat_map(|c| {
        c.points
            .iter()
            .map(move |p| (c.name.as_str(), p.name.as_str()))
    })
}

/// (force − target)/target·100, signed.
pub fn error_pct(e: &ExerciseResult) -> f64 {
    (e.force - e.target.force) / e.target.force * 100.0
}

/// The exercise method of a run over `targets`: `chosen`, else their protocols' one (the
/// thesis's when they name none); when the protocols differ, which ones use which.
pub fn method_of(
    model: &Model,
    targets: &[Target],
    chosen: Option<Method>,
) -> Result<Method, String> {
    if let Some(m) = chosen {
        return Ok(m);
    }
    let mut methods: Vec<(Method, &str)> = Vec::new();
    for t in targets {
        if let Some(p) = model.protocols.iter().find(|p| p.name == t.protocol)
            && !methods.iter().any(|(m, _)| *m == p.method)
        {
            methods.push((p.method, &p.name));
        }
    }
    match methods.as_slice() {
        [] => Ok(Method::default()),
        [(m, _)] => Ok(*m),
        many => Err(format!(
            "the targets' protocols use different methods ({})",
            many.iter()
                .map(|(m, p)| format!("'{p}' {}", m.name()))
                .collect::<Vec<_>>()
                .join(", ")
        )),
    }
}
