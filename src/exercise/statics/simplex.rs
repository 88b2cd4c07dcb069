//! A dense bounded-variable primal simplex for the static method's largest-force programme:
//! minimise cᵀx subject to A x = b, l ≤ x ≤ u (u may be infinite), with l finite. The programme
//! has a few rows (the free coordinates) and a few tens of columns, so the basis is inverted
//! afresh at each step (no factor updates to drift) and the basic values are recomputed from the
//! nonbasic ones. Dantzig's rule picks the entering column; after a run of steps that do not
//! move, Bland's rule (the lowest index) takes over, which cannot cycle.
//!
//! Phase 1 starts every column on its lower bound and one artificial column per row
//! carrying that row's residual; minimising their sum finds a feasible vertex or shows there is
//! none. Phase 2 then holds the artificials at zero.

use nalgebra::DMatrix;

/// A step of the entering column's reduced cost below this (relative to the costs' scale) is
/// optimal.
const OPTIMALITY: f64 = 1e-11;
/// Entries of the entering direction below this are taken as zero in the ratio test.
const PIVOT: f64 = 1e-11;
/// Phase 1 ends feasible when the artificials' sum is below this share of the rows' scale.
const FEASIBILITY: f64 = 1e-10;
/// Steps that do not move before Bland's rule takes over.
const STALL: usize = 8;
/// Steps per phase before the solve gives up (the programme needs a few tens).
const MAX_STEPS: usize = 10_000;

#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// With multipliers y (every |y_i| ≤ 1) that prove it: y·b − Σ_j max over x_j's range of
    /// (y·A_j)·x_j is a lower bound on Σ_i |b − A x|_i over every x within the bounds (weak
    /// duality), positive here.
    Infeasible(Vec<f64>),
    Unbounded,
    /// The step limit was reached (degenerate cycling that Bland's rule did not end).
    Stalled,
}

/// An optimal vertex: the values, and the rows' multipliers y (cᵀx moves by y_i per unit of b_i;
/// every column's reduced cost c_j − y·A_j is ≥ 0 at its lower bound and ≤ 0 at its upper).
#[derive(Debug, Clone)]
pub struct Vertex {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// The final basis, to start a neighbouring programme from; `None` where an artificial
    /// column stayed basic (at zero).
    pub basis: Option<Basis>,
}

/// A basis of the programme's own columns: the basic column of each row, and which nonbasic
/// columns sit on their upper bound.
#[derive(Debug, Clone, PartialEq)]
pub struct Basis {
    pub basic: Vec<usize>,
    pub at_upper: Vec<bool>,
}

/// The programme, column-wise: `columns[j]` is A's column j (length rows).
pub struct Problem<'a> {
    pub columns: &'a [Vec<f64>],
    pub b: &'a [f64],
    pub cost: &'a [f64],
    pub lower: &'a [f64],
    pub upper: &'a [f64],
}

struct State {
    /// Column index per row of the basis (artificial columns are n + row).
    basis: Vec<usize>,
    /// Whether a nonbasic column sits on its upper bound.
    at_upper: Vec<bool>,
    x: Vec<f64>,
}

/// The optimal vertex of `p`, started from `warm` (the optimal basis of a programme with the
/// same shape and nearby numbers: phase 2 then needs a few steps, or none) where that basis is a
/// vertex of `p` or dual simplex steps make it one, else from phase 1.
pub fn solve_from(p: &Problem, warm: Option<&Basis>) -> Result<Vertex, Outcome> {
    let start = warm.and_then(|w| warm_state(p, w).or_else(|| dual_restart(p, w)));
    let extended = Extended {
        p,
        sign: vec![1.0; p.b.len()],
    };
    if let Some(start) = start
        && let Ok(v) = phase_2(&extended, start)
    {
        return Ok(v);
    }
    solve(p)
}

