//! `model-tool export`: the CSV of the default model (snapshot), the JSON (validates against the
//! model schema and reads back to the same document), and the `.osim` exports of the default
//! and example models loaded in OpenSim 4.6, whose muscle lengths and moment arms at the
//! default pose and the 12 exercise postures are compared with ours.
//!
//! The OpenSim part needs Python with `opensim==4.6` (`scripts/test.sh` installs it; see
//! tests/opensim_peer.rs); MODEL_TOOL_NO_OPENSIM=1 skips it on purpose.

mod common;

use common::{python, root, tool};
use model_tool::export::osim::{MuscleClass, Options, Wrap, export};
use model_tool::model::Model;
use model_tool::simulation::Simulation;
use std::path::Path;
use std::process::Command;

fn test_dir(name: &str) -> std::path::PathBuf {
    common::test_dir(&format!("export-{name}"))
}

#[test]
fn the_csv_export_of_the_default_model() {
    let dir = test_dir("csv");
    let out = dir.join("muscles.csv");
    let r = tool(&[
        "export",
        "models/shoulder_girdle.xml",
        "--to",
        "csv",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    // One row per muscle; Fom is the volume's: 330 kPa · V / Lom.
    let m = common::model_file("models/shoulder_girdle.xml");
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len(), m.muscles.len());
    for row in &rows {
        let f: Vec<&str> = row.split(',').collect();
        let (lom, fom, volume): (f64, f64, f64) = (
            f[1].parse().unwrap(),
            f[7].parse().unwrap(),
            f[8].parse().unwrap(),
        );
        assert!((fom - 330e3 * volume / lom).abs() <= 1e-9 * fom, "{row}");
    }
    common::with_snapshots("", || {
        insta::assert_snapshot!("export_default_csv", text);
    });
}

#[test]
fn the_json_export_validates_against_the_schema_and_reads_back() {
    let schema: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root("schemas/model.schema.json")).unwrap())
            .unwrap();
    let validator = jsonschema::validator_for(&schema).unwrap();
    for model in [
        "models/shoulder_girdle.xml",
        "models/examples/arm_cylinder.xml",
    ] {
        let dir = test_dir("json");
        let out = dir.join("model.json");
        let r = tool(&["export", model, "--to", "json", "-o", out.to_str().unwrap()]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        let errors: Vec<String> = validator
            .iter_errors(&json)
            .map(|e| e.to_string())
            .collect();
        assert!(errors.is_empty(), "{model}: {errors:?}");
        // It reads back into the format's types and writes the same JSON again (the types
        // carry source positions, which JSON has none of, so the documents are compared as
        // JSON).
        let back: model_tool::format::Document = serde_json::from_value(json).unwrap();
        assert!(
            model_tool::export::json::to_json(&back).unwrap()
                == std::fs::read_to_string(&out).unwrap(),
            "{model}: the JSON reads back differently"
        );
    }
}

/// The default pose and, for the default model, the 12 exercise postures.
fn poses(model: &Model, exercises: bool) -> Vec<Vec<f64>> {
    let solver = model_tool::kinematics::ConstraintSolver::new(model).unwrap();
    let mut poses = vec![solver.default_pose.clone()];
    if exercises {
        let s = Simulation::run(model, &common::garner_shim_targets(model), false).unwrap();
        poses.extend(s.exercises.iter().map(|e| e.coordinates.clone()));
    }
    poses
}

#[derive(Default, Debug)]
struct Worst {
    /// Worst length and moment-arm differences, m, over the paths without obstacles.
    straight: (f64, f64),
    /// Worst length difference over the paths with an obstacle they do not touch (ours).
    clear: f64,
    /// Worst length difference over the paths in contact with their obstacle (ours).
    wrapped: f64,
    wrapped_compared: usize,
    /// Wrapped paths whose lengths agree to 1e-8 m and to 3.4e-5 m.
    wrapped_within: (usize, usize),
    /// Over the paths with an obstacle: worst moment-arm difference against OpenSim's
    /// computeMomentArm where that agrees with OpenSim's own −dL/dq (central differences,
    /// h = 1e-6) to 1e-6 m, and against that −dL/dq everywhere.
    obstacle_arms: (f64, f64),
    /// Paths with an obstacle where computeMomentArm and OpenSim's own −dL/dq differ by over
    /// 1e-6 m.
    moment_arm_solver_off: usize,
    /// Paths OpenSim could not compute.
    not_computed: usize,
    /// Wrapped paths whose cable solve ran away in OpenSim (longer than ten times ours).
    runaway: usize,
}

