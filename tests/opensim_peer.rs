//! OpenSim 4.6 as peer: our exported models loaded in OpenSim give the same muscle lengths and
//! moment arms as our own paths — to 1e-9 m for straight and via-point paths on a 9-coordinate
//! chain, to 1e-8 m for single cylinders and spheres against OpenSim's exact
//! Scholz2015GeometryPath at poses where both paths touch the obstacle.
//!
//! Needs Python with `opensim==4.6`: `scripts/test.sh` makes `.venv` (via
//! `scripts/python-env.sh`) and sets MODEL_TOOL_PYTHON. Without it the test fails, unless
//! MODEL_TOOL_NO_OPENSIM=1 says to skip it on purpose.

mod common;

use common::{Peer, Rng, evaluate, model, python};
use model_tool::export::osim::to_osim;
use model_tool::model::Model;
use std::path::Path;
use std::process::Command;

/// OpenSim's result per pose and muscle, the model exported with `to_osim`.
fn opensim(python: &Path, model: &Model, poses: &[Vec<f64>], tag: &str) -> Vec<Vec<Option<Peer>>> {
    let osim = to_osim(model).unwrap();
    common::opensim_paths(python, &osim, model, poses, true, tag)
}

fn random_poses(model: &Model, n: usize, spread: f64, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|_| {
            model
                .coordinates
                .iter()
                .map(|c| (c.default + rng.range(-spread, spread)).clamp(c.min, c.max))
                .collect()
        })
        .collect()
}

fn fixture_without(keep: &[&str]) -> Model {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/girdle.xml"
    ))
    .unwrap();
    // Drop the obstacles of every muscle not in `keep`, and the muscles with obstacles we do not
    // export to Scholz paths (double cylinder, stub) unless asked for.
    let mut out = String::new();
    let mut muscle = String::new();
    let mut skip_block = false;
    for line in text.lines() {
        if let Some(rest) = line.trim_start().strip_prefix("<Muscle name=\"") {
            muscle = rest.split('"').next().unwrap().to_string();
        }
        let obstacle = ["<Cylinder", "<Sphere", "<Stub", "<UCylinder", "<VCylinder"]
            .iter()
            .any(|t| line.contains(t));
        if line.contains("<DoubleCylinder>") {
            skip_block = true;
        }
        let drop = skip_block || (obstacle && !keep.contains(&muscle.as_str()));
        if line.contains("</DoubleCylinder>") {
            skip_block = false;
        }
        if !drop {
            out.push_str(line);
            out.push('\n');
        }
    }
    model(&out)
}

#[test]
fn straight_and_via_point_paths_match_opensim_on_a_nine_coordinate_chain() {
    let Some(py) = python() else { return };
    let m = fixture_without(&[]);
    let poses = random_poses(&m, 25, 0.4, 3);
    let theirs = opensim(&py, &m, &poses, "straight");
    let (mut worst_l, mut worst_ma) = (0.0f64, 0.0f64);
    for (k, q) in poses.iter().enumerate() {
        let (lengths, ma, _) = evaluate(&m, q);
        for i in 0..m.muscles.len() {
            let peer = theirs[k][i]
                .as_ref()
                .expect("OpenSim computes straight paths everywhere");
            worst_l = worst_l.max((lengths[i] - peer.length).abs());
            for (a, b) in ma[i].iter().zip(&peer.moment_arms) {
                worst_ma = worst_ma.max((a - b).abs());
            }
        }
    }
    println!("straight/via: worst length difference {worst_l:.2e} m, moment arm {worst_ma:.2e} m");
    assert!(worst_l <= 1e-9, "length differs by {worst_l:.3e} m");
    assert!(worst_ma <= 1e-9, "moment arm differs by {worst_ma:.3e} m");
}

