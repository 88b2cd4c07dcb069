//! Muscle paths: closed forms for every obstacle type, moment arms against central differences,
//! and continuity through contact and lift-off.

mod common;

use common::{Rng, arm, evaluate, fd_moment_arm, model, model_file};
use std::f64::consts::{FRAC_PI_2, TAU};

/// Values for OpenSim's wrap test geometry (origin (−0.2, −0.01, −0.03) on ground, insertion
/// (0.2, 0, 0.03) on an arm pinned about z, r = 0.05), from OpenSim 4.6 to 9 decimals: the exact
/// helix over +y (OpenSim's Scholz2015 ContactCylinder, which matches it to 2e-13) and Scholz2015
/// ContactSphere where it touches.
const EXACT_HELIX: [(f64, f64); 4] = [
    (-0.5, 0.444375461),
    (0.0, 0.419617969),
    (0.3, 0.404777784),
    (1.0, 0.360957156),
];
/// At q = 0 the straight line passes the centre on the −y side, so the short way round (ours)
/// is under −y while OpenSim's contact hint holds the cable over +y; at q = 0.3 both are over +y.
const SCHOLZ_SPHERE: [(f64, f64); 1] = [(0.3, 0.404777027)];

fn length_at(m: &model_tool::model::Model, q: f64) -> f64 {
    evaluate(m, &[q]).0[0]
}

#[test]
fn cylinder_matches_the_unrolled_geodesic() {
    let m = model_file("models/examples/arm_cylinder.xml");
    for (q, expected) in EXACT_HELIX {
        let l = length_at(&m, q);
        assert!((l - expected).abs() < 6e-10, "q={q}: {l} vs {expected}");
    }
    // The same at q = 0 from the unrolled cylinder, written out independently.
    let (p, s, r) = ([-0.2f64, -0.01], [0.2f64, 0.0], 0.05f64);
    let (dp, ds) = (p[0].hypot(p[1]), s[0].hypot(s[1]));
    let swept = p[1].atan2(p[0]).rem_euclid(TAU) - s[1].atan2(s[0]); // clockwise over +y
    let arc = swept - (r / dp).acos() - (r / ds).acos();
    let planar = (dp * dp - r * r).sqrt() + r * arc + (ds * ds - r * r).sqrt();
    let exact = planar.hypot(0.06);
    assert!(
        (length_at(&m, 0.0) - exact).abs() < 1e-15,
        "{} vs {exact}",
        length_at(&m, 0.0)
    );
}

fn great_circle(p: [f64; 3], s: [f64; 3], r: f64) -> f64 {
    let n = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let (dp, ds) = (n(p), n(s));
    let theta = ((p[0] * s[0] + p[1] * s[1] + p[2] * s[2]) / (dp * ds)).acos();
    (dp * dp - r * r).sqrt()
        + (ds * ds - r * r).sqrt()
        + r * (theta - (r / dp).acos() - (r / ds).acos())
}

#[test]
fn sphere_follows_the_great_circle() {
    let m = arm(
        "-0.2 -0.01 -0.03",
        r#"<Sphere body="ground" location="0 0 0" radius="0.05"/>"#,
        "0.2 0 0.03",
    );
    for (q, expected) in SCHOLZ_SPHERE {
        let l = length_at(&m, q);
        assert!((l - expected).abs() < 6e-10, "q={q}: {l} vs {expected}");
    }
    let exact = great_circle([-0.2, -0.01, -0.03], [0.2, 0.0, 0.03], 0.05);
    assert!((length_at(&m, 0.0) - exact).abs() < 1e-15);
    assert!(
        exact < 0.419610578,
        "the short way is shorter than the hinted +y side"
    );
    // Where the straight line misses the sphere the path is straight.
    let clear = arm(
        "-0.2 0.08 0",
        r#"<Sphere body="ground" location="0 0 0" radius="0.05"/>"#,
        "0.2 0.08 0",
    );
    assert!((length_at(&clear, 0.0) - 0.4).abs() < 1e-15);
}

