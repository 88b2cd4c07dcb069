//! The apparatus force: a closed-form lever, and the held motions really held in the solution.

mod common;

use model_tool::dynamics::{Apparatus, mass_matrix};
use model_tool::kinematics::{Chains, ConstraintSolver, Frames};
use model_tool::path::MusclePaths;

/// A link pinned about z at the origin, and at its tip (L, 0, 0) a second body turned so its x
/// axis points along ground y, spinning about that axis. The apparatus holds the second body's
/// point (d, 0, 0) along its x axis (ground +y). Every motion is held, so the apparatus force is
/// the static lever: F = τ₁ / L.
fn lever(l: f64) -> String {
    format!(
        r#"<Model name="lever" format="1">
  <Bodies>
    <Body name="ground" ground="true"><Marker name="base" location="0 0 0"/></Body>
    <Body name="link"><mass>1.3</mass><mass_center>{half} 0 0</mass_center><inertia>0.002 0.01 0.011 0 0 0</inertia></Body>
    <Body name="hand"><mass>0.4</mass><mass_center>0.05 0 0</mass_center><inertia>0.001 0.001 0.001 0 0 0</inertia>
      <Marker name="EM" location="0.1 0 -0.01"/><Marker name="EL" location="0.1 0 0.01"/></Body>
  </Bodies>
  <Joints>
    <Joint name="pin" parent="ground" child="link" location_in_parent="0 0 0"><Rotation coordinate="swing" axis="0 0 1"/></Joint>
    <Joint name="wrist" parent="link" child="hand" location_in_parent="{l} 0 0" orientation_in_parent="0 0 1.5707963267948966">
      <Rotation coordinate="spin" axis="1 0 0"/></Joint>
  </Joints>
  <Coordinates>
    <Coordinate name="swing" default="0" min="-1" max="1"/>
    <Coordinate name="spin" default="0" min="-1" max="1"/>
  </Coordinates>
  <Muscles>
    <Muscle name="flexor">
      <Origin body="ground" location="0.05 0.05 0"/><Insertion body="link" location="{half} 0 0"/>
      <optimal_fiber_length>0.1</optimal_fiber_length><tendon_slack_length>0.1</tendon_slack_length><max_isometric_force>100</max_isometric_force>
    </Muscle>
  </Muscles>
  <Protocols>
    <Protocol name="push" effort="distal">
      <Apparatus body="hand" location="0.1 0 0"/>
      <HumeralAxis joint="wrist" direction="0 1 0"/>
      <AxialRotation medial="EM" lateral="EL" reference="0 0 1"/>
      <Elevation from="base" to="EL" zero="1 0 0" toward="0 1 0"/>
      <Protraction from="base" to="EL" zero="1 0 0" toward="0 0 -1"/>
    </Protocol>
  </Protocols>
</Model>"#,
        half = l / 2.0
    )
}

#[test]
fn a_fully_held_lever_gives_the_static_force() {
    let l = 0.3;
    let m = common::model(&lever(l));
    let solver = ConstraintSolver::new(&m).unwrap();
    let chains = Chains::new(&m);
    let mut frames = Frames::new(&m);
    frames.update(&m, &[0.0, 0.0]);
    let app = Apparatus::new(&m, &solver, &frames, &chains, &m.protocols[0]).unwrap();
    for tau in [[2.0, 0.0], [-1.5, 0.0], [0.7, 0.3]] {
        assert!(
            (app.force(&tau) - tau[0] / l).abs() < 1e-12,
            "{tau:?}: {}",
            app.force(&tau)
        );
        let (qdd, _) = app.solve(&tau);
        assert!(qdd.norm() < 1e-12, "all motion is held");
    }
    // Gravity (−9.80665 m/s² along y) on the link's and the hand's mass centres, over the lever:
    // τ_g = −g (1.3·L/2 + 0.4·L), F = τ_g / L.
    let expected = -9.80665 * (1.3 * 0.5 + 0.4);
    assert!(
        (app.gravity_force(&m, &frames, &chains) - expected).abs() < 1e-12,
        "{}",
        app.gravity_force(&m, &frames, &chains)
    );
    // A muscle's gain is its moment arm over the lever.
    let mut paths = MusclePaths::new(&m);
    paths.update(&m, &frames, true);
    let r = paths.moment_arms_of(0);
    assert!((app.gain(r) - r[0] / l).abs() < 1e-12);
    // The mass matrix of a pin about z: the link's Izz plus m·(L/2)² plus the hand's share.
    let mm = mass_matrix(&m, &frames, &chains);
    let hand_com = [l, 0.05, 0.0];
    let expected = 0.011
        + 1.3 * (l / 2.0).powi(2)
        + 0.001
        + 0.4 * (hand_com[0] * hand_com[0] + hand_com[1] * hand_com[1]);
    assert!(
        (mm[(0, 0)] - expected).abs() < 1e-12,
        "{} vs {expected}",
        mm[(0, 0)]
    );
}

