//! Wrapping over a stub: a cylinder of radius r along the frame's −z axis from the origin,
//! capped there by a hemisphere of the same radius centred at the origin.
//!
//! The geodesic lies on the cylinder part (a helix, wrapped in the stub's sense), on the cap (a
//! great circle), or crosses the seam circle z = 0 between them. The first two are the single
//! cylinder and sphere wraps, accepted when they stay on their part; otherwise the seam point is
//! found by minimising the length over its angle (the two pieces then meet tangentially, which
//! keeps the path continuous from one regime to the next).

use super::{cylinder, sphere};
use nalgebra::Vector3;
use std::f64::consts::PI;

/// Step of the search for the seam angle's bracket, rad.
const BRACKET_STEP: f64 = 0.05;

/// One piece of a stub wrap, in the stub frame.
#[derive(Clone, Copy, Debug)]
pub enum Piece {
    Cylinder(cylinder::CylinderWrap),
    Cap(sphere::SphereWrap),
}

impl Piece {
    fn length(&self) -> f64 {
        match self {
            Piece::Cylinder(w) => w.length,
            Piece::Cap(w) => w.length,
        }
    }
}

/// A stub wrap: one or two pieces (two when the path crosses the seam), in path order.
#[derive(Clone, Debug)]
pub struct StubWrap {
    pub length: f64,
    pub pieces: Vec<Piece>,
    /// Where the path leaves P and arrives at S, unit.
    pub e_p: Vector3<f64>,
    pub e_s: Vector3<f64>,
    /// Every contact point with the stub, in path order (the points where the path touches or
    /// leaves the surface), with the unit direction of the path arriving at and leaving each:
    /// the obstacle receives −arriving at a first contact and +leaving at a last one.
    pub first_contact: Vector3<f64>,
    pub last_contact: Vector3<f64>,
}

/// A piece from `a` to `b` that may be straight (`None`).
fn piece_cylinder(a: &Vector3<f64>, b: &Vector3<f64>, r: f64, sense: f64) -> Option<Piece> {
    cylinder::wrap(a, b, r, sense).map(Piece::Cylinder)
}

fn piece_cap(a: &Vector3<f64>, b: &Vector3<f64>, r: f64) -> Option<Piece> {
    sphere::wrap(a, b, r).map(Piece::Cap)
}

fn seam(r: f64, psi: f64) -> Vector3<f64> {
    Vector3::new(r * psi.cos(), r * psi.sin(), 0.0)
}

/// Length of a piece from `a` to `b`, and the unit directions at its two ends.
fn ends(
    piece: &Option<Piece>,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
) -> (f64, Vector3<f64>, Vector3<f64>) {
    match piece {
        Some(Piece::Cylinder(w)) => (w.length, w.e_p, w.e_s),
        Some(Piece::Cap(w)) => (w.length, w.e_p, w.e_s),
        None => {
            let d = b - a;
            let n = d.norm();
            let e = if n > 0.0 { d / n } else { Vector3::zeros() };
            (n, e, e)
        }
    }
}

/// The wrap from `p` to `s`, or `None` when the straight line is the path.
pub fn wrap(p: &Vector3<f64>, s: &Vector3<f64>, r: f64, sense: f64) -> Option<StubWrap> {
    // The infinite cylinder's helix counts only where it runs below the seam, the sphere's arc
    // only where it runs above it.
    let cyl = cylinder::wrap(p, s, r, sense).filter(|w| w.q.z.min(w.t.z) < 0.0);
    if let Some(w) = cyl
        && w.q.z.max(w.t.z) <= 0.0
    {
        return Some(single(Piece::Cylinder(w)));
    }
    let cap = sphere::wrap(p, s, r).filter(|w| w.max_z() > 0.0);
    if let Some(w) = cap
        && w.min_z() >= 0.0
    {
        return Some(single(Piece::Cap(w)));
    }
    // The path crosses the seam; the end over the cap decides the order of the pieces.
    let (cap_first, guess) = match (cyl, cap) {
        (Some(w), _) => {
            let cap_first = w.q.z > w.t.z;
            let at = if cap_first { w.q } else { w.t };
            (cap_first, at.y.atan2(at.x))
        }
        (None, Some(w)) => {
            let cap_first = w.q.z > w.t.z;
            let at = if cap_first { w.t } else { w.q };
            (cap_first, at.y.atan2(at.x))
        }
        (None, None) => return None,
    };
    crossing(p, s, r, sense, cap_first, guess)
}

