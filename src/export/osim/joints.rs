//! The joints as OpenSim CustomJoints.

use super::{frame_path, v3};
use crate::format::write::{escape, format_number};
use crate::model::{Model, xyz_angles};
use nalgebra::{Rotation3, Vector3};
use std::fmt::Write;

/// Whether a joint's rotation axes can share one CustomJoint (OpenSim needs them independent).
pub(super) fn independent_axes(j: &crate::model::Joint) -> bool {
    let a: Vec<Vector3<f64>> = j.rotations.iter().map(|r| r.axis.into_inner()).collect();
    match a.len() {
        0 | 1 => true,
        2 => a[0].cross(&a[1]).norm() > 1e-6,
        3 => a[0].cross(&a[1]).dot(&a[2]).abs() > 1e-6,
        _ => false,
    }
}

/// The massless body after rotation `k` of a joint exported as a chain.
pub(super) fn intermediate(joint: &str, k: usize) -> String {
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
    spatial_transform(o, model, rotations);
    let _ = writeln!(o, "      </CustomJoint>");
}

/// A CustomJoint's `<SpatialTransform>`: the joint's rotations first, then constant rotations
/// about independent axes to fill the three slots, and three constant translations.
fn spatial_transform(o: &mut String, model: &Model, rotations: &[(usize, Vector3<f64>)]) {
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
}

/// The `<JointSet>`: a CustomJoint per joint, or a chain of them through massless bodies where
/// the joint's axes are not independent.
pub(super) fn joint_set(o: &mut String, model: &Model, default_pose: &[f64]) {
    let _ = writeln!(o, "    <JointSet name=\"jointset\"><objects>");
    for j in &model.joints {
        if independent_axes(j) {
            let rotations: Vec<(usize, Vector3<f64>)> = j
                .rotations
                .iter()
                .map(|r| (r.coordinate, r.axis.into_inner()))
                .collect();
            custom_joint(
                o,
                model,
                default_pose,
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
                    o,
                    model,
                    default_pose,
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
}
