//! The example cohort (models/cohort/jobs.csv, eight subjects' target sets) fitted by both
//! exercise methods with the default options, through `fit-batch`: the side-by-side figures of
//! docs/reproduction.md, every subject fitted.

mod common;

use common::{root, stderr, tool_command};

/// `fit-batch` of the cohort by `method` (2 threads); its summary without the wall times and
/// the inputs' hashes, which say nothing about the fit.
fn summary(method: &str) -> String {
    let out = common::test_dir(&format!("cohort-{method}"));
    let o = tool_command()
        .args(["fit-batch"])
        .arg(root("models/cohort/jobs.csv"))
        .arg("-o")
        .arg(&out)
        .args(["--threads", "2", "--method", method])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| {
            !matches!(
                header[i],
                "seconds" | "model_sha256" | "targets_sha256" | "error"
            )
        })
        .collect();
    text.lines()
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            keep.iter().map(|&i| cells[i]).collect::<Vec<_>>().join(",") + "\n"
        })
        .collect()
}

#[test]
fn the_cohort_by_both_methods() {
    let text = format!(
        "thesis method\n{}\nstatic method\n{}",
        summary("thesis"),
        summary("static")
    );
    for line in text.lines().filter(|l| l.starts_with("s0")) {
        assert!(line.contains(",fitted,"), "{line}");
    }
    common::with_snapshots("", || insta::assert_snapshot!("cohort_both_methods", text));
}
