//! One exercise end to end: the posture of maximal force along the family of postures that
//! meet the protocol and the target angles, the activations from the gains' signs, and the
//! exercise force (docs/method.md §6).

mod contact;
pub mod family;
pub mod gradient;
pub mod local;
mod maximum;
pub mod posture;
pub mod slide;
pub mod statics;

use crate::dynamics::{Apparatus, ApparatusError};
use crate::format::targets::Target;
use crate::kinematics::{Chains, ConstraintSolver, Frames};
use crate::model::{CoordinateIndex, Model};
use crate::muscle::{EquilibriumError, State, Unit};
use crate::path::MusclePaths;
use family::Trace;
use local::Local;
pub use maximum::ForceTables;
use posture::{Nearest, NoPosture, Posture, PostureError};
use slide::Slide;
use std::sync::OnceLock;

/// Gains smaller than this (N per N of muscle force) count as no effect: '-' in the thesis's
/// Table 2, activation 0.
pub const NEGLIGIBLE_GAIN: f64 = 0.01;
/// How closely (rad along the family) each local maximum is refined.
const REFINE_TOLERANCE: f64 = 1e-7;
/// Tries at a first posture of the family, spread over the family coordinate's range.
const START_TRIES: usize = 41;

/// A muscle's activation in an exercise.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Activation {
    On,
    Off,
    /// |gain| below [`NEGLIGIBLE_GAIN`]: reported '-', simulated at 0.
    Negligible,
}

impl Activation {
    /// The activation a muscle of gain `gain` (N/N) takes: on where it helps, off where it
    /// hinders, negligible below [`NEGLIGIBLE_GAIN`].
    pub fn of(gain: f64) -> Self {
        if gain > NEGLIGIBLE_GAIN {
            Activation::On
        } else if gain < -NEGLIGIBLE_GAIN {
            Activation::Off
        } else {
            Activation::Negligible
        }
    }

    pub fn symbol(self) -> &'static str {
        match self {
            Activation::On => "1",
            Activation::Off => "0",
            Activation::Negligible => "-",
        }
    }
    pub fn level(self) -> f64 {
        if self == Activation::On { 1.0 } else { 0.0 }
    }
}

#[derive(Clone, Debug)]
pub struct MuscleInExercise {
    pub activation: Activation,
    /// ∂F/∂F_m.
    pub gain: f64,
    pub length: f64,
    pub state: State,
}

#[derive(Clone, Debug)]
pub struct ExerciseResult {
    pub exercise: String,
    pub protocol: String,
    pub target: Target,
    /// N, positive in the protocol's effort direction.
    pub force: f64,
    /// The posture, per coordinate, rad.
    pub coordinates: Vec<f64>,
    pub elevation: f64,
    pub protraction: f64,
    pub muscles: Vec<MuscleInExercise>,
    /// The coordinate running along the posture family, and whether the optimum sits at a limit
    /// (which coordinate's range ends the family there).
    pub family: String,
    pub at_limit: Option<String>,
    /// The other local maxima of the force along the family within RIVAL_SHARE of the
    /// maximum: where the fit's objective is not smooth (the maximum can jump to one of them).
    pub rivals: Vec<Rival>,
    /// How the posture slides along the family with the muscle parameters (None where the
    /// maximum is pinned: at a family end or a jump of the force).
    pub slide: Option<Slide>,
}

/// A local maximum of the force along a family other than the best one.
#[derive(Clone, Debug)]
pub struct Rival {
    pub force: f64,
    pub muscles: Vec<MuscleInExercise>,
    pub slide: Option<Slide>,
}

