//! How the static method's results at a held posture move with every muscle's Lom and Lst
//! (docs/method.md §8.5): the largest force by the programme's envelope, the least-effort
//! pattern by differentiating its optimality conditions.
//!
//! Parameters are numbered 2k (muscle k's Lom) and 2k + 1 (its Lst). Each one moves only its own
//! muscle's force range [P_k, A_k]; the equilibrium's columns (moment arms, contact and apparatus
//! directions) depend on the posture alone.
//!
//! - **Largest force.** By the envelope theorem dF*/dp = μ_k^A·∂A_k/∂p + μ_k^P·∂P_k/∂p, μ the
//!   multipliers of muscle k's force bounds (`Largest::per_active`, `per_passive`; zero unless
//!   the bound holds). Where the optimal vertex is degenerate (fewer forces strictly inside
//!   their ranges than equilibrium rows) the multipliers are not unique and F* has a kink in the
//!   parameters: its one-sided derivatives differ. The simplex's multipliers are then one
//!   vertex of the optimal dual face, a subgradient: the value lies between the one-sided
//!   derivatives (F* is concave in the bounds).
//! - **Least-effort pattern.** With the forces on their bounds and F = F* held, the
//!   free muscles' shares u_B (F_m = P_m + (A_m − P_m)·u_m), the free contacts' forces and the
//!   rows' multipliers ν meet 2u_m = (A_m − P_m)·r_mᵀν, j_cᵀν = 0 and the equilibrium rows.
//!   Differentiating them, the active set held, gives du_B/dp and so dF_m/dp.

use super::equilibrium::Equilibrium;
use super::programme::{self, Bounds, Largest, Pattern};
use crate::model::{Model, Strength};
use crate::muscle::{FibreAtForce, ForceDerivatives, Unit};
use nalgebra::{DMatrix, DVector};

/// Singular values below this share of the largest count as zero in the multipliers' solves.
const RANK: f64 = 1e-12;

/// How one muscle's passive and full forces at the posture move with its own Lom and Lst.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundDerivatives {
    pub passive: ForceDerivatives,
    pub active: ForceDerivatives,
}

/// dFom/dLom of a muscle: −Fom/Lom where Fom comes from a volume, 0 where it is given.
pub fn strength_per_optimal_fiber_length(model: &Model, muscle: usize) -> f64 {
    let m = &model.muscles[muscle];
    match m.strength {
        Strength::Volume(_) => -m.max_isometric_force() / m.optimal_fiber_length.value,
        Strength::MaxIsometricForce(_) => 0.0,
    }
}

/// Each muscle's bound derivatives at the lengths of `eq`.
pub fn bound_derivatives(model: &Model, eq: &Equilibrium) -> Vec<BoundDerivatives> {
    model
        .muscles
        .iter()
        .enumerate()
        .zip(&eq.lengths)
        .map(|((i, muscle), &length)| {
            let unit = Unit::of(muscle);
            let dfom = strength_per_optimal_fiber_length(model, i);
            let at = |a: f64| {
                unit.equilibrium(length, a).map_or(
                    ForceDerivatives {
                        optimal_fiber_length: 0.0,
                        tendon_slack_length: 0.0,
                        fiber_per_optimal_fiber_length: 0.0,
                        fiber_per_tendon_slack_length: 0.0,
                    },
                    |s| unit.force_derivatives(length, a, &s, dfom),
                )
            };
            BoundDerivatives {
                passive: at(0.0),
                active: at(1.0),
            }
        })
        .collect()
}

/// ∂(bound)/∂(parameter `kind`: 0 Lom, 1 Lst).
fn of(d: &ForceDerivatives, kind: usize) -> f64 {
    if kind == 0 {
        d.optimal_fiber_length
    } else {
        d.tendon_slack_length
    }
}

/// The minimum-norm solution of `a`·x = `b`.
fn least_norm(a: DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    if a.is_empty() {
        // No unknowns (nothing free): nalgebra's SVD refuses an empty matrix.
        return DMatrix::zeros(a.ncols(), b.ncols());
    }
    let svd = a.svd(true, true);
    let tol = RANK * svd.singular_values.max();
    svd.solve(b, tol)
        .unwrap_or_else(|_| DMatrix::zeros(b.nrows(), b.ncols()))
}

/// The free muscles (strictly inside their range by `share`) and contacts (pushing) of a
/// solution.
fn free_set(bounds: &Bounds, muscles: &[f64], contacts: &[f64], share: f64) -> Vec<usize> {
    let m = muscles.len();
    let scale = muscles.iter().fold(1.0_f64, |s, f| s.max(f.abs()));
    (0..m)
        .filter(|&i| {
            let s = programme::span(bounds, i);
            muscles[i] > bounds.passive[i] + share * s && muscles[i] < bounds.active[i] - share * s
        })
        .chain(
            (0..contacts.len())
                .filter(|&j| contacts[j] > share * scale)
                .map(|j| m + j),
        )
        .collect()
}

/// The column of variable `v` (muscle, contact, then F) on the equilibrium's free rows.
fn column(eq: &Equilibrium, v: usize) -> DVector<f64> {
    let c = &eq.columns;
    let (m, k) = (c.muscles.len(), c.contacts.len());
    let g = if v < m {
        &c.muscles[v]
    } else if v < m + k {
        &c.contacts[v - m]
    } else {
        &c.apparatus
    };
    DVector::from_iterator(eq.free.len(), eq.free.iter().map(|&q| g[q]))
}

