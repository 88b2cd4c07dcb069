//! The model file's types, one per XML element, mirroring the XML one to one.
//!
//! These are the single source of the format: the XML reader (`read.rs`) and writer (`write.rs`)
//! map them to elements and attributes of the same names, serde maps them to JSON, and schemars
//! derives the JSON Schema (`schemas/model.schema.json`) from them. `docs/format.md` is the
//! reference. Units are SI throughout: m, kg, kg·m², N, Pa, rad.
//!
//! Optional values stay `None` when absent so that writing a document gives back what was read;
//! the compiled model (`crate::model`) fills in the defaults.

use super::spanned::{At, Spanned};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Three numbers `x y z` in the frame of the element's body (m, or rad for orientations).
pub type Vec3 = [f64; 3];

/// Body-fixed X-Y-Z rotation angles in rad, as OpenSim's `xyz_body_rotation`.
pub type Orientation = [f64; 3];

/// Inertia about the mass centre in the body frame, kg·m²: `xx yy zz xy xz yz` (OpenSim's order).
pub type Inertia = [f64; 6];

/// The root element `<Model>`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Document {
    /// The model's name.
    pub name: Spanned<String>,
    /// Version of this file format; 1 is the only one so far.
    #[schemars(extend("const" = 1))]
    pub format: Spanned<u32>,
    /// Free text: sources and licences of the model's numbers.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-xml" = {"element": "credits"}))]
    pub credits: Option<Spanned<String>>,
    /// Gravity in the ground frame, m/s² (default `0 -9.80665 0`). Used only where a command is
    /// asked to include gravity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-xml" = {"element": "gravity"}))]
    pub gravity: Option<Spanned<Vec3>>,
    /// `<Bodies>`: the rigid bodies; exactly one is the ground.
    #[schemars(extend("x-xml" = {"element": "Body", "wrapper": "Bodies", "required": true}))]
    pub bodies: Vec<Body>,
    /// `<Joints>`: one joint per non-ground body; together they form a tree rooted at the ground.
    #[schemars(extend("x-xml" = {"element": "Joint", "wrapper": "Joints"}))]
    pub joints: Vec<Joint>,
    /// `<Coordinates>`: the generalized coordinates the joints' rotations are bound to.
    #[schemars(extend("x-xml" = {"element": "Coordinate", "wrapper": "Coordinates"}))]
    pub coordinates: Vec<Coordinate>,
    /// `<Constraints>`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    #[schemars(extend("x-xml" = {"variants": true, "wrapper": "Constraints"}))]
    pub constraints: Vec<Constraint>,
    /// `<Muscles>`: model-wide muscle defaults and the muscles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-xml" = {"element": "Muscles"}))]
    pub muscles: Option<MuscleSet>,
    /// `<Protocols>`: how each kind of exercise is performed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    #[schemars(extend("x-xml" = {"element": "Protocol", "wrapper": "Protocols"}))]
    pub protocols: Vec<Protocol>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// `<Body>`: a rigid body with its frame, inertial properties and markers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(extend("x-xml" = {"sequence": ["mass", "mass_center", "inertia", "point_masses", "markers", "outlines"]}))]