/// Local maxima within this share of the maximal force are kept as its rivals.
pub const RIVAL_SHARE: f64 = 0.02;
/// Two refined maxima whose postures differ by less than this in every coordinate (rad) are
/// one peak reached from two traced points.
const RIVAL_SEPARATION: f64 = 1e-4;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExerciseError {
    #[error("exercise '{exercise}': {source}")]
    Posture {
        exercise: String,
        source: PostureError,
    },
    #[error("exercise '{exercise}': {source}")]
    Apparatus {
        exercise: String,
        source: ApparatusError,
    },
    #[error("exercise '{exercise}': {source}")]
    Geometry {
        exercise: String,
        source: GeometryError,
    },
    #[error("exercise '{exercise}', muscle '{muscle}': {source}")]
    Equilibrium {
        exercise: String,
        muscle: String,
        source: EquilibriumError,
    },
    #[error("exercise '{exercise}': {reason}")]
    Static { exercise: String, reason: String },
    #[error("exercise '{exercise}': the model has no protocol '{protocol}'")]
    NoProtocol { exercise: String, protocol: String },
}

/// Why a posture gives no geometry.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    #[error(transparent)]
    Apparatus(#[from] ApparatusError),
    #[error(
        "muscle '{0}' has an end inside its obstacle at this posture (the model's geometry does not hold there)"
    )]
    InsideObstacle(String),
}

impl GeometryError {
    /// Err naming the first muscle with an end inside its obstacle at `paths`' posture.
    pub fn inside(model: &Model, paths: &MusclePaths) -> Result<(), GeometryError> {
        match paths.flags.iter().position(|f| f.inside_obstacle) {
            Some(i) => Err(GeometryError::InsideObstacle(model.muscles[i].name.clone())),
            None => Ok(()),
        }
    }
}

/// Bisection steps for the nearest reachable target angles: to 2⁻¹⁰ of the way from rest (about
/// 1e-3 rad for a target 1 rad from rest), enough for a message.
const NEAREST_BISECTIONS: usize = 10;

impl ExerciseError {
    /// The exercise the error is about.
    pub fn exercise(&self) -> &str {
        match self {
            ExerciseError::Posture { exercise, .. }
            | ExerciseError::Apparatus { exercise, .. }
            | ExerciseError::Geometry { exercise, .. }
            | ExerciseError::Static { exercise, .. }
            | ExerciseError::Equilibrium { exercise, .. }
            | ExerciseError::NoProtocol { exercise, .. } => exercise,
        }
    }
}

/// Everything reused across exercises of one model.
pub struct Simulator<'a> {
    pub model: &'a Model,
    pub solver: ConstraintSolver,
    chains: Chains,
    reference: Frames,
    pub gravity: bool,
}

impl<'a> Simulator<'a> {
    pub fn new(
        model: &'a Model,
        gravity: bool,
    ) -> Result<Self, crate::kinematics::ConstraintError> {
        let solver = ConstraintSolver::new(model)?;
        let mut reference = Frames::new(model);
        reference.update(model, &solver.default_pose);
        Ok(Simulator {
            chains: Chains::new(model),
            solver,
            reference,
            model,
            gravity,
        })
    }

    /// The bodies' frames and the muscle paths with their moment arms at posture `q`.
    fn paths_at(&self, q: &[f64]) -> (Frames, MusclePaths) {
        let m = self.model;
        let mut frames = Frames::new(m);
        frames.update(m, q);
        let mut paths = MusclePaths::new(m);
        paths.update(m, &frames, true);
        (frames, paths)
    }

    /// The bodies' frames, the muscle paths with their moment arms, and the protocol's factored
    /// KKT system at posture `q`.
    fn mechanics_at(
        &self,
        protocol: usize,
        q: &[f64],
    ) -> Result<(Frames, MusclePaths, Apparatus), ApparatusError> {
        let m = self.model;
        let (frames, paths) = self.paths_at(q);
        let app = Apparatus::new(
            m,
            &self.solver,
            &frames,
            &self.chains,
            &m.protocols[protocol],
        )?;
        Ok((frames, paths, app))
    }

