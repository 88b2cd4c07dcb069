//! The geometry along one stretch of a posture family as verified piecewise Chebyshev
//! interpolants.
//!
//! Refining a maximum of the force along the family asks for the geometry (each muscle's gain
//! and length, gravity's share) at a dozen or so postures between two traced points, and every
//! fit evaluation asks again at slightly different ones. The geometry does not depend on the
//! muscle parameters, so it is computed once at Chebyshev points of the stretch and
//! interpolated after that (barycentric formula, Chebyshev points of the second kind:
//! Trefethen, Approximation Theory and Approximation Practice, ch. 5).
//!
//! Where an obstacle contact changes inside the stretch the geometry has a kink and one
//! polynomial misses it (a maximum 2.7 N low at pro_front, found that way). So each piece is
//! checked against the exact geometry halfway between its nodes, and a piece that misses by
//! more than the tolerance is halved, down to MAX_DEPTH; a piece still missing is left to the
//! exact geometry.

use super::Geometry;

/// Chebyshev points on each piece, n + 1 with n = NODES − 1.
pub const NODES: usize = 9;
/// Largest allowed interpolation error at the check points: musculotendon lengths (m) and
/// gains (N/N) alike, gravity's share (N) scaled by 1e3.
pub const TOLERANCE: f64 = 1e-9;
/// How often a piece may be halved.
pub const MAX_DEPTH: usize = 4;

#[derive(Clone, Debug)]
struct Piece {
    lo: f64,
    hi: f64,
    /// The parameter at each node (the ends included), and the geometry there; None where the
    /// piece is left to the exact geometry.
    nodes: Option<(Vec<f64>, Vec<Geometry>)>,
}

#[derive(Clone, Debug)]
pub struct Local {
    pieces: Vec<Piece>,
}

/// Barycentric weights of Chebyshev points of the second kind: (−1)^j, halved at the ends.
fn weight(j: usize) -> f64 {
    let sign = if j.is_multiple_of(2) { 1.0 } else { -1.0 };
    if j == 0 || j == NODES - 1 {
        0.5 * sign
    } else {
        sign
    }
}

fn interpolate(sigma: &[f64], geometry: &[Geometry], s: f64, out: &mut Geometry) {
    if let Some(j) = sigma.iter().position(|&x| x == s) {
        out.clone_from(&geometry[j]);
        return;
    }
    let mut total = 0.0;
    out.gains.iter_mut().for_each(|g| *g = 0.0);
    out.lengths.iter_mut().for_each(|l| *l = 0.0);
    out.gravity = 0.0;
    for (j, (x, g)) in sigma.iter().zip(geometry).enumerate() {
        let c = weight(j) / (s - x);
        total += c;
        for (o, v) in out.gains.iter_mut().zip(&g.gains) {
            *o += c * v;
        }
        for (o, v) in out.lengths.iter_mut().zip(&g.lengths) {
            *o += c * v;
        }
        out.gravity += c * g.gravity;
    }
    out.gains.iter_mut().for_each(|g| *g /= total);
    out.lengths.iter_mut().for_each(|l| *l /= total);
    out.gravity /= total;
}

fn error(a: &Geometry, b: &Geometry) -> f64 {
    let gains = a.gains.iter().zip(&b.gains).map(|(x, y)| (x - y).abs());
    let lengths = a.lengths.iter().zip(&b.lengths).map(|(x, y)| (x - y).abs());
    gains
        .chain(lengths)
        .fold(1e-3 * (a.gravity - b.gravity).abs(), f64::max)
}

impl Local {
    /// The interpolants on [a, b] of `at` (the exact geometry; `None` where it fails).
    pub fn build(a: f64, b: f64, mut at: impl FnMut(f64) -> Option<Geometry>) -> Local {
        let mut pieces = Vec::new();
        if b > a {
            Self::fill(a, b, 0, &mut at, &mut pieces);
        }
        Local { pieces }
    }

