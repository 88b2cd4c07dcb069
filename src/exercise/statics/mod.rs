//! The static method (docs/method.md §8): at each posture of an exercise's family, at rest, the
//! largest apparatus force the muscles can hold in equilibrium, with the thorax pushing the
//! scapula (never pulling) and the stabilised joints held by reactions. The exercise's posture is
//! the family point where that force is largest; there the unique least-effort muscle pattern is
//! reported with its activations, contact forces and the stabilised joints' reaction moments.
//!
//! Nothing here depends on the bodies' inertia: the girdle is at rest.

pub mod bound;
pub mod equilibrium;
pub mod least_effort;
pub mod programme;
pub mod sensitivity;
pub mod simplex;

use super::posture::Posture;
use super::{ExerciseError, Family, GeometryError, Simulator};
use crate::model::{CoordinateIndex, JointIndex, Model};
use crate::muscle::Unit;
use crate::numeric::brent;
use equilibrium::Equilibrium;
use programme::{Bounds, Largest, Pattern, ProgrammeError};
use simplex::Basis;

/// How closely (rad along the family) the maximum is refined.
const REFINE_TOLERANCE: f64 = 1e-7;
/// Bisections of an activation that reproduces a muscle force (2⁻⁶⁰ of [0, 1]).
const ACTIVATION_BISECTIONS: usize = 60;
/// How far short of a pattern's force (share of Fom) its activation's force may stay.
const ACTIVATION_SLACK: f64 = 1e-12;

/// One posture's static programme: its equilibrium, the muscles' force ranges and the largest
/// force.
#[derive(Clone, Debug)]
pub struct StaticPosture {
    pub q: Vec<f64>,
    pub equilibrium: Equilibrium,
    pub bounds: Bounds,
    pub largest: Largest,
}

impl StaticPosture {
    /// The programme at posture `q` with `equilibrium` there: the muscles' force ranges at its
    /// lengths with `model`'s parameters, and the largest force, the simplex started from `warm`
    /// (a neighbouring posture's optimal basis) where given.
    pub fn solve_from(
        model: &Model,
        q: &[f64],
        equilibrium: Equilibrium,
        warm: Option<&Basis>,
    ) -> Result<StaticPosture, StaticError> {
        let bounds = Bounds::at(model, &equilibrium)?;
        let largest =
            programme::largest_from(&equilibrium, &bounds, warm).map_err(StaticError::Programme)?;
        Ok(StaticPosture {
            q: q.to_vec(),
            equilibrium,
            bounds,
            largest,
        })
    }
}

impl Bounds {
    /// Muscle `i`'s equilibrium force at activation `a` and the length of `equilibrium`, with
    /// `model`'s parameters.
    pub fn force_at(
        model: &Model,
        equilibrium: &Equilibrium,
        i: usize,
        a: f64,
    ) -> Result<f64, StaticError> {
        let muscle = &model.muscles[i];
        Unit::of(muscle)
            .equilibrium(equilibrium.lengths[i], a)
            .map(|s| s.force)
            .map_err(|source| StaticError::Equilibrium {
                muscle: muscle.name.clone(),
                source,
            })
    }

    /// Each muscle's passive and full force at the lengths of `equilibrium` with `model`'s
    /// parameters.
    pub fn at(model: &Model, equilibrium: &Equilibrium) -> Result<Bounds, StaticError> {
        Bounds::from_forces(model, |i, a| Bounds::force_at(model, equilibrium, i, a))
    }

    /// The ranges from `force(i, a)`, muscle i's equilibrium force at activation a (0 or 1).
    pub fn from_forces(
        model: &Model,
        mut force: impl FnMut(usize, f64) -> Result<f64, StaticError>,
    ) -> Result<Bounds, StaticError> {
        let mut bounds = Bounds {
            passive: Vec::with_capacity(model.muscles.len()),
            active: Vec::with_capacity(model.muscles.len()),
        };
        for (i, muscle) in model.muscles.iter().enumerate() {
            // The force rises with activation; rounding may not.
            let (passive, active) = (force(i, 0.0)?, force(i, 1.0)?);
            if !(passive.is_finite() && active.is_finite()) {
                return Err(StaticError::Unbounded {
                    muscle: muscle.name.clone(),
                });
            }
            bounds.passive.push(passive);
            bounds.active.push(active.max(passive));
        }
        Ok(bounds)
    }
}

