//! The static method's two programmes at one posture (docs/method.md §8):
//!
//! - the **largest force**: maximise F over muscle forces F_m ∈ [P_m, A_m], contact forces
//!   n_c ≥ 0 and F ≥ 0 subject to the equilibrium rows; a linear programme of a few rows,
//!   solved exactly at a vertex by the simplex of `simplex.rs`.
//! - the **least effort** among the force sets reaching F*: minimise Σ u_m², u_m =
//!   (F_m − P_m)/(A_m − P_m) each muscle's share of its force range (its activation where the
//!   force is linear in activation, a rigid tendon), a strictly convex QP in the shares, so the
//!   pattern is unique; solved exactly on the optimal face by `least_effort.rs`, or where that
//!   finds no optimum, by Clarabel (an interior-point solver for conic programmes; pure Rust)
//!   over the force sets within FORCE_SHARE of F*.
//!
//! Either pattern is polished: the minimum-norm correction of the forces off their bounds that
//! makes every equilibrium row balance to rounding (the interior point meets the rows to its
//! tolerance only; the exact one to F*'s rounding).

use super::equilibrium::Equilibrium;
use super::least_effort;
use super::simplex;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector};

/// Solver tolerances (gap and feasibility, relative and absolute).
const TOLERANCE: f64 = 1e-10;
/// The least-effort pattern reaches F* to this share.
pub const FORCE_SHARE: f64 = 1e-9;
/// The shares tried after FORCE_SHARE where the solver fails.
const WIDER_SHARES: [f64; 2] = [1e-8, 1e-7];
/// A force within this share of its range from a bound is held there by the polish.
const ON_BOUND: f64 = 1e-7;
/// Rounds of the polish (each a Newton step on linear rows: the second meets them to rounding
/// unless a force was held on a bound).
const POLISH_ROUNDS: usize = 4;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProgrammeError {
    #[error("no set of muscle forces within their bounds holds the girdle at this posture")]
    Infeasible,
    #[error("the programme's solver stopped: {0}")]
    Solver(String),
}

/// Each muscle's force range at the posture: passive (activation 0) and full (activation 1).
#[derive(Clone, Debug, PartialEq)]
pub struct Bounds {
    pub passive: Vec<f64>,
    pub active: Vec<f64>,
}

/// The largest force, with how it moves per newton of each muscle's force bounds (the envelope,
/// `sensitivity.rs`), from the simplex's multipliers at its optimal vertex: where that vertex is
/// degenerate and the multipliers are not unique, one of them.
#[derive(Clone, Debug, PartialEq)]
pub struct Largest {
    /// F*, N.
    pub force: f64,
    /// ∂F*/∂A_m ≥ 0 per muscle.
    pub per_active: Vec<f64>,
    /// ∂F*/∂P_m ≤ 0 per muscle.
    pub per_passive: Vec<f64>,
    /// The equilibrium rows' multipliers y (per free coordinate, N per N·m): F* moves by y_q
    /// per N·m added to row q's right-hand side (`bound.rs` bounds F* with them elsewhere).
    pub multipliers: Vec<f64>,
    /// The simplex's optimal basis, to start the programme of a neighbouring posture or
    /// parameter set from.
    pub basis: Option<simplex::Basis>,
}

/// One set of forces in equilibrium.
#[derive(Clone, Debug, PartialEq)]
pub struct Pattern {
    /// F, N.
    pub force: f64,
    /// F_m, N.
    pub muscle_forces: Vec<f64>,
    /// n_c, N (the thorax's push on each contact point).
    pub contact_forces: Vec<f64>,
}

/// Muscle `i`'s force range A_i − P_i (zero for a unit whose activation changes nothing).
pub fn range(bounds: &Bounds, i: usize) -> f64 {
    (bounds.active[i] - bounds.passive[i]).max(0.0)
}

/// The least-effort programme's matrices: variables [u_1 … u_M, n_1 … n_C, F], u_m = (F_m − P_m)/(A_m − P_m)
/// each muscle's share of its force range; rows the equilibrium's free coordinates (zero cone,
/// the passive forces on the right-hand side), then u_m ≤ 1, −u_m ≤ 0, −n_c ≤ 0, −F ≤ −F_min
/// (non-negative cone). In the shares the least-effort objective has a unit Hessian, where in
/// the forces its weights 1/(A_m − P_m)² spanned 1e-5 to 1e12 (a muscle of 0.6 mN range) and
/// the solver stopped on numerical errors.
struct Rows {
    a: CscMatrix<f64>,
    b: Vec<f64>,
    cones: [SupportedConeT<f64>; 2],
    muscles: usize,
    contacts: usize,
}

