//! The exercise (apparatus) force at a pose: the KKT solve of docs/method.md §5 and the gains
//! g_m = ∂F/∂F_m, which make the force linear in the muscle forces: F = Σ g_m F_m (+ gravity).

use super::mass_matrix::{angular_jacobian, gravity_forces, mass_matrix, point_jacobian};
use crate::format::document::Effort;
use crate::kinematics::{Chains, ConstraintSolver, Frames};
use crate::model::{Model, Protocol};
use nalgebra::{DMatrix, DVector, Vector3};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ApparatusError {
    #[error(
        "protocol '{0}': the held motions are degenerate at this pose (the KKT matrix is singular)"
    )]
    Singular(String),
}

/// The factored KKT system of one protocol at one pose.
#[derive(Debug, Clone)]
pub struct Apparatus {
    n: usize,
    /// Index of the apparatus row among the constraint rows.
    row: usize,
    lu: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    /// +1 when the effort is distal (along the humeral axis), −1 when proximal.
    sense: f64,
    /// y = K⁻¹ [0; e_apparatus]: the force's sensitivity to generalized forces is sense·y[..n].
    sensitivity: DVector<f64>,
    /// The humeral axis, ground frame, unit.
    pub axis: Vector3<f64>,
}

impl Apparatus {
    /// Builds and factors the KKT matrix for `protocol` at `frames`.
    pub fn new(
        model: &Model,
        solver: &ConstraintSolver,
        frames: &Frames,
        chains: &Chains,
        protocol: &Protocol,
    ) -> Result<Self, ApparatusError> {
        let n = model.coordinates.len();
        let mut rows: Vec<Vec<f64>> = solver.residuals_and_jacobian(model, frames).1;
        // Held coordinates: the protocol's and the locked ones.
        for c in model.held_coordinates(protocol) {
            let mut r = vec![0.0; n];
            r[c] = 1.0;
            rows.push(r);
        }
        let b = protocol.apparatus.body;
        let p = frames.point(b, &protocol.apparatus.location);
        let centre = frames.origin[model.joints[protocol.humeral_joint].child];
        let axis = (p - centre)
            .try_normalize(0.0)
            .ok_or_else(|| ApparatusError::Singular(protocol.name.clone()))?;
        let jp = point_jacobian(frames, chains, b, &p, n);
        let row = rows.len();
        rows.push(jp.iter().map(|c| axis.dot(c)).collect());
        let jw = angular_jacobian(frames, chains, b, n);
        rows.push(jw.iter().map(|c| axis.dot(c)).collect());
        let m = mass_matrix(model, frames, chains);
        let k = n + rows.len();
        let mut kkt = DMatrix::zeros(k, k);
        kkt.view_mut((0, 0), (n, n)).copy_from(&m);
        for (i, r) in rows.iter().enumerate() {
            for (j, &v) in r.iter().enumerate() {
                kkt[(n + i, j)] = v;
                kkt[(j, n + i)] = v;
            }
        }
        let lu = kkt.lu();
        let mut e = DVector::zeros(k);
        e[n + row] = 1.0;
        let sensitivity = lu
            .solve(&e)
            .ok_or_else(|| ApparatusError::Singular(protocol.name.clone()))?;
        if !sensitivity.iter().all(|v| v.is_finite()) {
            return Err(ApparatusError::Singular(protocol.name.clone()));
        }
        let sense = match protocol.effort {
            Effort::Distal => 1.0,
            Effort::Proximal => -1.0,
        };
        Ok(Apparatus {
            n,
            row,
            lu,
            sense,
            sensitivity,
            axis,
        })
    }

    /// The exercise force (N, positive in the protocol's effort direction) of generalized forces
    /// `tau`: F = sense·λ_apparatus.
    pub fn force(&self, tau: &[f64]) -> f64 {
        self.sense
            * self
                .sensitivity
                .rows(0, self.n)
                .iter()
                .zip(tau)
                .map(|(s, t)| s * t)
                .sum::<f64>()
    }

    /// The gain of a muscle with moment arms `r` (m): its contribution to F per newton of
    /// tension.
    pub fn gain(&self, moment_arms: &[f64]) -> f64 {
        self.force(moment_arms)
    }

    /// q̈ and the multipliers for generalized forces `tau`.
    pub fn solve(&self, tau: &[f64]) -> (DVector<f64>, DVector<f64>) {
        let k = self.lu.l().nrows();
        let mut rhs = DVector::zeros(k);
        for (i, t) in tau.iter().enumerate() {
            rhs[i] = *t;
        }
        let x = self.lu.solve(&rhs).expect("factored");
        (
            x.rows(0, self.n).into_owned(),
            x.rows(self.n, k - self.n).into_owned(),
        )
    }

    /// The normal force (N) the constraint surface exerts on each contact point under
    /// generalized forces `tau`, positive pushing the point out of the surface; negative where
    /// the bilateral constraint has to pull. `gradient_norms` are the contact rows' |∂g/∂x|
    /// (`ConstraintSolver::gradient_norms`): the constraint force on a point is −λ·∂g/∂x, and
    /// ∂g/∂x points out of the ellipsoid.
    pub fn contact_forces(&self, gradient_norms: &[f64], tau: &[f64]) -> Vec<f64> {
        let (_, multipliers) = self.solve(tau);
        gradient_norms
            .iter()
            .zip(multipliers.iter())
            .map(|(norm, lambda)| -lambda * norm)
            .collect()
    }

    /// The exercise force that gravity alone produces (to add when gravity is included).
    pub fn gravity_force(&self, model: &Model, frames: &Frames, chains: &Chains) -> f64 {
        self.force(gravity_forces(model, frames, chains).as_slice())
    }

    /// Index of the apparatus multiplier among the multipliers.
    pub fn apparatus_row(&self) -> usize {
        self.row
    }
}
