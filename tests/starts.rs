//! `fit --starts N` on the default model: the first start is the single-start fit, the kept one
//! is the lowest cost, the outputs do not depend on the thread count, and the spreads, flags and
//! singular values reported agree with an independent reading of the reported values. (The
//! known-answer cases, a product of two parameters, are unit tests in src/fit.)

mod common;

use common::{root, tool_command};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const TARGETS: &str = "models/targets/garner_shim_male.csv";

/// Runs `fit` on the default model in `dir` (as its working folder, so that the recorded
/// command is the same in every folder) with `threads` worker threads; (its JSON, the written
/// model).
fn fit_in(dir: &Path, threads: usize, options: &[&str]) -> (Vec<u8>, Vec<u8>) {
    let model = root("models/shoulder_girdle.xml");
    let targets = root(TARGETS);
    let mut command = tool_command();
    command
        .current_dir(dir)
        .env("RAYON_NUM_THREADS", threads.to_string())
        .args(["fit", model.to_str().unwrap(), targets.to_str().unwrap()])
        .args(["--format", "json", "-o", "fitted.xml"])
        .args(options);
    let out = command.output().unwrap();
    assert!(out.status.success(), "{}", common::stderr(&out));
    (out.stdout, std::fs::read(dir.join("fitted.xml")).unwrap())
}

fn dir(name: &str) -> PathBuf {
    common::test_dir(&format!("starts-{name}"))
}

/// The 4-start fit on 2 threads: (JSON, model).
fn four_starts() -> &'static (Value, Vec<u8>) {
    static F: OnceLock<(Value, Vec<u8>)> = OnceLock::new();
    F.get_or_init(|| {
        let (json, model) = fit_in(&dir("four"), 2, &["--starts", "4"]);
        (serde_json::from_slice(&json).unwrap(), model)
    })
}

#[test]
fn the_thread_count_does_not_change_a_multi_start_fit() {
    let (json, model) = fit_in(&dir("one-thread"), 1, &["--starts", "4"]);
    let (json2, model2) = fit_in(&dir("two-threads"), 2, &["--starts", "4"]);
    assert!(json == json2, "the JSON differs between 1 and 2 threads");
    assert!(model == model2, "the model differs between 1 and 2 threads");
}

#[test]
fn the_first_start_is_the_single_start_fit_and_the_best_is_kept() {
    let (one, _) = fit_in(&dir("single"), 2, &[]);
    let one: Value = serde_json::from_slice(&one).unwrap();
    let (four, model) = four_starts();
    let runs = four["starts"]["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    // Start 0 is the search a single-start fit runs, to the bit.
    assert_eq!(runs[0]["cost"], one["cost"]);
    assert_eq!(runs[0]["iterations"], one["iterations"]);
    assert_eq!(one["starts"]["count"], 1);
    // The kept start has the lowest cost (the first on a tie), and it is what was written.
    let costs: Vec<f64> = runs.iter().map(|r| r["cost"].as_f64().unwrap()).collect();
    let kept = four["starts"]["kept"].as_u64().unwrap() as usize;
    assert!(costs.iter().all(|&c| c >= costs[kept]), "{costs:?}");
    assert!(costs[..kept].iter().all(|&c| c > costs[kept]), "{costs:?}");
    assert_eq!(four["cost"], runs[kept]["cost"]);
    let text = String::from_utf8(model.clone()).unwrap();
    let written = common::model(&text);
    for p in four["parameter_spread"].as_array().unwrap() {
        let m = written
            .muscles
            .iter()
            .find(|m| m.name == p["muscle"].as_str().unwrap())
            .unwrap();
        let value = match p["parameter"].as_str().unwrap() {
            "Lom" => m.optimal_fiber_length.value,
            _ => m.tendon_slack_length.value,
        };
        assert_eq!(value, p["values"][kept].as_f64().unwrap(), "{p}");
    }
}

#[test]
fn the_spreads_and_flags_follow_from_the_starts_values() {
    let (four, _) = four_starts();
    let runs = four["starts"]["runs"].as_array().unwrap();
    let costs: Vec<f64> = runs.iter().map(|r| r["cost"].as_f64().unwrap()).collect();
    let best = costs.iter().copied().fold(f64::INFINITY, f64::min);
    let near: Vec<usize> = (0..costs.len())
        .filter(|&k| costs[k] <= 1.01 * best + 1e-12)
        .collect();
    let reported: Vec<usize> = four["starts"]["near_best"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap() as usize)
        .collect();
    assert_eq!(reported, near);
    let spread = four["parameter_spread"].as_array().unwrap();
    assert_eq!(spread.len(), 38);
    for p in spread {
        let mut v: Vec<f64> = near
            .iter()
            .map(|&k| p["values"][k].as_f64().unwrap())
            .collect();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            (v[n / 2 - 1] + v[n / 2]) / 2.0
        };
        assert_eq!(p["min"].as_f64().unwrap(), v[0], "{p}");
        assert_eq!(p["max"].as_f64().unwrap(), v[n - 1], "{p}");
        assert_eq!(p["median"].as_f64().unwrap(), median, "{p}");
        let flagged = (v[n - 1] - v[0]) > 0.1 * median.abs();
        assert_eq!(p["determined"].as_bool().unwrap(), !flagged, "{p}");
    }
}

