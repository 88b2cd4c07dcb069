//! The fit's objective as residuals with their Jacobian.
//!
//! Residuals, in this order, over every exercise simulated (the fitted ones and the others):
//! - √w_e·(S_e − T_e)/T_e for each fitted exercise (zero for the others), S_e the soft maximum
//!   (τ = SOFT_SHARE·T_e) of the maximal force at the exercise's optimal posture and its rivals
//!   (the other local maxima within 2 %; re-found at every evaluation);
//! - for each exercise, peak (weighted by √ its softmax weight) and muscle,
//!   PENALTY·max(0, l̃ − 1.5) (passive force kept realistic), and for an active muscle also
//!   PENALTY·ramp(gain)·min(0, l̃ − 0.5) (kept on the active part of the force–length curve; an
//!   inactive muscle short of the band is slack and carries nothing; the ramp from gain 0.01 to
//!   0.05 keeps the cost continuous where a gain crosses the activation threshold), present
//!   only while non-zero;
//! - for each exercise, peak and inactive muscle, PASSIVE_PENALTY·(P_i/A − 0.04) while its
//!   passive force P_i exceeds 4 % of the active muscles' force A;
//! - for each muscle and each side of the band 0.65–1.35, MEAN_PENALTY·h(e) on its mean
//!   normalised fibre length over the exercises (the thesis's Table 10 ratio), e the outward
//!   excess and h a hinge rounded over 0.01, so that no muscle works on average far from its
//!   optimal length (the band sits 0.05 inside the 0.6–1.4 the thesis reports its optimum
//!   within, because a soft penalty lets the mean overshoot its band a little).
//!
//! The penalties watch every exercise, not only the fitted ones: they are about the fitted
//! model being plausible wherever it is used (fitting elevation and depression alone let the
//! protraction postures' passive forces grow to 100 times the measured forces).
//!
//! Derivatives: ∂F/∂p by the envelope theorem (src/exercise/gradient.rs), exact; the fibre
//! lengths, gains and muscle forces in the penalty rows move both with the muscle's own
//! parameters and with the posture's slide along its family (src/exercise/slide.rs); the
//! softmax weights' own derivatives are included. tests/gradient.rs checks the whole Jacobian
//! against central differences through the search.

use crate::exercise::gradient::muscle_force_derivatives;
use crate::exercise::slide::Slide;
use crate::exercise::{ExerciseResult, MuscleInExercise, NEGLIGIBLE_GAIN};
use crate::format::targets::Target;
use crate::model::{Model, MuscleParameter};
use crate::muscle::ForceDerivatives;
use nalgebra::{DMatrix, DVector};

/// Weight of a fibre-length excursion beyond ±0.5 Lom against a relative force error.
pub const PENALTY: f64 = 1.0;
/// The band of normalised fibre lengths the penalty leaves free.
pub const FREE_FIBRE: (f64, f64) = (0.5, 1.5);
/// Weight of a muscle's mean normalised fibre length beyond its band.
pub const MEAN_PENALTY: f64 = 10.0;
/// The band of mean normalised fibre lengths the penalty leaves free.
pub const FREE_MEAN_FIBRE: (f64, f64) = (0.65, 1.35);
/// The width (in l̄) over which the mean penalty's hinge is rounded.
pub const MEAN_SMOOTHING: f64 = 0.01;

/// ½(e + √(e² + ε²)) and its slope: max(0, e) rounded over ±ε (ε/2 at e = 0, ε²/4|e| far
/// inside). Several muscles' means sit on their band's edge at the optimum; with the exact
/// hinge the solver's steps crossed and re-crossed it (the row vanishing on one side), and the
/// fit crawled for thousands of iterations; rounded, every seed tried converges in 500–800.
fn smooth_hinge(e: f64, eps: f64) -> (f64, f64) {
    let root = (e * e + eps * eps).sqrt();
    (0.5 * (e + root), 0.5 * (1.0 + e / root))
}

