//! The thesis's fit scenarios on the default model (the initial one is the simulate snapshot,
//! tests/simulate.rs): all 12 exercises fitted, and elevation/depression only. Each is the
//! library's fit with its default options (the first bounded Levenberg–Marquardt run and its
//! seeded restarts), every evaluation re-finding the maximal-force postures.

mod common;

use model_tool::fit::{Fit, Options, fit};
use model_tool::model::Model;
use model_tool::report::simulation::{Simulation, error_pct};

fn run(m: &Model, fitted: &[usize]) -> Fit {
    let t = common::garner_shim_targets(m);
    let f = fit(m, &t, fitted, false, &Options::default(), &mut |_| {}).unwrap();
    let fitted_total: f64 = fitted
        .iter()
        .map(|&i| error_pct(&f.fitted.exercises[i]).abs())
        .sum();
    let at_bound: Vec<String> = f
        .variables
        .iter()
        .zip(&f.outcome.x)
        .filter(|(v, x)| **x <= v.min || **x >= v.max)
        .map(|(v, _)| format!("{} {:?}", f.model.muscles[v.muscle].name, v.kind))
        .collect();
    eprintln!(
        "sum |error| {:.1} -> {:.1} (fitted exercises {fitted_total:.2}) in {} runs, {} iterations, {} evaluations, converged {}; at a bound: {at_bound:?}",
        f.initial.total_abs_error_pct(),
        f.fitted.total_abs_error_pct(),
        f.runs.len(),
        f.iterations(),
        f.evaluations(),
        f.outcome.converged
    );
    assert!(f.outcome.converged);
    for (v, x) in f.variables.iter().zip(&f.outcome.x) {
        assert!(*x >= v.min && *x <= v.max, "{v:?}: {x}");
    }
    // The fitted model simulated afresh gives the fit's forces.
    let again = Simulation::run(&f.model, &t, false).unwrap();
    for (a, b) in again.exercises.iter().zip(&f.fitted.exercises) {
        assert!((a.force - b.force).abs() <= 1e-9 * b.force.abs().max(1.0));
    }
    f
}

/// The mean normalised fibre length of every muscle over the 12 exercises (Table 10).
fn mean_fibre_lengths(f: &Fit) -> Vec<(String, f64)> {
    f.model
        .muscles
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let s = &f.fitted.exercises;
            let mean = s
                .iter()
                .map(|e| e.muscles[i].state.normalized_fiber_length)
                .sum::<f64>()
                / s.len() as f64;
            (m.name.clone(), mean)
        })
        .collect()
}

fn snapshot(name: &str, m: &Model, f: &Fit) {
    // Tables 5–10 of the run (the simulate tables that follow them are those of the fitted
    // model; the initial model's are snapshotted in tests/simulate.rs).
    let tables = model_tool::report::fit::to_tables(m, f);
    let head = tables.split("\nModel '").next().unwrap();
    insta::with_settings!({ snapshot_path => "../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!(name, head);
    });
}

#[test]
fn the_all_12_fit_reaches_the_thesis_optimum_with_muscles_near_their_optimal_length() {
    let m = common::model_file("models/shoulder_girdle.xml");
    let f = run(&m, &(0..12).collect::<Vec<_>>());
    // The thesis's full optimisation: 96 (Table 5).
    let total = f.fitted.total_abs_error_pct();
    assert!(total <= 96.0, "sum |error| {total:.1}");
    // Table 10: the thesis's optimum kept every mean within 60–140 % of Lom.
    for (name, mean) in mean_fibre_lengths(&f) {
        assert!((0.6..=1.4).contains(&mean), "{name}: mean l/Lom {mean:.3}");
    }
    // The goal on antagonists (the thesis's optimum leaned on up to 455 N of passive
    // force): no inactive muscle's passive force above 5 % of the exercise's active muscle force.
    let mut worst = (0.0f64, String::new());
    for e in &f.fitted.exercises {
        let active: f64 = e
            .muscles
            .iter()
            .filter(|m| m.activation == model_tool::exercise::Activation::On)
            .map(|m| m.state.force)
            .sum();
        for (i, mu) in e.muscles.iter().enumerate() {
            if mu.activation != model_tool::exercise::Activation::On {
                let share = mu.state.passive_force / active;
                if share > worst.0 {
                    worst = (
                        share,
                        format!("{} at {}", f.model.muscles[i].name, e.exercise),
                    );
                }
            }
        }
    }
    eprintln!(
        "largest inactive passive force: {:.1} % ({})",
        100.0 * worst.0,
        worst.1
    );
    assert!(worst.0 <= 0.05, "{worst:?}");
    snapshot("fit_default_all_12", &m, &f);
}

#[test]
fn the_elevation_depression_fit_matches_those_six_exercises() {
    let m = common::model_file("models/shoulder_girdle.xml");
    let t = common::garner_shim_targets(&m);
    let names: Vec<&str> = t.iter().map(|t| t.exercise.as_str()).collect();
    let fitted = model_tool::fit::selection::select("elev_*,dep_*", &names).unwrap();
    assert_eq!(fitted, vec![0, 1, 2, 3, 4, 5]);
    let f = run(&m, &fitted);
    // The thesis's elevation/depression optimisation: under 1.5 % each, 3.4 over the six.
    let six: f64 = fitted
        .iter()
        .map(|&i| error_pct(&f.fitted.exercises[i]).abs())
        .sum();
    assert!(six <= 3.4, "sum |error| over the six {six:.2}");
    for (name, mean) in mean_fibre_lengths(&f) {
        assert!((0.6..=1.4).contains(&mean), "{name}: mean l/Lom {mean:.3}");
    }
    snapshot("fit_default_elev_dep", &m, &f);
}
