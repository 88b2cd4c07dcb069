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

pub mod clearance;
pub mod cylinder;
pub mod double_cylinder;
pub mod segment;
pub mod shrink;
pub mod sphere;
pub mod stub;

use crate::kinematics::{Chains, Frames};
use crate::model::{Attachment, BodyIndex, Muscle, Obstacle, ObstacleFrame};
use nalgebra::{Matrix3, Vector3};
use shrink::{End, Radius, Shape};

/// Arc samples per radian when points are collected for drawing.
const SAMPLES_PER_RAD: f64 = 16.0 / std::f64::consts::PI;

/// What one path evaluation gives besides the length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathFlags {
    /// Some end point lies inside an obstacle's radius, so the obstacle was shrunk to it
    /// (`shrink`): the model's geometry is wrong at this pose.
    pub inside_obstacle: bool,
    /// Whether the path touches its obstacle at this pose.
    pub in_contact: bool,
    /// How close the path's contact decisions came to a switch of their rule: a cylinder's
    /// half-turn, rad (`cylinder::planar_decision`), or a stub's path reaching an edge of its
    /// admissibility, relative to the radius (`stub::decide`); infinite when no decision has one.
    /// The length may jump only where this reaches zero.
    pub switch_margin: f64,
    /// A double cylinder's path would have to meet V before U, which its order cannot route
    /// (`double_cylinder::choose`): the length may jump where this changes.
    pub out_of_order: bool,
}

impl Default for PathFlags {
    fn default() -> Self {
        PathFlags {
            inside_obstacle: false,
            in_contact: false,
            switch_margin: f64::INFINITY,
            out_of_order: false,
        }
    }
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

    /// The part of the length's gradient that comes through an obstacle's `radius` when an end
    /// set it (`shrink`): ∂L/∂r·∇ρ at that end, of `origin` or `insertion` (body, point). ρ is
    /// measured from the obstacle at `o`, so the obstacle's body takes it with the opposite sign.
    pub fn pull(
        &mut self,
        radius: &Radius,
        d_length_d_radius: f64,
        o: &Placement,
        origin: (BodyIndex, &Vector3<f64>),
        insertion: (BodyIndex, &Vector3<f64>),
    ) {
        let Some((end, g)) = radius.pull(d_length_d_radius) else {
            return;
        };
        let (body, x) = match end {
            End::Origin => origin,
            End::Insertion => insertion,
        };
        let g = o.dir_to_ground(&g);
        self.force(body, x, &-g);
        self.force(o.body, x, &g);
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
                flags.switch_margin = flags.switch_margin.min(f.switch_margin);
                flags.out_of_order |= f.out_of_order;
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

/// A wrap over a single-frame obstacle, in the obstacle frame.
enum Wrapped {
    Cylinder(cylinder::CylinderWrap),
    Sphere(sphere::SphereWrap),
    Stub(stub::StubWrap),
}

impl Wrapped {
    /// (first contact, last contact, direction leaving P, direction arriving at S, length).
    fn contact(&self) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>, Vector3<f64>, f64) {
        match self {
            Wrapped::Cylinder(w) => (w.q, w.t, w.e_p, w.e_s, w.length),
            Wrapped::Sphere(w) => (w.q, w.t, w.e_p, w.e_s, w.length),
            Wrapped::Stub(w) => (w.first_contact, w.last_contact, w.e_p, w.e_s, w.length),
        }
    }

    /// ∂L/∂r with the ends `p`, `s` held (obstacle frame).
    fn d_length_d_radius(&self, p: &Vector3<f64>, s: &Vector3<f64>, r: f64) -> f64 {
        match self {
            Wrapped::Cylinder(w) => w.d_length_d_radius(),
            Wrapped::Sphere(w) => w.delta(),
            Wrapped::Stub(w) => {
                shrink::d_length_d_radius_scaling(w.length, p, s, &w.e_p, &w.e_s, r)
            }
        }
    }

    /// Samples of the path on the surface, first to last contact.
    fn surface_points(&self) -> Vec<Vector3<f64>> {
        match self {
            Wrapped::Cylinder(w) => w.arc_points(samples(w.delta())).collect(),
            Wrapped::Sphere(w) => w.arc_points(samples(w.delta())).collect(),
            Wrapped::Stub(w) => w
                .pieces
                .iter()
                .flat_map(|piece| match piece {
                    stub::Piece::Cylinder(c) => {
                        c.arc_points(samples(c.delta())).collect::<Vec<_>>()
                    }
                    stub::Piece::Cap(c) => c.arc_points(samples(c.delta())).collect(),
                })
                .collect(),
        }
    }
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
    let (frame, shape, model_radius) = match obstacle {
        Obstacle::DoubleCylinder { u, v } => {
            return double_cylinder::walk(walk, frames, u, v, pb, p, sb, s);
        }
        Obstacle::Cylinder(c) => (&c.frame, Shape::Cylinder, c.radius),
        Obstacle::Sphere { frame, radius } => (frame, Shape::Sphere, *radius),
        Obstacle::Stub { frame, radius, .. } => (frame, Shape::Stub, *radius),
    };
    let o = Placement::new(frames, frame);
    let (lp, ls) = (o.to_local(p), o.to_local(s));
    let radius = Radius::new(shape, model_radius, &lp, &ls);
    let r = radius.radius;
    // An obstacle shrunk to nothing (an end on its axis or centre) leaves the straight line.
    let (wrapped, switch_margin) = if r <= model_radius * 1e-12 {
        (None, f64::INFINITY)
    } else {
        match obstacle {
            Obstacle::Cylinder(c) => {
                let (w, margin) = cylinder::decide(&lp, &ls, r, c.sense);
                (w.map(Wrapped::Cylinder), margin)
            }
            Obstacle::Sphere { .. } => (
                sphere::wrap(&lp, &ls, r).map(Wrapped::Sphere),
                f64::INFINITY,
            ),
            Obstacle::Stub { sense, .. } => {
                let (w, margin) = stub::decide(&lp, &ls, r, *sense);
                (w.map(Wrapped::Stub), margin)
            }
            Obstacle::DoubleCylinder { .. } => unreachable!("handled above"),
        }
    };
    let flags = PathFlags {
        inside_obstacle: radius.shrunk(),
        in_contact: wrapped.is_some(),
        switch_margin,
        out_of_order: false,
    };
    let Some(w) = wrapped else {
        let d = s - p;
        let n = d.norm();
        walk.segment(
            pb,
            p,
            sb,
            s,
            &if n > 0.0 { d / n } else { Vector3::zeros() },
        );
        return flags;
    };
    let (q, t, e_p, e_s, length) = w.contact();
    walk.pull(
        &radius,
        w.d_length_d_radius(&lp, &ls, r),
        &o,
        (pb, p),
        (sb, s),
    );
    let (q, t) = (o.to_ground(&q), o.to_ground(&t));
    walk.segment(pb, p, o.body, &q, &o.dir_to_ground(&e_p));
    let points: Vec<Vector3<f64>> = if walk.wants_points() {
        w.surface_points().iter().map(|x| o.to_ground(x)).collect()
    } else {
        Vec::new()
    };
    walk.surface(
        length - (q - p).norm() - (s - t).norm(),
        points.into_iter().skip(1),
    );
    walk.segment(o.body, &t, sb, s, &o.dir_to_ground(&e_s));
    flags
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
