//! The model as an OpenSim 4.6 `.osim` document.
//!
//! The ground body becomes OpenSim's `/ground`; every other body a `Body` (point masses folded
//! into its mass, mass centre and inertia exactly, by the parallel-axis theorem); every joint a
//! `CustomJoint` with the same rotation axes in the same order (OpenSim's `SpatialTransform`
//! rotations are body-fixed, as ours); coordinates keep their names, defaults and ranges;
//! markers go to the `MarkerSet`; muscles become `Thelen2003Muscle`s (or
//! `Millard2012EquilibriumMuscle`s) with Fom, Lom, Lst and the pennation angle. Paths without
//! obstacles are `GeometryPath`s. Obstacles, `Wrap::Scholz`: a `Scholz2015GeometryPath` over
//! `ContactCylinder`s / `ContactSphere`s (exact geodesics in OpenSim), each contact hint taken
//! from our own path at the default pose; `Wrap::Classic`: a `GeometryPath` with `PathWrap`s
//! over `WrapCylinder`s / `WrapSphere`s in the bodies' wrap-object sets, a cylinder's quadrant
//! `all` where our path wraps the shorter way at the default pose, else the side it wraps on. A double cylinder is its two cylinders in order;
//! a stub, a cylinder and a sphere at its frame.
//!
//! What OpenSim cannot hold is a warning (returned, for stderr) and the same text as a comment
//! at the top of the file: the ellipsoid constraints (the coordinates are exported at the solved
//! default pose), the protocols, the `thesis` curve set, a stub's cap, a wrap sense, and the
//! classic wrap objects' approximations.

mod hints;
mod joints;
mod paths;

pub use hints::contact_hints;

use crate::format::write::{escape, format_number};
use crate::kinematics::{ConstraintSolver, Frames};
use crate::model::{Model, Obstacle, combined_inertia};
use joints::{independent_axes, intermediate, joint_set};
use nalgebra::Vector3;
use std::fmt::Write;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum OsimError {
    #[error("the default pose cannot be solved: {0}")]
    DefaultPose(crate::kinematics::ConstraintError),
}

/// How obstacles are exported.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Wrap {
    /// `Scholz2015GeometryPath` on contact geometry: exact geodesics.
    #[default]
    Scholz,
    /// `WrapCylinder` / `WrapSphere` with `PathWrap`: what most OpenSim models use.
    Classic,
}

/// The OpenSim muscle class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MuscleClass {
    #[default]
    Thelen2003,
    Millard2012,
}

