//! Wrapping over one infinite cylinder (Garner & Pandy's single cylinder), exactly: the path's
//! projection on the cylinder's cross-section is tangent line, arc, tangent line; unrolled, the
//! whole path is one straight line, so the axial rise is spread evenly over the planar length
//! and the helix is a true geodesic.
//!
//! Contact rule (stateless, Garner & Pandy's): the path wraps when the arc from the tangent point
//! on the origin side to the one on the insertion side, travelled in the prescribed sense, is
//! shorter than half a turn. So the path is held on the prescribed side, and lifts off when that
//! arc shrinks to zero (the straight line then just clears the cylinder on that side): length and
//! moment arms are continuous through contact and lift-off.

use crate::format::document::WrapSense;
use nalgebra::{Vector2, Vector3};
use std::f64::consts::{PI, TAU};

/// The planar (cross-section) part of a wrap about a circle of radius `r` at the origin.
#[derive(Clone, Copy, Debug)]
pub struct Planar {
    /// Angle of the tangent point on the origin side, rad.
    pub phi_q: f64,
    /// Arc angle travelled, rad, in (0, π).
    pub delta: f64,
    /// Tangent-line lengths P→Q and T→S in the plane, m.
    pub a: f64,
    pub b: f64,
}

/// The circle wrap from `p` to `s` in sense `sense` (+1 counter-clockwise), or `None` when the
/// straight line is the path (no contact, or an end point within the radius).
pub fn planar_wrap(p: Vector2<f64>, s: Vector2<f64>, r: f64, sense: f64) -> Option<Planar> {
    planar_decision(p, s, r, sense).0
}

/// The contact decision for `p` → `s`: the wrap or `None`, and how far the decision is from
/// Garner & Pandy's half-turn switch, rad: π − Δ where the path wraps, Δ − π where going round
/// in the prescribed sense would take half a turn or more (the path is then held straight,
/// through the cylinder or past its other side), and infinite where the straight line clears the
/// cylinder on the prescribed side (lift-off) or an end is inside. The length jumps where the
/// margin reaches zero: a prescribed side forces one such switch per turn of an end about the
/// axis (docs/paths.md, Cylinder).
pub fn planar_decision(
    p: Vector2<f64>,
    s: Vector2<f64>,
    r: f64,
    sense: f64,
) -> (Option<Planar>, f64) {
    let (Some((phi_q, a)), Some((phi_t, b))) = (tangent(p, r, sense), tangent(s, r, -sense)) else {
        return (None, f64::INFINITY);
    };
    let delta = (sense * (phi_t - phi_q)).rem_euclid(TAU);
    if delta <= 0.0 || delta >= PI {
        let clears = super::segment::nearest_to_origin(&p, &s).norm() >= r;
        // A straight segment sweeps its angle about the axis in one direction: the sign of
        // p × s. Clearing on the prescribed side is lift-off, far from the switch.
        let lift_off = clears && sense * (p.x * s.y - p.y * s.x) > 0.0;
        let margin = if lift_off || delta <= 0.0 {
            f64::INFINITY
        } else {
            delta - PI
        };
        return (None, margin);
    }
    (Some(Planar { phi_q, delta, a, b }), PI - delta)
}

/// A wrap over a cylinder, in the cylinder's frame.
#[derive(Clone, Copy, Debug)]
pub struct CylinderWrap {
    pub length: f64,
    /// Tangent points on the origin and insertion sides.
    pub q: Vector3<f64>,
    pub t: Vector3<f64>,
    /// Unit direction of the path leaving P (toward Q) and arriving at S (from T).
    pub e_p: Vector3<f64>,
    pub e_s: Vector3<f64>,
    planar: Planar,
    sense: f64,
    radius: f64,
    z_q: f64,
    z_t: f64,
}

/// The geodesic from `p` to `s` over the cylinder of radius `r` about the z axis, or `None` for
/// the straight line.
pub fn wrap(p: &Vector3<f64>, s: &Vector3<f64>, r: f64, sense: f64) -> Option<CylinderWrap> {
    decide(p, s, r, sense).0
}

/// [`wrap`], with the decision's distance from the half-turn switch ([`planar_decision`]).
pub fn decide(
    p: &Vector3<f64>,
    s: &Vector3<f64>,
    r: f64,
    sense: f64,
) -> (Option<CylinderWrap>, f64) {
    let (planar, margin) = planar_decision(p.xy(), s.xy(), r, sense);
    (planar.map(|planar| helix(p, s, r, sense, planar)), margin)
}

/// The helix from `p` that leaves the surface after turning Δ = `delta` in sense `sense`
/// from its tangent point, at height `z`: a piece of a composite path that meets the surface
/// there. `None` when `p` is inside the radius or the piece has no length.
pub fn helix_onto(
    p: &Vector3<f64>,
    delta: f64,
    z: f64,
    r: f64,
    sense: f64,
) -> Option<CylinderWrap> {
    let (phi_q, a) = tangent(p.xy(), r, sense)?;
    let phi_x = phi_q + sense * delta;
    let x = Vector3::new(r * phi_x.cos(), r * phi_x.sin(), z);
    (a + r * delta > 0.0).then(|| {
        helix(
            p,
            &x,
            r,
            sense,
            Planar {
                phi_q,
                delta,
                a,
                b: 0.0,
            },
        )
    })
}

