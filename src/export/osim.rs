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

use crate::format::write::escape;
use crate::format::write::format_number;
use crate::kinematics::{ConstraintSolver, Frames};
use crate::model::{
    CylinderObstacle, Model, Obstacle, ObstacleFrame, combined_inertia, xyz_angles,
};
use crate::path::Placement;
use crate::path::segment::nearest_to_origin;
use nalgebra::{Rotation3, Vector3};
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

/// One surface of an obstacle as OpenSim sees it.
struct Surface<'a> {
    frame: &'a ObstacleFrame,
    radius: f64,
    /// A cylinder (with its drawing length), else a sphere.
    cylinder: Option<f64>,
}

/// The surfaces an obstacle is exported as, in path order.
fn surfaces<'a>(obstacle: &'a Obstacle) -> Vec<Surface<'a>> {
    let cylinder = |c: &'a CylinderObstacle| Surface {
        frame: &c.frame,
        radius: c.radius,
        cylinder: Some(c.length.unwrap_or(DEFAULT_LENGTH)),
    };
    match obstacle {
        Obstacle::Cylinder(c) => vec![cylinder(c)],
        Obstacle::DoubleCylinder { u, v } => vec![cylinder(u), cylinder(v)],
        Obstacle::Sphere { frame, radius } => vec![Surface {
            frame,
            radius: *radius,
            cylinder: None,
        }],
        Obstacle::Stub {
            frame,
            radius,
            length,
            ..
        } => vec![
            Surface {
                frame,
                radius: *radius,
                cylinder: Some(length.unwrap_or(DEFAULT_LENGTH)),
            },
            Surface {
                frame,
                radius: *radius,
                cylinder: None,
            },
        ],
    }
}

/// A cylinder's length where the model gives none (drawing only: both tools' cylinders are
/// infinite for wrapping... except OpenSim's WrapCylinder, which this bounds).
const DEFAULT_LENGTH: f64 = 0.3;

fn v3(v: &Vector3<f64>) -> String {
    format!(
        "{} {} {}",
        format_number(v.x),
        format_number(v.y),
        format_number(v.z)
    )
}

/// The OpenSim path of a body: `/ground` for the ground, `/bodyset/<name>` otherwise.
fn frame_path(model: &Model, body: usize) -> String {
    if body == model.ground {
        "/ground".into()
    } else {
        format!("/bodyset/{}", escape(&model.bodies[body].name))
    }
}

/// Whether a joint's rotation axes can share one CustomJoint (OpenSim needs them independent).
fn independent_axes(j: &crate::model::Joint) -> bool {
    let a: Vec<Vector3<f64>> = j.rotations.iter().map(|r| r.axis.into_inner()).collect();
    match a.len() {
        0 | 1 => true,
        2 => a[0].cross(&a[1]).norm() > 1e-6,
        3 => a[0].cross(&a[1]).dot(&a[2]).abs() > 1e-6,
        _ => false,
    }
}

/// The massless body after rotation `k` of a joint exported as a chain.
fn intermediate(joint: &str, k: usize) -> String {
    format!("{joint}_{k}")
}

