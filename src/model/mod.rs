//! The compiled model: every name resolved to an index, every number in nalgebra types, the
//! defaults filled in. Nothing here knows XML; `compile` builds it from a `format::Document`
//! and is where the validation rules about meaning live.

mod compile;
mod inertia;

pub use compile::compile;
pub use inertia::{check_inertia, combined_inertia};

use crate::format::document::{CurveSet, Effort, TendonModel};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

/// Default specific tension σ, Pa (docs/method.md §4; the thesis's 330 kPa).
pub const DEFAULT_MAX_STRESS: f64 = 330_000.0;
/// Default tendon strain at Fom for the `thesis` linear tendon (docs/method.md §4: what the
/// thesis's Appendix C fibre lengths and Table 7 tendons imply).
pub const DEFAULT_TENDON_STRAIN_AT_FOM: f64 = 0.0335;
/// Most dependent coordinates a model may have (all constraints together): a rule of the model
/// that `compile` enforces, so the constraint solve can work on stack arrays of this size.
pub const MAX_DEPENDENT: usize = 8;
/// Default gravity, m/s², ground frame (Y up).
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, -9.80665, 0.0];

pub type BodyIndex = usize;
pub type JointIndex = usize;
pub type CoordinateIndex = usize;
pub type MarkerIndex = usize;

#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    /// m/s², ground frame.
    pub gravity: Vector3<f64>,
    pub bodies: Vec<Body>,
    /// The one fixed body.
    pub ground: BodyIndex,
    /// Parents before children, so forward kinematics is one pass.
    pub joints: Vec<Joint>,
    pub coordinates: Vec<Coordinate>,
    /// Every body's markers, in document order.
    pub markers: Vec<Marker>,
    pub constraints: Vec<EllipsoidContact>,
    pub muscles: Vec<Muscle>,
    pub protocols: Vec<Protocol>,
}

#[derive(Clone, Debug)]
pub struct Body {
    pub name: String,
    /// kg; 0 for the ground.
    pub mass: f64,
    /// Mass centre, body frame, m.
    pub mass_center: Vector3<f64>,
    /// Inertia about the mass centre, body frame, kg·m².
    pub inertia: Matrix3<f64>,
    pub point_masses: Vec<PointMass>,
    /// How the report draws it (`<Outline>`): per outline, the markers it runs through; two are
    /// a segment, more a filled polygon.
    pub outlines: Vec<Vec<MarkerIndex>>,
    /// The joint whose child this body is (`None` for the ground).
    pub joint: Option<JointIndex>,
}

#[derive(Clone, Debug)]
pub struct PointMass {
    pub name: String,
    /// Body frame, m.
    pub location: Vector3<f64>,
    /// kg.
    pub mass: f64,
}

#[derive(Clone, Debug)]
pub struct Joint {
    pub name: String,
    pub parent: BodyIndex,
    pub child: BodyIndex,
    /// Joint centre in the parent frame, m.
    pub location: Vector3<f64>,
    /// Fixed rotation of the joint frame relative to the parent.
    pub orientation: Rotation3<f64>,
    /// Applied in order, each about its axis in the frame the previous ones reached.
    pub rotations: Vec<JointRotation>,
}

#[derive(Clone, Debug)]
pub struct JointRotation {
    pub coordinate: CoordinateIndex,
    pub axis: Unit<Vector3<f64>>,
}

#[derive(Clone, Debug)]
pub struct Coordinate {
    pub name: String,
    /// rad.
    pub default: f64,
    pub min: f64,
    pub max: f64,
    pub locked: bool,
    /// The joint whose rotation it drives (`None`: it drives none, a warning).
    pub joint: Option<JointIndex>,
}

#[derive(Clone, Debug)]
pub struct Marker {
    pub name: String,
    pub body: BodyIndex,
    /// Body frame, m.
    pub location: Vector3<f64>,
}

/// Points held on an ellipsoid surface; `dependent[i]` are solved from the other coordinates.
#[derive(Clone, Debug)]
pub struct EllipsoidContact {
    pub name: String,
    pub body: BodyIndex,
    /// Body frame, m.
    pub center: Vector3<f64>,
    /// Semi-axes, m.
    pub radii: Vector3<f64>,
    /// Ellipsoid axes in the body frame.
    pub orientation: Rotation3<f64>,
    pub points: Vec<ContactPoint>,
    pub dependent: Vec<CoordinateIndex>,
}

#[derive(Clone, Debug)]
pub struct ContactPoint {
    pub name: String,
    pub body: BodyIndex,
    /// Body frame, m.
    pub location: Vector3<f64>,
}

/// A point fixed to a body.
#[derive(Clone, Debug)]
pub struct Attachment {
    pub body: BodyIndex,
    /// Body frame, m.
    pub location: Vector3<f64>,
}

