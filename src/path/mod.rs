//! Muscle paths: origin, via points, at most one obstacle set, insertion. Length, the points
//! (for drawing) and the moment arms r_j = −∂L/∂q_j (OpenSim's sign).
//!
//! Moment arms are analytic. A path under unit tension pulls each body it touches along the
//! straight segments at their ends: a segment from node a to node b with unit direction e pulls
//! a's body with +e at a and b's body with −e at b. Over an obstacle the straight segments end
//! at the contact points, so the obstacle's body takes −e_in where the path meets it and +e_out
//! where it leaves (exact for a frictionless geodesic, whose contact points are free). The
//! generalized force of that force system is the moment arm: r_j = Σ f·∂x/∂q_j, with
//! ∂x/∂q_j = ω_j × (x − c_j) for the joints between the ground and the point's body.

pub mod cylinder;
pub mod double_cylinder;
pub mod sphere;
pub mod stub;

use crate::kinematics::{Chains, Frames};
use crate::model::{Attachment, BodyIndex, Muscle, Obstacle, ObstacleFrame};
use nalgebra::{Matrix3, Vector3};

/// Arc samples per radian when points are collected for drawing.
const SAMPLES_PER_RAD: f64 = 16.0 / std::f64::consts::PI;

/// What one path evaluation gives besides the length.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PathFlags {
    /// Some end point lies inside an obstacle's radius, so the obstacle was ignored (the path is
    /// straight through it): the model's geometry is wrong at this pose.
    pub inside_obstacle: bool,
    /// Whether the path touches its obstacle at this pose.
    pub in_contact: bool,
}

/// The obstacle frame in ground: rotation obstacle → ground and origin.
#[derive(Clone, Copy, Debug)]
pub struct Placement {
    pub body: BodyIndex,
    pub rotation: Matrix3<f64>,
    pub origin: Vector3<f64>,
}

impl Placement {
    pub fn new(frames: &Frames, f: &ObstacleFrame) -> Self {
        Placement {
            body: f.body,
            rotation: frames.rotation[f.body] * f.orientation.matrix(),
            origin: frames.point(f.body, &f.location),
        }
    }
    pub fn to_local(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.transpose() * (x - self.origin)
    }
    pub fn to_ground(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.origin + self.rotation * x
    }
    pub fn dir_to_ground(&self, e: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * e
    }
}

/// Accumulates the length, the moment arms and the drawing points as the path is walked.
pub struct Walk<'a> {
    frames: &'a Frames,
    chains: &'a Chains,
    pub length: f64,
    moment_arms: Option<&'a mut [f64]>,
    points: Option<&'a mut Vec<Vector3<f64>>>,
}

impl<'a> Walk<'a> {
    fn force(&mut self, body: BodyIndex, x: &Vector3<f64>, f: &Vector3<f64>) {
        if let Some(ma) = self.moment_arms.as_deref_mut() {
            for &c in &self.chains.coordinates[body] {
                ma[c] += f.dot(&self.frames.point_velocity(c, x));
            }
        }
    }

    /// A straight segment a → b with unit direction `e` (given, so that a zero-length segment
    /// at a contact still has its direction).
    pub fn segment(
        &mut self,
        a_body: BodyIndex,
        a: &Vector3<f64>,
        b_body: BodyIndex,
        b: &Vector3<f64>,
        e: &Vector3<f64>,
    ) {
        self.length += (b - a).norm();
        self.force(a_body, a, e);
        self.force(b_body, b, &-e);
        self.point(b);
    }

    /// Length travelled on a surface (no force: the surface's share is at the contact points).
    pub fn surface(&mut self, length: f64, points: impl Iterator<Item = Vector3<f64>>) {
        self.length += length;
        if let Some(out) = self.points.as_deref_mut() {
            out.extend(points);
        }
    }

    fn point(&mut self, x: &Vector3<f64>) {
        if let Some(out) = self.points.as_deref_mut() {
            out.push(*x);
        }
    }

    pub fn wants_points(&self) -> bool {
        self.points.is_some()
    }
}

/// Number of drawing samples for an arc of `delta` rad.
pub fn samples(delta: f64) -> usize {
    ((delta * SAMPLES_PER_RAD).ceil() as usize).max(2)
}