/// Dual simplex steps from basis `w` (its nonbasic columns each put on the bound its reduced
/// cost asks for) to a basis whose values lie within their bounds; `None` where `w` is singular
/// or not dual feasible, or the steps find no such basis (then phase 1 decides). With the same
/// columns and costs and new bounds, the previous optimal basis stays dual feasible: this
/// restores the basic values' bounds in a few steps where phase 1 would start over.
fn dual_restart(p: &Problem, w: &Basis) -> Option<State> {
    let (m, n) = (p.b.len(), p.columns.len());
    if w.basic.len() != m || w.basic.iter().any(|&j| j >= n) {
        return None;
    }
    let mut basis = w.basic.clone();
    let mut at_upper = vec![false; n];
    let scale = p.b.iter().fold(1.0f64, |s, v| s.max(v.abs()));
    let cost_scale = p.cost.iter().fold(0.0f64, |s, c| s.max(c.abs())).max(1.0);
    for step in 0..MAX_STEPS.min(50 * (m + n)) {
        let inverse = DMatrix::from_fn(m, m, |i, row| p.columns[basis[row]][i]).try_inverse()?;
        let basic = |j: usize| basis.contains(&j);
        let y: Vec<f64> = (0..m)
            .map(|i| {
                (0..m)
                    .map(|row| p.cost[basis[row]] * inverse[(row, i)])
                    .sum()
            })
            .collect();
        let reduced = |j: usize| p.cost[j] - (0..m).map(|i| y[i] * p.columns[j][i]).sum::<f64>();
        // Each nonbasic column on the bound its reduced cost asks for; an infinite one breaks
        // dual feasibility.
        let mut x = vec![0.0; n];
        // (A column that just left keeps the bound it left to unless its cost clearly disagrees.)
        let tolerance = OPTIMALITY * cost_scale;
        for j in (0..n).filter(|&j| !basic(j)) {
            let d = reduced(j);
            if d < -tolerance && !p.upper[j].is_finite() {
                return None;
            }
            if d < -tolerance || (step == 0 && d < 0.0) {
                at_upper[j] = p.upper[j].is_finite() && p.upper[j] > p.lower[j];
            } else if d > tolerance || step == 0 {
                at_upper[j] = false;
            }
            x[j] = if at_upper[j] { p.upper[j] } else { p.lower[j] };
        }
        let rhs = basic_rhs(p, &basis, &x);
        let values: Vec<f64> = (0..m)
            .map(|row| (0..m).map(|i| inverse[(row, i)] * rhs[i]).sum())
            .collect();
        // The leaving row: the basic value furthest outside its bounds.
        let mut leaving: Option<(usize, f64)> = None;
        for (row, &j) in basis.iter().enumerate() {
            let tol = FEASIBILITY * scale.max(values[row].abs());
            let off = if values[row] < p.lower[j] - tol {
                values[row] - p.lower[j]
            } else if values[row] > p.upper[j] + tol {
                values[row] - p.upper[j]
            } else {
                continue;
            };
            if leaving.is_none_or(|(_, o)| off.abs() > o.abs()) {
                leaving = Some((row, off));
            }
        }
        let Some((r, off)) = leaving else {
            for (row, &j) in basis.iter().enumerate() {
                x[j] = values[row];
                at_upper[j] = false;
            }
            x.extend(std::iter::repeat_n(0.0, m));
            at_upper.extend(std::iter::repeat_n(false, m));
            return Some(State { basis, at_upper, x });
        };
        // The entering column: among those that move the leaving value towards its bound in
        // their free direction, the least |d_j / α_j| (the dual ratio test; lowest index on ties).
        let below = off < 0.0;
        let mut entering: Option<(usize, f64)> = None;
        for j in (0..n).filter(|&j| !basic(j) && p.upper[j] > p.lower[j]) {
            let alpha: f64 = (0..m).map(|i| inverse[(r, i)] * p.columns[j][i]).sum();
            if alpha.abs() <= PIVOT {
                continue;
            }
            // x_r moves by −α·Δx_j; Δx_j ≥ 0 from the lower bound, ≤ 0 from the upper.
            let rises = if at_upper[j] {
                alpha > 0.0
            } else {
                alpha < 0.0
            };
            if rises != below {
                continue;
            }
            let ratio = (reduced(j) / alpha).abs();
            if entering.is_none_or(|(_, best)| ratio < best) {
                entering = Some((j, ratio));
            }
        }
        let (q, _) = entering?;
        let left = basis[r];
        basis[r] = q;
        at_upper[left] = !below;
    }
    None
}

