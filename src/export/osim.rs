//! The model as an OpenSim 4.6 `.osim` document.
//!
//! The ground body becomes OpenSim's `/ground`; every other body a `Body` (point masses folded
//! into its mass, mass centre and inertia exactly, by the parallel-axis theorem); every joint a
//! `CustomJoint` with the same rotation axes in the same order (OpenSim's `SpatialTransform`
//! rotations are body-fixed, as ours); coordinates keep their names, defaults and ranges;
//! markers go to the `MarkerSet`; muscles become `Thelen2003Muscle`s with Fom, Lom, Lst and the
//! pennation angle. Paths without obstacles are `GeometryPath`s; a single cylinder or sphere is
//! a `Scholz2015GeometryPath` over a `ContactCylinder` / `ContactSphere` (exact geodesics in
//! OpenSim), its contact hint taken from our own path at the default pose.

use crate::format::write::format_number;
use crate::kinematics::{ConstraintSolver, Frames};
use crate::model::{Model, Obstacle};
use crate::path::Placement;
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::fmt::Write;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum OsimError {
    #[error(
        "muscle '{muscle}': its {obstacle} has no OpenSim 4.6 counterpart in this export yet (single cylinders and spheres are exported)"
    )]
    Obstacle {
        muscle: String,
        obstacle: &'static str,
    },
    #[error("the default pose cannot be solved: {0}")]
    DefaultPose(String),
}

/// Body-fixed X-Y-Z angles of a rotation (the inverse of `model::body_fixed_xyz`).
pub fn xyz_angles(r: &Rotation3<f64>) -> [f64; 3] {
    let m = r.matrix();
    let b = m[(0, 2)].clamp(-1.0, 1.0).asin();
    let a = (-m[(1, 2)]).atan2(m[(2, 2)]);
    let c = (-m[(0, 1)]).atan2(m[(0, 0)]);
    [a, b, c]
}

fn v3(v: &Vector3<f64>) -> String {
    format!(
        "{} {} {}",
        format_number(v.x),
        format_number(v.y),
        format_number(v.z)
    )
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The body's mass, mass centre and inertia (about the mass centre, matrix elements) with its
/// point masses included.
pub fn combined_inertia(model: &Model, body: usize) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let b = &model.bodies[body];
    let mass: f64 = b.mass + b.point_masses.iter().map(|p| p.mass).sum::<f64>();
    if b.point_masses.is_empty() || mass == 0.0 {
        return (b.mass, b.mass_center, b.inertia);
    }
    let com = (b.mass * b.mass_center
        + b.point_masses
            .iter()
            .map(|p| p.mass * p.location)
            .sum::<Vector3<f64>>())
        / mass;
    let shift =
        |m: f64, d: Vector3<f64>| m * (d.norm_squared() * Matrix3::identity() - d * d.transpose());
    let mut inertia = b.inertia + shift(b.mass, b.mass_center - com);
    for p in &b.point_masses {
        inertia += shift(p.mass, p.location - com);
    }
    (mass, com, inertia)
}