#[test]
fn stub_is_a_cylinder_below_the_seam_and_a_sphere_above_it() {
    // Below the seam (z < 0 all along): the stub's cylinder part, as a plain cylinder.
    let stub = arm(
        "-0.2 -0.01 -0.03",
        r#"<Stub body="ground" location="0 0 0" radius="0.05" wrap="left"/>"#,
        "0.2 0 -0.05",
    );
    let cyl = arm(
        "-0.2 -0.01 -0.03",
        r#"<Cylinder body="ground" location="0 0 0" radius="0.05" wrap="left"/>"#,
        "0.2 0 -0.05",
    );
    for q in [-0.3, 0.0, 0.2] {
        let (a, b) = (length_at(&stub, q), length_at(&cyl, q));
        assert!((a - b).abs() < 1e-15, "q={q}: stub {a} cylinder {b}");
        assert!(evaluate(&stub, &[q]).2.flags[0].in_contact);
    }
    // Over the cap (the great circle stays at z > 0): the sphere.
    let (p, s) = ([-0.2, 0.0, 0.03], [0.2, 0.01, 0.04]);
    let cap = arm(
        "-0.2 0 0.03",
        r#"<Stub body="ground" location="0 0 0" radius="0.05" wrap="left"/>"#,
        "0.2 0.01 0.04",
    );
    let exact = great_circle(p, s, 0.05);
    assert!(
        (length_at(&cap, 0.0) - exact).abs() < 1e-15,
        "{} vs {exact}",
        length_at(&cap, 0.0)
    );
}

/// A stub the insertion swings across: over the cylinder part, across the seam, over the cap.
fn swinging_stub() -> model_tool::model::Model {
    model(
        r#"<Model name="stub" format="1">
  <Bodies>
    <Body name="ground" ground="true"/>
    <Body name="arm"><mass>1</mass><mass_center>0.1 0 0</mass_center><inertia>0.01 0.01 0.01 0 0 0</inertia></Body>
  </Bodies>
  <Joints><Joint name="pin" parent="ground" child="arm" location_in_parent="0 0 0"><Rotation coordinate="q" axis="0 1 0"/></Joint></Joints>
  <Coordinates><Coordinate name="q" default="0" min="-1" max="1"/></Coordinates>
  <Muscles><Muscle name="mus">
    <Origin body="ground" location="-0.2 0.02 -0.01"/>
    <Stub body="ground" location="0 0 0" radius="0.05" wrap="left"/>
    <Insertion body="arm" location="0.2 0 0"/>
    <optimal_fiber_length>0.12</optimal_fiber_length><tendon_slack_length>0.25</tendon_slack_length>
    <max_isometric_force>1000</max_isometric_force>
  </Muscle></Muscles>
</Model>"#,
    )
}

/// The double cylinder of two equal parallel cylinders over +y: the connecting segment is the
/// common tangent y = r, and the whole path develops into one plane.
#[test]
fn double_cylinder_over_two_parallel_cylinders() {
    let m = arm(
        "-0.15 -0.04 0",
        r#"<DoubleCylinder>
             <UCylinder body="ground" location="0 0 0" radius="0.03" wrap="left"/>
             <VCylinder body="ground" location="0.1 0 0" radius="0.03" wrap="left"/>
           </DoubleCylinder>"#,
        "0.25 -0.04 0.05",
    );
    let r = 0.03f64;
    let (px, py) = (-0.15f64, -0.04f64);
    let (sx, sy) = (0.25f64 - 0.1, -0.04f64); // S relative to V's axis
    let dp = px.hypot(py);
    let ds = sx.hypot(sy);
    let phi_q = py.atan2(px).rem_euclid(TAU) - (r / dp).acos(); // clockwise arrival on U
    let phi_t = sy.atan2(sx) + (r / ds).acos(); // clockwise departure from V
    let planar = (dp * dp - r * r).sqrt()
        + r * (phi_q - FRAC_PI_2)
        + 0.1
        + r * (FRAC_PI_2 - phi_t)
        + (ds * ds - r * r).sqrt();
    let exact = planar.hypot(0.05);
    let l = length_at(&m, 0.0);
    assert!((l - exact).abs() < 1e-12, "{l} vs {exact}");
    // With V out of the way the path is U's single-cylinder wrap.
    let single = arm(
        "-0.15 -0.04 0",
        r#"<Cylinder body="ground" location="0 0 0" radius="0.03" wrap="left"/>"#,
        "0.25 -0.04 0.05",
    );
    let far = arm(
        "-0.15 -0.04 0",
        r#"<DoubleCylinder>
             <UCylinder body="ground" location="0 0 0" radius="0.03" wrap="left"/>
             <VCylinder body="ground" location="0.1 -0.5 0" radius="0.03" wrap="left"/>
           </DoubleCylinder>"#,
        "0.25 -0.04 0.05",
    );
    assert!((length_at(&far, 0.0) - length_at(&single, 0.0)).abs() < 1e-15);
}