/// The stub's cylinder's distance from the half-turn switch (`cylinder::planar_decision`),
/// where its path would run below the seam.
pub fn half_turn_margin(p: &Vector3<f64>, s: &Vector3<f64>, r: f64, sense: f64) -> f64 {
    if p.z.min(s.z) < 0.0 {
        cylinder::planar_decision(p.xy(), s.xy(), r, sense).1
    } else {
        f64::INFINITY
    }
}

fn single(piece: Piece) -> StubWrap {
    let (length, e_p, e_s, q, t) = match piece {
        Piece::Cylinder(w) => (w.length, w.e_p, w.e_s, w.q, w.t),
        Piece::Cap(w) => (w.length, w.e_p, w.e_s, w.q, w.t),
    };
    StubWrap {
        length,
        pieces: vec![piece],
        e_p,
        e_s,
        first_contact: q,
        last_contact: t,
    }
}

/// The two pieces through the seam point at angle ψ, and d(length)/dψ.
fn through(
    p: &Vector3<f64>,
    s: &Vector3<f64>,
    r: f64,
    sense: f64,
    cap_first: bool,
    psi: f64,
) -> (f64, f64, Option<Piece>, Option<Piece>) {
    let x = seam(r, psi);
    let (first, second) = if cap_first {
        (piece_cap(p, &x, r), piece_cylinder(&x, s, r, sense))
    } else {
        (piece_cylinder(p, &x, r, sense), piece_cap(&x, s, r))
    };
    let (l1, _, arrive) = ends(&first, p, &x);
    let (l2, leave, _) = ends(&second, &x, s);
    let dx = Vector3::new(-r * psi.sin(), r * psi.cos(), 0.0);
    (l1 + l2, (arrive - leave).dot(&dx), first, second)
}

/// Minimises the length over the seam angle near `guess` by a bracketed secant on dL/dψ.
fn crossing(
    p: &Vector3<f64>,
    s: &Vector3<f64>,
    r: f64,
    sense: f64,
    cap_first: bool,
    guess: f64,
) -> Option<StubWrap> {
    let f = |psi: f64| through(p, s, r, sense, cap_first, psi).1;
    // Bracket the nearest minimum downhill from the guess (dL/dψ from negative to positive):
    // widening both ends at once could step over it to a maximum beyond.
    let f0 = f(guess);
    let dir = if f0 < 0.0 { 1.0 } else { -1.0 };
    let (mut a, mut fa) = (guess, f0);
    let (mut lo, mut flo, mut hi, mut fhi);
    loop {
        if fa == 0.0 {
            (lo, flo, hi, fhi) = (a, fa, a, fa);
            break;
        }
        let b = a + dir * BRACKET_STEP;
        if (b - guess).abs() > PI {
            return None;
        }
        let fb = f(b);
        if dir * fb >= 0.0 {
            (lo, flo, hi, fhi) = if dir > 0.0 {
                (a, fa, b, fb)
            } else {
                (b, fb, a, fa)
            };
            break;
        }
        (a, fa) = (b, fb);
    }
    // Illinois false position: superlinear and always inside the bracket.
    let mut side = 0;
    let mut psi = lo;
    for _ in 0..100 {
        psi = if fhi != flo {
            hi - fhi * (hi - lo) / (fhi - flo)
        } else {
            0.5 * (lo + hi)
        };
        let fp = f(psi);
        if fp.abs() < 1e-15 || hi - lo < 1e-14 {
            break;
        }
        if fp < 0.0 {
            lo = psi;
            flo = fp;
            if side == -1 {
                fhi *= 0.5;
            }
            side = -1;
        } else {
            hi = psi;
            fhi = fp;
            if side == 1 {
                flo *= 0.5;
            }
            side = 1;
        }
    }
    let (length, _, first, second) = through(p, s, r, sense, cap_first, psi);
    let x = seam(r, psi);
    let (_, e_p, _) = ends(&first, p, &x);
    let (_, _, e_s) = ends(&second, &x, s);
    let first_contact = match &first {
        Some(Piece::Cylinder(w)) => w.q,
        Some(Piece::Cap(w)) => w.q,
        None => x,
    };
    let last_contact = match &second {
        Some(Piece::Cylinder(w)) => w.t,
        Some(Piece::Cap(w)) => w.t,
        None => x,
    };
    let pieces: Vec<Piece> = first.into_iter().chain(second).collect();
    debug_assert!(
        (pieces.iter().map(Piece::length).sum::<f64>() - length).abs() < 1e-9 || pieces.len() < 2
    );
    Some(StubWrap {
        length,
        pieces,
        e_p,
        e_s,
        first_contact,
        last_contact,
    })
}
