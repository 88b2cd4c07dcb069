//! Fibre–tendon equilibrium of a Hill-type musculotendon unit at rest (no fibre velocity):
//! the fibre length at which the tendon force equals the fibre force along the tendon,
//!   f_T(ε)·Fom = (a·f_L(l̃) + f_P(l̃))·Fom·cos α,
//! with the constant-thickness pennation model (l_f sin α = Lom sin α₀) and the tendon length
//! L_mt − l_f cos α = Lst (1 + ε).
//!
//! The residual falls monotonically with the fibre length wherever the tendon is stiffer than the
//! fibre (true for every bundle here by a factor above 20), so the root is unique; it is found by
//! Newton's method kept inside a bracket that is halved whenever a step would leave it.

use super::curves::Curves;

/// What the solve needs of one musculotendon unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    /// Lom, m.
    pub optimal_fiber_length: f64,
    /// Lst, m.
    pub tendon_slack_length: f64,
    /// Fom, N.
    pub max_isometric_force: f64,
    /// α₀, rad.
    pub pennation_angle: f64,
    pub curves: Curves,
    /// A rigid tendon stays at its slack length.
    pub rigid_tendon: bool,
}

/// The equilibrium state. Forces are along the tendon, N; `active + passive = force`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// m.
    pub fiber_length: f64,
    /// l_f / Lom.
    pub normalized_fiber_length: f64,
    /// rad.
    pub pennation_angle: f64,
    /// m.
    pub tendon_length: f64,
    pub tendon_strain: f64,
    pub active_force: f64,
    pub passive_force: f64,
    /// The tendon force, N.
    pub force: f64,
    /// The unit is shorter than its slack tendon: it carries no force (the fibre buckles).
    pub slack: bool,
    /// Newton iterations used.
    pub iterations: u32,
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EquilibriumError {
    #[error(
        "fibre–tendon equilibrium did not converge in {iterations} iterations (musculotendon length {length} m, residual {residual:.3e} Fom)"
    )]
    NotConverged {
        length: f64,
        iterations: u32,
        residual: f64,
    },
    #[error("musculotendon length {0} m is not a finite positive number")]
    BadLength(f64),
}

/// The residual of the equilibrium at one fibre length and its partial derivatives.
#[derive(Clone, Copy, Debug)]
pub(super) struct Partials {
    /// f_T − fibre force along the tendon, Fom units.
    pub residual: f64,
    /// d residual / d l̃ (the musculotendon length and the parameters held).
    pub slope: f64,
    /// f_T and df_T/dε.
    pub tendon: (f64, f64),
    /// The fibre's projection on the tendon, m, and its derivative in l̃.
    pub projection: f64,
    pub dprojection: f64,
    /// (a f_L + f_P)·cos α, Fom units, and its derivative in l̃.
    pub fibre: f64,
    pub dfibre: f64,
}

const TOLERANCE: f64 = 1e-12;
const MAX_ITERATIONS: u32 = 100;

impl Unit {
    fn thickness(&self) -> f64 {
        self.optimal_fiber_length * self.pennation_angle.sin()
    }

    /// The normalised fibre length where the tendon is exactly slack at musculotendon length
    /// `mtl` (> Lst), `h` the thickness: the longest the fibre can be.
    fn slack_fibre(&self, mtl: f64, h: f64) -> f64 {
        ((mtl - self.tendon_slack_length).powi(2) + h * h).sqrt() / self.optimal_fiber_length
    }

    /// The state with the fibre at normalised length `l` (given a tendon strain from the
    /// geometry), and the residual f_T − fibre force (Fom units) with the partial derivatives
    /// the solve and the parameter sensitivities need.
    pub(super) fn evaluate(&self, mtl: f64, l: f64, activation: f64) -> (State, Partials) {
        self.evaluate_with(mtl, l, activation, self.thickness())
    }