/// Gains (N/N) over which the short-fibre penalty of an active muscle ramps in: from the
/// activation threshold to full weight.
pub const ACTIVE_RAMP: (f64, f64) = (NEGLIGIBLE_GAIN, 0.05);

/// 0 below the ramp, 1 above, linear between: how much a muscle's short-fibre penalty counts,
/// and its slope in the gain.
pub(crate) fn active_weight(gain: f64) -> (f64, f64) {
    let t = (gain - ACTIVE_RAMP.0) / (ACTIVE_RAMP.1 - ACTIVE_RAMP.0);
    if (0.0..=1.0).contains(&t) {
        (t, 1.0 / (ACTIVE_RAMP.1 - ACTIVE_RAMP.0))
    } else {
        (t.clamp(0.0, 1.0), 0.0)
    }
}

/// Weight of an inactive muscle's passive force beyond its band, per share of the active force.
pub const PASSIVE_PENALTY: f64 = 3.0;
/// The share of the exercise's active muscle force an inactive muscle's passive force may
/// reach unpenalised (inside the 5 % aimed at, as the mean band sits inside 0.6–1.4).
pub const FREE_PASSIVE_SHARE: f64 = 0.04;

/// A peak's share of the cost: √weight, its derivative per variable, and the posture's slide
/// per variable (dσ*/dp_c).
struct Weighted<'a> {
    root: f64,
    droot: &'a dyn Fn(usize) -> f64,
    sigma: &'a dyn Fn(usize) -> f64,
}

/// Penalty rows, √weight·PASSIVE_PENALTY·(s_i − FREE_PASSIVE_SHARE), for each inactive muscle
/// whose passive force P_i is a share s_i = P_i/A above the band of the active muscles' force
/// A = Σ F_j at a peak: antagonists pulling against the exercise (the thesis's optimum leaned
/// on up to 455 N of them). ds_i/dp = (dP_i/dp − s_i·dA/dp)/A, each force moving with its own
/// muscle's parameters and with the posture's slide.
fn passive_rows(
    variables: &[Variable],
    at: &[MuscleInExercise],
    own: &[ForceDerivatives],
    slide: &Option<Slide>,
    peak: &Weighted,
    rows: &mut Vec<Row>,
) {
    let (root_weight, sigma) = (peak.root, peak.sigma);
    let on = |m: &MuscleInExercise| m.activation == crate::exercise::Activation::On;
    let active: f64 = at.iter().filter(|m| on(m)).map(|m| m.state.force).sum();
    if active <= 0.0 || root_weight == 0.0 {
        return;
    }
    let over: Vec<usize> = (0..at.len())
        .filter(|&i| !on(&at[i]) && at[i].state.passive_force / active > FREE_PASSIVE_SHARE)
        .collect();
    if over.is_empty() {
        return;
    }
    // dF_j/dp_c of muscle j: its own parameters, and the slide.
    let dforce = |j: usize, c: usize| {
        let v = &variables[c];
        let held = if v.muscle == j {
            match v.kind {
                MuscleParameter::OptimalFiberLength => own[j].optimal_fiber_length,
                MuscleParameter::TendonSlackLength => own[j].tendon_slack_length,
            }
        } else {
            0.0
        };
        held + slide
            .as_ref()
            .map_or(0.0, |s| s.force_per_sigma[j] * sigma(c))
    };
    let dactive: Vec<f64> = (0..variables.len())
        .map(|c| {
            (0..at.len())
                .filter(|&j| on(&at[j]))
                .map(|j| dforce(j, c))
                .sum()
        })
        .collect();
    let scale = root_weight * PASSIVE_PENALTY;
    for i in over {
        let share = at[i].state.passive_force / active;
        let excess = share - FREE_PASSIVE_SHARE;
        let row = (0..variables.len())
            .map(|c| {
                scale * (dforce(i, c) - share * dactive[c]) / active
                    + PASSIVE_PENALTY * excess * (peak.droot)(c)
            })
            .collect();
        rows.push((scale * excess, row));
    }
}

