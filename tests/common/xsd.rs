//! The XML Schema checked by validators the project did not write (`tests/xsd/check.py`).

use super::{python, root};
use std::collections::BTreeMap;
use std::path::PathBuf;

pub const XSD_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/schemas/model.xsd");

/// One file's verdicts: (xmlschema's reason, lxml's reason), `None` for valid.
pub type Verdicts = (Option<String>, Option<String>);

/// Each file's verdicts; `None` when the Python checks are skipped on purpose.
pub fn check(files: &[PathBuf]) -> Option<BTreeMap<PathBuf, Verdicts>> {
    let python = python()?;
    let out = std::process::Command::new(python)
        .arg(root("tests/xsd/check.py"))
        .arg(XSD_PATH)
        .args(files)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "check.py failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let verdicts: BTreeMap<_, _> = text
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            let reason = |k: &str| v[k].as_str().map(str::to_string);
            (
                PathBuf::from(v["file"].as_str().unwrap()),
                (reason("xmlschema"), reason("lxml")),
            )
        })
        .collect();
    assert_eq!(verdicts.len(), files.len(), "one verdict per file");
    Some(verdicts)
}
