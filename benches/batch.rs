//! `fit-batch` on the example cohort (models/cohort/jobs.csv, 8 subjects, the default fit
//! options) on one thread and on two (target: two ≥ 1.8× faster), beside the single default fit
//! of one of its subjects through the binary, all in one run. Each sample is a whole batch into
//! a fresh folder.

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

#[divan::bench(args = [1, 2], sample_count = 1)]
fn cohort(bencher: divan::Bencher, threads: usize) {
    bencher.bench_local(|| {
        let out = fresh(&format!("cohort-{threads}"));
        let status = tool()
            .args(["fit-batch", &root("models/cohort/jobs.csv"), "-o"])
            .arg(&out)
            .args(["--threads", &threads.to_string()])
            .stderr(std::process::Stdio::null())
            .status()
            .unwrap();
        assert!(status.success());
        let _ = std::fs::remove_dir_all(&out);
    });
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