#[serde(deny_unknown_fields)]
pub struct Body {
    pub name: Spanned<String>,
    /// `true` for the one fixed body (the thorax in the shoulder model); it has no inertia.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground: Option<Spanned<bool>>,
    /// kg, > 0; required for every body but the ground.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-xml" = {"element": "mass"}))]
    pub mass: Option<Spanned<f64>>,
    /// Mass centre in the body frame, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-xml" = {"element": "mass_center"}))]
    pub mass_center: Option<Spanned<Vec3>>,
    /// About the mass centre, body frame, kg·m²: `xx yy zz xy xz yz`; positive definite.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-xml" = {"element": "inertia"}))]
    pub inertia: Option<Spanned<Inertia>>,
    /// `<PointMass>`: masses lumped at points of this body (e.g. forearm and hand at the elbow).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    #[schemars(extend("x-xml" = {"element": "PointMass"}))]
    pub point_masses: Vec<PointMass>,
    /// `<Marker>`: named points of this body.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    #[schemars(extend("x-xml" = {"element": "Marker"}))]
    pub markers: Vec<Marker>,
    /// `<Outline>`: how the report draws this body, by markers of the model.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    #[schemars(extend("x-xml" = {"element": "Outline"}))]
    pub outlines: Vec<Outline>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// `<PointMass name location mass>`: a particle fixed to its body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PointMass {
    pub name: Spanned<String>,
    /// m, in the body frame.
    pub location: Spanned<Vec3>,
    /// kg, > 0.
    pub mass: Spanned<f64>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// `<Marker name location>`: a named point; names are unique in the whole model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Marker {
    pub name: Spanned<String>,
    /// m, in the body frame.
    pub location: Spanned<Vec3>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// `<Outline markers>`: the body's shape in the report's drawings, through markers of the model
/// (on this or another body) at the posture: two markers are a thick segment (a long bone), three
/// or more a filled polygon (a flat bone). A body without one is drawn by its joint centres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Outline {
    /// Marker names, space-separated, at least two, each once.
    pub markers: Spanned<Vec<String>>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// `<Joint>`: the child body's frame is the parent's, moved to `location_in_parent`, turned by
/// `orientation_in_parent`, then turned by each `<Rotation>` in order about its body-fixed axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Joint {
    pub name: Spanned<String>,
    /// Name of the parent body.
    pub parent: Spanned<String>,
    /// Name of the child body.
    pub child: Spanned<String>,
    /// The joint centre in the parent frame, m; the child frame's origin sits there.
    pub location_in_parent: Spanned<Vec3>,
    /// Fixed rotation of the joint frame in the parent, body-fixed X-Y-Z angles, rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation_in_parent: Option<Spanned<Orientation>>,
    /// `<Rotation>`: applied in document order.
    #[schemars(extend("x-xml" = {"element": "Rotation"}))]
    pub rotations: Vec<Rotation>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// `<Rotation coordinate axis>`: a rotation by the coordinate's value about `axis`, expressed in
/// the frame reached by the rotations before it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Rotation {
    /// Name of the coordinate that drives this rotation.
    pub coordinate: Spanned<String>,
    /// Direction of the rotation axis; non-zero, normalised when compiled.
    pub axis: Spanned<Vec3>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// `<Coordinate name default min max locked>`: a joint angle, rad.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Coordinate {
    pub name: Spanned<String>,
    /// Value in the default pose, rad; `min <= default <= max`.
    pub default: Spanned<f64>,
    /// Lower limit, rad.
    pub min: Spanned<f64>,
    /// Upper limit, rad.
    pub max: Spanned<f64>,
    /// A locked coordinate stays at its default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub locked: Option<Spanned<bool>>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// An element of `<Constraints>`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub enum Constraint {
    EllipsoidContact(EllipsoidContact),
}

/// `<EllipsoidContact>`: each `<Point>` stays on the surface of an ellipsoid fixed to `body`:
/// |diag(radii)⁻¹ Rᵀ (x − center)|² = 1. The `dependent` coordinates, one per point, are solved
/// from the others.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EllipsoidContact {
    pub name: Spanned<String>,
    /// The body the ellipsoid is fixed to.
    pub body: Spanned<String>,
    /// Ellipsoid centre in the body frame, m.
    pub center: Spanned<Vec3>,
    /// Semi-axes along the ellipsoid's own x, y, z, m, each > 0.
    pub radii: Spanned<Vec3>,
    /// Ellipsoid axes in the body frame, body-fixed X-Y-Z angles, rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<Spanned<Orientation>>,
    /// Space-separated names of the coordinates solved from this constraint.
    pub dependent: Spanned<Vec<String>>,
    /// `<Point>`: two or more points on other bodies.
    #[schemars(extend("x-xml" = {"element": "Point"}))]
    pub points: Vec<ContactPoint>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// `<Point name body location>` of an ellipsoid contact.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ContactPoint {
    pub name: Spanned<String>,
    pub body: Spanned<String>,
    /// m, in the body frame.
    pub location: Spanned<Vec3>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// Which curves a muscle's force comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum CurveSet {
    /// The curves the thesis's model used: tabulated active force–length, exponential passive,
    /// linear tendon.
    #[default]
    Thesis,
    /// OpenSim's Thelen2003Muscle defaults.
    Thelen2003,
}

impl CurveSet {
    pub const NAMES: [&'static str; 2] = ["thesis", "thelen2003"];
    pub fn name(self) -> &'static str {
        match self {
            CurveSet::Thesis => "thesis",
            CurveSet::Thelen2003 => "thelen2003",
        }
    }
}

/// The tendon model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum TendonModel {
    /// The tendon stretches with force (its curve from the curve set).
    #[default]
    Compliant,
    /// The tendon keeps its slack length.
    Rigid,
}