fn double_cylinder_on_two_bodies() -> model_tool::model::Model {
    arm(
        "-0.15 -0.04 0.01",
        r#"<DoubleCylinder>
             <UCylinder body="ground" location="0 0 0" radius="0.03" wrap="left"/>
             <VCylinder body="arm" location="0.1 0 0" orientation="0.2 0.1 0" radius="0.02" wrap="left"/>
           </DoubleCylinder>"#,
        "0.25 -0.04 0.05",
    )
}

/// Every obstacle type on the arm, for sweeps and finite differences.
fn obstacle_models() -> Vec<(&'static str, model_tool::model::Model)> {
    vec![
        ("cylinder", model_file("models/examples/arm_cylinder.xml")),
        (
            "sphere",
            arm(
                "-0.2 -0.01 -0.03",
                r#"<Sphere body="ground" location="0 0 0" radius="0.05"/>"#,
                "0.2 0 0.03",
            ),
        ),
        ("stub", swinging_stub()),
        ("double cylinder", double_cylinder_on_two_bodies()),
        (
            "via point and cylinder on the moving body",
            arm(
                "-0.2 -0.01 -0.03",
                r#"<ViaPoint body="ground" location="-0.1 0.06 0"/><Cylinder body="arm" location="0.05 0 0" orientation="0.3 0 0" radius="0.02" wrap="left"/>"#,
                "0.2 0 0.03",
            ),
        ),
    ]
}

#[test]
fn moment_arms_equal_central_differences() {
    let mut worst: f64 = 0.0;
    for (name, m) in obstacle_models() {
        let mut contact = 0;
        for k in 0..=60 {
            let q = -1.0 + 2.0 * k as f64 / 60.0;
            let (_, ma, paths) = evaluate(&m, &[q]);
            if paths.flags[0].in_contact {
                contact += 1;
            }
            let fd = fd_moment_arm(&m, &[q], 0, 0, 1e-6);
            let err = (ma[0][0] - fd).abs();
            worst = worst.max(err);
            assert!(
                err <= 1e-6,
                "{name}, q={q}: analytic {} vs central difference {fd}",
                ma[0][0]
            );
        }
        assert!(contact > 5, "{name}: the sweep should touch the obstacle");
    }
    // The fixture has every obstacle type on a 9-coordinate chain.
    let m = model_file("tests/fixtures/girdle.xml");
    let mut rng = Rng::new(0x5eed);
    for _ in 0..40 {
        let q: Vec<f64> = m
            .coordinates
            .iter()
            .map(|c| rng.range(c.min.max(-1.0), c.max.min(1.0)))
            .collect();
        worst = worst.max(common::assert_moment_arms_match_central_differences(&m, &q));
    }
    println!("worst |analytic - central difference| = {worst:.2e} m");
}

#[test]
fn paths_are_continuous_through_contact_and_lift_off() {
    for (name, m) in obstacle_models() {
        let h = 1e-3;
        let mut transitions = 0;
        let mut prev = evaluate(&m, &[-1.0]);
        for k in 1..=2000 {
            let q = -1.0 + k as f64 * h;
            let now = evaluate(&m, &[q]);
            let jump = (now.0[0] - prev.0[0]).abs();
            let allowed = h * now.1[0][0].abs().max(prev.1[0][0].abs()) + h * h;
            assert!(
                jump <= allowed,
                "{name}: jump {jump:.3e} at q={q:.3} (moment arms allow {allowed:.3e})"
            );
            if now.2.flags[0].in_contact != prev.2.flags[0].in_contact {
                transitions += 1;
            }
            prev = now;
        }
        assert!(
            transitions >= 1,
            "{name}: the sweep should pass through contact and lift-off"
        );
    }
}