/// The default model at its default pose, and the generalized forces of all its muscles
/// pulling 100 N.
struct AtRest {
    m: model_tool::model::Model,
    solver: ConstraintSolver,
    chains: Chains,
    frames: Frames,
    paths: MusclePaths,
    tau: Vec<f64>,
}

fn default_model_at_rest() -> AtRest {
    let m = common::model_file("models/shoulder_girdle.xml");
    let solver = ConstraintSolver::new(&m).unwrap();
    let chains = Chains::new(&m);
    let mut frames = Frames::new(&m);
    frames.update(&m, &solver.default_pose);
    let mut paths = MusclePaths::new(&m);
    paths.update(&m, &frames, true);
    let mut tau = vec![0.0; m.coordinates.len()];
    for i in 0..m.muscles.len() {
        for (t, r) in tau.iter_mut().zip(paths.moment_arms_of(i)) {
            *t += 100.0 * r;
        }
    }
    AtRest {
        m,
        solver,
        chains,
        frames,
        paths,
        tau,
    }
}

#[test]
fn the_solution_holds_the_apparatus_and_the_contact_on_the_default_model() {
    let AtRest {
        m,
        solver,
        chains,
        frames,
        paths,
        tau,
    } = default_model_at_rest();
    let q = solver.default_pose.clone();
    for protocol in &m.protocols {
        let app = Apparatus::new(&m, &solver, &frames, &chains, protocol).unwrap();
        let (qdd, _) = app.solve(&tau);
        assert!(qdd.norm() > 1e-3, "something moves");
        // Along q(t) = q + ½ q̈ t² the apparatus point does not move along the axis, the
        // contact points stay on the ellipsoid, the held coordinate stays: to first order in ε.
        // Step along the unit direction of q̈, so the second-order remainder stays O(ε).
        let eps = 1e-7;
        let scale = qdd.norm();
        let moved: Vec<f64> = q
            .iter()
            .zip(qdd.iter())
            .map(|(a, b)| a + eps * b / scale)
            .collect();
        let at = |q: &[f64]| {
            let mut f = Frames::new(&m);
            f.update(&m, q);
            (
                f.point(protocol.apparatus.body, &protocol.apparatus.location),
                solver.residuals_and_jacobian(&m, &f).0,
            )
        };
        let (p0, g0) = at(&q);
        let (p1, g1) = at(&moved);
        let along = app.axis.dot(&(p1 - p0)) / eps;
        assert!(
            along.abs() < 1e-5,
            "{}: apparatus point accelerates along the axis: {along}",
            protocol.name
        );
        for (a, b) in g0.iter().zip(&g1) {
            assert!(
                ((b - a) / eps).abs() < 1e-5,
                "{}: contact not held",
                protocol.name
            );
        }
        let held = m.coordinate_index("sc_axial_rotation").unwrap();
        assert!(qdd[held].abs() < 1e-10);
        // Linear in τ: the force of the sum is the sum of the gains.
        let sum: f64 = (0..m.muscles.len())
            .map(|i| 100.0 * app.gain(paths.moment_arms_of(i)))
            .sum();
        assert!((app.force(&tau) - sum).abs() < 1e-9 * sum.abs().max(1.0));
    }
}

