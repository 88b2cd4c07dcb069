//! A fit's results: the JSON (the simulate JSON of the fitted state plus the fit's own fields)
//! and the tables (the thesis's Tables 5–10 for the run, initial beside fitted, then the fitted
//! model's simulate tables).

use crate::fit::Fit;
use crate::fit::objective::variables;
use crate::fit::rescale::Rescaling;
use crate::model::Model;
use crate::model::MuscleParameter;
use crate::simulation::{Simulation, error_pct};
use std::fmt::Write;

/// Whether variable value `x` sits on one of its bounds.
fn at_bound(x: f64, min: f64, max: f64) -> bool {
    x <= min || x >= max
}

fn key(kind: MuscleParameter) -> &'static str {
    match kind {
        MuscleParameter::OptimalFiberLength => "optimal_fiber_length_m",
        MuscleParameter::TendonSlackLength => "tendon_slack_length_m",
    }
}

/// Whether `kind` of muscle `muscle` was fitted, and if so whether it ended on a bound.
fn fitted_at_bound<S>(f: &Fit<S>, muscle: usize, kind: MuscleParameter) -> Option<bool> {
    f.variables
        .iter()
        .zip(&f.outcome.x)
        .find(|(v, _)| v.muscle == muscle && v.kind == kind)
        .map(|(v, x)| at_bound(*x, v.min, v.max))
}

/// The fit's JSON: `simulate`'s JSON of the final state plus the initial error, the
/// runs, convergence, and every muscle's parameters (a parameter not fitted has
/// `"fitted_parameter": false` and its fitted value equal to its initial one).
pub fn to_json_value(initial_model: &Model, f: &Fit) -> serde_json::Value {
    let mut v = super::simulation::to_json_value(&f.model, &f.fitted);
    v["initial_total_abs_error_pct"] = serde_json::json!(f.initial.total_abs_error_pct());
    v["start"] = match &f.rescaling {
        None => serde_json::json!({ "kind": "model" }),
        Some(r) => serde_json::json!({
            "kind": "rescaled",
            "total_abs_error_pct": r.simulation.total_abs_error_pct(),
            "muscles": r.model.muscles.iter().zip(&r.ratios).map(|(m, ratio)| serde_json::json!({
                "muscle": m.name,
                "ratio": ratio.map(|x| x.ratio),
                "exercises": ratio.map_or(0, |x| x.exercises),
                "optimal_fiber_length_m": m.optimal_fiber_length.value,
                "tendon_slack_length_m": m.tendon_slack_length.value,
                "max_isometric_force_n": m.max_isometric_force(),
            })).collect::<Vec<_>>(),
            "exercises": r.simulation.exercises.iter().map(|e| serde_json::json!({
                "name": e.exercise, "force_n": e.force, "error_pct": error_pct(e),
            })).collect::<Vec<_>>(),
        }),
    };
    let names: Vec<&str> = f
        .fitted
        .exercises
        .iter()
        .map(|e| e.exercise.as_str())
        .collect();
    add_search(&mut v, initial_model, f, &names);
    v
}

/// The fields every fit's JSON has, whatever its method: the search (iterations, runs,
/// convergence, cost), the fitted exercises (of `exercises`, the simulated ones' names) and
/// every muscle's parameters (a parameter not fitted has `"fitted_parameter": false` and its
/// fitted value equal to its initial one).
pub fn add_search<S>(
    v: &mut serde_json::Value,
    initial_model: &Model,
    f: &Fit<S>,
    exercises: &[&str],
) {
    let all = variables(initial_model);
    let parameters: Vec<serde_json::Value> = f
        .model
        .muscles
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let initial = &initial_model.muscles[i];
            let mut entry = serde_json::json!({ "muscle": m.name });
            let mut bound = false;
            for var in all.iter().filter(|v| v.muscle == i) {
                let state = fitted_at_bound(f, i, var.kind);
                bound |= state == Some(true);
                entry[key(var.kind)] = serde_json::json!({
                    "initial": var.kind.of(initial).value,
                    "fitted": var.kind.of(m).value,
                    "min": var.min,
                    "max": var.max,
                    "fitted_parameter": state.is_some(),
                });
            }
            entry["max_isometric_force_n"] = serde_json::json!({
                "initial": initial.max_isometric_force(), "fitted": m.max_isometric_force()
            });
            entry["at_bound"] = serde_json::json!(bound);
            entry
        })
        .collect();
    v["iterations"] = serde_json::json!(f.iterations());
    v["evaluations"] = serde_json::json!(f.evaluations());
    v["converged"] = serde_json::json!(f.outcome.converged);
    v["seed"] = serde_json::json!(f.options.seed);
    v["runs"] = serde_json::json!(
        f.runs
            .iter()
            .map(|r| serde_json::json!({
                "cost": r.cost, "iterations": r.iterations,
                "evaluations": r.evaluations, "converged": r.converged
            }))
            .collect::<Vec<_>>()
    );
    v["cost"] = serde_json::json!(f.outcome.cost);
    v["fitted_exercises"] = serde_json::json!(
        f.fitted_exercises
            .iter()
            .map(|&i| exercises[i])
            .collect::<Vec<_>>()
    );
    v["parameters"] = serde_json::json!(parameters);
    super::determination::add_json(v, initial_model, f);
}

