//! A unit's equilibrium force as a function of its musculotendon length, tabulated.
//!
//! At a fixed activation the force of a unit depends on its musculotendon length alone. A fit
//! evaluation asks for it at every traced posture of every exercise (some 22,000 equilibria
//! for the default model) with the same parameters, so each unit is solved once at evenly
//! spaced lengths over the range the postures span, and the force between is the cubic Hermite
//! interpolant of the values and slopes there (exact slopes: [`Unit::force_per_length`]).
//! Used to scan the families and to refine their maxima; the forces a result reports are
//! solved exactly at its posture.

use super::{EquilibriumError, Unit};

/// Lengths tabulated per unit and activation level.
pub const NODES: usize = 48;

#[derive(Clone, Debug)]
pub struct ForceTable {
    unit: Unit,
    start: f64,
    step: f64,
    /// (force, dF/dL_mt) at each node, for activation 0 then 1.
    nodes: [Vec<(f64, f64)>; 2],
}

impl ForceTable {
    /// The table of `unit` over musculotendon lengths `range` (m).
    pub fn new(unit: Unit, range: (f64, f64)) -> Result<ForceTable, EquilibriumError> {
        let (lo, hi) = range;
        let step = ((hi - lo) / (NODES - 1) as f64).max(1e-9);
        let level = |activation: f64| -> Result<Vec<(f64, f64)>, EquilibriumError> {
            (0..NODES)
                .map(|k| {
                    let mtl = lo + step * k as f64;
                    let state = unit.equilibrium(mtl, activation)?;
                    Ok((state.force, unit.force_per_length(mtl, activation, &state)))
                })
                .collect()
        };
        Ok(ForceTable {
            unit,
            start: lo,
            step,
            nodes: [level(0.0)?, level(1.0)?],
        })
    }

    /// The force at `mtl` with activation `level` (0 or 1); solved exactly outside the table.
    pub fn force(&self, mtl: f64, level: f64) -> Result<f64, EquilibriumError> {
        let t = (mtl - self.start) / self.step;
        if !(t >= 0.0 && t <= (NODES - 1) as f64) {
            return Ok(self.unit.equilibrium(mtl, level)?.force);
        }
        let nodes = &self.nodes[usize::from(level > 0.5)];
        let k = (t as usize).min(NODES - 2);
        let u = t - k as f64;
        let ((f0, d0), (f1, d1)) = (nodes[k], nodes[k + 1]);
        let (u2, u3) = (u * u, u * u * u);
        Ok((2.0 * u3 - 3.0 * u2 + 1.0) * f0
            + (u3 - 2.0 * u2 + u) * self.step * d0
            + (-2.0 * u3 + 3.0 * u2) * f1
            + (u3 - u2) * self.step * d1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::document::CurveSet;
    use crate::muscle::Curves;

    #[test]
    fn matches_the_equilibrium_between_nodes() {
        for set in [CurveSet::Thesis, CurveSet::Thelen2003] {
            let unit = Unit {
                optimal_fiber_length: 0.12,
                tendon_slack_length: 0.10,
                max_isometric_force: 800.0,
                pennation_angle: 0.2,
                curves: Curves {
                    set,
                    tendon_strain_at_fom: 0.0335,
                },
                rigid_tendon: false,
            };
            let table = ForceTable::new(unit, (0.17, 0.26)).unwrap();
            let mut worst = 0.0f64;
            for k in 0..=1000 {
                let mtl = 0.17 + 0.09 * k as f64 / 1000.0;
                for level in [0.0, 1.0] {
                    let exact = unit.equilibrium(mtl, level).unwrap().force;
                    worst = worst.max((table.force(mtl, level).unwrap() - exact).abs());
                }
            }
            // 48 nodes over 9 cm (1.9 mm apart) on curves that are C¹ (the thesis's f_L
            // between its knots) or smooth: within 1e-4 Fom (the cubic's h⁴ error; measured
            // 0.065 N of 800 N for the thesis curves). The scan only ranks postures with it.
            assert!(worst < 1e-4 * 800.0, "{set:?}: {worst}");
            // Outside the table: the equilibrium itself.
            let out = table.force(0.3, 1.0).unwrap();
            assert_eq!(out, unit.equilibrium(0.3, 1.0).unwrap().force);
        }
    }
}
