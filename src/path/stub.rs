//! Wrapping over a stub: a cylinder of radius r along the frame's −z axis from the origin,
//! capped there by a hemisphere of the same radius centred at the origin. The solid is the set of
//! points within r of the half-line {x = y = 0, z ≤ 0}.
//!
//! The rule (docs/paths.md, Stub): where the cylinder's own wrap (Garner & Pandy's, held on the
//! prescribed side) stays on the cylinder part, the path is that wrap, so below the seam the stub
//! is the cylinder. Otherwise the path is the shortest over the solid: the straight line where it
//! clears the solid, else the shortest of the cylinder's wrap in the other sense, the cap's great
//! circle, and the seam crossings (a helix in either sense meeting a great circle tangentially on
//! the seam circle z = 0, at a stationary point of the length over the helix's turn). The
//! shortest path's length is continuous in the end points, so the length can jump only where the
//! held wrap starts or stops deciding. Where no path over the solid is found the path is held
//! straight, as the cylinder's is beyond half a turn.

use super::{cylinder, sphere};
use cylinder::CylinderWrap;
use nalgebra::Vector3;
use sphere::SphereWrap;
use std::f64::consts::PI;

/// Helix turns sampled over [0, π] for the crossings' stationary points: 15° apart.
const TURN_SAMPLES: usize = 12;
/// A segment may dip this far (relative to r) into the solid and still clear it: a tangent
/// segment touches the surface exactly, to rounding.
const CLEARANCE_TOLERANCE: f64 = 1e-9;

/// One piece of a stub wrap, in the stub frame.
#[derive(Clone, Copy, Debug)]
pub enum Piece {
    Cylinder(CylinderWrap),
    Cap(SphereWrap),
}

