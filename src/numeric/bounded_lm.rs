//! Levenberg–Marquardt for least squares with bounds on the variables: min ½‖r(x)‖² over
//! lo ≤ x ≤ hi, with the Jacobian supplied.
//!
//! Each iteration fixes the variables held at a bound by the gradient (at the lower bound with
//! the gradient pushing down, or at the upper one pushing up), solves the damped Gauss–Newton
//! system (JᵀJ + λ·diag JᵀJ) δ = −Jᵀr for the others (Marquardt's scaling makes the step
//! independent of the variables' units), and projects the step onto the box. A step that
//! raises the cost, or whose evaluation fails, is retried with more damping. Deterministic: no
//! randomness, fixed iteration order.

use nalgebra::{DMatrix, DVector};

/// Residuals and Jacobian (rows: residuals, columns: variables) at a point, or None where the
/// model cannot be evaluated (treated as an infinitely bad point, as is one with a residual or
/// a derivative that is not finite).
pub type Evaluation = Option<(DVector<f64>, DMatrix<f64>)>;

/// `e`, or None where a residual or a derivative is not finite: a NaN in the Jacobian would
/// make the projected gradient read as zero (`f64::max` drops NaN) and stop the run as
/// converged wherever it appeared.
fn finite(e: Evaluation) -> Evaluation {
    e.filter(|(r, j)| r.iter().chain(j.iter()).all(|v| v.is_finite()))
}

#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub x: Vec<f64>,
    /// ½‖r‖² at `x`.
    pub cost: f64,
    pub iterations: usize,
    pub evaluations: usize,
    /// The projected gradient vanished, or no step could lower the cost further.
    pub converged: bool,
    /// The Jacobian at `x` (None where `x` could not be evaluated).
    pub jacobian: Option<DMatrix<f64>>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    pub max_iterations: usize,
    /// Stop when the last `window` accepted steps together lowered the cost by less than this
    /// fraction (a single step's gain says little where the cost carries the posture search's
    /// rounding noise).
    pub cost_tolerance: f64,
    pub window: usize,
    /// Stop when the projected gradient, scaled by each variable's range, is below this.
    pub gradient_tolerance: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_iterations: 200,
            cost_tolerance: 1e-6,
            window: 5,
            gradient_tolerance: 1e-10,
        }
    }
}

fn clamp(x: &DVector<f64>, lo: &[f64], hi: &[f64]) -> DVector<f64> {
    DVector::from_iterator(
        x.len(),
        x.iter().enumerate().map(|(i, v)| v.clamp(lo[i], hi[i])),
    )
}

