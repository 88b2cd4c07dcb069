//! `model-tool fit-batch` through the binary, on four subjects of the example cohort
//! (models/cohort/jobs.csv) with one solver run each: the batch equals the single fit per job,
//! the thread count and sharding change no output, a rerun keeps finished jobs and redoes
//! changed ones, a broken job leaves the others, and an interrupted batch leaves every job
//! complete or absent.

mod common;

use common::{root, stderr, tool_command};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// A jobs table of the cohort's first `n` subjects with absolute paths, in `dir`.
fn jobs_table(dir: &Path, n: usize) -> PathBuf {
    let cohort = std::fs::read_to_string(root("models/cohort/jobs.csv")).unwrap();
    let models = root("models");
    let text: String = cohort
        .lines()
        .take(n + 1)
        .map(|l| l.replace("../", &format!("{}/", models.display())) + "\n")
        .collect();
    let path = dir.join("jobs.csv");
    std::fs::write(&path, text).unwrap();
    path
}

fn batch(args: &[&str]) -> std::process::Output {
    tool_command()
        .arg("fit-batch")
        .args(args)
        .args(["--restarts", "0"])
        .output()
        .unwrap()
}

/// Every file under `dir` (relative path → bytes), folders' names starting with `.` included.
fn files(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    let mut out = std::collections::BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

/// A batch's outputs with the one measured part, each record's and the summary's seconds,
/// blanked.
fn without_times(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    files(dir)
        .into_iter()
        .map(|(name, bytes)| {
            let text = String::from_utf8(bytes).unwrap();
            let blanked = if name.ends_with("job.json") {
                let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
                v["seconds"] = serde_json::json!(0);
                v.to_string()
            } else if name == "summary.csv" {
                let seconds = text
                    .lines()
                    .next()
                    .and_then(|h| h.split(',').position(|c| c == "seconds"))
                    .unwrap();
                text.lines()
                    .map(|l| {
                        let mut cells: Vec<&str> = l.split(',').collect();
                        cells[seconds] = "";
                        cells.join(",") + "\n"
                    })
                    .collect()
            } else {
                text
            };
            (name, blanked.into_bytes())
        })
        .collect()
}

/// The four-job batch on two threads, and on one: (folder, jobs table, outdir 2, outdir 1).
fn runs() -> &'static (PathBuf, PathBuf, PathBuf, PathBuf) {
    static R: OnceLock<(PathBuf, PathBuf, PathBuf, PathBuf)> = OnceLock::new();
    R.get_or_init(|| {
        let dir = common::test_dir("fit-batch");
        let jobs = jobs_table(&dir, 4);
        let (two, one) = (dir.join("two"), dir.join("one"));
        for (out, threads) in [(&two, "2"), (&one, "1")] {
            let o = batch(&[
                jobs.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--threads",
                threads,
            ]);
            assert!(o.status.success(), "{}", stderr(&o));
        }
        (dir, jobs, two, one)
    })
}