/// Per muscle, Lom and Lst before and after the fit, a `*` marking a value on its bound; and
/// how many ended on a bound.
pub fn parameter_table<S>(o: &mut String, initial_model: &Model, f: &Fit<S>) {
    let _ = writeln!(
        o,
        "{:<10} {:>10} {:>10} {:>10} {:>10}",
        "muscle", "Lom0 (m)", "Lom (m)", "Lst0 (m)", "Lst (m)"
    );
    let mut on_bound = 0;
    for (i, m) in f.model.muscles.iter().enumerate() {
        let initial = &initial_model.muscles[i];
        let mut mark = |kind: MuscleParameter| {
            if fitted_at_bound(f, i, kind) == Some(true) {
                on_bound += 1;
                "*"
            } else {
                " "
            }
        };
        let lom = mark(MuscleParameter::OptimalFiberLength);
        let lst = mark(MuscleParameter::TendonSlackLength);
        let _ = writeln!(
            o,
            "{:<10} {:>10.4} {:>9.4}{lom} {:>10.4} {:>9.4}{lst}",
            m.name,
            initial.optimal_fiber_length.value,
            m.optimal_fiber_length.value,
            initial.tendon_slack_length.value,
            m.tendon_slack_length.value,
        );
    }
    let _ = writeln!(o, "parameters on a bound (*): {on_bound}");
}

pub fn to_json(initial_model: &Model, f: &Fit) -> String {
    super::simulation::pretty(&to_json_value(initial_model, f))
}

/// Table 9 (the thesis's scaling of the elevation/depression fit): per protocol, the factor
/// Σ measured / Σ simulated over its exercises, applied to the exercises not fitted (the
/// fitted ones are shown as simulated), with the errors after scaling.
fn table9(o: &mut String, f: &Fit) {
    let is_fitted = |name: &str| {
        f.fitted_exercises
            .iter()
            .any(|&i| f.fitted.exercises[i].exercise == name)
    };
    let mut protocols: Vec<&str> = Vec::new();
    for e in &f.fitted.exercises {
        if !protocols.contains(&e.protocol.as_str()) {
            protocols.push(&e.protocol);
        }
    }
    let factor = |p: &str| {
        let (t, s) = f
            .fitted
            .exercises
            .iter()
            .filter(|e| e.protocol == p)
            .fold((0.0, 0.0), |(t, s), e| (t + e.target.force, s + e.force));
        t / s
    };
    let _ = writeln!(
        o,
        "Table 9: group scale factors (Σ measured / Σ simulated per protocol), applied to the exercises not fitted"
    );
    for p in &protocols {
        let _ = writeln!(o, "{:<12} {:>7.3}", p, factor(p));
    }
    let _ = writeln!(
        o,
        "{:<10} {:>10} {:>10} {:>10} {:>9}",
        "exercise", "measured", "simulated", "scaled", "error"
    );
    let (mut total_t, mut total_s, mut total_scaled, mut total_error) = (0.0, 0.0, 0.0, 0.0);
    for e in &f.fitted.exercises {
        let scaled = if is_fitted(&e.exercise) {
            e.force
        } else {
            e.force * factor(&e.protocol)
        };
        let error = (scaled - e.target.force) / e.target.force * 100.0;
        total_t += e.target.force;
        total_s += e.force;
        total_scaled += scaled;
        total_error += error.abs();
        let _ = writeln!(
            o,
            "{:<10} {:>10.1} {:>10.1} {:>10.1} {:>9.2}",
            e.exercise, e.target.force, e.force, scaled, error
        );
    }
    let _ = writeln!(
        o,
        "{:<10} {:>10.1} {:>10.1} {:>10.1} {:>9.2}\n",
        "TOTAL", total_t, total_s, total_scaled, total_error
    );
}

fn mean_fibre(s: &Simulation, muscle: usize) -> f64 {
    s.exercises
        .iter()
        .map(|e| e.muscles[muscle].state.normalized_fiber_length)
        .sum::<f64>()
        / s.exercises.len().max(1) as f64
}

/// The rescaled start (docs/method.md §7): per muscle the ratio of its musculotendon lengths to the
/// reference's and the start's parameters.
fn rescaled_start(o: &mut String, initial_model: &Model, r: &Rescaling) {
    let _ = writeln!(
        o,
        "Rescaled start: Lom and Lst times the mean ratio of the musculotendon lengths (here / reference) over the exercises, volume kept; - no reference"
    );
    let _ = writeln!(
        o,
        "{:<10} {:>7} {:>9}  {:>9} {:>9}  {:>9} {:>9}  {:>8}",
        "muscle",
        "ratio",
        "exercises",
        "Lom init",
        "Lom start",
        "Lst init",
        "Lst start",
        "Fom start"
    );
    for (i, m) in r.model.muscles.iter().enumerate() {
        let init = &initial_model.muscles[i];
        let (ratio, over) = match r.ratios[i] {
            Some(x) => (format!("{:.3}", x.ratio), x.exercises.to_string()),
            None => ("-".to_string(), "-".to_string()),
        };
        let _ = writeln!(
            o,
            "{:<10} {:>7} {:>9}  {:>9.4} {:>9.4}  {:>9.4} {:>9.4}  {:>8.1}",
            m.name,
            ratio,
            over,
            init.optimal_fiber_length.value,
            m.optimal_fiber_length.value,
            init.tendon_slack_length.value,
            m.tendon_slack_length.value,
            m.max_isometric_force()
        );
    }
    o.push('\n');
}

