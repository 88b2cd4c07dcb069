//! `fit-batch` on the example cohort (models/cohort/jobs.csv, 8 subjects, the default fit
//! options) on one thread and on two with each fit on one core (target: two ≥ 1.8× faster), and
//! one job at a time with each fit on every core, beside the single default fit of one of its
//! subjects through the binary, all in one run. Each sample is a whole batch into a fresh
//! folder.

fn main() {
    divan::main();
}

fn tool() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_model-tool"))
}

fn root(rel: &str) -> String {
    format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"))
}

fn fresh(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("model-tool-bench-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The batch on `threads` job threads; with `one_core_per_fit` every fit runs on one core
/// (RAYON_NUM_THREADS=1), which isolates the jobs' own scaling.
fn run_cohort(bencher: divan::Bencher, threads: usize, one_core_per_fit: bool) {
    bencher.bench_local(|| {
        let out = fresh(&format!("cohort-{threads}-{one_core_per_fit}"));
        let mut command = tool();
        command
            .args(["fit-batch", &root("models/cohort/jobs.csv"), "-o"])
            .arg(&out)
            .args(["--threads", &threads.to_string()])
            .stderr(std::process::Stdio::null());
        if one_core_per_fit {
            command.env("RAYON_NUM_THREADS", "1");
        }
        assert!(command.status().unwrap().success());
        let _ = std::fs::remove_dir_all(&out);
    });
}

/// Jobs on 1 and 2 threads, each fit on one core: the jobs' scaling (target ≥ 1.8×).
#[divan::bench(args = [1, 2], sample_count = 1)]
fn cohort(bencher: divan::Bencher, threads: usize) {
    run_cohort(bencher, threads, true);
}

/// One job at a time, each fit on every core (its exercises in parallel).
#[divan::bench(sample_count = 1)]
fn cohort_one_job_at_a_time_on_every_core(bencher: divan::Bencher) {
    run_cohort(bencher, 1, false);
}

#[divan::bench(sample_count = 3)]
fn single_fit_s01(bencher: divan::Bencher) {
    bencher.bench_local(|| {
        let out = fresh("single");
        std::fs::create_dir_all(&out).unwrap();
        let status = tool()
            .args([
                "fit",
                &root("models/shoulder_girdle.xml"),
                &root("models/targets/cohort/s01.csv"),
                "--seed",
                "1",
                "-o",
            ])
            .arg(out.join("fitted.xml"))
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()
            .unwrap();
        assert!(status.success());
        let _ = std::fs::remove_dir_all(&out);
    });
}
