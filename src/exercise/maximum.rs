//! The posture of maximal force along a traced family, its rivals and its slide.
//!
//! 1. The force at every traced point (from force tables when given, else exact equilibria).
//! 2. Every local maximum of those is refined between its neighbours by Brent's method on the
//!    stretch's interpolated geometry (`local.rs`; the exact geometry where a piece of the
//!    stretch is left to it): refining only the best point made the maximal force jump when
//!    two peaks' points swapped order.
//! 3. The refined maxima that may be the best or its rivals are solved exactly: the posture at
//!    the refined σ, its geometry, the muscles' equilibria. The best of those is the result;
//!    the others within RIVAL_SHARE of it are its rivals (where the fit's objective is not
//!    smooth), each with its slide (`slide.rs`).
//!
//! Exact throughout without tables (what `simulate` does); with tables (the fit) only the scan
//! and the refinement use them, and every reported force is an exact equilibrium.

use super::family::End;
use super::local::Local;
use super::posture::{Nearest, NoPosture, Posture, PostureError};
use super::slide::{self, Slide};
use super::{
    Activation, ExerciseError, ExerciseResult, Family, Geometry, MuscleInExercise,
    REFINE_TOLERANCE, RIVAL_SEPARATION, RIVAL_SHARE, Rival, Simulator,
};
use crate::kinematics::Frames;
use crate::kinematics::angles::measured;
use crate::model::Model;
use crate::muscle::Unit;
use crate::muscle::table::ForceTable;
use crate::numeric::brent;

/// Refined maxima within this share of the best refined one are solved exactly: the rivals'
/// window and a margin for the force tables' error.
const CONTENDER_SHARE: f64 = RIVAL_SHARE + 0.01;

/// Every muscle's force table over the musculotendon lengths the families span.
#[derive(Clone, Debug)]
pub struct ForceTables(Vec<ForceTable>);

impl ForceTables {
    /// The lengths each muscle takes over the families' traced points (min, max), widened by
    /// 1 %: what [`ForceTables::new`] tabulates.
    pub fn ranges(model: &Model, families: &[Family]) -> Vec<(f64, f64)> {
        let mut ranges = vec![(f64::INFINITY, f64::NEG_INFINITY); model.muscles.len()];
        for g in families.iter().flat_map(|f| f.geometry.iter().flatten()) {
            for (r, &l) in ranges.iter_mut().zip(&g.lengths) {
                *r = (r.0.min(l), r.1.max(l));
            }
        }
        ranges
            .into_iter()
            .map(|(lo, hi)| {
                let pad = 0.01 * (hi - lo).max(1e-6);
                (lo - pad, hi + pad)
            })
            .collect()
    }

    /// The tables of `model`'s muscles (with its current parameters) over `ranges`.
    pub fn new(model: &Model, ranges: &[(f64, f64)]) -> Option<ForceTables> {
        model
            .muscles
            .iter()
            .zip(ranges)
            .map(|(m, &r)| ForceTable::new(Unit::of(m), r).ok())
            .collect::<Option<Vec<_>>>()
            .map(ForceTables)
    }
}

/// A refined local maximum: the traced point it was refined from, where on that point's
/// stretch (σ, and the stretch [a, b] in order), its force as scanned, and the family end it
/// sits at.
struct Candidate<'a> {
    point: usize,
    sigma: f64,
    stretch: (f64, f64),
    force: f64,
    end: Option<&'a End>,
}

/// A candidate solved exactly.
struct Solved<'a> {
    candidate: Candidate<'a>,
    q: Vec<f64>,
    force: f64,
    muscles: Vec<MuscleInExercise>,
}