    /// What the posture `q` gives independently of the muscle parameters. A posture where some
    /// muscle's origin or insertion lies inside its obstacle has no geometry: the model's
    /// obstacles do not hold there, so it is no candidate for a maximum (docs/method.md §6).
    pub fn geometry_at(&self, protocol: usize, q: &[f64]) -> Result<Geometry, GeometryError> {
        let m = self.model;
        let (frames, paths, app) = self.mechanics_at(protocol, q)?;
        GeometryError::inside(m, &paths)?;
        Ok(Geometry {
            gains: (0..m.muscles.len())
                .map(|i| app.gain(paths.moment_arms_of(i)))
                .collect(),
            lengths: paths.lengths.clone(),
            gravity: if self.gravity {
                app.gravity_force(m, &frames, &self.chains)
            } else {
                0.0
            },
        })
    }

    /// The exercise force at `geometry` with the activations its gains call for.
    pub fn force_of(
        &self,
        exercise: &str,
        geometry: &Geometry,
    ) -> Result<(f64, Vec<MuscleInExercise>), ExerciseError> {
        let mut force = geometry.gravity;
        let mut muscles = Vec::with_capacity(self.model.muscles.len());
        for (i, muscle) in self.model.muscles.iter().enumerate() {
            let gain = geometry.gains[i];
            let activation = Activation::of(gain);
            let length = geometry.lengths[i];
            let state = Unit::of(muscle)
                .equilibrium(length, activation.level())
                .map_err(|source| ExerciseError::Equilibrium {
                    exercise: exercise.into(),
                    muscle: muscle.name.clone(),
                    source,
                })?;
            force += gain * state.force;
            muscles.push(MuscleInExercise {
                activation,
                gain,
                length,
                state,
            });
        }
        Ok((force, muscles))
    }

    /// The exercise force at posture `q` with the activations its gains call for.
    pub fn force_at(
        &self,
        exercise: &str,
        protocol: usize,
        q: &[f64],
    ) -> Result<(f64, Vec<MuscleInExercise>), ExerciseError> {
        let geometry = self
            .geometry_at(protocol, q)
            .map_err(|source| ExerciseError::Geometry {
                exercise: exercise.into(),
                source,
            })?;
        self.force_of(exercise, &geometry)
    }

    /// A first posture of the family: the family coordinate at its default value, else at the
    /// nearest of [`START_TRIES`] values across its range that has a posture; each try starts
    /// from the default pose.
    fn start(&self, posture: &Posture) -> Result<Vec<f64>, NoPosture> {
        let m = self.model;
        let fam = posture.family;
        let (lo, hi) = (m.coordinates[fam].min, m.coordinates[fam].max);
        let default = &self.solver.default_pose;
        let mut tries: Vec<f64> = (0..START_TRIES)
            .map(|k| lo + (hi - lo) * k as f64 / (START_TRIES - 1) as f64)
            .collect();
        tries.sort_by(|a, b| {
            (a - default[fam])
                .abs()
                .total_cmp(&(b - default[fam]).abs())
        });
        let first = default[fam].clamp(lo, hi);
        let attempt = |x: f64| {
            let mut q = default.clone();
            q[fam] = x;
            posture.solve(&mut q).map(|()| q)
        };
        // The default value's failure is the one reported: the others only widen the search.
        attempt(first).or_else(|reason| {
            tries
                .into_iter()
                .find_map(|x| attempt(x).ok())
                .ok_or_else(|| NoPosture::AtStart {
                    coordinate: m.coordinates[fam].name.clone(),
                    value: first,
                    reason: Box::new(reason),
                })
        })
    }

