//! The stub's rule (docs/paths.md, Stub), checked in the stub's own frame (r = 1) over random
//! end points: the length is continuous except where the cylinder's held wrap switches, the path
//! over the solid is the taut string (an independent relaxation finds nothing shorter), and a
//! turn of both ends about the axis leaves the length unchanged.

mod common;

use common::Rng;
use model_tool::path::{cylinder, stub};
use nalgebra::Vector3;

/// Distance from the solid's core, the half-line x = y = 0, z ≤ 0: the solid is ρ ≤ 1.
fn rho(x: &Vector3<f64>) -> f64 {
    if x.z <= 0.0 { x.xy().norm() } else { x.norm() }
}

fn length(p: &Vector3<f64>, s: &Vector3<f64>, sense: f64) -> f64 {
    stub::wrap(p, s, 1.0, sense).map_or((s - p).norm(), |w| w.length)
}

/// A point in [−3, 3]² × [−3, 2] at least 0.05 outside the solid.
fn outside(rng: &mut Rng) -> Vector3<f64> {
    loop {
        let x = Vector3::new(
            rng.range(-3.0, 3.0),
            rng.range(-3.0, 3.0),
            rng.range(-3.0, 2.0),
        );
        if rho(&x) > 1.05 {
            return x;
        }
    }
}

fn sense(rng: &mut Rng) -> f64 {
    if rng.uniform() < 0.5 { 1.0 } else { -1.0 }
}

/// The insertion moved along random lines in 1e-3 steps: the length, 1-Lipschitz in an end
/// point wherever the rule is smooth, changes by more than the step only where the step, halved
/// toward the jump until 1e-13 wide, ends at the cylinder's switch (`stub::decide`'s margin
/// ≤ 1e-6).
#[test]
fn the_stub_length_jumps_only_at_its_cylinders_switch() {
    let mut rng = Rng::new(1);
    let (mut steps, mut jumps) = (0, 0);
    for _ in 0..800 {
        let (p, s0) = (outside(&mut rng), outside(&mut rng));
        let d = Vector3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()).normalize();
        let sense = sense(&mut rng);
        let h = 1e-3;
        let at = |t: f64| length(&p, &(s0 + d * t), sense);
        let mut prev = at(0.0);
        for k in 1..300 {
            let t = k as f64 * h;
            if rho(&(s0 + d * t)) < 1.01 {
                break;
            }
            steps += 1;
            let now = at(t);
            if (now - prev).abs() > h + 1e-12 {
                jumps += 1;
                let (mut a, mut b) = (t - h, t);
                let (mut la, mut lb) = (prev, now);
                while b - a > 1e-13 {
                    let mid = 0.5 * (a + b);
                    let lm = at(mid);
                    if (lm - la).abs() >= (lb - lm).abs() {
                        (b, lb) = (mid, lm);
                    } else {
                        (a, la) = (mid, lm);
                    }
                }
                let margin = |t: f64| stub::decide(&p, &(s0 + d * t), 1.0, sense).1;
                assert!(
                    margin(a).min(margin(b)) <= 1e-6,
                    "p={p:?} s={:?} sense {sense}: {la} → {lb} away from the switch",
                    s0 + d * a
                );
            }
            prev = now;
        }
    }
    println!("{steps} steps, {jumps} at the cylinder's switch");
    assert!(steps > 50_000 && jumps > 0, "{steps} steps, {jumps} jumps");
}