/// One CustomJoint: its offset frame on the parent, its child frame, up to three rotations
/// (coordinate, axis), the remaining slots constant on independent axes.
#[allow(clippy::too_many_arguments)]
fn custom_joint(
    o: &mut String,
    model: &Model,
    default_pose: &[f64],
    name: &str,
    parent: &str,
    location: &Vector3<f64>,
    orientation: &Rotation3<f64>,
    child: &str,
    rotations: &[(usize, Vector3<f64>)],
) {
    let (parent_frame, child_frame) = (format!("{name}_offset"), format!("{name}_child"));
    let _ = writeln!(o, "      <CustomJoint name=\"{}\">", escape(name));
    let _ = writeln!(
        o,
        "        <socket_parent_frame>{}</socket_parent_frame><socket_child_frame>{}</socket_child_frame>",
        escape(&parent_frame),
        escape(&child_frame)
    );
    let _ = writeln!(o, "        <coordinates>");
    for &(c, _) in rotations {
        let coord = &model.coordinates[c];
        let _ = writeln!(
            o,
            "          <Coordinate name=\"{}\"><default_value>{}</default_value><range>{} {}</range><clamped>false</clamped><locked>{}</locked></Coordinate>",
            escape(&coord.name),
            format_number(default_pose[c]),
            format_number(coord.min),
            format_number(coord.max),
            coord.locked
        );
    }
    let _ = writeln!(o, "        </coordinates>");
    let _ = writeln!(o, "        <frames>");
    let _ = writeln!(
        o,
        "          <PhysicalOffsetFrame name=\"{}\"><socket_parent>{parent}</socket_parent><translation>{}</translation><orientation>{}</orientation></PhysicalOffsetFrame>",
        escape(&parent_frame),
        v3(location),
        v3(&Vector3::from(xyz_angles(orientation)))
    );
    let _ = writeln!(
        o,
        "          <PhysicalOffsetFrame name=\"{}\"><socket_parent>{child}</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>",
        escape(&child_frame)
    );
    let _ = writeln!(o, "        </frames>");
    let _ = writeln!(o, "        <SpatialTransform>");
    let mut axes: Vec<Vector3<f64>> = rotations.iter().map(|r| r.1).collect();
    for candidate in [Vector3::x(), Vector3::y(), Vector3::z()] {
        if axes.len() == 3 {
            break;
        }
        let independent = match axes.len() {
            0 => true,
            1 => axes[0].cross(&candidate).norm() > 1e-6,
            _ => axes[0].cross(&axes[1]).dot(&candidate).abs() > 1e-6,
        };
        if independent {
            axes.push(candidate);
        }
    }
    for (k, axis) in axes.iter().enumerate() {
        match rotations.get(k) {
            Some(&(c, _)) => {
                let _ = writeln!(
                    o,
                    "          <TransformAxis name=\"rotation{}\"><coordinates>{}</coordinates><axis>{}</axis><LinearFunction name=\"function\"><coefficients>1 0</coefficients></LinearFunction></TransformAxis>",
                    k + 1,
                    escape(&model.coordinates[c].name),
                    v3(axis)
                );
            }
            None => {
                let _ = writeln!(
                    o,
                    "          <TransformAxis name=\"rotation{}\"><axis>{}</axis><Constant name=\"function\"><value>0</value></Constant></TransformAxis>",
                    k + 1,
                    v3(axis)
                );
            }
        }
    }
    for (k, axis) in ["1 0 0", "0 1 0", "0 0 1"].iter().enumerate() {
        let _ = writeln!(
            o,
            "          <TransformAxis name=\"translation{}\"><axis>{axis}</axis><Constant name=\"function\"><value>0</value></Constant></TransformAxis>",
            k + 1
        );
    }
    let _ = writeln!(o, "        </SpatialTransform>");
    let _ = writeln!(o, "      </CustomJoint>");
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
    let forces = forces(model, options, &frames, &mut wrap_objects);
    let wrap_set = |objects: &str| {
        if objects.is_empty() {
            String::new()
        } else {
            format!(
                "<WrapObjectSet name=\"wrapobjectset\"><objects>\n{objects}      </objects></WrapObjectSet>"
            )
        }
    };
    let _ = writeln!(
        o,
        "    <Ground name=\"ground\">{}</Ground>",
        wrap_set(&wrap_objects[model.ground])
    );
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
    let _ = writeln!(o, "    <JointSet name=\"jointset\"><objects>");
    for j in &model.joints {
        if independent_axes(j) {
            let rotations: Vec<(usize, Vector3<f64>)> = j
                .rotations
                .iter()
                .map(|r| (r.coordinate, r.axis.into_inner()))
                .collect();
            custom_joint(
                &mut o,
                model,
                &solver.default_pose,
                &j.name,
                &frame_path(model, j.parent),
                &j.location,
                &j.orientation,
                &frame_path(model, j.child),
                &rotations,
            );
        } else {
            // One CustomJoint per rotation through massless bodies, as DAS3 does: OpenSim refuses
            // collinear axes (a y-z-y Euler sequence) in one CustomJoint.
            for (k, r) in j.rotations.iter().enumerate() {
                let parent = if k == 0 {
                    frame_path(model, j.parent)
                } else {
                    format!("/bodyset/{}", escape(&intermediate(&j.name, k)))
                };
                let child = if k + 1 == j.rotations.len() {
                    frame_path(model, j.child)
                } else {
                    format!("/bodyset/{}", escape(&intermediate(&j.name, k + 1)))
                };
                let (location, orientation) = if k == 0 {
                    (j.location, j.orientation)
                } else {
                    (Vector3::zeros(), Rotation3::identity())
                };
                custom_joint(
                    &mut o,
                    model,
                    &solver.default_pose,
                    &format!("{}_{}", j.name, k + 1),
                    &parent,
                    &location,
                    &orientation,
                    &child,
                    &[(r.coordinate, r.axis.into_inner())],
                );
            }
        }
    }
    let _ = writeln!(o, "    </objects></JointSet>");
    let (force_set, contact) = forces;
    let _ = writeln!(o, "    <ForceSet name=\"forceset\"><objects>");
    o.push_str(&force_set);
    let _ = writeln!(o, "    </objects></ForceSet>");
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

/// The muscles (the force set's contents) and the contact geometry they use; classic wrap
/// objects go into `wrap_objects` by body.
fn forces(
    model: &Model,
    options: &Options,
    frames: &Frames,
    wrap_objects: &mut [String],
) -> (String, String) {
    let mut o = String::new();
    let mut contact = String::new();
    let tag = options.muscle.tag();
    for (mi, m) in model.muscles.iter().enumerate() {
        let _ = writeln!(o, "      <{tag} name=\"{}\">", escape(&m.name));
        let point = |o: &mut String, name: &str, body: usize, location: &Vector3<f64>| {
            let _ = writeln!(
                o,
                "<PathPoint name=\"{name}\"><socket_parent_frame>{}</socket_parent_frame><location>{}</location></PathPoint>",
                frame_path(model, body),
                v3(location)
            );
        };
        let surfaces = m
            .path
            .obstacle
            .as_ref()
            .map(|(after, ob)| (*after, surfaces(ob)));
        match (&surfaces, options.wrap) {
            (Some((after, list)), Wrap::Scholz) => {
                let _ = writeln!(
                    o,
                    "        <Scholz2015GeometryPath name=\"path\"><path_elements>"
                );
                for (k, p) in m.path.points.iter().enumerate() {
                    let _ = write!(
                        o,
                        "          <Scholz2015GeometryPathPoint name=\"path_point_{k}\">"
                    );
                    point(&mut o, "pathpoint", p.body, &p.location);
                    o.push_str("          </Scholz2015GeometryPathPoint>\n");
                    if k != *after {
                        continue;
                    }
                    for (s, surface) in list.iter().enumerate() {
                        let name = format!("{}_obstacle{}", m.name, s);
                        let kind = if surface.cylinder.is_some() {
                            "ContactCylinder"
                        } else {
                            "ContactSphere"
                        };
                        let _ = writeln!(
                            contact,
                            "      <{kind} name=\"{}\"><socket_frame>{}</socket_frame><location>{}</location><orientation>{}</orientation><radius>{}</radius></{kind}>",
                            escape(&name),
                            frame_path(model, surface.frame.body),
                            v3(&surface.frame.location),
                            v3(&Vector3::from(xyz_angles(&surface.frame.orientation))),
                            format_number(surface.radius)
                        );
                        let hint = scholz_hint(model, frames, mi, surface);
                        let _ = writeln!(
                            o,
                            "          <Scholz2015GeometryPathObstacle name=\"obstacle_{s}\"><socket_contact_geometry>/contactgeometryset/{}</socket_contact_geometry><contact_hint>{}</contact_hint></Scholz2015GeometryPathObstacle>",
                            escape(&name),
                            v3(&hint)
                        );
                    }
                }
                let _ = writeln!(o, "        </path_elements></Scholz2015GeometryPath>");
            }
            _ => {
                let _ = writeln!(
                    o,
                    "        <GeometryPath name=\"path\"><PathPointSet><objects>"
                );
                for (k, p) in m.path.points.iter().enumerate() {
                    o.push_str("          ");
                    point(
                        &mut o,
                        &format!("{}_point{}", m.name, k),
                        p.body,
                        &p.location,
                    );
                }
                let _ = write!(o, "        </objects></PathPointSet>");
                if let Some((_, list)) = &surfaces {
                    let _ = write!(o, "<PathWrapSet><objects>");
                    for (s, surface) in list.iter().enumerate() {
                        let name = format!("{}_wrap{}", m.name, s);
                        let translation = v3(&surface.frame.location);
                        let rotation = v3(&Vector3::from(xyz_angles(&surface.frame.orientation)));
                        let object = match surface.cylinder {
                            Some(length) => format!(
                                "<WrapCylinder name=\"{}\"><xyz_body_rotation>{rotation}</xyz_body_rotation><translation>{translation}</translation><quadrant>{}</quadrant><radius>{}</radius><length>{}</length></WrapCylinder>",
                                escape(&name),
                                classic_quadrant(model, frames, mi, s, surface),
                                format_number(surface.radius),
                                format_number(length)
                            ),
                            None => format!(
                                "<WrapSphere name=\"{}\"><xyz_body_rotation>{rotation}</xyz_body_rotation><translation>{translation}</translation><quadrant>all</quadrant><radius>{}</radius></WrapSphere>",
                                escape(&name),
                                format_number(surface.radius)
                            ),
                        };
                        let _ = writeln!(wrap_objects[surface.frame.body], "        {object}");
                        let _ = write!(
                            o,
                            "<PathWrap name=\"pathwrap{s}\"><wrap_object>{}</wrap_object><method>hybrid</method></PathWrap>",
                            escape(&name)
                        );
                    }
                    let _ = write!(o, "</objects></PathWrapSet>");
                }
                let _ = writeln!(o, "</GeometryPath>");
            }
        }
        let _ = writeln!(
            o,
            "        <max_isometric_force>{}</max_isometric_force><optimal_fiber_length>{}</optimal_fiber_length><tendon_slack_length>{}</tendon_slack_length><pennation_angle_at_optimal>{}</pennation_angle_at_optimal>",
            format_number(m.max_isometric_force()),
            format_number(m.optimal_fiber_length.value),
            format_number(m.tendon_slack_length.value),
            format_number(m.pennation_angle)
        );
        let _ = writeln!(o, "      </{tag}>");
    }
    (o, contact)
}

/// Text safe inside an XML comment (no "--").
fn esc_comment(s: &str) -> String {
    s.replace("--", "- -")
}

/// Per surface of the muscle's obstacle (in the order the export writes them), where its path
/// touches it at `frames` (the middle of its points on it), in the surface's frame; `None` for a
/// surface the path does not touch there. Empty without an obstacle.
pub fn contact_hints(model: &Model, frames: &Frames, muscle: usize) -> Vec<Option<Vector3<f64>>> {
    match &model.muscles[muscle].path.obstacle {
        Some((_, o)) => surfaces(o)
            .iter()
            .map(|s| contact_point(&local_points(model, frames, muscle, s), s))
            .collect(),
        None => Vec::new(),
    }
}

/// The Scholz obstacle's `contact_hint`: where our path touches the surface at the default
/// pose; NaN where it does not, which makes OpenSim's cable start lifted off that surface and
/// touch down only where its straight line meets it. (A hint on a surface the path clears kept
/// the cable wrapped round it: pmjc's humeral cylinder added 2.0–2.6 cm at every posture.)
fn scholz_hint(model: &Model, frames: &Frames, muscle: usize, surface: &Surface) -> Vector3<f64> {
    contact_point(&local_points(model, frames, muscle, surface), surface)
        .unwrap_or_else(|| Vector3::repeat(f64::NAN))
}

/// The middle of the path `points` (in `surface`'s frame) that lie on `surface`.
fn contact_point(points: &[Vector3<f64>], surface: &Surface) -> Option<Vector3<f64>> {
    let distance = |p: &Vector3<f64>| {
        if surface.cylinder.is_some() {
            p.xy().norm()
        } else {
            p.norm()
        }
    };
    let on_surface: Vec<&Vector3<f64>> = points
        .iter()
        .filter(|p| (distance(p) - surface.radius).abs() < 1e-9)
        .collect();
    on_surface.get(on_surface.len() / 2).map(|p| **p)
}

/// The muscle's path points at `frames` in `surface`'s frame.
fn local_points(
    model: &Model,
    frames: &Frames,
    muscle: usize,
    surface: &Surface,
) -> Vec<Vector3<f64>> {
    let o = Placement::new(frames, surface.frame);
    crate::path::MusclePaths::new(model)
        .points(model, frames, muscle)
        .iter()
        .map(|p| o.to_local(p))
        .collect()
}

/// The side of `surface` the muscle's path is on at `frames`: where it touches it, else the
/// surface point nearest the straight line between the path's ends (surface frame).
fn surface_hint(model: &Model, frames: &Frames, muscle: usize, surface: &Surface) -> Vector3<f64> {
    let points = local_points(model, frames, muscle, surface);
    if let Some(p) = contact_point(&points, surface) {
        return p;
    }
    let mut near = nearest_to_origin(&points[0], &points[points.len() - 1]);
    if surface.cylinder.is_some() {
        near.z = 0.0;
    }
    surface.radius * near.try_normalize(0.0).unwrap_or_else(Vector3::x)
}

/// OpenSim's quadrant for a cylinder wrapped on the side of `hint` (obstacle frame): the axis
/// of the frame's x–y plane the hint lies furthest along.
fn quadrant(hint: &Vector3<f64>) -> &'static str {
    if hint.x.abs() >= hint.y.abs() {
        if hint.x >= 0.0 { "+x" } else { "-x" }
    } else if hint.y >= 0.0 {
        "+y"
    } else {
        "-y"
    }
}