/// A cylinder's or sphere's frame on its body.
#[derive(Clone, Debug)]
pub struct ObstacleFrame {
    pub body: BodyIndex,
    /// Origin of the obstacle frame in the body frame, m.
    pub location: Vector3<f64>,
    /// Obstacle axes in the body frame.
    pub orientation: Rotation3<f64>,
}

/// +1 for a right-handed wrap about the obstacle's z axis, −1 for left-handed.
pub type Sense = f64;

#[derive(Clone, Debug)]
pub struct CylinderObstacle {
    pub frame: ObstacleFrame,
    pub radius: f64,
    /// For drawing and export only.
    pub length: Option<f64>,
    pub sense: Sense,
}

#[derive(Clone, Debug)]
pub enum Obstacle {
    Cylinder(CylinderObstacle),
    DoubleCylinder {
        u: CylinderObstacle,
        v: CylinderObstacle,
    },
    /// A great circle has one shortest way round, so a sphere takes no sense.
    Sphere {
        frame: ObstacleFrame,
        radius: f64,
    },
    Stub {
        frame: ObstacleFrame,
        radius: f64,
        length: Option<f64>,
        sense: Sense,
    },
}

/// Origin, via points, insertion; the obstacle (if any) wraps the segment that starts at
/// `points[obstacle_after]`.
#[derive(Clone, Debug)]
pub struct MusclePath {
    pub points: Vec<Attachment>,
    pub obstacle: Option<(usize, Obstacle)>,
}

/// A fitted length with its optional bounds, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameter {
    pub value: f64,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// A muscle length parameter the fit can change: Lom or Lst.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum MuscleParameter {
    OptimalFiberLength,
    TendonSlackLength,
}

impl MuscleParameter {
    /// Both, in the order the fit lists them.
    pub const ALL: [MuscleParameter; 2] = [
        MuscleParameter::OptimalFiberLength,
        MuscleParameter::TendonSlackLength,
    ];

    /// Its element in the model file (`<optimal_fiber_length>`, `<tendon_slack_length>`).
    pub fn element_name(self) -> &'static str {
        match self {
            MuscleParameter::OptimalFiberLength => "optimal_fiber_length",
            MuscleParameter::TendonSlackLength => "tendon_slack_length",
        }
    }

    /// Its short name on the command line: `lom`, `lst`.
    pub fn symbol(self) -> &'static str {
        match self {
            MuscleParameter::OptimalFiberLength => "lom",
            MuscleParameter::TendonSlackLength => "lst",
        }
    }

    /// Its symbol in the field's writing: `Lom`, `Lst`.
    pub fn label(self) -> &'static str {
        match self {
            MuscleParameter::OptimalFiberLength => "Lom",
            MuscleParameter::TendonSlackLength => "Lst",
        }
    }

    pub fn of(self, m: &Muscle) -> &Parameter {
        match self {
            MuscleParameter::OptimalFiberLength => &m.optimal_fiber_length,
            MuscleParameter::TendonSlackLength => &m.tendon_slack_length,
        }
    }

    pub fn of_mut(self, m: &mut Muscle) -> &mut Parameter {
        match self {
            MuscleParameter::OptimalFiberLength => &mut m.optimal_fiber_length,
            MuscleParameter::TendonSlackLength => &mut m.tendon_slack_length,
        }
    }
}

impl std::str::FromStr for MuscleParameter {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        MuscleParameter::ALL
            .into_iter()
            .find(|p| p.symbol() == s)
            .ok_or_else(|| format!("expected `lom` or `lst`, found `{s}`"))
    }
}

/// Where a muscle's maximal isometric force comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Strength {
    /// m³; Fom = max_stress · volume / Lom.
    Volume(f64),
    /// N.
    MaxIsometricForce(f64),
}

#[derive(Clone, Debug)]
pub struct Muscle {
    pub name: String,
    pub path: MusclePath,
    pub optimal_fiber_length: Parameter,
    pub tendon_slack_length: Parameter,
    pub strength: Strength,
    /// Pa.
    pub max_stress: f64,
    pub curves: CurveSet,
    pub tendon_strain_at_fom: f64,
    pub tendon: TendonModel,
    /// rad.
    pub pennation_angle: f64,
}

impl Muscle {
    /// Fom, N.
    pub fn max_isometric_force(&self) -> f64 {
        match self.strength {
            Strength::Volume(v) => self.max_stress * v / self.optimal_fiber_length.value,
            Strength::MaxIsometricForce(f) => f,
        }
    }
}

/// atan2(v·toward, v·zero) with v from marker `from` to marker `to`, ground frame.
#[derive(Clone, Debug)]
pub struct AngleMeasure {
    pub from: MarkerIndex,
    pub to: MarkerIndex,
    pub zero: Unit<Vector3<f64>>,
    pub toward: Unit<Vector3<f64>>,
    /// Subtract the value at the default pose.
    pub relative_to_default: bool,
}

