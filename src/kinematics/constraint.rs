//! The ellipsoid contact constraints: residuals g_i(q) = |D⁻¹Rᵀ(y_i − c)|² − 1, their analytic
//! Jacobian with respect to the dependent coordinates, and the Newton solve.
//!
//! The equations have several solution branches (a flipped scapula, angle wraps), so the solve
//! limits its steps, and when Newton from the given start fails or lands outside the dependent
//! coordinates' ranges it walks by continuation from the model's solved default pose. A pose with
//! no in-range solution is an error naming the constraint, the pose and the residual.

use super::forward::{Chains, Frames};
use crate::model::{CoordinateIndex, MAX_DEPENDENT, Model};
use nalgebra::Vector3;
use std::fmt;

/// Largest residual accepted, dimensionless (|u|² − 1; about 1e-13 m on a 0.1 m ellipsoid).
pub const TOLERANCE: f64 = 1e-12;
/// Largest Newton step in any dependent coordinate, rad.
const MAX_STEP: f64 = 0.25;
const MAX_ITERATIONS: usize = 40;

#[derive(Clone, Debug, PartialEq)]
pub struct ConstraintError {
    /// The constraint with the largest residual.
    pub constraint: String,
    /// The pose tried (every coordinate, the dependent ones at the last iterate).
    pub pose: Vec<(String, f64)>,
    /// Largest |g| reached.
    pub residual: f64,
    pub reason: String,
}

impl fmt::Display for ConstraintError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let pose = self
            .pose
            .iter()
            .map(|(n, v)| format!("{n}={v:.6}"))
            .collect::<Vec<_>>()
            .join(" ");
        write!(
            f,
            "constraint '{}' cannot be satisfied: {} (residual {:.3e}) at pose {pose}",
            self.constraint, self.reason, self.residual
        )
    }
}

impl std::error::Error for ConstraintError {}

/// What the solve needs of a model, computed once.
#[derive(Clone, Debug)]
pub struct ConstraintSolver {
    /// All dependent coordinates, constraint by constraint, point by point.
    pub dependent: Vec<CoordinateIndex>,
    chains: Chains,
    /// The default pose with the dependent coordinates solved.
    pub default_pose: Vec<f64>,
}

/// Residuals and Jacobian, fixed-size.
struct System {
    g: [f64; MAX_DEPENDENT],
    j: [[f64; MAX_DEPENDENT]; MAX_DEPENDENT],
}

impl ConstraintSolver {
    /// Prepares the solve and finds the solved default pose.
    pub fn new(model: &Model) -> Result<Self, ConstraintError> {
        let dependent: Vec<CoordinateIndex> = model
            .constraints
            .iter()
            .flat_map(|c| c.dependent.iter().copied())
            .collect();
        assert!(
            dependent.len() <= MAX_DEPENDENT,
            "compile limits dependent coordinates"
        );
        let mut solver = ConstraintSolver {
            dependent,
            chains: Chains::new(model),
            default_pose: Vec::new(),
        };
        let mut q: Vec<f64> = model.coordinates.iter().map(|c| c.default).collect();
        let mut frames = Frames::new(model);
        solver
            .newton(model, &mut q, &mut frames)
            .map_err(|e| ConstraintError {
                reason: format!("at the default pose: {}", e.reason),
                ..e
            })?;
        solver.default_pose = q;
        Ok(solver)
    }

    /// Largest |g_i| at the frames' pose.
    pub fn residual(&self, model: &Model, frames: &Frames) -> f64 {
        let mut worst: f64 = 0.0;
        for c in &model.constraints {
            for p in &c.points {
                worst = worst.max(point_residual(frames, c, p).0.abs());
            }
        }
        worst
    }

