//! What the command line says when something is wrong, through the binary: every failure names
//! the file, the place and what to do.

mod common;

use common::{root, test_dir, tool};

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// `validate` on an OpenSim file says what it is and how to convert it.
#[test]
fn validate_on_an_osim_file_names_import() {
    let out = tool(&["validate", "models/sources/das4_v4.osim"]);
    assert_eq!(out.status.code(), Some(1));
    let text = stdout(&out);
    assert!(text.contains("this is an OpenSim model file"), "{text}");
    assert!(text.contains("model-tool import"), "{text}");
}

/// A CSV as a spreadsheet program writes it: a byte-order mark is accepted in every table the
/// tool reads; a semicolon- or tab-separated file is one error that says so and how to fix it.
#[test]
fn spreadsheet_csv_files_are_read_or_explained() {
    let dir = test_dir("spreadsheet");
    let targets = std::fs::read_to_string(root("models/targets/garner_shim_male.csv")).unwrap();
    let bom = dir.join("bom.csv");
    std::fs::write(&bom, format!("\u{feff}{targets}")).unwrap();
    let plain = tool(&[
        "simulate",
        "models/shoulder_girdle.xml",
        "models/targets/garner_shim_male.csv",
        "--format",
        "csv",
    ]);
    let with_bom = tool(&[
        "simulate",
        "models/shoulder_girdle.xml",
        bom.to_str().unwrap(),
        "--format",
        "csv",
    ]);
    assert!(with_bom.status.success(), "{}", stderr(&with_bom));
    assert_eq!(with_bom.stdout, plain.stdout);
    // A pose file with a byte-order mark, through inspect.
    let poses = dir.join("poses.csv");
    std::fs::write(&poses, "\u{feff}pose,sc_elevation\nup,0.2\n").unwrap();
    let out = tool(&[
        "inspect",
        "models/shoulder_girdle.xml",
        "--poses",
        poses.to_str().unwrap(),
        "--format",
        "csv",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    for (name, separator, word) in [
        ("semicolon.csv", ";", "semicolon"),
        ("tab.csv", "\t", "tab"),
    ] {
        let file = dir.join(name);
        std::fs::write(&file, targets.replace(',', separator)).unwrap();
        let out = tool(&[
            "simulate",
            "models/shoulder_girdle.xml",
            file.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(1));
        let text = stderr(&out);
        let errors: Vec<&str> = text.lines().filter(|l| l.contains("error")).collect();
        assert_eq!(errors.len(), 1, "{text}");
        assert!(
            errors[0].contains(&format!("{}:1:1:", file.display())),
            "{text}"
        );
        assert!(
            errors[0].contains(&format!("separated by {word}s")),
            "{text}"
        );
        assert!(errors[0].contains("replace each"), "{text}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
