//! The posture family as a curve, traced by pseudo-arclength continuation over the free
//! coordinates.
//!
//! Parameterising the family by one coordinate broke it at folds, where that coordinate turns
//! back while the others race: the force there climbed steeply towards a false "end" and the
//! maximal force jumped by up to 1.4 kN between neighbouring parameter sets (docs/fit.md).
//! Stepping along the tangent instead follows the family round folds to its true ends: a
//! coordinate reaching its range (solved exactly onto the bound), or no posture beyond.

use super::posture::{NoPosture, Posture};
use crate::model::CoordinateIndex;
use nalgebra::{DMatrix, DVector};

/// First and largest arclength steps (rad, over the free coordinates), and the smallest before
/// the trace gives up in that direction.
const FIRST_STEP: f64 = 0.02;
const MAX_STEP: f64 = 0.06;
const MIN_STEP: f64 = 1e-6;
/// A family longer than this many steps in one direction is cut there.
const MAX_POINTS: usize = 400;

/// A point of the traced family: the posture and the unit tangent over the free coordinates.
#[derive(Clone, Debug)]
pub struct Point {
    pub q: Vec<f64>,
    pub tangent: DVector<f64>,
}

/// Why the trace stopped in one direction.
#[derive(Clone, Debug, PartialEq)]
pub enum End {
    /// The coordinate reached this bound of its range (the end point lies on it).
    Range(CoordinateIndex, f64),
    /// No posture beyond: the equations stop having a solution, or leave the branch.
    NoPosture(NoPosture),
    /// The family closed on itself.
    Closed,
    /// Cut after [`MAX_POINTS`] steps.
    Length,
}

/// The traced family, its points in order along the curve, and how each end was reached.
#[derive(Clone, Debug)]
pub struct Trace {
    pub points: Vec<Point>,
    /// At `points[0]` and at the last point.
    pub ends: [End; 2],
}

impl Trace {
    /// How far along point `k`'s tangent (over the `free` coordinates) its previous and its next
    /// point lie, (a, b), 0 where there is none: either sign, as the tangent may point back
    /// along the trace. The stretch [min, max] of the two is the point's share of the family.
    pub fn reach(&self, k: usize, free: &[CoordinateIndex]) -> (f64, f64) {
        let point = &self.points[k];
        let along = |j: Option<usize>| {
            j.filter(|&j| j < self.points.len()).map_or(0.0, |j| {
                free.iter()
                    .enumerate()
                    .map(|(i, &c)| point.tangent[i] * (self.points[j].q[c] - point.q[c]))
                    .sum::<f64>()
            })
        };
        (along(k.checked_sub(1)), along(Some(k + 1)))
    }
}

/// The unit tangent of the family where the equations' Jacobian is `j`, turned to go along
/// `towards`: the solution of [J; towardsᵀ]·t = [0; 1].
pub fn tangent(j: &DMatrix<f64>, towards: &DVector<f64>) -> Option<DVector<f64>> {
    let k = j.nrows();
    let mut a = j.clone().resize_vertically(k + 1, 0.0);
    a.set_row(k, &towards.transpose());
    let mut e = DVector::zeros(k + 1);
    e[k] = 1.0;
    let t = a.lu().solve(&e)?;
    let t = t.try_normalize(0.0)?;
    t.iter().all(|v| v.is_finite()).then_some(t)
}

