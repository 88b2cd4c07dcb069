//! Fibre–tendon equilibrium of the default model's 19 muscles (target ≤ 5 µs; OpenSim 4.6 on
//! the same kind of machine: 157–199 µs for one equilibrateMuscles), and `simulate` of the 12
//! exercises (≤ 50 ms).

use model_tool::kinematics::{ConstraintSolver, Frames};
use model_tool::muscle::Unit;
use model_tool::path::MusclePaths;
use model_tool::simulation::Simulation;

mod common;

use common::default_model;

fn main() {
    divan::main();
}

#[divan::bench]
fn equilibrium_19_muscles(bencher: divan::Bencher) {
    let m = default_model();
    let solver = ConstraintSolver::new(&m).unwrap();
    let mut frames = Frames::new(&m);
    frames.update(&m, &solver.default_pose);
    let mut paths = MusclePaths::new(&m);
    paths.update(&m, &frames, false);
    let units: Vec<Unit> = m.muscles.iter().map(Unit::of).collect();
    let lengths = paths.lengths.clone();
    bencher.bench_local(|| {
        let mut total = 0.0;
        for (u, &l) in units.iter().zip(divan::black_box(&lengths)) {
            total += u.equilibrium(l, 1.0).unwrap().force;
        }
        total
    });
}

#[divan::bench(sample_count = 10)]
fn simulate_12_exercises(bencher: divan::Bencher) {
    let m = default_model();
    let targets = common::garner_shim_targets(&m);
    bencher.bench_local(|| {
        Simulation::run(&m, divan::black_box(&targets), false)
            .unwrap()
            .total_abs_error_pct()
    });
}

/// `simulate --method static` of the 12 exercises (target ≤ 50 ms; read beside
/// `simulate_12_exercises`, measured in the same run).
#[divan::bench(sample_count = 10)]
fn simulate_12_exercises_static(bencher: divan::Bencher) {
    let m = default_model();
    let targets = common::garner_shim_targets(&m);
    bencher.bench_local(|| {
        model_tool::static_simulation::StaticSimulation::run(&m, divan::black_box(&targets), false)
            .unwrap()
            .total_abs_error_pct()
    });
}