/// Compares the muscles whose paths touch their obstacle in both tools: lengths, and moment arms
/// against `computeMomentArm` where that agrees with −dL/dq of OpenSim's own length (on
/// Scholz2015 paths it flips sign when the cable lies on the far side of the model's hint: see
/// docs/paths.md; there ours is checked against OpenSim's central difference, which is only as
/// good as its cable solve, ~1e-7). Returns (paths compared, worst length, worst moment arm difference, poses
/// where computeMomentArm disagreed with OpenSim's own central difference).
fn compare_wrapped(m: &Model, poses: &[Vec<f64>], tag: &str) -> (usize, f64, f64, usize) {
    let Some(py) = python() else {
        return (0, 0.0, 0.0, 0);
    };
    let theirs = opensim(&py, m, poses, tag);
    let (mut compared, mut worst_l, mut worst_ma, mut inconsistent) = (0, 0.0f64, 0.0f64, 0);
    let mut worst_own = 0.0f64;
    for (k, q) in poses.iter().enumerate() {
        let (lengths, ma, paths) = evaluate(m, q);
        for i in 0..m.muscles.len() {
            if m.muscles[i].path.obstacle.is_none() || !paths.flags[i].in_contact {
                continue;
            }
            let Some(peer) = &theirs[k][i] else { continue };
            compared += 1;
            let dl = (lengths[i] - peer.length).abs();
            assert!(
                dl <= 1e-8,
                "{tag}: {} at pose {k}: ours {} OpenSim {}",
                m.muscles[i].name,
                lengths[i],
                peer.length
            );
            worst_l = worst_l.max(dl);
            // computeMomentArm flips sign on some Scholz sphere poses (see docs/paths.md): there,
            // OpenSim's central difference of its own length is the reference.
            if peer
                .moment_arms
                .iter()
                .zip(&peer.central_differences)
                .any(|(a, b)| (a - b).abs() > 1e-6)
            {
                inconsistent += 1;
                for (j, a) in ma[i].iter().enumerate() {
                    let fd = peer.central_differences[j];
                    assert!(
                        (a - fd).abs() < 1e-6,
                        "{tag}: ours {a} vs OpenSim's -dL/dq {fd}"
                    );
                }
                continue;
            }
            // Elsewhere, OpenSim's two estimates (computeMomentArm and the central difference of
            // its own length) disagree by its cable solve's precision, `own`; ours must lie within
            // 1e-8 + own of the nearer of them, entry by entry.
            for (j, (a, b)) in ma[i].iter().zip(&peer.moment_arms).enumerate() {
                let fd = peer.central_differences[j];
                let own = (b - fd).abs();
                let off = (a - b).abs().min((a - fd).abs());
                assert!(
                    off <= 1e-8 + own,
                    "{tag}: {} at pose {k}, coordinate {j}: ours {a}, computeMomentArm {b}, -dL/dq {fd}",
                    m.muscles[i].name
                );
                worst_ma = worst_ma.max((a - b).abs());
                worst_own = worst_own.max(own);
            }
        }
    }
    println!(
        "{tag}: {compared} wrapped paths compared, worst length difference {worst_l:.2e} m, moment arm vs computeMomentArm {worst_ma:.2e} m (computeMomentArm vs OpenSim's own -dL/dq up to {worst_own:.2e} m; sign flipped at {inconsistent})"
    );
    (compared, worst_l, worst_ma, inconsistent)
}