#[test]
fn the_singular_values_count_and_name_the_combinations() {
    let (four, _) = four_starts();
    let id = &four["identifiability"];
    let sv: Vec<f64> = id["singular_values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    // One per parameter off its bounds, in descending order.
    let kept = four["starts"]["kept"].as_u64().unwrap() as usize;
    let off_bound = four["parameter_spread"]
        .as_array()
        .unwrap()
        .iter()
        .zip(four["parameters"].as_array().unwrap().iter().flat_map(|m| {
            ["optimal_fiber_length_m", "tendon_slack_length_m"].map(|k| m[k].clone())
        }))
        .filter(|(p, bounds)| {
            let x = p["values"][kept].as_f64().unwrap();
            x > bounds["min"].as_f64().unwrap() && x < bounds["max"].as_f64().unwrap()
        })
        .count();
    assert_eq!(sv.len(), off_bound);
    assert_eq!(id["parameters_off_bound"], off_bound);
    assert!(sv.windows(2).all(|w| w[0] >= w[1]), "{sv:?}");
    let determined = sv.iter().filter(|&&s| s > 1e-3 * sv[0]).count();
    assert_eq!(id["determined_combinations"], determined);
    assert!(determined > 0 && determined <= off_bound);
    // The strongest are named from the largest singular value down, each by unit-vector
    // components (largest first).
    let strongest = id["strongest"].as_array().unwrap();
    assert_eq!(strongest.len(), determined.min(3));
    for (k, c) in strongest.iter().enumerate() {
        assert_eq!(c["singular_value"].as_f64().unwrap(), sv[k]);
        let w: Vec<f64> = c["components"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x["weight"].as_f64().unwrap())
            .collect();
        assert!(w[0] > 0.0 && w.iter().map(|x| x * x).sum::<f64>() <= 1.0 + 1e-12);
        assert!(w.windows(2).all(|p| p[0].abs() >= p[1].abs()), "{w:?}");
    }
    for c in id["undetermined"].as_array().unwrap() {
        assert!(c["singular_value"].as_f64().unwrap() <= 1e-3 * sv[0]);
    }
}

#[test]
fn the_report_plots_every_parameter_over_the_starts() {
    let d = dir("report");
    let report = d.join("report");
    let options = [
        "--starts",
        "3",
        "--restarts",
        "0",
        "--report",
        report.to_str().unwrap(),
    ];
    let (json, _) = fit_in(&d, 2, &options);
    let json: Value = serde_json::from_slice(&json).unwrap();
    let index = std::fs::read_to_string(report.join("index.html")).unwrap();
    assert!(index.contains("<h2>What the measurements determine</h2>"));
    assert!(index.contains("src=\"determination.svg\""));
    let svg = std::fs::read_to_string(report.join("determination.svg")).unwrap();
    // A dot per parameter and start (every start here reached a finite cost).
    let finite = json["starts"]["runs"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["cost"].is_f64())
        .count();
    assert_eq!(finite, 3);
    assert_eq!(svg.matches("</circle>").count(), 38 * 3);
    assert_eq!(svg.matches("(kept)").count(), 38);
    let tables = std::fs::read_to_string(report.join("fit.txt")).unwrap();
    assert!(tables.contains("What the measurements determine"));
    assert!(tables.contains("Singular values of the weighted residual Jacobian"));
}

#[test]
fn starts_below_one_are_refused() {
    let out = common::tool(&[
        "fit",
        root("models/shoulder_girdle.xml").to_str().unwrap(),
        root(TARGETS).to_str().unwrap(),
        "--starts",
        "0",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(common::stderr(&out).contains("--starts"));
}

/// The 4-start fit's figures docs/fit.md quotes: each start's cost and Σ|error|, the
/// parameters the near-best starts disagree on, and the combinations at the optimum.
#[test]
fn the_four_start_figures() {
    let (four, _) = four_starts();
    let mut text = String::new();
    for r in four["starts"]["runs"].as_array().unwrap() {
        text += &format!(
            "start {}: cost {:.6}, Σ|error| {:.1} %\n",
            r["start"],
            r["cost"].as_f64().unwrap(),
            r["total_abs_error_pct"].as_f64().unwrap()
        );
    }
    text += &format!(
        "kept {}, near the best {}\n",
        four["starts"]["kept"], four["starts"]["near_best"]
    );
    for p in four["parameter_spread"].as_array().unwrap() {
        if p["determined"] == false {
            text += &format!(
                "not determined: {}({}) {:.4}–{:.4} m, spread {:.0} % of the median\n",
                p["parameter"].as_str().unwrap(),
                p["muscle"].as_str().unwrap(),
                p["min"].as_f64().unwrap(),
                p["max"].as_f64().unwrap(),
                p["relative_spread"].as_f64().unwrap() * 100.0
            );
        }
    }
    let id = &four["identifiability"];
    text += &format!(
        "{} of {} combinations determined\n",
        id["determined_combinations"], id["parameters_off_bound"]
    );
    for kind in ["strongest", "undetermined"] {
        for c in id[kind].as_array().unwrap() {
            text += &format!(
                "{kind}: σ {:.3e} {}\n",
                c["singular_value"].as_f64().unwrap(),
                c["text"].as_str().unwrap()
            );
        }
    }
    common::with_snapshots("", || insta::assert_snapshot!("starts_default_four", text));
}
