//! The least-effort pattern exactly, by the dual of its programme (docs/method.md §8): on the
//! largest-force programme's optimal face (F = F*, the forces its multipliers hold on a bound held
//! there), minimise Σ u_m² over the other muscles' shares u_m ∈ [0, 1] and contact forces n_c ≥ 0
//! subject to the equilibrium rows M u + N n = b'. Its dual is
//!
//!   maximise g(λ) = λᵀb' + Σ_m φ((Mᵀλ)_m) subject to Nᵀλ ≤ 0,
//!
//! φ(s) = min over u ∈ [0, 1] of u² − s·u, whose minimiser is u = clamp(s/2, 0, 1): a concave,
//! piecewise quadratic function of a few multipliers (one per free coordinate), and the
//! contacts' forces are the multipliers of its constraints. For each set C of pushing contacts
//! (fewest first) Newton's method on g with Nᵀ_C λ = 0 held, each step's length found exactly
//! along the piecewise-linear slope, ends once the free muscles stop changing; the first set whose
//! contact forces are ≥ 0 and whose other contacts' constraints hold is the optimum (the programme
//! is convex, so any point meeting its optimality conditions is). The shares on a bound are exactly
//! 0 or 1, which an interior point reaches only to its tolerance.

use super::equilibrium::Equilibrium;
use super::programme::{Bounds, FORCE_SHARE, Largest, Pattern, range};
use nalgebra::{DMatrix, DVector};

/// Newton steps per contact set before it is given up.
const MAX_STEPS: usize = 100;
/// The rows' residual, relative to their scale, at which a set's solution is taken as exact.
const RESIDUAL: f64 = 1e-12;
/// How far (relative) a contact force may be negative, or a contact's constraint positive, in a
/// set taken as optimal: rounding.
const SIGN: f64 = 1e-10;
/// A contact's rate of F* per newton of its force (N/N) below minus this holds it at zero: the
/// simplex's multipliers meet optimality to 1e-11.
const REDUCED_COST: f64 = 1e-9;
/// Singular values of the unknowns' columns below this share of the largest span nothing.
const SPAN: f64 = 1e-12;
/// The rows' part off the unknowns' span, relative to the rows' scale, that is rounding (beyond,
/// the face is taken as not found).
const OFF_SPAN: f64 = 1e-8;
/// Sets are enumerated up to this many contacts (2^K sets); beyond, the caller's solver is used.
const MAX_CONTACTS: usize = 8;

/// The least-effort pattern on the optimal face, with what certifies it.
#[derive(Clone, Debug)]
pub struct Exact {
    pub pattern: Pattern,
    /// The rows' multipliers λ (per free coordinate): each free muscle's share is
    /// clamp((A_m − P_m)·r_m·λ/2, 0, 1), each open contact's r_c·λ is ≤ 0 (0 where it pushes).
    pub multipliers: Vec<f64>,
    /// Per muscle, the share its rate holds it at, or `None` where it is free on the face.
    pub held: Vec<Option<f64>>,
    /// The contacts free to push (the others' rates hold them at zero).
    pub open: Vec<usize>,
}