impl Posture<'_> {
    fn free_values(&self, q: &[f64]) -> DVector<f64> {
        DVector::from_iterator(
            self.unknowns.len() + 1,
            self.free().into_iter().map(|c| q[c]),
        )
    }

    /// The posture at signed arclength-like distance `sigma` from `from` along its tangent: the
    /// family's point on the hyperplane tangentᵀ(z − z_from) = sigma. `None` when there is no
    /// posture there within range and branch.
    pub fn along(&self, from: &Point, sigma: f64) -> Option<Vec<f64>> {
        let mut q = from.q.clone();
        for (i, c) in self.free().into_iter().enumerate() {
            q[c] += sigma * from.tangent[i];
        }
        let at = from.tangent.dot(&self.free_values(&from.q)) + sigma;
        self.correct(&mut q, &from.tangent, at).ok()?;
        self.check(&q).ok()?;
        Some(q)
    }

    /// The point at solved posture `q`, its tangent turned to go along `towards`.
    pub fn point(&self, q: Vec<f64>, towards: &DVector<f64>) -> Option<Point> {
        let tangent = tangent(&self.jacobian(&q), towards)?;
        Some(Point { q, tangent })
    }

    /// Traces the family both ways from the solved posture `start`.
    pub fn trace(&self, start: Vec<f64>) -> Result<Trace, NoPosture> {
        let k = self.unknowns.len() + 1;
        let mut towards = DVector::zeros(k);
        towards[0] = 1.0;
        let first = self.point(start, &towards).ok_or(NoPosture::NoTangent)?;
        let (mut back, back_end) = self.trace_one_way(&first, -1.0);
        let (ahead, ahead_end) = self.trace_one_way(&first, 1.0);
        back.reverse();
        back.push(first);
        back.extend(ahead);
        Ok(Trace {
            points: back,
            ends: [back_end, ahead_end],
        })
    }

    /// Steps from `first` in direction `sense` (±1 along its tangent) until the family ends;
    /// the points after `first`, and why it ended.
    fn trace_one_way(&self, first: &Point, sense: f64) -> (Vec<Point>, End) {
        let mut points: Vec<Point> = Vec::new();
        let mut current = Point {
            q: first.q.clone(),
            tangent: &first.tangent * sense,
        };
        let origin = self.free_values(&first.q);
        let mut h = FIRST_STEP;
        loop {
            if points.len() >= MAX_POINTS {
                return (points, End::Length);
            }
            let z = self.free_values(&current.q);
            if points.len() > 3 {
                let back = &origin - &z;
                if back.norm() < h && back.dot(&current.tangent) > 0.0 {
                    return (points, End::Closed);
                }
            }
            let (q, iterations) = loop {
                let mut q = current.q.clone();
                for (i, c) in self.free().into_iter().enumerate() {
                    q[c] += h * current.tangent[i];
                }
                let at = current.tangent.dot(&z) + h;
                match self.correct(&mut q, &current.tangent, at) {
                    Ok(iterations) => break (q, iterations),
                    Err(reason) => {
                        h *= 0.5;
                        if h < MIN_STEP {
                            return (points, End::NoPosture(reason));
                        }
                    }
                }
            };
            if let Some(violation) = self.range_violation(&q) {
                return match self.boundary(&current, &q, violation) {
                    Some((point, c, bound)) => {
                        points.push(point);
                        (points, End::Range(c, bound))
                    }
                    None => (points, End::NoPosture(NoPosture::NoneOnBound)),
                };
            }
            if let Err(reason) = self.branch(&q) {
                return (points, End::NoPosture(reason));
            }
            let Some(next) = self.point(q, &current.tangent) else {
                return (points, End::NoPosture(NoPosture::Singular));
            };
            if iterations <= 3 {
                h = (1.5 * h).min(MAX_STEP);
            }
            points.push(next.clone());
            current = next;
        }
    }

    /// The point where the family, going from `inside` to `outside`, meets the range bound
    /// that `outside` crossed: the equations solved with that coordinate held on its bound.
    /// Another coordinate may be crossed first; then its bound is tried.
    fn boundary(
        &self,
        inside: &Point,
        outside: &[f64],
        mut violation: (CoordinateIndex, f64),
    ) -> Option<(Point, CoordinateIndex, f64)> {
        let free = self.free();
        for _ in 0..4 {
            let (c, bound) = violation;
            let i = free.iter().position(|&f| f == c)?;
            let fraction = ((bound - inside.q[c]) / (outside[c] - inside.q[c])).clamp(0.0, 1.0);
            let mut q: Vec<f64> = inside
                .q
                .iter()
                .zip(outside)
                .map(|(a, b)| a + fraction * (b - a))
                .collect();
            let mut along = DVector::zeros(free.len());
            along[i] = 1.0;
            self.correct(&mut q, &along, bound).ok()?;
            q[c] = bound;
            match self.range_violation(&q) {
                Some(next) => violation = next,
                None => {
                    self.branch(&q).ok()?;
                    return Some((self.point(q, &inside.tangent)?, c, bound));
                }
            }
        }
        None
    }
}
