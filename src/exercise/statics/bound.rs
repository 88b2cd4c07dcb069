//! An upper bound on the largest force at a posture from multipliers of its equilibrium rows,
//! and the scan of a family that solves the programme only where that bound can beat the best
//! force found (docs/method.md §8.4).
//!
//! Weak duality: for any multipliers y of the rows Σ_m F_m r_m + Σ_c n_c r_c + F r_F = −g, every
//! force set in equilibrium has F = y·(−g) + Σ_m (−y·r_m) F_m + Σ_c (−y·r_c) n_c + (1 − y·r_F) F.
//! Where y·r_F ≥ 1 and y·r_c ≥ 0 (y is dual feasible: the last two sums cannot add), F* ≤
//! y·(−g) + Σ_m max over [P_m, A_m] of (−y·r_m) F_m, with equality for the programme's optimal
//! multipliers. The columns depend on the posture alone, so multipliers that were optimal at a
//! point with other muscle parameters stay dual feasible there, and their bound stays close.
//! The same duality proves a posture infeasible (`proves_infeasible`), and a closed-form
//! ceiling on each full force bounds the bound itself without any equilibrium
//! (`ceiling_bound`), so most bounds and most infeasible programmes are never solved.

use super::equilibrium::Equilibrium;
use super::programme::{self, Bounds, Largest, ProgrammeError};
use super::{StaticError, StaticPosture};
use crate::model::Model;
use crate::muscle::Unit;

/// How far short of a contact's dual feasibility (−y·r_c, N per N) a multiplier set may fall and
/// still bound: the simplex's multipliers meet it to its optimality tolerance (1e-11), and
/// borrowed ones are refused beyond this; a contact force of 10⁴ N then moves the bound by at
/// most 10⁻⁵ N, well inside PRUNE_MARGIN.
const CONTACT_SLACK: f64 = 1e-9;
/// A point is skipped only when its bound is below the best force by this share (and 1 µN).
const PRUNE_MARGIN: f64 = 1e-6;
/// Without multipliers, every SEED_STRIDE-th point is solved first to lend them.
const SEED_STRIDE: usize = 6;

/// The bound on F* at `eq` with force ranges `bounds` from multipliers `y` (one per free row);
/// `None` where `y` is not dual feasible at `eq`.
pub fn upper_bound(eq: &Equilibrium, bounds: &Bounds, y: &[f64]) -> Option<f64> {
    bound_with(eq, y, |i, cost| {
        Some((cost * bounds.passive[i]).max(cost * bounds.active[i]))
    })
}

/// The bound from `y` where `term(i, cost)` gives muscle i's largest cost·F_i over its range;
/// `None` where `y` is not dual feasible or a term is `None`.
fn bound_with(
    eq: &Equilibrium,
    y: &[f64],
    mut term: impl FnMut(usize, f64) -> Option<f64>,
) -> Option<f64> {
    let c = &eq.columns;
    let along =
        |column: &[f64]| -> f64 { eq.free.iter().zip(y).map(|(&q, y)| y * column[q]).sum() };
    // A positive multiple of y bounds as well; scaled so that F's reduced cost is 0 at most.
    let apparatus = along(&c.apparatus);
    if apparatus <= 0.0 {
        return None;
    }
    let scale = 1.0 / apparatus.min(1.0);
    if c.contacts.iter().any(|r| -scale * along(r) > CONTACT_SLACK) {
        return None;
    }
    let mut bound = -scale * along(&c.gravity);
    for (i, r) in c.muscles.iter().enumerate() {
        bound += term(i, -scale * along(r))?;
    }
    Some(bound)
}

/// Each point's muscle forces at activation 0 and 1 under one parameter set, each solved at most
/// once: the lazy bound solves one end, the programme's ranges then reuse it.
struct Forces<'m> {
    model: &'m Model,
    solved: Vec<Vec<[Option<f64>; 2]>>,
}