/// The soft maximum's temperature as a share of the target force.
pub const SOFT_SHARE: f64 = 1e-3;

/// τ·ln Σ exp(F_k/τ) over the maximum and its rivals, and each one's weight in its derivative
/// (the softmax, the maximum's first). Where two local maxima of the force along the family
/// are close, the maximal force has a kink in the parameters (it follows whichever is higher),
/// and a least-squares step that lowers one lets the other take over: the fit stalled there.
/// The soft maximum is smooth and lies within τ·ln(1 + rivals) above the maximum, τ a
/// thousandth of the target.
fn soft_maximum(result: &ExerciseResult, tau: f64) -> (f64, Vec<f64>) {
    let mut weights: Vec<f64> = std::iter::once(1.0)
        .chain(
            result
                .rivals
                .iter()
                .map(|rival| ((rival.force - result.force) / tau).exp()),
        )
        .collect();
    let total: f64 = weights.iter().sum();
    weights.iter_mut().for_each(|w| *w /= total);
    (result.force + tau * total.ln(), weights)
}

/// One local maximum as the objective sees it: the muscles there, each muscle's own force
/// derivatives (not scaled by its gain), and how the posture slides.
type Peak<'a> = (
    &'a [MuscleInExercise],
    Vec<ForceDerivatives>,
    &'a Option<crate::exercise::slide::Slide>,
);

/// A residual row: its value and its derivative per variable.
pub(crate) type Row = (f64, Vec<f64>);

