//! Where an imported obstacle sits on its path, and which way a cylinder is wrapped: worked out
//! from the imported model at its default pose (OpenSim gives a wrap object for the whole path
//! and a quadrant; the format wants the segment it wraps and a sense).

use super::Quadrants;
use crate::diagnostic::{Diagnostics, Severity, Span};
use crate::format::document::{Document, PathElement};
use crate::format::spanned::Spanned;
use crate::kinematics::Frames;
use crate::model::Model;
use crate::path::cylinder::sense_toward;
use crate::path::segment::nearest_to_origin;
use nalgebra::{Vector2, Vector3};

/// With the model compiled at its default pose: moves each obstacle to the path segment that
/// passes nearest it, and gives each cylinder the wrap sense that puts the path on the side its
/// OpenSim quadrant names (or, for `all`, the side the straight line passes).
pub(super) fn settle_obstacles(doc: &mut Document, quadrants: &Quadrants, diags: &mut Diagnostics) {
    let Some(model) = kinematic_model(doc, diags) else {
        return;
    };
    let mut frames = Frames::new(&model);
    let q: Vec<f64> = model.coordinates.iter().map(|c| c.default).collect();
    frames.update(&model, &q);
    let Some(set) = doc.muscles.as_mut() else {
        return;
    };
    for (mi, muscle) in set.muscles.iter_mut().enumerate() {
        let m = &model.muscles[mi];
        let Some((_, obstacle)) = &m.path.obstacle else {
            continue;
        };
        let (frame, cylinder) = match obstacle {
            crate::model::Obstacle::Cylinder(c) => (&c.frame, true),
            crate::model::Obstacle::Sphere { frame, .. } => (frame, false),
            _ => continue,
        };
        let o = crate::path::Placement::new(&frames, frame);
        let local: Vec<Vector3<f64>> = m
            .path
            .points
            .iter()
            .map(|p| o.to_local(&frames.point(p.body, &p.location)))
            .collect();
        let k = nearest_segment(&local, cylinder);
        let insert = move_obstacle_after(&mut muscle.path, k);
        if let Some(PathElement::Cylinder(c)) = muscle.path.get_mut(insert) {
            let side = quadrant_side(quadrants, &muscle.name);
            c.wrap = Spanned::new(sense_toward(&local[k], &local[k + 1], side), c.wrap.span);
        }
    }
}

/// The document compiled for its kinematics only: inertial properties do not matter here, so
/// invalid ones (DAS3's hand segments have negative moments) are replaced in a copy. `None`, with
/// the reasons as warnings, when it does not compile even so.
fn kinematic_model(doc: &Document, diags: &mut Diagnostics) -> Option<Model> {
    let mut kinematic = doc.clone();
    for b in kinematic.bodies.iter_mut().filter(|b| b.ground.is_none()) {
        if b.inertia
            .as_ref()
            .is_none_or(|i| crate::model::check_inertia(i.value).is_err())
        {
            b.inertia = Some(Spanned::bare([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]));
        }
        if b.mass.as_ref().is_none_or(|m| m.value <= 0.0) {
            b.mass = Some(Spanned::bare(1.0));
        }
        b.mass_center.get_or_insert(Spanned::bare([0.0; 3]));
    }
    let mut kinematic_only = Diagnostics::default();
    let Some(model) = crate::model::compile(&kinematic, &mut kinematic_only) else {
        diags.warning(Span::at(0), "the imported model does not compile, so obstacle placement and wrap senses were not worked out; validate the output");
        // The reasons, each where the .osim file has it.
        for d in kinematic_only
            .items
            .iter()
            .filter(|d| d.severity == Severity::Error)
        {
            diags.warning(d.span, format!("obstacle placement: {}", d.message));
        }
        return None;
    };
    Some(model)
}

/// The path segment (between points k and k + 1, in the obstacle's frame) that passes nearest the
/// obstacle's centre, or its axis for a cylinder.
fn nearest_segment(local: &[Vector3<f64>], cylinder: bool) -> usize {
    let distance = |a: &Vector3<f64>, b: &Vector3<f64>| {
        if cylinder {
            nearest_to_origin(&a.xy(), &b.xy()).norm()
        } else {
            nearest_to_origin(a, b).norm()
        }
    };
    (0..local.len() - 1)
        .min_by(|&i, &j| {
            distance(&local[i], &local[i + 1]).total_cmp(&distance(&local[j], &local[j + 1]))
        })
        .unwrap_or(0)
}

/// Moves the path's obstacle element to just after its `k`-th point (the points are every
/// non-obstacle element, in order); returns its new index.
fn move_obstacle_after(path: &mut Vec<PathElement>, k: usize) -> usize {
    let Some(at) = path.iter().position(PathElement::is_obstacle) else {
        return path.len();
    };
    let element = path.remove(at);
    let mut seen = 0;
    let mut insert = path.len() - 1;
    for (i, e) in path.iter().enumerate() {
        if !e.is_obstacle() {
            if seen == k {
                insert = i + 1;
                break;
            }
            seen += 1;
        }
    }
    path.insert(insert, element);
    insert
}

/// The side of its cylinder's cross-section that the muscle's OpenSim quadrant names (`None` for
/// `all`: the side the straight line passes).
fn quadrant_side(quadrants: &Quadrants, muscle: &str) -> Option<Vector2<f64>> {
    let quadrant = quadrants
        .iter()
        .find(|(n, _)| n == muscle)
        .map_or("all", |(_, q)| q.as_str());
    match quadrant {
        "+x" => Some(Vector2::new(1.0, 0.0)),
        "-x" => Some(Vector2::new(-1.0, 0.0)),
        "+y" => Some(Vector2::new(0.0, 1.0)),
        "-y" => Some(Vector2::new(0.0, -1.0)),
        _ => None,
    }
}