impl TendonModel {
    pub const NAMES: [&'static str; 2] = ["compliant", "rigid"];
    pub fn name(self) -> &'static str {
        match self {
            TendonModel::Compliant => "compliant",
            TendonModel::Rigid => "rigid",
        }
    }
}

/// `<Muscles max_stress curves tendon_strain_at_fom tendon>`: defaults for every muscle, and the
/// muscles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MuscleSet {
    /// Specific tension σ, Pa (default 330000): Fom = σ·volume/Lom.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_stress: Option<Spanned<f64>>,
    /// Default curve set (default `thesis`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub curves: Option<Spanned<CurveSet>>,
    /// Tendon strain at Fom for the linear tendon of the `thesis` curves (default 0.0335).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tendon_strain_at_fom: Option<Spanned<f64>>,
    /// Default tendon model (default `compliant`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tendon: Option<Spanned<TendonModel>>,
    /// `<Muscle>`.
    #[serde(default)]
    #[schemars(extend("x-xml" = {"element": "Muscle"}))]
    pub muscles: Vec<Muscle>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// `<Muscle>`: one musculotendon unit. Its path is `<Origin>`, any `<ViaPoint>`s, at most one
/// obstacle, `<Insertion>`, in document order; then its parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(extend("x-xml" = {"sequence": [
    "path", "optimal_fiber_length", "tendon_slack_length",
    {"one_of": ["volume", "max_isometric_force"]}, "pennation_angle"
]}))]
#[serde(deny_unknown_fields)]
pub struct Muscle {
    pub name: Spanned<String>,
    /// Overrides the model's `max_stress`, Pa.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_stress: Option<Spanned<f64>>,
    /// Overrides the model's curve set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub curves: Option<Spanned<CurveSet>>,
    /// Overrides the model's tendon strain at Fom.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tendon_strain_at_fom: Option<Spanned<f64>>,
    /// Overrides the model's tendon model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tendon: Option<Spanned<TendonModel>>,
    /// The path, in order from origin to insertion.
    #[schemars(extend("x-xml" = {"variants": true, "content": [
        "Origin",
        {"many": "ViaPoint"},
        {"optional": [{"one_of": ["Cylinder", "DoubleCylinder", "Sphere", "Stub"]}, {"many": "ViaPoint"}]},
        "Insertion"
    ]}))]
    pub path: Vec<PathElement>,
    /// Lom, m.
    #[schemars(extend("x-xml" = {"element": "optimal_fiber_length"}))]
    pub optimal_fiber_length: Parameter,
    /// Lst, m.
    #[schemars(extend("x-xml" = {"element": "tendon_slack_length"}))]
    pub tendon_slack_length: Parameter,
    /// Muscle volume, m³; Fom = max_stress·volume/Lom. Give this or `max_isometric_force`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-xml" = {"element": "volume"}))]
    pub volume: Option<Spanned<f64>>,
    /// Fom, N, given directly (then it does not change with Lom).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-xml" = {"element": "max_isometric_force"}))]
    pub max_isometric_force: Option<Spanned<f64>>,
    /// Pennation angle at optimal fibre length, rad, in [0, π/2) (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-xml" = {"element": "pennation_angle"}))]
    pub pennation_angle: Option<Spanned<f64>>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// A fitted muscle parameter: `<optimal_fiber_length min="…" max="…">value</…>`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// m, > 0.
    #[schemars(extend("x-xml" = {"text": true}))]
    pub value: Spanned<f64>,
    /// Lower bound for `fit`, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<Spanned<f64>>,
    /// Upper bound for `fit`, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<Spanned<f64>>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// One element of a muscle's path.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub enum PathElement {
    Origin(PathPoint),
    ViaPoint(PathPoint),
    Cylinder(Cylinder),
    DoubleCylinder(Box<DoubleCylinder>),
    Sphere(Sphere),
    Stub(Stub),
    Insertion(PathPoint),
}

impl PathElement {
    pub fn element_name(&self) -> &'static str {
        match self {
            PathElement::Origin(_) => "Origin",
            PathElement::ViaPoint(_) => "ViaPoint",
            PathElement::Cylinder(_) => "Cylinder",
            PathElement::DoubleCylinder(_) => "DoubleCylinder",
            PathElement::Sphere(_) => "Sphere",
            PathElement::Stub(_) => "Stub",
            PathElement::Insertion(_) => "Insertion",
        }
    }

    pub fn is_obstacle(&self) -> bool {
        matches!(
            self,
            PathElement::Cylinder(_)
                | PathElement::DoubleCylinder(_)
                | PathElement::Sphere(_)
                | PathElement::Stub(_)
        )
    }
}

