//! Muscle paths and the constraint solve at one pose (targets: all lengths and moment arms of a
//! 19-muscle model ≤ 5 µs; constraint solve ≤ 2 µs). OpenSim 4.6, measured on the same kind of
//! 2-core machine: 85–101 µs for 19 lengths, 3.7–4.1 ms for the 171 moment arms (docs/paths.md).
//!
//! Two 19-muscle models: the default shoulder model (straight lines, single and double
//! cylinders), and the test fixture's four muscles (cylinder, sphere after a via point, double
//! cylinder, stub) repeated to 19.

use model_tool::kinematics::{ConstraintSolver, Frames};
use model_tool::model::Model;
use model_tool::path::MusclePaths;

mod common;

use common::default_model;

fn main() {
    divan::main();
}

fn nineteen_muscles() -> Model {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/girdle.xml"
    ))
    .unwrap();
    let loaded = model_tool::load_model_text("girdle.xml", text);
    let mut m = loaded.model.expect("fixture is valid");
    let base = m.muscles.clone();
    while m.muscles.len() < 19 {
        let mut next = base[m.muscles.len() % base.len()].clone();
        next.name = format!("{}_{}", next.name, m.muscles.len());
        m.muscles.push(next);
    }
    m
}

/// Forward kinematics and every path at the solved default pose, per iteration.
fn paths_at_default(bencher: divan::Bencher, m: Model, with_moment_arms: bool) {
    let solver = ConstraintSolver::new(&m).unwrap();
    let mut frames = Frames::new(&m);
    let mut paths = MusclePaths::new(&m);
    let q = solver.default_pose.clone();
    bencher.bench_local(|| {
        frames.update(&m, divan::black_box(&q));
        paths.update(&m, &frames, with_moment_arms);
        divan::black_box(paths.lengths[0] + paths.moment_arms[0])
    });
}

#[divan::bench]
fn lengths_default_model(bencher: divan::Bencher) {
    paths_at_default(bencher, default_model(), false);
}

#[divan::bench]
fn lengths_and_moment_arms_default_model(bencher: divan::Bencher) {
    paths_at_default(bencher, default_model(), true);
}

#[divan::bench]
fn lengths_19_fixture_muscles(bencher: divan::Bencher) {
    paths_at_default(bencher, nineteen_muscles(), false);
}

#[divan::bench]
fn lengths_and_moment_arms_19_fixture_muscles(bencher: divan::Bencher) {
    paths_at_default(bencher, nineteen_muscles(), true);
}

#[divan::bench]
fn constraint_solve(bencher: divan::Bencher) {
    let m = default_model();
    let solver = ConstraintSolver::new(&m).unwrap();
    let mut frames = Frames::new(&m);
    // A pose away from the default, solved from the default's dependent values each time.
    let mut start = solver.default_pose.clone();
    start[0] += 0.05;
    start[1] -= 0.03;
    let mut q = start.clone();
    bencher.bench_local(|| {
        q.copy_from_slice(&start);
        solver
            .solve(&m, divan::black_box(&mut q), &mut frames)
            .unwrap();
        divan::black_box(q[4])
    });
}

/// One stub wrap in the stub frame (r = 0.025): where the cylinder's held wrap decides (below
/// the seam), and where the line enters the solid and the path crosses the seam (every path over
/// the solid weighed: both senses' crossings of both orders, the cap, the other sense's wrap).
#[divan::bench(args = ["held cylinder", "over the solid"])]
fn stub(bencher: divan::Bencher, case: &str) {
    use nalgebra::Vector3;
    let (p, s) = match case {
        "held cylinder" => (
            Vector3::new(-0.1, -0.005, -0.015),
            Vector3::new(0.1, 0.0, -0.025),
        ),
        _ => (
            Vector3::new(-0.02, -0.1, 0.1),
            Vector3::new(0.01, 0.09, -0.09),
        ),
    };
    bencher.bench_local(|| {
        model_tool::path::stub::decide(divan::black_box(&p), divan::black_box(&s), 0.025, 1.0)
    });
}
