//! Forward kinematics of the joint tree: where every body is, and every rotation's axis and
//! centre in the ground frame (what the analytic Jacobians need).

use crate::model::{BodyIndex, CoordinateIndex, Model};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// The pose-dependent placement of every body and rotation axis, ground frame.
#[derive(Clone, Debug)]
pub struct Frames {
    /// Body → ground rotation, per body.
    pub rotation: Vec<Matrix3<f64>>,
    /// Body origin in ground, m, per body.
    pub origin: Vec<Vector3<f64>>,
    /// Unit rotation axis in ground, per coordinate (zero for a coordinate that drives nothing).
    pub axis: Vec<Vector3<f64>>,
    /// The centre of the coordinate's joint in ground, m, per coordinate.
    pub center: Vec<Vector3<f64>>,
}

impl Frames {
    /// Frames sized for `model`, all bodies at the ground.
    pub fn new(model: &Model) -> Self {
        Frames {
            rotation: vec![Matrix3::identity(); model.bodies.len()],
            origin: vec![Vector3::zeros(); model.bodies.len()],
            axis: vec![Vector3::zeros(); model.coordinates.len()],
            center: vec![Vector3::zeros(); model.coordinates.len()],
        }
    }

    /// Recomputes every frame for the coordinates `q` (one value per model coordinate).
    pub fn update(&mut self, model: &Model, q: &[f64]) {
        debug_assert_eq!(q.len(), model.coordinates.len());
        self.rotation[model.ground] = Matrix3::identity();
        self.origin[model.ground] = Vector3::zeros();
        // Joints are stored parents first, so each parent is placed before its child.
        for joint in &model.joints {
            let parent_r = self.rotation[joint.parent];
            let center = self.origin[joint.parent] + parent_r * joint.location;
            let mut r = parent_r * joint.orientation.matrix();
            for rot in &joint.rotations {
                let axis = r * rot.axis.into_inner();
                self.axis[rot.coordinate] = axis;
                self.center[rot.coordinate] = center;
                rotate(&mut r, &rot.axis, q[rot.coordinate]);
            }
            self.rotation[joint.child] = r;
            self.origin[joint.child] = center;
        }
    }

    /// A body-fixed point in ground, m.
    pub fn point(&self, body: BodyIndex, local: &Vector3<f64>) -> Vector3<f64> {
        self.origin[body] + self.rotation[body] * local
    }

    /// A body-fixed direction in ground.
    pub fn direction(&self, body: BodyIndex, local: &Vector3<f64>) -> Vector3<f64> {
        self.rotation[body] * local
    }

    /// ∂x/∂q_c of a point `x` (ground) fixed to a body that coordinate `c` moves.
    pub fn point_velocity(&self, c: CoordinateIndex, x: &Vector3<f64>) -> Vector3<f64> {
        self.axis[c].cross(&(x - self.center[c]))
    }
}

/// r ← r · Rot(axis, angle); about a coordinate axis only two columns change.
fn rotate(r: &mut Matrix3<f64>, axis: &nalgebra::Unit<Vector3<f64>>, angle: f64) {
    let (s, c) = angle.sin_cos();
    let a = axis.into_inner();
    let pair = if a == Vector3::x() {
        Some((1, 2))
    } else if a == Vector3::y() {
        Some((2, 0))
    } else if a == Vector3::z() {
        Some((0, 1))
    } else {
        None
    };
    match pair {
        // Rot about e_k maps e_i → c e_i + s e_j and e_j → −s e_i + c e_j, (i, j, k) cyclic.
        Some((i, j)) => {
            let (ci, cj) = (r.column(i).into_owned(), r.column(j).into_owned());
            r.set_column(i, &(ci * c + cj * s));
            r.set_column(j, &(cj * c - ci * s));
        }
        None => *r *= Rotation3::from_axis_angle(axis, angle).matrix(),
    }
}

/// Which coordinates move which body: the tree's ancestry, computed once per model.
#[derive(Clone, Debug)]
pub struct Chains {
    /// Per body, the coordinates between it and the ground, root first.
    pub coordinates: Vec<Vec<CoordinateIndex>>,
}

impl Chains {
    pub fn new(model: &Model) -> Self {
        let mut coordinates: Vec<Vec<CoordinateIndex>> = vec![Vec::new(); model.bodies.len()];
        for joint in &model.joints {
            let mut chain = coordinates[joint.parent].clone();
            chain.extend(joint.rotations.iter().map(|r| r.coordinate));
            coordinates[joint.child] = chain;
        }
        Chains { coordinates }
    }

    /// Does coordinate `c` move body `b` (relative to the ground)?
    pub fn moves(&self, c: CoordinateIndex, b: BodyIndex) -> bool {
        self.coordinates[b].contains(&c)
    }
}
