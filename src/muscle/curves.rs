//! Muscle curves: active force–length f_L(l̃), passive force–length f_P(l̃) and tendon
//! force–strain f_T(ε), all normalised by Fom, with their derivatives.
//!
//! - `thesis`: what the thesis's model evidently used, identified from its own tables
//!   (Tables 6–8, Appendices A and C; docs/method.md §4): f_L through the points of the thesis's empirical curve
//!   (copied below) by a monotone (PCHIP, Fritsch–Carlson) cubic,
//!   extended beyond 0.400–1.225 linearly with the end slopes and clipped at 0 (zero below
//!   ≈0.381 and above ≈1.494; C¹ at the data ends); f_P = 0.01·e^{10(l̃−1)}; a linear tendon with
//!   strain ε₀ at Fom (0.0335).
//! - `thelen2003`: OpenSim 4.6's Thelen2003Muscle defaults (tested against its curves, tests/data):
//!   f_L = e^{−(l̃−1)²/0.45}; f_P = (e^{5(l̃−1)/0.6} − 1)/(e⁵ − 1) above l̃ = 1, else 0; an
//!   exponential toe to 0.33·Fom at strain ε_toe, linear above, 1 at strain 0.04.

use crate::format::document::CurveSet;
use std::sync::OnceLock;

/// The thesis's empirical active force–length curve: l̃ from 0.400 to 1.225 in steps of 0.025,
/// f_L (Fom units): the smoothed (loess) curve through the thesis's 333 activation-1 points of
/// Appendices A and C.
const FL_START: f64 = 0.4;
const FL_STEP: f64 = 0.025;
const FL_POINTS: [f64; 34] = [
    0.0315, 0.0810, 0.1463, 0.2270, 0.3233, 0.4203, 0.5281, 0.6185, 0.7026, 0.7678, 0.8118, 0.8428,
    0.8628, 0.8793, 0.8938, 0.9088, 0.9246, 0.9420, 0.9584, 0.9733, 0.9860, 0.9949, 0.9997, 0.9989,
    0.9924, 0.9806, 0.9600, 0.9348, 0.9029, 0.8632, 0.8174, 0.7690, 0.7154, 0.6568,
];

/// PCHIP knot derivatives of `FL_POINTS` (uniform spacing): harmonic means of neighbouring
/// slopes where they agree in sign (0 where they do not), shape-preserving three-point ends.
fn fl_knot_slopes() -> &'static [f64; 34] {
    static SLOPES: OnceLock<[f64; 34]> = OnceLock::new();
    SLOPES.get_or_init(|| {
        let n = FL_POINTS.len();
        let delta: Vec<f64> = (0..n - 1)
            .map(|k| (FL_POINTS[k + 1] - FL_POINTS[k]) / FL_STEP)
            .collect();
        let mut d = [0.0; 34];
        for k in 1..n - 1 {
            let (a, b) = (delta[k - 1], delta[k]);
            d[k] = if a * b > 0.0 {
                2.0 / (1.0 / a + 1.0 / b)
            } else {
                0.0
            };
        }
        let end = |near: f64, far: f64| {
            let v = (3.0 * near - far) / 2.0;
            if v.signum() != near.signum() {
                0.0
            } else if near.signum() != far.signum() && v.abs() > 3.0 * near.abs() {
                3.0 * near
            } else {
                v
            }
        };
        d[0] = end(delta[0], delta[1]);
        d[n - 1] = end(delta[n - 2], delta[n - 3]);
        d
    })
}

