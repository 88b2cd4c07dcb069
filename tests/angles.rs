//! The protocol angle measures: atan2(v·toward, v·zero) between two markers, absolute or
//! relative to the solved default pose.

mod common;

use model_tool::kinematics::angles::{absolute, measured};
use model_tool::kinematics::{ConstraintSolver, Frames};
use model_tool::model::AngleMeasure;
use nalgebra::{Unit, Vector3};

#[test]
fn on_a_pin_joint_the_elevation_measure_is_the_joint_angle() {
    let m = common::model_file("models/examples/arm_cylinder.xml");
    let (from, to) = (
        m.marker_index("base").unwrap(),
        m.marker_index("tip").unwrap(),
    );
    let elevation = AngleMeasure {
        from,
        to,
        zero: Unit::new_normalize(Vector3::x()),
        toward: Unit::new_normalize(Vector3::y()),
        relative_to_default: false,
    };
    let protraction = AngleMeasure {
        toward: Unit::new_normalize(-Vector3::z()),
        ..elevation.clone()
    };
    let mut frames = Frames::new(&m);
    let mut reference = Frames::new(&m);
    reference.update(&m, &[0.4]);
    for q in [-1.2, -0.3, 0.0, 0.7, 2.0] {
        frames.update(&m, &[q]);
        assert!((absolute(&m, &frames, &elevation) - q).abs() < 1e-15);
        // v has no z component: protraction is 0 with the tip lateral, ±π with it medial.
        let expected = if q.cos() > 0.0 {
            0.0
        } else {
            std::f64::consts::PI
        };
        assert!((absolute(&m, &frames, &protraction).abs() - expected).abs() < 1e-15);
        let relative = AngleMeasure {
            relative_to_default: true,
            ..elevation.clone()
        };
        assert!((measured(&m, &frames, &reference, &relative) - (q - 0.4)).abs() < 1e-15);
    }
}

#[test]
fn the_fixture_protocols_measure_zero_at_the_solved_default_pose() {
    let m = common::model_file("tests/fixtures/girdle.xml");
    let solver = ConstraintSolver::new(&m).unwrap();
    let mut frames = Frames::new(&m);
    frames.update(&m, &solver.default_pose);
    let elevation = &m.protocols[0].elevation;
    assert!(measured(&m, &frames, &frames, elevation).abs() < 1e-15);
    // The absolute value is the angle of IJ→AC in the plane of lateral and up.
    let ac = frames.point(
        m.markers[elevation.to].body,
        &m.markers[elevation.to].location,
    );
    let ij = frames.point(
        m.markers[elevation.from].body,
        &m.markers[elevation.from].location,
    );
    let v = ac - ij;
    assert!((absolute(&m, &frames, elevation) - v.y.atan2(v.x)).abs() < 1e-15);
    // The second protocol's protraction is absolute: atan2(-v_z, v_x).
    let p = &m.protocols[1].protraction;
    assert!(!p.relative_to_default);
    assert!((measured(&m, &frames, &frames, p) - (-v.z).atan2(v.x)).abs() < 1e-15);
}