/// Which parameter a variable is.
/// The gradient's entry for a parameter: (∂F/∂p, ∂l̃/∂p).
fn derivatives(kind: MuscleParameter, d: &ForceDerivatives) -> (f64, f64) {
    match kind {
        MuscleParameter::OptimalFiberLength => {
            (d.optimal_fiber_length, d.fiber_per_optimal_fiber_length)
        }
        MuscleParameter::TendonSlackLength => {
            (d.tendon_slack_length, d.fiber_per_tendon_slack_length)
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    pub muscle: usize,
    pub kind: MuscleParameter,
    pub min: f64,
    pub max: f64,
}

/// Lom and Lst of every muscle, with the model's bounds or, where it has none, Lom within
/// ×0.25…×4 of its value and Lst within 0.0001 m…max(0.25 m, 2×its value) (docs/model.md).
pub fn variables(model: &Model) -> Vec<Variable> {
    let mut out = Vec::with_capacity(2 * model.muscles.len());
    for (i, m) in model.muscles.iter().enumerate() {
        let lom = m.optimal_fiber_length;
        out.push(Variable {
            muscle: i,
            kind: MuscleParameter::OptimalFiberLength,
            min: lom.min.unwrap_or(0.25 * lom.value),
            max: lom.max.unwrap_or(4.0 * lom.value),
        });
        let lst = m.tendon_slack_length;
        out.push(Variable {
            muscle: i,
            kind: MuscleParameter::TendonSlackLength,
            min: lst.min.unwrap_or(0.0001),
            max: lst.max.unwrap_or((2.0 * lst.value).max(0.25)),
        });
    }
    out
}

/// The values of `variables` in `model`.
pub fn values(model: &Model, variables: &[Variable]) -> Vec<f64> {
    variables
        .iter()
        .map(|v| v.kind.of(&model.muscles[v.muscle]).value)
        .collect()
}

/// Writes `x` into `model`.
pub fn set(model: &mut Model, variables: &[Variable], x: &[f64]) {
    for (v, &value) in variables.iter().zip(x) {
        v.kind.of_mut(&mut model.muscles[v.muscle]).value = value;
    }
}

/// Residuals and Jacobian of the exercises' results (of `model` at `variables'` values). Only
/// the exercises marked in `fitted` have a force residual (a zero row otherwise); the
/// fibre-length penalties watch every exercise, since the fitted model is meant for all of
/// them.
///
/// Each exercise's maximum and its rivals (the other near-maximal local maxima along its
/// family) enter with their soft-maximum weights: the force as their soft maximum, each
/// penalty row of each peak scaled by √weight (its share of the cost is the weight), the mean
/// fibre length as the weighted mean over the peaks. Penalties at the best posture alone
/// jumped when the best posture jumped to a rival, and the fit stalled on that jump: a step
/// that lowered the forces woke a penalty row at the other peak (seen as the cost alternating
/// between 1.886e-2 and 2.030e-2 for 60 iterations).
pub fn residuals(
    model: &Model,
    exercises: &[ExerciseResult],
    fitted: &[bool],
    variables: &[Variable],
) -> (DVector<f64>, DMatrix<f64>) {
    let muscles = model.muscles.len();
    let n = exercises.len();
    // Per muscle: the mean normalised fibre length and its derivative per variable.
    let mut mean = vec![0.0; muscles];
    let mut mean_derivative = DMatrix::<f64>::zeros(muscles, variables.len());
    let share = 1.0 / n.max(1) as f64;
    let mut force_rows: Vec<Row> = Vec::with_capacity(n);
    let mut penalty_rows: Vec<Row> = Vec::new();
    for (k, result) in exercises.iter().enumerate() {
        let target: &Target = &result.target;
        let tau = SOFT_SHARE * target.force.abs();
        let (force, weights) = soft_maximum(result, tau);
        let peaks: Vec<Peak> = std::iter::once((result.muscles.as_slice(), &result.slide))
            .chain(
                result
                    .rivals
                    .iter()
                    .map(|rival| (rival.muscles.as_slice(), &rival.slide)),
            )
            .map(|(m, slide)| (m, muscle_force_derivatives(model, m), slide))
            .collect();
        // dF_k/dp_c per peak and variable (the exercise force: each muscle's own derivative
        // times its gain), and the soft maximum's: Σ_k w_k dF_k/dp_c.
        let dforce: Vec<Vec<f64>> = peaks
            .iter()
            .map(|(at, own, _)| {
                variables
                    .iter()
                    .map(|v| at[v.muscle].gain * derivatives(v.kind, &own[v.muscle]).0)
                    .collect()
            })
            .collect();
        let dsoft: Vec<f64> = (0..variables.len())
            .map(|c| weights.iter().zip(&dforce).map(|(w, d)| w * d[c]).sum())
            .collect();
        let mut row = vec![0.0; variables.len()];
        let mut residual = 0.0;
        if fitted[k] {
            let w = target.weight.sqrt() / target.force;
            residual = w * (force - target.force);
            for (c, d) in dsoft.iter().enumerate() {
                row[c] = w * d;
            }
        }
        force_rows.push((residual, row));
        for (peak_index, (weight, (at, own, slide))) in weights.iter().zip(&peaks).enumerate() {
            // The weight's derivative: dw_k/dp = w_k (dF_k/dp − dS/dp)/τ.
            let dweight = |c: usize| weight * (dforce[peak_index][c] - dsoft[c]) / tau;
            // dl̃_i/dp_c: at the held posture, the muscle's own parameters only; with the
            // posture's slide along its family, every parameter.
            let sigma = |c: usize| {
                let v = &variables[c];
                slide.as_ref().map_or(0.0, |s| {
                    let (lom, lst) = s.sigma_per_parameter[v.muscle];
                    match v.kind {
                        MuscleParameter::OptimalFiberLength => lom,
                        MuscleParameter::TendonSlackLength => lst,
                    }
                })
            };
            let fibre = |i: usize, c: usize| {
                let v = &variables[c];
                let held = if v.muscle == i {
                    derivatives(v.kind, &own[i]).1
                } else {
                    0.0
                };
                held + slide
                    .as_ref()
                    .map_or(0.0, |s| s.fibre_per_sigma[i] * sigma(c))
            };
            // The gain moves only with the posture.
            let gain = |i: usize, c: usize| {
                slide
                    .as_ref()
                    .map_or(0.0, |s| s.gain_per_sigma[i] * sigma(c))
            };
            for (i, at) in at.iter().enumerate() {
                let l = at.state.normalized_fiber_length;
                mean[i] += share * weight * l;
                for c in 0..variables.len() {
                    mean_derivative[(i, c)] += share * (weight * fibre(i, c) + l * dweight(c));
                }
                // Long, any muscle's passive force would be unrealistic. Short, only an
                // active one matters (an inactive one is slack and carries nothing); its
                // weight ramps in with the gain so that a gain crossing the activation
                // threshold does not make the cost jump.
                // (excess, its weight, the weight's slope in the gain)
                let (excess, penalty, slope) = if l > FREE_FIBRE.1 {
                    (l - FREE_FIBRE.1, PENALTY, 0.0)
                } else if l < FREE_FIBRE.0 {
                    let (weight, slope) = active_weight(at.gain);
                    (l - FREE_FIBRE.0, PENALTY * weight, PENALTY * slope)
                } else {
                    (0.0, 0.0, 0.0)
                };
                let scale = penalty * weight.sqrt();
                if excess == 0.0 || (scale == 0.0 && slope == 0.0) {
                    continue;
                }
                // d(√w·penalty·excess)/dp = √w·penalty·dexcess/dp + penalty·excess·dw/dp/(2√w).
                let row = (0..variables.len())
                    .map(|c| {
                        scale * fibre(i, c)
                            + weight.sqrt() * excess * slope * gain(i, c)
                            + penalty * excess * dweight(c) / (2.0 * weight.sqrt())
                    })
                    .collect();
                penalty_rows.push((scale * excess, row));
            }
            let droot = |c: usize| dweight(c) / (2.0 * weight.sqrt());
            let peak = Weighted {
                root: weight.sqrt(),
                droot: &droot,
                sigma: &sigma,
            };
            passive_rows(variables, at, own, slide, &peak, &mut penalty_rows);
        }
    }
    assemble(
        force_rows,
        penalty_rows,
        &mean,
        &mean_derivative,
        variables.len(),
    )
}

/// Each muscle's two mean-band rows (a smooth hinge of the outward excess of its mean fibre
/// length `mean`, whose derivatives are `mean_derivative`), then every row stacked: the force
/// rows first, the penalty rows that are active, the mean rows; residuals and Jacobian.
pub(crate) fn assemble(
    force_rows: Vec<Row>,
    penalty_rows: Vec<Row>,
    mean: &[f64],
    mean_derivative: &DMatrix<f64>,
    variables: usize,
) -> (DVector<f64>, DMatrix<f64>) {
    let mut mean_rows: Vec<Row> = Vec::with_capacity(2 * mean.len());
    for (i, &l) in mean.iter().enumerate() {
        // Each side of the band (sign: dl̄/de).
        for (e, sign) in [(FREE_MEAN_FIBRE.0 - l, -1.0), (l - FREE_MEAN_FIBRE.1, 1.0)] {
            let (h, dh) = smooth_hinge(e, MEAN_SMOOTHING);
            let row = (0..variables)
                .map(|c| MEAN_PENALTY * dh * sign * mean_derivative[(i, c)])
                .collect();
            mean_rows.push((MEAN_PENALTY * h, row));
        }
    }
    let all: Vec<Row> = force_rows
        .into_iter()
        .chain(penalty_rows)
        .chain(mean_rows)
        .collect();
    let r = DVector::from_iterator(all.len(), all.iter().map(|(r, _)| *r));
    let j = DMatrix::from_fn(all.len(), variables, |row, c| all[row].1[c]);
    (r, j)
}
