//! `validate`: the broken-file corpus (one rule per file, diagnostics snapshotted), the valid
//! fixtures, and the command's exit codes and output formats.

mod common;

use common::tool_command as tool;
use model_tool::diagnostic::Severity;
use model_tool::load_model_text;
use std::path::Path;

fn rel(path: &Path) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    path.strip_prefix(root)
        .unwrap_or(path)
        .display()
        .to_string()
}

#[test]
fn every_broken_file_is_rejected_with_positioned_errors() {
    common::with_snapshots("invalid", || {
        insta::glob!("invalid/*.xml", |path| {
            let text = std::fs::read_to_string(path).unwrap();
            let loaded = load_model_text(&rel(path), text);
            assert!(loaded.model.is_none(), "{} was accepted", path.display());
            let located = loaded.located();
            assert!(
                located.iter().any(|l| l.severity == Severity::Error),
                "{} has no error",
                path.display()
            );
            for l in &located {
                assert!(l.line >= 1 && l.column >= 1);
            }
            let lines: Vec<String> = located.iter().map(|l| l.to_string()).collect();
            insta::assert_snapshot!(lines.join("\n"));
        });
    });
}

#[test]
fn the_corpus_covers_at_least_thirty_rules() {
    let dir = common::root("tests/invalid");
    let n = std::fs::read_dir(dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "xml")
        })
        .count();
    assert!(n >= 30, "only {n} broken files");
}

#[test]
fn valid_files_give_exit_0_and_one_summary_line() {
    let out = tool()
        .args([
            "validate",
            "models/examples/arm_cylinder.xml",
            "tests/fixtures/girdle.xml",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert_eq!(
        String::from_utf8(out.stdout).unwrap(),
        "models/examples/arm_cylinder.xml: ok — 2 bodies, 1 joint, 1 coordinate, 0 constraints, 1 muscle, 0 protocols\n\
         tests/fixtures/girdle.xml: ok — 4 bodies, 3 joints, 9 coordinates, 1 constraint, 4 muscles, 2 protocols\n"
    );
}

#[test]
fn invalid_files_give_exit_1_and_json_diagnostics() {
    let out = tool()
        .args([
            "validate",
            "--format",
            "json",
            "tests/invalid/negative_radius.xml",
            "tests/invalid/bad_wrap_keyword.xml",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let items = v.as_array().unwrap();
    assert_eq!(items.len(), 2);
    assert_eq!(items[0]["file"], "tests/invalid/negative_radius.xml");
    assert_eq!(items[0]["line"], 26);
    assert_eq!(items[0]["column"], 56);
    assert_eq!(items[0]["severity"], "error");
    assert_eq!(
        items[0]["message"],
        "muscle 'mus': <Cylinder>: radius must be > 0 m, found -0.05"
    );
    assert_eq!(items[1]["file"], "tests/invalid/bad_wrap_keyword.xml");
}

#[test]
fn usage_and_io_problems_give_exit_2() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let missing = tool()
        .args(["validate", "no/such/file.xml"])
        .current_dir(dir)
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&missing.stderr).contains("no/such/file.xml: error: cannot read")
    );
    let usage = tool().args(["validate"]).current_dir(dir).output().unwrap();
    assert_eq!(usage.status.code(), Some(2));
    let typo = tool()
        .args(["valdate", "x.xml"])
        .current_dir(dir)
        .output()
        .unwrap();
    assert_eq!(typo.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&typo.stderr).contains("validate"));
}

#[test]
fn oversized_files_are_refused_before_reading() {
    let dir = common::test_dir("size");
    let big = dir.join("big.xml");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(model_tool::format::read::MAX_FILE_BYTES as u64 + 1)
        .unwrap();
    let out = tool()
        .args(["validate", big.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("larger than the 16 MiB limit"), "{err}");
    // The same limit applies to text handed to the library directly.
    let loaded = load_model_text(
        "big",
        " ".repeat(model_tool::format::read::MAX_FILE_BYTES + 1),
    );
    assert!(loaded.located()[0].message.contains("limit"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn non_utf8_files_are_an_io_error() {
    let dir = common::test_dir("utf8");
    let f = dir.join("latin1.xml");
    std::fs::write(&f, b"<Model name=\"caf\xe9\" format=\"1\"/>").unwrap();
    let out = tool()
        .args(["validate", f.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not UTF-8"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn warnings_alone_still_validate() {
    // Regression (found by the fuzzer): a coordinate that drives no rotation is a warning, and
    // the model must still compile, also next to reader errors.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/examples/arm_cylinder.xml"
    ))
    .unwrap();
    let spare = text.replace(
        "  </Coordinates>",
        "    <Coordinate name=\"spare\" default=\"0\" min=\"-1\" max=\"1\"/>\n  </Coordinates>",
    );
    let loaded = load_model_text("spare.xml", spare.clone());
    assert!(loaded.model.is_some());
    let located = loaded.located();
    assert_eq!(located.len(), 1);
    assert_eq!(located[0].severity, Severity::Warning);
    assert!(
        located[0]
            .message
            .contains("coordinate 'spare' drives no joint rotation")
    );
    let broken = spare.replace("<Rotation coordinate", ">Rotation coordinate");
    let loaded = load_model_text("broken.xml", broken);
    assert!(loaded.model.is_none());
}
