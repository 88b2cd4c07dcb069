//! Wrapping over two cylinders in turn (Garner & Pandy's double cylinder): the path wraps the U
//! cylinder, runs straight to the V cylinder, wraps it, and goes on to the insertion. Each
//! cylinder may sit on its own body and may or may not be touched.
//!
//! The connecting segment must be tangent to both cylinders. Holding the point where the path
//! meets V fixed, the best wrap over U is the single-cylinder geodesic; holding the point where
//! it leaves U fixed, likewise over V. Alternating the two shortens the path every time and
//! converges to the shortest path over both (block-coordinate descent on the length); every
//! evaluation starts from the same guess, so the result depends on the pose only.

use super::{PathFlags, Placement, Walk, cylinder, samples};
use crate::kinematics::Frames;
use crate::model::{BodyIndex, CylinderObstacle};
use nalgebra::Vector3;

const MAX_ITERATIONS: usize = 500;
/// Convergence of the meeting point on V, m.
const TOLERANCE: f64 = 1e-14;

/// A wrap over one cylinder, in ground, or the straight line when it does not touch.
struct Leg {
    wrap: Option<cylinder::CylinderWrap>,
    /// Where the path leaves this cylinder (T) or, untouched, its start.
    exit: Vector3<f64>,
    /// Where it meets it (Q) or, untouched, its end.
    entry: Vector3<f64>,
}

fn leg(o: &Placement, c: &CylinderObstacle, from: &Vector3<f64>, to: &Vector3<f64>) -> Leg {
    let (a, b) = (o.to_local(from), o.to_local(to));
    if a.xy().norm() < c.radius || b.xy().norm() < c.radius {
        return Leg {
            wrap: None,
            exit: *from,
            entry: *to,
        };
    }
    match cylinder::wrap(&a, &b, c.radius, c.sense) {
        Some(w) => Leg {
            exit: o.to_ground(&w.t),
            entry: o.to_ground(&w.q),
            wrap: Some(w),
        },
        None => Leg {
            wrap: None,
            exit: *from,
            entry: *to,
        },
    }
}

fn unit(d: Vector3<f64>) -> Vector3<f64> {
    let n = d.norm();
    if n > 0.0 { d / n } else { Vector3::zeros() }
}

#[allow(clippy::too_many_arguments)]
pub fn walk(
    walk: &mut Walk,
    frames: &Frames,
    u: &CylinderObstacle,
    v: &CylinderObstacle,
    pb: BodyIndex,
    p: &Vector3<f64>,
    sb: BodyIndex,
    s: &Vector3<f64>,
) -> PathFlags {
    let (ou, ov) = (
        Placement::new(frames, &u.frame),
        Placement::new(frames, &v.frame),
    );
    let inside = [(&ou, u, p), (&ou, u, s), (&ov, v, p), (&ov, v, s)]
        .iter()
        .any(|(o, c, x)| o.to_local(x).xy().norm() < c.radius);
    // Alternate: U from P to the meeting point on V, then V from the point leaving U to S.
    let mut meet_v = *s;
    let mut lu = leg(&ou, u, p, &meet_v);
    let mut lv = leg(&ov, v, &lu.exit, s);
    for _ in 0..MAX_ITERATIONS {
        let next = lv.entry;
        if (next - meet_v).norm() <= TOLERANCE {
            break;
        }
        meet_v = next;
        lu = leg(&ou, u, p, &meet_v);
        lv = leg(&ov, v, &lu.exit, s);
    }
    // Walk it: P → (U) → the connecting segment → (V) → S.
    let mut at = (pb, *p);
    if let Some(w) = &lu.wrap {
        let q = ou.to_ground(&w.q);
        walk.segment(at.0, &at.1, ou.body, &q, &ou.dir_to_ground(&w.e_p));
        let t = lu.exit;
        let pts: Vec<Vector3<f64>> = if walk.wants_points() {
            w.arc_points(samples(w.delta()))
                .map(|x| ou.to_ground(&x))
                .collect()
        } else {
            Vec::new()
        };
        // On U: its full length less its two straight ends.
        walk.surface(
            w.length - (q - p).norm() - (meet_v - t).norm(),
            pts.into_iter().skip(1),
        );
        at = (ou.body, t);
    }
    let end = if lv.wrap.is_some() {
        (ov.body, lv.entry)
    } else {
        (sb, *s)
    };
    let e = match (&lu.wrap, &lv.wrap) {
        (_, Some(w)) => ov.dir_to_ground(&w.e_p),
        (Some(w), None) => ou.dir_to_ground(&w.e_s),
        (None, None) => unit(s - p),
    };
    walk.segment(at.0, &at.1, end.0, &end.1, &e);
    if let Some(w) = &lv.wrap {
        let (g, h) = (lv.entry, ov.to_ground(&w.t));
        let pts: Vec<Vector3<f64>> = if walk.wants_points() {
            w.arc_points(samples(w.delta()))
                .map(|x| ov.to_ground(&x))
                .collect()
        } else {
            Vec::new()
        };
        walk.surface(
            w.length - (g - lu.exit).norm() - (s - h).norm(),
            pts.into_iter().skip(1),
        );
        walk.segment(ov.body, &h, sb, s, &ov.dir_to_ground(&w.e_s));
    }
    PathFlags {
        inside_obstacle: inside,
        in_contact: lu.wrap.is_some() || lv.wrap.is_some(),
    }
}
