//! The all-12 fit of the default model (issue 6 target: ≤ 2 s wall on one core).

mod common;

use model_tool::fit::bounded_lm::Settings;
use model_tool::fit::fit;

fn main() {
    divan::main();
}

#[divan::bench(sample_count = 3)]
fn fit_all_12_exercises(bencher: divan::Bencher) {
    let m = common::default_model();
    let targets = common::garner_shim_targets(&m);
    let all: Vec<usize> = (0..targets.len()).collect();
    bencher.bench_local(|| {
        let f = fit(
            &m,
            divan::black_box(&targets),
            &all,
            false,
            Settings::default(),
        )
        .unwrap();
        f.fitted.total_abs_error_pct()
    });
}
