//! The static equilibrium of the girdle at one posture (docs/method.md §8): for each coordinate
//! neither fixed nor in a stabilised joint,
//!
//! Σ_m F_m·r_m,q + Σ_c n_c·(J_cᵀν_c)_q + F·(J_appᵀe)_q + τ_gravity,q = 0,
//!
//! linear in the muscle forces F_m, the thorax's normal forces n_c on the scapular contact points
//! (along the ellipsoid's outward normal ν_c) and the exercise force F (the apparatus pushing the
//! arm against the effort direction e along the humeral axis). The rows of the other coordinates
//! give the reactions that hold them: the stabilised joints' moments are what the unmodelled
//! rotator cuff and deltoid supply.

use crate::dynamics::mass_matrix::{gravity_forces, point_jacobian};
use crate::exercise::Simulator;
use crate::format::document::Effort;
use crate::kinematics::Frames;
use crate::model::{CoordinateIndex, JointIndex, Model, Protocol};
use crate::path::MusclePaths;

/// The generalized forces per unit of each unknown, on every coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct Columns {
    /// Per muscle: its moment arms r = −∂L/∂q (N·m per N of tension).
    pub muscles: Vec<Vec<f64>>,
    /// Per contact point: J_cᵀν_c (N·m per N of normal force).
    pub contacts: Vec<Vec<f64>>,
    /// J_appᵀ·(−s·axis), s = +1 distal, −1 proximal (N·m per N of exercise force).
    pub apparatus: Vec<f64>,
    /// Gravity's generalized forces (zero when gravity is off), N·m.
    pub gravity: Vec<f64>,
}

/// The equilibrium at one posture: the columns, and which coordinates it balances.
#[derive(Clone, Debug, PartialEq)]
pub struct Equilibrium {
    pub columns: Columns,
    /// The coordinates whose equilibrium the unknowns must meet, in order.
    pub free: Vec<CoordinateIndex>,
    /// The stabilised joints' coordinates, whose reactions are reported.
    pub stabilised: Vec<CoordinateIndex>,
    /// The muscles' musculotendon lengths, m.
    pub lengths: Vec<f64>,
}

/// The coordinates the protocol holds (its fixed and the model's locked ones) and those of the
/// `stabilised` joints, each sorted.
pub fn held(
    model: &Model,
    protocol: &Protocol,
    stabilised: &[JointIndex],
) -> (Vec<CoordinateIndex>, Vec<CoordinateIndex>) {
    let fixed = model.held_coordinates(protocol);
    let mut stabilised: Vec<CoordinateIndex> = stabilised
        .iter()
        .flat_map(|&j| model.joints[j].rotations.iter().map(|r| r.coordinate))
        .filter(|c| !fixed.contains(c))
        .collect();
    stabilised.sort_unstable();
    stabilised.dedup();
    (fixed, stabilised)
}

impl Equilibrium {
    /// The equilibrium of `protocol` at the posture of `frames` and `paths` (up to date, with
    /// moment arms), the `stabilised` joints held.
    pub fn new(
        sim: &Simulator,
        frames: &Frames,
        paths: &MusclePaths,
        protocol: &Protocol,
        stabilised: &[JointIndex],
    ) -> Option<Equilibrium> {
        let (model, solver, chains) = (sim.model, &sim.solver, &sim.chains);
        let n = model.coordinates.len();
        let (rows, norms) = (
            solver.residuals_and_jacobian(model, frames).1,
            solver.gradient_norms(model, frames),
        );
        // ∂g/∂q = |∂g/∂x|·ν_cᵀJ_c, so J_cᵀν_c is the constraint row over its gradient's norm.
        let contacts = rows
            .iter()
            .zip(&norms)
            .map(|(row, norm)| row.iter().map(|v| v / norm).collect())
            .collect();
        let b = protocol.apparatus.body;
        let p = frames.point(b, &protocol.apparatus.location);
        let centre = frames.origin[model.joints[protocol.humeral_joint].child];
        let axis = (p - centre).try_normalize(0.0)?;
        let sense = match protocol.effort {
            Effort::Distal => 1.0,
            Effort::Proximal => -1.0,
        };
        let apparatus = point_jacobian(frames, chains, b, &p, n)
            .iter()
            .map(|c| -sense * axis.dot(c))
            .collect();
        let gravity = if sim.gravity {
            gravity_forces(model, frames, chains).as_slice().to_vec()
        } else {
            vec![0.0; n]
        };
        let (fixed, stabilised) = held(model, protocol, stabilised);
        let free = (0..n)
            .filter(|c| !fixed.contains(c) && !stabilised.contains(c))
            .collect();
        Some(Equilibrium {
            columns: Columns {
                muscles: (0..model.muscles.len())
                    .map(|i| paths.moment_arms_of(i).to_vec())
                    .collect(),
                contacts,
                apparatus,
                gravity,
            },
            free,
            stabilised,
            lengths: paths.lengths.clone(),
        })
    }

    /// The generalized force on coordinate `q` of muscle forces `forces`, contact forces
    /// `contacts` and exercise force `force`, gravity included: zero where it balances.
    pub fn residual(
        &self,
        q: CoordinateIndex,
        forces: &[f64],
        contacts: &[f64],
        force: f64,
    ) -> f64 {
        let c = &self.columns;
        let muscles: f64 = forces.iter().zip(&c.muscles).map(|(f, r)| f * r[q]).sum();
        let normal: f64 = contacts
            .iter()
            .zip(&c.contacts)
            .map(|(n, j)| n * j[q])
            .sum();
        muscles + normal + force * c.apparatus[q] + c.gravity[q]
    }
}
