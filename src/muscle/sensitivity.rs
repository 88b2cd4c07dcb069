//! How the equilibrium tendon force of a unit at a fixed musculotendon length moves with its
//! optimal fibre length Lom and tendon slack length Lst: the partial derivatives the fit's
//! gradient is made of (docs/method.md §7: by the envelope theorem the maximal exercise force moves
//! with a parameter as its partial derivative at the optimal posture, and the exercise force is
//! Σ gain·force with gains that do not depend on the parameters).
//!
//! With the constant-thickness pennation model the fibre's projection on the tendon is
//! Lom·P(l̃), P = √(l̃² − sin²α₀), and cos α = P/l̃ does not depend on Lom. The equilibrium
//! R(l̃; Lom, Lst) = f_T(ε) − (a f_L + f_P)(l̃)·P/l̃ = 0 with ε = (L_mt − Lom·P)/Lst − 1 defines
//! l̃ implicitly: dl̃/dp = −(∂R/∂p)/(∂R/∂l̃), and F = Fom·f_T(ε).

use super::equilibrium::{State, Unit};

/// ∂F/∂Lom and ∂F/∂Lst of the tendon force, N/m, and of the normalised fibre length, 1/m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceDerivatives {
    pub optimal_fiber_length: f64,
    pub tendon_slack_length: f64,
    pub fiber_per_optimal_fiber_length: f64,
    pub fiber_per_tendon_slack_length: f64,
}

impl Unit {
    /// The derivatives of the force of `state` (the equilibrium at `mtl`, `activation`).
    /// `dfom_dlom` is how Fom moves with Lom: −Fom/Lom when it comes from a volume, 0 when
    /// given.
    pub fn force_derivatives(
        &self,
        mtl: f64,
        activation: f64,
        state: &State,
        dfom_dlom: f64,
    ) -> ForceDerivatives {
        if state.slack {
            // Slack means L_mt ≤ Lst: no force and no fibre length, on both sides of any small
            // move (the onset of tension is measure-zero).
            return ForceDerivatives {
                optimal_fiber_length: 0.0,
                tendon_slack_length: 0.0,
                fiber_per_optimal_fiber_length: 0.0,
                fiber_per_tendon_slack_length: 0.0,
            };
        }
        let lom = self.optimal_fiber_length;
        let lst = self.tendon_slack_length;
        let fom = self.max_isometric_force;
        let l = state.normalized_fiber_length;
        let (_, d) = self.evaluate(mtl, l, activation);
        if self.rigid_tendon {
            // l̃ = √(((L_mt − Lst)/Lom)² + sin²α₀): the fibre takes what the tendon leaves.
            let g = mtl - lst;
            let dl_dlst = -g / (lom * lom * l);
            let dl_dlom = -g * g / (lom * lom * lom * l);
            return ForceDerivatives {
                optimal_fiber_length: dfom_dlom * d.fibre + fom * d.dfibre * dl_dlom,
                tendon_slack_length: fom * d.dfibre * dl_dlst,
                fiber_per_optimal_fiber_length: dl_dlom,
                fiber_per_tendon_slack_length: dl_dlst,
            };
        }
        let (ft, dft) = d.tendon;
        // ε = (L_mt − proj)/Lst − 1 with proj = Lom·P(l̃).
        let de_dl = -d.dprojection / lst;
        let de_dlom = -d.projection / (lom * lst);
        let de_dlst = -(1.0 + state.tendon_strain) / lst;
        // R = f_T(ε) − fibre(l̃); d.slope = ∂R/∂l̃.
        let dl = |de_dparam: f64| -(dft * de_dparam) / d.slope;
        ForceDerivatives {
            optimal_fiber_length: dfom_dlom * ft + fom * dft * (de_dl * dl(de_dlom) + de_dlom),
            tendon_slack_length: fom * dft * (de_dl * dl(de_dlst) + de_dlst),
            fiber_per_optimal_fiber_length: dl(de_dlom),
            fiber_per_tendon_slack_length: dl(de_dlst),
        }
    }

