//! A batch of fits (docs/cohorts.md): each job's record (`job.json` in its folder, written last,
//! so a folder with one is complete) and the batch's `summary.csv`, one row per job in the jobs
//! table's order, rebuilt from the records alone.

use serde::{Deserialize, Serialize};

/// An input file of a job, as the fit read it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Input {
    pub path: String,
    pub sha256: String,
}

/// How a job ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The fit converged; `fitted.xml` and `fit.json` are in the job's folder.
    Fitted,
    /// The fit did not converge: `fit.json` holds its best point, and `fitted.xml` is written
    /// only when the batch passes `--allow-unconverged`.
    Unconverged,
    /// The fit stopped with an error (in `error`); the folder holds only the record.
    Failed,
}

/// A job's record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JobRecord {
    pub subject: String,
    /// The job's row in the jobs table, from 0.
    pub order: usize,
    pub status: Status,
    /// The fit's arguments after `model-tool fit` (its command line as recorded in `fit.json`).
    pub arguments: Vec<String>,
    pub model: Input,
    pub targets: Input,
    pub initial_total_abs_error_pct: Option<f64>,
    pub total_abs_error_pct: Option<f64>,
    pub converged: Option<bool>,
    /// Fitted parameters that ended on a bound.
    pub on_bound: Option<usize>,
    pub iterations: Option<usize>,
    /// The fit's starts, the parameters they leave undetermined (with at least two near the
    /// best) and the combinations the forces determine at the optimum.
    #[serde(default)]
    pub starts: Option<usize>,
    #[serde(default)]
    pub not_determined: Option<usize>,
    #[serde(default)]
    pub determined_combinations: Option<usize>,
    /// Wall time of the fit, s (a measurement: the one part of a batch's outputs that differs
    /// from run to run).
    pub seconds: f64,
    /// The fit's error messages, for a failed job.
    pub error: Option<String>,
}

/// The figures of a fit's JSON (`fit --format json`) that the summary shows.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Figures {
    pub initial_total_abs_error_pct: Option<f64>,
    pub total_abs_error_pct: Option<f64>,
    pub converged: Option<bool>,
    /// Fitted parameters that ended on a bound.
    pub on_bound: Option<usize>,
    pub iterations: Option<usize>,
    pub starts: Option<usize>,
    /// Parameters the starts near the best disagree on (None with fewer than two near it).
    pub not_determined: Option<usize>,
    pub determined_combinations: Option<usize>,
}

pub fn figures(fit_json: &serde_json::Value) -> Figures {
    let number = |k: &str| fit_json.get(k).and_then(|v| v.as_f64());
    let on_bound = fit_json
        .get("parameters")
        .and_then(|p| p.as_array())
        .map(|muscles| {
            muscles
                .iter()
                .flat_map(|m| {
                    ["optimal_fiber_length_m", "tendon_slack_length_m"]
                        .into_iter()
                        .filter_map(move |k| m.get(k))
                })
                .filter(|v| v.get("fitted_parameter").and_then(|f| f.as_bool()) == Some(true))
                .filter(|v| {
                    let g = |k: &str| v.get(k).and_then(|x| x.as_f64());
                    matches!((g("fitted"), g("min"), g("max")),
                        (Some(x), Some(lo), Some(hi)) if x <= lo || x >= hi)
                })
                .count()
        });
    let count = |v: Option<&serde_json::Value>| v.and_then(|v| v.as_u64()).map(|v| v as usize);
    let near_best = fit_json
        .pointer("/starts/near_best")
        .and_then(|v| v.as_array())
        .map_or(0, Vec::len);
    let not_determined = fit_json
        .get("parameter_spread")
        .and_then(|p| p.as_array())
        .filter(|_| near_best > 1)
        .map(|p| {
            p.iter()
                .filter(|x| x.get("determined").and_then(|d| d.as_bool()) == Some(false))
                .count()
        });
    Figures {
        starts: count(fit_json.pointer("/starts/count")),
        not_determined,
        determined_combinations: count(
            fit_json.pointer("/identifiability/determined_combinations"),
        ),
        initial_total_abs_error_pct: number("initial_total_abs_error_pct"),
        total_abs_error_pct: number("total_abs_error_pct"),
        converged: fit_json.get("converged").and_then(|v| v.as_bool()),
        on_bound,
        iterations: fit_json
            .get("iterations")
            .and_then(|v| v.as_u64())
            .map(|v| v as usize),
    }
}