/// Evaluates one muscle's path at `frames`: its length, and optionally its moment arms (added
/// into `moment_arms`, one per coordinate, which the caller zeroes) and its points in ground.
pub fn evaluate(
    frames: &Frames,
    chains: &Chains,
    muscle: &Muscle,
    moment_arms: Option<&mut [f64]>,
    points: Option<&mut Vec<Vector3<f64>>>,
) -> (f64, PathFlags) {
    let mut walk = Walk {
        frames,
        chains,
        length: 0.0,
        moment_arms,
        points,
    };
    let mut flags = PathFlags::default();
    let path = &muscle.path;
    let ground = |a: &Attachment| frames.point(a.body, &a.location);
    let first = ground(&path.points[0]);
    walk.point(&first);
    let mut prev = first;
    for k in 0..path.points.len() - 1 {
        let (a, b) = (&path.points[k], &path.points[k + 1]);
        let next = ground(b);
        match &path.obstacle {
            Some((after, obstacle)) if *after == k => {
                let f = wrap_segment(&mut walk, frames, obstacle, a.body, &prev, b.body, &next);
                flags.inside_obstacle |= f.inside_obstacle;
                flags.in_contact |= f.in_contact;
            }
            _ => {
                let d = next - prev;
                let n = d.norm();
                let e = if n > 0.0 { d / n } else { Vector3::zeros() };
                walk.segment(a.body, &prev, b.body, &next, &e);
            }
        }
        prev = next;
    }
    (walk.length, flags)
}

/// The segment p → s (bodies `pb`, `sb`) over `obstacle`.
fn wrap_segment(
    walk: &mut Walk,
    frames: &Frames,
    obstacle: &Obstacle,
    pb: BodyIndex,
    p: &Vector3<f64>,
    sb: BodyIndex,
    s: &Vector3<f64>,
) -> PathFlags {
    let straight = |walk: &mut Walk| {
        let d = s - p;
        let n = d.norm();
        walk.segment(
            pb,
            p,
            sb,
            s,
            &if n > 0.0 { d / n } else { Vector3::zeros() },
        );
    };
    let outside = |local: &Vector3<f64>, r: f64, planar: bool| {
        let d = if planar {
            local.xy().norm()
        } else {
            local.norm()
        };
        d >= r
    };
    match obstacle {
        Obstacle::Cylinder(c) => {
            let o = Placement::new(frames, &c.frame);
            let (lp, ls) = (o.to_local(p), o.to_local(s));
            if !outside(&lp, c.radius, true) || !outside(&ls, c.radius, true) {
                straight(walk);
                return PathFlags {
                    inside_obstacle: true,
                    in_contact: false,
                };
            }
            match cylinder::wrap(&lp, &ls, c.radius, c.sense) {
                Some(w) => {
                    let (q, t) = (o.to_ground(&w.q), o.to_ground(&w.t));
                    let (ep, es) = (o.dir_to_ground(&w.e_p), o.dir_to_ground(&w.e_s));
                    walk.segment(pb, p, o.body, &q, &ep);
                    let on_surface = w.length - (q - p).norm() - (s - t).norm();
                    let pts: Vec<Vector3<f64>> = if walk.wants_points() {
                        w.arc_points(samples(w.delta()))
                            .map(|x| o.to_ground(&x))
                            .collect()
                    } else {
                        Vec::new()
                    };
                    walk.surface(on_surface, pts.into_iter().skip(1));
                    walk.segment(o.body, &t, sb, s, &es);
                    PathFlags {
                        inside_obstacle: false,
                        in_contact: true,
                    }
                }
                None => {
                    straight(walk);
                    PathFlags::default()
                }
            }
        }
        Obstacle::Sphere { frame, radius } => {
            let o = Placement::new(frames, frame);
            let (lp, ls) = (o.to_local(p), o.to_local(s));
            if !outside(&lp, *radius, false) || !outside(&ls, *radius, false) {
                straight(walk);
                return PathFlags {
                    inside_obstacle: true,
                    in_contact: false,
                };
            }
            match sphere::wrap(&lp, &ls, *radius) {
                Some(w) => {
                    let (q, t) = (o.to_ground(&w.q), o.to_ground(&w.t));
                    walk.segment(pb, p, o.body, &q, &o.dir_to_ground(&w.e_p));
                    let on_surface = w.length - (q - p).norm() - (s - t).norm();
                    let pts: Vec<Vector3<f64>> = if walk.wants_points() {
                        w.arc_points(samples(w.delta()))
                            .map(|x| o.to_ground(&x))
                            .collect()
                    } else {
                        Vec::new()
                    };
                    walk.surface(on_surface, pts.into_iter().skip(1));
                    walk.segment(o.body, &t, sb, s, &o.dir_to_ground(&w.e_s));
                    PathFlags {
                        inside_obstacle: false,
                        in_contact: true,
                    }
                }
                None => {
                    straight(walk);
                    PathFlags::default()
                }
            }
        }
        Obstacle::Stub {
            frame,
            radius,
            sense,
            ..
        } => {
            let o = Placement::new(frames, frame);
            let (lp, ls) = (o.to_local(p), o.to_local(s));
            let inside = |x: &Vector3<f64>| {
                if x.z > 0.0 {
                    x.norm() < *radius
                } else {
                    x.xy().norm() < *radius
                }
            };
            if inside(&lp) || inside(&ls) {
                straight(walk);
                return PathFlags {
                    inside_obstacle: true,
                    in_contact: false,
                };
            }
            match stub::wrap(&lp, &ls, *radius, *sense) {
                Some(w) => {
                    let (q, t) = (o.to_ground(&w.first_contact), o.to_ground(&w.last_contact));
                    walk.segment(pb, p, o.body, &q, &o.dir_to_ground(&w.e_p));
                    let on_surface = w.length - (q - p).norm() - (s - t).norm();
                    let mut pts = Vec::new();
                    if walk.wants_points() {
                        for piece in &w.pieces {
                            match piece {
                                stub::Piece::Cylinder(c) => pts.extend(
                                    c.arc_points(samples(c.delta())).map(|x| o.to_ground(&x)),
                                ),
                                stub::Piece::Cap(c) => pts.extend(
                                    c.arc_points(samples(c.delta())).map(|x| o.to_ground(&x)),
                                ),
                            }
                        }
                    }
                    walk.surface(on_surface, pts.into_iter().skip(1));
                    walk.segment(o.body, &t, sb, s, &o.dir_to_ground(&w.e_s));
                    PathFlags {
                        inside_obstacle: false,
                        in_contact: true,
                    }
                }
                None => {
                    straight(walk);
                    PathFlags::default()
                }
            }
        }
        Obstacle::DoubleCylinder { u, v } => {
            double_cylinder::walk(walk, frames, u, v, pb, p, sb, s)
        }
    }
}