    /// dF/dL_mt of the tendon force of `state` (the equilibrium at `mtl`, `activation`), N/m:
    /// with R = f_T(ε) − fibre(l̃) = 0 and ε = (L_mt − Lom·P(l̃))/Lst − 1,
    /// dl̃/dL_mt = −(f_T′/Lst)/(∂R/∂l̃) and dF/dL_mt = Fom·f_T′·(1 − Lom·P′·dl̃/dL_mt)/Lst.
    pub fn force_per_length(&self, mtl: f64, activation: f64, state: &State) -> f64 {
        if state.slack {
            return 0.0;
        }
        let lom = self.optimal_fiber_length;
        let lst = self.tendon_slack_length;
        let fom = self.max_isometric_force;
        let l = state.normalized_fiber_length;
        let (_, d) = self.evaluate(mtl, l, activation);
        if self.rigid_tendon {
            // l̃ = √((L_mt − Lst)² + h²)/Lom.
            let dl = (mtl - lst) / (lom * lom * l);
            return fom * d.dfibre * dl;
        }
        let (_, dft) = d.tendon;
        let dl = -(dft / lst) / d.slope;
        fom * dft * (1.0 - d.dprojection * dl) / lst
    }
}

/// The normalised fibre length where a unit carries a given tendon force at a given length, and
/// its partial derivatives in the force and (the force held) in Lom and Lst.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FibreAtForce {
    pub fibre: f64,
    /// 1/N.
    pub per_force: f64,
    /// 1/m.
    pub per_optimal_fiber_length: f64,
    pub per_tendon_slack_length: f64,
}