/// The WrapCylinder quadrant for surface `index` of muscle `muscle`'s obstacle: `all` (OpenSim
/// wraps the shorter way) where our path at the default pose wraps the shorter way round that
/// cylinder, else the side it wraps on there. Measured on the default model (docs/export.md):
/// always the sided quadrant made OpenSim wrap four paths the other way round at the exercise
/// postures (up to 1.05 m too long); always `all` broke the example model, whose path wraps the
/// longer way by its sense (4.9 mm).
fn classic_quadrant(
    model: &Model,
    frames: &Frames,
    muscle: usize,
    index: usize,
    surface: &Surface,
) -> &'static str {
    let mut flipped = model.clone();
    match &mut flipped.muscles[muscle].path.obstacle {
        Some((_, Obstacle::Cylinder(c))) => c.sense = -c.sense,
        Some((_, Obstacle::DoubleCylinder { u, v })) => {
            let c = if index == 0 { u } else { v };
            c.sense = -c.sense;
        }
        Some((_, Obstacle::Stub { sense, .. })) => *sense = -*sense,
        _ => return "all",
    }
    let length = |m: &Model| {
        let mut paths = crate::path::MusclePaths::new(m);
        paths.update(m, frames, false);
        paths.lengths[muscle]
    };
    if length(model) <= length(&flipped) + 1e-12 {
        "all"
    } else {
        quadrant(&surface_hint(model, frames, muscle, surface))
    }
}
