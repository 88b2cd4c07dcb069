//! The fit's objective under the static method, with its Jacobian: the thesis method's rows
//! (`objective.rs`) with the static method's forces.
//!
//! Over every exercise simulated, at its peak (`statics.rs`):
//! - √w_e·(F*_e − T_e)/T_e for each fitted exercise (zero for the others), F*_e the largest
//!   static force over the family's traced points;
//! - per muscle, PENALTY·max(0, l̃ − 1.5), and for an active muscle also
//!   PENALTY·ramp(u)·min(0, l̃ − 0.5), l̃ the fibre at the least-effort pattern's force and u the
//!   muscle's share of its force range (the ramp from 0.01 to 0.05 as for the thesis method's
//!   gain);
//! - per muscle with u ≤ 0.05 (inactive), PASSIVE_PENALTY·(P_i/A − 0.04) while its passive force
//!   P_i exceeds 4 % of the active muscles' force A;
//! - per muscle and side of the band 0.65–1.35, MEAN_PENALTY·h(e) on its mean fibre length over
//!   the exercises.
//!
//! Derivatives at the held traced point: dF*/dp by the envelope, dF_m/dp of the pattern from its
//! optimality conditions (src/exercise/statics/sensitivity.rs), dl̃/dp = ∂l̃/∂F·dF_m/dp + the
//! muscle's own ∂l̃/∂p. tests/gradient.rs checks them against central differences.

use super::objective::{
    FREE_FIBRE, FREE_PASSIVE_SHARE, PASSIVE_PENALTY, PENALTY, Row, Variable, active_weight,
    assemble,
};
use super::statics::Peak;
use crate::model::{Model, MuscleParameter};
use nalgebra::{DMatrix, DVector};

/// A muscle whose force is above this share of its range is active (the activation where the
/// force is linear in it).
pub const ACTIVE_SHARE: f64 = 0.05;

/// The parameter number (2k Lom, 2k + 1 Lst of muscle k) of a variable.
fn parameter(v: &Variable) -> usize {
    2 * v.muscle + usize::from(v.kind == MuscleParameter::TendonSlackLength)
}

/// Residuals and Jacobian at the `peaks` of `model`; only the exercises marked in `fitted` have
/// a force residual.
pub fn residuals(
    model: &Model,
    peaks: &[Peak],
    fitted: &[bool],
    variables: &[Variable],
) -> (DVector<f64>, DMatrix<f64>) {
    let muscles = model.muscles.len();
    let nv = variables.len();
    let share = 1.0 / peaks.len().max(1) as f64;
    let mut mean = vec![0.0; muscles];
    let mut mean_derivative = DMatrix::<f64>::zeros(muscles, nv);
    let mut force_rows: Vec<Row> = Vec::with_capacity(peaks.len());
    let mut penalty_rows: Vec<Row> = Vec::new();
    for (k, peak) in peaks.iter().enumerate() {
        let target = &peak.target;
        let mut row = vec![0.0; nv];
        let mut residual = 0.0;
        if fitted[k] {
            let w = target.weight.sqrt() / target.force;
            residual = w * (peak.posture.largest.force - target.force);
            for (c, v) in variables.iter().enumerate() {
                row[c] = w * peak.force_derivatives[parameter(v)];
            }
        }
        force_rows.push((residual, row));
        let b = &peak.posture.bounds;
        // dF_i/dp_c, and the bounds' own derivatives (muscle i's parameters only).
        let dforce = |i: usize, c: usize| peak.pattern_derivatives[(i, parameter(&variables[c]))];
        let dbound = |i: usize, c: usize, active: bool| {
            let v = &variables[c];
            if v.muscle != i {
                return 0.0;
            }
            let d = if active {
                &peak.bounds[i].active
            } else {
                &peak.bounds[i].passive
            };
            match v.kind {
                MuscleParameter::OptimalFiberLength => d.optimal_fiber_length,
                MuscleParameter::TendonSlackLength => d.tendon_slack_length,
            }
        };
        let fibre = |i: usize, c: usize| {
            let f = &peak.fibres[i];
            let v = &variables[c];
            let own = if v.muscle != i {
                0.0
            } else {
                match v.kind {
                    MuscleParameter::OptimalFiberLength => f.per_optimal_fiber_length,
                    MuscleParameter::TendonSlackLength => f.per_tendon_slack_length,
                }
            };
            own + f.per_force * dforce(i, c)
        };
        let dshare = |i: usize, c: usize| {
            let span = b.active[i] - b.passive[i];
            if span <= 0.0 {
                return 0.0;
            }
            let u = peak.share(i);
            let dp = dbound(i, c, false);
            (dforce(i, c) - dp - u * (dbound(i, c, true) - dp)) / span
        };
        for i in 0..muscles {
            let l = peak.fibres[i].fibre;
            mean[i] += share * l;
            for c in 0..nv {
                mean_derivative[(i, c)] += share * fibre(i, c);
            }
            let (excess, weight, slope) = if l > FREE_FIBRE.1 {
                (l - FREE_FIBRE.1, PENALTY, 0.0)
            } else if l < FREE_FIBRE.0 {
                let (w, s) = active_weight(peak.share(i));
                (l - FREE_FIBRE.0, PENALTY * w, PENALTY * s)
            } else {
                (0.0, 0.0, 0.0)
            };
            if excess == 0.0 || (weight == 0.0 && slope == 0.0) {
                continue;
            }
            let row = (0..nv)
                .map(|c| weight * fibre(i, c) + excess * slope * dshare(i, c))
                .collect();
            penalty_rows.push((weight * excess, row));
        }
        // Antagonists' passive force against the active muscles' force.
        let active: Vec<usize> = (0..muscles)
            .filter(|&i| peak.share(i) > ACTIVE_SHARE)
            .collect();
        let total: f64 = active.iter().map(|&j| peak.pattern.muscle_forces[j]).sum();
        if total > 0.0 {
            for i in (0..muscles).filter(|i| !active.contains(i)) {
                let s = b.passive[i] / total;
                if s <= FREE_PASSIVE_SHARE {
                    continue;
                }
                let row = (0..nv)
                    .map(|c| {
                        let dtotal: f64 = active.iter().map(|&j| dforce(j, c)).sum();
                        PASSIVE_PENALTY * (dbound(i, c, false) - s * dtotal) / total
                    })
                    .collect();
                penalty_rows.push((PASSIVE_PENALTY * (s - FREE_PASSIVE_SHARE), row));
            }
        }
    }
    assemble(force_rows, penalty_rows, &mean, &mean_derivative, nv)
}
