//! The static method's largest-force LP (docs/method.md §8) at every traced posture of the
//! default model's 12 families (every programme the scan of `simulate --method static` may
//! solve), by the method's own dense simplex and by microlp (a general sparse simplex), on the
//! same equilibria. Each returns F* per posture; `main` first checks the two agree.

use model_tool::exercise::Simulator;
use model_tool::exercise::statics::{StaticPosture, programme};

mod common;
#[path = "../tests/common/microlp.rs"]
mod microlp;

fn postures() -> Vec<StaticPosture> {
    let m = common::default_model();
    let sim = Simulator::new(&m, false).unwrap();
    common::garner_shim_targets(&m)
        .iter()
        .flat_map(|t| {
            let family = sim.traced(t).unwrap();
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

/// F* by microlp (`tests/common/microlp.rs`).
fn microlp_force(s: &StaticPosture) -> Option<f64> {
    microlp::largest_force(&s.equilibrium, &s.bounds)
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
