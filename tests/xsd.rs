//! The XML Schema: the committed `schemas/model.xsd` is what `model-tool schema --xsd` prints,
//! and two validators the project did not write (Python's xmlschema and libxml2's, through lxml;
//! `tests/xsd/check.py`) accept every model, fixture and docs/format.md example, and reject
//! every case of the broken-file corpus except those docs/format.md lists as beyond an XSD.
//!
//! Needs the project's `.venv` (`scripts/python-env.sh`), as the OpenSim comparisons do.

mod common;

use common::xsd::{XSD_PATH, check};
use common::{root, test_dir, tool_command};
use model_tool::format::xml_schema;
use std::path::PathBuf;

/// The corpus cases an XSD 1.0 cannot reject, as docs/format.md ("XML Schema") lists them.
const BEYOND_AN_XSD: [&str; 39] = [
    "angle_axes_parallel",
    "constraint_one_point",
    "constraint_point_on_ellipsoid_body",
    "coordinate_drives_two_rotations",
    "dangling_body",
    "dangling_coordinate",
    "dangling_joint",
    "dangling_marker",
    "default_outside_range",
    "dependent_count_mismatch",
    "dependent_does_not_move_points",
    "dependent_locked",
    "doctype_entities",
    "duplicate_body_name",
    "duplicate_marker_name",
    "ellipsoid_zero_radius",
    "fixed_value_outside_range",
    "ground_as_child",
    "humeral_axis_wrong_joint",
    "inertia_not_positive_definite",
    "inertia_triangle_inequality",
    "min_above_max",
    "missing_body_inertia",
    "negative_optimal_fiber_length",
    "negative_radius",
    "no_ground_body",
    "obstacle_on_missing_body",
    "orphan_body",
    "outline_one_marker",
    "outline_unknown_marker",
    "overflow_number",
    "parameter_above_bound",
    "pennation_out_of_range",
    "stabilised_joint_not_moving_apparatus",
    "stabilised_unknown_joint",
    "two_ground_bodies",
    "zero_axis",
    "zero_mass",
    "zero_tendon_slack_length",
];

fn xml_files(dir: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "xml"))
        .collect();
    files.sort();
    files
}

/// The root start tag with the two attributes by which a model names its schema.
fn naming_its_schema(text: &str, location: &str) -> String {
    text.replacen(
        "<Model ",
        &format!(
            "<Model xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" \
             xsi:noNamespaceSchemaLocation=\"{location}\" "
        ),
        1,
    )
}

