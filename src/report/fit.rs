//! A fit's results: the JSON (the simulate JSON of the fitted state plus the fit's own fields)
//! and the tables (the thesis's Tables 5–8 and 10 for the run, initial beside fitted, then the
//! fitted model's simulate tables).

use super::simulation::error_pct;
use crate::fit::Fit;
use crate::fit::objective::Kind;
use crate::model::Model;
use std::fmt::Write;

/// Whether variable value `x` sits on one of its bounds.
fn at_bound(x: f64, min: f64, max: f64) -> bool {
    x <= min || x >= max
}

/// The fit's JSON (issue 6): `simulate`'s JSON of the final state plus the initial error, the
/// iterations, convergence, and every muscle's parameters.
pub fn to_json_value(initial_model: &Model, f: &Fit) -> serde_json::Value {
    let mut v = super::simulation::to_json_value(&f.model, &f.fitted);
    let parameters: Vec<serde_json::Value> = f
        .model
        .muscles
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let initial = &initial_model.muscles[i];
            let mut entry = serde_json::json!({ "muscle": m.name });
            let mut bound = false;
            for (var, x) in f.variables.iter().zip(&f.outcome.x) {
                if var.muscle != i {
                    continue;
                }
                bound |= at_bound(*x, var.min, var.max);
                let key = match var.kind {
                    Kind::OptimalFiberLength => "optimal_fiber_length_m",
                    Kind::TendonSlackLength => "tendon_slack_length_m",
                };
                let init = var.kind.of(initial).value;
                entry[key] = serde_json::json!({
                    "initial": init, "fitted": x, "min": var.min, "max": var.max
                });
            }
            entry["max_isometric_force_n"] = serde_json::json!({
                "initial": initial.max_isometric_force(), "fitted": m.max_isometric_force()
            });
            entry["at_bound"] = serde_json::json!(bound);
            entry
        })
        .collect();
    v["initial_total_abs_error_pct"] = serde_json::json!(f.initial.total_abs_error_pct());
    v["iterations"] = serde_json::json!(f.outcome.iterations);
    v["evaluations"] = serde_json::json!(f.outcome.evaluations);
    v["converged"] = serde_json::json!(f.outcome.converged);
    v["fitted_exercises"] = serde_json::json!(
        f.fitted_exercises
            .iter()
            .map(|&i| f.fitted.exercises[i].exercise.clone())
            .collect::<Vec<_>>()
    );
    v["parameters"] = serde_json::json!(parameters);
    v
}

pub fn to_json(initial_model: &Model, f: &Fit) -> String {
    super::simulation::pretty(&to_json_value(initial_model, f))
}

/// Tables 5–8 and 10 of the run, then the fitted model's simulate tables.
pub fn to_tables(initial_model: &Model, f: &Fit) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "Fit of '{}': {} of {} exercises fitted, {} iterations, {} evaluations, {}\n",
        f.fitted.model,
        f.fitted_exercises.len(),
        f.fitted.exercises.len(),
        f.outcome.iterations,
        f.outcome.evaluations,
        if f.outcome.converged {
            "converged"
        } else {
            "NOT converged"
        }
    );
    let _ = writeln!(o, "Table 5: exercise forces (N) and errors (%)");
    let _ = writeln!(
        o,
        "{:<10} {:>6} {:>10} {:>10} {:>9} {:>10} {:>9}",
        "exercise", "fitted", "measured", "initial", "error", "final", "error"
    );
    for (a, b) in f.initial.exercises.iter().zip(&f.fitted.exercises) {
        let fitted = f
            .fitted_exercises
            .iter()
            .any(|&i| f.fitted.exercises[i].exercise == b.exercise);
        let _ = writeln!(
            o,
            "{:<10} {:>6} {:>10.1} {:>10.1} {:>9.1} {:>10.1} {:>9.1}",
            b.exercise,
            if fitted { "yes" } else { "no" },
            b.target.force,
            a.force,
            error_pct(a),
            b.force,
            error_pct(b)
        );
    }
    let _ = writeln!(
        o,
        "TOTAL |% error|: initial {:.1}, final {:.1}\n",
        f.initial.total_abs_error_pct(),
        f.fitted.total_abs_error_pct()
    );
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
        let mark = |kind: Kind| {
            f.variables
                .iter()
                .zip(&f.outcome.x)
                .find(|(v, _)| v.muscle == i && v.kind == kind)
                .map_or(
                    " ",
                    |(v, x)| if at_bound(*x, v.min, v.max) { "*" } else { " " },
                )
        };
        let _ = writeln!(
            o,
            "{:<10} {:>9.4} {:>9.4}{} {:>9.4} {:>9.4}{} {:>8.1} {:>8.1}",
            m.name,
            init.optimal_fiber_length.value,
            m.optimal_fiber_length.value,
            mark(Kind::OptimalFiberLength),
            init.tendon_slack_length.value,
            m.tendon_slack_length.value,
            mark(Kind::TendonSlackLength),
            init.max_isometric_force(),
            m.max_isometric_force()
        );
    }
    let _ = writeln!(
        o,
        "\nTable 10: fibre length / Lom, mean over the exercises (initial, final)"
    );
    for (i, m) in f.model.muscles.iter().enumerate() {
        let mean = |s: &crate::report::simulation::Simulation| {
            s.exercises
                .iter()
                .map(|e| e.muscles[i].state.normalized_fiber_length)
                .sum::<f64>()
                / s.exercises.len().max(1) as f64
        };
        let _ = writeln!(
            o,
            "{:<10} {:>6.2} {:>6.2}",
            m.name,
            mean(&f.initial),
            mean(&f.fitted)
        );
    }
    o.push('\n');
    o.push_str(&super::simulation::to_tables(&f.model, &f.fitted));
    o
}