fn largest_gap(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn compare(model: &Model, options: Options, poses: &[Vec<f64>], tag: &str) -> Option<Worst> {
    let py = python()?;
    let osim = export(model, &options).unwrap();
    let scholz = options.wrap == Wrap::Scholz;
    let theirs = common::opensim_paths(&py, &osim.text, model, poses, scholz, tag);
    let mut w = Worst::default();
    for (k, q) in poses.iter().enumerate() {
        let (lengths, ma, paths) = common::evaluate(model, q);
        for (i, m) in model.muscles.iter().enumerate() {
            let Some(peer) = &theirs[k][i] else {
                w.not_computed += 1;
                continue;
            };
            let dl = (lengths[i] - peer.length).abs();
            let dma = largest_gap(&ma[i], &peer.moment_arms);
            if m.path.obstacle.is_none() {
                w.straight = (w.straight.0.max(dl), w.straight.1.max(dma));
                continue;
            }
            if paths.flags[i].in_contact {
                if peer.length > 10.0 * lengths[i] {
                    w.runaway += 1;
                    continue;
                }
                w.wrapped_compared += 1;
                w.wrapped_within.0 += usize::from(dl <= 1e-8);
                w.wrapped_within.1 += usize::from(dl <= 3.4e-5);
                w.wrapped = w.wrapped.max(dl);
            } else {
                w.clear = w.clear.max(dl);
            }
            if largest_gap(&peer.moment_arms, &peer.central_differences) <= 1e-6 {
                w.obstacle_arms.0 = w.obstacle_arms.0.max(dma);
            } else {
                w.moment_arm_solver_off += 1;
            }
            let against_differences = largest_gap(&ma[i], &peer.central_differences);
            w.obstacle_arms.1 = w.obstacle_arms.1.max(against_differences);
        }
    }
    eprintln!("{tag}: {w:?}");
    Some(w)
}

/// Every export loads and initialises in OpenSim 4.6; the paths without obstacles match ours to
/// 1e-9 m (lengths and moment arms), and so do the lengths of paths that clear their obstacle.
///
/// Scholz exports (exact geodesics): every wrapped path of both models whose cable solve
/// converges matches ours to 1e-8 m; in the default model OpenSim's cable runs away (to 20 km)
/// at 2 of the 127 wrapped paths of the 13 poses (rmjt3 at pro_front, ltdi at ret_back), which
/// is not a geodesic of anything and is counted, not compared. Moment arms of the paths with
/// obstacles match OpenSim's own −dL/dq (its central differences, h = 1e-6, whose noise is the
/// cable's ~1e-12 m length tolerance over h) to 1e-6 m, and its computeMomentArm to 1e-6 m
/// wherever that agrees with its own −dL/dq (it does not at 12 wrapped and some clear paths
/// of the default model, by up to 0.27 m: an OpenSim limitation with Scholz paths).
///
/// Classic exports: the example's cylinder within 3.4e-5 m (the largest WrapCylinder error
/// against the exact helix, measured in OpenSim 4.6). The default model's
/// wrapped paths are counted and reported (docs/export.md): WrapCylinder wraps some the other
/// way or flips between two solutions within 1e-6 rad, and wraps a double cylinder one
/// cylinder at a time.
#[test]
fn osim_exports_load_in_opensim_and_match_our_paths() {
    let girdle = common::model_file("models/shoulder_girdle.xml");
    let arm = common::model_file("models/examples/arm_cylinder.xml");
    let girdle_poses = poses(&girdle, true);
    let arm_poses = poses(&arm, false);
    for wrap in [Wrap::Scholz, Wrap::Classic] {
        for muscle in [MuscleClass::Thelen2003, MuscleClass::Millard2012] {
            let options = Options { wrap, muscle };
            let tag = format!("{wrap:?}-{muscle:?}");
            let Some(g) = compare(&girdle, options, &girdle_poses, &format!("girdle-{tag}")) else {
                return;
            };
            let a = compare(&arm, options, &arm_poses, &format!("arm-{tag}")).unwrap();
            for w in [&g, &a] {
                assert!(w.straight.0 <= 1e-9 && w.straight.1 <= 1e-9, "{tag}: {w:?}");
                assert!(w.clear <= 1e-9, "{tag}: {w:?}");
                assert_eq!(w.not_computed, 0, "{tag}: {w:?}");
            }
            assert_eq!(
                a.wrapped_compared, 1,
                "{tag}: the example's path wraps at its default pose"
            );
            if wrap == Wrap::Scholz {
                for w in [&g, &a] {
                    assert_eq!(w.wrapped_within.0, w.wrapped_compared, "{tag}: {w:?}");
                    assert!(w.wrapped <= 1e-8, "{tag}: {w:?}");
                    assert!(
                        w.obstacle_arms.0 <= 1e-6 && w.obstacle_arms.1 <= 1e-6,
                        "{tag}: {w:?}"
                    );
                }
                assert_eq!(g.wrapped_compared + g.runaway, 127, "{tag}: {g:?}");
                assert!(g.runaway <= 2, "{tag}: {g:?}");
                assert_eq!(a.runaway, 0, "{tag}: {a:?}");
            } else {
                assert!(a.wrapped <= 3.4e-5, "{tag}: {a:?}");
                // A guard on what docs/export.md reports: 92 of the 127 within 3.4e-5 m.
                assert!(g.wrapped_within.1 >= 92, "{tag}: {g:?}");
            }
        }
    }
}

#[test]
fn an_osim_export_names_what_it_cannot_carry_on_stderr_and_in_the_file() {
    let dir = test_dir("warnings");
    let out = dir.join("girdle.osim");
    let r = tool(&[
        "export",
        "models/shoulder_girdle.xml",
        "--to",
        "osim",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success());
    let stderr = String::from_utf8_lossy(&r.stderr);
    let text = std::fs::read_to_string(&out).unwrap();
    let warnings: Vec<&str> = stderr
        .lines()
        .filter_map(|l| l.strip_prefix("models/shoulder_girdle.xml: warning: "))
        .collect();
    assert!(
        warnings.iter().any(|w| w.contains("ellipsoid contact")),
        "{stderr}"
    );
    for w in &warnings {
        assert!(
            text.contains(&format!("<!-- Not carried over: {w} -->")),
            "{w}"
        );
    }
    // A directory that does not exist: a usage/I-O error, and nothing written.
    let missing = dir.join("missing/out.osim");
    let r = tool(&[
        "export",
        "models/shoulder_girdle.xml",
        "--to",
        "csv",
        "-o",
        missing.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(!missing.exists());
}

/// `export-params` into DAS3's own model (models/sources/das4_v4.osim, MIT): with a names map,
/// exactly the three numbers of each mapped muscle change, the unmatched muscles are listed,
/// and OpenSim reads our values back from the result.
#[test]
fn export_params_changes_only_the_mapped_muscles_numbers_and_opensim_reads_them() {
    let dir = test_dir("params");
    let map = dir.join("map.csv");
    std::fs::write(
        &map,
        "muscle,osim_muscle\ntrapt1,trap_scap_3\nlvs,lev_scap_1\nrmn,rhomboid_1\npmn,pect_min_1\nltdt,lat_dorsi_1\n",
    )
    .unwrap();
    let export_params = |out: &Path| {
        tool(&[
            "export-params",
            "models/shoulder_girdle.xml",
            "--into",
            "models/sources/das4_v4.osim",
            "-o",
            out.to_str().unwrap(),
            "--map",
            map.to_str().unwrap(),
        ])
    };
    let out = dir.join("das.osim");
    let r = export_params(&out);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(
        stderr.contains("14 of the model's muscles are not in"),
        "{stderr}"
    );
    let input = std::fs::read_to_string(root("models/sources/das4_v4.osim")).unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    let changed = common::changed_elements(&input, &text);
    assert_eq!(changed.len(), 15, "three numbers for each of five muscles");
    for (x, _) in &changed {
        assert!(
            [
                "<max_isometric_force",
                "<optimal_fiber_length",
                "<tendon_slack_length"
            ]
            .iter()
            .any(|t| x.contains(t)),
            "{x}"
        );
    }
    // A map naming a muscle we do not have: an error at its line and column, nothing written.
    std::fs::write(&map, "muscle,osim_muscle\ntrapt9,trap_scap_3\n").unwrap();
    let bad = dir.join("bad.osim");
    let r = export_params(&bad);
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("map.csv:2:1: error:") && err.contains("did you mean 'trapt'"),
        "{err}"
    );
    assert!(!bad.exists());
    // OpenSim loads the result and has our numbers.
    let Some(py) = python() else { return };
    let m = common::model_file("models/shoulder_girdle.xml");
    let script = format!(
        "import opensim as o\no.Logger.setLevelString('error')\nm = o.Model(r'{}')\nm.initSystem()\nfor n in ['trap_scap_3', 'lat_dorsi_1']:\n    x = m.getMuscles().get(n)\n    print(n, repr(x.getMaxIsometricForce()), repr(x.getOptimalFiberLength()), repr(x.getTendonSlackLength()))\n",
        out.display()
    );
    let r = Command::new(py).args(["-c", &script]).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let printed = String::from_utf8_lossy(&r.stdout);
    for (ours, theirs) in [("trapt1", "trap_scap_3"), ("ltdt", "lat_dorsi_1")] {
        let mu = &m.muscles[m.muscle_index(ours).unwrap()];
        let line = printed.lines().find(|l| l.starts_with(theirs)).unwrap();
        let v: Vec<f64> = line
            .split(' ')
            .skip(1)
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!(
            v,
            vec![
                mu.max_isometric_force(),
                mu.optimal_fiber_length.value,
                mu.tendon_slack_length.value
            ],
            "{theirs}"
        );
    }
}