#[test]
fn the_committed_xml_schema_is_current() {
    let committed = std::fs::read_to_string(XSD_PATH).unwrap();
    assert!(
        committed == xml_schema(),
        "schemas/model.xsd is stale: run `cargo run -- schema --xsd -o schemas/model.xsd`"
    );
    let out = tool_command().args(["schema", "--xsd"]).output().unwrap();
    assert!(out.status.success());
    assert_eq!(String::from_utf8(out.stdout).unwrap(), committed);
    let dir = test_dir("xsd-command");
    let file = dir.join("model.xsd");
    let out = tool_command()
        .args(["schema", "--xsd", "-o"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_eq!(std::fs::read_to_string(&file).unwrap(), committed);
}

#[test]
fn every_model_and_format_example_follows_the_xml_schema() {
    let dir = test_dir("xsd-valid");
    let mut files = xml_files("models");
    files.extend(xml_files("models/examples"));
    files.extend(xml_files("tests/fixtures"));
    for (k, (_, text)) in common::format_examples::documents().iter().enumerate() {
        let f = dir.join(format!("format_example_{k}.xml"));
        std::fs::write(&f, text).unwrap();
        files.push(f);
    }
    // A model that names its schema, as an editor wants it.
    let named = dir.join("naming_its_schema.xml");
    let text = std::fs::read_to_string(root("models/shoulder_girdle.xml")).unwrap();
    std::fs::write(&named, naming_its_schema(&text, XSD_PATH)).unwrap();
    let out = tool_command().arg("validate").arg(&named).output().unwrap();
    assert!(out.status.success(), "{}", common::stdout(&out));
    files.push(named);
    assert!(files.len() >= 15, "{} files", files.len());
    let Some(verdicts) = check(&files) else {
        return;
    };
    for (file, (python, libxml2)) in &verdicts {
        assert!(
            python.is_none() && libxml2.is_none(),
            "{}: xmlschema {python:?}, lxml {libxml2:?}",
            file.display()
        );
    }
}

#[test]
fn every_structural_case_of_the_broken_file_corpus_breaks_the_xml_schema() {
    let files = xml_files("tests/invalid");
    let Some(verdicts) = check(&files) else {
        return;
    };
    let mut accepted = Vec::new();
    for (file, (python, libxml2)) in &verdicts {
        let case = file.file_stem().unwrap().to_str().unwrap();
        // The two validators agree on every case.
        assert_eq!(
            python.is_none(),
            libxml2.is_none(),
            "{case}: xmlschema {python:?}, lxml {libxml2:?}"
        );
        if python.is_none() {
            accepted.push(case.to_string());
        }
    }
    assert_eq!(accepted, BEYOND_AN_XSD, "the cases the XSD accepts");
    // The structural cases the issue names are all rejected.
    for case in [
        "unknown_element_misspelt",
        "unknown_attribute_misspelt",
        "missing_element",
        "missing_attribute",
        "root_not_model",
        "osim_root",
        "non_numeric_value",
        "duplicate_element",
        "vector_wrong_count",
        "text_in_structure",
        "path_without_origin",
        "two_obstacles",
        "no_strength",
        "volume_and_max_isometric_force",
        "unsupported_format_version",
    ] {
        assert!(!accepted.iter().any(|a| a == case), "{case} is accepted");
    }
    let format_md = std::fs::read_to_string(root("docs/format.md")).unwrap();
    let section = format_md
        .split("## XML Schema")
        .nth(1)
        .expect("docs/format.md has an XML Schema section");
    for case in BEYOND_AN_XSD {
        assert!(
            section.contains(&format!("`{case}`")),
            "docs/format.md's XML Schema section does not list `{case}`"
        );
    }
}

#[test]
fn a_model_names_its_schema_only_with_the_two_attributes() {
    let text = std::fs::read_to_string(root("models/examples/arm_cylinder.xml")).unwrap();
    let dir = test_dir("xsd-attributes");
    let cases = [
        ("named", naming_its_schema(&text, "model.xsd"), None),
        (
            "unbound",
            text.replacen(
                "<Model ",
                "<Model xsi:noNamespaceSchemaLocation=\"model.xsd\" ",
                1,
            ),
            Some(
                "`xsi:noNamespaceSchemaLocation` needs `xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"`",
            ),
        ),
        (
            "wrong_namespace",
            naming_its_schema(&text, "model.xsd").replace("XMLSchema-instance", "XMLSchema"),
            Some("`xmlns:xsi` must be `http://www.w3.org/2001/XMLSchema-instance`"),
        ),
        (
            "schema_location",
            naming_its_schema(&text, "model.xsd")
                .replace("xsi:noNamespaceSchemaLocation", "xsi:schemaLocation"),
            Some("unknown attribute `xsi:schemaLocation`"),
        ),
        (
            "not_on_the_root",
            text.replacen(
                "<Body ",
                "<Body xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" ",
                1,
            ),
            Some("unknown attribute `xmlns:xsi`"),
        ),
    ];
    for (name, text, expected) in cases {
        let file = dir.join(format!("{name}.xml"));
        std::fs::write(&file, &text).unwrap();
        let out = tool_command().arg("validate").arg(&file).output().unwrap();
        // validate reports on stdout.
        let report = common::stdout(&out);
        match expected {
            None => assert!(out.status.success(), "{name}: {report}"),
            Some(message) => {
                assert_eq!(out.status.code(), Some(1), "{name}: {report}");
                let line = report.lines().next().unwrap_or_default();
                assert!(
                    line.starts_with(&format!("{}:", file.display())) && line.contains(message),
                    "{name}: {report}"
                );
                // Positioned at file:line:col.
                let position: Vec<&str> = line.splitn(4, ':').collect();
                assert!(
                    position.len() == 4
                        && position[1].parse::<u32>().is_ok()
                        && position[2].parse::<u32>().is_ok(),
                    "{name}: {line}"
                );
            }
        }
    }
}