/// The state at basis `w` where it is nonsingular and its basic values lie within their bounds
/// (to FEASIBILITY of the rows' scale).
fn warm_state(p: &Problem, w: &Basis) -> Option<State> {
    let (m, n) = (p.b.len(), p.columns.len());
    if w.basic.len() != m || w.at_upper.len() != n || w.basic.iter().any(|&j| j >= n) {
        return None;
    }
    let mut x: Vec<f64> = (0..n)
        .map(|j| {
            if w.at_upper[j] {
                p.upper[j]
            } else {
                p.lower[j]
            }
        })
        .collect();
    if (0..n).any(|j| !w.basic.contains(&j) && !x[j].is_finite()) {
        return None;
    }
    let rhs = basic_rhs(p, &w.basic, &x);
    let basis = DMatrix::from_fn(m, m, |i, row| p.columns[w.basic[row]][i]);
    let values = basis.lu().solve(&nalgebra::DVector::from_vec(rhs))?;
    let scale = p.b.iter().fold(1.0f64, |s, v| s.max(v.abs()));
    for (row, &j) in w.basic.iter().enumerate() {
        let v = values[row];
        let tol = FEASIBILITY * scale.max(v.abs());
        if !(v >= p.lower[j] - tol && v <= p.upper[j] + tol) {
            return None;
        }
        x[j] = v;
    }
    x.extend(std::iter::repeat_n(0.0, m));
    let mut at_upper = w.at_upper.clone();
    at_upper.extend(std::iter::repeat_n(false, m));
    Some(State {
        basis: w.basic.clone(),
        at_upper,
        x,
    })
}

/// The programme with one artificial column per row, sign_i·e_i.
struct Extended<'a> {
    p: &'a Problem<'a>,
    sign: Vec<f64>,
}

impl Extended<'_> {
    fn column(&self, j: usize, i: usize) -> f64 {
        let n = self.p.columns.len();
        if j < n {
            self.p.columns[j][i]
        } else if j - n == i {
            self.sign[i]
        } else {
            0.0
        }
    }

    /// Every column's bounds, the artificials' in [0, `artificial_upper`].
    fn bounds(&self, artificial_upper: f64) -> (Vec<f64>, Vec<f64>) {
        let m = self.sign.len();
        let mut lower: Vec<f64> = self.p.lower.to_vec();
        let mut upper: Vec<f64> = self.p.upper.to_vec();
        lower.extend(std::iter::repeat_n(0.0, m));
        upper.extend(std::iter::repeat_n(artificial_upper, m));
        (lower, upper)
    }
}

/// The rows' right-hand side left for the `basic` columns, b − Σ over the nonbasic columns of
/// A_j·x_j.
fn basic_rhs(p: &Problem, basic: &[usize], x: &[f64]) -> Vec<f64> {
    let mut rhs: Vec<f64> = p.b.to_vec();
    for j in (0..p.columns.len()).filter(|j| !basic.contains(j) && x[*j] != 0.0) {
        for (i, r) in rhs.iter_mut().enumerate() {
            *r -= p.columns[j][i] * x[j];
        }
    }
    rhs
}

/// Phase 2 from a feasible `state`, the artificial columns held at zero.
fn phase_2(e: &Extended, mut state: State) -> Result<Vertex, Outcome> {
    let (m, n) = (e.p.b.len(), e.p.columns.len());
    let (lower, upper) = e.bounds(0.0);
    let mut cost = e.p.cost.to_vec();
    cost.extend(std::iter::repeat_n(0.0, m));
    let y = iterate(
        &mut state,
        &|j, i| e.column(j, i),
        &cost,
        &lower,
        &upper,
        e.p.b,
    )?;
    let basis = state.basis.iter().all(|&j| j < n).then(|| Basis {
        basic: state.basis.clone(),
        at_upper: state.at_upper[..n].to_vec(),
    });
    state.x.truncate(n);
    Ok(Vertex {
        x: state.x,
        y,
        basis,
    })
}

/// The optimal vertex of `p`, from phase 1.
pub fn solve(p: &Problem) -> Result<Vertex, Outcome> {
    let (e, state, phase1) = phase_1(p)?;
    if phase1.infeasible {
        let largest = phase1.y.iter().fold(1.0f64, |s, y| s.max(y.abs()));
        return Err(Outcome::Infeasible(
            phase1.y.iter().map(|y| y / largest).collect(),
        ));
    }
    phase_2(&e, state)
}

/// Phase 1's end: whether the artificials' sum stayed above the feasibility tolerance, and the
/// multipliers of the sum's minimisation.
struct Phase1 {
    infeasible: bool,
    y: Vec<f64>,
}