/// The OpenSim path of a body: `/ground` for the ground, `/bodyset/<name>` otherwise.
fn frame_path(model: &Model, body: usize) -> String {
    if body == model.ground {
        "/ground".into()
    } else {
        format!("/bodyset/{}", esc(&model.bodies[body].name))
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
    let _ = writeln!(o, "      <CustomJoint name=\"{}\">", esc(name));
    let _ = writeln!(
        o,
        "        <socket_parent_frame>{}</socket_parent_frame><socket_child_frame>{}</socket_child_frame>",
        esc(&parent_frame),
        esc(&child_frame)
    );
    let _ = writeln!(o, "        <coordinates>");
    for &(c, _) in rotations {
        let coord = &model.coordinates[c];
        let _ = writeln!(
            o,
            "          <Coordinate name=\"{}\"><default_value>{}</default_value><range>{} {}</range><clamped>false</clamped><locked>{}</locked></Coordinate>",
            esc(&coord.name),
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
        esc(&parent_frame),
        v3(location),
        v3(&Vector3::from(xyz_angles(orientation)))
    );
    let _ = writeln!(
        o,
        "          <PhysicalOffsetFrame name=\"{}\"><socket_parent>{child}</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>",
        esc(&child_frame)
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
                    esc(&model.coordinates[c].name),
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

/// The whole `.osim` text.
pub fn to_osim(model: &Model) -> Result<String, OsimError> {
    let solver = ConstraintSolver::new(model).map_err(|e| OsimError::DefaultPose(e.to_string()))?;
    let mut frames = Frames::new(model);
    frames.update(model, &solver.default_pose);
    let mut o = String::new();
    let _ = writeln!(o, "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>");
    let _ = writeln!(
        o,
        "<!-- Written by model-tool {} from model '{}'. -->",
        env!("CARGO_PKG_VERSION"),
        esc(&model.name)
    );
    let _ = writeln!(o, "<OpenSimDocument Version=\"40600\">");
    let _ = writeln!(o, "  <Model name=\"{}\">", esc(&model.name));
    let _ = writeln!(o, "    <gravity>{}</gravity>", v3(&model.gravity));
    let _ = writeln!(o, "    <Ground name=\"ground\"/>");
    let _ = writeln!(o, "    <BodySet name=\"bodyset\"><objects>");
    for (i, b) in model.bodies.iter().enumerate() {
        if i == model.ground {
            continue;
        }
        let (m, c, inertia) = combined_inertia(model, i);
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
            "      <Body name=\"{}\"><mass>{}</mass><mass_center>{}</mass_center><inertia>{}</inertia></Body>",
            esc(&b.name),
            format_number(m),
            v3(&c),
            six.iter()
                .map(|&x| format_number(x))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    for j in model.joints.iter().filter(|j| !independent_axes(j)) {
        for k in 1..j.rotations.len() {
            let _ = writeln!(
                o,
                "      <Body name=\"{}\"><mass>0</mass><mass_center>0 0 0</mass_center><inertia>0 0 0 0 0 0</inertia></Body>",
                esc(&intermediate(&j.name, k))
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
                    format!("/bodyset/{}", esc(&intermediate(&j.name, k)))
                };
                let child = if k + 1 == j.rotations.len() {
                    frame_path(model, j.child)
                } else {
                    format!("/bodyset/{}", esc(&intermediate(&j.name, k + 1)))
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
    let mut contact = String::new();
    let _ = writeln!(o, "    <ForceSet name=\"forceset\"><objects>");
    for (mi, m) in model.muscles.iter().enumerate() {
        let _ = writeln!(o, "      <Thelen2003Muscle name=\"{}\">", esc(&m.name));
        let point = |o: &mut String, name: &str, body: usize, location: &Vector3<f64>| {
            let _ = writeln!(
                o,
                "<PathPoint name=\"{name}\"><socket_parent_frame>{}</socket_parent_frame><location>{}</location></PathPoint>",
                frame_path(model, body),
                v3(location)
            );
        };
        match &m.path.obstacle {
            None => {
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
                let _ = writeln!(o, "        </objects></PathPointSet></GeometryPath>");
            }
            Some((after, obstacle)) => {
                let (kind, frame, radius) = match obstacle {
                    Obstacle::Cylinder(c) => ("ContactCylinder", &c.frame, c.radius),
                    Obstacle::Sphere { frame, radius } => ("ContactSphere", frame, *radius),
                    Obstacle::DoubleCylinder { .. } => {
                        return Err(OsimError::Obstacle {
                            muscle: m.name.clone(),
                            obstacle: "double cylinder",
                        });
                    }
                    Obstacle::Stub { .. } => {
                        return Err(OsimError::Obstacle {
                            muscle: m.name.clone(),
                            obstacle: "stub",
                        });
                    }
                };
                let name = format!("{}_obstacle", m.name);
                let hint = contact_hint(model, &frames, mi).unwrap_or_else(Vector3::x);
                let _ = writeln!(
                    contact,
                    "      <{kind} name=\"{}\"><socket_frame>{}</socket_frame><location>{}</location><orientation>{}</orientation><radius>{}</radius></{kind}>",
                    esc(&name),
                    frame_path(model, frame.body),
                    v3(&frame.location),
                    v3(&Vector3::from(xyz_angles(&frame.orientation))),
                    format_number(radius)
                );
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
                    if k == *after {
                        let _ = writeln!(
                            o,
                            "          <Scholz2015GeometryPathObstacle name=\"obstacle_0\"><socket_contact_geometry>/contactgeometryset/{}</socket_contact_geometry><contact_hint>{}</contact_hint></Scholz2015GeometryPathObstacle>",
                            esc(&name),
                            v3(&hint)
                        );
                    }
                }
                let _ = writeln!(o, "        </path_elements></Scholz2015GeometryPath>");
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
        let _ = writeln!(o, "      </Thelen2003Muscle>");
    }
    let _ = writeln!(o, "    </objects></ForceSet>");
    let _ = writeln!(o, "    <MarkerSet name=\"markerset\"><objects>");
    for mk in &model.markers {
        let _ = writeln!(
            o,
            "      <Marker name=\"{}\"><socket_parent_frame>{}</socket_parent_frame><location>{}</location></Marker>",
            esc(&mk.name),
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
    Ok(o)
}

/// Where on its obstacle a muscle's path touches at `frames` (the middle of its arc), in the
/// obstacle frame; out of contact, the surface point nearest the straight line. `None` for a
/// muscle without a single cylinder or sphere.
pub fn contact_hint(model: &Model, frames: &Frames, muscle: usize) -> Option<Vector3<f64>> {
    let (frame, radius, cylinder) = match &model.muscles[muscle].path.obstacle {
        Some((_, Obstacle::Cylinder(c))) => (&c.frame, c.radius, true),
        Some((_, Obstacle::Sphere { frame, radius })) => (frame, *radius, false),
        _ => return None,
    };
    let paths = crate::path::MusclePaths::new(model);
    let o = Placement::new(frames, frame);
    let local: Vec<Vector3<f64>> = paths
        .points(model, frames, muscle)
        .iter()
        .map(|p| o.to_local(p))
        .collect();
    let distance = |p: &Vector3<f64>| if cylinder { p.xy().norm() } else { p.norm() };
    let on_surface: Vec<&Vector3<f64>> = local
        .iter()
        .filter(|p| (distance(p) - radius).abs() < 1e-9)
        .collect();
    if let Some(mid) = on_surface.get(on_surface.len() / 2) {
        return Some(**mid);
    }
    let (a, b) = (local[0], local[local.len() - 1]);
    let d = b - a;
    let t = (-a.dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
    let mut near = a + t * d;
    if cylinder {
        near.z = 0.0;
    }
    Some(radius * near.try_normalize(0.0).unwrap_or_else(Vector3::x))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::body_fixed_xyz;

    #[test]
    fn angles_round_trip() {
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
