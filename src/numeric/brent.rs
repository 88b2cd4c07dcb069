//! Brent's method for the maximum of a function of one variable on an interval: golden-section
//! steps, parabolic ones where the last three points allow. A point where the function cannot
//! be evaluated (`None`) counts as worse than any other.

/// The golden-section fraction, (3 − √5)/2.
const GOLDEN: f64 = 0.381_966_011_250_105_1;
const MAX_ITERATIONS: usize = 100;

/// The best point found in [a, b] to within `tolerance` of the argument, with its value and
/// whatever `f` returned there; `None` when `f` failed everywhere it was tried.
pub fn maximize<T>(
    mut f: impl FnMut(f64) -> Option<(f64, T)>,
    a: f64,
    b: f64,
    tolerance: f64,
) -> Option<(f64, f64, T)> {
    let (mut a, mut b) = if a <= b { (a, b) } else { (b, a) };
    let mut best: Option<(f64, f64, T)> = None;
    // Minimise g = −f, with failures at +∞.
    let mut g = |x: f64, best: &mut Option<(f64, f64, T)>| -> f64 {
        match f(x) {
            Some((value, extra)) => {
                if best.as_ref().is_none_or(|b| value > b.1) {
                    *best = Some((x, value, extra));
                }
                -value
            }
            None => f64::INFINITY,
        }
    };
    let mut x = a + GOLDEN * (b - a);
    let (mut w, mut v) = (x, x);
    let mut gx = g(x, &mut best);
    let (mut gw, mut gv) = (gx, gx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..MAX_ITERATIONS {
        let m = 0.5 * (a + b);
        let tol1 = tolerance + 1e-12 * x.abs();
        let tol2 = 2.0 * tol1;
        if (x - m).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 && gx.is_finite() && gw.is_finite() && gv.is_finite() {
            let r = (x - w) * (gx - gv);
            let mut q = (x - v) * (gx - gw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            let previous = e;
            if p.abs() < (0.5 * q * previous).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(m - x);
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= m { a - x } else { b - x };
            d = GOLDEN * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let gu = g(u, &mut best);
        if gu <= gx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, gv) = (w, gw);
            (w, gw) = (x, gx);
            (x, gx) = (u, gu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if gu <= gw || w == x {
                (v, gv) = (w, gw);
                (w, gw) = (u, gu);
            } else if gu <= gv || v == x || v == w {
                (v, gv) = (u, gu);
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_an_interior_maximum_of_a_smooth_function() {
        // cos peaks at 0.3 here; Brent gets there in far fewer steps than golden section.
        let mut calls = 0;
        let (x, fx, ()) = maximize(
            |x| {
                calls += 1;
                Some(((x - 0.3).cos(), ()))
            },
            -1.0,
            2.0,
            1e-9,
        )
        .unwrap();
        assert!((x - 0.3).abs() < 1e-7, "{x}");
        assert!((fx - 1.0).abs() < 1e-14);
        assert!(calls < 30, "{calls} evaluations");
    }

    #[test]
    fn finds_a_maximum_at_the_interval_end() {
        let (x, _, ()) = maximize(|x| Some((x, ())), 0.0, 1.0, 1e-9).unwrap();
        assert!((1.0 - x).abs() < 1e-8, "{x}");
    }

    #[test]
    fn steps_around_points_that_cannot_be_evaluated() {
        // −(x − 0.7)² with nothing above 0.8: the maximum at 0.7 is still found.
        let (x, _, ()) = maximize(
            |x| (x <= 0.8).then(|| (-(x - 0.7) * (x - 0.7), ())),
            0.0,
            1.0,
            1e-9,
        )
        .unwrap();
        assert!((x - 0.7).abs() < 1e-7, "{x}");
    }
}