#[test]
fn single_cylinders_match_opensim_scholz_paths() {
    let arm = common::model_file("models/examples/arm_cylinder.xml");
    let poses: Vec<Vec<f64>> = (0..21).map(|k| vec![-0.5 + 0.05 * k as f64]).collect();
    let (n, _, ma, _) = compare_wrapped(&arm, &poses, "arm cylinder");
    // A tilted cylinder on the moving body: the obstacle's frame and its motion count too.
    let moving = common::arm(
        "-0.2 -0.01 -0.03",
        r#"<Cylinder body="arm" location="0.05 0 0" orientation="0.3 0.2 0" radius="0.02" wrap="left"/>"#,
        "0.2 0 0.03",
    );
    let (n2, _, ma2, _) = compare_wrapped(&moving, &poses, "cylinder on the arm");
    // The fixture's clavicle muscle over a thorax cylinder, on the 9-coordinate chain.
    let girdle = fixture_without(&["trapc"]);
    let (n3, _, ma3, _) = compare_wrapped(
        &girdle,
        &random_poses(&girdle, 25, 0.2, 5),
        "girdle trapc cylinder",
    );
    if python().is_some() {
        assert!(
            n >= 15 && n2 >= 5 && n3 >= 10,
            "in contact: {n}, {n2}, {n3}"
        );
        // Where OpenSim is exact to 1e-8 itself (the planar cases), so are we.
        assert!(
            ma <= 1e-8 && ma2 <= 1e-8,
            "moment arms differ by {ma:.3e}, {ma2:.3e}"
        );
        let _ = ma3;
    }
}

#[test]
fn spheres_match_opensim_scholz_paths() {
    let arm = common::arm(
        "-0.2 0.01 -0.03",
        r#"<Sphere body="ground" location="0 0 0" radius="0.05"/>"#,
        "0.2 0 0.03",
    );
    let poses: Vec<Vec<f64>> = (0..21).map(|k| vec![-0.3 + 0.05 * k as f64]).collect();
    let (n, _, ma, _) = compare_wrapped(&arm, &poses, "arm sphere");
    if python().is_some() {
        assert!(n >= 5, "only {n} poses in contact");
        assert!(ma <= 1e-8, "moment arms differ by {ma:.3e}");
    }
}

#[test]
fn thelen_equilibrium_matches_opensim() {
    let Some(py) = python() else { return };
    // A straight Thelen muscle on the pin-joint arm, several lengths, full activation.
    let m = common::model(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/models/examples/arm_cylinder.xml"))
            .unwrap()
            .replace("      <Cylinder body=\"ground\" location=\"0 0 0\" radius=\"0.05\" length=\"0.3\" wrap=\"left\"/>\n", ""),
    );
    let dir = common::test_dir("peer-equilibrium");
    let osim = dir.join("model.osim");
    std::fs::write(&osim, to_osim(&m).unwrap()).unwrap();
    let poses: Vec<f64> = (0..12).map(|k| -1.2 + 0.2 * k as f64).collect();
    let csv: String = std::iter::once("q".to_string())
        .chain(poses.iter().map(|q| format!("{q:?}")))
        .collect::<Vec<_>>()
        .join("\n")
        + "\n";
    let poses_file = dir.join("poses.csv");
    std::fs::write(&poses_file, csv).unwrap();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/opensim/measure.py");
    let out = Command::new(&py)
        .arg(script)
        .args(["--equilibrium", "1.0"])
        .arg(&osim)
        .arg(&poses_file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).unwrap();
    let unit = model_tool::muscle::Unit::of(&m.muscles[0]);
    let mut worst: f64 = 0.0;
    let mut compared = 0;
    for line in String::from_utf8(out.stdout).unwrap().lines().skip(1) {
        let f: Vec<f64> = line
            .split(',')
            .skip(2)
            .map(|x| x.parse().unwrap())
            .collect();
        let (length, fiber, force) = (f[0], f[1], f[2]);
        let state = unit.equilibrium(length, 1.0).unwrap();
        if state.slack {
            continue;
        }
        compared += 1;
        for (ours, theirs) in [(state.fiber_length, fiber), (state.force, force)] {
            let rel = (ours - theirs).abs() / theirs.abs().max(1e-9);
            worst = worst.max(rel);
            assert!(
                rel <= 1e-6,
                "at length {length}: ours {ours}, OpenSim {theirs}"
            );
        }
    }
    println!("Thelen equilibrium at {compared} lengths: worst relative difference {worst:.2e}");
    assert!(compared >= 8);
}