impl MuscleClass {
    fn tag(self) -> &'static str {
        match self {
            MuscleClass::Thelen2003 => "Thelen2003Muscle",
            MuscleClass::Millard2012 => "Millard2012EquilibriumMuscle",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Options {
    pub wrap: Wrap,
    pub muscle: MuscleClass,
}

/// An export: the `.osim` text and what it could not carry over.
#[derive(Clone, Debug, PartialEq)]
pub struct Osim {
    pub text: String,
    pub warnings: Vec<String>,
}

pub(super) fn v3(v: &Vector3<f64>) -> String {
    format!(
        "{} {} {}",
        format_number(v.x),
        format_number(v.y),
        format_number(v.z)
    )
}

/// The OpenSim path of a body: `/ground` for the ground, `/bodyset/<name>` otherwise.
pub(super) fn frame_path(model: &Model, body: usize) -> String {
    if body == model.ground {
        "/ground".into()
    } else {
        format!("/bodyset/{}", escape(&model.bodies[body].name))
    }
}

/// The whole `.osim` text with the default options (Scholz paths, Thelen muscles).
pub fn to_osim(model: &Model) -> Result<String, OsimError> {
    export(model, &Options::default()).map(|o| o.text)
}

/// The what the model cannot carry into OpenSim, in words.
fn warnings(model: &Model, options: &Options) -> Vec<String> {
    let mut w = Vec::new();
    for c in &model.constraints {
        w.push(format!(
            "constraint '{}': OpenSim has no two-point ellipsoid contact; the coordinates are exported at the solved default pose, and in OpenSim the scapula is not held on the thorax",
            c.name
        ));
    }
    if !model.protocols.is_empty() {
        w.push(format!(
            "{} exercise protocols are not exported (OpenSim has no such element)",
            model.protocols.len()
        ));
    }
    let thesis: Vec<&str> = model
        .muscles
        .iter()
        .filter(|m| m.curves == crate::format::document::CurveSet::Thesis)
        .map(|m| m.name.as_str())
        .collect();
    if !thesis.is_empty() {
        w.push(format!(
            "{} muscles use the 'thesis' curve set; the {} takes OpenSim's default curves instead",
            thesis.len(),
            options.muscle.tag()
        ));
    }
    let with = |keep: &dyn Fn(&Obstacle) -> bool| -> Vec<&str> {
        model
            .muscles
            .iter()
            .filter(|m| m.path.obstacle.as_ref().is_some_and(|(_, o)| keep(o)))
            .map(|m| m.name.as_str())
            .collect()
    };
    let stubs = with(&|o| matches!(o, Obstacle::Stub { .. }));
    if !stubs.is_empty() {
        w.push(format!(
            "the stubs of {} become a whole cylinder and a sphere at the stub's frame (OpenSim has no capped cylinder); the paths agree where ours stays on the cylinder part or on the cap",
            stubs.join(", ")
        ));
    }
    match options.wrap {
        Wrap::Scholz => {
            let sensed = with(&|o| !matches!(o, Obstacle::Sphere { .. }));
            if !sensed.is_empty() {
                w.push(format!(
                    "the cylinders of {}: a Scholz cable takes no wrap sense; it starts from our path at the default pose (its contact hint; lifted off the surfaces our path clears there) and may settle on another geodesic elsewhere",
                    sensed.join(", ")
                ));
            }
        }
        Wrap::Classic => {
            let all = with(&|_| true);
            if !all.is_empty() {
                w.push(format!(
                    "the obstacles of {}: WrapCylinder/WrapSphere approximate the geodesic (WrapCylinder: up to 3.4e-5 m longer than the exact helix), and a quadrant is a side, not a sense: 'all' (the shorter way) where our path wraps the shorter way at the default pose, else its side there",
                    all.join(", ")
                ));
            }
        }
    }
    w
}

/// The model as OpenSim 4.6 `.osim` text, with what it could not carry over.
pub fn export(model: &Model, options: &Options) -> Result<Osim, OsimError> {
    let solver = ConstraintSolver::new(model).map_err(OsimError::DefaultPose)?;
    let mut frames = Frames::new(model);
    frames.update(model, &solver.default_pose);
    let warnings = warnings(model, options);
    // Classic wrap objects live in their body's wrap-object set: collected first.
    let mut wrap_objects: Vec<String> = vec![String::new(); model.bodies.len()];
    let mut o = String::new();
    let _ = writeln!(o, "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>");
    let _ = writeln!(
        o,
        "<!-- Written by model-tool {} from model '{}'. -->",
        env!("CARGO_PKG_VERSION"),
        escape(&model.name)
    );
    for w in &warnings {
        let _ = writeln!(o, "<!-- Not carried over: {} -->", esc_comment(w));
    }
    let _ = writeln!(o, "<OpenSimDocument Version=\"40600\">");
    let _ = writeln!(o, "  <Model name=\"{}\">", escape(&model.name));
    let _ = writeln!(o, "    <gravity>{}</gravity>", v3(&model.gravity));
    let forces = paths::forces(model, options, &frames, &mut wrap_objects);
    let _ = writeln!(
        o,
        "    <Ground name=\"ground\">{}</Ground>",
        wrap_set(&wrap_objects[model.ground])
    );
    body_set(&mut o, model, &wrap_objects);
    joint_set(&mut o, model, &solver.default_pose);
    let (force_set, contact) = forces;
    let _ = writeln!(o, "    <ForceSet name=\"forceset\"><objects>");
    o.push_str(&force_set);
    let _ = writeln!(o, "    </objects></ForceSet>");
    marker_set(&mut o, model);
    let _ = writeln!(
        o,
        "    <ContactGeometrySet name=\"contactgeometryset\"><objects>"
    );
    o.push_str(&contact);
    let _ = writeln!(o, "    </objects></ContactGeometrySet>");
    let _ = writeln!(o, "  </Model>");
    let _ = writeln!(o, "</OpenSimDocument>");
    Ok(Osim { text: o, warnings })
}

/// A body's `<WrapObjectSet>` holding `objects`, or nothing when there are none.
fn wrap_set(objects: &str) -> String {
    if objects.is_empty() {
        String::new()
    } else {
        format!(
            "<WrapObjectSet name=\"wrapobjectset\"><objects>\n{objects}      </objects></WrapObjectSet>"
        )
    }
}

/// The `<BodySet>`: every body but the ground, point masses folded in, with its wrap objects;
/// then the massless bodies of the joints exported as chains.
fn body_set(o: &mut String, model: &Model, wrap_objects: &[String]) {
    let _ = writeln!(o, "    <BodySet name=\"bodyset\"><objects>");
    for (i, b) in model.bodies.iter().enumerate() {
        if i == model.ground {
            continue;
        }
        let (m, c, inertia) = combined_inertia(&model.bodies[i]);
        let six = [
            inertia[(0, 0)],
            inertia[(1, 1)],
            inertia[(2, 2)],
            inertia[(0, 1)],
            inertia[(0, 2)],
            inertia[(1, 2)],
        ];
        let _ = writeln!(
            o,
            "      <Body name=\"{}\"><mass>{}</mass><mass_center>{}</mass_center><inertia>{}</inertia>{}</Body>",
            escape(&b.name),
            format_number(m),
            v3(&c),
            six.iter()
                .map(|&x| format_number(x))
                .collect::<Vec<_>>()
                .join(" "),
            wrap_set(&wrap_objects[i])
        );
    }
    for j in model.joints.iter().filter(|j| !independent_axes(j)) {
        for k in 1..j.rotations.len() {
            let _ = writeln!(
                o,
                "      <Body name=\"{}\"><mass>0</mass><mass_center>0 0 0</mass_center><inertia>0 0 0 0 0 0</inertia></Body>",
                escape(&intermediate(&j.name, k))
            );
        }
    }
    let _ = writeln!(o, "    </objects></BodySet>");
}

/// The `<MarkerSet>`.
fn marker_set(o: &mut String, model: &Model) {
    let _ = writeln!(o, "    <MarkerSet name=\"markerset\"><objects>");
    for mk in &model.markers {
        let _ = writeln!(
            o,
            "      <Marker name=\"{}\"><socket_parent_frame>{}</socket_parent_frame><location>{}</location></Marker>",
            escape(&mk.name),
            frame_path(model, mk.body),
            v3(&mk.location)
        );
    }
    let _ = writeln!(o, "    </objects></MarkerSet>");
}

/// Text safe inside an XML comment (no "--").
fn esc_comment(s: &str) -> String {
    s.replace("--", "- -")
}