/// Tables 5–10 of the run, then the fitted model's simulate tables.
pub fn to_tables(initial_model: &Model, f: &Fit) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "Fit of '{}': {} of {} exercises fitted; {} runs (seed {}), {} iterations, {} evaluations; best run {}\n",
        f.fitted.model,
        f.fitted_exercises.len(),
        f.fitted.exercises.len(),
        f.runs.len(),
        f.options.seed,
        f.iterations(),
        f.evaluations(),
        if f.outcome.converged {
            "converged"
        } else {
            "NOT converged"
        }
    );
    let start = f.rescaling.as_ref();
    let _ = writeln!(o, "Table 5: exercise forces (N) and errors (%)");
    let _ = write!(
        o,
        "{:<10} {:>6} {:>10} {:>10} {:>9}",
        "exercise", "fitted", "measured", "initial", "error"
    );
    if start.is_some() {
        let _ = write!(o, " {:>10} {:>9}", "rescaled", "error");
    }
    let _ = writeln!(o, " {:>10} {:>9}", "final", "error");
    for (k, (a, b)) in f
        .initial
        .exercises
        .iter()
        .zip(&f.fitted.exercises)
        .enumerate()
    {
        let fitted = f.fitted_exercises.contains(&k);
        let _ = write!(
            o,
            "{:<10} {:>6} {:>10.1} {:>10.1} {:>9.1}",
            b.exercise,
            if fitted { "yes" } else { "no" },
            b.target.force,
            a.force,
            error_pct(a)
        );
        if let Some(r) = start {
            let s = &r.simulation.exercises[k];
            let _ = write!(o, " {:>10.1} {:>9.1}", s.force, error_pct(s));
        }
        let _ = writeln!(o, " {:>10.1} {:>9.1}", b.force, error_pct(b));
    }
    let fitted_total: f64 = f
        .fitted_exercises
        .iter()
        .map(|&i| error_pct(&f.fitted.exercises[i]).abs())
        .sum();
    let _ = writeln!(
        o,
        "TOTAL |% error|: initial {:.1}, {}final {:.1} (over the fitted exercises {:.1})\n",
        f.initial.total_abs_error_pct(),
        start.map_or(String::new(), |r| format!(
            "rescaled start {:.1}, ",
            r.simulation.total_abs_error_pct()
        )),
        f.fitted.total_abs_error_pct(),
        fitted_total
    );
    if let Some(r) = start {
        rescaled_start(&mut o, initial_model, r);
    }
    let _ = writeln!(
        o,
        "Tables 6-8: optimal fibre length Lom (m), tendon slack length Lst (m), Fom (N); * at a bound"
    );
    let _ = writeln!(
        o,
        "{:<10} {:>9} {:>9}  {:>9} {:>9}  {:>8} {:>8}",
        "muscle", "Lom init", "Lom fit", "Lst init", "Lst fit", "Fom init", "Fom fit"
    );
    for (i, m) in f.model.muscles.iter().enumerate() {
        let init = &initial_model.muscles[i];
        let mark = |kind: MuscleParameter| {
            if fitted_at_bound(f, i, kind) == Some(true) {
                "*"
            } else {
                " "
            }
        };
        let _ = writeln!(
            o,
            "{:<10} {:>9.4} {:>9.4}{} {:>9.4} {:>9.4}{} {:>8.1} {:>8.1}",
            m.name,
            init.optimal_fiber_length.value,
            m.optimal_fiber_length.value,
            mark(MuscleParameter::OptimalFiberLength),
            init.tendon_slack_length.value,
            m.tendon_slack_length.value,
            mark(MuscleParameter::TendonSlackLength),
            init.max_isometric_force(),
            m.max_isometric_force()
        );
    }
    o.push('\n');
    table9(&mut o, f);
    let _ = writeln!(
        o,
        "Table 10: fibre length / Lom, mean over the exercises (initial, {}final)",
        if start.is_some() {
            "rescaled start, "
        } else {
            ""
        }
    );
    for (i, m) in f.model.muscles.iter().enumerate() {
        let _ = write!(o, "{:<10} {:>6.2}", m.name, mean_fibre(&f.initial, i));
        if let Some(r) = start {
            let _ = write!(o, " {:>6.2}", mean_fibre(&r.simulation, i));
        }
        let _ = writeln!(o, " {:>6.2}", mean_fibre(&f.fitted, i));
    }
    o.push('\n');
    super::determination::table(&mut o, initial_model, f);
    o.push_str(&super::simulation::to_tables(&f.model, &f.fitted));
    o
}
