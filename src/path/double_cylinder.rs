//! Wrapping over two cylinders in turn (Garner & Pandy's double cylinder): the path wraps the U
//! cylinder, runs straight to the V cylinder, wraps it, and goes on to the insertion. Each
//! cylinder may sit on its own body and may or may not be touched.
//!
//! Four paths are built — straight, over U alone, over V alone, over both — and the shortest one
//! the contact rules allow is taken (`choose`). Over both, the connecting segment must be tangent
//! to both cylinders: holding the point where the path meets V fixed, the best wrap over U is the
//! single-cylinder geodesic; holding the point where it leaves U fixed, likewise over V.
//! Alternating the two shortens the path every time and converges to the path over both
//! (block-coordinate descent on the length). Every evaluation starts from the same guesses, so
//! the result depends on the pose only.

use super::shrink::{Radius, Shape};
use super::{PathFlags, Placement, Walk, cylinder, samples};
use crate::kinematics::Frames;
use crate::model::{BodyIndex, CylinderObstacle};
use nalgebra::Vector3;

const MAX_ITERATIONS: usize = 500;
/// Convergence of the meeting point on V, m.
const TOLERANCE: f64 = 1e-14;

/// A wrap over one cylinder, in ground, or the straight line when it does not touch.
#[derive(Clone, Copy)]
struct Leg {
    wrap: Option<cylinder::CylinderWrap>,
    /// Where the path leaves this cylinder (T) or, untouched, its start.
    exit: Vector3<f64>,
    /// Where it meets it (Q) or, untouched, its end.
    entry: Vector3<f64>,
}

impl Leg {
    fn straight(from: &Vector3<f64>, to: &Vector3<f64>) -> Leg {
        Leg {
            wrap: None,
            exit: *from,
            entry: *to,
        }
    }

    fn length(&self, from: &Vector3<f64>, to: &Vector3<f64>) -> f64 {
        self.wrap.map_or((to - from).norm(), |w| w.length)
    }
}

/// One cylinder at this pose: its placement, its radius (shrunk so that no attachment is inside
/// it) and its sense.
struct Side {
    o: Placement,
    r: Radius,
    sense: f64,
    /// The closest any decision on this cylinder came to the half-turn switch, rad.
    margin: std::cell::Cell<f64>,
}

impl Side {
    /// The leg from `from` to `to`. A meeting point inside the cylinder (the two overlap there)
    /// leaves it straight.
    fn leg(&self, from: &Vector3<f64>, to: &Vector3<f64>) -> Leg {
        let (a, b) = (self.o.to_local(from), self.o.to_local(to));
        let r = self.r.radius;
        let on = r * (1.0 - 1e-12);
        if r <= 0.0 || a.xy().norm() < on || b.xy().norm() < on {
            return Leg::straight(from, to);
        }
        let (wrap, margin) = cylinder::decide(&a, &b, r, self.sense);
        self.note(margin);
        match wrap {
            Some(w) => Leg {
                exit: self.o.to_ground(&w.t),
                entry: self.o.to_ground(&w.q),
                wrap: Some(w),
            },
            None => Leg::straight(from, to),
        }
    }

    /// Whether the cylinder leaves the straight segment `from` → `to` alone. An end inside it
    /// shrinks it for this decision as an attachment does (`shrink`), so that the decision
    /// changes only where an arc starts from zero or reaches half a turn.
    fn clear(&self, from: &Vector3<f64>, to: &Vector3<f64>) -> bool {
        let (a, b) = (self.o.to_local(from), self.o.to_local(to));
        let r = Radius::new(Shape::Cylinder, self.r.radius, &a, &b).radius;
        if r <= 0.0 {
            return true;
        }
        let (wrap, margin) = cylinder::decide(&a, &b, r, self.sense);
        self.note(margin);
        wrap.is_none()
    }

    /// Keeps the closest approach to the half-turn switch of any decision.
    fn note(&self, margin: f64) {
        self.margin.set(self.margin.get().min(margin));
    }
}

/// A path over the two: U's leg from P to `meet_v`, V's leg from where U's ends to S.
#[derive(Clone, Copy)]
struct Candidate {
    lu: Leg,
    lv: Leg,
    meet_v: Vector3<f64>,
    length: f64,
}

impl Candidate {
    fn new(lu: Leg, lv: Leg, meet_v: Vector3<f64>, p: &Vector3<f64>, s: &Vector3<f64>) -> Self {
        // The straight stretch from U's exit to V's entry is in both legs.
        let length = lu.length(p, &meet_v) + lv.length(&lu.exit, s) - (meet_v - lu.exit).norm();
        Candidate {
            lu,
            lv,
            meet_v,
            length,
        }
    }
}

