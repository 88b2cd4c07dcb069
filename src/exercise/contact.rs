//! The constraint surfaces' forces at an exercise's posture: the thorax's normal force on each
//! scapular contact point under the exercise's muscle forces (and gravity when included).
//!
//! The scapulothoracic constraint is bilateral (docs/method.md §2), so it may pull as well as push;
//! a negative force is where a real scapula would lift off the thorax (winging), and the
//! reported maximum relies on the thorax holding it there.

use super::{ExerciseError, ExerciseResult, Simulator};
use crate::dynamics::mass_matrix::gravity_forces;

impl Simulator<'_> {
    /// The normal force (N, positive pushing) on every contact point of the model's
    /// constraints, in their order, at `result`'s posture and muscle forces.
    pub fn contact_forces(&self, result: &ExerciseResult) -> Result<Vec<f64>, ExerciseError> {
        let m = self.model;
        let protocol =
            m.protocol_index(&result.protocol)
                .ok_or_else(|| ExerciseError::NoProtocol {
                    exercise: result.exercise.clone(),
                    protocol: result.protocol.clone(),
                })?;
        let (frames, paths, app) =
            self.mechanics_at(protocol, &result.coordinates)
                .map_err(|source| ExerciseError::Apparatus {
                    exercise: result.exercise.clone(),
                    source,
                })?;
        // τ = Σ F_m·r_m, r = −∂L/∂q.
        let mut tau = if self.gravity {
            gravity_forces(m, &frames, &self.chains).as_slice().to_vec()
        } else {
            vec![0.0; m.coordinates.len()]
        };
        for (i, muscle) in result.muscles.iter().enumerate() {
            for (t, r) in tau.iter_mut().zip(paths.moment_arms_of(i)) {
                *t += muscle.state.force * r;
            }
        }
        Ok(app.contact_forces(&self.solver.gradient_norms(m, &frames), &tau))
    }
}
