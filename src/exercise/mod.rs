//! One exercise end to end: the posture of maximal force along the family of postures that
//! meet the protocol and the target angles, the activations from the gains' signs, and the
//! exercise force (design §4.6).

pub mod gradient;
pub mod posture;

use crate::dynamics::{Apparatus, ApparatusError};
use crate::format::targets::Target;
use crate::kinematics::angles::measured;
use crate::kinematics::{Chains, ConstraintSolver, Frames};
use crate::model::Model;
use crate::muscle::{EquilibriumError, State, Unit};
use crate::path::MusclePaths;
use posture::{Posture, PostureError};

/// Gains smaller than this (N per N of muscle force) count as no effect: '-' in the thesis's
/// Table 2, activation 0.
pub const NEGLIGIBLE_GAIN: f64 = 0.01;
/// Samples of the posture family before refinement.
const FAMILY_SAMPLES: usize = 41;

/// A muscle's activation in an exercise.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Activation {
    On,
    Off,
    /// |gain| below [`NEGLIGIBLE_GAIN`]: reported '-', simulated at 0.
    Negligible,
}

impl Activation {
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
}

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
    #[error("exercise '{exercise}', muscle '{muscle}': {source}")]
    Equilibrium {
        exercise: String,
        muscle: String,
        source: EquilibriumError,
    },
    #[error("exercise '{exercise}': the model has no protocol '{protocol}'")]
    NoProtocol { exercise: String, protocol: String },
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

    /// The exercise force at posture `q` with the activations its gains call for.
    pub fn force_at(
        &self,
        exercise: &str,
        protocol: usize,
        q: &[f64],
    ) -> Result<(f64, Vec<MuscleInExercise>), ExerciseError> {
        let m = self.model;
        let mut frames = Frames::new(m);
        frames.update(m, q);
        let mut paths = MusclePaths::new(m);
        paths.update(m, &frames, true);
        let app = Apparatus::new(
            m,
            &self.solver,
            &frames,
            &self.chains,
            &m.protocols[protocol],
        )
        .map_err(|source| ExerciseError::Apparatus {
            exercise: exercise.into(),
            source,
        })?;
        let mut force = if self.gravity {
            app.gravity_force(m, &frames, &self.chains)
        } else {
            0.0
        };
        let mut muscles = Vec::with_capacity(m.muscles.len());
        for (i, muscle) in m.muscles.iter().enumerate() {
            let gain = app.gain(paths.moment_arms_of(i));
            let activation = if gain > NEGLIGIBLE_GAIN {
                Activation::On
            } else if gain < -NEGLIGIBLE_GAIN {
                Activation::Off
            } else {
                Activation::Negligible
            };
            let length = paths.lengths[i];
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

    /// The posture of maximal force for `target`, and everything at it.
    pub fn simulate(&self, target: &Target) -> Result<ExerciseResult, ExerciseError> {
        let m = self.model;
        let exercise = target.exercise.as_str();
        let protocol =
            m.protocol_index(&target.protocol)
                .ok_or_else(|| ExerciseError::NoProtocol {
                    exercise: exercise.into(),
                    protocol: target.protocol.clone(),
                })?;
        let posture = Posture::new(
            m,
            &self.solver,
            &self.reference,
            &m.protocols[protocol],
            target.elevation,
            target.protraction,
        )
        .map_err(|source| ExerciseError::Posture {
            exercise: exercise.into(),
            source,
        })?;
        let fam = posture.family;
        let (lo, hi) = (m.coordinates[fam].min, m.coordinates[fam].max);
        let grid: Vec<f64> = (0..FAMILY_SAMPLES)
            .map(|k| lo + (hi - lo) * k as f64 / (FAMILY_SAMPLES - 1) as f64)
            .collect();
        // Continue from the grid point nearest the default outward in both directions.
        let start = (0..FAMILY_SAMPLES)
            .min_by(|&a, &b| {
                (grid[a] - self.solver.default_pose[fam])
                    .abs()
                    .total_cmp(&(grid[b] - self.solver.default_pose[fam]).abs())
            })
            .unwrap_or(0);
        let mut solved: Vec<Option<(Vec<f64>, f64)>> = vec![None; FAMILY_SAMPLES];
        let mut reasons: Vec<String> = Vec::new();
        let mut attempt = |k: usize,
                           seed: &[f64],
                           solved: &mut Vec<Option<(Vec<f64>, f64)>>|
         -> Option<Vec<f64>> {
            let mut q = seed.to_vec();
            q[fam] = grid[k];
            match posture.solve(&mut q) {
                Ok(()) => {
                    let force = self.force_at(exercise, protocol, &q).ok()?.0;
                    solved[k] = Some((q.clone(), force));
                    Some(q)
                }
                Err(reason) => {
                    reasons.push(format!(
                        "{} = {:.3}: {reason}",
                        m.coordinates[fam].name, grid[k]
                    ));
                    None
                }
            }
        };
        let default = self.solver.default_pose.clone();
        let mut seed = default.clone();
        for k in start..FAMILY_SAMPLES {
            if let Some(q) = attempt(k, &seed, &mut solved) {
                seed = q;
            }
        }
        seed = solved[start]
            .as_ref()
            .map_or(default.clone(), |(q, _)| q.clone());
        for k in (0..start).rev() {
            if let Some(q) = attempt(k, &seed, &mut solved) {
                seed = q;
            }
        }
        // Every local maximum of the samples (an infeasible neighbour counts as lower) is
        // refined, and the best refined one taken: refining only the best sample made the
        // maximal force jump when two peaks' samples swapped order (docs/fit.md).
        let force_of = |k: usize| solved[k].as_ref().map(|r| r.1);
        let candidates: Vec<usize> = (0..FAMILY_SAMPLES)
            .filter(|&k| {
                let Some(f) = force_of(k) else { return false };
                let lower = |j: Option<usize>| {
                    j.filter(|&j| j < FAMILY_SAMPLES)
                        .and_then(force_of)
                        .is_none_or(|g| g <= f)
                };
                lower(k.checked_sub(1)) && lower(Some(k + 1))
            })
            .collect();
        if candidates.is_empty() {
            return Err(ExerciseError::Posture {
                exercise: exercise.into(),
                source: PostureError::Unreachable {
                    elevation: target.elevation,
                    protraction: target.protraction,
                    detail: reasons.first().cloned().unwrap_or_default(),
                },
            });
        }
        let refine = |best: usize| -> (Vec<f64>, f64, Option<String>) {
            // Refine between the neighbours (golden section), keeping to feasible postures; where a
            // neighbour is infeasible, the family's end between it and the best sample bounds the
            // search instead (found by bisection), since the optimum often sits there.
            let (mut q_best, mut f_best) = solved[best].clone().unwrap();
            let eval = |x: f64, seed: &[f64]| -> Option<(Vec<f64>, f64)> {
                let mut q = seed.to_vec();
                q[fam] = x;
                posture.solve(&mut q).ok()?;
                Some((q.clone(), self.force_at(exercise, protocol, &q).ok()?.0))
            };
            let end_toward = |outside: f64| -> f64 {
                let (mut inside, mut outside) = (grid[best], outside);
                for _ in 0..30 {
                    let mid = 0.5 * (inside + outside);
                    if eval(mid, &solved[best].as_ref().unwrap().0).is_some() {
                        inside = mid
                    } else {
                        outside = mid
                    }
                }
                inside
            };
            let neighbour = |k: Option<usize>| k.and_then(|k| solved.get(k).cloned().flatten());
            let left = neighbour(best.checked_sub(1));
            let right = neighbour(Some(best + 1));
            let mut a = match (&left, best.checked_sub(1)) {
                (Some((q, _)), _) => q[fam],
                (None, Some(k)) => end_toward(grid[k]),
                (None, None) => grid[best],
            };
            let mut b = match (&right, grid.get(best + 1)) {
                (Some((q, _)), _) => q[fam],
                (None, Some(&x)) => end_toward(x),
                (None, None) => grid[best],
            };
            for x in [a, b] {
                if let Some(r) = eval(x, &q_best)
                    && r.1 > f_best
                {
                    (q_best, f_best) = r;
                }
            }
            // Golden section: one new evaluation per step.
            let ratio = 0.5 * (5f64.sqrt() - 1.0);
            let score = |r: &Option<(Vec<f64>, f64)>| r.as_ref().map_or(f64::NEG_INFINITY, |r| r.1);
            let mut x1 = b - ratio * (b - a);
            let mut x2 = a + ratio * (b - a);
            let mut r1 = eval(x1, &q_best);
            let mut r2 = eval(x2, &q_best);
            while b - a > 1e-6 {
                for r in [&r1, &r2].into_iter().flatten() {
                    if r.1 > f_best {
                        (q_best, f_best) = r.clone();
                    }
                }
                if score(&r1) >= score(&r2) {
                    b = x2;
                    x2 = x1;
                    r2 = r1;
                    x1 = b - ratio * (b - a);
                    r1 = eval(x1, &q_best);
                } else {
                    a = x1;
                    x1 = x2;
                    r1 = r2;
                    x2 = a + ratio * (b - a);
                    r2 = eval(x2, &q_best);
                }
            }
            for r in [r1, r2].into_iter().flatten() {
                if r.1 > f_best {
                    (q_best, f_best) = r;
                }
            }
            // At a limit: the family's own range ends there, or the family ends (a coordinate
            // reaches its range, or no posture exists) within 1e-6 rad of the optimum.
            let ends = |x: f64| (x - q_best[fam]).abs() < 1e-6;
            let at_limit = if (q_best[fam] - lo).abs() < 1e-9 || (q_best[fam] - hi).abs() < 1e-9 {
                Some(format!(
                    "{} at the end of its range",
                    m.coordinates[fam].name
                ))
            } else if (left.is_none() && ends(a)) || (right.is_none() && ends(b)) {
                let mut q = q_best.clone();
                q[fam] += if left.is_none() && ends(a) {
                    -1e-5
                } else {
                    1e-5
                };
                Some(match posture.solve(&mut q) {
                    Err(reason) => format!(
                        "the posture family ends here ({} = {:.4}): {reason}",
                        m.coordinates[fam].name, q_best[fam]
                    ),
                    Ok(()) => format!(
                        "the posture family ends near {} = {:.4}",
                        m.coordinates[fam].name, q_best[fam]
                    ),
                })
            } else {
                None
            };
            (q_best, f_best, at_limit)
        };
        let mut refined: Option<(Vec<f64>, f64, Option<String>)> = None;
        for &k in &candidates {
            let r = refine(k);
            if refined.as_ref().is_none_or(|b| r.1 > b.1) {
                refined = Some(r);
            }
        }
        let (q_best, _, at_limit) = refined.expect("at least one candidate");
        let (force, muscles) = self.force_at(exercise, protocol, &q_best)?;
        let mut frames = Frames::new(m);
        frames.update(m, &q_best);
        let pr = &m.protocols[protocol];
        Ok(ExerciseResult {
            exercise: exercise.into(),
            protocol: pr.name.clone(),
            target: target.clone(),
            force,
            elevation: measured(m, &frames, &self.reference, &pr.elevation),
            protraction: measured(m, &frames, &self.reference, &pr.protraction),
            coordinates: q_best,
            muscles,
            family: m.coordinates[fam].name.clone(),
            at_limit,
        })
    }
}