impl Unit {
    /// The fibre at musculotendon length `mtl` carrying tendon force `force` (N, from the
    /// passive to the full force): the tendon stretches to the strain ε where f_T(ε) = F/Fom
    /// (none for a rigid tendon), leaving the fibre the projection L_mt − Lst(1 + ε), so
    /// l̃ = √((proj/Lom)² + sin²α₀). It is how the static method's forces set the fibre lengths;
    /// `dfom_dlom` as for `force_derivatives`.
    pub fn fibre_at_force(&self, mtl: f64, force: f64, dfom_dlom: f64) -> FibreAtForce {
        let lom = self.optimal_fiber_length;
        let lst = self.tendon_slack_length;
        let fom = self.max_isometric_force;
        let sin = self.pennation_angle.sin();
        let (strain, de_df) = if self.rigid_tendon || force <= 0.0 {
            (0.0, 0.0)
        } else {
            let strain = self.curves.tendon_strain(force / fom);
            (strain, 1.0 / self.curves.tendon(strain).1)
        };
        let proj = mtl - lst * (1.0 + strain);
        if proj <= 0.0 {
            // The tendon takes the whole length: no fibre projection, on both sides of any
            // small move (as a slack unit's force derivatives), where the formulas below divide
            // 0 by 0 without pennation.
            return FibreAtForce {
                fibre: sin,
                per_force: 0.0,
                per_optimal_fiber_length: 0.0,
                per_tendon_slack_length: 0.0,
            };
        }
        let l = ((proj / lom).powi(2) + sin * sin).sqrt();
        // ∂l̃/∂proj, and how proj moves with F and Lom through the strain.
        let dl_dproj = proj / (lom * lom * l);
        let dproj_df = -lst * de_df / fom;
        let dproj_dlom = lst * de_df * force * dfom_dlom / (fom * fom);
        FibreAtForce {
            fibre: l,
            per_force: dl_dproj * dproj_df,
            per_optimal_fiber_length: dl_dproj * dproj_dlom - proj * proj / (lom.powi(3) * l),
            per_tendon_slack_length: -dl_dproj * (1.0 + strain),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::document::CurveSet;
    use crate::muscle::Curves;

    /// A unit whose Fom comes from a volume (120 N·m / Lom) when `by_volume`, else 1000 N.
    fn unit(
        set: CurveSet,
        pennation: f64,
        rigid: bool,
        by_volume: bool,
        lom: f64,
        lst: f64,
    ) -> Unit {
        Unit {
            optimal_fiber_length: lom,
            tendon_slack_length: lst,
            max_isometric_force: if by_volume { 120.0 / lom } else { 1000.0 },
            pennation_angle: pennation,
            curves: Curves {
                set,
                tendon_strain_at_fom: 0.0335,
            },
            rigid_tendon: rigid,
        }
    }

    #[test]
    fn derivatives_equal_central_differences() {
        let (lom, lst) = (0.12, 0.10);
        let mut checked = 0;
        for set in [CurveSet::Thesis, CurveSet::Thelen2003] {
            for pen in [0.0, 0.3] {
                for rigid in [false, true] {
                    for by_volume in [true, false] {
                        // Fibre lengths from about 0.6 to 1.35 Lom: inside the smooth part of
                        // every curve (the thesis curve's linear extensions and the tendon's
                        // slack kink lie outside), and between the thesis curve's knots (every
                        // 0.025 l̃, where it is only C¹).
                        for mtl in [0.1765, 0.1912, 0.2113, 0.2341, 0.2587] {
                            for a in [0.0, 1.0] {
                                let f = |lom: f64, lst: f64| {
                                    unit(set, pen, rigid, by_volume, lom, lst)
                                        .equilibrium(mtl, a)
                                        .unwrap()
                                        .force
                                };
                                let u = unit(set, pen, rigid, by_volume, lom, lst);
                                let state = u.equilibrium(mtl, a).unwrap();
                                if state.force < 1.0 {
                                    continue;
                                }
                                let dfom = if by_volume {
                                    -u.max_isometric_force / lom
                                } else {
                                    0.0
                                };
                                let d = u.force_derivatives(mtl, a, &state, dfom);
                                let h = 1e-7;
                                let fd_lom = (f(lom + h, lst) - f(lom - h, lst)) / (2.0 * h);
                                let fd_lst = (f(lom, lst + h) - f(lom, lst - h)) / (2.0 * h);
                                let l = |lom: f64, lst: f64| {
                                    unit(set, pen, rigid, by_volume, lom, lst)
                                        .equilibrium(mtl, a)
                                        .unwrap()
                                        .normalized_fiber_length
                                };
                                let fdl_lom = (l(lom + h, lst) - l(lom - h, lst)) / (2.0 * h);
                                let fdl_lst = (l(lom, lst + h) - l(lom, lst - h)) / (2.0 * h);
                                for (what, analytic, fd) in [
                                    ("l̃/Lom", d.fiber_per_optimal_fiber_length, fdl_lom),
                                    ("l̃/Lst", d.fiber_per_tendon_slack_length, fdl_lst),
                                ] {
                                    assert!(
                                        (analytic - fd).abs() <= 1e-6 / lom,
                                        "{set:?} pen {pen} rigid {rigid} mtl {mtl} a {a} {what}: {analytic} vs {fd}"
                                    );
                                }
                                let scale = u.max_isometric_force / lom;
                                for (what, analytic, fd) in [
                                    ("Lom", d.optimal_fiber_length, fd_lom),
                                    ("Lst", d.tendon_slack_length, fd_lst),
                                ] {
                                    assert!(
                                        (analytic - fd).abs() <= 1e-6 * scale,
                                        "{set:?} pen {pen} rigid {rigid} volume {by_volume} mtl {mtl} a {a} {what}: {analytic} vs {fd} (l̃ {})",
                                        state.normalized_fiber_length
                                    );
                                }
                                checked += 1;
                            }
                        }
                    }
                }
            }
        }
        assert!(checked >= 60, "only {checked} cases carried force");
    }

    #[test]
    fn a_slack_unit_has_no_sensitivity() {
        let u = unit(CurveSet::Thesis, 0.0, false, true, 0.12, 0.25);
        let s = u.equilibrium(0.2, 1.0).unwrap();
        let d = u.force_derivatives(0.2, 1.0, &s, -u.max_isometric_force / 0.12);
        assert_eq!((d.optimal_fiber_length, d.tendon_slack_length), (0.0, 0.0));
        assert_eq!(
            (
                d.fiber_per_optimal_fiber_length,
                d.fiber_per_tendon_slack_length
            ),
            (0.0, 0.0)
        );
    }

    #[test]
    fn force_per_length_equals_central_differences() {
        let mut checked = 0;
        for set in [CurveSet::Thesis, CurveSet::Thelen2003] {
            for pen in [0.0, 0.3] {
                for rigid in [false, true] {
                    let u = unit(set, pen, rigid, true, 0.12, 0.10);
                    for mtl in [0.1765, 0.1912, 0.2113, 0.2341, 0.2587] {
                        for a in [0.0, 1.0] {
                            let state = u.equilibrium(mtl, a).unwrap();
                            if state.force < 1.0 {
                                continue;
                            }
                            let h = 1e-7;
                            let f = |x: f64| u.equilibrium(x, a).unwrap().force;
                            let fd = (f(mtl + h) - f(mtl - h)) / (2.0 * h);
                            let d = u.force_per_length(mtl, a, &state);
                            assert!(
                                (d - fd).abs() <= 1e-5 * fd.abs().max(1.0),
                                "{set:?} {pen} {rigid} {mtl} {a}: {d} vs {fd}"
                            );
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert!(checked > 40, "{checked}");
    }

    #[test]
    fn the_fibre_at_a_force_is_the_equilibrium_fibre_and_its_derivatives_central_differences() {
        let mut checked = 0;
        for set in [CurveSet::Thesis, CurveSet::Thelen2003] {
            for pen in [0.0, 0.3] {
                for rigid in [false, true] {
                    for by_volume in [true, false] {
                        let (lom, lst) = (0.12, 0.10);
                        let make = |lom: f64, lst: f64| unit(set, pen, rigid, by_volume, lom, lst);
                        let u = make(lom, lst);
                        let dfom = |u: &Unit| {
                            if by_volume {
                                -u.max_isometric_force / u.optimal_fiber_length
                            } else {
                                0.0
                            }
                        };
                        for mtl in [0.1912, 0.2113, 0.2341] {
                            for a in [0.0, 0.3, 1.0] {
                                let state = u.equilibrium(mtl, a).unwrap();
                                let at = u.fibre_at_force(mtl, state.force, dfom(&u));
                                assert!(
                                    (at.fibre - state.normalized_fiber_length).abs() <= 1e-9,
                                    "{set:?} {pen} {rigid} {mtl} {a}: {} vs {}",
                                    at.fibre,
                                    state.normalized_fiber_length
                                );
                                let f = state.force;
                                let l = |lom: f64, lst: f64, f: f64| {
                                    let u = make(lom, lst);
                                    u.fibre_at_force(mtl, f, dfom(&u)).fibre
                                };
                                if f < 1e-3 {
                                    // No force: the tendon is slack, its strain one-sided.
                                    continue;
                                }
                                let (h, hf) = (1e-7, 1e-4 * f);
                                for (what, analytic, fd) in [
                                    (
                                        "F",
                                        at.per_force,
                                        (l(lom, lst, f + hf) - l(lom, lst, f - hf)) / (2.0 * hf),
                                    ),
                                    (
                                        "Lom",
                                        at.per_optimal_fiber_length,
                                        (l(lom + h, lst, f) - l(lom - h, lst, f)) / (2.0 * h),
                                    ),
                                    (
                                        "Lst",
                                        at.per_tendon_slack_length,
                                        (l(lom, lst + h, f) - l(lom, lst - h, f)) / (2.0 * h),
                                    ),
                                ] {
                                    assert!(
                                        (analytic - fd).abs() <= 1e-6 * analytic.abs().max(1e-3),
                                        "{set:?} {pen} {rigid} {by_volume} {mtl} {a} {what}: {analytic} vs {fd}"
                                    );
                                }
                                checked += 1;
                            }
                        }
                    }
                }
            }
        }
        assert!(checked >= 100, "{checked}");
    }

    /// A unit shorter than its tendon's slack length has no fibre projection: without
    /// pennation the fibre is 0 and its derivatives 0 (what central differences give there),
    /// not 0/0; with pennation the fibre is sin α₀.
    #[test]
    fn a_unit_shorter_than_its_tendon_has_a_finite_fibre() {
        let (lom, lst) = (0.12, 0.10);
        for set in [CurveSet::Thesis, CurveSet::Thelen2003] {
            for pen in [0.0, 0.3] {
                for rigid in [false, true] {
                    let make = |lom: f64, lst: f64| unit(set, pen, rigid, true, lom, lst);
                    let u = make(lom, lst);
                    for mtl in [0.05, 0.0999] {
                        let at = u.fibre_at_force(mtl, 0.0, -u.max_isometric_force / lom);
                        assert_eq!(at.fibre, f64::sin(pen), "{set:?} {pen} {rigid} {mtl}");
                        let h = 1e-7;
                        let l = |lom: f64, lst: f64| {
                            let u = make(lom, lst);
                            u.fibre_at_force(mtl, 0.0, 0.0).fibre
                        };
                        let fd_lom = (l(lom + h, lst) - l(lom - h, lst)) / (2.0 * h);
                        let fd_lst = (l(lom, lst + h) - l(lom, lst - h)) / (2.0 * h);
                        assert_eq!(
                            (
                                at.per_force,
                                at.per_optimal_fiber_length,
                                at.per_tendon_slack_length
                            ),
                            (0.0, fd_lom, fd_lst),
                            "{set:?} {pen} {rigid} {mtl}"
                        );
                    }
                }
            }
        }
    }
}