impl Piece {
    fn ends(&self) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        match self {
            Piece::Cylinder(w) => (w.q, w.t, w.e_p, w.e_s),
            Piece::Cap(w) => (w.q, w.t, w.e_p, w.e_s),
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
    /// The first and last points where the path touches the stub.
    pub first_contact: Vector3<f64>,
    pub last_contact: Vector3<f64>,
}

/// The wrap from `p` to `s`, or `None` when the straight line is the path.
pub fn wrap(p: &Vector3<f64>, s: &Vector3<f64>, r: f64, sense: f64) -> Option<StubWrap> {
    decide(p, s, r, sense).0
}

/// [`wrap`], with the decision's distance from the rule's switch, rad or relative to r: the
/// cylinder's half-turn margin and, where the cylinder wraps, how far its helix's higher end is
/// from the seam. Elsewhere the path is the shortest over the solid, whose length is continuous
/// in the end points, so the length can jump only where this margin reaches zero.
pub fn decide(p: &Vector3<f64>, s: &Vector3<f64>, r: f64, sense: f64) -> (Option<StubWrap>, f64) {
    let (held, half_turn) = cylinder::decide(p, s, r, sense);
    let mut margin = half_turn;
    if let Some(w) = held {
        let top = w.q.z.max(w.t.z);
        margin = margin.min(top.abs() / r);
        if top <= 0.0 {
            return (Some(single(Piece::Cylinder(w))), margin);
        }
    }
    if clearance(p, s, r) >= -CLEARANCE_TOLERANCE {
        return (None, margin);
    }
    // The line enters the solid: the shortest of the paths over it. Segments tangent to the
    // solid never enter it (the distance from the half-line is convex along a line), so a path
    // is admissible when each contact point is on its own piece's side of the seam.
    let mut paths: Vec<StubWrap> = Vec::new();
    if let Some(w) = cylinder::wrap(p, s, r, -sense)
        && w.q.z.max(w.t.z) <= 0.0
    {
        paths.push(single(Piece::Cylinder(w)));
    }
    if let Some(w) = sphere::wrap(p, s, r)
        && w.q.z.min(w.t.z) >= 0.0
    {
        paths.push(single(Piece::Cap(w)));
    }
    for turn in [sense, -sense] {
        for cap_first in [false, true] {
            paths.extend(crossings(p, s, r, turn, cap_first));
        }
    }
    let best = paths
        .into_iter()
        .min_by(|a, b| a.length.total_cmp(&b.length));
    (best, margin)
}

fn single(piece: Piece) -> StubWrap {
    let (q, t, e_p, e_s) = piece.ends();
    let length = match piece {
        Piece::Cylinder(w) => w.length,
        Piece::Cap(w) => w.length,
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

/// How far the segment a → b stays from the solid, relative to r: (min ρ − r)/r, ρ the distance
/// from the half-line x = y = 0, z ≤ 0 (convex, so its least value over the segment is the
/// least over the parts below and above the seam, each in closed form).
fn clearance(a: &Vector3<f64>, b: &Vector3<f64>, r: f64) -> f64 {
    let d = b - a;
    let at = |t: f64| a + d * t;
    let nearest = |lo: f64, hi: f64, planar: bool| {
        let (dd, ad) = if planar {
            (d.xy().norm_squared(), a.xy().dot(&d.xy()))
        } else {
            (d.norm_squared(), a.dot(&d))
        };
        let t = if dd > 0.0 {
            (-ad / dd).clamp(lo, hi)
        } else {
            lo
        };
        let x = at(t);
        if planar { x.xy().norm() } else { x.norm() }
    };
    // The parameter where the segment crosses the seam plane, if it does.
    let cut = if d.z != 0.0 { -a.z / d.z } else { f64::NAN };
    let (below, above) = if cut > 0.0 && cut < 1.0 {
        if a.z < 0.0 {
            (Some((0.0, cut)), Some((cut, 1.0)))
        } else {
            (Some((cut, 1.0)), Some((0.0, cut)))
        }
    } else if a.z + b.z <= 0.0 {
        (Some((0.0, 1.0)), None)
    } else {
        (None, Some((0.0, 1.0)))
    };
    let rho = below
        .map(|(lo, hi)| nearest(lo, hi, true))
        .into_iter()
        .chain(above.map(|(lo, hi)| nearest(lo, hi, false)))
        .fold(f64::INFINITY, f64::min);
    (rho - r) / r
}

/// A crossing's two pieces, the helix (in sense `sense`, from P to the seam or from the seam to
/// S) turning Δ and the cap's great circle (or the straight line, where the segment from the
/// seam point misses the cap), meeting at the seam point X.
struct Through {
    helix: CylinderWrap,
    cap: Option<SphereWrap>,
    x: Vector3<f64>,
    length: f64,
    /// dL/dΔ: the difference of the unit directions arriving at and leaving X, along X's motion.
    slope: f64,
}

fn through(
    p: &Vector3<f64>,
    s: &Vector3<f64>,
    r: f64,
    sense: f64,
    cap_first: bool,
    delta: f64,
) -> Option<Through> {
    let direction = |a: &Vector3<f64>, b: &Vector3<f64>| (b - a).try_normalize(0.0);
    // X turns with Δ: forward from P's tangent point, backward from S's.
    let (helix, x, turn) = if cap_first {
        let h = cylinder::helix_off(delta, 0.0, s, r, sense)?;
        (h, h.q, -sense)
    } else {
        let h = cylinder::helix_onto(p, delta, 0.0, r, sense)?;
        (h, h.t, sense)
    };
    let (cap, arrive, leave, cap_length) = if cap_first {
        let cap = sphere::wrap(p, &x, r);
        let (arrive, length) = match &cap {
            Some(w) => (w.e_s, w.length),
            None => (direction(p, &x)?, (x - p).norm()),
        };
        (cap, arrive, helix.e_p, length)
    } else {
        let cap = sphere::wrap(&x, s, r);
        let (leave, length) = match &cap {
            Some(w) => (w.e_p, w.length),
            None => (direction(&x, s)?, (s - x).norm()),
        };
        (cap, helix.e_s, leave, length)
    };
    let dx = turn * Vector3::new(-x.y, x.x, 0.0);
    Some(Through {
        helix,
        cap,
        x,
        length: helix.length + cap_length,
        slope: (arrive - leave).dot(&dx),
    })
}

/// The admissible seam crossings of one order (cap first or helix first) and helix sense: every
/// minimum of the length over the helix's turn where the helix is under half a turn and below
/// the seam, the cap arc above it, and a straight piece from the seam point clear of the solid.
fn crossings(
    p: &Vector3<f64>,
    s: &Vector3<f64>,
    r: f64,
    sense: f64,
    cap_first: bool,
) -> Vec<StubWrap> {
    // The helix runs between its end point and the seam: that end must be below it.
    if (if cap_first { s.z } else { p.z }) > 0.0 {
        return Vec::new();
    }
    let slope = |delta: f64| through(p, s, r, sense, cap_first, delta).map(|t| t.slope);
    let grid: Vec<(f64, Option<f64>)> = (0..=TURN_SAMPLES)
        .map(|k| {
            let delta = PI * k as f64 / TURN_SAMPLES as f64;
            (delta, slope(delta))
        })
        .collect();
    let mut found = Vec::new();
    for pair in grid.windows(2) {
        let ((lo, Some(flo)), (hi, Some(fhi))) = (pair[0], pair[1]) else {
            continue;
        };
        if !(flo < 0.0 && fhi >= 0.0) {
            continue;
        }
        if let Some(delta) = minimum(&slope, lo, flo, hi, fhi)
            && let Some(c) = through(p, s, r, sense, cap_first, delta)
        {
            found.extend(assemble(p, s, r, cap_first, c));
        }
    }
    found
}

/// The stationary point in [lo, hi] where dL/dΔ rises through zero (Illinois false position:
/// superlinear, always inside the bracket).
fn minimum(
    slope: &impl Fn(f64) -> Option<f64>,
    mut lo: f64,
    mut flo: f64,
    mut hi: f64,
    mut fhi: f64,
) -> Option<f64> {
    let mut side = 0;
    let mut delta = hi;
    for _ in 0..100 {
        if fhi == 0.0 {
            return Some(hi);
        }
        delta = if fhi != flo {
            hi - fhi * (hi - lo) / (fhi - flo)
        } else {
            0.5 * (lo + hi)
        };
        let fp = slope(delta)?;
        if fp.abs() < 1e-15 || hi - lo < 1e-14 {
            break;
        }
        if fp < 0.0 {
            (lo, flo) = (delta, fp);
            if side == -1 {
                fhi *= 0.5;
            }
            side = -1;
        } else {
            (hi, fhi) = (delta, fp);
            if side == 1 {
                flo *= 0.5;
            }
            side = 1;
        }
    }
    Some(delta)
}

/// The crossing path through `c`, if admissible.
fn assemble(
    p: &Vector3<f64>,
    s: &Vector3<f64>,
    r: f64,
    cap_first: bool,
    c: Through,
) -> Option<StubWrap> {
    let h = &c.helix;
    // The helix's far end from the seam (Q, or T when the cap comes first) meets the seam as
    // the helix shrinks to nothing; the cap arc's far end likewise.
    let helix_end = if cap_first { h.t } else { h.q };
    let cap_end = c.cap.map(|w| if cap_first { w.q } else { w.t });
    // Where the cap's great circle does not touch, the straight piece from the seam point must
    // not enter the solid (it leaves the surface there, tangent or not).
    let open = match (cap_first, &c.cap) {
        (true, None) => clearance(p, &c.x, r),
        (false, None) => clearance(&c.x, s, r),
        _ => 0.0,
    };
    let admissible = h.delta() < PI
        && helix_end.z <= 0.0
        && cap_end.is_none_or(|e| e.z >= 0.0)
        && open >= -CLEARANCE_TOLERANCE;
    if !admissible {
        return None;
    }
    let helix = Piece::Cylinder(c.helix);
    let cap = c.cap.map(Piece::Cap);
    let pieces: Vec<Piece> = if cap_first {
        cap.into_iter().chain([helix]).collect()
    } else {
        [helix].into_iter().chain(cap).collect()
    };
    let direction = |a: &Vector3<f64>, b: &Vector3<f64>| (b - a).normalize();
    let (first, last) = (pieces[0].ends(), pieces[pieces.len() - 1].ends());
    let (first_contact, e_p) = if cap_first && c.cap.is_none() {
        (c.x, direction(p, &c.x))
    } else {
        (first.0, first.2)
    };
    let (last_contact, e_s) = if !cap_first && c.cap.is_none() {
        (c.x, direction(&c.x, s))
    } else {
        (last.1, last.3)
    };
    let wrap = StubWrap {
        length: c.length,
        pieces,
        e_p,
        e_s,
        first_contact,
        last_contact,
    };
    Some(wrap)
}