/// Lengths and moment arms of every muscle of a model at one pose, with buffers kept between
/// calls (no allocation per pose).
#[derive(Clone, Debug)]
pub struct MusclePaths {
    chains: Chains,
    /// Per muscle, m.
    pub lengths: Vec<f64>,
    /// Row-major, muscles × coordinates, m (r = −∂L/∂q).
    pub moment_arms: Vec<f64>,
    pub flags: Vec<PathFlags>,
    coordinates: usize,
}

impl MusclePaths {
    pub fn new(model: &crate::model::Model) -> Self {
        let (m, n) = (model.muscles.len(), model.coordinates.len());
        MusclePaths {
            chains: Chains::new(model),
            lengths: vec![0.0; m],
            moment_arms: vec![0.0; m * n],
            flags: vec![PathFlags::default(); m],
            coordinates: n,
        }
    }

    /// Evaluates every muscle at `frames` (which must be up to date for the pose).
    pub fn update(&mut self, model: &crate::model::Model, frames: &Frames, with_moment_arms: bool) {
        let n = self.coordinates;
        for (i, muscle) in model.muscles.iter().enumerate() {
            let ma = if with_moment_arms {
                let row = &mut self.moment_arms[i * n..(i + 1) * n];
                row.fill(0.0);
                Some(row)
            } else {
                None
            };
            let (length, flags) = evaluate(frames, &self.chains, muscle, ma, None);
            self.lengths[i] = length;
            self.flags[i] = flags;
        }
    }

    /// The moment arms of muscle `i`, one per coordinate.
    pub fn moment_arms_of(&self, i: usize) -> &[f64] {
        &self.moment_arms[i * self.coordinates..(i + 1) * self.coordinates]
    }

    /// The path points of muscle `i` in ground, for drawing.
    pub fn points(
        &self,
        model: &crate::model::Model,
        frames: &Frames,
        i: usize,
    ) -> Vec<Vector3<f64>> {
        let mut out = Vec::new();
        evaluate(
            frames,
            &self.chains,
            &model.muscles[i],
            None,
            Some(&mut out),
        );
        out
    }
}