    /// Solves the dependent coordinates of `q` in place (their values are the starting guess),
    /// leaving `frames` at the solution. Falls back to continuation from the default pose.
    pub fn solve(
        &self,
        model: &Model,
        q: &mut [f64],
        frames: &mut Frames,
    ) -> Result<(), ConstraintError> {
        if self.dependent.is_empty() {
            frames.update(model, q);
            return Ok(());
        }
        let start: Vec<f64> = q.to_vec();
        let first = match self.newton(model, q, frames) {
            Ok(()) => return Ok(()),
            Err(e) => e,
        };
        // Continuation: walk the independent coordinates from the solved default pose.
        for steps in [8usize, 64] {
            q.copy_from_slice(&self.default_pose);
            let mut ok = true;
            for k in 1..=steps {
                let t = k as f64 / steps as f64;
                for (i, qi) in q.iter_mut().enumerate() {
                    if !self.dependent.contains(&i) {
                        *qi = self.default_pose[i] + t * (start[i] - self.default_pose[i]);
                    }
                }
                if self.newton(model, q, frames).is_err() {
                    ok = false;
                    break;
                }
            }
            if ok {
                return Ok(());
            }
        }
        q.copy_from_slice(&start);
        let _ = self.newton(model, q, frames);
        Err(first)
    }

    /// Damped Newton from the dependent values in `q`; an error unless it converges in range.
    fn newton(
        &self,
        model: &Model,
        q: &mut [f64],
        frames: &mut Frames,
    ) -> Result<(), ConstraintError> {
        let n = self.dependent.len();
        let mut sys = System {
            g: [0.0; MAX_DEPENDENT],
            j: [[0.0; MAX_DEPENDENT]; MAX_DEPENDENT],
        };
        let mut worst = f64::INFINITY;
        for _ in 0..MAX_ITERATIONS {
            frames.update(model, q);
            self.system(model, frames, &mut sys);
            worst = sys.g[..n].iter().fold(0.0, |m: f64, g| m.max(g.abs()));
            if worst <= TOLERANCE {
                return self.in_range(model, q, worst);
            }
            let Some(step) = solve_linear(&mut sys.j, &mut sys.g, n) else {
                return Err(self.error(model, q, worst, "the constraint Jacobian is singular"));
            };
            let largest = step[..n].iter().fold(0.0, |m: f64, s| m.max(s.abs()));
            let scale = if largest > MAX_STEP {
                MAX_STEP / largest
            } else {
                1.0
            };
            for (k, &c) in self.dependent.iter().enumerate() {
                q[c] -= scale * step[k];
            }
        }
        Err(self.error(
            model,
            q,
            worst,
            &format!("Newton did not converge in {MAX_ITERATIONS} iterations"),
        ))
    }

    fn in_range(&self, model: &Model, q: &[f64], residual: f64) -> Result<(), ConstraintError> {
        for &c in &self.dependent {
            let coord = &model.coordinates[c];
            if q[c] < coord.min || q[c] > coord.max {
                return Err(self.error(
                    model,
                    q,
                    residual,
                    &format!(
                        "the solution puts dependent coordinate '{}' at {:.6}, outside its range [{}, {}]",
                        coord.name, q[c], coord.min, coord.max
                    ),
                ));
            }
        }
        Ok(())
    }

    fn error(&self, model: &Model, q: &[f64], residual: f64, reason: &str) -> ConstraintError {
        let mut frames = Frames::new(model);
        frames.update(model, q);
        // Name the constraint with the worst point.
        let mut name = String::new();
        let mut worst = -1.0;
        for c in &model.constraints {
            for p in &c.points {
                let g = point_residual(&frames, c, p).0.abs();
                if g > worst {
                    worst = g;
                    name = c.name.clone();
                }
            }
        }
        ConstraintError {
            constraint: name,
            pose: model
                .coordinates
                .iter()
                .zip(q)
                .map(|(c, &v)| (c.name.clone(), v))
                .collect(),
            residual: if residual.is_finite() {
                residual
            } else {
                worst
            },
            reason: reason.to_string(),
        }
    }

    /// Residuals and their Jacobian with respect to the dependent coordinates.
    fn system(&self, model: &Model, frames: &Frames, sys: &mut System) {
        let mut row = 0;
        for c in &model.constraints {
            for p in &c.points {
                let (g, w, x) = point_residual(frames, c, p);
                sys.g[row] = g;
                for (k, &d) in self.dependent.iter().enumerate() {
                    sys.j[row][k] = self.derivative(frames, c, p, &w, &x, d);
                }
                row += 1;
            }
        }
    }

