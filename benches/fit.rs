//! The all-12 fit of the default model (target: ≤ 2 s wall on one core): the default
//! fit (the first solver run and its restarts), and the first run alone; one evaluation of the
//! objective; and the same for the static method (target: ≤ 2 s for its fit, too).

mod common;

use model_tool::fit::{Options, fit};

fn main() {
    divan::main();
}

fn run(options: &Options) -> f64 {
    let m = common::default_model();
    let targets = common::garner_shim_targets(&m);
    let all: Vec<usize> = (0..targets.len()).collect();
    let f = fit(
        &m,
        divan::black_box(&targets),
        &all,
        false,
        options,
        &|_| {},
    )
    .unwrap();
    f.fitted.total_abs_error_pct()
}

#[divan::bench(sample_count = 3)]
fn fit_all_12_default(bencher: divan::Bencher) {
    let options = Options::default();
    bencher.bench_local(|| run(&options));
}

#[divan::bench(sample_count = 3)]
fn fit_all_12_first_run_only(bencher: divan::Bencher) {
    let options = Options {
        restarts: 0,
        ..Options::default()
    };
    bencher.bench_local(|| run(&options));
}

/// The maximal forces of the 12 exercises along their once-traced families with exact
/// equilibria throughout (what `simulate` does after tracing).
#[divan::bench(sample_count = 20)]
fn one_evaluation_12_exercises(bencher: divan::Bencher) {
    use model_tool::simulation::Simulation;
    let m = common::default_model();
    let targets = common::garner_shim_targets(&m);
    let families = Simulation::families(&m, &targets, false).unwrap();
    bencher.bench_local(|| {
        Simulation::run_on(&m, divan::black_box(&families), false)
            .unwrap()
            .total_abs_error_pct()
    });
}

/// One evaluation of the fit's objective as the fit makes it: the force tables for the
/// parameters, the 12 maxima scanned with them, and the residuals with their Jacobian.
#[divan::bench(sample_count = 20)]
fn one_fit_evaluation_12_exercises(bencher: divan::Bencher) {
    use model_tool::exercise::{ExerciseResult, ForceTables, Simulator};
    use model_tool::fit::objective::{residuals, variables};
    use model_tool::simulation::Simulation;
    let m = common::default_model();
    let targets = common::garner_shim_targets(&m);
    let families = Simulation::families(&m, &targets, false).unwrap();
    let ranges = ForceTables::ranges(&m, &families);
    let vars = variables(&m);
    let fitted = vec![true; families.len()];
    bencher.bench_local(|| {
        let sim = Simulator::new(&m, false).unwrap();
        let tables = ForceTables::new(&m, &ranges);
        let exercises: Vec<ExerciseResult> = families
            .iter()
            .map(|f| {
                sim.maximum_with(divan::black_box(f), tables.as_ref())
                    .unwrap()
            })
            .collect();
        residuals(&m, &exercises, &fitted, &vars).0.norm()
    });
}

/// One evaluation of the static method's fit objective: every traced point's force ranges and
/// largest-force programme, each family's best point's least-effort pattern and derivatives,
/// and the residuals with their Jacobian (beside `one_fit_evaluation_12_exercises`).
#[divan::bench(sample_count = 10)]
fn one_static_fit_evaluation_12_exercises(bencher: divan::Bencher) {
    use model_tool::fit::objective::variables;
    use model_tool::fit::{static_objective, statics};
    let m = common::default_model();
    let targets = common::garner_shim_targets(&m);
    let families = statics::families(&m, &targets, false).unwrap();
    let vars = variables(&m);
    let fitted = vec![true; families.len()];
    bencher.bench_local(|| {
        let peaks = statics::peaks(
            &m,
            divan::black_box(&families),
            &mut statics::Hints::new(&families),
        )
        .unwrap();
        static_objective::residuals(&m, &peaks, &fitted, &vars)
            .0
            .norm()
    });
}

/// The all-12 static fit with the default options (beside `fit_all_12_default`).
#[divan::bench(sample_count = 1)]
fn fit_all_12_static_default(bencher: divan::Bencher) {
    let m = common::default_model();
    let targets = common::garner_shim_targets(&m);
    let all: Vec<usize> = (0..targets.len()).collect();
    let options = Options::default();
    bencher.bench_local(|| {
        model_tool::fit::fit_static(
            &m,
            divan::black_box(&targets),
            &all,
            false,
            &options,
            &|_| {},
        )
        .unwrap()
        .fitted
        .total_abs_error_pct()
    });
}