fn rows(eq: &Equilibrium, bounds: &Bounds, least_force: f64) -> Rows {
    let c = &eq.columns;
    let (m, k, e) = (c.muscles.len(), c.contacts.len(), eq.free.len());
    let n = m + k + 1;
    let mut colptr = Vec::with_capacity(n + 1);
    let (mut rowval, mut nzval) = (Vec::new(), Vec::new());
    let mut column = |generalized: &[f64], scale: f64, bound_rows: &[(usize, f64)]| {
        colptr.push(rowval.len());
        for (row, &q) in eq.free.iter().enumerate() {
            if generalized[q] != 0.0 && scale != 0.0 {
                rowval.push(row);
                nzval.push(scale * generalized[q]);
            }
        }
        for &(row, v) in bound_rows {
            rowval.push(row);
            nzval.push(v);
        }
    };
    for (i, r) in c.muscles.iter().enumerate() {
        column(r, range(bounds, i), &[(e + i, 1.0), (e + m + i, -1.0)]);
    }
    for (j, r) in c.contacts.iter().enumerate() {
        column(r, 1.0, &[(e + 2 * m + j, -1.0)]);
    }
    column(&c.apparatus, 1.0, &[(e + 2 * m + k, -1.0)]);
    colptr.push(rowval.len());
    let rows_total = e + 2 * m + k + 1;
    let mut b: Vec<f64> = eq.free.iter().map(|&q| -c.gravity[q]).collect();
    for (row, &q) in eq.free.iter().enumerate() {
        b[row] -= c
            .muscles
            .iter()
            .zip(&bounds.passive)
            .map(|(r, p)| p * r[q])
            .sum::<f64>();
    }
    b.extend(std::iter::repeat_n(1.0, m));
    b.extend(std::iter::repeat_n(0.0, m));
    b.extend(std::iter::repeat_n(0.0, k));
    b.push(-least_force);
    Rows {
        a: CscMatrix::new(rows_total, n, colptr, rowval, nzval),
        b,
        cones: [
            SupportedConeT::ZeroConeT(e),
            SupportedConeT::NonnegativeConeT(2 * m + k + 1),
        ],
        muscles: m,
        contacts: k,
    }
}

/// The tolerances tried in turn: where the interior point stops on a numerical error at the
/// tightest, it is solved again at the next.
const TOLERANCES: [f64; 2] = [TOLERANCE, 1e-8];
/// The interior point's iteration limit (it needs 10–30; 200 by default).
const MAX_ITERATIONS: u32 = 1000;

fn settings(tolerance: f64) -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(tolerance)
        .tol_gap_rel(tolerance)
        .tol_feas(tolerance)
        .max_iter(MAX_ITERATIONS)
        .build()
        .expect("valid settings")
}

/// Solves ½xᵀPx + qᵀx over `rows`; the primal solution and the rows' duals z (the optimal
/// value moves by −z per unit of b).
fn solve(p: &CscMatrix<f64>, q: &[f64], r: &Rows) -> Result<(Vec<f64>, Vec<f64>), ProgrammeError> {
    let mut last = ProgrammeError::Solver("not run".into());
    for tolerance in TOLERANCES {
        let mut solver = DefaultSolver::new(p, q, &r.a, &r.b, &r.cones, settings(tolerance))
            .map_err(|e| ProgrammeError::Solver(format!("{e:?}")))?;
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                return Ok((solver.solution.x.clone(), solver.solution.z.clone()));
            }
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Err(ProgrammeError::Infeasible);
            }
            other => last = ProgrammeError::Solver(format!("{other:?}")),
        }
    }
    Err(last)
}

