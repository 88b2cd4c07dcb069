//! The committed JSON Schema is what `model-tool schema` prints, generated from the format types;
//! the JSON form of a model goes through serde and back unchanged.

mod common;

use common::tool_command;
use model_tool::format::{Document, json_schema};
use model_tool::load_model_text;

const SCHEMA_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/schemas/model.schema.json");

#[test]
fn the_committed_schema_is_current() {
    let committed = std::fs::read_to_string(SCHEMA_PATH).unwrap();
    assert!(
        committed == json_schema(),
        "schemas/model.schema.json is stale: run `cargo run -- schema -o schemas/model.schema.json`"
    );
}

#[test]
fn the_schema_command_prints_it_and_writes_it() {
    let out = tool_command().arg("schema").output().unwrap();
    assert!(out.status.success());
    assert_eq!(String::from_utf8(out.stdout).unwrap(), json_schema());
    let dir = common::test_dir("schema");
    let file = dir.join("s.json");
    let out = tool_command()
        .args(["schema", "-o"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_eq!(std::fs::read_to_string(&file).unwrap(), json_schema());
    let bad = tool_command()
        .args(["schema", "-o"])
        .arg(dir.join("no/such/dir/s.json"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_schema_describes_every_element() {
    let schema: serde_json::Value = serde_json::from_str(&json_schema()).unwrap();
    let defs = schema["$defs"].as_object().unwrap();
    for name in [
        "Body",
        "Marker",
        "PointMass",
        "Joint",
        "Rotation",
        "Coordinate",
        "Constraint",
        "EllipsoidContact",
        "ContactPoint",
        "MuscleSet",
        "Muscle",
        "Parameter",
        "PathElement",
        "PathPoint",
        "Cylinder",
        "DoubleCylinder",
        "Sphere",
        "Stub",
        "Protocol",
        "Apparatus",
        "HumeralAxis",
        "AxialRotation",
        "Fixed",
        "AngleMeasure",
        "WrapSense",
        "CurveSet",
        "TendonModel",
        "Effort",
        "AngleReference",
    ] {
        assert!(defs.contains_key(name), "no $defs/{name}");
    }
    // Spans are not part of the format.
    assert!(!json_schema().contains("\"span\"") && !json_schema().contains("\"at\""));
    assert_eq!(defs["Muscle"]["additionalProperties"], false);
}

#[test]
fn the_json_form_round_trips() {
    for path in [
        "models/examples/arm_cylinder.xml",
        "tests/fixtures/girdle.xml",
    ] {
        let text =
            std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path))
                .unwrap();
        let doc = load_model_text(path, text).document.unwrap();
        let json = serde_json::to_string(&doc).unwrap();
        let back: Document = serde_json::from_str(&json).unwrap();
        assert_eq!(back, doc, "{path}");
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        assert!(v["muscles"]["muscles"][0]["optimal_fiber_length"]["value"].is_number());
    }
}