/// The path touching both: alternate U from P to the meeting point on V, then V from the point
/// leaving U to S, starting from `meet_v` and `lu`, U's leg from P to it.
fn both(
    u: &Side,
    v: &Side,
    p: &Vector3<f64>,
    s: &Vector3<f64>,
    mut meet_v: Vector3<f64>,
    mut lu: Leg,
) -> Candidate {
    let mut lv = v.leg(&lu.exit, s);
    for _ in 0..MAX_ITERATIONS {
        let next = lv.entry;
        if (next - meet_v).norm() <= TOLERANCE {
            break;
        }
        meet_v = next;
        lu = u.leg(p, &meet_v);
        lv = v.leg(&lu.exit, s);
    }
    Candidate::new(lu, lv, meet_v, p, s)
}

/// The shortest of the paths the contact rules allow, and whether it is out of order.
///
/// The paths: straight, over U alone, over V alone, over both (U then V). Each is a geodesic
/// over the cylinders it wraps, and it is *allowed* when every cylinder leaves alone the straight
/// stretches it does not wrap (U the stretch after V, V the stretch before U, either any stretch
/// when not wrapped). Where a path starts or stops touching a cylinder its arc is zero and its
/// length is its neighbour's, so the choice is continuous except where a decision reaches the
/// half-turn switch (`cylinder::planar_decision`). Where no path is allowed — the path would have to meet
/// V before U, which the obstacle's order cannot route — the shortest path that respects only
/// Garner & Pandy's order (U not checked after V, nor V before U) is taken and flagged.
fn choose(u: &Side, v: &Side, p: &Vector3<f64>, s: &Vector3<f64>) -> (Candidate, bool) {
    // The shortest allowed path, and the shortest in Garner & Pandy's order.
    let (mut allowed, mut ordered): (Option<Candidate>, Option<Candidate>) = (None, None);
    let keep = |best: &mut Option<Candidate>, c: Candidate| {
        if best.is_none_or(|b| c.length < b.length) {
            *best = Some(c);
        }
    };
    // Both cylinders are shrunk by P and S already, so their legs over P → S decide the
    // straight line too.
    let (over_u, over_v) = (u.leg(p, s), v.leg(p, s));
    let (u_clear, v_clear) = (over_u.wrap.is_none(), over_v.wrap.is_none());
    if u_clear && v_clear {
        let straight = Leg::straight(p, s);
        keep(&mut allowed, Candidate::new(straight, straight, *s, p, s));
    }
    if !u_clear && v.clear(&over_u.exit, s) {
        let c = Candidate::new(over_u, Leg::straight(&over_u.exit, s), *s, p, s);
        keep(&mut ordered, c);
        if v.clear(p, &over_u.entry) {
            keep(&mut allowed, c);
        }
    }
    if !v_clear && u.clear(p, &over_v.entry) {
        let c = Candidate::new(Leg::straight(p, &over_v.entry), over_v, over_v.entry, p, s);
        keep(&mut ordered, c);
        if u.clear(&over_v.exit, s) {
            keep(&mut allowed, c);
        }
    }
    // From S, U's leg is the one over P → S already built.
    let mut twice = both(u, v, p, s, *s, over_u);
    if (twice.lu.wrap.is_none() || twice.lv.wrap.is_none()) && over_v.wrap.is_some() {
        twice = both(u, v, p, s, over_v.entry, u.leg(p, &over_v.entry));
    }
    if let (Some(_), Some(_)) = (twice.lu.wrap, twice.lv.wrap) {
        keep(&mut ordered, twice);
        if v.clear(p, &twice.lu.entry) && u.clear(&twice.lv.exit, s) {
            keep(&mut allowed, twice);
        }
    }
    match allowed {
        Some(c) => (c, false),
        None => (ordered.unwrap_or(twice), true),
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
    // Each cylinder shrunk so that neither attachment lies inside it (`shrink`).
    let side = |c: &CylinderObstacle| {
        let o = Placement::new(frames, &c.frame);
        let r = Radius::new(Shape::Cylinder, c.radius, &o.to_local(p), &o.to_local(s));
        Side {
            o,
            r,
            sense: c.sense,
            margin: std::cell::Cell::new(f64::INFINITY),
        }
    };
    let (su, sv) = (side(u), side(v));
    let (path, out_of_order) = choose(&su, &sv, p, s);
    let Candidate { lu, lv, meet_v, .. } = path;
    let (ou, ov) = (su.o, sv.o);
    for (side, l) in [(&su, &lu), (&sv, &lv)] {
        let Some(w) = &l.wrap else { continue };
        walk.pull(&side.r, w.d_length_d_radius(), &side.o, (pb, p), (sb, s));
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
        switch_margin: su.margin.get().min(sv.margin.get()),
        out_of_order,
        inside_obstacle: su.r.shrunk() || sv.r.shrunk(),
        in_contact: lu.wrap.is_some() || lv.wrap.is_some(),
    }
}
