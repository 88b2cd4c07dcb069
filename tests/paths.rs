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

/// The coordinate whose sweep takes ltdi's insertion across the chest cylinder's radius
/// (ac_lateral_rotation) and the pose it is swept from (the solved default).
fn ltdi_crossing(m: &model_tool::model::Model) -> (usize, Vec<f64>) {
    let k = m
        .coordinates
        .iter()
        .position(|c| c.name == "ac_lateral_rotation")
        .unwrap();
    let rest = model_tool::kinematics::ConstraintSolver::new(m)
        .unwrap()
        .default_pose;
    (k, rest)
}

/// ltdi's insertion crossing the chest (U) cylinder's radius while V is untouched, from the
/// solved default pose with all nine coordinates given. Dropping U while the end was inside
/// made the length jump by 11 mm here (0.247277 → 0.258238 m between ac_lateral_rotation
/// −0.1364 and −0.1363 from rest); shrunk to the end's depth, U keeps the path continuous.
#[test]
fn the_double_cylinder_is_continuous_where_the_insertion_enters_u() {
    let m = model_file("models/shoulder_girdle.xml");
    let i = m.muscles.iter().position(|x| x.name == "ltdi").unwrap();
    let (k, rest) = ltdi_crossing(&m);
    let at = |delta: f64| {
        let mut q = rest.clone();
        q[k] += delta;
        let (l, ma, paths) = evaluate(&m, &q);
        (l[i], ma[i][k], paths.flags[i])
    };
    let h = 1e-6;
    let (mut crossings, mut prev) = (0, at(-0.1370));
    for step in 1..=1000 {
        let now = at(-0.1370 + step as f64 * h);
        let allowed = 2.0 * h * now.1.abs().max(prev.1.abs()) + 1e-9;
        assert!(
            (now.0 - prev.0).abs() <= allowed,
            "step {step}: {} → {} (allowed {allowed:.2e})",
            prev.0,
            now.0
        );
        if now.2.inside_obstacle != prev.2.inside_obstacle {
            crossings += 1;
        }
        prev = now;
    }
    assert_eq!(crossings, 1, "the sweep crosses U's radius once");
}

/// Moment arms stay analytic where an end is inside an obstacle: the shrunk radius adds
/// ∂L/∂r·∇ρ at that end, and central differences agree for every obstacle type.
#[test]
fn moment_arms_equal_central_differences_with_an_end_inside() {
    // Each end placed inside: the arm's insertion inside a ground cylinder, sphere and stub at
    // q = 0, and the fixture's poses where an end is inside.
    let cases = [
        (
            "cylinder",
            r#"<Cylinder body="ground" location="0.15 0 0" radius="0.06" wrap="left"/>"#,
        ),
        (
            "sphere",
            r#"<Sphere body="ground" location="0.17 0 0" radius="0.06"/>"#,
        ),
        (
            "stub below its seam",
            r#"<Stub body="ground" location="0.2 0.0 0.08" radius="0.04" length="0.2" wrap="left"/>"#,
        ),
        (
            "stub over its cap",
            r#"<Stub body="ground" location="0.2 0.01 0.0" radius="0.04" length="0.2" wrap="left"/>"#,
        ),
    ];
    for (name, obstacle) in cases {
        let m = arm("-0.2 -0.01 -0.03", obstacle, "0.2 0 0.03");
        let mut inside = 0;
        for k in 0..=20 {
            let q = -0.3 + 0.03 * k as f64;
            let (_, ma, paths) = evaluate(&m, &[q]);
            if paths.flags[0].inside_obstacle && paths.flags[0].in_contact {
                inside += 1;
            }
            let fd = fd_moment_arm(&m, &[q], 0, 0, 1e-6);
            assert!(
                (ma[0][0] - fd).abs() <= 1e-6,
                "{name}, q={q}: analytic {} vs central difference {fd}",
                ma[0][0]
            );
        }
        assert!(
            inside >= 5,
            "{name}: only {inside} poses wrap with the insertion inside"
        );
    }
}

