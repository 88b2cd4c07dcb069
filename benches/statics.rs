//! The static method's largest-force LP (docs/method.md §8) at every traced posture of the
//! default model's 12 families (every programme the scan of `simulate --method static` may
//! solve), by the method's own dense simplex and by microlp (a general sparse simplex), on the
//! same equilibria. Each returns F* per posture; `main` first checks the two agree.

use microlp::{ComparisonOp, OptimizationDirection, Problem};
use model_tool::exercise::Simulator;
use model_tool::exercise::statics::{StaticPosture, programme};

mod common;

fn postures() -> Vec<StaticPosture> {
    let m = common::default_model();
    let sim = Simulator::new(&m, false).unwrap();
    common::garner_shim_targets(&m)
        .iter()
        .flat_map(|t| {
            let family = sim.family(t).unwrap();
            let stabilised = m.protocols[family.protocol].stabilised.clone();
            family
                .trace
                .points
                .iter()
                .filter_map(|p| sim.static_posture(family.protocol, &stabilised, &p.q).ok())
                .collect::<Vec<_>>()
        })
        .collect()
}

/// F* by microlp: the same variables, bounds and rows as `programme::largest`.
fn microlp_force(s: &StaticPosture) -> Option<f64> {
    let eq = &s.equilibrium;
    let c = &eq.columns;
    let mut p = Problem::new(OptimizationDirection::Maximize);
    let muscles: Vec<_> = (0..c.muscles.len())
        .map(|i| p.add_var(0.0, (s.bounds.passive[i], s.bounds.active[i])))
        .collect();
    let contacts: Vec<_> = (0..c.contacts.len())
        .map(|_| p.add_var(0.0, (0.0, f64::INFINITY)))
        .collect();
    let force = p.add_var(1.0, (0.0, f64::INFINITY));
    for &q in &eq.free {
        let mut row: Vec<_> = muscles
            .iter()
            .zip(&c.muscles)
            .map(|(&v, r)| (v, r[q]))
            .chain(contacts.iter().zip(&c.contacts).map(|(&v, r)| (v, r[q])))
            .collect();
        row.push((force, c.apparatus[q]));
        // microlp refuses rows whose coefficients span more than about 1e6 (moment arms of
        // 1e-17 m, rounding of zero).
        row.retain(|(_, r)| r.abs() > 1e-12);
        p.add_constraint(row.as_slice(), ComparisonOp::Eq, -c.gravity[q]);
    }
    match p.solve().ok()? {
        microlp::SolveOutcome::Solution(sol) => Some(sol[force]),
        microlp::SolveOutcome::Interrupted(_) => None,
    }
}

fn main() {
    let all = postures();
    let mut worst = 0.0f64;
    for s in &all {
        let (a, b) = (
            s.largest.force,
            microlp_force(s).expect("microlp solves it"),
        );
        worst = worst.max((a - b).abs() / a.abs().max(1.0));
    }
    println!(
        "{} postures; the simplex and microlp agree on F* to {worst:.1e} relative",
        all.len()
    );
    divan::main();
}

#[divan::bench(sample_count = 10)]
fn largest_force_simplex(bencher: divan::Bencher) {
    let all = postures();
    bencher.bench_local(|| {
        all.iter()
            .map(|s| programme::largest(&s.equilibrium, &s.bounds).unwrap().force)
            .sum::<f64>()
    });
}

#[divan::bench(sample_count = 10)]
fn largest_force_microlp(bencher: divan::Bencher) {
    let all = postures();
    bencher.bench_local(|| all.iter().map(|s| microlp_force(s).unwrap()).sum::<f64>());
}