/// The least-effort forces on the largest-force programme's optimal face (F = F*), or `None`
/// where no contact set yields the optimality conditions (beyond these steps): the caller then
/// falls back to the interior point. By complementary slackness every optimal force set holds a
/// force whose rate −y·r_j at the programme's multipliers y is not zero on the bound the rate
/// pushes it to, so those are held there and only the others are the programme's unknowns; this
/// is the same set as "F = F*", but without the thin slab that a force share below F* would
/// leave, whose multipliers grow as the slab thins.
pub fn pattern(eq: &Equilibrium, bounds: &Bounds, largest: &Largest) -> Option<Exact> {
    let c = &eq.columns;
    let (m, k, e) = (c.muscles.len(), c.contacts.len(), eq.free.len());
    if k > MAX_CONTACTS || e == 0 {
        return None;
    }
    let on_rows =
        |g: &[f64], scale: f64| DVector::from_iterator(e, eq.free.iter().map(|&q| scale * g[q]));
    let rate = |g: &[f64]| -> f64 {
        -eq.free
            .iter()
            .zip(&largest.multipliers)
            .map(|(&q, y)| y * g[q])
            .sum::<f64>()
    };
    // Each muscle's share held by its rate (1 on A, 0 on P) where moving it across its range
    // would cost F* more than FORCE_SHARE of itself; else free.
    let least = FORCE_SHARE * largest.force.abs().max(1.0);
    let held: Vec<Option<f64>> = c
        .muscles
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let c = rate(r);
            (c.abs() * range(bounds, i) > least).then_some(if c > 0.0 { 1.0 } else { 0.0 })
        })
        .collect();
    let free: Vec<usize> = (0..m).filter(|&i| held[i].is_none()).collect();
    let open: Vec<usize> = (0..k)
        .filter(|&j| rate(&c.contacts[j]) >= -REDUCED_COST)
        .collect();
    // M's columns: each free muscle's generalized force per unit of its share.
    let shares = DMatrix::from_fn(e, free.len(), |row, col| {
        let i = free[col];
        range(bounds, i) * c.muscles[i][eq.free[row]]
    });
    let contacts: Vec<DVector<f64>> = open.iter().map(|&j| on_rows(&c.contacts[j], 1.0)).collect();
    // b' = −gravity − Σ_m (P_m + held share·range) r_m − F* r_F.
    let force = largest.force;
    let mut rhs = -on_rows(&c.gravity, 1.0) - on_rows(&c.apparatus, force);
    for (i, r) in c.muscles.iter().enumerate() {
        rhs -= on_rows(
            r,
            bounds.passive[i] + held[i].unwrap_or(0.0) * range(bounds, i),
        );
    }
    // The rows' part in the span of the unknowns' columns: F* from the simplex holds the rows
    // to rounding only, and the rest, which no unknown can meet, would let the multipliers run
    // off along it.
    let all = DMatrix::from_fn(e, free.len() + open.len(), |row, col| {
        if col < free.len() {
            shares[(row, col)]
        } else {
            contacts[col - free.len()][row]
        }
    });
    let scale = all.abs().column_sum().max().max(0.0) + rhs.amax() + 1e-300;
    let span = if all.ncols() == 0 {
        DMatrix::zeros(e, 0)
    } else {
        let svd = all.clone().svd(true, false);
        let u = svd.u?;
        let top = svd.singular_values.max();
        let rank = svd
            .singular_values
            .iter()
            .filter(|&&v| v > SPAN * top)
            .count();
        u.columns(0, rank).into_owned()
    };
    let off = &rhs - &span * span.tr_mul(&rhs);
    if off.amax() > OFF_SPAN * scale {
        return None;
    }
    let shares = span.tr_mul(&shares);
    let contacts: Vec<DVector<f64>> = contacts.iter().map(|c| span.tr_mul(c)).collect();
    let rhs = span.tr_mul(&rhs);
    let mut sets: Vec<Vec<usize>> = (0..1usize << open.len())
        .map(|bits| (0..open.len()).filter(|j| bits >> j & 1 == 1).collect())
        .collect();
    sets.sort_by(|a: &Vec<usize>, b| a.len().cmp(&b.len()).then_with(|| a.cmp(b)));
    for set in sets {
        let Some((u, pushing, lambda)) = solve_set(&shares, &contacts, &set, &rhs, scale) else {
            continue;
        };
        let mut contact_forces = vec![0.0; k];
        for (&j, &f) in set.iter().zip(&pushing) {
            contact_forces[open[j]] = f.max(0.0);
        }
        let mut share: Vec<f64> = held.iter().map(|h| h.unwrap_or(0.0)).collect();
        for (col, &i) in free.iter().enumerate() {
            share[i] = u[col];
        }
        return Some(Exact {
            pattern: Pattern {
                force,
                muscle_forces: (0..m)
                    .map(|i| bounds.passive[i] + range(bounds, i) * share[i])
                    .collect(),
                contact_forces,
            },
            multipliers: (&span * lambda).iter().copied().collect(),
            held,
            open,
        });
    }
    None
}

