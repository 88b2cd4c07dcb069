//! `import`: an OpenSim model into the model-tool format. DAS3's girdle muscles keep their
//! attachment points to the last digit; unsupported parts are listed, never dropped silently.

mod common;

use model_tool::diagnostic::{Severity, SourceFile};
use model_tool::format::document::PathElement;
use model_tool::format::xml;
use model_tool::import::osim::{ImportOptions, import_osim};

const DAS3: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/sources/das4_v4.osim");

/// A muscle's fixed path points: (body, location) in order.
type Points = Vec<(String, [f64; 3])>;

fn das3_points() -> Vec<(String, Points)> {
    // Read the attachment points straight from the .osim, independently of the importer.
    let text = std::fs::read_to_string(DAS3).unwrap();
    let mut d = model_tool::diagnostic::Diagnostics::default();
    let root = xml::parse(&text, &mut d).unwrap();
    let model = root.children.iter().find(|c| c.name == "Model").unwrap();
    let forces = model
        .children
        .iter()
        .find(|c| c.name == "ForceSet")
        .unwrap();
    let objects = forces
        .children
        .iter()
        .find(|c| c.name == "objects")
        .unwrap();
    let mut out = Vec::new();
    for m in &objects.children {
        let name = m.attribute("name").unwrap().value.clone();
        let girdle = [
            "trap_",
            "serr_ant",
            "lev_scap",
            "rhomboid",
            "pect_min",
            "pect_maj",
            "lat_dorsi",
        ];
        if !girdle.iter().any(|g| name.starts_with(g)) {
            continue;
        }
        let path = m
            .children
            .iter()
            .find(|c| c.name == "GeometryPath")
            .unwrap();
        let set = path
            .children
            .iter()
            .find(|c| c.name == "PathPointSet")
            .unwrap();
        let objects = set.children.iter().find(|c| c.name == "objects").unwrap();
        let points = objects
            .children
            .iter()
            .filter(|p| p.name == "PathPoint")
            .map(|p| {
                let frame = p
                    .children
                    .iter()
                    .find(|c| c.name == "socket_parent_frame")
                    .unwrap()
                    .text
                    .trim()
                    .rsplit('/')
                    .next()
                    .unwrap()
                    .to_string();
                let loc: Vec<f64> = p
                    .children
                    .iter()
                    .find(|c| c.name == "location")
                    .unwrap()
                    .text
                    .split_ascii_whitespace()
                    .map(|t| t.parse().unwrap())
                    .collect();
                (frame, [loc[0], loc[1], loc[2]])
            })
            .collect();
        out.push((name, points));
    }
    out
}

#[test]
fn das3_girdle_attachments_are_kept_to_the_last_digit() {
    let text = std::fs::read_to_string(DAS3).unwrap();
    let imported = import_osim(
        &text,
        &ImportOptions {
            ground: Some("thorax".into()),
        },
    )
    .unwrap();
    let muscles = &imported.document.muscles.as_ref().unwrap().muscles;
    let expected = das3_points();
    assert!(expected.len() >= 45, "{} girdle elements", expected.len());
    for (name, points) in &expected {
        let m = muscles
            .iter()
            .find(|m| *m.name == *name)
            .unwrap_or_else(|| panic!("{name} not imported"));
        let got: Points = m
            .path
            .iter()
            .filter_map(|e| match e {
                PathElement::Origin(p) | PathElement::ViaPoint(p) | PathElement::Insertion(p) => {
                    Some((p.body.value.clone(), p.location.value))
                }
                _ => None,
            })
            .collect();
        assert_eq!(&got, points, "{name}");
    }
    // The collapsed joints: three rotations each, DAS3's centres and axes in order.
    let joints = &imported.document.joints;
    let sc = joints.iter().find(|j| *j.child == "clavicle_r").unwrap();
    assert_eq!(*sc.parent, "thorax");
    assert_eq!(sc.location_in_parent.value, [0.0014, -0.0152, 0.0028]);
    let names: Vec<&str> = sc
        .rotations
        .iter()
        .map(|r| r.coordinate.value.as_str())
        .collect();
    assert_eq!(names, ["SC_y", "SC_z", "SC_x"]);
    let gh = joints.iter().find(|j| *j.child == "humerus_r").unwrap();
    let axes: Vec<[f64; 3]> = gh.rotations.iter().map(|r| r.axis.value).collect();
    assert_eq!(axes, [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]);
    // The written model reads back (its hand segments' inertias are DAS3's, which are invalid:
    // listed as warnings by the import, errors by validate).
    let written = model_tool::format::write_document(&imported.document);
    let loaded = model_tool::load_model_text("das3.xml", written);
    let errors: Vec<String> = loaded
        .located()
        .iter()
        .filter(|l| l.severity == Severity::Error)
        .map(|l| l.message.clone())
        .collect();
    assert!(
        errors
            .iter()
            .all(|e| e.contains("inertia is not positive definite")),
        "{errors:?}"
    );
    assert_eq!(errors.len(), 18, "the 18 hand segments");
}

#[test]
fn unsupported_parts_are_listed() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/osim/unsupported.osim");
    let text = std::fs::read_to_string(path).unwrap();
    let imported = import_osim(&text, &ImportOptions::default()).unwrap();
    let source = SourceFile::new("tests/osim/unsupported.osim", text);
    let lines: Vec<String> = imported
        .diagnostics
        .into_sorted()
        .iter()
        .map(|d| source.locate(d).to_string())
        .collect();
    common::with_snapshots("", || {
        insta::assert_snapshot!("import_unsupported_warnings", lines.join("\n"));
    });
    // What is supported came through and validates.
    let written = model_tool::format::write_document(&imported.document);
    let m = common::model(&written);
    assert_eq!(m.muscles.len(), 1);
    assert_eq!(
        m.coordinates.len(),
        1,
        "the translation coordinate is not imported"
    );
    assert!(matches!(
        m.muscles[0].path.obstacle,
        Some((0, model_tool::model::Obstacle::Cylinder(_)))
    ));
}