/// The helix to `s` from the surface point at height `z`, Δ = `delta` before the tangent point
/// from `s` in sense `sense`.
pub fn helix_off(delta: f64, z: f64, s: &Vector3<f64>, r: f64, sense: f64) -> Option<CylinderWrap> {
    let (phi_t, b) = tangent(s.xy(), r, -sense)?;
    let phi_q = phi_t - sense * delta;
    let x = Vector3::new(r * phi_q.cos(), r * phi_q.sin(), z);
    (b + r * delta > 0.0).then(|| {
        helix(
            &x,
            s,
            r,
            sense,
            Planar {
                phi_q,
                delta,
                a: 0.0,
                b,
            },
        )
    })
}

/// The angle of the tangent point from `p` on the circle, reached turning in sense `sense`, and
/// the tangent's planar length; `None` when `p` is inside the radius.
fn tangent(p: Vector2<f64>, r: f64, sense: f64) -> Option<(f64, f64)> {
    // An end point on the surface (to rounding) is on it, not inside: a seam or contact point
    // handed in by a composite obstacle. It is snapped onto the surface: acos(r/d) near d = r
    // turns a rounding error of 1e-16 in d into 1e-8 rad of tangent angle, which moved a stub's
    // seam point off both its pieces.
    let d = p.norm();
    if d < r * (1.0 - 1e-12) {
        return None;
    }
    let d = if d <= r * (1.0 + 1e-12) { r } else { d };
    let beta = (r / d).min(1.0).acos();
    Some((
        p.y.atan2(p.x) + sense * beta,
        (d * d - r * r).max(0.0).sqrt(),
    ))
}

/// The helix over the planar wrap `planar`.
fn helix(p: &Vector3<f64>, s: &Vector3<f64>, r: f64, sense: f64, planar: Planar) -> CylinderWrap {
    let l = planar.a + r * planar.delta + planar.b;
    let dz = s.z - p.z;
    let length = l.hypot(dz);
    let z_q = p.z + dz * planar.a / l;
    let z_t = p.z + dz * (planar.a + r * planar.delta) / l;
    let phi_t = planar.phi_q + sense * planar.delta;
    let q = Vector3::new(r * planar.phi_q.cos(), r * planar.phi_q.sin(), z_q);
    let t = Vector3::new(r * phi_t.cos(), r * phi_t.sin(), z_t);
    // Along the unrolled line the direction is constant: planar part along the travel tangent.
    let along = |phi: f64| {
        Vector3::new(
            -sense * phi.sin() * l / length,
            sense * phi.cos() * l / length,
            dz / length,
        )
    };
    CylinderWrap {
        length,
        q,
        t,
        e_p: along(planar.phi_q),
        e_s: along(phi_t),
        planar,
        sense,
        radius: r,
        z_q,
        z_t,
    }
}

impl CylinderWrap {
    /// Points on the helix from Q to T (both included), `n` ≥ 2 of them.
    pub fn arc_points(&self, n: usize) -> impl Iterator<Item = Vector3<f64>> + '_ {
        (0..n).map(move |i| {
            let f = i as f64 / (n - 1) as f64;
            let phi = self.planar.phi_q + self.sense * self.planar.delta * f;
            Vector3::new(
                self.radius * phi.cos(),
                self.radius * phi.sin(),
                self.z_q + (self.z_t - self.z_q) * f,
            )
        })
    }

    /// ∂L/∂r with the ends held: the belt result ∂l/∂r = Δ for the planar length l, times
    /// ∂L/∂l = l/L.
    pub fn d_length_d_radius(&self) -> f64 {
        let l = self.planar.a + self.radius * self.planar.delta + self.planar.b;
        if self.length > 0.0 {
            self.planar.delta * l / self.length
        } else {
            0.0
        }
    }

    /// Arc angle, rad.
    pub fn delta(&self) -> f64 {
        self.planar.delta
    }
}

/// The wrap sense that takes a path from `p` to `s` (cylinder frame) round the cylinder's axis
/// on `side` (a direction in the cross-section), or on the side the straight line passes.
pub fn sense_toward(p: &Vector3<f64>, s: &Vector3<f64>, side: Option<Vector2<f64>>) -> WrapSense {
    let d = (s - p).xy();
    let side = side.unwrap_or_else(|| {
        let near = super::segment::nearest_to_origin(&p.xy(), &s.xy());
        if near.norm() > 0.0 {
            near.normalize()
        } else {
            Vector2::new(0.0, 1.0)
        }
    });
    // Passing the axis on `side` while travelling along d is counter-clockwise about z (right)
    // when side × d > 0, as r × v for a turn about the origin.
    if side.x * d.y - side.y * d.x > 0.0 {
        WrapSense::Right
    } else {
        WrapSense::Left
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sense_picks_the_side_and_a_clear_line_does_not_wrap() {
        let p = Vector3::new(-0.2, -0.01, -0.03);
        let s = Vector3::new(0.2, 0.0, 0.03);
        // Over +y the path turns clockwise about z (sense −1), over −y counter-clockwise.
        let over = wrap(&p, &s, 0.05, -1.0).expect("wraps over +y");
        assert!(over.q.y > 0.0 && over.t.y > 0.0);
        let under = wrap(&p, &s, 0.05, 1.0).expect("wraps under −y");
        assert!(under.q.y < 0.0 && under.t.y < 0.0);
        // A line 0.06 above the axis clears a 0.05 cylinder over +y: no contact in that sense;
        // the other sense still holds the path under −y (less than half a turn).
        let (p, s) = (Vector3::new(-0.2, 0.06, 0.0), Vector3::new(0.2, 0.06, 0.0));
        assert!(wrap(&p, &s, 0.05, -1.0).is_none());
        let forced = wrap(&p, &s, 0.05, 1.0).expect("held on the −y side");
        assert!(forced.q.y < 0.0 && forced.delta() < PI);
    }
}