#[test]
fn the_batch_equals_the_single_fit_per_job_whatever_the_threads() {
    let (dir, _, two, one) = runs();
    assert_eq!(without_times(two), without_times(one));
    let names: Vec<String> = files(two).into_keys().collect();
    for subject in ["s01", "s02", "s03", "s04"] {
        for f in ["fitted.xml", "fit.json", "job.json"] {
            assert!(names.contains(&format!("{subject}/{f}")), "{subject}/{f}");
        }
    }
    // Each job's recorded fit, run alone in another folder, gives the same bytes.
    for subject in ["s01", "s04"] {
        let record: serde_json::Value =
            serde_json::from_slice(&std::fs::read(two.join(subject).join("job.json")).unwrap())
                .unwrap();
        let arguments: Vec<String> = serde_json::from_value(record["arguments"].clone()).unwrap();
        let alone = dir.join(format!("alone-{subject}"));
        std::fs::create_dir_all(&alone).unwrap();
        let out = tool_command()
            .args(&arguments)
            .current_dir(&alone)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
        assert!(
            out.stdout == std::fs::read(two.join(subject).join("fit.json")).unwrap(),
            "{subject}: fit.json differs from the single fit's JSON"
        );
        assert!(
            std::fs::read(alone.join("fitted.xml")).unwrap()
                == std::fs::read(two.join(subject).join("fitted.xml")).unwrap(),
            "{subject}: fitted.xml differs from the single fit's"
        );
    }
    let summary = std::fs::read_to_string(two.join("summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 5);
    assert!(summary.lines().skip(1).all(|l| l.contains(",fitted,")));
}

#[test]
fn four_shards_merged_equal_the_whole() {
    let (dir, jobs, two, _) = runs();
    let merged = dir.join("shards");
    let children: Vec<std::process::Child> = (0..4)
        .map(|k| {
            tool_command()
                .args(["fit-batch", jobs.to_str().unwrap(), "-o"])
                .arg(&merged)
                .args(["--threads", "1", "--restarts", "0", "--shard"])
                .arg(format!("{k}/4"))
                .stderr(std::process::Stdio::null())
                .spawn()
                .unwrap()
        })
        .collect();
    for mut c in children {
        assert!(c.wait().unwrap().success());
    }
    assert!(
        !merged.join("summary.csv").exists(),
        "a shard wrote the summary"
    );
    let o = tool_command()
        .args(["fit-batch", "--summarise"])
        .arg(&merged)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(without_times(&merged), without_times(two));
}

#[test]
fn a_rerun_keeps_finished_jobs_and_redoes_changed_ones() {
    let (dir, _, two, _) = runs();
    let out = dir.join("rerun");
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    for (name, bytes) in files(two) {
        let p = out.join(&name);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, bytes).unwrap();
    }
    // s02's targets change: one force is 1 N larger.
    let table = std::fs::read_to_string(dir.join("jobs.csv")).unwrap();
    let original = root("models/targets/cohort/s02.csv");
    let changed = dir.join("s02_changed.csv");
    let text = std::fs::read_to_string(&original).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut cells: Vec<String> = lines[1].split(',').map(String::from).collect();
    cells[2] = format!("{:.1}", cells[2].parse::<f64>().unwrap() + 1.0);
    lines[1] = cells.join(",");
    std::fs::write(&changed, lines.join("\n") + "\n").unwrap();
    let jobs = dir.join("jobs_changed.csv");
    std::fs::write(
        &jobs,
        table.replace(original.to_str().unwrap(), changed.to_str().unwrap()),
    )
    .unwrap();
    let before = files(&out);
    let o = batch(&[jobs.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let after = files(&out);
    for subject in ["s01", "s03", "s04"] {
        assert!(stderr(&o).contains(&format!("{subject}: done before")));
        for f in ["fitted.xml", "fit.json", "job.json"] {
            let key = format!("{subject}/{f}");
            assert!(before[&key] == after[&key], "{key} changed");
        }
    }
    assert!(!stderr(&o).contains("s02: done before"));
    let record: serde_json::Value = serde_json::from_slice(&after["s02/job.json"]).unwrap();
    assert_eq!(
        record["targets"]["path"].as_str(),
        Some(changed.to_str().unwrap())
    );
    assert!(before["s02/fit.json"] != after["s02/fit.json"]);
}

#[test]
fn a_broken_job_leaves_the_others_and_is_reported() {
    let dir = common::test_dir("fit-batch-broken");
    let jobs = jobs_table(&dir, 1);
    let bad_targets = dir.join("bad.csv");
    std::fs::write(
        &bad_targets,
        "exercise,protocol,force_n,elevation_rad,protraction_rad\nabd,abduction,500,0,0\n",
    )
    .unwrap();
    let mut table = std::fs::read_to_string(&jobs).unwrap();
    table.push_str("missing,no_such_model.xml,bad.csv,1\n");
    table.push_str(&format!(
        "unknown_protocol,{},{},1\n",
        root("models/shoulder_girdle.xml").display(),
        bad_targets.display()
    ));
    std::fs::write(&jobs, table).unwrap();
    let out = dir.join("out");
    let o = batch(&[jobs.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(out.join("s01/fitted.xml").is_file());
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let rows: Vec<&str> = summary.lines().collect();
    assert!(rows[1].starts_with("s01,fitted,"), "{summary}");
    assert!(
        rows[2].starts_with("missing,failed,") && rows[2].contains("jobs.csv:3: job 'missing'"),
        "{summary}"
    );
    assert!(
        rows[3].starts_with("unknown_protocol,failed,")
            && rows[3].contains("bad.csv:2:")
            && rows[3].contains("abduction"),
        "{summary}"
    );
    assert!(!out.join("unknown_protocol/fitted.xml").exists());
    // The summary rebuilt from the records is the same.
    let written = summary.clone();
    let o = tool_command()
        .args(["fit-batch", "--summarise"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        std::fs::read_to_string(out.join("summary.csv")).unwrap(),
        written
    );
}

#[test]
fn a_bad_jobs_table_is_placed_at_its_cells() {
    let dir = common::test_dir("fit-batch-table");
    let jobs = dir.join("jobs.csv");
    std::fs::write(&jobs, "subject,model,targets,seed\na/b,m.xml,t.csv,x\n").unwrap();
    let o = batch(&[
        jobs.to_str().unwrap(),
        "-o",
        dir.join("out").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("jobs.csv:2:1: error: column 'subject'"), "{e}");
    assert!(e.contains("jobs.csv:2:17: error: column 'seed'"), "{e}");
    assert!(
        !dir.join("out").exists(),
        "nothing is written for a bad table"
    );
}

/// Interrupted at many points (SIGINT after 0.2–6 s, through `timeout`), the batch leaves each
/// job's folder complete (its record, and the fit's files the record names) or absent, no
/// temporary file or folder, and a summary only when it finished.
#[test]
fn an_interrupted_batch_leaves_complete_jobs_or_none() {
    let dir = common::test_dir("fit-batch-interrupt");
    let jobs = jobs_table(&dir, 4);
    let mut finished = 0;
    for (n, delay) in [0.2, 0.6, 1.2, 2.0, 3.0, 4.5, 6.0].iter().enumerate() {
        let out = dir.join(format!("out{n}"));
        let o = std::process::Command::new("timeout")
            .args(["--preserve-status", "-s", "INT", &format!("{delay}")])
            .arg(env!("CARGO_BIN_EXE_model-tool"))
            .args([
                "fit-batch",
                jobs.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
            ])
            .args(["--threads", "2", "--restarts", "0"])
            .output()
            .unwrap();
        let code = o.status.code();
        assert!(
            code == Some(130) || code == Some(0),
            "delay {delay}: exit {code:?}: {}",
            stderr(&o)
        );
        if code == Some(0) {
            finished += 1;
        }
        if !out.exists() {
            continue;
        }
        for entry in std::fs::read_dir(&out).unwrap() {
            let p = entry.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            assert!(!name.starts_with('.'), "delay {delay}: {name} left behind");
            if name == "summary.csv" {
                assert_eq!(
                    code,
                    Some(0),
                    "delay {delay}: a summary of an interrupted batch"
                );
                continue;
            }
            let record: serde_json::Value =
                serde_json::from_slice(&std::fs::read(p.join("job.json")).unwrap())
                    .unwrap_or_else(|_| panic!("delay {delay}: {name} has no record"));
            assert_eq!(record["status"], "fitted", "delay {delay}: {name}");
            for f in ["fitted.xml", "fit.json"] {
                assert!(p.join(f).is_file(), "delay {delay}: {name}/{f} missing");
            }
            let inner: Vec<String> = std::fs::read_dir(&p)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            assert!(
                inner.iter().all(|f| !f.starts_with('.')),
                "delay {delay}: {name}: {inner:?}"
            );
        }
    }
    assert!(finished < 7, "no run was interrupted");
}

/// A `starts` column gives its job `fit --starts`; the summary counts each job's starts and
/// what they leave undetermined.
#[test]
fn the_starts_column_reaches_its_fit_and_the_summary() {
    let dir = common::test_dir("fit-batch-starts");
    let jobs = jobs_table(&dir, 2);
    let table: String = std::fs::read_to_string(&jobs)
        .unwrap()
        .lines()
        .enumerate()
        .map(|(i, l)| {
            format!(
                "{l},{}\n",
                match i {
                    0 => "starts",
                    1 => "2",
                    _ => "",
                }
            )
        })
        .collect();
    std::fs::write(&jobs, table).unwrap();
    let out = dir.join("out");
    let o = batch(&[jobs.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let record = |s: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join(s).join("job.json")).unwrap())
            .unwrap()
    };
    let fit = |s: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join(s).join("fit.json")).unwrap())
            .unwrap()
    };
    let args = record("s01")["arguments"].clone();
    let args: Vec<&str> = args
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_str().unwrap())
        .collect();
    assert!(args.windows(2).any(|w| w == ["--starts", "2"]), "{args:?}");
    assert_eq!(fit("s01")["starts"]["count"], 2);
    assert_eq!(fit("s02")["starts"]["count"], 1);
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let rows: Vec<Vec<&str>> = summary.lines().map(|l| l.split(',').collect()).collect();
    let column = |name: &str| rows[0].iter().position(|c| *c == name).unwrap();
    let (starts, combinations) = (column("starts"), column("determined_combinations"));
    assert_eq!((rows[1][starts], rows[2][starts]), ("2", "1"));
    for (row, subject) in rows[1..].iter().zip(["s01", "s02"]) {
        let reported = fit(subject)["identifiability"]["determined_combinations"].clone();
        assert_eq!(row[combinations], reported.to_string(), "{summary}");
    }
}
