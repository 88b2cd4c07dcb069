//! Nothing a user owns is lost or half-written, through the binary: an output that is an input
//! is refused, every output is checked before the work, a command's outputs appear together or
//! not at all (also when interrupted), and `fit` and `report` say what they wrote.

mod common;

use common::{root, stderr, test_dir, tool};
use std::path::{Path, PathBuf};

const MODEL: &str = "models/shoulder_girdle.xml";
const TARGETS: &str = "models/targets/garner_shim_male.csv";

/// A directory with copies of the default model and targets: (dir, model, targets).
fn workspace(name: &str) -> (PathBuf, PathBuf, PathBuf) {
    let dir = test_dir(name);
    let model = dir.join("m.xml");
    let targets = dir.join("t.csv");
    std::fs::copy(root(MODEL), &model).unwrap();
    std::fs::copy(root(TARGETS), &targets).unwrap();
    (dir, model, targets)
}

/// Every file and folder name in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn an_output_that_is_an_input_is_refused_and_nothing_changes() {
    let (dir, model, targets) = workspace("output-is-input");
    let osim = dir.join("b.osim");
    std::fs::copy(root("models/sources/das4_v4.osim"), &osim).unwrap();
    let link = dir.join("link.xml");
    std::os::unix::fs::symlink(&model, &link).unwrap();
    let before: Vec<Vec<u8>> = [&model, &targets, &osim]
        .iter()
        .map(|p| std::fs::read(p).unwrap())
        .collect();
    let cases: Vec<Vec<&str>> = vec![
        vec![
            "simulate",
            s(&model),
            s(&targets),
            "--format",
            "csv",
            "-o",
            s(&targets),
        ],
        vec!["import", s(&osim), "-o", s(&osim)],
        vec!["export", s(&model), "--to", "osim", "-o", s(&model)],
        vec!["fit", s(&model), s(&targets), "-o", s(&model)],
        vec!["fit", s(&model), s(&targets), "-o", s(&link)],
        vec!["inspect", s(&model), "-o", s(&link)],
        vec!["report", s(&model), s(&targets), "-o", s(&dir)],
    ];
    for args in &cases {
        let out = tool(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(
            stderr(&out).contains("is the input"),
            "{args:?}: {}",
            stderr(&out)
        );
        assert!(out.stdout.is_empty(), "{args:?}");
    }
    let after: Vec<Vec<u8>> = [&model, &targets, &osim]
        .iter()
        .map(|p| std::fs::read(p).unwrap())
        .collect();
    assert!(before == after, "an input changed");
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(listing(&dir), ["b.osim", "link.xml", "m.xml", "t.csv"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `fit --in-place` is the one way to replace the model; through a link it writes the file
/// the link names, and the link stays a link.
#[test]
fn fit_in_place_writes_through_a_link() {
    let (dir, model, targets) = workspace("in-place");
    let link = dir.join("link.xml");
    std::os::unix::fs::symlink(&model, &link).unwrap();
    let before = std::fs::read_to_string(&model).unwrap();
    let out = tool(&[
        "fit",
        s(&link),
        s(&targets),
        "--in-place",
        "--restarts",
        "0",
        "--max-iterations",
        "2",
        "--allow-unconverged",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    let after = std::fs::read_to_string(&model).unwrap();
    assert_ne!(before, after, "the linked model holds the fitted values");
    assert!(stderr(&out).contains(&format!(
        "wrote {}",
        model.canonicalize().unwrap().display()
    )));
    assert_eq!(listing(&dir), ["link.xml", "m.xml", "t.csv"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Every output location is checked before the work: a missing folder, a report folder that
/// cannot be made. Nothing is written, no result is printed.
#[test]
fn outputs_are_checked_before_the_work() {
    let (dir, model, targets) = workspace("checked-first");
    let out = tool(&[
        "fit",
        s(&model),
        s(&targets),
        "-o",
        s(&dir.join("no_such_dir/out.xml")),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("the folder it goes in does not exist"),
        "{}",
        stderr(&out)
    );
    assert!(out.stdout.is_empty());
    // A report folder under a file cannot be made: the model is not written either.
    let ok = dir.join("ok.xml");
    let report = dir.join("t.csv/report");
    let out = tool(&[
        "fit",
        s(&model),
        s(&targets),
        "--report",
        s(&report),
        "-o",
        s(&ok),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(out.stdout.is_empty());
    assert!(!ok.exists());
    let out = tool(&[
        "simulate",
        s(&model),
        s(&targets),
        "-o",
        s(&dir.join("none/x.csv")),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(listing(&dir), ["m.xml", "t.csv"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `report` says what it wrote, and a second report replaces the first whole.
#[test]
fn report_says_what_it_wrote() {
    let (dir, model, targets) = workspace("report-paths");
    let report = dir.join("r");
    for _ in 0..2 {
        let out = tool(&["report", s(&model), s(&targets), "-o", s(&report)]);
        assert!(out.status.success(), "{}", stderr(&out));
        assert_eq!(
            stderr(&out),
            format!("wrote {}\n", report.canonicalize().unwrap().display())
        );
    }
    assert!(report.join("index.html").exists());
    assert_eq!(listing(&dir), ["m.xml", "r", "t.csv"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// SIGINT at many points of a fit with a report: after each, the fitted model and the report
/// folder are both there and complete, or neither is, and no temporary file is left.
#[test]
fn an_interrupted_fit_leaves_its_outputs_complete_or_absent() {
    let (dir, model, targets) = workspace("interrupted");
    let out_model = dir.join("out.xml");
    let report = dir.join("rr");
    let args = [
        s(&model),
        s(&targets),
        "--restarts",
        "0",
        "--max-iterations",
        "3",
        "--allow-unconverged",
        "-o",
        s(&out_model),
        "--report",
        s(&report),
    ];
    // The complete outputs, for comparison; its duration spreads the interruptions over the
    // whole run (and past its end).
    let started = std::time::Instant::now();
    let full = tool(&[&["fit"][..], &args[..]].concat());
    let duration = started.elapsed().as_secs_f64();
    assert!(full.status.success(), "{}", stderr(&full));
    let expected_model = std::fs::read(&out_model).unwrap();
    let expected_report = listing(&report);
    assert!(expected_report.contains(&"index.html".to_string()));
    let (mut complete, mut absent) = (0, 0);
    let steps = 16;
    for k in 0..steps {
        std::fs::remove_file(&out_model).unwrap_or(());
        std::fs::remove_dir_all(&report).unwrap_or(());
        // Spread over the run, the last long after its end.
        let share = if k + 1 == steps {
            10.0
        } else {
            0.02 + 1.1 * k as f64 / steps as f64
        };
        let delay = format!("{:.3}", duration * share);
        let status = std::process::Command::new("timeout")
            .args(["-s", "INT", &delay])
            .arg(env!("CARGO_BIN_EXE_model-tool"))
            .arg("fit")
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap()
            .status;
        let names = listing(&dir);
        assert!(
            !names
                .iter()
                .any(|n| n.contains(".tmp-") || n.contains(".old-")),
            "after {delay} s: {names:?}"
        );
        match (out_model.exists(), report.exists()) {
            (true, true) => {
                assert_eq!(
                    std::fs::read(&out_model).unwrap(),
                    expected_model,
                    "after {delay} s"
                );
                assert_eq!(listing(&report), expected_report, "after {delay} s");
                complete += 1;
            }
            (false, false) => {
                assert_ne!(status.code(), Some(0), "after {delay} s");
                absent += 1;
            }
            other => panic!("after {delay} s (status {status:?}): model, report = {other:?}"),
        }
    }
    println!("interrupted fits: {absent} left nothing, {complete} complete");
    assert!(
        absent > 0 && complete > 0,
        "{absent} absent, {complete} complete"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
