//! `inspect`: the command's CSV and JSON output, pose handling, and errors.

mod common;

use common::tool;

#[test]
fn the_example_model_at_a_few_poses() {
    let out = tool(&[
        "inspect",
        "models/examples/arm_cylinder.xml",
        "--poses",
        "tests/poses/arm_sweep.csv",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = String::from_utf8(out.stdout).unwrap();
    common::with_snapshots("", || {
        insta::assert_snapshot!("inspect_arm_cylinder_csv", csv);
    });
    // The exact-helix lengths (OpenSim 4.6's, tests/paths.rs) are in the output.
    for expected in ["0.44437546", "0.41961796", "0.40477778", "0.36095715"] {
        assert!(csv.contains(expected), "{expected} not in\n{csv}");
    }
}

#[test]
fn json_carries_the_same_and_the_path_points() {
    let out = tool(&[
        "inspect",
        "models/examples/arm_cylinder.xml",
        "--poses",
        "tests/poses/arm_sweep.csv",
        "--format",
        "json",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let poses = v.as_array().unwrap();
    assert_eq!(poses.len(), 4);
    assert_eq!(poses[1]["pose"], "rest");
    assert_eq!(poses[1]["coordinates"]["q"], 0.0);
    let m = &poses[1]["muscles"][0];
    assert_eq!(m["name"], "mus");
    assert!((m["length_m"].as_f64().unwrap() - 0.419617969).abs() < 1e-9);
    assert!(m["in_contact"].as_bool().unwrap());
    let points = m["path_points_m"].as_array().unwrap();
    assert!(
        points.len() > 4,
        "origin, contact, arc samples, contact, insertion"
    );
    // Consecutive points add up to the length (the arc is sampled, so a little shorter).
    let p: Vec<[f64; 3]> = points
        .iter()
        .map(|p| {
            [
                p[0].as_f64().unwrap(),
                p[1].as_f64().unwrap(),
                p[2].as_f64().unwrap(),
            ]
        })
        .collect();
    let polyline: f64 = p
        .windows(2)
        .map(|w| {
            ((w[1][0] - w[0][0]).powi(2)
                + (w[1][1] - w[0][1]).powi(2)
                + (w[1][2] - w[0][2]).powi(2))
            .sqrt()
        })
        .sum();
    let length = m["length_m"].as_f64().unwrap();
    assert!(
        polyline <= length + 1e-12 && polyline > length - 1e-4,
        "{polyline} vs {length}"
    );
    // Lifted off at q = 1: two points, straight.
    assert_eq!(
        poses[3]["muscles"][0]["path_points_m"]
            .as_array()
            .unwrap()
            .len(),
        2
    );
}

#[test]
fn the_default_pose_solves_the_constraint() {
    let out = tool(&["inspect", "tests/fixtures/girdle.xml", "--format", "json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v[0]["pose"], "default");
    assert!(v[0]["constraint_residual"].as_f64().unwrap() <= 1e-12);
    // Every coordinate listed: used as given, residual reported.
    let dir = common::test_dir("inspect");
    let m = common::model_file("tests/fixtures/girdle.xml");
    let header: Vec<&str> = m.coordinates.iter().map(|c| c.name.as_str()).collect();
    let values: Vec<String> = m
        .coordinates
        .iter()
        .map(|c| c.default.to_string())
        .collect();
    let given = dir.join("given.csv");
    std::fs::write(
        &given,
        format!("{}\n{}\n", header.join(","), values.join(",")),
    )
    .unwrap();
    let out = tool(&[
        "inspect",
        "tests/fixtures/girdle.xml",
        "--poses",
        given.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(
        v[0]["constraint_residual"].as_f64().unwrap() > 1e-6,
        "DAS3's rest pose is off the ellipsoid"
    );
    assert_eq!(v[0]["coordinates"]["ac_tilt"], -0.4353);
    // One dependent coordinate listed, the other not: an error.
    let partial = dir.join("partial.csv");
    std::fs::write(&partial, "ac_tilt\n-0.4\n").unwrap();
    let out = tool(&[
        "inspect",
        "tests/fixtures/girdle.xml",
        "--poses",
        partial.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("lists dependent coordinate(s) ac_tilt but not ac_winging")
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_bad_poses_file_gets_line_and_column_errors_and_no_output() {
    let out = tool(&[
        "inspect",
        "models/examples/arm_cylinder.xml",
        "--poses",
        "tests/poses/bad.csv",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(
        err,
        "tests/poses/bad.csv:1:8: error: unknown column 'qq': not a coordinate of the model or `pose`; did you mean `q`? (expected one of `pose`, `q`)\n\
         tests/poses/bad.csv:3:3: error: column 'q': expected a finite number; `abc` is not a number\n\
         tests/poses/bad.csv:4:1: error: this row has 2 fields; the header has 3\n"
    );
}

/// `inspect` at the 12 postures `simulate` finds (handed over as a pose file) holds the
/// contact and gives the lengths simulate used.
#[test]
fn inspect_at_the_simulated_postures_of_the_default_model() {
    let dir = common::test_dir("poses");
    let poses = dir.join("postures.csv");
    let out = tool(&[
        "simulate",
        "models/shoulder_girdle.xml",
        "models/targets/garner_shim_male.csv",
        "--format",
        "poses",
        "-o",
        poses.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = tool(&[
        "inspect",
        "models/shoulder_girdle.xml",
        "--poses",
        poses.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let out = tool(&[
        "simulate",
        "models/shoulder_girdle.xml",
        "models/targets/garner_shim_male.csv",
        "--format",
        "json",
    ]);
    assert!(out.status.success());
    let sim: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let poses = json.as_array().expect("one entry per pose");
    assert_eq!(poses.len(), 12);
    for (pose, exercise) in poses.iter().zip(sim["exercises"].as_array().unwrap()) {
        assert_eq!(pose["pose"], exercise["name"]);
        let residual = pose["constraint_residual"].as_f64().unwrap();
        assert!(residual <= 1e-12, "{}: {residual}", pose["pose"]);
        for (m, e) in pose["muscles"]
            .as_array()
            .unwrap()
            .iter()
            .zip(exercise["muscles"].as_array().unwrap())
        {
            let (l, le) = (
                m["length_m"].as_f64().unwrap(),
                e["musculotendon_length_m"].as_f64().unwrap(),
            );
            assert!(
                (l - le).abs() <= 1e-12,
                "{} {}: {l} vs {le}",
                pose["pose"],
                m["name"]
            );
            assert!(l > 0.03 && l < 0.6, "{} {}: {l}", pose["pose"], m["name"]);
        }
    }
}