/// dF*/dp for every parameter (2k Lom, 2k + 1 Lst of muscle k), N/m: Σ over muscle k's bounds
/// of the bound's multiplier times the bound's derivative.
pub fn largest_derivatives(largest: &Largest, derivatives: &[BoundDerivatives]) -> Vec<f64> {
    let mut out = vec![0.0; 2 * derivatives.len()];
    for (i, d) in derivatives.iter().enumerate() {
        for kind in 0..2 {
            out[2 * i + kind] = largest.per_active[i] * of(&d.active, kind)
                + largest.per_passive[i] * of(&d.passive, kind);
        }
    }
    out
}

/// dF_m/dp of the least-effort pattern: row m, column p (2k Lom, 2k + 1 Lst of muscle k).
/// `largest` is F* and `dlargest` dF*/dp.
pub fn pattern_derivatives(
    eq: &Equilibrium,
    bounds: &Bounds,
    pattern: &Pattern,
    derivatives: &[BoundDerivatives],
    largest: &Largest,
    dlargest: &[f64],
) -> DMatrix<f64> {
    let largest = largest.force;
    let m = bounds.passive.len();
    let n = 2 * m;
    // The polish holds a force within 1e-7 of its range on the bound exactly.
    let free = free_set(
        bounds,
        &pattern.muscle_forces,
        &pattern.contact_forces,
        1e-7,
    );
    let (nb, e) = (free.len(), eq.free.len());
    let range = |i: usize| programme::range(bounds, i);
    let share = |i: usize| {
        let r = range(i);
        if r > 0.0 {
            (pattern.muscle_forces[i] - bounds.passive[i]) / r
        } else {
            0.0
        }
    };
    let dbound = |i: usize, p: usize, active: bool| {
        if p / 2 != i {
            return 0.0;
        }
        let d = &derivatives[i];
        of(if active { &d.active } else { &d.passive }, p % 2)
    };
    let drange = |i: usize, p: usize| dbound(i, p, true) - dbound(i, p, false);
    // Each free variable's column on the rows, in the variables the QP solves for (a muscle's
    // share of its range, a contact's force).
    let columns: Vec<DVector<f64>> = free
        .iter()
        .map(|&v| {
            if v < m {
                range(v) * column(eq, v)
            } else {
                column(eq, v)
            }
        })
        .collect();
    // The rows' multipliers ν: 2u_m = (range_m·r_m)ᵀν for the free muscles, j_cᵀν = 0 for the
    // free contacts.
    let g = DMatrix::from_fn(nb, e, |row, q| columns[row][q]);
    let stationary = DMatrix::from_fn(nb, 1, |row, _| {
        if free[row] < m {
            2.0 * share(free[row])
        } else {
            0.0
        }
    });
    let nu = least_norm(g.clone(), &stationary);
    // Differentiated, the active set held: [H −G; Gᵀ 0]·(dx_B, dν) = (dG·ν, db).
    let mut kkt = DMatrix::zeros(nb + e, nb + e);
    let mut rhs = DMatrix::zeros(nb + e, n);
    for row in 0..nb {
        for q in 0..e {
            kkt[(row, nb + q)] = -g[(row, q)];
            kkt[(nb + q, row)] = g[(row, q)];
        }
        let v = free[row];
        if v < m {
            kkt[(row, row)] = 2.0;
            let along = column(eq, v).dot(&nu.column(0));
            for p in [2 * v, 2 * v + 1] {
                rhs[(row, p)] = drange(v, p) * along;
            }
        }
    }
    // The rows' right-hand side moves with F (through F*), with each free muscle's passive
    // force and range, and with the bound each held muscle sits on.
    let apparatus = column(eq, m + pattern.contact_forces.len());
    // The pattern holds this share of F* (1 − FORCE_SHARE, or a wider share's).
    let held_share = if largest > 0.0 {
        pattern.force / largest
    } else {
        1.0
    };
    let held: Vec<(usize, bool)> = (0..m)
        .filter(|i| !free.contains(i))
        .map(|i| {
            let mid = 0.5 * (bounds.passive[i] + bounds.active[i]);
            (i, pattern.muscle_forces[i] > mid)
        })
        .collect();
    for p in 0..n {
        let mut db = -held_share * dlargest[p] * &apparatus;
        let i = p / 2;
        if let Some(&(_, active)) = held.iter().find(|(h, _)| *h == i) {
            db -= dbound(i, p, active) * column(eq, i);
        } else if free.contains(&i) {
            db -= (dbound(i, p, false) + drange(i, p) * share(i)) * column(eq, i);
        }
        for q in 0..e {
            rhs[(nb + q, p)] = db[q];
        }
    }
    let dz = least_norm(kkt, &rhs);
    let mut out = DMatrix::zeros(m, n);
    for (row, &v) in free.iter().enumerate() {
        if v < m {
            for p in 0..n {
                out[(v, p)] = range(v) * dz[(row, p)];
            }
            for p in [2 * v, 2 * v + 1] {
                out[(v, p)] += dbound(v, p, false) + drange(v, p) * share(v);
            }
        }
    }
    for &(i, active) in &held {
        for p in [2 * i, 2 * i + 1] {
            out[(i, p)] = dbound(i, p, active);
        }
    }
    out
}

/// Each muscle's normalised fibre length at the pattern's force, with its partial derivatives.
pub fn fibres(model: &Model, eq: &Equilibrium, pattern: &Pattern) -> Vec<FibreAtForce> {
    model
        .muscles
        .iter()
        .enumerate()
        .map(|(i, muscle)| {
            Unit::of(muscle).fibre_at_force(
                eq.lengths[i],
                pattern.muscle_forces[i],
                strength_per_optimal_fiber_length(model, i),
            )
        })
        .collect()
}