/// The largest exercise force the muscles hold in equilibrium at `eq`, by the simplex
/// (`simplex.rs`) in the forces: F_m ∈ [P_m, A_m], n_c ≥ 0, F ≥ 0. The envelope: with y the
/// rows' multipliers of the maximisation (F* moves by y_q per unit of row q's right-hand side),
/// c_m = −y·r_m is F*'s rate per newton of muscle m's force where it sits on a bound (zero
/// where it is basic), so ∂F*/∂A_m = c_m·u_m and
/// ∂F*/∂P_m = c_m·(1 − u_m), u_m its share of the range (1 on A_m, 0 on P_m).
pub fn largest(eq: &Equilibrium, bounds: &Bounds) -> Result<Largest, ProgrammeError> {
    largest_from(eq, bounds, None)
}

/// `largest`, the simplex started from `warm` where that basis is a vertex here (the vertex
/// reached, and so the multipliers where it is degenerate, may differ from a cold start's; F*
/// does not).
pub fn largest_from(
    eq: &Equilibrium,
    bounds: &Bounds,
    warm: Option<&simplex::Basis>,
) -> Result<Largest, ProgrammeError> {
    largest_or_proof(eq, bounds, warm).map_err(|(e, _)| e)
}

/// `largest_from`, with the multipliers that prove the programme infeasible where it is
/// (`simplex::Outcome::Infeasible`; `bound.rs` checks them again under new force ranges).
pub fn largest_or_proof(
    eq: &Equilibrium,
    bounds: &Bounds,
    warm: Option<&simplex::Basis>,
) -> Result<Largest, (ProgrammeError, Option<Vec<f64>>)> {
    let c = &eq.columns;
    let (m, k) = (c.muscles.len(), c.contacts.len());
    let row = |g: &Vec<f64>| -> Vec<f64> { eq.free.iter().map(|&q| g[q]).collect() };
    let columns: Vec<Vec<f64>> = c
        .muscles
        .iter()
        .chain(&c.contacts)
        .chain(std::iter::once(&c.apparatus))
        .map(row)
        .collect();
    let b: Vec<f64> = row(&c.gravity).iter().map(|g| -g).collect();
    let mut cost = vec![0.0; m + k + 1];
    cost[m + k] = -1.0;
    let mut lower = bounds.passive.clone();
    lower.extend(std::iter::repeat_n(0.0, k + 1));
    let mut upper = bounds.active.clone();
    upper.extend(std::iter::repeat_n(f64::INFINITY, k + 1));
    let problem = simplex::Problem {
        columns: &columns,
        b: &b,
        cost: &cost,
        lower: &lower,
        upper: &upper,
    };
    let vertex = simplex::solve_from(&problem, warm).map_err(|o| match o {
        simplex::Outcome::Infeasible(y) => (ProgrammeError::Infeasible, Some(y)),
        other => (ProgrammeError::Solver(format!("{other:?}")), None),
    })?;
    // The simplex minimises −F: the maximisation's multipliers are the negated ones.
    let y: Vec<f64> = vertex.y.iter().map(|y| -y).collect();
    let (per_active, per_passive) = (0..m)
        .map(|i| {
            let cm: f64 = -columns[i].iter().zip(&y).map(|(r, y)| r * y).sum::<f64>();
            let u = ((vertex.x[i] - bounds.passive[i]) / span(bounds, i)).clamp(0.0, 1.0);
            (cm * u, cm * (1.0 - u))
        })
        .unzip();
    Ok(Largest {
        force: vertex.x[m + k],
        per_active,
        per_passive,
        multipliers: y,
        basis: vertex.basis,
    })
}

/// Each muscle's force range, floored so that a muscle whose activation changes nothing keeps a
/// finite scale (in the polish and in its share).
pub fn span(bounds: &Bounds, i: usize) -> f64 {
    (bounds.active[i] - bounds.passive[i]).max(1e-9 * bounds.active[i].abs().max(1.0))
}

/// The least-effort forces reaching F* (`largest`), polished so that every equilibrium row
/// balances to rounding: exactly on the programme's optimal face (`least_effort.rs`), or where
/// that finds no optimum, by the interior point to F*·(1 − FORCE_SHARE).
pub fn least_effort(
    eq: &Equilibrium,
    bounds: &Bounds,
    largest: &Largest,
) -> Result<Pattern, ProgrammeError> {
    let Some(least_effort::Exact { pattern: exact, .. }) =
        least_effort::pattern(eq, bounds, largest)
    else {
        return least_effort_interior(eq, bounds, largest.force);
    };
    let (m, k) = (exact.muscle_forces.len(), exact.contact_forces.len());
    let mut x = exact.muscle_forces;
    x.extend(&exact.contact_forces);
    x.push(exact.force);
    polish(eq, bounds, &mut x);
    Ok(Pattern {
        force: x[m + k],
        muscle_forces: x[..m].to_vec(),
        contact_forces: x[m..m + k].to_vec(),
    })
}

