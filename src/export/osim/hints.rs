//! Where our paths touch each exported surface: the Scholz cable's contact hints and the
//! classic WrapCylinder quadrants, worked out from our own paths at the default pose. Geometry
//! only; `paths.rs` writes the XML.

use crate::kinematics::Frames;
use crate::model::{CylinderObstacle, Model, Obstacle, ObstacleFrame};
use crate::path::Placement;
use crate::path::segment::nearest_to_origin;
use nalgebra::Vector3;

/// One surface of an obstacle as OpenSim sees it.
pub(super) struct Surface<'a> {
    pub frame: &'a ObstacleFrame,
    pub radius: f64,
    /// A cylinder (with its drawing length), else a sphere.
    pub cylinder: Option<f64>,
}

/// The surfaces an obstacle is exported as, in path order.
pub(super) fn surfaces<'a>(obstacle: &'a Obstacle) -> Vec<Surface<'a>> {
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
pub(super) fn scholz_hint(
    model: &Model,
    frames: &Frames,
    muscle: usize,
    surface: &Surface,
) -> Vector3<f64> {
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
pub(super) fn classic_quadrant(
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
