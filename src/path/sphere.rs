//! Wrapping over a sphere: the great circle in the plane of the centre and the two end points,
//! the short way round, with the planar tangent construction of `cylinder`. The path touches
//! the sphere only where the straight line would cut it, and lifts off with zero arc.

use super::cylinder::planar_wrap;
use nalgebra::{Vector2, Vector3};

/// A wrap over a sphere, in the sphere's frame (centre at the origin).
#[derive(Clone, Copy, Debug)]
pub struct SphereWrap {
    pub length: f64,
    pub q: Vector3<f64>,
    pub t: Vector3<f64>,
    pub e_p: Vector3<f64>,
    pub e_s: Vector3<f64>,
    /// In-plane axes: e1 along P, e2 a quarter turn toward S.
    e1: Vector3<f64>,
    e2: Vector3<f64>,
    phi_q: f64,
    delta: f64,
    radius: f64,
}

/// The great-circle wrap from `p` to `s` over the sphere of radius `r`, or `None` for the
/// straight line. When P, the centre and S are collinear the circle through the frame's z axis
/// is taken (over the +z side), or through its x axis if P lies along z.
pub fn wrap(p: &Vector3<f64>, s: &Vector3<f64>, r: f64) -> Option<SphereWrap> {
    let e1 = p.try_normalize(0.0)?;
    let mut n = p.cross(s);
    if n.norm() <= 1e-12 * p.norm() * s.norm() {
        n = e1.cross(&Vector3::z());
        if n.norm() < 1e-9 {
            n = e1.cross(&Vector3::x());
        }
    }
    let n = n.normalize();
    let e2 = n.cross(&e1);
    let p2 = Vector2::new(p.norm(), 0.0);
    let s2 = Vector2::new(s.dot(&e1), s.dot(&e2));
    let planar = planar_wrap(p2, s2, r, 1.0)?;
    let length = planar.a + r * planar.delta + planar.b;
    let on = |phi: f64| r * (phi.cos() * e1 + phi.sin() * e2);
    let tangent = |phi: f64| -phi.sin() * e1 + phi.cos() * e2;
    let phi_t = planar.phi_q + planar.delta;
    Some(SphereWrap {
        length,
        q: on(planar.phi_q),
        t: on(phi_t),
        e_p: tangent(planar.phi_q),
        e_s: tangent(phi_t),
        e1,
        e2,
        phi_q: planar.phi_q,
        delta: planar.delta,
        radius: r,
    })
}

impl SphereWrap {
    /// Points on the arc from Q to T (both included), `n` ≥ 2 of them.
    pub fn arc_points(&self, n: usize) -> impl Iterator<Item = Vector3<f64>> + '_ {
        (0..n).map(move |i| {
            let phi = self.phi_q + self.delta * i as f64 / (n - 1) as f64;
            self.radius * (phi.cos() * self.e1 + phi.sin() * self.e2)
        })
    }

    pub fn delta(&self) -> f64 {
        self.delta
    }

    /// Highest z on the arc from Q to T.
    pub fn max_z(&self) -> f64 {
        -self.flipped().min_z()
    }

    fn flipped(&self) -> SphereWrap {
        let flip = |v: Vector3<f64>| Vector3::new(v.x, v.y, -v.z);
        SphereWrap {
            e1: flip(self.e1),
            e2: flip(self.e2),
            ..*self
        }
    }

    /// Lowest z on the arc from Q to T (for the stub's cap test).
    pub fn min_z(&self) -> f64 {
        // z(φ) = r (cos φ e1z + sin φ e2z): check the ends and the interior stationary point.
        let (a, b) = (self.e1.z, self.e2.z);
        let z = |phi: f64| self.radius * (phi.cos() * a + phi.sin() * b);
        let mut lo = z(self.phi_q).min(z(self.phi_q + self.delta));
        let stationary = b.atan2(a) + std::f64::consts::PI; // minimum of z(φ)
        for k in -2..=2 {
            let phi = stationary + k as f64 * std::f64::consts::TAU;
            if phi > self.phi_q && phi < self.phi_q + self.delta {
                lo = lo.min(z(phi));
            }
        }
        lo
    }
}