/// The thesis's f_L and its derivative.
fn thesis_active(l: f64) -> (f64, f64) {
    let d = fl_knot_slopes();
    let n = FL_POINTS.len();
    let last = FL_START + FL_STEP * (n - 1) as f64;
    let linear = |f0: f64, slope: f64, dl: f64| {
        let f = f0 + slope * dl;
        if f > 0.0 { (f, slope) } else { (0.0, 0.0) }
    };
    if l <= FL_START {
        return linear(FL_POINTS[0], d[0], l - FL_START);
    }
    if l >= last {
        return linear(FL_POINTS[n - 1], d[n - 1], l - last);
    }
    let k = (((l - FL_START) / FL_STEP) as usize).min(n - 2);
    let t = (l - (FL_START + FL_STEP * k as f64)) / FL_STEP;
    let (y0, y1, m0, m1) = (
        FL_POINTS[k],
        FL_POINTS[k + 1],
        d[k] * FL_STEP,
        d[k + 1] * FL_STEP,
    );
    let (t2, t3) = (t * t, t * t * t);
    let f = (2.0 * t3 - 3.0 * t2 + 1.0) * y0
        + (t3 - 2.0 * t2 + t) * m0
        + (-2.0 * t3 + 3.0 * t2) * y1
        + (t3 - t2) * m1;
    let df = ((6.0 * t2 - 6.0 * t) * y0
        + (3.0 * t2 - 4.0 * t + 1.0) * m0
        + (-6.0 * t2 + 6.0 * t) * y1
        + (3.0 * t2 - 2.0 * t) * m1)
        / FL_STEP;
    (f, df)
}

/// Thelen's tendon constants: strain at Fom, toe force and strain, linear stiffness.
const THELEN_STRAIN_AT_FOM: f64 = 0.04;
const THELEN_TOE_FORCE: f64 = 0.33;
const THELEN_K_TOE: f64 = 3.0;

fn thelen_toe_strain() -> f64 {
    let e3 = THELEN_K_TOE.exp();
    99.0 * THELEN_STRAIN_AT_FOM * e3 / (166.0 * e3 - 67.0)
}

/// The curve set of one muscle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Curves {
    pub set: CurveSet,
    /// Strain at Fom of the `thesis` linear tendon.
    pub tendon_strain_at_fom: f64,
}

impl Curves {
    /// The l̃ where f_L is largest: f_L rises up to it and falls beyond (the thesis's data do,
    /// and the monotone cubic keeps each piece between its knots), and is at most 1.
    pub fn active_peak(&self) -> f64 {
        match self.set {
            CurveSet::Thesis => {
                static PEAK: OnceLock<f64> = OnceLock::new();
                *PEAK.get_or_init(|| {
                    let top = (0..FL_POINTS.len())
                        .max_by(|&a, &b| FL_POINTS[a].total_cmp(&FL_POINTS[b]))
                        .unwrap_or(0);
                    FL_START + FL_STEP * top as f64
                })
            }
            CurveSet::Thelen2003 => 1.0,
        }
    }

    /// f_L(l̃) and df_L/dl̃.
    pub fn active(&self, l: f64) -> (f64, f64) {
        match self.set {
            CurveSet::Thesis => thesis_active(l),
            CurveSet::Thelen2003 => {
                let f = (-(l - 1.0).powi(2) / 0.45).exp();
                (f, -2.0 * (l - 1.0) / 0.45 * f)
            }
        }
    }

    /// f_P(l̃) and df_P/dl̃.
    pub fn passive(&self, l: f64) -> (f64, f64) {
        match self.set {
            CurveSet::Thesis => {
                let f = 0.01 * (10.0 * (l - 1.0)).exp();
                (f, 10.0 * f)
            }
            CurveSet::Thelen2003 => {
                if l <= 1.0 {
                    return (0.0, 0.0);
                }
                let k = 5.0 / 0.6;
                let denom = 5f64.exp() - 1.0;
                let e = (k * (l - 1.0)).exp();
                ((e - 1.0) / denom, k * e / denom)
            }
        }
    }

    /// f_T(ε) and df_T/dε; zero for a slack tendon (ε ≤ 0).
    pub fn tendon(&self, strain: f64) -> (f64, f64) {
        if strain <= 0.0 {
            return (0.0, 0.0);
        }
        match self.set {
            CurveSet::Thesis => (
                strain / self.tendon_strain_at_fom,
                1.0 / self.tendon_strain_at_fom,
            ),
            CurveSet::Thelen2003 => {
                let toe = thelen_toe_strain();
                if strain <= toe {
                    let c = THELEN_TOE_FORCE / (THELEN_K_TOE.exp() - 1.0);
                    let e = (THELEN_K_TOE * strain / toe).exp();
                    (c * (e - 1.0), c * THELEN_K_TOE / toe * e)
                } else {
                    let k = (1.0 - THELEN_TOE_FORCE) / (THELEN_STRAIN_AT_FOM - toe);
                    (k * (strain - toe) + THELEN_TOE_FORCE, k)
                }
            }
        }
    }