/// A polyline from P to S relaxed into a taut string outside the solid: each vertex moved to
/// its neighbours' midpoint and pushed out radially from the core, until it stops moving.
fn taut(mut x: Vec<Vector3<f64>>) -> f64 {
    let push = |v: Vector3<f64>| {
        let core = Vector3::new(0.0, 0.0, v.z.min(0.0));
        let d = v - core;
        if d.norm() < 1.0 {
            core + d / d.norm()
        } else {
            v
        }
    };
    for _ in 0..40_000 {
        for i in 1..x.len() - 1 {
            x[i] = push(0.5 * (x[i - 1] + x[i + 1]));
        }
    }
    x.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// The polyline of `n` segments from P to S through `via` (pushed out of the solid).
fn route(p: &Vector3<f64>, via: &Vector3<f64>, s: &Vector3<f64>, n: usize) -> Vec<Vector3<f64>> {
    (0..=n)
        .map(|i| {
            let t = i as f64 / n as f64;
            // A quadratic Bézier from P to S bent toward `via`.
            p * (1.0 - t) * (1.0 - t) + via * 2.0 * t * (1.0 - t) + s * t * t
        })
        .collect()
}

/// Where the cylinder's held wrap does not decide (its helix would cross the seam, or it takes
/// half a turn or more) and the straight line enters the solid, the stub's path is the shortest
/// over the solid: strings relaxed from routes past either side and over the cap are never
/// shorter (to the polyline's 1e-4 discretisation), nor is the stub's path shorter than the
/// shortest of them (it would cut through the solid).
#[test]
fn over_the_solid_the_stub_takes_the_taut_string() {
    let mut rng = Rng::new(3);
    let (mut checked, mut largest_gap) = (0, 0.0f64);
    while checked < 40 {
        let (p, s) = (outside(&mut rng), outside(&mut rng));
        let sense = sense(&mut rng);
        let held = cylinder::wrap(&p, &s, 1.0, sense).is_some_and(|w| w.q.z.max(w.t.z) <= 0.0);
        let enters = (0..=1000).any(|i| rho(&(p + (s - p) * (i as f64 / 1000.0))) < 1.0 - 1e-6);
        if held || !enters {
            continue;
        }
        checked += 1;
        let ours = length(&p, &s, sense);
        let mid = 0.5 * (p + s);
        let across = (s - p)
            .cross(&Vector3::z())
            .try_normalize(1e-9)
            .unwrap_or(Vector3::x());
        let relaxed: Vec<f64> = [across * 3.0, -across * 3.0, Vector3::new(0.0, 0.0, 3.0)]
            .iter()
            .map(|bend| taut(route(&p, &(mid + bend), &s, 120)))
            .collect();
        let best = relaxed.iter().cloned().fold(f64::INFINITY, f64::min);
        largest_gap = largest_gap.max((ours / best - 1.0).abs());
        assert!(
            ours <= best * (1.0 + 1e-4),
            "p={p:?} s={s:?} sense {sense}: stub {ours}, a string {best} ({relaxed:?})"
        );
        assert!(
            ours >= best * (1.0 - 1e-4),
            "p={p:?} s={s:?} sense {sense}: stub {ours} shorter than any string {relaxed:?}"
        );
    }
    println!(
        "{checked} cases; the stub's path and the shortest string differ by at most {largest_gap:.1e} relative"
    );
}

/// Turning both ends about the stub's axis turns the path with them: the length is the same to
/// rounding at every turn, across the seam crossings of both orders and senses (where rounding
/// once moved the seam point off both pieces and the length dipped by 8.6e-11 m).
#[test]
fn turning_both_ends_about_the_axis_keeps_the_length() {
    let mut rng = Rng::new(5);
    let mut crossings = 0;
    while crossings < 30 {
        let (p, s) = (outside(&mut rng), outside(&mut rng));
        let sense = sense(&mut rng);
        let Some(w) = stub::wrap(&p, &s, 1.0, sense) else {
            continue;
        };
        if w.pieces.len() != 2 {
            continue;
        }
        crossings += 1;
        for k in 1..360 {
            let a = k as f64 * std::f64::consts::TAU / 360.0;
            let turn = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), a);
            let l = length(&(turn * p), &(turn * s), sense);
            assert!(
                (l - w.length).abs() <= 1e-13 * w.length,
                "p={p:?} s={s:?} sense {sense}, turned {a}: {l} vs {}",
                w.length
            );
        }
    }
}