/// The least-effort forces holding at least F*·(1 − FORCE_SHARE) by the interior point, polished.
/// Where it fails on that thin set (F* itself is solved to about 1e-10 of itself), the share is
/// widened to WIDER_SHARES in turn.
pub fn least_effort_interior(
    eq: &Equilibrium,
    bounds: &Bounds,
    largest: f64,
) -> Result<Pattern, ProgrammeError> {
    let mut last = ProgrammeError::Solver("not run".into());
    for share in std::iter::once(FORCE_SHARE).chain(WIDER_SHARES) {
        match least_effort_above(eq, bounds, largest * (1.0 - share)) {
            Err(ProgrammeError::Solver(e)) => last = ProgrammeError::Solver(e),
            other => return other,
        }
    }
    Err(last)
}

/// The least-effort pattern holding at least `force`.
fn least_effort_above(
    eq: &Equilibrium,
    bounds: &Bounds,
    force: f64,
) -> Result<Pattern, ProgrammeError> {
    let r = rows(eq, bounds, force);
    let (m, k) = (r.muscles, r.contacts);
    let n = m + k + 1;
    // ½xᵀPx = Σ u_m².
    let p = CscMatrix::new(
        n,
        n,
        (0..=n).map(|j| j.min(m)).collect(),
        (0..m).collect(),
        vec![2.0; m],
    );
    let (mut x, _) = solve(&p, &vec![0.0; n], &r)?;
    for (i, v) in x.iter_mut().enumerate().take(m) {
        *v = (bounds.passive[i] + range(bounds, i) * v.clamp(0.0, 1.0))
            .clamp(bounds.passive[i], bounds.active[i]);
    }
    for v in x.iter_mut().skip(m).take(k) {
        *v = v.max(0.0);
    }
    polish(eq, bounds, &mut x);
    Ok(Pattern {
        force: x[n - 1],
        muscle_forces: x[..m].to_vec(),
        contact_forces: x[m..m + k].to_vec(),
    })
}

/// The minimum-norm correction (each force scaled by its range) of the muscle and contact
/// forces off their bounds, and of F, that zeroes the equilibrium rows' residuals. F moves by
/// the residual's share only (about 1e-8 N where the interior point left 1e-9 N·m).
fn polish(eq: &Equilibrium, bounds: &Bounds, x: &mut [f64]) {
    let c = &eq.columns;
    let (m, k) = (c.muscles.len(), c.contacts.len());
    for _ in 0..POLISH_ROUNDS {
        let residual = DVector::from_iterator(
            eq.free.len(),
            eq.free
                .iter()
                .map(|&q| eq.residual(q, &x[..m], &x[m..m + k], x[m + k])),
        );
        // The free forces and the scale of each.
        let free: Vec<(usize, f64, &Vec<f64>)> = (0..m)
            .filter(|&i| {
                let s = span(bounds, i);
                x[i] > bounds.passive[i] + ON_BOUND * s && x[i] < bounds.active[i] - ON_BOUND * s
            })
            .map(|i| (i, span(bounds, i), &c.muscles[i]))
            .chain(
                (0..k)
                    .filter(|&j| x[m + j] > ON_BOUND)
                    .map(|j| (m + j, x[m + j].max(1.0), &c.contacts[j])),
            )
            .chain(std::iter::once((m + k, x[m + k].max(1.0), &c.apparatus)))
            .collect();
        if free.is_empty() {
            return;
        }
        let a = DMatrix::from_fn(eq.free.len(), free.len(), |row, col| {
            free[col].1 * free[col].2[eq.free[row]]
        });
        // The minimum-norm solution of a·step = −residual (a may be rank-deficient).
        let Ok(step) = a.svd(true, true).solve(&(-&residual), 1e-14) else {
            return;
        };
        for (col, &(i, scale, _)) in free.iter().enumerate() {
            x[i] += scale * step[col];
        }
    }
}