impl StaticResult {
    pub fn exercise(&self) -> &str {
        &self.target.exercise
    }
    /// F*, N, in the protocol's effort direction.
    pub fn force(&self) -> f64 {
        self.posture.largest.force
    }
    /// The posture, per coordinate, rad.
    pub fn coordinates(&self) -> &[f64] {
        &self.posture.q
    }
    /// What limits the force at each free coordinate: ∂F*/∂τ_q, N of force per N·m of an
    /// external moment applied at coordinate q (in its positive sense), from the equilibrium
    /// row's multiplier (the row's right-hand side falls by the moment: −y_q). Where the optimal
    /// vertex is degenerate this is one supergradient of the concave F*(τ), between its one-sided
    /// derivatives.
    pub fn force_per_moment(&self) -> impl Iterator<Item = (CoordinateIndex, f64)> + '_ {
        let eq = &self.posture.equilibrium;
        eq.free
            .iter()
            .copied()
            .zip(self.posture.largest.multipliers.iter().map(|y| -y + 0.0))
    }
}

/// The static maximum of one exercise.
#[derive(Clone, Debug)]
pub struct StaticResult {
    /// The exercise, its protocol and its measured force.
    pub target: crate::format::targets::Target,
    /// The maximal-force posture and its programme.
    pub posture: StaticPosture,
    /// The least-effort pattern reaching F*.
    pub pattern: Pattern,
    /// Per muscle, the activation whose equilibrium force is the pattern's force.
    pub activations: Vec<f64>,
    /// Per stabilised coordinate, the reaction the unmodelled joint structures supply, N·m.
    pub reactions: Vec<(CoordinateIndex, f64)>,
}