/// The summary table of `records` (any order; written in the jobs table's).
pub fn summary_csv(records: &[JobRecord]) -> String {
    let mut sorted: Vec<&JobRecord> = records.iter().collect();
    sorted.sort_by_key(|r| r.order);
    let mut w = csv::Writer::from_writer(Vec::new());
    let _ = w.write_record([
        "subject",
        "status",
        "initial_total_abs_error_pct",
        "total_abs_error_pct",
        "converged",
        "parameters_on_bound",
        "iterations",
        "starts",
        "parameters_not_determined",
        "determined_combinations",
        "seconds",
        "model_sha256",
        "targets_sha256",
        "error",
    ]);
    let opt = |v: Option<String>| v.unwrap_or_default();
    for r in sorted {
        let status = match r.status {
            Status::Fitted => "fitted",
            Status::Unconverged => "unconverged",
            Status::Failed => "failed",
        };
        let _ = w.write_record([
            r.subject.clone(),
            status.to_string(),
            opt(r.initial_total_abs_error_pct.map(|v| format!("{v:.4}"))),
            opt(r.total_abs_error_pct.map(|v| format!("{v:.4}"))),
            opt(r.converged.map(|v| v.to_string())),
            opt(r.on_bound.map(|v| v.to_string())),
            opt(r.iterations.map(|v| v.to_string())),
            opt(r.starts.map(|v| v.to_string())),
            opt(r.not_determined.map(|v| v.to_string())),
            opt(r.determined_combinations.map(|v| v.to_string())),
            format!("{:.2}", r.seconds),
            r.model.sha256.clone(),
            r.targets.sha256.clone(),
            opt(r.error.clone()),
        ]);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_figures_count_fitted_parameters_on_their_bounds() {
        let json = serde_json::json!({
            "initial_total_abs_error_pct": 598.5, "total_abs_error_pct": 36.6, "converged": true,
            "iterations": 40,
            "starts": {"count": 3, "near_best": [0, 2]},
            "parameter_spread": [{"determined": true}, {"determined": false}, {"determined": false}],
            "identifiability": {"determined_combinations": 2},
            "parameters": [
                {"optimal_fiber_length_m": {"fitted": 0.1, "min": 0.1, "max": 0.3, "fitted_parameter": true},
                 "tendon_slack_length_m": {"fitted": 0.2, "min": 0.0001, "max": 0.25, "fitted_parameter": true}},
                {"optimal_fiber_length_m": {"fitted": 0.3, "min": 0.1, "max": 0.3, "fitted_parameter": false},
                 "tendon_slack_length_m": {"fitted": 0.25, "min": 0.0001, "max": 0.25, "fitted_parameter": true}}
            ]
        });
        assert_eq!(
            figures(&json),
            Figures {
                initial_total_abs_error_pct: Some(598.5),
                total_abs_error_pct: Some(36.6),
                converged: Some(true),
                on_bound: Some(2),
                iterations: Some(40),
                starts: Some(3),
                not_determined: Some(2),
                determined_combinations: Some(2),
            }
        );
    }

    #[test]
    fn the_summary_is_in_table_order_whatever_the_records_order() {
        let record = |subject: &str, order: usize| JobRecord {
            subject: subject.into(),
            order,
            status: if order == 1 {
                Status::Failed
            } else {
                Status::Fitted
            },
            arguments: vec![],
            model: Input {
                path: "m.xml".into(),
                sha256: "aa".into(),
            },
            targets: Input {
                path: "t.csv".into(),
                sha256: "bb".into(),
            },
            initial_total_abs_error_pct: Some(1.0),
            total_abs_error_pct: Some(0.5),
            converged: Some(true),
            on_bound: Some(0),
            iterations: Some(3),
            starts: Some(1),
            not_determined: None,
            determined_combinations: Some(30),
            seconds: 1.234,
            error: (order == 1).then(|| "t.csv:3:1: error: bad, really".into()),
        };
        let csv = summary_csv(&[record("b", 1), record("a", 0)]);
        let lines: Vec<&str> = csv.lines().collect();
        assert!(lines[1].starts_with("a,fitted,1.0000,0.5000,true,0,3,1,,30,1.23,aa,bb,"));
        assert!(lines[2].starts_with("b,failed,"));
        assert!(lines[2].ends_with("\"t.csv:3:1: error: bad, really\""));
    }
}