/// The models whose every coordinate the continuity sweep moves: every model in `models/`, and
/// the fixture (the only one with a stub).
fn swept_models() -> Vec<(String, model_tool::model::Model)> {
    let mut files: Vec<String> = vec!["tests/fixtures/girdle.xml".into()];
    let mut dirs = vec![common::root("models")];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "xml") {
                let text = std::fs::read_to_string(&path).unwrap();
                if text.contains("<Muscles>") {
                    let rel = path.strip_prefix(common::root("")).unwrap();
                    files.push(rel.to_string_lossy().into_owned());
                }
            }
        }
    }
    files.sort();
    files
        .into_iter()
        .map(|f| (f.clone(), model_file(&f)))
        .collect()
}

/// Why a step's length change exceeds what the moment arms allow, if the contact rules say:
/// the step is halved toward the jump until it is 1e-13 rad wide, and there a decision must sit
/// at its switch (`PathFlags::switch_margin` ≤ 1e-6: a cylinder's half-turn, a stub's held
/// cylinder) or a double cylinder's path change between routable and out of order.
fn rule_switch(
    m: &model_tool::model::Model,
    q: &[f64],
    j: usize,
    i: usize,
    a: f64,
    b: f64,
) -> bool {
    let at = |x: f64| {
        let mut q = q.to_vec();
        q[j] = x;
        let (l, _, paths) = evaluate(m, &q);
        (l[i], paths.flags[i])
    };
    let (mut a, mut b) = (a, b);
    let (mut la, mut lb) = (at(a), at(b));
    while b - a > 1e-13 {
        let mid = 0.5 * (a + b);
        let lm = at(mid);
        if (lm.0 - la.0).abs() >= (lb.0 - lm.0).abs() {
            (b, lb) = (mid, lm);
        } else {
            (a, la) = (mid, lm);
        }
    }
    let jump = (lb.0 - la.0).abs() > 1e-9;
    let switch = la.1.switch_margin.min(lb.1.switch_margin) <= 1e-6;
    jump && (switch || la.1.out_of_order != lb.1.out_of_order)
}

/// Every coordinate of every model swept alone over its whole range in 1e-3 rad steps, from the
/// default pose, the solved default pose and six random poses within the ranges (all nine
/// coordinates given, the constraint not solved): no step changes a length by more than the
/// moment arms allow, |ΔL| ≤ 2·max|r|·Δq + 1e-9, except where a contact rule switches
/// (`rule_switch`; docs/paths.md); any other jump fails.
#[test]
fn every_coordinate_of_every_model_sweeps_continuously() {
    let (mut steps, mut switches) = (0usize, 0usize);
    for (file, m) in swept_models() {
        let mut poses: Vec<Vec<f64>> = vec![m.coordinates.iter().map(|c| c.default).collect()];
        if let Ok(solver) = model_tool::kinematics::ConstraintSolver::new(&m) {
            poses.push(solver.default_pose.clone());
        }
        let mut rng = Rng::new(7);
        for _ in 0..6 {
            poses.push(
                m.coordinates
                    .iter()
                    .map(|c| rng.range(c.min, c.max))
                    .collect(),
            );
        }
        for (pose, q0) in poses.iter().enumerate() {
            for (j, c) in m.coordinates.iter().enumerate() {
                let n = ((c.max - c.min) / 1e-3).ceil() as usize;
                let h = (c.max - c.min) / n as f64;
                let mut q = q0.clone();
                q[j] = c.min;
                let mut prev = evaluate(&m, &q);
                for k in 1..=n {
                    let (a, b) = (q[j], c.min + k as f64 * h);
                    q[j] = b;
                    let now = evaluate(&m, &q);
                    for i in 0..m.muscles.len() {
                        steps += 1;
                        let r = now.1[i][j].abs().max(prev.1[i][j].abs());
                        if (now.0[i] - prev.0[i]).abs() <= 2.0 * r * h + 1e-9 {
                            continue;
                        }
                        if rule_switch(&m, q0, j, i, a, b) {
                            switches += 1;
                        } else {
                            panic!(
                                "{file}, {} over {} from pose {pose}: {} → {} m between {a} and {b}",
                                m.muscles[i].name, c.name, prev.0[i], now.0[i]
                            );
                        }
                    }
                    prev = now;
                }
            }
        }
    }
    println!("{steps} steps, {switches} contact-rule switches");
    assert!(switches > 0, "the sweeps should meet the half-turn switch");
}