impl<'m> Forces<'m> {
    fn new(model: &'m Model, points: usize) -> Forces<'m> {
        Forces {
            model,
            solved: vec![Vec::new(); points],
        }
    }

    /// Muscle `i`'s force at activation `a` (0 or 1) at point `k`, whose equilibrium is `eq`.
    fn at(&mut self, k: usize, eq: &Equilibrium, i: usize, a: f64) -> Result<f64, StaticError> {
        let point = &mut self.solved[k];
        if point.is_empty() {
            point.resize(self.model.muscles.len(), [None; 2]);
        }
        let end = &mut point[i][usize::from(a > 0.0)];
        if let Some(f) = *end {
            return Ok(f);
        }
        let f = Bounds::force_at(self.model, eq, i, a)?;
        *end = Some(f);
        Ok(f)
    }

    /// Point `k`'s force ranges, as `Bounds::at`.
    fn bounds(&mut self, k: usize, eq: &Equilibrium) -> Result<Bounds, StaticError> {
        let model = self.model;
        Bounds::from_forces(model, |i, a| self.at(k, eq, i, a))
    }
}

/// The bound from `y` at point `k` (equilibrium `eq`), solving only the end of each muscle's
/// range that the bound takes (the full force where its cost is positive, the passive where
/// negative): half the fibre–tendon equilibria of `Bounds::at`, or fewer. The full force is
/// taken as solved, not floored at the passive as `Bounds::at` does (they differ by rounding,
/// well inside PRUNE_MARGIN). `None` where `y` is not dual feasible or an equilibrium fails.
fn lazy_bound(forces: &mut Forces, k: usize, eq: &Equilibrium, y: &[f64]) -> Option<f64> {
    bound_with(eq, y, |i, cost| {
        if cost == 0.0 {
            return Some(0.0);
        }
        let activation = if cost > 0.0 { 1.0 } else { 0.0 };
        let force = forces.at(k, eq, i, activation).ok()?;
        force.is_finite().then_some(cost * force)
    })
}

/// How far above zero a proof's bound on the rows' least residual must be, as a share of
/// the rows' scale, to count as proof: 10⁴ times the simplex's feasibility tolerance (10⁻¹⁰ of
/// that scale, `simplex.rs`), so phase 1 would end infeasible there as well.
const CERTAIN: f64 = 1e-6;
/// What a proof's y·r may exceed zero by for a column over [0, ∞) (per unit of the column's
/// largest entry): rounding of a product that is zero in exact arithmetic (up to 6e-17 in a manual run).
const ROUNDING: f64 = 1e-12;

/// Whether multipliers `y` (`simplex::Outcome::Infeasible`, |y_q| ≤ 1) prove that no forces within
/// `bounds` hold the girdle at `eq`: y·(−g) − Σ_m max over [P_m, A_m] of (y·r_m)·F_m bounds the
/// rows' least residual from below (weak duality), and the contacts and F, which range over
/// [0, ∞), must not be able to lower it (y·r ≤ 0). The columns depend on the posture alone, so a
/// proof from earlier parameters needs only the new ranges.
fn proves_infeasible(eq: &Equilibrium, bounds: &Bounds, y: &[f64]) -> bool {
    let c = &eq.columns;
    let along =
        |column: &[f64]| -> f64 { eq.free.iter().zip(y).map(|(&q, y)| y * column[q]).sum() };
    // (To rounding: y·r is exactly zero for a column phase 1 left basic.)
    if c.contacts
        .iter()
        .chain(std::iter::once(&c.apparatus))
        .any(|r| along(r) > ROUNDING * r.iter().fold(1.0f64, |s, v| s.max(v.abs())))
    {
        return false;
    }
    let b: Vec<f64> = eq.free.iter().map(|&q| -c.gravity[q]).collect();
    let mut residual = b.clone();
    let mut scale = 1.0f64;
    let mut least: f64 = b.iter().zip(y).map(|(b, y)| b * y).sum();
    for (i, r) in c.muscles.iter().enumerate() {
        let cost = along(r);
        least -= (cost * bounds.passive[i]).max(cost * bounds.active[i]);
        for (row, &q) in eq.free.iter().enumerate() {
            residual[row] -= r[q] * bounds.passive[i];
            scale = scale.max((r[q] * bounds.active[i]).abs());
        }
    }
    let scale = b.iter().chain(&residual).fold(scale, |s, v| s.max(v.abs()));
    least > CERTAIN * scale
}

/// An upper bound on `lazy_bound`'s value from `y` at `eq` (`units` the model's muscles) without
/// solving any equilibrium: each full force at its ceiling (`Unit::full_force_ceiling`), each
/// passive force at zero (a lower bound, which a negative cost takes as its most), widened by
/// 1e-9 for rounding. `None` where `y` is not dual feasible.
fn ceiling_bound(units: &[Unit], eq: &Equilibrium, y: &[f64]) -> Option<f64> {
    let bound = bound_with(eq, y, |i, cost| {
        if cost <= 0.0 {
            return Some(0.0);
        }
        let ceiling = units[i].full_force_ceiling(eq.lengths[i]);
        ceiling.is_finite().then_some(cost * ceiling)
    })?;
    Some(bound + 1e-9 * (bound.abs() + 1.0))
}

/// A family's best point: its index, force ranges and largest force.
#[derive(Clone, Debug)]
pub struct Best {
    pub point: usize,
    pub bounds: Bounds,
    pub largest: Largest,
}

impl Best {
    /// The best point's programme, at its posture `q` with its equilibrium.
    pub fn posture(self, q: &[f64], equilibrium: &Equilibrium) -> StaticPosture {
        StaticPosture {
            q: q.to_vec(),
            equilibrium: equilibrium.clone(),
            bounds: self.bounds,
            largest: self.largest,
        }
    }
}

/// The scan of a family's points.
#[derive(Debug)]
pub struct Scan {
    /// The point with the largest F* (the lowest index among equal ones).
    pub best: Option<Best>,
    /// Where no point has a programme: the lowest-index point's reason.
    pub first_error: Option<StaticError>,
    /// Programmes solved (the tests' accounting).
    pub solved: usize,
    /// Points bounded, and of those the bounds solved rather than ruled out by their ceiling
    /// (the tests' accounting).
    pub bounded: usize,
    pub exact_bounds: usize,
}

/// The point of `points` (`None` where a posture has no equilibrium) with the largest F* under
/// `model`'s parameters, the same as solving every point's programme: a point is skipped only
/// where a bound from multipliers (its own in `hints`, else its nearest point's) is below the
/// best force found. Points are solved in the order of their bounds; each solved point's
/// multipliers are kept in `hints` for the next scan. A point found infeasible keeps the
/// multipliers that prove it in `infeasible`; while they still prove it under new parameters
/// its programme is not solved again (phase 1 would end infeasible there too).
pub fn scan(
    model: &Model,
    points: &[Option<&Equilibrium>],
    hints: &mut [Option<Largest>],
    infeasible: &mut [Option<Vec<f64>>],
) -> Scan {
    let mut errors: Vec<(usize, StaticError)> = Vec::new();
    let mut forces = Forces::new(model, points.len());
    // Each point's force ranges, solved with its programme (`None` until then).
    let mut ranges: Vec<Option<Option<Bounds>>> = vec![None; points.len()];
    let mut best: Option<Best> = None;
    let mut solved = 0;
    let mut solve = |k: usize,
                     warm: Option<usize>,
                     forces: &mut Forces,
                     best: &mut Option<Best>,
                     hints: &mut [Option<Largest>]| {
        let Some(eq) = points[k] else {
            return;
        };
        let range = ranges[k].get_or_insert_with(|| match forces.bounds(k, eq) {
            Ok(b) => Some(b),
            Err(e) => {
                errors.push((k, e));
                None
            }
        });
        let Some(bounds) = range.as_ref() else {
            return;
        };
        if infeasible[k]
            .as_ref()
            .is_some_and(|y| proves_infeasible(eq, bounds, y))
        {
            errors.push((k, StaticError::Programme(ProgrammeError::Infeasible)));
            return;
        }
        solved += 1;
        let basis = warm.and_then(|j| hints[j].as_ref()?.basis.clone());
        let outcome = programme::largest_or_proof(eq, bounds, basis.as_ref());
        let outcome = outcome.map_err(|(e, proof)| {
            infeasible[k] = proof;
            e
        });
        if outcome.is_ok() {
            infeasible[k] = None;
        }
        match outcome {
            Ok(largest) => {
                hints[k] = Some(largest.clone());
                let better = best.as_ref().is_none_or(|b| {
                    largest.force > b.largest.force
                        || (largest.force == b.largest.force && k < b.point)
                });
                if better {
                    *best = Some(Best {
                        point: k,
                        bounds: bounds.clone(),
                        largest,
                    });
                }
            }
            Err(e) => errors.push((k, StaticError::Programme(e))),
        }
    };
    let mut done = vec![false; points.len()];
    if hints.iter().all(Option::is_none) {
        let mut previous = None;
        for k in (0..points.len()).step_by(SEED_STRIDE) {
            solve(k, previous, &mut forces, &mut best, hints);
            done[k] = true;
            previous = hints[k].is_some().then_some(k).or(previous);
        }
    }
    // Each remaining point's bound, from its own multipliers or its nearest point's.
    let lent: Vec<Option<usize>> = (0..points.len())
        .map(|k| {
            (0..points.len())
                .filter(|&j| hints[j].is_some())
                .min_by_key(|&j| (j.abs_diff(k), j))
        })
        .collect();
    // The multipliers each bound is taken from, as they were before this scan's solves.
    let lent_y: Vec<Option<Vec<f64>>> = lent
        .iter()
        .map(|j| Some(hints[(*j)?].as_ref()?.multipliers.clone()))
        .collect();
    let mut exact_bounds = 0;
    let mut exact = |forces: &mut Forces, k: usize, eq: &Equilibrium| {
        exact_bounds += 1;
        lent_y[k]
            .as_ref()
            .and_then(|y| lazy_bound(forces, k, eq, y))
            .unwrap_or(f64::INFINITY)
    };
    // The points in the order of their bounds (descending, then by index), as if every bound
    // were solved; a bound is solved only once no unsolved point can come before it, each
    // point's ceiling (`ceiling_bound`) being above its bound.
    let units: Vec<Unit> = model.muscles.iter().map(Unit::of).collect();
    let mut pending: Vec<(f64, usize)> = (0..points.len())
        .filter(|&k| !done[k])
        .filter_map(|k| {
            let eq = points[k]?;
            let ceiling = lent_y[k]
                .as_ref()
                .and_then(|y| ceiling_bound(&units, eq, y))
                .unwrap_or(f64::INFINITY);
            Some((ceiling, k))
        })
        .collect();
    pending.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let bounded = pending.len();
    let mut pending = pending.into_iter().peekable();
    let mut known: Vec<(f64, usize)> = Vec::new();
    loop {
        while let Some(&(ceiling, k)) = pending.peek() {
            let top = known.iter().map(|b| b.0).fold(f64::NEG_INFINITY, f64::max);
            if !known.is_empty() && ceiling < top {
                break;
            }
            pending.next();
            let Some(eq) = points[k] else { continue };
            let bound = exact(&mut forces, k, eq);
            known.push((bound, k));
            if bound == f64::INFINITY && ceiling < f64::INFINITY {
                // An equilibrium failed where the ceiling needed none: solve every bound.
                known.extend(
                    pending
                        .by_ref()
                        .filter_map(|(_, j)| Some((exact(&mut forces, j, points[j]?), j))),
                );
                break;
            }
        }
        // The largest known bound, the lowest index among equal ones.
        let Some(at) = (0..known.len()).min_by(|&a, &b| {
            let (x, y) = (known[a], known[b]);
            y.0.total_cmp(&x.0).then(x.1.cmp(&y.1))
        }) else {
            break;
        };
        let (bound, k) = known.swap_remove(at);
        if let Some(b) = &best {
            let f = b.largest.force;
            if bound < f - PRUNE_MARGIN * f.abs() - 1e-6 {
                break;
            }
        }
        solve(k, lent[k], &mut forces, &mut best, hints);
    }
    errors.sort_by_key(|e| e.0);
    Scan {
        first_error: if best.is_none() {
            errors.into_iter().next().map(|e| e.1)
        } else {
            None
        },
        best,
        solved,
        bounded,
        exact_bounds,
    }
}