/// The reported contact forces are the constraint's forces: with one contact row removed from
/// the KKT system and its reported normal force applied instead as an external force on that
/// point (along the ellipsoid's outward normal), the motion is the same. Default model, default
/// pose, every muscle pulling 100 N, each protocol and each contact point.
#[test]
fn a_contact_force_applied_in_place_of_its_constraint_gives_the_same_motion() {
    let AtRest {
        m,
        solver,
        chains,
        frames,
        tau,
        ..
    } = default_model_at_rest();
    let n = m.coordinates.len();
    let contact = &m.constraints[0];
    assert!(
        m.coordinates.iter().all(|c| !c.locked),
        "no locked rows to write out"
    );
    let norms = solver.gradient_norms(&m, &frames);
    for protocol in &m.protocols {
        let app = Apparatus::new(&m, &solver, &frames, &chains, protocol).unwrap();
        let (qdd, _) = app.solve(&tau);
        let forces = app.contact_forces(&norms, &tau);
        // The same KKT system written out here (docs/method.md §5): contact rows, held coordinates,
        // the apparatus point along the humeral axis, the humerus's spin.
        let contact_rows = solver.residuals_and_jacobian(&m, &frames).1;
        let mut other: Vec<Vec<f64>> = Vec::new();
        for (c, _) in &protocol.fixed {
            let mut r = vec![0.0; n];
            r[*c] = 1.0;
            other.push(r);
        }
        let p = frames.point(protocol.apparatus.body, &protocol.apparatus.location);
        let centre = frames.origin[m.joints[protocol.humeral_joint].child];
        let axis = (p - centre).normalize();
        let jp = mass_matrix::point_jacobian(&frames, &chains, protocol.apparatus.body, &p, n);
        other.push(jp.iter().map(|c| axis.dot(c)).collect());
        let jw = mass_matrix::angular_jacobian(&frames, &chains, protocol.apparatus.body, n);
        other.push(jw.iter().map(|c| axis.dot(c)).collect());
        let mm = mass_matrix(&m, &frames, &chains);
        for (k, point) in contact.points.iter().enumerate() {
            // Released: the other contact rows and the protocol's rows; the point's force added.
            let rows: Vec<&Vec<f64>> = contact_rows
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != k)
                .map(|(_, r)| r)
                .chain(other.iter())
                .collect();
            let x = frames.point(point.body, &point.location);
            let u = (x - contact.center).component_div(&contact.radii);
            let outward = u.component_div(&contact.radii).normalize();
            let jx = mass_matrix::point_jacobian(&frames, &chains, point.body, &x, n);
            let size = n + rows.len();
            let mut kkt = nalgebra::DMatrix::zeros(size, size);
            let mut rhs = nalgebra::DVector::zeros(size);
            kkt.view_mut((0, 0), (n, n)).copy_from(&mm);
            for (i, r) in rows.iter().enumerate() {
                for (j, v) in r.iter().enumerate() {
                    kkt[(n + i, j)] = *v;
                    kkt[(j, n + i)] = *v;
                }
            }
            for c in 0..n {
                rhs[c] = tau[c] + forces[k] * outward.dot(&jx[c]);
            }
            let released = kkt.lu().solve(&rhs).unwrap();
            assert!(forces[k].abs() > 1.0, "{}: a force to check", point.name);
            let difference = (released.rows(0, n) - &qdd).norm();
            assert!(
                difference <= 1e-9 * qdd.norm(),
                "{} {}: {difference:e} of {:e} (force {:.1} N)",
                protocol.name,
                point.name,
                qdd.norm(),
                forces[k]
            );
        }
    }
}
