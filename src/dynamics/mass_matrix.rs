//! The joint-space mass matrix M(q) = Σ_b m_b J_vᵀJ_v + J_ωᵀ I_b J_ω (point masses included), and
//! the generalized gravity forces.

use crate::kinematics::{Chains, Frames};
use crate::model::{BodyIndex, Model};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Columns of ∂x/∂q for a point `x` (ground) on body `b`: ω_j × (x − c_j) for the joints between
/// the ground and `b`, zero for the rest.
pub fn point_jacobian(
    frames: &Frames,
    chains: &Chains,
    b: BodyIndex,
    x: &Vector3<f64>,
    n: usize,
) -> Vec<Vector3<f64>> {
    let mut j = vec![Vector3::zeros(); n];
    for &c in &chains.coordinates[b] {
        j[c] = frames.point_velocity(c, x);
    }
    j
}

/// Columns of the angular velocity of body `b` per unit q̇_j.
pub fn angular_jacobian(
    frames: &Frames,
    chains: &Chains,
    b: BodyIndex,
    n: usize,
) -> Vec<Vector3<f64>> {
    let mut j = vec![Vector3::zeros(); n];
    for &c in &chains.coordinates[b] {
        j[c] = frames.axis[c];
    }
    j
}

/// M(q) at `frames`.
pub fn mass_matrix(model: &Model, frames: &Frames, chains: &Chains) -> DMatrix<f64> {
    let n = model.coordinates.len();
    let mut m = DMatrix::zeros(n, n);
    for (b, body) in model.bodies.iter().enumerate() {
        if b == model.ground {
            continue;
        }
        let com = frames.point(b, &body.mass_center);
        let jv = point_jacobian(frames, chains, b, &com, n);
        let jw = angular_jacobian(frames, chains, b, n);
        let inertia: Matrix3<f64> =
            frames.rotation[b] * body.inertia * frames.rotation[b].transpose();
        let chain = &chains.coordinates[b];
        for &i in chain {
            for &k in chain {
                m[(i, k)] += body.mass * jv[i].dot(&jv[k]) + jw[i].dot(&(inertia * jw[k]));
            }
        }
        for p in &body.point_masses {
            let x = frames.point(b, &p.location);
            let jp = point_jacobian(frames, chains, b, &x, n);
            for &i in chain {
                for &k in chain {
                    m[(i, k)] += p.mass * jp[i].dot(&jp[k]);
                }
            }
        }
    }
    m
}

/// Generalized forces of gravity: Σ m g·∂x_com/∂q.
pub fn gravity_forces(model: &Model, frames: &Frames, chains: &Chains) -> DVector<f64> {
    let n = model.coordinates.len();
    let mut tau = DVector::zeros(n);
    for (b, body) in model.bodies.iter().enumerate() {
        if b == model.ground {
            continue;
        }
        let mut add = |mass: f64, x: Vector3<f64>| {
            for &c in &chains.coordinates[b] {
                tau[c] += mass * model.gravity.dot(&frames.point_velocity(c, &x));
            }
        };
        add(body.mass, frames.point(b, &body.mass_center));
        for p in &body.point_masses {
            add(p.mass, frames.point(b, &p.location));
        }
    }
    tau
}