    /// `evaluate` with the fibre's thickness `h` = Lom·sin α0 given (the solve's iterations take
    /// it once: in a profile the sine was an eighth of a static fit's time).
    fn evaluate_with(&self, mtl: f64, l: f64, activation: f64, h: f64) -> (State, Partials) {
        let lom = self.optimal_fiber_length;
        let fiber = l * lom;
        let proj = (fiber * fiber - h * h).max(0.0).sqrt();
        let cos = if fiber > 0.0 { proj / fiber } else { 0.0 };
        let tendon_length = mtl - proj;
        let strain = tendon_length / self.tendon_slack_length - 1.0;
        let (ft, dft) = self.curves.tendon(strain);
        let (fl, dfl) = self.curves.active(l);
        let (fp, dfp) = self.curves.passive(l);
        let along = activation * fl + fp;
        // d(proj)/dl = l·Lom²/proj; d(cos)/dl = h²/(l² Lom proj).
        let dproj = if proj > 0.0 {
            l * lom * lom / proj
        } else {
            f64::INFINITY
        };
        let dcos = if proj > 0.0 {
            h * h / (fiber * fiber * proj) * lom
        } else {
            0.0
        };
        let dfibre = (activation * dfl + dfp) * cos + along * dcos;
        let fom = self.max_isometric_force;
        let state = State {
            fiber_length: fiber,
            normalized_fiber_length: l,
            pennation_angle: cos.clamp(-1.0, 1.0).acos(),
            tendon_length,
            tendon_strain: strain,
            active_force: activation * fl * cos * fom,
            passive_force: fp * cos * fom,
            force: ft * fom,
            slack: false,
            iterations: 0,
        };
        let partials = Partials {
            residual: ft - along * cos,
            slope: -dft * dproj / self.tendon_slack_length - dfibre,
            tendon: (ft, dft),
            projection: proj,
            dprojection: dproj,
            fibre: along * cos,
            dfibre,
        };
        (state, partials)
    }

    /// The slack state: no force, the fibre taking what the slack tendon leaves.
    fn slack(&self, mtl: f64) -> State {
        let fiber = (mtl - self.tendon_slack_length).max(0.0);
        State {
            fiber_length: fiber,
            normalized_fiber_length: fiber / self.optimal_fiber_length,
            pennation_angle: self.pennation_angle,
            tendon_length: mtl.min(self.tendon_slack_length),
            tendon_strain: 0.0,
            active_force: 0.0,
            passive_force: 0.0,
            force: 0.0,
            slack: true,
            iterations: 0,
        }
    }

    /// An upper bound on the equilibrium force at activation 1 and musculotendon length `mtl`
    /// (m), N, without solving (to rounding): the fibre is no longer than where the tendon is
    /// slack (l̃_s), so its force along the tendon, (f_L + f_P)·cos α·Fom, is at most
    /// (f_L(min(l̃_s, peak)) + f_P(l̃_s))·Fom, f_P rising with length and f_L with it up to its
    /// peak.
    pub fn full_force_ceiling(&self, mtl: f64) -> f64 {
        let lst = self.tendon_slack_length;
        if !mtl.is_finite() {
            return f64::INFINITY;
        }
        if mtl <= lst {
            return 0.0;
        }
        let slack = self.slack_fibre(mtl, self.thickness());
        let active = self.curves.active(slack.min(self.curves.active_peak())).0;
        (active + self.curves.passive(slack).0) * self.max_isometric_force
    }

