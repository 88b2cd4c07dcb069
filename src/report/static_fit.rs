//! A static-method fit's results: the JSON (the fitted model's static JSON, the initial one, and
//! the search's fields every fit has) and the tables (forces and errors initial beside fitted,
//! the parameters, then the fitted and initial models' static tables).

use super::fit::{add_search, parameter_table};
use super::statics;
use crate::fit::Fit;
use crate::model::Model;
use crate::static_simulation::{StaticSimulation, error_pct};
use std::fmt::Write;

pub fn to_json_value(initial_model: &Model, f: &Fit<StaticSimulation>) -> serde_json::Value {
    let mut v = statics::to_json_value(&f.model, &f.fitted);
    v["initial_total_abs_error_pct"] = serde_json::json!(f.initial.total_abs_error_pct());
    v["initial"] = statics::to_json_value(initial_model, &f.initial);
    let names: Vec<&str> = f.fitted.exercises.iter().map(|e| e.exercise()).collect();
    add_search(&mut v, initial_model, f, &names);
    v
}

pub fn to_tables(initial_model: &Model, f: &Fit<StaticSimulation>) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "Fit of '{}' by the static method: {} of {} exercises fitted; {} runs (seed {}), {} iterations, {} evaluations; best run {}\n",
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
    let _ = writeln!(o, "Exercise forces (N) and errors (%)");
    let _ = writeln!(
        o,
        "{:<10} {:>6} {:>10} {:>10} {:>9} {:>10} {:>9}",
        "exercise", "fitted", "measured", "initial", "error", "final", "error"
    );
    for (k, (a, b)) in f
        .initial
        .exercises
        .iter()
        .zip(&f.fitted.exercises)
        .enumerate()
    {
        let _ = writeln!(
            o,
            "{:<10} {:>6} {:>10.1} {:>10.1} {:>9.1} {:>10.1} {:>9.1}",
            a.exercise(),
            if f.fitted_exercises.contains(&k) {
                "yes"
            } else {
                "no"
            },
            a.target.force,
            a.force(),
            error_pct(a),
            b.force(),
            error_pct(b)
        );
    }
    let _ = writeln!(
        o,
        "Σ|error| {:.1} % initial, {:.1} % final\n",
        f.initial.total_abs_error_pct(),
        f.fitted.total_abs_error_pct()
    );
    let _ = writeln!(o, "Parameters");
    parameter_table(&mut o, initial_model, f);
    o.push('\n');
    super::determination::table(&mut o, initial_model, f);
    let _ = writeln!(o, "\nThe fitted model, static method\n");
    o.push_str(&statics::to_tables(&f.model, &f.fitted));
    let _ = writeln!(o, "\nThe initial model, static method\n");
    o.push_str(&statics::to_tables(initial_model, &f.initial));
    o
}
