//! The posture of one exercise (docs/method.md §6): the coordinates that meet the constraint, the
//! humeral-axis direction, the humeral axial rotation, the held coordinates and the two target
//! angles — a one-parameter family for the shoulder — and, along that family, the posture of
//! maximal exercise force.
//!
//! The equations are solved by Broyden's method (a finite-difference Jacobian to start and
//! whenever a step fails), with one more equation that picks the point of the family: one
//! coordinate held (the family coordinate, the best-conditioned choice at the default pose, to
//! find a first posture) or a hyperplane across the family (family.rs traces it).

use crate::kinematics::angles::absolute;
use crate::kinematics::{ConstraintSolver, Frames};
use crate::model::{CoordinateIndex, Model, Protocol};
use nalgebra::{DMatrix, DVector, Rotation3, Unit, Vector3};

/// Equations met to this (rad, or dimensionless for the constraint).
pub const TOLERANCE: f64 = 1e-12;
const MAX_ITERATIONS: usize = 60;
const MAX_STEP: f64 = 0.2;
const FD_STEP: f64 = 1e-7;

/// One exercise's posture problem.
pub struct Posture<'a> {
    pub model: &'a Model,
    pub solver: &'a ConstraintSolver,
    pub protocol: &'a Protocol,
    pub elevation: f64,
    pub protraction: f64,
    /// The coordinate that runs along the family.
    pub family: CoordinateIndex,
    /// The coordinates solved from the equations.
    pub unknowns: Vec<CoordinateIndex>,
    /// Held coordinates with their values.
    held: Vec<(CoordinateIndex, f64)>,
    /// Working frames for the residuals.
    frames: std::cell::RefCell<Frames>,
    /// The measures' values at the default pose (subtracted when relative), computed once.
    offsets: (f64, f64),
    /// The Jacobian where the last solve ended, to start the next one.
    last_jacobian: std::cell::RefCell<Option<DMatrix<f64>>>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PostureError {
    #[error(
        "protocol '{protocol}': {equations} conditions on {unknowns} free coordinates; the posture problem needs one more free coordinate than conditions"
    )]
    Count {
        protocol: String,
        equations: usize,
        unknowns: usize,
    },
    #[error(
        "no posture meets the targets (elevation {elevation} rad, protraction {protraction} rad) within the coordinate ranges: {detail}{}",
        reachable_note(nearest)
    )]
    Unreachable {
        elevation: f64,
        protraction: f64,
        detail: NoPosture,
        /// What the protocol does reach on the way from rest to the targets.
        nearest: Nearest,
    },
}

/// The angles nearest an unreached target that its protocol reaches, on the line from rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Nearest {
    /// Not looked for (the postures exist; something else failed).
    Unknown,
    /// (elevation, protraction), rad.
    Reached(f64, f64),
    /// Not even the rest angles are reached.
    NotEvenRest,
}

/// The angles in words: rad and degrees, and what they mean relative to rest.
fn angle_words(value: f64, up: &str, down: &str) -> String {
    let word = if value >= 0.0 { up } else { down };
    format!("{value:.3} rad ({:.1}° {word})", value.abs().to_degrees())
}

fn reachable_note(nearest: &Nearest) -> String {
    match nearest {
        Nearest::Unknown => String::new(),
        Nearest::Reached(e, p) => format!(
            ". With this protocol the shoulder girdle reaches, toward the targets from rest, at most elevation {} with protraction {}; a target beyond that needs wider coordinate ranges in the model or a target nearer rest",
            angle_words(*e, "elevated", "depressed"),
            angle_words(*p, "protracted", "retracted")
        ),
        Nearest::NotEvenRest => ". With this protocol no posture meets even the rest angles (elevation 0, protraction 0): check the protocol's humeral direction and axial rotation against the model's ranges".to_string(),
    }
}