/// Phase 1 of `p`: the artificials' sum minimised from every column on its lower bound.
fn phase_1<'a>(p: &'a Problem<'a>) -> Result<(Extended<'a>, State, Phase1), Outcome> {
    let (m, n) = (p.b.len(), p.columns.len());
    // Artificial column i is sign_i·e_i with the row's residual at the lower bounds.
    let residual: Vec<f64> = (0..m)
        .map(|i| p.b[i] - (0..n).map(|j| p.columns[j][i] * p.lower[j]).sum::<f64>())
        .collect();
    let sign: Vec<f64> = residual
        .iter()
        .map(|r| if *r < 0.0 { -1.0 } else { 1.0 })
        .collect();
    let e = Extended { p, sign };
    let (lower, upper) = e.bounds(f64::INFINITY);
    let mut x = lower.clone();
    for i in 0..m {
        x[n + i] = residual[i].abs();
    }
    let mut state = State {
        basis: (n..n + m).collect(),
        at_upper: vec![false; n + m],
        x,
    };
    let scale =
        p.b.iter()
            .chain(&residual)
            .fold(1.0f64, |s, v| s.max(v.abs()));
    let phase1: Vec<f64> = (0..n + m).map(|j| if j < n { 0.0 } else { 1.0 }).collect();
    let y = iterate(
        &mut state,
        &|j, i| e.column(j, i),
        &phase1,
        &lower,
        &upper,
        p.b,
    )?;
    let infeasible = state.x[n..].iter().sum::<f64>() > FEASIBILITY * scale;
    Ok((e, state, Phase1 { infeasible, y }))
}

/// Simplex steps from `state` until optimal for `cost`; the final multipliers.
fn iterate(
    state: &mut State,
    column: &dyn Fn(usize, usize) -> f64,
    cost: &[f64],
    lower: &[f64],
    upper: &[f64],
    b: &[f64],
) -> Result<Vec<f64>, Outcome> {
    let m = b.len();
    let total = cost.len();
    let cost_scale = cost.iter().fold(0.0f64, |s, c| s.max(c.abs())).max(1.0);
    let mut stalled = 0;
    for _ in 0..MAX_STEPS {
        let inverse = basis_inverse(state, column, m).ok_or(Outcome::Stalled)?;
        // Basic values from the nonbasic ones.
        let mut rhs: Vec<f64> = b.to_vec();
        let basic: Vec<bool> = {
            let mut v = vec![false; total];
            for &j in &state.basis {
                v[j] = true;
            }
            v
        };
        for j in (0..total).filter(|&j| !basic[j]) {
            state.x[j] = if state.at_upper[j] {
                upper[j]
            } else {
                lower[j]
            };
            if state.x[j] != 0.0 {
                for (i, r) in rhs.iter_mut().enumerate() {
                    *r -= column(j, i) * state.x[j];
                }
            }
        }
        for (row, &j) in state.basis.iter().enumerate() {
            state.x[j] = (0..m).map(|i| inverse[(row, i)] * rhs[i]).sum();
        }
        // y = c_Bᵀ B⁻¹.
        let y: Vec<f64> = (0..m)
            .map(|i| {
                state
                    .basis
                    .iter()
                    .enumerate()
                    .map(|(row, &j)| cost[j] * inverse[(row, i)])
                    .sum()
            })
            .collect();
        let reduced = |j: usize| cost[j] - (0..m).map(|i| y[i] * column(j, i)).sum::<f64>();
        // The entering column: an improving reduced cost on a column free to move that way.
        let bland = stalled >= STALL;
        let mut entering: Option<(usize, f64)> = None;
        for j in (0..total).filter(|&j| !basic[j] && upper[j] > lower[j]) {
            let d = reduced(j);
            let gain = if state.at_upper[j] { d } else { -d };
            if gain > OPTIMALITY * cost_scale && entering.is_none_or(|(_, g)| !bland && gain > g) {
                entering = Some((j, gain));
            }
        }
        let Some((q, _)) = entering else {
            return Ok(y);
        };
        // The entering column moves by t·s; the basic values by −t·s·w.
        let s = if state.at_upper[q] { -1.0 } else { 1.0 };
        let a_q: Vec<f64> = (0..m).map(|i| column(q, i)).collect();
        let w: Vec<f64> = (0..m)
            .map(|row| (0..m).map(|i| inverse[(row, i)] * a_q[i]).sum())
            .collect();
        let w_scale = w.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(1.0);
        let mut step = upper[q] - lower[q];
        let mut leaving: Option<(usize, bool)> = None;
        for (row, &j) in state.basis.iter().enumerate() {
            let v = s * w[row];
            let limit = if v > PIVOT * w_scale {
                (state.x[j] - lower[j]).max(0.0) / v
            } else if v < -PIVOT * w_scale && upper[j].is_finite() {
                (upper[j] - state.x[j]).max(0.0) / -v
            } else {
                continue;
            };
            let better =
                limit < step || (limit == step && leaving.is_some_and(|(r, _)| j < state.basis[r]));
            if better {
                step = limit;
                leaving = Some((row, v < 0.0));
            }
        }
        if !step.is_finite() {
            return Err(Outcome::Unbounded);
        }
        stalled = if step == 0.0 { stalled + 1 } else { 0 };
        match leaving {
            None => state.at_upper[q] = !state.at_upper[q],
            Some((row, to_upper)) => {
                let j = state.basis[row];
                state.at_upper[j] = to_upper;
                state.at_upper[q] = false;
                state.basis[row] = q;
            }
        }
    }
    Err(Outcome::Stalled)
}