    /// ∂g/∂q_d for one point: 2 w·R_eᵀ(ω_d × (x − c_d))·s, with s = +1 if q_d moves the point's
    /// body only, −1 if it moves the ellipsoid's body only, 0 if both or neither.
    fn derivative(
        &self,
        frames: &Frames,
        c: &crate::model::EllipsoidContact,
        p: &crate::model::ContactPoint,
        w: &Vector3<f64>,
        x: &Vector3<f64>,
        d: CoordinateIndex,
    ) -> f64 {
        let s = self.chains.moves(d, p.body) as i32 - self.chains.moves(d, c.body) as i32;
        if s == 0 {
            return 0.0;
        }
        let v = frames.rotation[c.body].transpose() * frames.point_velocity(d, x);
        2.0 * s as f64 * w.dot(&v)
    }

    /// Every constraint residual (one per point, in model order), appended to `out`.
    pub fn residuals(&self, model: &Model, frames: &Frames, out: &mut Vec<f64>) {
        for c in &model.constraints {
            for p in &c.points {
                out.push(point_residual(frames, c, p).0);
            }
        }
    }

    /// Every constraint residual (one per point, in model order) and its gradient with respect
    /// to every coordinate: the rows of the constraint Jacobian.
    pub fn residuals_and_jacobian(
        &self,
        model: &Model,
        frames: &Frames,
    ) -> (Vec<f64>, Vec<Vec<f64>>) {
        let mut g = Vec::new();
        let mut rows = Vec::new();
        for c in &model.constraints {
            for p in &c.points {
                let (gi, w, x) = point_residual(frames, c, p);
                g.push(gi);
                rows.push(
                    (0..model.coordinates.len())
                        .map(|d| self.derivative(frames, c, p, &w, &x, d))
                        .collect(),
                );
            }
        }
        (g, rows)
    }

    /// |∂g_i/∂x| per contact point (1/m), in the rows' order: the scale between a contact row's
    /// multiplier and the normal force it stands for.
    pub fn gradient_norms(&self, model: &Model, frames: &Frames) -> Vec<f64> {
        model
            .constraints
            .iter()
            .flat_map(|c| c.points.iter().map(move |p| (c, p)))
            .map(|(c, p)| 2.0 * point_residual(frames, c, p).1.norm())
            .collect()
    }
}

/// (g, wᵀ so that ∂g/∂y = 2 w, the point in ground) for one point.
fn point_residual(
    frames: &Frames,
    c: &crate::model::EllipsoidContact,
    p: &crate::model::ContactPoint,
) -> (f64, Vector3<f64>, Vector3<f64>) {
    let x = frames.point(p.body, &p.location);
    // The point in the ellipsoid body's frame, then in the ellipsoid's own axes, scaled.
    let y = frames.rotation[c.body].transpose() * (x - frames.origin[c.body]);
    let e = c.orientation.matrix().transpose() * (y - c.center);
    let u = e.component_div(&c.radii);
    // ∂|u|²/∂y = 2 uᵀ D⁻¹ Rᵀ  →  w = R D⁻¹ u.
    let w = c.orientation.matrix() * u.component_div(&c.radii);
    (u.norm_squared() - 1.0, w, x)
}

/// Solves J·x = g in place by Gaussian elimination with partial pivoting; returns x, or `None`
/// when J is (numerically) singular.
fn solve_linear(
    j: &mut [[f64; MAX_DEPENDENT]; MAX_DEPENDENT],
    g: &mut [f64; MAX_DEPENDENT],
    n: usize,
) -> Option<[f64; MAX_DEPENDENT]> {
    let scale = (0..n)
        .flat_map(|r| (0..n).map(move |c| (r, c)))
        .fold(0.0, |m: f64, (r, c)| m.max(j[r][c].abs()));
    if scale == 0.0 {
        return None;
    }
    for col in 0..n {
        let pivot = (col..n).max_by(|&a, &b| j[a][col].abs().total_cmp(&j[b][col].abs()))?;
        if j[pivot][col].abs() <= 1e-14 * scale {
            return None;
        }
        j.swap(col, pivot);
        g.swap(col, pivot);
        let pivot_row = j[col];
        for r in col + 1..n {
            let f = j[r][col] / pivot_row[col];
            for (x, p) in j[r][col..n].iter_mut().zip(&pivot_row[col..n]) {
                *x -= f * p;
            }
            g[r] -= f * g[col];
        }
    }
    let mut x = [0.0; MAX_DEPENDENT];
    for r in (0..n).rev() {
        let mut s = g[r];
        for c in r + 1..n {
            s -= j[r][c] * x[c];
        }
        x[r] = s / j[r][r];
    }
    Some(x)
}