/// Why there is no posture at a point of the posture problem (or beyond a family's end).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NoPosture {
    #[error("the posture equations are singular")]
    Singular,
    #[error("the posture family has no tangent at its start (the equations are singular)")]
    NoTangent,
    #[error("Newton did not converge (residual {residual:.2e})")]
    NotConverged { residual: f64 },
    #[error("{coordinate} = {value:.4} is outside its range [{min}, {max}]")]
    OutOfRange {
        coordinate: String,
        value: f64,
        min: f64,
        max: f64,
    },
    #[error("the humerus points against the required direction")]
    HumerusReversed,
    #[error("the epicondyle axis is turned half a turn from the required one")]
    EpicondyleReversed,
    #[error("no posture on the range bound where the family leaves it")]
    NoneOnBound,
    #[error("no posture of the family gives a force")]
    NoForce,
    /// The first start tried, with the family coordinate at `value`.
    #[error("{coordinate} = {value:.3}: {reason}")]
    AtStart {
        coordinate: String,
        value: f64,
        reason: Box<NoPosture>,
    },
}

/// Two unit vectors normal to `d`.
fn normals(d: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let helper = if d.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e1 = d.cross(&helper).normalize();
    (e1, d.cross(&e1))
}

impl<'a> Posture<'a> {
    /// The posture problem, its family coordinate chosen as the one that leaves the
    /// best-conditioned system at the default pose.
    pub fn new(
        model: &'a Model,
        solver: &'a ConstraintSolver,
        reference: &'a Frames,
        protocol: &'a Protocol,
        elevation: f64,
        protraction: f64,
    ) -> Result<Self, PostureError> {
        Self::with_family(
            model,
            solver,
            reference,
            protocol,
            (elevation, protraction),
            None,
        )
    }

    /// The same problem with the family coordinate given (one chosen by [`Posture::new`]
    /// before, skipping the choice), or chosen as [`Posture::new`] does when `None`.
    pub fn with_family(
        model: &'a Model,
        solver: &'a ConstraintSolver,
        reference: &'a Frames,
        protocol: &'a Protocol,
        (elevation, protraction): (f64, f64),
        family: Option<CoordinateIndex>,
    ) -> Result<Self, PostureError> {
        let n = model.coordinates.len();
        let mut held: Vec<(CoordinateIndex, f64)> = protocol.fixed.clone();
        for (c, coord) in model.coordinates.iter().enumerate() {
            if coord.locked && !held.iter().any(|(h, _)| *h == c) {
                held.push((c, coord.default));
            }
        }
        let free: Vec<CoordinateIndex> = (0..n)
            .filter(|c| !held.iter().any(|(h, _)| h == c) && model.coordinates[*c].joint.is_some())
            .collect();
        let equations = solver.dependent.len() + 5;
        if free.len() != equations + 1 {
            return Err(PostureError::Count {
                protocol: protocol.name.clone(),
                equations,
                unknowns: free.len(),
            });
        }
        let mut p = Posture {
            model,
            solver,
            protocol,
            elevation,
            protraction,
            family: free[0],
            unknowns: free[1..].to_vec(),
            held,
            frames: std::cell::RefCell::new(Frames::new(model)),
            last_jacobian: std::cell::RefCell::new(None),
            offsets: (
                if protocol.elevation.relative_to_default {
                    absolute(model, reference, &protocol.elevation)
                } else {
                    0.0
                },
                if protocol.protraction.relative_to_default {
                    absolute(model, reference, &protocol.protraction)
                } else {
                    0.0
                },
            ),
        };
        if let Some(f) = family.filter(|f| free.contains(f)) {
            p.family = f;
            p.unknowns = free.iter().copied().filter(|&c| c != f).collect();
            return Ok(p);
        }
        // The family coordinate: the one whose removal leaves the best-conditioned Jacobian at
        // the default pose (dependent coordinates are always solved).
        let q0 = solver.default_pose.clone();
        let mut best: Option<(f64, usize)> = None;
        for (k, &candidate) in free.iter().enumerate() {
            if solver.dependent.contains(&candidate) {
                continue;
            }
            p.family = candidate;
            p.unknowns = free.iter().copied().filter(|&c| c != candidate).collect();
            let j = p.jacobian(&q0).remove_column(0);
            let sv = j.singular_values();
            let cond = sv.max() / sv.min().max(1e-300);
            if best.is_none_or(|(c, _)| cond < c) {
                best = Some((cond, k));
            }
        }
        let k = best.map_or(0, |(_, k)| k);
        p.family = free[k];
        p.unknowns = free.iter().copied().filter(|&c| c != p.family).collect();
        Ok(p)
    }

