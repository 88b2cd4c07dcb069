//! A set of target exercises by the static method (docs/method.md §8): each one's maximal
//! static force along its family, with the least-effort pattern there. `report::statics` turns it
//! into tables and JSON.

use crate::exercise::Simulator;
use crate::exercise::statics::StaticResult;
use crate::format::targets::Target;
use crate::model::{CoordinateIndex, Model};
use crate::simulation::SimulationError;

#[derive(Clone, Debug)]
pub struct StaticSimulation {
    pub model: String,
    pub exercises: Vec<StaticResult>,
    /// Rest: the default pose with the constraints solved, rad.
    pub rest: Vec<f64>,
}

impl StaticSimulation {
    /// Simulates every target (in the file's order), each protocol's stabilised joints held.
    pub fn run(
        model: &Model,
        targets: &[Target],
        gravity: bool,
    ) -> Result<StaticSimulation, SimulationError> {
        let sim = Simulator::new(model, gravity).map_err(SimulationError::DefaultPose)?;
        let exercises = crate::parallel::try_map(targets, |t| {
            let family = sim.traced(t)?;
            let stabilised = &model.protocols[family.protocol].stabilised;
            sim.static_maximum(&family, stabilised)
        })?;
        Ok(StaticSimulation {
            model: model.name.clone(),
            exercises,
            rest: sim.solver.default_pose.clone(),
        })
    }

    /// The scapula's coordinates (those of the joint whose child holds the contact points) and
    /// their values at rest.
    pub fn scapula(&self, model: &Model) -> Vec<(CoordinateIndex, f64)> {
        model
            .contact_joint_coordinates()
            .into_iter()
            .map(|c| (c, self.rest[c]))
            .collect()
    }

    /// Σ |error %|.
    pub fn total_abs_error_pct(&self) -> f64 {
        self.exercises.iter().map(|e| error_pct(e).abs()).sum()
    }
}

/// (force − target)/target·100, signed.
pub fn error_pct(e: &StaticResult) -> f64 {
    (e.force() - e.target.force) / e.target.force * 100.0
}