#[test]
fn not_an_osim_file_is_an_error() {
    let err = import_osim(
        "<Model name=\"x\" format=\"1\"/>",
        &ImportOptions::default(),
    )
    .unwrap_err();
    assert!(err.items[0].message.contains("<OpenSimDocument>"));
    let dir = common::test_dir("import-not-osim");
    let written = dir.join("x.xml");
    let out = common::tool(&[
        "import",
        "models/examples/arm_cylinder.xml",
        "-o",
        written.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("an OpenSim model file has <OpenSimDocument>")
    );
    assert!(!written.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A coordinate range that does not read as two numbers is a warning at its element, and the
/// coordinate keeps only its default value (a bad token was once dropped without a word).
#[test]
fn a_bad_coordinate_range_is_a_positioned_warning() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/osim/unsupported.osim");
    let good = std::fs::read_to_string(path).unwrap();
    for (range, expected) in [
        (
            "-3 x3",
            "coordinate 'q': <range>: `x3` is not a number; expected two numbers (min max)",
        ),
        (
            "-3",
            "coordinate 'q': <range>: 1 numbers; expected two (min max)",
        ),
    ] {
        let text = good.replace("<range>-3 3</range>", &format!("<range>{range}</range>"));
        let imported = import_osim(&text, &ImportOptions::default()).unwrap();
        let source = SourceFile::new("bad.osim", text.clone());
        let found: Vec<String> = imported
            .diagnostics
            .items
            .iter()
            .filter(|d| d.message.contains("<range>"))
            .map(|d| source.locate(d).to_string())
            .collect();
        assert_eq!(found.len(), 1, "{found:?}");
        assert!(found[0].starts_with("bad.osim:22:"), "{}", found[0]);
        assert!(found[0].contains(expected), "{}", found[0]);
        assert_eq!(
            imported
                .diagnostics
                .items
                .iter()
                .filter(|d| d.severity == Severity::Warning && d.message.contains("<range>"))
                .count(),
            1
        );
        let q = &imported.document.coordinates[0];
        assert_eq!(
            (q.min.value, q.max.value),
            (0.0, 0.0),
            "the default value only"
        );
    }
}

/// When the imported model does not compile, the obstacles cannot be placed: the warning says so
/// and gives each reason where the .osim file has it.
#[test]
fn why_obstacles_could_not_be_placed_is_shown() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/osim/unsupported.osim");
    let text = std::fs::read_to_string(path)
        .unwrap()
        .replace("<range>-3 3</range>", "<range>1 3</range>");
    let imported = import_osim(&text, &ImportOptions::default()).unwrap();
    let source = SourceFile::new("bad.osim", text.clone());
    let lines: Vec<String> = imported
        .diagnostics
        .items
        .iter()
        .map(|d| source.locate(d).to_string())
        .collect();
    assert!(
        lines
            .iter()
            .any(|l| l.contains("obstacle placement and wrap senses were not worked out")),
        "{lines:#?}"
    );
    let reasons: Vec<&String> = lines
        .iter()
        .filter(|l| l.contains("obstacle placement: "))
        .collect();
    assert!(!reasons.is_empty(), "{lines:#?}");
    assert!(
        reasons.iter().all(|l| l.starts_with("bad.osim:22:")),
        "{reasons:#?}"
    );
}

/// A thoracoscapular model of Seth et al.'s kind: the unsupported joint is reported by its type
/// with the bodies it joined and the coordinates lost, a zero tendon slack length is a warning,
/// the import ends with a summary line and, since the written model does not validate, says so
/// with the reasons and what to add (through the binary).
#[test]
fn an_unsupported_scapulothoracic_joint_is_named_with_what_it_loses() {
    let dir = common::test_dir("import-scapulothoracic");
    let written = dir.join("st.xml");
    let out = common::tool(&[
        "import",
        "tests/osim/scapulothoracic.osim",
        "-o",
        written.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    for expected in [
        "tests/osim/scapulothoracic.osim:24:7: warning: joint 'scapulothoracic': a <ScapulothoracicJoint> has no counterpart",
        "so 'scapula' is not attached to 'thorax' and its coordinates 'scapula_abduction', 'scapula_elevation', 'scapula_upward_rot', 'scapula_winging' are lost",
        "tests/osim/scapulothoracic.osim:40:5: warning: <ConstraintSet> not imported: PointConstraint 'ac_joint'",
        "is a <WrapEllipsoid>, which has no counterpart",
        "tests/osim/scapulothoracic.osim:56:9: warning: muscle 'serratus': tendon_slack_length is 0",
        &format!(
            "imported into {}: 3 bodies, 1 joints, 0 coordinates, 1 muscles; 7 warnings",
            written.display()
        ),
        "the written model does not validate yet (2 errors",
        "body 'scapula' is not connected to the ground",
        "<Protocols> for the exercises (docs/format.md, \"<Protocol name effort>\"",
    ] {
        assert!(err.contains(expected), "{expected}\n{err}");
    }
    // The coordinates of the unsupported joint are not left behind, unattached.
    let text = std::fs::read_to_string(&written).unwrap();
    assert!(!text.contains("scapula_abduction"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}