fn basis_inverse(
    state: &State,
    column: &dyn Fn(usize, usize) -> f64,
    m: usize,
) -> Option<DMatrix<f64>> {
    DMatrix::from_fn(m, m, |i, row| column(state.basis[row], i)).try_inverse()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(
        columns: &[Vec<f64>],
        b: &[f64],
        cost: &[f64],
        lower: &[f64],
        upper: &[f64],
    ) -> Result<Vertex, Outcome> {
        solve(&Problem {
            columns,
            b,
            cost,
            lower,
            upper,
        })
    }

    /// max x1 + x2 over x1 + 2 x2 + s = 4, 3 x1 + x2 + t = 6 (s, t ≥ 0 slacks), x ≥ 0: the
    /// vertex (8/5, 6/5), value 14/5, multipliers (2/5, 1/5) (the dual's closed form).
    /// The textbook programme's rows with x1 bounded above by `x1_max`.
    fn textbook(x1_max: f64) -> Vertex {
        let cols = vec![
            vec![1.0, 3.0],
            vec![2.0, 1.0],
            vec![1.0, 0.0],
            vec![0.0, 1.0],
        ];
        let inf = f64::INFINITY;
        run(
            &cols,
            &[4.0, 6.0],
            &[-1.0, -1.0, 0.0, 0.0],
            &[0.0; 4],
            &[x1_max, inf, inf, inf],
        )
        .unwrap()
    }

    #[test]
    fn a_textbook_programme_and_its_multipliers() {
        let v = textbook(f64::INFINITY);
        assert!((v.x[0] - 1.6).abs() < 1e-14 && (v.x[1] - 1.2).abs() < 1e-14);
        assert!((v.y[0] + 0.4).abs() < 1e-14 && (v.y[1] + 0.2).abs() < 1e-14);
    }

    /// A column's own bound limits the step (a bound flip, no basis change): max x1 + x2 with
    /// x1 ≤ 1 over the same rows gives (1, 3/2).
    #[test]
    fn an_upper_bound_flips() {
        let v = textbook(1.0);
        assert!((v.x[0] - 1.0).abs() < 1e-14 && (v.x[1] - 1.5).abs() < 1e-14);
    }

    /// Started from the optimal basis of the unbounded textbook programme, the bounded one
    /// (x1 ≤ 1) ends at its own optimum: that basis is no vertex there (x1 = 8/5 > 1), and the
    /// dual simplex steps from it reach one (x1 on its bound). Started from its own optimal
    /// basis, the solve takes no step and returns the same vertex and multipliers.
    #[test]
    fn a_warm_start_ends_at_the_same_optimum() {
        let cols = vec![
            vec![1.0, 3.0],
            vec![2.0, 1.0],
            vec![1.0, 0.0],
            vec![0.0, 1.0],
        ];
        let cost = [-1.0, -1.0, 0.0, 0.0];
        let problem = |upper: &'static [f64; 4]| Problem {
            columns: &cols,
            b: &[4.0, 6.0],
            cost: &cost,
            lower: &[0.0; 4],
            upper,
        };
        static FREE: [f64; 4] = [f64::INFINITY; 4];
        static BOUNDED: [f64; 4] = [1.0, f64::INFINITY, f64::INFINITY, f64::INFINITY];
        let free = solve(&problem(&FREE)).unwrap();
        let basis = free.basis.clone().expect("no artificial left basic");
        let restart = dual_restart(&problem(&BOUNDED), &basis).expect("a dual restart");
        assert!((restart.x[0] - 1.0).abs() < 1e-14 && (restart.x[1] - 1.5).abs() < 1e-14);
        let bounded = solve_from(&problem(&BOUNDED), Some(&basis)).unwrap();
        assert!((bounded.x[0] - 1.0).abs() < 1e-14 && (bounded.x[1] - 1.5).abs() < 1e-14);
        let again = solve_from(&problem(&FREE), Some(&basis)).unwrap();
        assert_eq!(again.x, free.x);
        assert_eq!(again.y, free.y);
        assert_eq!(again.basis, free.basis);
    }

    #[test]
    fn infeasible_and_unbounded_programmes_are_told() {
        let inf = f64::INFINITY;
        // x1 + x2 = −1 with x ≥ 0.
        let cols = vec![vec![1.0], vec![1.0]];
        assert!(matches!(
            run(&cols, &[-1.0], &[0.0, 0.0], &[0.0; 2], &[inf; 2]).unwrap_err(),
            Outcome::Infeasible(_)
        ));
        // max x1 over x1 − x2 = 0.
        let cols = vec![vec![1.0], vec![-1.0]];
        assert_eq!(
            run(&cols, &[0.0], &[-1.0, 0.0], &[0.0; 2], &[inf; 2]).unwrap_err(),
            Outcome::Unbounded
        );
    }

    /// x1 + x2 = −1 with x ≥ 0 has no solution; the multipliers that prove it have |y| ≤ 1 and
    /// y·b − Σ_j max over x_j ≥ 0 of (y·A_j)·x_j = 1, the least residual |x1 + x2 + 1| (at
    /// x = 0).
    #[test]
    fn an_infeasible_programme_comes_with_its_proof() {
        let cols = vec![vec![1.0], vec![1.0]];
        let problem = |b: &'static [f64]| Problem {
            columns: &cols,
            b,
            cost: &[0.0, 0.0],
            lower: &[0.0; 2],
            upper: &[f64::INFINITY; 2],
        };
        let Err(Outcome::Infeasible(y)) = solve(&problem(&[-1.0])) else {
            panic!("not infeasible");
        };
        assert!(y.iter().all(|y| y.abs() <= 1.0));
        let along: Vec<f64> = cols.iter().map(|c| c[0] * y[0]).collect();
        assert!(along.iter().all(|a| *a <= 0.0), "{along:?}");
        assert!((-y[0] - 1.0).abs() < 1e-12, "{y:?}");
        assert!(solve(&problem(&[1.0])).is_ok());
    }

    /// Beale's example, which cycles under Dantzig's rule with the textbook tie-breaking:
    /// min −3/4 x4 + 20 x5 − 1/2 x6 + 6 x7 over three rows; the optimum is −5/4 at x4 = 1,
    /// x6 = 1, x1 = 3/4 (rows two and three then bind x4 and x6).
    #[test]
    fn a_cycling_example_ends_at_its_optimum() {
        let inf = f64::INFINITY;
        let cols = vec![
            vec![1.0, 0.0, 0.0],
            vec![0.0, 1.0, 0.0],
            vec![0.0, 0.0, 1.0],
            vec![0.25, 0.5, 0.0],
            vec![-8.0, -12.0, 0.0],
            vec![-1.0, -0.5, 1.0],
            vec![9.0, 3.0, 0.0],
        ];
        let cost = [0.0, 0.0, 0.0, -0.75, 20.0, -0.5, 6.0];
        let v = run(&cols, &[0.0, 0.0, 1.0], &cost, &[0.0; 7], &[inf; 7]).unwrap();
        let value: f64 = cost.iter().zip(&v.x).map(|(c, x)| c * x).sum();
        assert!((value + 1.25).abs() < 1e-14, "{value}");
        assert!((v.x[3] - 1.0).abs() < 1e-14 && (v.x[5] - 1.0).abs() < 1e-14);
        assert!((v.x[0] - 0.75).abs() < 1e-14);
    }
}