    /// The tendon strain where f_T = `force` (Fom units), for force ≥ 0.
    pub fn tendon_strain(&self, force: f64) -> f64 {
        if force <= 0.0 {
            return 0.0;
        }
        match self.set {
            CurveSet::Thesis => force * self.tendon_strain_at_fom,
            CurveSet::Thelen2003 => {
                let toe = thelen_toe_strain();
                if force <= THELEN_TOE_FORCE {
                    let c = THELEN_TOE_FORCE / (THELEN_K_TOE.exp() - 1.0);
                    toe / THELEN_K_TOE * (force / c + 1.0).ln()
                } else {
                    let k = (1.0 - THELEN_TOE_FORCE) / (THELEN_STRAIN_AT_FOM - toe);
                    toe + (force - THELEN_TOE_FORCE) / k
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const THESIS: Curves = Curves {
        set: CurveSet::Thesis,
        tendon_strain_at_fom: 0.0335,
    };

    #[test]
    fn the_thesis_curve_passes_its_points_and_is_c1_at_the_ends() {
        for (k, &f) in FL_POINTS.iter().enumerate() {
            let l = FL_START + FL_STEP * k as f64;
            assert!((THESIS.active(l).0 - f).abs() < 1e-12, "{l}");
        }
        // Zero below ≈0.381 and above ≈1.494 (docs/method.md §4).
        let zero_low = FL_START - FL_POINTS[0] / fl_knot_slopes()[0];
        let zero_high = 1.225 - FL_POINTS[33] / fl_knot_slopes()[33];
        assert!((zero_low - 0.381).abs() < 0.001, "{zero_low}");
        assert!((zero_high - 1.494).abs() < 0.001, "{zero_high}");
        assert_eq!(THESIS.active(0.3).0, 0.0);
        assert_eq!(THESIS.active(1.6).0, 0.0);
        for l in [FL_START, 1.225] {
            let (a, b) = (THESIS.active(l - 1e-9), THESIS.active(l + 1e-9));
            assert!(
                (a.0 - b.0).abs() < 1e-8 && (a.1 - b.1).abs() < 1e-6,
                "C1 at {l}"
            );
        }
    }

    #[test]
    fn derivatives_equal_central_differences() {
        let thelen = Curves {
            set: CurveSet::Thelen2003,
            tendon_strain_at_fom: 0.04,
        };
        for c in [THESIS, thelen] {
            for k in 0..300 {
                let l = 0.3 + k as f64 * 0.0043;
                for (f, name) in [
                    (Curves::active as fn(&Curves, f64) -> (f64, f64), "active"),
                    (Curves::passive, "passive"),
                ] {
                    let fd = (f(&c, l + 1e-7).0 - f(&c, l - 1e-7).0) / 2e-7;
                    assert!(
                        (f(&c, l).1 - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                        "{name} {:?} at {l}",
                        c.set
                    );
                }
                let e = k as f64 * 0.0002 + 1e-5;
                let fd = (c.tendon(e + 1e-8).0 - c.tendon(e - 1e-8).0) / 2e-8;
                assert!(
                    (c.tendon(e).1 - fd).abs() < 1e-4 * (1.0 + fd.abs()),
                    "tendon at {e}"
                );
                let f = c.tendon(e).0;
                assert!((c.tendon_strain(f) - e).abs() < 1e-12, "inverse at {e}");
            }
        }
    }

    #[test]
    fn thelen_tendon_reaches_fom_at_four_percent() {
        let thelen = Curves {
            set: CurveSet::Thelen2003,
            tendon_strain_at_fom: 0.04,
        };
        assert!((thelen.tendon(0.04).0 - 1.0).abs() < 1e-12);
        assert!((thelen_toe_strain() - 0.0243446).abs() < 1e-7);
    }
}