/// Minimises from `x0` (clamped into the box) with `evaluate` giving residuals and Jacobian.
pub fn minimize(
    x0: &[f64],
    lo: &[f64],
    hi: &[f64],
    settings: Settings,
    mut evaluate: impl FnMut(&[f64]) -> Evaluation,
) -> Outcome {
    let n = x0.len();
    let mut x = clamp(&DVector::from_column_slice(x0), lo, hi);
    let mut evaluations = 1;
    let Some((mut r, mut j)) = finite(evaluate(x.as_slice())) else {
        return Outcome {
            x: x.as_slice().to_vec(),
            cost: f64::INFINITY,
            iterations: 0,
            evaluations,
            converged: false,
            jacobian: None,
        };
    };
    let mut cost = 0.5 * r.norm_squared();
    let mut lambda = 1e-3;
    // The factor damping grows by after a failed step, doubled at each failure in a row.
    let mut nu = 2.0;
    let mut converged = false;
    let mut iterations = 0;
    // Costs after each accepted step, the newest last (the start first).
    let mut history = vec![cost];
    while iterations < settings.max_iterations {
        iterations += 1;
        let g = j.transpose() * &r;
        // Projected gradient, in units of each variable's range.
        let pg = (0..n)
            .map(|i| {
                let step = (x[i] - g[i]).clamp(lo[i], hi[i]) - x[i];
                step.abs() / (hi[i] - lo[i]).max(f64::MIN_POSITIVE)
            })
            .fold(0.0, f64::max);
        if pg <= settings.gradient_tolerance {
            converged = true;
            break;
        }
        let free: Vec<usize> = (0..n)
            .filter(|&i| !((x[i] <= lo[i] && g[i] > 0.0) || (x[i] >= hi[i] && g[i] < 0.0)))
            .collect();
        let jf = j.select_columns(&free);
        let a = jf.transpose() * &jf;
        let gf = DVector::from_iterator(free.len(), free.iter().map(|&i| g[i]));
        let floor = 1e-12 * a.diagonal().max().max(f64::MIN_POSITIVE);
        let mut accepted = false;
        while lambda < 1e16 {
            let mut damped = a.clone();
            for k in 0..free.len() {
                damped[(k, k)] += lambda * a[(k, k)].max(floor);
            }
            let Some(chol) = damped.cholesky() else {
                lambda *= 4.0;
                continue;
            };
            let delta = chol.solve(&(-&gf));
            let mut trial = x.clone();
            for (k, &i) in free.iter().enumerate() {
                trial[i] += delta[k];
            }
            let trial = clamp(&trial, lo, hi);
            evaluations += 1;
            let trial_eval = finite(evaluate(trial.as_slice()));
            // The reduction the linear model predicted for the (projected) step.
            let predicted = cost - 0.5 * (&r + &j * (&trial - &x)).norm_squared();
            match trial_eval {
                Some((tr, tj)) if 0.5 * tr.norm_squared() < cost => {
                    let rho = (cost - 0.5 * tr.norm_squared()) / predicted.max(f64::MIN_POSITIVE);
                    let new_cost = 0.5 * tr.norm_squared();
                    x = trial;
                    r = tr;
                    j = tj;
                    cost = new_cost;
                    history.push(cost);
                    // Nielsen's update: less damping the better the model predicted the step.
                    lambda =
                        (lambda * (1.0 / 3.0f64).max(1.0 - (2.0 * rho - 1.0).powi(3))).max(1e-12);
                    nu = 2.0;
                    accepted = true;
                    if history.len() > settings.window {
                        let before = history[history.len() - 1 - settings.window];
                        if (before - cost) / before.max(f64::MIN_POSITIVE) < settings.cost_tolerance
                        {
                            converged = true;
                        }
                    }
                    break;
                }
                _ => {
                    lambda *= nu;
                    nu *= 2.0;
                }
            }
        }
        if !accepted {
            // No damping lowers the cost: a (local) minimum to the model's evaluation accuracy.
            converged = true;
            break;
        }
        if converged {
            break;
        }
    }
    Outcome {
        x: x.as_slice().to_vec(),
        cost,
        iterations,
        evaluations,
        converged,
        jacobian: Some(j),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock as residuals (10(x₂ − x₁²), 1 − x₁).
    fn rosenbrock(x: &[f64]) -> Evaluation {
        let r = DVector::from_vec(vec![10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0]]);
        let j = DMatrix::from_row_slice(2, 2, &[-20.0 * x[0], 10.0, -1.0, 0.0]);
        Some((r, j))
    }

    #[test]
    fn unbounded_rosenbrock_reaches_its_minimum() {
        let o = minimize(
            &[-1.2, 1.0],
            &[-10.0, -10.0],
            &[10.0, 10.0],
            Settings::default(),
            rosenbrock,
        );
        assert!(o.converged);
        assert!(
            (o.x[0] - 1.0).abs() < 1e-8 && (o.x[1] - 1.0).abs() < 1e-8,
            "{o:?}"
        );
    }

    #[test]
    fn a_bound_active_at_the_minimum_is_held() {
        // With x₁ ≤ 0.5 the minimum is on the bound: x₁ = 0.5, x₂ = x₁² = 0.25 (closed form:
        // for fixed x₁ the best x₂ zeroes the first residual, and the cost 1 − x₁ falls to the
        // bound). x₂ is pinned as far as the cost can tell: ½·100·(x₂ − 0.25)² vanishes
        // against 0.125 in double precision below |x₂ − 0.25| = √(0.125·2⁻⁵³/50) ≈ 1.1e-9.
        let o = minimize(
            &[-1.2, 1.0],
            &[-10.0, -10.0],
            &[0.5, 10.0],
            Settings::default(),
            rosenbrock,
        );
        assert!(o.converged);
        assert_eq!(o.x[0], 0.5);
        assert!((o.x[1] - 0.25).abs() < 2e-9, "{o:?}");
        assert!((o.cost - 0.125).abs() < 1e-12);
    }

    #[test]
    fn failed_evaluations_are_stepped_around() {
        // The model refuses x₁ > 0.9: the solver must stop below it, not fail.
        let o = minimize(
            &[-1.2, 1.0],
            &[-10.0, -10.0],
            &[10.0, 10.0],
            Settings::default(),
            |x| if x[0] > 0.9 { None } else { rosenbrock(x) },
        );
        assert!(
            o.x[0] <= 0.9 && o.cost.is_finite() && o.cost < 0.01,
            "{o:?}"
        );
    }

    #[test]
    fn a_jacobian_that_is_not_finite_is_a_failed_evaluation() {
        // Past x₁ = 0.9 the derivatives are NaN: taken as they are, the projected gradient
        // there reads as zero and the run would stop at the first such point as converged.
        let nan_past = |x: &[f64]| {
            rosenbrock(x).map(|(r, mut j)| {
                if x[0] > 0.9 {
                    j[(0, 0)] = f64::NAN;
                }
                (r, j)
            })
        };
        let from = |x0: &[f64]| {
            minimize(
                x0,
                &[-10.0, -10.0],
                &[10.0, 10.0],
                Settings::default(),
                nan_past,
            )
        };
        let o = from(&[-1.2, 1.0]);
        assert!(
            o.x[0] <= 0.9 && o.cost.is_finite() && o.cost < 0.01,
            "{o:?}"
        );
        // A start where the derivatives are NaN is a start that cannot be evaluated.
        let o = from(&[1.0, 1.0]);
        assert!(o.cost.is_infinite() && o.iterations == 0, "{o:?}");
    }
}