    /// The residuals at pose `q`: constraint, angle targets, humeral direction, axial rotation.
    pub fn residuals(&self, q: &[f64]) -> DVector<f64> {
        let m = self.model;
        let mut frames = self.frames.borrow_mut();
        frames.update(m, q);
        let frames = &*frames;
        let mut r: Vec<f64> = Vec::with_capacity(self.unknowns.len());
        self.solver.residuals(m, frames, &mut r);
        let pr = self.protocol;
        r.push(absolute(m, frames, &pr.elevation) - self.offsets.0 - self.elevation);
        r.push(absolute(m, frames, &pr.protraction) - self.offsets.1 - self.protraction);
        let (u, e, t) = self.axes(frames);
        let (n1, n2) = normals(&pr.humeral_direction);
        r.push(u.dot(&n1));
        r.push(u.dot(&n2));
        r.push(e.cross(&t).dot(&u));
        DVector::from_vec(r)
    }

    /// The humeral axis u (GH centre → apparatus point), the epicondyle axis normal to it, and
    /// the required direction of that axis (the reference normal to u, turned medially), all unit.
    fn axes(&self, frames: &Frames) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let m = self.model;
        let pr = self.protocol;
        let p = frames.point(pr.apparatus.body, &pr.apparatus.location);
        let c = frames.origin[m.joints[pr.humeral_joint].child];
        let u = (p - c).try_normalize(0.0).unwrap_or_else(Vector3::y);
        let at = |i: usize| frames.point(m.markers[i].body, &m.markers[i].location);
        let project = |v: Vector3<f64>| {
            (v - u * u.dot(&v))
                .try_normalize(0.0)
                .unwrap_or_else(Vector3::x)
        };
        let e = project(at(pr.lateral_epicondyle) - at(pr.medial_epicondyle));
        // Medial (internal) rotation of a right arm turns the lateral epicondyle forward: a
        // negative right-handed turn about the distal humeral axis.
        let turn = Rotation3::from_axis_angle(&Unit::new_unchecked(u), -pr.internal_rotation);
        let t = project(turn * pr.epicondyle_reference.into_inner());
        (u, e, t)
    }

    /// The free coordinates in the order of the Jacobian's columns: the family coordinate first.
    pub fn free(&self) -> Vec<CoordinateIndex> {
        std::iter::once(self.family)
            .chain(self.unknowns.iter().copied())
            .collect()
    }

    /// The equations' Jacobian over the free coordinates (rows: equations, columns: [`free`]),
    /// by forward differences: it steers Newton and gives the family's tangent, whose O(h)
    /// error costs convergence rate and a slightly skewed step, never accuracy (the residuals
    /// are exact).
    ///
    /// [`free`]: Posture::free
    pub fn jacobian(&self, q: &[f64]) -> DMatrix<f64> {
        let free = self.free();
        let mut j = DMatrix::zeros(self.unknowns.len(), free.len());
        let base = self.residuals(q);
        let mut a = q.to_vec();
        for (col, &c) in free.iter().enumerate() {
            a[c] = q[c] + FD_STEP;
            let plus = self.residuals(&a);
            a[c] = q[c];
            j.set_column(col, &((plus - &base) / FD_STEP));
        }
        j
    }

    /// Solves the unknowns of `q` in place (they are the start), with the family coordinate and
    /// the held ones as given; `Err` with the reason when it does not converge within range.
    pub fn solve(&self, q: &mut [f64]) -> Result<(), NoPosture> {
        let mut along = DVector::zeros(self.unknowns.len() + 1);
        along[0] = 1.0;
        let at = q[self.family];
        self.correct(q, &along, at)?;
        self.check(q)
    }

    /// Solves the equations together with one more, `along`·z = `at` over the free coordinates
    /// z (a hyperplane through the family, or one coordinate held), in place from `q`. Only
    /// convergence is checked here, not ranges or branch. Returns the iterations taken.
    pub fn correct(
        &self,
        q: &mut [f64],
        along: &DVector<f64>,
        at: f64,
    ) -> Result<usize, NoPosture> {
        for &(c, v) in &self.held {
            q[c] = v;
        }
        let free = self.free();
        let k = self.unknowns.len();
        let extra = |q: &[f64]| {
            free.iter()
                .zip(along.iter())
                .map(|(&c, a)| a * q[c])
                .sum::<f64>()
                - at
        };
        let residuals = |q: &[f64]| {
            let mut r = self.residuals(q).resize_vertically(k + 1, 0.0);
            r[k] = extra(q);
            r
        };
        // Broyden's method: the Jacobian of the last solve (postures along the family are
        // close), updated by rank one each step; a fresh finite-difference Jacobian when a step
        // fails to reduce the residual. The extra equation is linear: its row is exact.
        let mut j = match self.last_jacobian.borrow().clone() {
            Some(j) => j,
            None => self.jacobian(q),
        };
        let stacked = |j: &DMatrix<f64>| {
            let mut s = j.clone().resize_vertically(k + 1, 0.0);
            s.set_row(k, &along.transpose());
            s
        };
        let mut fresh = false;
        let mut r = residuals(q);
        let mut worst = r.amax();
        for iteration in 0..MAX_ITERATIONS {
            if worst <= TOLERANCE {
                *self.last_jacobian.borrow_mut() = Some(j);
                return Ok(iteration);
            }
            let Some(step) = stacked(&j).lu().solve(&r) else {
                if fresh {
                    return Err(NoPosture::Singular);
                }
                j = self.jacobian(q);
                fresh = true;
                continue;
            };
            let largest = step.amax();
            let scale = if largest > MAX_STEP {
                MAX_STEP / largest
            } else {
                1.0
            };
            let dx = -step * scale;
            for (i, &c) in free.iter().enumerate() {
                q[c] += dx[i];
            }
            let r_new = residuals(q);
            let new_worst = r_new.amax();
            if new_worst > 0.9 * worst && !fresh {
                // Undo, and retry with a fresh Jacobian.
                for (i, &c) in free.iter().enumerate() {
                    q[c] -= dx[i];
                }
                j = self.jacobian(q);
                fresh = true;
                continue;
            }
            let dd = dx.norm_squared();
            if dd > 0.0 {
                let change = r_new.rows(0, k) - r.rows(0, k) - &j * &dx;
                j += (change / dd) * dx.transpose();
            }
            fresh = false;
            r = r_new;
            worst = new_worst;
        }
        Err(NoPosture::NotConverged { residual: worst })
    }

    /// The coordinate furthest outside its range at `q`, with the bound it crossed.
    pub fn range_violation(&self, q: &[f64]) -> Option<(CoordinateIndex, f64)> {
        let mut worst: Option<(f64, CoordinateIndex, f64)> = None;
        for (c, coord) in self.model.coordinates.iter().enumerate() {
            let (by, bound) = if q[c] < coord.min {
                (coord.min - q[c], coord.min)
            } else if q[c] > coord.max {
                (q[c] - coord.max, coord.max)
            } else {
                continue;
            };
            if worst.is_none_or(|(w, _, _)| by > w) {
                worst = Some((by, c, bound));
            }
        }
        worst.map(|(_, c, bound)| (c, bound))
    }

    /// The range and branch checks of a solved posture.
    pub fn check(&self, q: &[f64]) -> Result<(), NoPosture> {
        if let Some((c, _)) = self.range_violation(q) {
            let coord = &self.model.coordinates[c];
            return Err(NoPosture::OutOfRange {
                coordinate: coord.name.clone(),
                value: q[c],
                min: coord.min,
                max: coord.max,
            });
        }
        self.branch(q)
    }

    /// The branch checks: the humerus along the required direction (not against it), and the
    /// epicondyle axis the required way round (not half a turn from it).
    pub fn branch(&self, q: &[f64]) -> Result<(), NoPosture> {
        let mut frames = self.frames.borrow_mut();
        frames.update(self.model, q);
        let (u, e, t) = self.axes(&frames);
        if u.dot(&self.protocol.humeral_direction) <= 0.0 {
            return Err(NoPosture::HumerusReversed);
        }
        if e.dot(&t) <= 0.0 {
            return Err(NoPosture::EpicondyleReversed);
        }
        Ok(())
    }
}