impl Simulator<'_> {
    /// The posture of maximal force along `family` (traced by this or any model of the same
    /// geometry: only the muscle parameters may differ), and everything at it.
    pub fn maximum(&self, family: &Family) -> Result<ExerciseResult, ExerciseError> {
        self.maximum_with(family, None)
    }

    /// [`Simulator::maximum`], scanning and refining with `tables` when given.
    pub fn maximum_with(
        &self,
        family: &Family,
        tables: Option<&ForceTables>,
    ) -> Result<ExerciseResult, ExerciseError> {
        let m = self.model;
        let target = &family.target;
        let exercise = target.exercise.as_str();
        let protocol = family.protocol;
        let posture = self.posture(target, protocol, Some(family.coordinate))?;
        let scan = |g: &Geometry| self.scan_force(g, tables);
        let candidates = self.candidates(family, &posture, &scan);
        let best_scan = candidates
            .iter()
            .map(|c| c.force)
            .fold(f64::NEG_INFINITY, f64::max);
        let unreachable = || ExerciseError::Posture {
            exercise: exercise.into(),
            source: PostureError::Unreachable {
                elevation: target.elevation,
                protraction: target.protraction,
                detail: NoPosture::NoForce,
                nearest: Nearest::Unknown,
            },
        };
        let mut solved: Vec<Solved> = Vec::new();
        for c in candidates {
            if c.force < best_scan - CONTENDER_SHARE * best_scan.abs() {
                continue;
            }
            let point = &family.trace.points[c.point];
            let q = if c.sigma == 0.0 {
                point.q.clone()
            } else {
                match posture.along(point, c.sigma) {
                    Some(q) => q,
                    None => continue,
                }
            };
            let geometry = match &family.geometry[c.point] {
                Some(g) if c.sigma == 0.0 => g.clone(),
                _ => match self.geometry_at(protocol, &q) {
                    Ok(g) => g,
                    Err(_) => continue,
                },
            };
            let (force, muscles) = self.force_of(exercise, &geometry)?;
            solved.push(Solved {
                candidate: c,
                q,
                force,
                muscles,
            });
        }
        // The first of equal forces, in the order of the trace.
        let best = (0..solved.len())
            .fold(None, |best: Option<usize>, i| match best {
                Some(b) if solved[b].force >= solved[i].force => Some(b),
                _ => Some(i),
            })
            .ok_or_else(unreachable)?;
        let force = solved[best].force;
        let rivals: Vec<Rival> = solved
            .iter()
            .enumerate()
            .filter(|(i, s)| {
                *i != best
                    && s.force >= force - RIVAL_SHARE * force.abs()
                    && s.q
                        .iter()
                        .zip(&solved[best].q)
                        .any(|(a, b)| (a - b).abs() > RIVAL_SEPARATION)
            })
            .map(|(_, s)| Rival {
                force: s.force,
                muscles: s.muscles.clone(),
                slide: self.slide_of(family, &posture, &s.candidate),
            })
            .collect();
        let slide = self.slide_of(family, &posture, &solved[best].candidate);
        let Solved {
            candidate,
            q,
            muscles,
            ..
        } = solved.swap_remove(best);
        let at_limit = candidate.end.map(|end| match end {
            End::Range(c, bound) => format!(
                "the posture family ends here: {} at its range bound {bound}",
                m.coordinates[*c].name
            ),
            End::NoPosture(reason) => format!("the posture family ends here: {reason}"),
            End::Closed => "the posture family closes on itself".into(),
            End::Length => "the posture family was cut (too long to trace)".into(),
        });
        let mut frames = Frames::new(m);
        frames.update(m, &q);
        let pr = &m.protocols[protocol];
        Ok(ExerciseResult {
            exercise: exercise.into(),
            protocol: pr.name.clone(),
            target: target.clone(),
            force,
            elevation: measured(m, &frames, &self.reference, &pr.elevation),
            protraction: measured(m, &frames, &self.reference, &pr.protraction),
            coordinates: q,
            muscles,
            family: m.coordinates[posture.family].name.clone(),
            at_limit,
            rivals,
            slide,
        })
    }

    /// The exercise force alone at `geometry` (what the search compares; the same sum as
    /// [`Simulator::force_of`], without keeping each muscle's state), each muscle's force from
    /// its table when `tables` are given, else its exact equilibrium.
    fn scan_force(&self, geometry: &Geometry, tables: Option<&ForceTables>) -> Option<f64> {
        let mut force = geometry.gravity;
        for (i, muscle) in self.model.muscles.iter().enumerate() {
            let gain = geometry.gains[i];
            let level = Activation::of(gain).level();
            let length = geometry.lengths[i];
            let muscle_force = match tables {
                Some(t) => t.0[i].force(length, level).ok()?,
                None => Unit::of(muscle).equilibrium(length, level).ok()?.force,
            };
            force += gain * muscle_force;
        }
        Some(force)
    }

    /// `f` of the geometry at `sigma` on traced point `point`'s stretch: interpolated into
    /// `buffer` where the stretch's interpolant covers `sigma`, else at the posture solved
    /// there.
    fn on_stretch<T>(
        &self,
        family: &Family,
        posture: &Posture,
        point: usize,
        sigma: f64,
        buffer: &mut Option<Geometry>,
        f: impl FnOnce(&Geometry) -> Option<T>,
    ) -> Option<T> {
        if let (Some(local), Some(g)) = (family.local[point].get(), buffer.as_mut())
            && local.at(sigma, g)
        {
            return f(g);
        }
        let q = posture.along(&family.trace.points[point], sigma)?;
        f(&self.geometry_at(family.protocol, &q).ok()?)
    }

    /// Every local maximum of the scanned forces at the traced points, refined.
    fn candidates<'f>(
        &self,
        family: &'f Family,
        posture: &Posture,
        scan: &dyn Fn(&Geometry) -> Option<f64>,
    ) -> Vec<Candidate<'f>> {
        let trace = &family.trace;
        let forces: Vec<Option<f64>> = family
            .geometry
            .iter()
            .map(|g| g.as_ref().and_then(scan))
            .collect();
        let last = trace.points.len() - 1;
        let lower = |k: Option<usize>, f: f64| {
            k.filter(|&k| k <= last)
                .and_then(|k| forces[k])
                .is_none_or(|g| g <= f)
        };
        let free = posture.free();
        let mut out = Vec::new();
        for (k, point) in trace.points.iter().enumerate() {
            let Some(f) = forces[k] else { continue };
            if !(lower(k.checked_sub(1), f) && lower(Some(k + 1), f)) {
                continue;
            }
            // Between the neighbours, measured along this point's tangent.
            let (a, b) = trace.reach(k, &free);
            let stretch = (a.min(b), a.max(b));
            let exact = |sigma: f64| {
                let q = posture.along(point, sigma)?;
                self.geometry_at(family.protocol, &q).ok()
            };
            let local = family.local[k].get_or_init(|| Local::build(stretch.0, stretch.1, exact));
            let mut buffer = local.buffer();
            let refined = brent::maximize(
                |sigma| {
                    let force = self.on_stretch(family, posture, k, sigma, &mut buffer, scan)?;
                    Some((force, ()))
                },
                stretch.0,
                stretch.1,
                REFINE_TOLERANCE,
            );
            let (sigma, force) = match refined {
                Some((sigma, g, ())) if g > f => (sigma, g),
                _ => (0.0, f),
            };
            // At an end of the family when the end point is the optimum to the tolerance.
            let end = if k == 0 && (sigma - a).abs() <= 2.0 * REFINE_TOLERANCE {
                Some(&trace.ends[0])
            } else if k == last && (sigma - b).abs() <= 2.0 * REFINE_TOLERANCE {
                Some(&trace.ends[1])
            } else {
                None
            };
            out.push(Candidate {
                point: k,
                sigma,
                stretch,
                force,
                end,
            });
        }
        out
    }

    /// The slide of the maximum at `candidate`, from the exercise there and STEP either side
    /// along its stretch (interpolated geometry where the stretch has it, else the exact one,
    /// and exact equilibria). None at a family end or where either side is off the stretch.
    fn slide_of(&self, family: &Family, posture: &Posture, candidate: &Candidate) -> Option<Slide> {
        let (a, b) = candidate.stretch;
        let (minus, plus) = (candidate.sigma - slide::STEP, candidate.sigma + slide::STEP);
        if candidate.end.is_some() || minus < a || plus > b {
            return None;
        }
        let mut buffer = family.local[candidate.point].get().and_then(Local::buffer);
        let mut at = |sigma: f64| {
            self.on_stretch(family, posture, candidate.point, sigma, &mut buffer, |g| {
                self.force_of(&family.target.exercise, g).ok()
            })
        };
        let (f_minus, m_minus) = at(minus)?;
        let (f_mid, m_mid) = at(candidate.sigma)?;
        let (f_plus, m_plus) = at(plus)?;
        slide::slide(
            self.model,
            [(f_minus, &m_minus), (f_mid, &m_mid), (f_plus, &m_plus)],
        )
    }
}
