//! The static method's two programmes at one posture (docs/method.md §8), solved by Clarabel
//! (an interior-point solver for conic programmes; pure Rust):
//!
//! - the **largest force**: maximise F over muscle forces F_m ∈ [P_m, A_m], contact forces
//!   n_c ≥ 0 and F ≥ 0 subject to the equilibrium rows.
//! - the **least effort** among the force sets reaching F* to 1e-9: minimise Σ ((F_m − P_m) /
//!   (A_m − P_m))², the activations' squares where the force is linear in activation (a rigid
//!   tendon), a strictly convex QP in the muscle forces, so the pattern is unique.
//!
//! Interior-point solutions meet the equalities to the solver's tolerance only, so the least-
//! effort pattern is polished: the minimum-norm correction of the forces off their bounds that
//! makes every equilibrium row balance to rounding.

use super::equilibrium::Equilibrium;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector};

/// Solver tolerances (gap and feasibility, relative and absolute).
const TOLERANCE: f64 = 1e-10;
/// The least-effort pattern reaches F* to this share.
pub const FORCE_SHARE: f64 = 1e-9;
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

/// The largest force.
#[derive(Clone, Debug, PartialEq)]
pub struct Largest {
    /// F*, N.
    pub force: f64,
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

/// The programme's matrices: variables [F_1 … F_M, n_1 … n_C, F]; rows the equilibrium's
/// free coordinates (zero cone), then F_m ≤ A_m, −F_m ≤ −P_m, −n_c ≤ 0, −F ≤ −F_min
/// (non-negative cone).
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
    let mut column = |generalized: &[f64], bound_rows: &[(usize, f64)]| {
        colptr.push(rowval.len());
        for (row, &q) in eq.free.iter().enumerate() {
            if generalized[q] != 0.0 {
                rowval.push(row);
                nzval.push(generalized[q]);
            }
        }
        for &(row, v) in bound_rows {
            rowval.push(row);
            nzval.push(v);
        }
    };
    for (i, r) in c.muscles.iter().enumerate() {
        column(r, &[(e + i, 1.0), (e + m + i, -1.0)]);
    }
    for (j, r) in c.contacts.iter().enumerate() {
        column(r, &[(e + 2 * m + j, -1.0)]);
    }
    column(&c.apparatus, &[(e + 2 * m + k, -1.0)]);
    colptr.push(rowval.len());
    let rows_total = e + 2 * m + k + 1;
    let mut b: Vec<f64> = eq.free.iter().map(|&q| -c.gravity[q]).collect();
    b.extend(&bounds.active);
    b.extend(bounds.passive.iter().map(|p| -p));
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

fn settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(TOLERANCE)
        .tol_gap_rel(TOLERANCE)
        .tol_feas(TOLERANCE)
        .build()
        .expect("valid settings")
}

/// Solves ½xᵀPx + qᵀx over `rows`; the primal solution.
fn solve(p: &CscMatrix<f64>, q: &[f64], r: &Rows) -> Result<Vec<f64>, ProgrammeError> {
    let mut solver = DefaultSolver::new(p, q, &r.a, &r.b, &r.cones, settings())
        .map_err(|e| ProgrammeError::Solver(format!("{e:?}")))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(solver.solution.x.clone()),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            Err(ProgrammeError::Infeasible)
        }
        other => Err(ProgrammeError::Solver(format!("{other:?}"))),
    }
}

/// The largest exercise force the muscles hold in equilibrium at `eq`.
pub fn largest(eq: &Equilibrium, bounds: &Bounds) -> Result<Largest, ProgrammeError> {
    let r = rows(eq, bounds, 0.0);
    let n = r.muscles + r.contacts + 1;
    let mut q = vec![0.0; n];
    q[n - 1] = -1.0;
    let x = solve(&CscMatrix::zeros((n, n)), &q, &r)?;
    Ok(Largest { force: x[n - 1] })
}

/// Each muscle's force range, floored so that a muscle whose activation changes nothing keeps a
/// finite weight.
fn span(bounds: &Bounds, i: usize) -> f64 {
    (bounds.active[i] - bounds.passive[i]).max(1e-9 * bounds.active[i].abs().max(1.0))
}

/// The least-effort forces holding at least `force` (in practice F*·(1 − FORCE_SHARE)),
/// polished so that every equilibrium row balances to rounding.
pub fn least_effort(
    eq: &Equilibrium,
    bounds: &Bounds,
    force: f64,
) -> Result<Pattern, ProgrammeError> {
    let r = rows(eq, bounds, force);
    let (m, k) = (r.muscles, r.contacts);
    let n = m + k + 1;
    // ½xᵀPx + qᵀx = Σ w (x − P)² + const, w = 1/span².
    let w: Vec<f64> = (0..m).map(|i| span(bounds, i).powi(-2)).collect();
    let p = CscMatrix::new(
        n,
        n,
        (0..=n).map(|j| j.min(m)).collect(),
        (0..m).collect(),
        w.iter().map(|w| 2.0 * w).collect(),
    );
    let q: Vec<f64> = (0..n)
        .map(|j| {
            if j < m {
                -2.0 * w[j] * bounds.passive[j]
            } else {
                0.0
            }
        })
        .collect();
    let mut x = solve(&p, &q, &r)?;
    for (i, v) in x.iter_mut().enumerate().take(m) {
        *v = v.clamp(bounds.passive[i], bounds.active[i]);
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
