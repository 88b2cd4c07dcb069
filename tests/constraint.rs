//! The ellipsoid constraint: its analytic Jacobian against central differences, the Newton
//! solve to |g| ≤ 1e-12 within range, and clear errors where no solution exists.

mod common;

use common::{Rng, model_file};
use model_tool::kinematics::constraint::TOLERANCE;
use model_tool::kinematics::{ConstraintSolver, Frames};

#[test]
fn the_default_pose_is_solved_onto_the_ellipsoid() {
    let m = model_file("tests/fixtures/girdle.xml");
    let solver = ConstraintSolver::new(&m).unwrap();
    let mut frames = Frames::new(&m);
    frames.update(&m, &solver.default_pose);
    assert!(solver.residual(&m, &frames) <= TOLERANCE);
    // Only the dependent coordinates moved.
    for (i, c) in m.coordinates.iter().enumerate() {
        if !solver.dependent.contains(&i) {
            assert_eq!(solver.default_pose[i], c.default, "{}", c.name);
        }
    }
    // DAS3's rest pose is not exactly on the ellipsoid: the solve moves the dependent ones.
    let unsolved: Vec<f64> = m.coordinates.iter().map(|c| c.default).collect();
    frames.update(&m, &unsolved);
    assert!(solver.residual(&m, &frames) > 1e-6);
}

#[test]
fn the_jacobian_equals_central_differences() {
    let m = model_file("tests/fixtures/girdle.xml");
    let solver = ConstraintSolver::new(&m).unwrap();
    let mut rng = Rng::new(7);
    let mut frames = Frames::new(&m);
    for _ in 0..20 {
        let q: Vec<f64> = solver
            .default_pose
            .iter()
            .map(|v| v + rng.range(-0.3, 0.3))
            .collect();
        frames.update(&m, &q);
        let (_, rows) = solver.residuals_and_jacobian(&m, &frames);
        for j in 0..q.len() {
            let h = 1e-6;
            let (mut a, mut b) = (q.clone(), q.clone());
            a[j] += h;
            b[j] -= h;
            frames.update(&m, &a);
            let ga = solver.residuals_and_jacobian(&m, &frames).0;
            frames.update(&m, &b);
            let gb = solver.residuals_and_jacobian(&m, &frames).0;
            for (r, row) in rows.iter().enumerate() {
                let fd = (ga[r] - gb[r]) / (2.0 * h);
                assert!(
                    (row[j] - fd).abs() < 1e-7 * (1.0 + fd.abs()),
                    "row {r} coordinate {j}: {} vs {fd}",
                    row[j]
                );
            }
        }
    }
}

#[test]
fn poses_around_the_default_solve_to_tolerance_and_independently_of_the_start() {
    let m = model_file("tests/fixtures/girdle.xml");
    let solver = ConstraintSolver::new(&m).unwrap();
    let mut frames = Frames::new(&m);
    let mut rng = Rng::new(11);
    let mut solved = 0;
    for _ in 0..50 {
        let mut q = solver.default_pose.clone();
        for (i, v) in q.iter_mut().enumerate() {
            if !solver.dependent.contains(&i) {
                *v += rng.range(-0.15, 0.15);
            }
        }
        let mut from_default = q.clone();
        if solver.solve(&m, &mut from_default, &mut frames).is_err() {
            continue;
        }
        solved += 1;
        assert!(solver.residual(&m, &frames) <= TOLERANCE);
        for &d in &solver.dependent {
            let c = &m.coordinates[d];
            assert!(from_default[d] >= c.min && from_default[d] <= c.max);
        }
        // Another start near the answer reaches the same branch.
        let mut other = from_default.clone();
        for &d in &solver.dependent {
            other[d] += 0.05;
        }
        solver.solve(&m, &mut other, &mut frames).unwrap();
        for &d in &solver.dependent {
            assert!((other[d] - from_default[d]).abs() < 1e-10);
        }
    }
    assert!(solved >= 40, "only {solved} of 50 nearby poses solved");
}

fn fixture_text() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/girdle.xml"
    ))
    .unwrap()
}

#[test]
fn no_solution_is_an_error_naming_the_constraint_pose_and_residual() {
    // An ellipsoid far too small for the scapula to reach: no solution at all.
    let m = common::model(
        &fixture_text().replace("radii=\"0.147 0.2079 0.0944\"", "radii=\"0.02 0.02 0.02\""),
    );
    let err = ConstraintSolver::new(&m).unwrap_err();
    assert_eq!(err.constraint, "scapulothoracic");
    assert!(
        err.residual.is_finite() && err.residual > TOLERANCE,
        "{err}"
    );
    let text = err.to_string();
    assert!(
        text.contains("constraint 'scapulothoracic' cannot be satisfied")
            && text.contains("at the default pose"),
        "{text}"
    );
    assert!(text.contains("sc_elevation=0.131800"), "{text}");
}

#[test]
fn a_solution_outside_the_dependent_ranges_is_refused() {
    let m = model_file("tests/fixtures/girdle.xml");
    let solver = ConstraintSolver::new(&m).unwrap();
    let tilt = m.coordinate_index("ac_tilt").unwrap();
    let solved_tilt = solver.default_pose[tilt];
    // Narrow ac_tilt's range to exclude the solution (keeping the default inside).
    let narrow = fixture_text().replace(
        "<Coordinate name=\"ac_tilt\" default=\"-0.4353\" min=\"-1\" max=\"0.3\"/>",
        &format!(
            "<Coordinate name=\"ac_tilt\" default=\"-0.4353\" min=\"-0.44\" max=\"{}\"/>",
            -0.43
        ),
    );
    assert!(
        !(-0.44..=-0.43).contains(&solved_tilt),
        "solved ac_tilt {solved_tilt} must fall outside the narrowed range"
    );
    let m = common::model(&narrow);
    let err = ConstraintSolver::new(&m).unwrap_err();
    assert!(
        err.reason.contains("outside its range") && err.reason.contains("ac_tilt"),
        "{err}"
    );
    assert!(err.pose.iter().all(|(_, v)| v.is_finite()));
}
