//! `model-tool fit` on the default model: the write-back changes only the fitted numbers, the
//! written model validates and reproduces the reported forces, the same command gives the same
//! bytes, and bad requests write nothing.

mod common;

use common::{root, tool};
use std::path::PathBuf;
use std::sync::OnceLock;

/// A fresh directory holding a copy of the default model.
fn test_dir(name: &str) -> PathBuf {
    let dir = common::test_dir(&format!("fit-{name}"));
    std::fs::copy(root("models/shoulder_girdle.xml"), dir.join("girdle.xml")).unwrap();
    dir
}

const TARGETS: &str = "models/targets/garner_shim_male.csv";

/// One all-12 fit with JSON output: (stdout, the written model's text, its path).
fn fitted() -> &'static (String, String, PathBuf) {
    static F: OnceLock<(String, String, PathBuf)> = OnceLock::new();
    F.get_or_init(|| {
        let dir = test_dir("main");
        let model = dir.join("girdle.xml");
        let out = tool(&["fit", model.to_str().unwrap(), TARGETS, "--format", "json"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let written = dir.join("girdle.fitted.xml");
        let text = std::fs::read_to_string(&written).unwrap();
        (String::from_utf8(out.stdout).unwrap(), text, written)
    })
}

#[test]
fn the_written_model_differs_only_in_the_fitted_numbers_and_validates() {
    let (json, text, written) = fitted();
    // A parameter that ends where it started (e.g. on the bound it started at) keeps its line.
    let fit: serde_json::Value = serde_json::from_str(json).unwrap();
    let moved = fit["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|p| ["optimal_fiber_length_m", "tendon_slack_length_m"].map(|k| &p[k]))
        .filter(|v| v["initial"].as_f64() != v["fitted"].as_f64())
        .count();
    assert!(
        moved > 30,
        "the fit moved only {moved} of the 38 parameters"
    );
    let input = std::fs::read_to_string(root("models/shoulder_girdle.xml")).unwrap();
    let changed = common::changed_elements(&input, text);
    assert_eq!(changed.len(), moved, "one line per Lom and Lst that moved");
    for (x, _) in &changed {
        assert!(
            x.contains("<optimal_fiber_length") || x.contains("<tendon_slack_length"),
            "{x}"
        );
    }
    let out = tool(&["validate", written.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
}

#[test]
fn simulate_on_the_written_model_reproduces_the_reported_forces() {
    let (json, _, written) = fitted();
    let fit: serde_json::Value = serde_json::from_str(json).unwrap();
    let out = tool(&[
        "simulate",
        written.to_str().unwrap(),
        TARGETS,
        "--format",
        "json",
    ]);
    assert!(out.status.success());
    let sim: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let exercises = fit["exercises"].as_array().unwrap();
    assert_eq!(exercises.len(), 12);
    for (a, b) in exercises.iter().zip(sim["exercises"].as_array().unwrap()) {
        let (fa, fb) = (
            a["force_n"].as_f64().unwrap(),
            b["force_n"].as_f64().unwrap(),
        );
        assert!(
            (fa - fb).abs() <= 1e-6 * fa.abs(),
            "{}: {fa} vs {fb}",
            a["name"]
        );
    }
    // The fit's own fields.
    assert!(
        fit["initial_total_abs_error_pct"].as_f64().unwrap()
            > fit["total_abs_error_pct"].as_f64().unwrap()
    );
    assert!(fit["converged"].as_bool().unwrap());
    let params = fit["parameters"].as_array().unwrap();
    assert_eq!(params.len(), 19);
    for p in params {
        let lom = &p["optimal_fiber_length_m"];
        let x = lom["fitted"].as_f64().unwrap();
        assert!(x >= lom["min"].as_f64().unwrap() && x <= lom["max"].as_f64().unwrap());
    }
}

#[test]
fn the_same_fit_twice_gives_the_same_bytes() {
    let (json, text, _) = fitted();
    let dir = test_dir("again");
    let model = dir.join("girdle.xml");
    let out = tool(&["fit", model.to_str().unwrap(), TARGETS, "--format", "json"]);
    assert!(out.status.success());
    let again = std::fs::read_to_string(dir.join("girdle.fitted.xml")).unwrap();
    assert!(again == *text, "the written models differ");
    // The reports differ only in the provenance's paths (its command line names the model's
    // copy): the same inputs by their hashes, and everything else the same.
    let again = String::from_utf8(out.stdout).unwrap();
    let without = |text: &str| {
        let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
        v.as_object_mut().unwrap().remove("provenance");
        serde_json::to_string(&v).unwrap()
    };
    assert!(without(&again) == without(json), "the reports differ");
    let hashes = |text: &str| {
        let v: serde_json::Value = serde_json::from_str(text).unwrap();
        v["provenance"]["inputs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|i| i["sha256"].clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(hashes(&again), hashes(json));
}

#[test]
fn bad_requests_write_nothing() {
    let dir = test_dir("bad");
    let model = dir.join("girdle.xml");
    let m = model.to_str().unwrap();
    let out = tool(&["fit", m, TARGETS, "--exercises", "elev_*,prot_*"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("'prot_*' matches no exercise"), "{err}");
    let out = tool(&["fit", m, TARGETS, "--in-place", "-o", "x.xml"]);
    assert_eq!(out.status.code(), Some(2));
    // A target for a protocol the model lacks.
    let bad = dir.join("targets.csv");
    std::fs::write(
        &bad,
        "exercise,protocol,force_n,elevation_rad,protraction_rad\nabd,abduction,500,0,0\n",
    )
    .unwrap();
    let out = tool(&["fit", m, bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("abduction"));
    // Reference lengths for a muscle the model lacks, and an unreadable number.
    let lengths = dir.join("lengths.csv");
    std::fs::write(
        &lengths,
        "muscle,exercise,musculotendon_length_m\nrhomboid,elev_lo,0.12\nrmn,elev_lo,long\n",
    )
    .unwrap();
    let out = tool(&["fit", m, TARGETS, "--rescale", lengths.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    let at = lengths.display();
    assert!(
        err.contains(&format!(
            "{at}:2:1: error: the model has no muscle 'rhomboid'"
        )),
        "{err}"
    );
    assert!(err.contains(&format!("{at}:3:13: error:")), "{err}");
    std::fs::remove_file(&lengths).unwrap();
    let listed: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(listed.len(), 2, "{listed:?}");
    assert_eq!(
        std::fs::read(&model).unwrap(),
        std::fs::read(root("models/shoulder_girdle.xml")).unwrap()
    );
}

/// `fit` of a copy of the default model with `options`, JSON on stdout and a report
/// directory; it must succeed. (The test directory, the report directory, the output.)
fn fit_with_report(name: &str, options: &[&str]) -> (PathBuf, PathBuf, std::process::Output) {
    let dir = test_dir(name);
    let model = dir.join("girdle.xml");
    let report = dir.join("report");
    let mut args = vec!["fit", model.to_str().unwrap(), TARGETS];
    args.extend_from_slice(options);
    args.extend_from_slice(&["--format", "json", "--report", report.to_str().unwrap()]);
    let out = tool(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (dir, report, out)
}

#[test]
fn params_restarts_and_report_do_what_they_say() {
    let (dir, report, out) = fit_with_report("params", &["--params", "lom", "--restarts", "0"]);
    // No progress bar when stderr is not a terminal: only the paths written.
    let resolved = |p: PathBuf| p.canonicalize().unwrap().display().to_string();
    assert_eq!(
        String::from_utf8_lossy(&out.stderr),
        format!(
            "wrote {}\nwrote {}\n",
            resolved(dir.join("girdle.fitted.xml")),
            resolved(report.clone())
        )
    );
    let fit: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // No restarts: one run, then polish runs only while the last stopped on its iteration
    // limit.
    let runs = fit["runs"].as_array().unwrap();
    let (last, before) = runs.split_last().unwrap();
    assert!(
        before.iter().all(|r| r["converged"] == false) && last["converged"] == fit["converged"],
        "{runs:?}"
    );
    for p in fit["parameters"].as_array().unwrap() {
        let lst = &p["tendon_slack_length_m"];
        assert_eq!(lst["fitted_parameter"], false);
        assert_eq!(lst["fitted"], lst["initial"]);
        assert_eq!(p["optimal_fiber_length_m"]["fitted_parameter"], true);
    }
    // Only Lom lines change.
    let input = std::fs::read_to_string(root("models/shoulder_girdle.xml")).unwrap();
    let text = std::fs::read_to_string(dir.join("girdle.fitted.xml")).unwrap();
    let changed: Vec<&str> = common::changed_elements(&input, &text)
        .into_iter()
        .map(|(a, _)| a)
        .collect();
    assert!(!changed.is_empty());
    assert!(
        changed.iter().all(|l| l.contains("<optimal_fiber_length")),
        "{changed:?}"
    );
    // The report directory: the same JSON as stdout, the tables, and the fitted model's
    // exercises and postures.
    assert_eq!(std::fs::read(report.join("fit.json")).unwrap(), out.stdout);
    let tables = std::fs::read_to_string(report.join("fit.txt")).unwrap();
    assert!(tables.contains("Table 9:") && tables.contains("Table 10:"));
    // The HTML report of the run, both scenarios.
    let index = std::fs::read_to_string(report.join("index.html")).unwrap();
    for figure in [
        "forces.svg",
        "initial_fibre.svg",
        "fitted_fibre.svg",
        "fitted_elev_lo_anterior.svg",
    ] {
        assert!(index.contains(&format!("src=\"{figure}\"")), "{figure}");
        assert!(report.join(figure).exists(), "{figure}");
    }
    for csv in ["exercises.csv", "poses.csv"] {
        let text = std::fs::read_to_string(report.join(csv)).unwrap();
        assert!(text.lines().count() >= 13, "{csv}: {text}");
    }
}

#[test]
fn the_rescaled_start_is_reported_beside_the_model_values() {
    let lengths = root("models/reference/white_thesis_musculotendon_lengths.csv");
    let (dir, report, out) = fit_with_report(
        "rescaled",
        &[
            "--rescale",
            lengths.to_str().unwrap(),
            "--restarts",
            "0",
            "--allow-unconverged",
        ],
    );
    let fit: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let start = &fit["start"];
    assert_eq!(start["kind"], "rescaled");
    let muscles = start["muscles"].as_array().unwrap();
    assert_eq!(muscles.len(), 19);
    for (m, p) in muscles.iter().zip(fit["parameters"].as_array().unwrap()) {
        // Lom and Lst scaled alike (neither at a bound at the start), the volume kept.
        let ratio = m["ratio"].as_f64().unwrap();
        let lom = p["optimal_fiber_length_m"]["initial"].as_f64().unwrap();
        let fom = p["max_isometric_force_n"]["initial"].as_f64().unwrap();
        let start_lom = m["optimal_fiber_length_m"].as_f64().unwrap();
        assert!((start_lom / lom - ratio).abs() <= 1e-12, "{m}");
        let start_fom = m["max_isometric_force_n"].as_f64().unwrap();
        assert!(
            (start_fom * start_lom / (fom * lom) - 1.0).abs() <= 1e-12,
            "{m}"
        );
    }
    let total = start["total_abs_error_pct"].as_f64().unwrap();
    let sum: f64 = start["exercises"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["error_pct"].as_f64().unwrap().abs())
        .sum();
    assert!((total - sum).abs() <= 1e-9 * total);
    assert!(total < fit["initial_total_abs_error_pct"].as_f64().unwrap());
    // The model is written with the fitted values only (the start is not written); the report
    // has all three scenarios.
    let input = std::fs::read_to_string(root("models/shoulder_girdle.xml")).unwrap();
    let text = std::fs::read_to_string(dir.join("girdle.fitted.xml")).unwrap();
    for (a, b) in common::changed_elements(&input, &text) {
        assert!(
            b.contains("<optimal_fiber_length") || b.contains("<tendon_slack_length"),
            "{a}\n{b}"
        );
    }
    let index = std::fs::read_to_string(report.join("index.html")).unwrap();
    for figure in [
        "initial_fibre.svg",
        "rescaled_start_fibre.svg",
        "fitted_fibre.svg",
    ] {
        assert!(index.contains(&format!("src=\"{figure}\"")), "{figure}");
        assert!(report.join(figure).exists(), "{figure}");
    }
    let tables = std::fs::read_to_string(report.join("fit.txt")).unwrap();
    assert!(tables.contains("Rescaled start:") && tables.contains("rescaled start"));
}

#[test]
fn an_unconverged_fit_prints_its_best_point_and_writes_nothing_unless_allowed() {
    let dir = test_dir("unconverged");
    let model = dir.join("girdle.xml");
    let m = model.to_str().unwrap();
    let args = [
        "fit",
        m,
        TARGETS,
        "--restarts",
        "0",
        "--max-iterations",
        "2",
    ];
    let out = tool(&args);
    assert_eq!(
        out.status.code(),
        Some(3),
        "the unconverged fit's own exit code"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    // Each phase's iterations, in words, and what to try.
    for expected in [
        "error: the fit did not converge: the first run took 2 iterations, 0 restarts 0, the polish ",
        "(its budget is 80)",
        "no model is written",
        "--max-iterations (each run's limit, now 2; the polish gets 40×)",
        "--restarts (now 0)",
        "--allow-unconverged writes the best point",
    ] {
        assert!(err.contains(expected), "{expected}\n{err}");
    }
    // The best point's tables on stdout.
    let tables = String::from_utf8_lossy(&out.stdout);
    assert!(tables.contains("best run NOT converged"), "{tables}");
    assert!(tables.contains("Table 5:"), "{tables}");
    assert!(!dir.join("girdle.fitted.xml").exists());
    let out = tool(&[&args[..], &["--format", "json"]].concat());
    assert_eq!(out.status.code(), Some(3));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["converged"], serde_json::json!(false));
    assert!(!dir.join("girdle.fitted.xml").exists());
    let out = tool(&[&args[..], &["--allow-unconverged"]].concat());
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("warning: the fit did not converge"));
    assert!(dir.join("girdle.fitted.xml").exists());
}

#[test]
fn a_target_posture_the_model_cannot_reach_is_an_error_at_its_row() {
    let dir = test_dir("unreachable");
    let model = dir.join("girdle.xml");
    let bad = dir.join("targets.csv");
    std::fs::write(
        &bad,
        "exercise,protocol,force_n,elevation_rad,protraction_rad\nelev_lo,elevation,1331.5,0.05,0\nelev_up,elevation,1331.5,1.2,0\n",
    )
    .unwrap();
    let out = tool(&["fit", model.to_str().unwrap(), bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    // The targets file's row, the exercise, the target angles, and what the model does reach.
    for expected in [
        &format!("{}:3:1: error: exercise 'elev_up'", bad.display())[..],
        "no posture meets the targets (elevation 1.2 rad, protraction 0 rad)",
        "With this protocol the shoulder girdle reaches, toward the targets from rest, at most elevation 0.4",
        "° elevated) with protraction 0.000 rad",
        "needs wider coordinate ranges in the model or a target nearer rest",
    ] {
        assert!(err.contains(expected), "{expected}\n{err}");
    }
    assert!(!dir.join("girdle.fitted.xml").exists());
}
