//! How deep a muscle path dips into an ellipsoid (the default model's scapulothoracic surface,
//! which stands in for the thorax): the measure behind "no path passes through the thorax" and
//! behind the placement of the default model's chest-wall obstacles (docs/model.md).
//!
//! Depth of a point inside the ellipsoid is its distance to the surface along the ray from the
//! centre. A path's excess is how much deeper its deepest point lies than the deeper of its two
//! attachments: attachments that are inside by anatomy (sternal origins, the first rib) make a
//! path start inside, and then only dipping further counts as passing through.

use crate::kinematics::Frames;
use crate::model::EllipsoidContact;
use nalgebra::Vector3;

/// Samples per straight piece of a path when searching for its deepest point. The pieces
/// between arc samples are short; on the longest straight pieces (0.4 m) this resolves the
/// depth to well under 0.1 mm (depth varies quadratically about its maximum).
const SAMPLES_PER_PIECE: usize = 64;

/// Depth of ground point `x` inside `e`, m (0 outside).
pub fn depth(e: &EllipsoidContact, frames: &Frames, x: &Vector3<f64>) -> f64 {
    let centre = frames.point(e.body, &e.center);
    let axes = frames.rotation[e.body] * e.orientation.matrix();
    let d = x - centre;
    let local = axes.transpose() * d;
    let s = local.component_div(&e.radii).norm();
    if s >= 1.0 || s == 0.0 {
        return if s == 0.0 { e.radii.min() } else { 0.0 };
    }
    d.norm() * (1.0 / s - 1.0)
}

/// The deepest point of a path given by its ground points (attachments first and last, straight
/// between consecutive points), and how deep its deeper attachment is, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dip {
    pub deepest: f64,
    pub ends: f64,
}

impl Dip {
    /// How much deeper the path goes than its attachments, m.
    pub fn excess(&self) -> f64 {
        (self.deepest - self.ends).max(0.0)
    }
}

pub fn dip(e: &EllipsoidContact, frames: &Frames, points: &[Vector3<f64>]) -> Dip {
    let (Some(first), Some(last)) = (points.first(), points.last()) else {
        return Dip {
            deepest: 0.0,
            ends: 0.0,
        };
    };
    let ends = depth(e, frames, first).max(depth(e, frames, last));
    let mut deepest = ends;
    for w in points.windows(2) {
        for k in 1..SAMPLES_PER_PIECE {
            let t = k as f64 / SAMPLES_PER_PIECE as f64;
            deepest = deepest.max(depth(e, frames, &(w[0] + (w[1] - w[0]) * t)));
        }
    }
    Dip { deepest, ends }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Rotation3};

    /// An ellipsoid on the ground (body 0), with the ground's frames.
    fn ellipsoid() -> (EllipsoidContact, Frames) {
        let e = EllipsoidContact {
            name: "e".into(),
            body: 0,
            center: Vector3::new(0.0, 1.0, 0.0),
            radii: Vector3::new(0.2, 0.1, 0.4),
            orientation: Rotation3::identity(),
            points: vec![],
            dependent: vec![],
        };
        let frames = Frames {
            rotation: vec![Matrix3::identity()],
            origin: vec![Vector3::zeros()],
            axis: vec![],
            center: vec![],
        };
        (e, frames)
    }

    #[test]
    fn depth_along_the_ray_from_the_centre() {
        let (e, frames) = ellipsoid();
        let centre = Vector3::new(0.0, 1.0, 0.0);
        // On an axis the ray meets the surface at the semi-axis: depth = radius − distance.
        let d = depth(&e, &frames, &Vector3::new(0.05, 1.0, 0.0));
        assert!((d - 0.15).abs() < 1e-15, "{d}");
        let d = depth(&e, &frames, &Vector3::new(0.0, 1.0, -0.3));
        assert!((d - 0.1).abs() < 1e-15, "{d}");
        assert_eq!(depth(&e, &frames, &Vector3::new(0.0, 1.2, 0.0)), 0.0);
        // Off axis: a point half-way from the centre to a surface point is half that far deep.
        let surface = Vector3::new(0.2 * 0.6, 1.0 + 0.1 * 0.8, 0.0);
        let d = depth(&e, &frames, &(centre + (surface - centre) * 0.5));
        assert!((d - 0.5 * (surface - centre).norm()).abs() < 1e-15, "{d}");
    }

    #[test]
    fn a_chord_dips_deeper_than_its_ends() {
        let (e, frames) = ellipsoid();
        // A chord along x half-way up the y semi-axis, ends on the surface. Its deepest point by
        // golden-section search on the depth along it (unimodal on each half, symmetric):
        let x = 0.2 * 0.75f64.sqrt();
        let at = |t: f64| depth(&e, &frames, &Vector3::new(t, 1.05, 0.0));
        let (mut a, mut b) = (0.0, x);
        let g = (5f64.sqrt() - 1.0) / 2.0;
        for _ in 0..200 {
            let (c, d) = (b - g * (b - a), a + g * (b - a));
            if at(c) > at(d) { b = d } else { a = c }
        }
        let truth = at(0.5 * (a + b));
        // The middle (on the y axis, 0.05 deep) is not the deepest point along the ray measure.
        assert!(truth > at(0.0) + 1e-3, "{truth}");
        let ends = [Vector3::new(-x, 1.05, 0.0), Vector3::new(x, 1.05, 0.0)];
        let dip = dip(&e, &frames, &ends);
        assert!(dip.ends.abs() < 1e-15, "{dip:?}");
        // Sampling resolves it well under 0.1 mm (the resolution the module claims).
        assert!(
            dip.deepest <= truth + 1e-15 && truth - dip.deepest < 1e-4,
            "{dip:?} {truth}"
        );
        assert_eq!(dip.excess(), dip.deepest - dip.ends);
    }
}