#[test]
fn the_stub_sweep_crosses_the_seam_tangentially() {
    use model_tool::path::stub::{self, Piece};
    use nalgebra::Vector3;
    // The swinging stub's geometry in the stub frame (identity, at the ground origin).
    let p = Vector3::new(-0.2, 0.02, -0.01);
    let (mut cylinder, mut cap, mut crossing) = (0, 0, 0);
    for k in 0..=400 {
        let q = -1.0 + k as f64 * 0.005;
        let s = Vector3::new(0.2 * f64::cos(q), 0.0, -0.2 * f64::sin(q));
        let Some(w) = stub::wrap(&p, &s, 0.05, -1.0) else {
            continue;
        };
        match w.pieces.as_slice() {
            [Piece::Cylinder(_)] => cylinder += 1,
            [Piece::Cap(_)] => cap += 1,
            [a, b] => {
                crossing += 1;
                // The pieces meet on the seam with one direction: a geodesic through the seam.
                let arrive = match a {
                    Piece::Cylinder(w) => (w.t, w.e_s),
                    Piece::Cap(w) => (w.t, w.e_s),
                };
                let leave = match b {
                    Piece::Cylinder(w) => (w.q, w.e_p),
                    Piece::Cap(w) => (w.q, w.e_p),
                };
                assert!(
                    (arrive.0 - leave.0).norm() < 1e-12 && arrive.0.z.abs() < 1e-12,
                    "q={q}: not on the seam"
                );
                assert!(
                    (arrive.1 - leave.1).norm() < 1e-7,
                    "q={q}: kink {:?} vs {:?}",
                    arrive.1,
                    leave.1
                );
            }
            other => panic!("q={q}: {} pieces", other.len()),
        }
    }
    assert!(
        cylinder > 10 && cap > 10 && crossing >= 1,
        "cylinder {cylinder}, cap {cap}, crossing {crossing}"
    );
}

/// A stub crossing its seam, at a pose of the fixture where rounding used to move the seam point
/// off both pieces (acos(r/d) for an end 1e-16 outside the surface gives 1e-8 rad): the length
/// dipped by 8.6e-11 m at one value of a coordinate the path does not depend on.
#[test]
fn a_stub_crossing_has_no_rounding_dips() {
    let m = model_file("tests/fixtures/girdle.xml");
    let i = m.muscles.iter().position(|x| x.name == "pmjc").unwrap();
    let q0 = [
        -0.6339411756426636,
        0.02239865334601382,
        -0.4836986252000712,
        0.9437658688181114,
        -0.945640544636386,
        -0.5739367178760215,
        -0.5445625660379327,
        0.42026590472126535,
        -0.9880001043925426,
    ];
    let (l0, _, paths) = evaluate(&m, &q0);
    assert!(paths.flags[i].in_contact);
    for k in -10..=10 {
        let mut q = q0.to_vec();
        q[2] += k as f64 * 1e-7;
        let (l, ma, _) = evaluate(&m, &q);
        assert!(ma[i][2].abs() < 1e-15, "pmjc does not depend on q[2]");
        assert!(
            (l[i] - l0[i]).abs() < 1e-14,
            "step {k}: {} vs {}",
            l[i],
            l0[i]
        );
    }
}

/// Open (docs/paths.md, Double cylinder): where ltdi's insertion enters the U cylinder's
/// infinite radius while V is untouched, the end-inside rule drops U and the length jumps. This
/// measures the jump the docs state; when the rule is fixed, it becomes a continuity check.
#[test]
fn the_double_cylinder_jumps_where_the_insertion_enters_u() {
    let m = model_file("models/shoulder_girdle.xml");
    let i = m.muscles.iter().position(|x| x.name == "ltdi").unwrap();
    let k = m
        .coordinates
        .iter()
        .position(|c| c.name == "ac_lateral_rotation")
        .unwrap();
    let rest = model_tool::kinematics::ConstraintSolver::new(&m)
        .unwrap()
        .default_pose;
    let at = |delta: f64| {
        let mut q = rest.clone();
        q[k] += delta;
        let (l, _, paths) = evaluate(&m, &q);
        (l[i], paths.flags[i].in_contact)
    };
    let (before, touching_before) = at(-0.15 + 0.0136);
    let (after, touching_after) = at(-0.15 + 0.0137);
    assert!(!touching_before && touching_after);
    assert!((before - 0.247277).abs() < 5e-7, "{before}");
    assert!((after - 0.258238).abs() < 5e-7, "{after}");
}