#[derive(Clone, Debug)]
pub struct Protocol {
    pub name: String,
    pub effort: Effort,
    pub apparatus: Attachment,
    /// The joint whose centre starts the humeral axis.
    pub humeral_joint: JointIndex,
    /// Required humeral-axis direction, ground frame.
    pub humeral_direction: Unit<Vector3<f64>>,
    pub medial_epicondyle: MarkerIndex,
    pub lateral_epicondyle: MarkerIndex,
    /// Epicondyle-axis direction before internal rotation, ground frame.
    pub epicondyle_reference: Unit<Vector3<f64>>,
    /// rad.
    pub internal_rotation: f64,
    /// Coordinates held, with their values.
    pub fixed: Vec<(CoordinateIndex, f64)>,
    /// How the maximal force is found.
    pub method: crate::format::document::Method,
    /// Joints the static method holds by reactions, between the ground and the apparatus body.
    pub stabilised: Vec<JointIndex>,
    pub elevation: AngleMeasure,
    pub protraction: AngleMeasure,
}

impl Model {
    pub fn body_index(&self, name: &str) -> Option<BodyIndex> {
        self.bodies.iter().position(|b| b.name == name)
    }
    pub fn coordinate_index(&self, name: &str) -> Option<CoordinateIndex> {
        self.coordinates.iter().position(|c| c.name == name)
    }
    pub fn marker_index(&self, name: &str) -> Option<MarkerIndex> {
        self.markers.iter().position(|m| m.name == name)
    }
    pub fn muscle_index(&self, name: &str) -> Option<usize> {
        self.muscles.iter().position(|m| m.name == name)
    }
    pub fn protocol_index(&self, name: &str) -> Option<usize> {
        self.protocols.iter().position(|p| p.name == name)
    }

    /// The coordinates `protocol` holds: its fixed ones and the locked ones, sorted.
    pub fn held_coordinates(&self, protocol: &Protocol) -> Vec<CoordinateIndex> {
        let mut held: Vec<CoordinateIndex> = protocol.fixed.iter().map(|(c, _)| *c).collect();
        held.extend((0..self.coordinates.len()).filter(|&c| self.coordinates[c].locked));
        held.sort_unstable();
        held.dedup();
        held
    }

    /// The coordinates of the joint whose child carries the constraints' contact points (the
    /// acromioclavicular joint's in the shoulder model: the scapula's rotations), in its order;
    /// none without a constraint.
    pub fn contact_joint_coordinates(&self) -> Vec<CoordinateIndex> {
        let body = self
            .constraints
            .iter()
            .flat_map(|c| c.points.iter())
            .map(|p| p.body)
            .next();
        self.joints
            .iter()
            .find(|j| Some(j.child) == body)
            .map(|j| j.rotations.iter().map(|r| r.coordinate).collect())
            .unwrap_or_default()
    }

    /// `validate`'s summary: "4 bodies, 3 joints, 9 coordinates, 1 constraint, 19 muscles, 4 protocols".
    pub fn summary(&self) -> String {
        fn n(count: usize, one: &str, many: &str) -> String {
            format!("{count} {}", if count == 1 { one } else { many })
        }
        [
            n(self.bodies.len(), "body", "bodies"),
            n(self.joints.len(), "joint", "joints"),
            n(self.coordinates.len(), "coordinate", "coordinates"),
            n(self.constraints.len(), "constraint", "constraints"),
            n(self.muscles.len(), "muscle", "muscles"),
            n(self.protocols.len(), "protocol", "protocols"),
        ]
        .join(", ")
    }
}

/// Body-fixed X-Y-Z rotation (OpenSim's `xyz_body_rotation`): R = Rx(a)·Ry(b)·Rz(c).
pub fn body_fixed_xyz(angles: [f64; 3]) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::x_axis(), angles[0])
        * Rotation3::from_axis_angle(&Vector3::y_axis(), angles[1])
        * Rotation3::from_axis_angle(&Vector3::z_axis(), angles[2])
}

/// Body-fixed X-Y-Z angles of a rotation (the inverse of [`body_fixed_xyz`]).
pub fn xyz_angles(r: &Rotation3<f64>) -> [f64; 3] {
    let m = r.matrix();
    let b = m[(0, 2)].clamp(-1.0, 1.0).asin();
    let a = (-m[(1, 2)]).atan2(m[(2, 2)]);
    let c = (-m[(0, 1)]).atan2(m[(0, 0)]);
    [a, b, c]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xyz_angles_invert_body_fixed_xyz() {
        for a in [
            [0.0, 0.0, 0.0],
            [0.3, -0.2, 1.1],
            [2.4193, -1.4218, 0.9781],
            [-1.0, 0.5, -2.5],
        ] {
            let back = xyz_angles(&body_fixed_xyz(a));
            let r1 = body_fixed_xyz(a);
            let r2 = body_fixed_xyz(back);
            assert!(
                (r1.matrix() - r2.matrix()).norm() < 1e-12,
                "{a:?} -> {back:?}"
            );
        }
    }
}