    /// The posture problem of `target`, with its family coordinate chosen afresh or, for a
    /// traced family, the one it was traced with.
    fn posture(
        &self,
        target: &Target,
        protocol: usize,
        family: Option<CoordinateIndex>,
    ) -> Result<Posture<'_>, ExerciseError> {
        let (m, pr) = (self.model, &self.model.protocols[protocol]);
        let angles = (target.elevation, target.protraction);
        Posture::with_family(m, &self.solver, &self.reference, pr, angles, family).map_err(
            |source| ExerciseError::Posture {
                exercise: target.exercise.clone(),
                source,
            },
        )
    }

    /// The traced posture family of `target`, with the thesis method's geometry at each of its
    /// points.
    pub fn family(&self, target: &Target) -> Result<Family, ExerciseError> {
        let mut family = self.traced(target)?;
        // A point where the held motions are degenerate gives no force: it stays out of the
        // search (None), as an infeasible posture would.
        family.geometry = family
            .trace
            .points
            .iter()
            .map(|p| self.geometry_at(family.protocol, &p.q).ok())
            .collect();
        Ok(family)
    }

    /// The traced posture family of `target` without the thesis method's geometry (every point
    /// `None`): the static method builds its own equilibria there.
    pub fn traced(&self, target: &Target) -> Result<Family, ExerciseError> {
        let m = self.model;
        let exercise = target.exercise.as_str();
        let protocol =
            m.protocol_index(&target.protocol)
                .ok_or_else(|| ExerciseError::NoProtocol {
                    exercise: exercise.into(),
                    protocol: target.protocol.clone(),
                })?;
        let posture = self.posture(target, protocol, None)?;
        let unreachable = |detail: NoPosture, nearest: Nearest| ExerciseError::Posture {
            exercise: exercise.into(),
            source: PostureError::Unreachable {
                elevation: target.elevation,
                protraction: target.protraction,
                detail,
                nearest,
            },
        };
        let start = self
            .start(&posture)
            .map_err(|d| unreachable(d, self.nearest_reachable(target, protocol)))?;
        // A start was found, so the targets are reached: nothing nearer to look for.
        let trace = posture
            .trace(start)
            .map_err(|d| unreachable(d, Nearest::Unknown))?;
        Ok(Family {
            target: target.clone(),
            protocol,
            coordinate: posture.family,
            local: vec![OnceLock::new(); trace.points.len()],
            geometry: vec![None; trace.points.len()],
            trace,
        })
    }

    /// The target angles nearest `target`'s that its protocol reaches, on the line from rest
    /// (0, 0) to them: bisection between a reached and an unreached fraction of the way.
    fn nearest_reachable(&self, target: &Target, protocol: usize) -> Nearest {
        let at = |t: f64| (t * target.elevation, t * target.protraction);
        let reached = |t: f64| {
            let (elevation, protraction) = at(t);
            let scaled = Target {
                elevation,
                protraction,
                ..target.clone()
            };
            self.posture(&scaled, protocol, None)
                .is_ok_and(|posture| self.start(&posture).is_ok())
        };
        if !reached(0.0) {
            return Nearest::NotEvenRest;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..NEAREST_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            if reached(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let (elevation, protraction) = at(lo);
        Nearest::Reached(elevation, protraction)
    }

    /// The posture of maximal force for `target`, and everything at it.
    pub fn simulate(&self, target: &Target) -> Result<ExerciseResult, ExerciseError> {
        self.maximum(&self.family(target)?)
    }
}

/// What a posture gives that does not depend on the muscle parameters: each muscle's gain and
/// musculotendon length, and gravity's share of the force.
#[derive(Clone, Debug)]
pub struct Geometry {
    pub gains: Vec<f64>,
    pub lengths: Vec<f64>,
    pub gravity: f64,
}

/// One exercise's traced posture family with the geometry at its points (`None` where the
/// held motions are degenerate). The family and the geometry depend on the model's geometry
/// and the target only, so a fit traces each family once and re-finds the maximum along it for
/// every parameter set.
#[derive(Clone, Debug)]
pub struct Family {
    pub target: Target,
    pub protocol: usize,
    /// The family coordinate the trace was started from (chosen once, reused by `maximum`).
    pub coordinate: CoordinateIndex,
    pub trace: Trace,
    pub geometry: Vec<Option<Geometry>>,
    /// Per traced point, the geometry between its neighbours as an interpolant: built the
    /// first time the point is a local maximum of the force, reused by every later search.
    pub local: Vec<OnceLock<Local>>,
}