/// `<Origin>`, `<ViaPoint>`, `<Insertion>`: a point fixed to a body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PathPoint {
    pub body: Spanned<String>,
    /// m, in the body frame.
    pub location: Spanned<Vec3>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// The sense in which a path wraps about an obstacle's local z axis, seen from origin to
/// insertion: `right` is a right-handed (counter-clockwise seen from +z) turn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum WrapSense {
    #[default]
    Right,
    Left,
}

impl WrapSense {
    pub const NAMES: [&'static str; 2] = ["right", "left"];
    pub fn name(self) -> &'static str {
        match self {
            WrapSense::Right => "right",
            WrapSense::Left => "left",
        }
    }
}

/// `<Cylinder>`: an infinite cylinder along its local z axis (Garner & Pandy); `length` is for
/// drawing and export only.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Cylinder {
    pub body: Spanned<String>,
    /// A point on the axis, in the body frame, m.
    pub location: Spanned<Vec3>,
    /// Body-fixed X-Y-Z angles of the cylinder frame, rad; its z axis is the cylinder axis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<Spanned<Orientation>>,
    /// m, > 0.
    pub radius: Spanned<f64>,
    /// m, > 0; drawing and export only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<Spanned<f64>>,
    pub wrap: Spanned<WrapSense>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// `<DoubleCylinder>`: the path wraps first over `<UCylinder>` then over `<VCylinder>`
/// (Garner & Pandy's U and V cylinders; each may sit on its own body).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DoubleCylinder {
    #[schemars(extend("x-xml" = {"element": "UCylinder"}))]
    pub u_cylinder: Cylinder,
    #[schemars(extend("x-xml" = {"element": "VCylinder"}))]
    pub v_cylinder: Cylinder,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// `<Sphere>`: the path follows the great circle through its end points, the short way round (a
/// great circle has one shortest way, so there is no wrap sense).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Sphere {
    pub body: Spanned<String>,
    /// Centre in the body frame, m.
    pub location: Spanned<Vec3>,
    /// Body-fixed X-Y-Z angles of the sphere frame, rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<Spanned<Orientation>>,
    /// m, > 0.
    pub radius: Spanned<f64>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// `<Stub>`: a cylinder along the local −z axis from the origin, capped there by a hemisphere of
/// the same radius centred at the origin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Stub {
    pub body: Spanned<String>,
    /// Centre of the cap in the body frame, m.
    pub location: Spanned<Vec3>,
    /// Body-fixed X-Y-Z angles of the stub frame, rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<Spanned<Orientation>>,
    /// m, > 0.
    pub radius: Spanned<f64>,
    /// Length of the cylinder part, m, > 0; drawing and export only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<Spanned<f64>>,
    pub wrap: Spanned<WrapSense>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// Whether the subject pulls the humerus toward the shoulder or pushes it away.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Effort {
    /// Toward the glenohumeral joint (elevation, retraction).
    #[default]
    Proximal,
    /// Away from it (depression, protraction).
    Distal,
}

impl Effort {
    pub const NAMES: [&'static str; 2] = ["proximal", "distal"];
    pub fn name(self) -> &'static str {
        match self {
            Effort::Proximal => "proximal",
            Effort::Distal => "distal",
        }
    }
}

/// How an exercise's maximal force is found (docs/method.md §5 and §8).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The thesis's: the apparatus force of the constrained accelerations, each muscle fully
    /// on or off by the sign of its gain.
    #[default]
    Thesis,
    /// Static equilibrium at rest: the largest apparatus force the muscles can hold, the thorax
    /// only pushing, the stabilised joints held.
    Static,
}

impl Method {
    pub const NAMES: [&'static str; 2] = ["thesis", "static"];
    pub fn name(self) -> &'static str {
        match self {
            Method::Thesis => "thesis",
            Method::Static => "static",
        }
    }
}