    /// The equilibrium at musculotendon length `mtl` (m) and activation `a` ∈ [0, 1].
    pub fn equilibrium(&self, mtl: f64, activation: f64) -> Result<State, EquilibriumError> {
        if !(mtl.is_finite() && mtl > 0.0) {
            return Err(EquilibriumError::BadLength(mtl));
        }
        let lom = self.optimal_fiber_length;
        let h = self.thickness();
        let lst = self.tendon_slack_length;
        if mtl <= lst {
            return Ok(self.slack(mtl));
        }
        let hi = self.slack_fibre(mtl, h);
        if self.rigid_tendon {
            let (mut state, _) = self.evaluate_with(mtl, hi, activation, h);
            state.tendon_length = lst;
            state.tendon_strain = 0.0;
            state.force = state.active_force + state.passive_force;
            return Ok(state);
        }
        // r(lo) > 0 (the fibre is perpendicular, the tendon takes the whole length), r(hi) ≤ 0.
        let mut lo = h / lom;
        let mut hi = hi;
        // Start where a stiff tendon would put it: just short of slack.
        let mut l =
            hi - (self.curves.tendon_strain(activation + 0.01) * lst / lom).min(0.5 * (hi - lo));
        let mut residual = f64::INFINITY;
        for iteration in 1..=MAX_ITERATIONS {
            let (mut state, d) = self.evaluate_with(mtl, l, activation, h);
            let (r, slope) = (d.residual, d.slope);
            residual = r;
            if r.abs() <= TOLERANCE {
                state.iterations = iteration;
                return Ok(state);
            }
            if r > 0.0 {
                lo = l;
            } else {
                hi = l;
            }
            let newton = l - r / slope;
            l = if slope < 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo <= 1e-15 * hi {
                let (mut state, _) = self.evaluate_with(mtl, l, activation, h);
                state.iterations = iteration;
                return Ok(state);
            }
        }
        Err(EquilibriumError::NotConverged {
            length: mtl,
            iterations: MAX_ITERATIONS,
            residual,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::document::CurveSet;

    fn unit(set: CurveSet, pennation: f64) -> Unit {
        Unit {
            optimal_fiber_length: 0.12,
            tendon_slack_length: 0.25,
            max_isometric_force: 1000.0,
            pennation_angle: pennation,
            curves: Curves {
                set,
                tendon_strain_at_fom: 0.0335,
            },
            rigid_tendon: false,
        }
    }

    /// The ceiling is above the full force (to rounding) at every length, slack to far
    /// stretched, rigid or compliant tendon, and within 2 % of it where the tendon is rigid and
    /// the fibre short of its peak (it then differs only by cos α).
    #[test]
    fn the_full_force_ceiling_is_above_the_full_force() {
        for set in [CurveSet::Thesis, CurveSet::Thelen2003] {
            for pennation in [0.0, 0.3] {
                for rigid_tendon in [false, true] {
                    let u = Unit {
                        rigid_tendon,
                        ..unit(set, pennation)
                    };
                    for k in 0..=400 {
                        let mtl = 0.2 + 0.25 * k as f64 / 400.0;
                        // Just above slack Thelen's f_L, which never reaches zero, outpulls the
                        // tendon at every fibre length of an unpennated fibre: no equilibrium,
                        // and the solve says so.
                        let Ok(state) = u.equilibrium(mtl, 1.0) else {
                            assert!(set == CurveSet::Thelen2003 && mtl < 0.255, "{mtl}");
                            continue;
                        };
                        let full = state.force;
                        let ceiling = u.full_force_ceiling(mtl);
                        // (Where they are the same formula, to rounding.)
                        assert!(
                            ceiling >= full * (1.0 - 1e-12),
                            "{set:?} {pennation} {mtl}: {ceiling} < {full}"
                        );
                        let l = (mtl - 0.25) / 0.12;
                        if rigid_tendon && pennation == 0.0 && l > 0.5 && l < 0.9 {
                            assert!(ceiling <= 1.02 * full, "{set:?} {mtl}: {ceiling} {full}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn tendon_and_fibre_forces_balance() {
        for set in [CurveSet::Thesis, CurveSet::Thelen2003] {
            for pennation in [0.0, 0.3] {
                let u = unit(set, pennation);
                for mtl in [0.30, 0.34, 0.37, 0.40, 0.45] {
                    for a in [0.0, 0.5, 1.0] {
                        let s = u.equilibrium(mtl, a).unwrap();
                        assert!(
                            (s.active_force + s.passive_force - s.force).abs() < 1e-8,
                            "{set:?} {mtl} {a}: {s:?}"
                        );
                        let h = 0.12 * pennation.sin();
                        assert!((s.fiber_length * s.pennation_angle.sin() - h).abs() < 1e-12);
                        let along = s.fiber_length * s.pennation_angle.cos();
                        assert!((along + s.tendon_length - mtl).abs() < 1e-12);
                        assert!(s.iterations < 20, "{} iterations", s.iterations);
                    }
                }
            }
        }
    }

    #[test]
    fn a_slack_unit_carries_nothing_and_a_rigid_tendon_keeps_its_length() {
        let u = unit(CurveSet::Thesis, 0.0);
        let s = u.equilibrium(0.2, 1.0).unwrap();
        assert!(s.slack && s.force == 0.0);
        let rigid = Unit {
            rigid_tendon: true,
            ..u
        };
        let s = rigid.equilibrium(0.37, 1.0).unwrap();
        assert!((s.fiber_length - 0.12).abs() < 1e-15 && s.tendon_length == 0.25);
        assert!((s.force - 1000.0 * (0.9924 + 0.01)).abs() < 1e-9);
        assert!(u.equilibrium(f64::NAN, 1.0).is_err());
    }
}