/// Through the binary: `inspect` of `muscle` of `file` over `poses` (one coordinate, `coordinate`,
/// stepped by `h`): every step of the reported length is within what the reported moment arms
/// allow.
fn assert_inspect_is_continuous(
    file: &str,
    muscle: &str,
    coordinate: &str,
    poses: &[Vec<f64>],
    h: f64,
    dir: &str,
) {
    let m = model_file(file);
    let dir = common::test_dir(dir);
    let table = dir.join("poses.csv");
    std::fs::write(&table, common::poses_csv(&m, poses)).unwrap();
    let out = common::tool(&["inspect", file, "--poses", table.to_str().unwrap()]);
    assert!(out.status.success(), "{}", common::stderr(&out));
    let text = common::stdout(&out);
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (name, length, arm) = (
        column("muscle"),
        column("length_m"),
        column(&format!("ma_{coordinate}")),
    );
    let rows: Vec<(f64, f64)> = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|cells| cells[name] == muscle)
        .map(|cells| (cells[length].parse().unwrap(), cells[arm].parse().unwrap()))
        .collect();
    assert_eq!(rows.len(), poses.len());
    for (step, w) in rows.windows(2).enumerate() {
        let allowed = 2.0 * h * w[0].1.abs().max(w[1].1.abs()) + 1e-9;
        assert!(
            (w[1].0 - w[0].0).abs() <= allowed,
            "{muscle} step {step}: {} → {}",
            w[0].0,
            w[1].0
        );
    }
}

/// Through the binary: `inspect` of ltdi across its insertion's crossing into the chest
/// cylinder's radius (between ac_lateral_rotation −0.1364 and −0.1363 from rest, where the length
/// jumped 11 mm), in 1e-5 rad steps.
#[test]
fn inspect_reports_a_continuous_crossing() {
    let m = model_file("models/shoulder_girdle.xml");
    let (k, rest) = ltdi_crossing(&m);
    let h = 1e-5;
    let poses: Vec<Vec<f64>> = (0..=100)
        .map(|step| {
            let mut q = rest.clone();
            q[k] += -0.1370 + step as f64 * h;
            q
        })
        .collect();
    let name = &m.coordinates[k].name;
    assert_inspect_is_continuous(
        "models/shoulder_girdle.xml",
        "ltdi",
        name,
        &poses,
        h,
        "inspect_crossing",
    );
}

/// Through the binary: the fixture's stub muscle (pmjc) from the default pose, its seventh
/// coordinate stepped across −1.1755 in 1e-5 rad steps, where the path's seam crossing used to
/// vanish and the length jumped from 0.2150 to 0.2581 m.
#[test]
fn inspect_reports_a_continuous_stub() {
    let file = "tests/fixtures/girdle.xml";
    let m = model_file(file);
    let k = 6;
    let h = 1e-5;
    let poses: Vec<Vec<f64>> = (0..=100)
        .map(|step| {
            let mut q: Vec<f64> = m.coordinates.iter().map(|c| c.default).collect();
            q[k] = -1.1760 + step as f64 * h;
            q
        })
        .collect();
    let name = &m.coordinates[k].name;
    assert_inspect_is_continuous(file, "pmjc", name, &poses, h, "inspect_stub");
}