/// `<Protocol name effort method>`: how one kind of maximal isometric exercise is performed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(extend("x-xml" = {"sequence": ["apparatus", "humeral_axis", "axial_rotation", "fixed", "stabilised", "elevation", "protraction"]}))]
#[serde(deny_unknown_fields)]
pub struct Protocol {
    /// Referred to by the `protocol` column of a targets file.
    pub name: Spanned<String>,
    pub effort: Spanned<Effort>,
    /// How the maximal force is found (default `thesis`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<Spanned<Method>>,
    /// `<Apparatus>`: where the apparatus holds the arm.
    #[schemars(extend("x-xml" = {"element": "Apparatus"}))]
    pub apparatus: Apparatus,
    /// `<HumeralAxis>`: the required direction of the humerus.
    #[schemars(extend("x-xml" = {"element": "HumeralAxis"}))]
    pub humeral_axis: HumeralAxis,
    /// `<AxialRotation>`: the required spin of the humerus about its axis.
    #[schemars(extend("x-xml" = {"element": "AxialRotation"}))]
    pub axial_rotation: AxialRotation,
    /// `<Fixed>`: coordinates held during the exercise.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    #[schemars(extend("x-xml" = {"element": "Fixed"}))]
    pub fixed: Vec<Fixed>,
    /// `<Stabilised>`: joints held by structures the model leaves out (the static method).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    #[schemars(extend("x-xml" = {"element": "Stabilised"}))]
    pub stabilised: Vec<Stabilised>,
    /// `<Elevation>`: the elevation angle measure.
    #[schemars(extend("x-xml" = {"element": "Elevation"}))]
    pub elevation: AngleMeasure,
    /// `<Protraction>`: the protraction angle measure.
    #[schemars(extend("x-xml" = {"element": "Protraction"}))]
    pub protraction: AngleMeasure,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// `<Apparatus body location>`: the point (the elbow) that the apparatus holds along the humeral
/// axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Apparatus {
    pub body: Spanned<String>,
    /// m, in the body frame.
    pub location: Spanned<Vec3>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// `<HumeralAxis joint direction>`: the line from `joint`'s centre to the apparatus point must
/// point along `direction` (ground frame).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HumeralAxis {
    /// The joint whose child is the apparatus body (the glenohumeral joint).
    pub joint: Spanned<String>,
    /// Non-zero; normalised when compiled.
    pub direction: Spanned<Vec3>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// `<AxialRotation medial lateral reference internal_rotation>`: the epicondyle axis (from the
/// `medial` to the `lateral` marker), projected normal to the humeral axis, must point along
/// `reference` (ground frame, projected likewise) turned by `internal_rotation` about the humeral
/// axis, medially.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AxialRotation {
    /// The medial epicondyle marker (EM).
    pub medial: Spanned<String>,
    /// The lateral epicondyle marker (EL).
    pub lateral: Spanned<String>,
    /// Direction of the epicondyle axis before internal rotation, ground frame; non-zero and
    /// not along the humeral axis.
    pub reference: Spanned<Vec3>,
    /// rad (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub internal_rotation: Option<Spanned<f64>>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// `<Fixed coordinate value>`: a coordinate held at `value` (default: its default) during the
/// exercise.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Fixed {
    pub coordinate: Spanned<String>,
    /// rad, inside the coordinate's range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<Spanned<f64>>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// `<Stabilised joint>`: a joint the static method holds by reactions instead of balancing it:
/// it stands for the rotator cuff and deltoid, which the model leaves out and which span the
/// joint from the scapula. The thesis method ignores it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Stabilised {
    /// A joint between the ground and the apparatus body.
    pub joint: Spanned<String>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}

/// What an angle measure is relative to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum AngleReference {
    /// The angle minus its value at the default pose (with the constraints solved).
    #[default]
    Default,
    /// The angle as measured.
    Absolute,
}

impl AngleReference {
    pub const NAMES: [&'static str; 2] = ["default", "absolute"];
    pub fn name(self) -> &'static str {
        match self {
            AngleReference::Default => "default",
            AngleReference::Absolute => "absolute",
        }
    }
}

/// `<Elevation>` / `<Protraction from to zero toward reference>`: with v the vector from marker
/// `from` to marker `to` in the ground frame, the angle is atan2(v·toward, v·zero).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AngleMeasure {
    /// Marker at the start of the measured vector (IJ).
    pub from: Spanned<String>,
    /// Marker at its end (AC).
    pub to: Spanned<String>,
    /// Ground-frame direction of angle zero (lateral, `1 0 0`); non-zero.
    pub zero: Spanned<Vec3>,
    /// Ground-frame direction of a quarter turn (up `0 1 0`, or anterior `0 0 -1`); non-zero and
    /// not parallel to `zero`.
    pub toward: Spanned<Vec3>,
    /// Default `default`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<Spanned<AngleReference>>,
    #[serde(skip)]
    #[schemars(skip)]
    pub at: At,
}