    fn fill(
        lo: f64,
        hi: f64,
        depth: usize,
        at: &mut impl FnMut(f64) -> Option<Geometry>,
        pieces: &mut Vec<Piece>,
    ) {
        let n = NODES - 1;
        let point = |j: f64| {
            let x = (std::f64::consts::PI * j / n as f64).cos();
            0.5 * (lo + hi) + 0.5 * (hi - lo) * x
        };
        let nodes: Option<(Vec<f64>, Vec<Geometry>)> = (0..=n)
            .map(|j| {
                let s = point(j as f64);
                at(s).map(|g| (s, g))
            })
            .collect::<Option<Vec<_>>>()
            .map(|v| v.into_iter().unzip());
        // Checked halfway (in angle) between consecutive nodes.
        let good = nodes.as_ref().is_some_and(|(sigma, geometry)| {
            let mut out = geometry[0].clone();
            (0..n).all(|j| {
                let s = point(j as f64 + 0.5);
                at(s).is_some_and(|exact| {
                    interpolate(sigma, geometry, s, &mut out);
                    error(&out, &exact) <= TOLERANCE
                })
            })
        });
        if good {
            pieces.push(Piece { lo, hi, nodes });
        } else if depth < MAX_DEPTH {
            let mid = 0.5 * (lo + hi);
            Self::fill(lo, mid, depth + 1, at, pieces);
            Self::fill(mid, hi, depth + 1, at, pieces);
        } else {
            pieces.push(Piece {
                lo,
                hi,
                nodes: None,
            });
        }
    }

    /// The interpolated geometry at `s`, written into `out` (which must have the model's
    /// shape: see [`Local::buffer`]); false where `s` is off the stretch or on a piece left to
    /// the exact geometry.
    pub fn at(&self, s: f64, out: &mut Geometry) -> bool {
        let piece = self.pieces.iter().find(|p| p.lo <= s && s <= p.hi);
        match piece.and_then(|p| p.nodes.as_ref()) {
            Some((sigma, geometry)) => {
                interpolate(sigma, geometry, s, out);
                true
            }
            None => false,
        }
    }

    /// A geometry of the right shape for [`Local::at`], if any piece is interpolated.
    pub fn buffer(&self) -> Option<Geometry> {
        self.pieces
            .iter()
            .find_map(|p| p.nodes.as_ref().map(|(_, g)| g[0].clone()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geometry(s: f64) -> Geometry {
        Geometry {
            gains: vec![s.sin(), 1.0 + s * s],
            lengths: vec![0.1 + 0.05 * s.exp()],
            gravity: s.cos(),
        }
    }

    #[test]
    fn reproduces_smooth_functions_to_rounding() {
        let local = Local::build(-0.03, 0.02, |s| Some(geometry(s)));
        let mut out = local.buffer().unwrap();
        for k in 0..=50 {
            let s = (-0.03 + 0.05 * k as f64 / 50.0).min(0.02);
            assert!(local.at(s, &mut out));
            let exact = geometry(s);
            assert!(error(&out, &exact) < 1e-14, "{s}");
        }
        assert!(!local.at(0.021, &mut out), "off the stretch");
    }

    #[test]
    fn a_kink_is_isolated_in_small_pieces() {
        // |s − 0.0123| has a kink no polynomial follows: the pieces around it are halved
        // down to MAX_DEPTH and left to the exact function, the others interpolate it.
        let f = |s: f64| Geometry {
            gains: vec![(s - 0.0123).abs()],
            lengths: vec![0.2],
            gravity: 0.0,
        };
        let local = Local::build(-0.02, 0.02, |s| Some(f(s)));
        let mut out = local.buffer().unwrap();
        let exact_only = local.pieces.iter().filter(|p| p.nodes.is_none()).count();
        assert_eq!(exact_only, 1);
        let width = 0.04 / 2f64.powi(MAX_DEPTH as i32);
        for p in local.pieces.iter().filter(|p| p.nodes.is_none()) {
            assert!((p.hi - p.lo - width).abs() < 1e-15 && p.lo <= 0.0123 && 0.0123 <= p.hi);
        }
        assert!(!local.at(0.0123, &mut out));
        assert!(local.at(-0.01, &mut out) && (out.gains[0] - f(-0.01).gains[0]).abs() < 1e-12);
    }

    #[test]
    fn an_empty_stretch_or_failing_nodes_interpolate_nothing() {
        let local = Local::build(0.0, 0.0, |s| Some(geometry(s)));
        assert!(local.buffer().is_none());
        let local = Local::build(0.0, 1.0, |s| (s < 0.5).then(|| geometry(s)));
        let mut out = geometry(0.0);
        assert!(!local.at(0.75, &mut out));
        assert!(local.at(0.2, &mut out));
    }
}
