//! The fit on the default model (all 12 exercises): the library's bounded Levenberg–Marquardt
//! over the 38 parameters with each evaluation re-finding the maximal-force postures.

mod common;

use model_tool::fit::bounded_lm::Settings;
use model_tool::fit::fit;
use model_tool::format::targets::Target;
use model_tool::report::simulation::Simulation;

fn targets(m: &model_tool::model::Model) -> Vec<Target> {
    common::garner_shim_targets(m)
}

#[test]
fn the_all_12_fit_lowers_the_error_and_its_model_reproduces_it() {
    let m = common::model_file("models/shoulder_girdle.xml");
    let t = targets(&m);
    let all: Vec<usize> = (0..t.len()).collect();
    let f = fit(&m, &t, &all, false, Settings::default()).unwrap();
    let before = f.initial.total_abs_error_pct();
    let after = f.fitted.total_abs_error_pct();
    eprintln!(
        "sum |error| {before:.1} -> {after:.1} in {} iterations, {} evaluations, converged {}",
        f.outcome.iterations, f.outcome.evaluations, f.outcome.converged
    );
    let x = &f.outcome.x;
    let at_bound: Vec<String> = f
        .variables
        .iter()
        .zip(x)
        .filter(|(v, x)| **x <= v.min || **x >= v.max)
        .map(|(v, x)| format!("{} {:?} {x}", f.model.muscles[v.muscle].name, v.kind))
        .collect();
    eprintln!("at a bound: {at_bound:?}");
    for (v, x) in f.variables.iter().zip(x) {
        assert!(*x >= v.min && *x <= v.max, "{v:?}: {x}");
    }
    assert!(after < before);
    // Tables 5–8 and 10 of the run (the simulate tables that follow them are snapshotted for
    // the initial model in tests/simulate.rs).
    let tables = model_tool::report::fit::to_tables(&m, &f);
    let head = tables.split("\nModel '").next().unwrap();
    insta::with_settings!({ snapshot_path => "../snapshots", prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!("fit_default_all_12", head);
    });
    // The fitted model simulated afresh gives the fit's forces.
    let again = Simulation::run(&f.model, &t, false).unwrap();
    for (a, b) in again.exercises.iter().zip(&f.fitted.exercises) {
        assert!((a.force - b.force).abs() <= 1e-9 * b.force.abs().max(1.0));
    }
}