impl Simulator<'_> {
    /// The static programme at posture `q` of `protocol` with the joints `stabilised` held; a
    /// posture with an end inside its obstacle has none (as for the thesis method).
    pub fn static_posture(
        &self,
        protocol: usize,
        stabilised: &[JointIndex],
        q: &[f64],
    ) -> Result<StaticPosture, StaticError> {
        self.static_posture_from(protocol, stabilised, q, None)
    }

    /// `static_posture`, the simplex started from `warm` (a neighbouring posture's optimal
    /// basis).
    pub fn static_posture_from(
        &self,
        protocol: usize,
        stabilised: &[JointIndex],
        q: &[f64],
        warm: Option<&Basis>,
    ) -> Result<StaticPosture, StaticError> {
        let equilibrium = self.equilibrium_at(protocol, stabilised, q)?;
        StaticPosture::solve_from(self.model, q, equilibrium, warm)
    }

    /// The equilibrium at posture `q` of `protocol` with the joints `stabilised` held: it
    /// depends on the posture alone, not on the muscles' parameters.
    pub fn equilibrium_at(
        &self,
        protocol: usize,
        stabilised: &[JointIndex],
        q: &[f64],
    ) -> Result<Equilibrium, StaticError> {
        let m = self.model;
        let (frames, paths) = self.paths_at(q);
        GeometryError::inside(m, &paths).map_err(StaticError::Geometry)?;
        Equilibrium::new(self, &frames, &paths, &m.protocols[protocol], stabilised)
            .ok_or(StaticError::NoAxis)
    }

    /// The static maximum along `family` with the joints `stabilised` held.
    pub fn static_maximum(
        &self,
        family: &Family,
        stabilised: &[JointIndex],
    ) -> Result<StaticResult, ExerciseError> {
        let m = self.model;
        let target = &family.target;
        let exercise = target.exercise.as_str();
        let protocol = family.protocol;
        let posture = self.posture(target, protocol, Some(family.coordinate))?;
        // The scan solves only the points whose bound can beat the best (`bound.rs`): the same
        // best point as solving every one.
        let equilibria: Vec<Option<Equilibrium>> = family
            .trace
            .points
            .iter()
            .map(|p| self.equilibrium_at(protocol, stabilised, &p.q).ok())
            .collect();
        let points: Vec<Option<&Equilibrium>> = equilibria.iter().map(Option::as_ref).collect();
        let scan = bound::scan(
            m,
            &points,
            &mut vec![None; points.len()],
            &mut vec![None; points.len()],
        );
        let Some(best) = scan.best else {
            return Err(ExerciseError::Static {
                exercise: exercise.into(),
                reason: self.why_infeasible(protocol, stabilised, family, scan.first_error),
            });
        };
        let point = best.point;
        let scanned = best.posture(
            &family.trace.points[point].q,
            points[point].expect("a solved point"),
        );
        // Brent's postures start the simplex from the best traced point's basis.
        let warm = scanned.largest.basis.clone();
        let at = |q: &[f64]| {
            self.static_posture_from(protocol, stabilised, q, warm.as_ref())
                .ok()
        };
        let refined = self.refine(family, &posture, point, &at);
        let chosen = match refined {
            Some(s) if s.largest.force > scanned.largest.force => s,
            _ => scanned,
        };
        let pattern = programme::least_effort(&chosen.equilibrium, &chosen.bounds, &chosen.largest)
            .map_err(|e| ExerciseError::Static {
                exercise: exercise.into(),
                reason: e.to_string(),
            })?;
        let activations = m
            .muscles
            .iter()
            .zip(&chosen.equilibrium.lengths)
            .zip(&pattern.muscle_forces)
            .map(|((muscle, &length), &f)| activation_for(&Unit::of(muscle), length, f))
            .collect();
        let eq = &chosen.equilibrium;
        let reactions = eq
            .stabilised
            .iter()
            .map(|&c| {
                let tau = eq.residual(
                    c,
                    &pattern.muscle_forces,
                    &pattern.contact_forces,
                    pattern.force,
                );
                (c, -tau)
            })
            .collect();
        Ok(StaticResult {
            target: target.clone(),
            posture: chosen,
            pattern,
            activations,
            reactions,
        })
    }

    /// The best posture between the traced neighbours of point `k`, by Brent's method on the
    /// largest force at exact postures.
    fn refine(
        &self,
        family: &Family,
        posture: &Posture,
        k: usize,
        at: &dyn Fn(&[f64]) -> Option<StaticPosture>,
    ) -> Option<StaticPosture> {
        let point = &family.trace.points[k];
        let (a, b) = family.trace.reach(k, &posture.free());
        let (lo, hi) = (a.min(b), a.max(b));
        if hi <= lo {
            return None;
        }
        let (_, _, best) = brent::maximize(
            |sigma| {
                let q = posture.along(point, sigma)?;
                let s = at(&q)?;
                Some((s.largest.force, s))
            },
            lo,
            hi,
            REFINE_TOLERANCE,
        )?;
        Some(best)
    }

    /// Why no posture of the family holds, in words: where some posture has an equilibrium,
    /// the first such posture's reason (for an infeasible programme, naming the motions the
    /// muscles would have to balance); where none has, the first posture's geometry.
    fn why_infeasible(
        &self,
        protocol: usize,
        stabilised: &[JointIndex],
        family: &Family,
        first_error: Option<StaticError>,
    ) -> String {
        let m = self.model;
        let (fixed, held) = equilibrium::held(m, &m.protocols[protocol], stabilised);
        let motions: Vec<&str> = (0..m.coordinates.len())
            .filter(|c| !fixed.contains(c) && !held.contains(c))
            .map(|c| m.coordinates[c].name.as_str())
            .collect();
        let error = first_error.or_else(|| {
            self.equilibrium_at(protocol, stabilised, &family.trace.points[0].q)
                .err()
        });
        match error {
            Some(StaticError::Programme(ProgrammeError::Infeasible)) | None => format!(
                "at no posture of the family can the muscles, within their force ranges and with the thorax only pushing, balance the motions {}",
                motions.join(", ")
            ),
            Some(e) => format!("no posture of the family has a static equilibrium: {e}"),
        }
    }
}

/// The least activation in [0, 1] whose equilibrium force at `length` reaches `force` to
/// ACTIVATION_SLACK of Fom (bisection: the force rises monotonically with activation). Where the
/// activation hardly changes the force (a fibre far off its force–length curve, a range of
/// micronewtons) every activation reproduces it and the least is reported, not the rounding's
/// choice.
pub fn activation_for(unit: &Unit, length: f64, force: f64) -> f64 {
    let f = |a: f64| unit.equilibrium(length, a).map_or(f64::NAN, |s| s.force);
    let reach = force - ACTIVATION_SLACK * unit.max_isometric_force;
    let (mut lo, mut hi) = (0.0, 1.0);
    if reach <= f(0.0) {
        return 0.0;
    }
    if reach >= f(1.0) {
        return 1.0;
    }
    for _ in 0..ACTIVATION_BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if f(mid) < reach {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Why a posture has no static programme.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StaticError {
    #[error(transparent)]
    Geometry(GeometryError),
    #[error("the humeral axis is undefined (the apparatus point is at the joint centre)")]
    NoAxis,
    #[error("muscle '{muscle}': {source}")]
    Equilibrium {
        muscle: String,
        source: crate::muscle::EquilibriumError,
    },
    #[error(transparent)]
    Programme(ProgrammeError),
    #[error("muscle '{muscle}': its passive or full force is not finite at this posture")]
    Unbounded { muscle: String },
}