/// The shares and the pushing contacts' forces where the contacts `set` push and the others do
/// not, if that meets the optimality conditions.
fn solve_set(
    shares: &DMatrix<f64>,
    contacts: &[DVector<f64>],
    set: &[usize],
    rhs: &DVector<f64>,
    scale: f64,
) -> Option<(Vec<f64>, Vec<f64>, DVector<f64>)> {
    let (e, m) = shares.shape();
    let held = DMatrix::from_fn(e, set.len(), |i, col| contacts[set[col]][i]);
    // The pushing contacts' columns do not change over the steps: factored once.
    let held_svd = (!set.is_empty()).then(|| held.clone().svd(true, true));
    let at = |lambda: &DVector<f64>| -> (DVector<f64>, DVector<f64>) {
        let s = shares.tr_mul(lambda);
        let u = s.map(|v| (0.5 * v).clamp(0.0, 1.0));
        (s, u)
    };
    let mut lambda = DVector::zeros(e);
    let mut previous_free: Option<Vec<bool>> = None;
    for _ in 0..MAX_STEPS {
        let (s, u) = at(&lambda);
        let gradient = rhs - shares * &u;
        let free: Vec<bool> = s.iter().map(|&v| v > 0.0 && v < 2.0).collect();
        // The pushing contacts' forces: the gradient's part along their columns.
        let pushing = match &held_svd {
            None => DVector::zeros(0),
            Some(svd) => svd.solve(&gradient, 1e-14).ok()?,
        };
        let residual = &gradient - &held * &pushing;
        if residual.amax() <= RESIDUAL * scale && previous_free.as_ref() == Some(&free) {
            let force_scale = 1.0 + pushing.amax();
            let optimal = pushing.iter().all(|&n| n >= -SIGN * force_scale)
                && (0..contacts.len())
                    .filter(|j| !set.contains(j))
                    .all(|j| contacts[j].dot(&lambda) <= SIGN * contacts[j].norm() * lambda.norm());
            return optimal.then(|| {
                (
                    u.iter().copied().collect(),
                    pushing.iter().copied().collect(),
                    lambda,
                )
            });
        }
        // The Newton step on the free muscles' curvature, the set's constraints held: the
        // gradient's part off the pushing contacts' columns (along them it is their force, and
        // the step does not move there).
        let mut curvature = DMatrix::<f64>::zeros(e, e);
        for i in (0..m).filter(|&i| free[i]) {
            let a = shares.column(i);
            curvature += 0.5 * a * a.transpose();
        }
        let floor = 1e-12 * curvature.diagonal().amax().max(1e-300);
        let floor = if floor > 1e-290 { floor } else { 1.0 };
        let h = set.len();
        let mut kkt = DMatrix::<f64>::zeros(e + h, e + h);
        kkt.view_mut((0, 0), (e, e)).copy_from(&curvature);
        for i in 0..e {
            kkt[(i, i)] += floor;
        }
        kkt.view_mut((0, e), (e, h)).copy_from(&held);
        kkt.view_mut((e, 0), (h, e)).copy_from(&held.transpose());
        let mut target = DVector::zeros(e + h);
        target.rows_mut(0, e).copy_from(&residual);
        let step = kkt.lu().solve(&target)?;
        let d = step.rows(0, e).into_owned();
        let t = exact_step(&s, &shares.tr_mul(&d), d.dot(&residual))?;
        lambda += t * d;
        previous_free = Some(free);
    }
    None
}

/// The step t > 0 along a direction where g's slope is zero: the slope, `slope0` at t = 0, falls
/// by Σ_m w_m·(u_m(t) − u_m(0)), u_m(t) = clamp((s_m + t·w_m)/2, 0, 1), piecewise linearly in t
/// (taken as a change from t = 0: near the optimum the slope is a small difference of large
/// terms); `None` where it never reaches zero (the dual is unbounded along it: no contact set of
/// this kind holds).
fn exact_step(s: &DVector<f64>, w: &DVector<f64>, slope0: f64) -> Option<f64> {
    let share = |s: f64, w: f64, t: f64| (0.5 * (s + t * w)).clamp(0.0, 1.0);
    let slope = |t: f64| -> f64 {
        slope0
            - s.iter()
                .zip(w.iter())
                .map(|(&s, &w)| w * (share(s, w, t) - share(s, w, 0.0)))
                .sum::<f64>()
    };
    if slope0 <= 0.0 {
        return Some(0.0);
    }
    // Where each share meets a bound along the direction.
    let mut breaks: Vec<f64> = s
        .iter()
        .zip(w.iter())
        .filter(|(_, w)| **w != 0.0)
        .flat_map(|(&s, &w)| [-s / w, (2.0 - s) / w])
        .filter(|&t| t > 0.0 && t.is_finite())
        .collect();
    breaks.sort_by(f64::total_cmp);
    let mut lo = 0.0;
    for &t in &breaks {
        if slope(t) <= 0.0 {
            return Some(linear_root(&slope, lo, t));
        }
        lo = t;
    }
    // Beyond the last break the slope is linear; it falls only if some share is still free.
    let hi = lo + 1.0;
    let (a, b) = (slope(lo), slope(hi));
    (b < a).then(|| lo + a / (a - b))
}

/// The root of `f` on [lo, hi] where f is linear there, f(lo) > 0 ≥ f(hi).
fn linear_root(f: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let (a, b) = (f(lo), f(hi));
    if a - b <= 0.0 {
        return hi;
    }
    lo + (hi - lo) * (a / (a - b))
}
