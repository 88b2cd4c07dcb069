//! `fit-batch`: many fits, one per row of a jobs table, on a thread pool (docs/cohorts.md).
//! Each job is `model-tool fit` run as a child process in a staged folder, so its outputs are
//! exactly the single fit's; the folder is committed whole when the job ends, with the job's
//! record written last.

use super::EXIT_USAGE;
use model_tool::format::jobs::{Job, read_jobs, shard};
use model_tool::output::Outputs;
use model_tool::report::batch::{Input, JobRecord, Status, figures, summary_csv};
use model_tool::report::provenance::sha256_hex;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The jobs: subject,model,targets[,seed][,starts][,exercises][,method]; relative paths are taken
    /// from the table's folder.
    #[arg(required_unless_present = "summarise")]
    jobs: Option<PathBuf>,
    /// The folder the jobs' folders and summary.csv go in (created if missing).
    #[arg(short, long, required_unless_present = "summarise")]
    output: Option<PathBuf>,
    /// Jobs run at once (default: the machine's cores).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    /// Run only the K-th of N slices of the jobs (every N-th job from the K-th, from 0), for a
    /// scheduler's job array; `--summarise` then writes the summary of all of them.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    shard: Option<(usize, usize)>,
    /// Rebuild OUTDIR/summary.csv from the jobs' records, running nothing.
    #[arg(long, value_name = "OUTDIR", conflicts_with_all = ["jobs", "output", "shard"])]
    summarise: Option<PathBuf>,
    /// `fit --seed` for the jobs without a seed.
    #[arg(long, default_value_t = model_tool::fit::Options::default().seed)]
    seed: u64,
    /// `fit --starts` for the jobs without their own.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    starts: Option<u16>,
    /// `fit --exercises` for the jobs without their own.
    #[arg(long)]
    exercises: Option<String>,
    /// `fit --method` for the jobs without their own.
    #[arg(long, value_enum)]
    method: Option<super::simulate::Method>,
    /// `fit --restarts`.
    #[arg(long)]
    restarts: Option<usize>,
    /// `fit --max-iterations`.
    #[arg(long)]
    max_iterations: Option<usize>,
    /// `fit --params`.
    #[arg(long)]
    params: Option<String>,
    /// `fit --gravity`.
    #[arg(long)]
    gravity: bool,
    /// `fit --allow-unconverged`.
    #[arg(long)]
    allow_unconverged: bool,
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("'{s}': expected K/N with 0 ≤ K < N, e.g. 0/4");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (k.parse().map_err(|_| bad())?, n.parse().map_err(|_| bad())?);
    if n == 0 || k >= n {
        return Err(bad());
    }
    Ok((k, n))
}

/// One job made ready: its inputs resolved and hashed, and the fit's arguments.
struct Ready {
    order: usize,
    subject: String,
    arguments: Vec<String>,
    model: Input,
    targets: Input,
}

/// A job's inputs resolved against the jobs table's folder (absolute, so that the fit's
/// recorded command runs from any folder) and hashed; the fit's arguments.
fn prepare(args: &Args, base: &Path, order: usize, job: &Job) -> Result<Ready, String> {
    let input = |path: &str| -> Result<Input, String> {
        let p = base.join(path);
        let absolute = std::fs::canonicalize(&p)
            .map_err(|e| format!("{}: error: cannot read: {e}", p.display()))?;
        let bytes = std::fs::read(&absolute)
            .map_err(|e| format!("{}: error: cannot read: {e}", p.display()))?;
        Ok(Input {
            path: absolute.display().to_string(),
            sha256: sha256_hex(&bytes),
        })
    };
    let (model, targets) = (input(&job.model)?, input(&job.targets)?);
    let mut a: Vec<String> = vec![
        "fit".into(),
        model.path.clone(),
        targets.path.clone(),
        "--format".into(),
        "json".into(),
        "-o".into(),
        "fitted.xml".into(),
        "--seed".into(),
        job.seed.unwrap_or(args.seed).to_string(),
    ];
    let method = job.method.clone().or_else(|| {
        args.method.map(|m| {
            model_tool::format::document::Method::from(m)
                .name()
                .to_string()
        })
    });
    let mut option = |name: &str, value: Option<String>| {
        if let Some(v) = value {
            a.push(name.into());
            a.push(v);
        }
    };
    option(
        "--exercises",
        job.exercises.clone().or(args.exercises.clone()),
    );
    option("--method", method);
    option(
        "--starts",
        job.starts.or(args.starts).map(|v| v.to_string()),
    );
    option("--restarts", args.restarts.map(|v| v.to_string()));
    option(
        "--max-iterations",
        args.max_iterations.map(|v| v.to_string()),
    );
    option("--params", args.params.clone());
    if args.gravity {
        a.push("--gravity".into());
    }
    if args.allow_unconverged {
        a.push("--allow-unconverged".into());
    }
    Ok(Ready {
        order,
        subject: job.subject.clone(),
        arguments: a,
        model,
        targets,
    })
}

/// The record of a job already done with these inputs and arguments, if its folder is complete.
fn done_before(folder: &Path, ready: &Ready) -> Option<JobRecord> {
    let record: JobRecord =
        serde_json::from_str(&std::fs::read_to_string(folder.join("job.json")).ok()?).ok()?;
    let same = record.arguments == ready.arguments
        && record.model == ready.model
        && record.targets == ready.targets
        && record.order == ready.order;
    let complete = match record.status {
        Status::Fitted => folder.join("fitted.xml").is_file() && folder.join("fit.json").is_file(),
        Status::Unconverged => folder.join("fit.json").is_file(),
        Status::Failed => false,
    };
    (same && complete).then_some(record)
}

/// The error lines of a failed fit's stderr (all of it if none is marked).
fn error_text(stderr: &[u8]) -> String {
    let text = String::from_utf8_lossy(stderr);
    let errors: Vec<&str> = text.lines().filter(|l| l.contains("error")).collect();
    if errors.is_empty() {
        text.trim().to_string()
    } else {
        errors.join("\n")
    }
}

/// Why a job left no outputs of its own.
enum Stopped {
    /// Its fit was stopped by a signal (the batch's interruption reaching it first): nothing of
    /// it is written, so a rerun does it again.
    Interrupted,
    /// It could not be run or committed; its folder holds the record of the failure.
    Failed(String),
}

/// Whether a fit ended by a signal: killed, or stopped by SIGINT/SIGTERM (exit 130).
fn interrupted(status: &std::process::ExitStatus) -> bool {
    status.code().is_none_or(|c| c == 130)
}

/// Runs one job in a staged folder and commits it: the fit's outputs and the job's record. The
/// fit runs its exercises and starts on `cores` threads (its outputs do not depend on how many).
fn run_job(outdir: &Path, ready: &Ready, cores: usize) -> Result<JobRecord, Stopped> {
    let exe = std::env::current_exe()
        .map_err(|e| Stopped::Failed(format!("cannot find model-tool: {e}")))?;
    let mut command = std::process::Command::new(exe);
    command
        .args(&ready.arguments)
        .env("RAYON_NUM_THREADS", cores.to_string());
    let started = std::time::Instant::now();
    let mut outputs = Outputs::new(&[]);
    let mut record = None;
    outputs
        .stage_directory_by(&outdir.join(&ready.subject), &mut command, |folder, out| {
            if interrupted(&out.status) {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::Interrupted,
                    "the fit was interrupted",
                ));
            }
            let json: Option<serde_json::Value> = serde_json::from_slice(&out.stdout).ok();
            let f = json.as_ref().map(figures).unwrap_or_default();
            let converged = f.converged;
            let unconverged = i32::from(super::fit::EXIT_UNCONVERGED);
            let status = match (out.status.code(), converged) {
                (Some(0), Some(true)) => Status::Fitted,
                (Some(c), Some(false)) if c == 0 || c == unconverged => Status::Unconverged,
                _ => Status::Failed,
            };
            if status != Status::Failed {
                std::fs::write(folder.join("fit.json"), &out.stdout)?;
            } else {
                // A failed fit leaves no model: only its record.
                let _ = std::fs::remove_file(folder.join("fitted.xml"));
            }
            let r = JobRecord {
                subject: ready.subject.clone(),
                order: ready.order,
                status,
                arguments: ready.arguments.clone(),
                model: ready.model.clone(),
                targets: ready.targets.clone(),
                initial_total_abs_error_pct: f.initial_total_abs_error_pct,
                total_abs_error_pct: f.total_abs_error_pct,
                converged,
                on_bound: f.on_bound,
                iterations: f.iterations,
                starts: f.starts,
                not_determined: f.not_determined,
                determined_combinations: f.determined_combinations,
                seconds: started.elapsed().as_secs_f64(),
                error: (status == Status::Failed).then(|| error_text(&out.stderr)),
            };
            let text = serde_json::to_string_pretty(&r).map_err(std::io::Error::other)?;
            std::fs::write(folder.join("job.json"), text + "\n")?;
            record = Some(r);
            Ok(())
        })
        .map_err(|e| match e {
            model_tool::output::OutputError::Write { source, .. }
                if source.kind() == std::io::ErrorKind::Interrupted =>
            {
                Stopped::Interrupted
            }
            e => Stopped::Failed(format!("error: {e}")),
        })?;
    outputs
        .commit()
        .map_err(|e| Stopped::Failed(format!("error: {e}")))?;
    record.ok_or_else(|| Stopped::Failed("error: the job's record was not written".into()))
}

/// Every job record under `outdir`, in the jobs table's order.
fn records(outdir: &Path) -> Result<Vec<JobRecord>, String> {
    let entries = std::fs::read_dir(outdir)
        .map_err(|e| format!("{}: error: cannot read: {e}", outdir.display()))?;
    let mut out = Vec::new();
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let file = entry.path().join("job.json");
        if name.starts_with('.') || !file.is_file() {
            continue;
        }
        let text = std::fs::read_to_string(&file)
            .map_err(|e| format!("{}: error: cannot read: {e}", file.display()))?;
        let record: JobRecord = serde_json::from_str(&text)
            .map_err(|e| format!("{}: error: not a job record: {e}", file.display()))?;
        out.push(record);
    }
    out.sort_by_key(|r| r.order);
    Ok(out)
}

/// Writes OUTDIR/summary.csv; the exit code says whether every job fitted.
fn write_summary(outdir: &Path, records: &[JobRecord]) -> ExitCode {
    let path = outdir.join("summary.csv");
    if let Err(e) = model_tool::output::write_atomic(&path, summary_csv(records).as_bytes()) {
        eprintln!("error: {e}");
        return ExitCode::from(EXIT_USAGE);
    }
    eprintln!("wrote {}", path.display());
    let failed = records
        .iter()
        .filter(|r| r.status != Status::Fitted)
        .count();
    if failed == 0 {
        ExitCode::SUCCESS
    } else {
        eprintln!(
            "{failed} of {} jobs did not fit: see {}",
            records.len(),
            path.display()
        );
        ExitCode::from(1)
    }
}

pub fn run(args: Args) -> ExitCode {
    if let Some(outdir) = &args.summarise {
        return match records(outdir) {
            Ok(r) => write_summary(outdir, &r),
            Err(e) => {
                eprintln!("{e}");
                ExitCode::from(EXIT_USAGE)
            }
        };
    }
    let (Some(jobs_path), Some(outdir)) = (&args.jobs, &args.output) else {
        unreachable!("clap requires both without --summarise");
    };
    let (jobs, source) = match super::read_table_file(jobs_path, read_jobs) {
        Ok(j) => j,
        Err(code) => return code,
    };
    if let Err(code) = super::outputs(&[jobs_path], &[], &[outdir]) {
        return code;
    }
    // Shards of one batch start together: another may create the folder between a check and
    // the creation, which is as good.
    match std::fs::create_dir(outdir) {
        Err(e) if !(e.kind() == std::io::ErrorKind::AlreadyExists && outdir.is_dir()) => {
            eprintln!("{}: error: cannot create: {e}", outdir.display());
            return ExitCode::from(EXIT_USAGE);
        }
        _ => {}
    }
    let base = jobs_path.parent().unwrap_or(Path::new("."));
    let (k, n) = args.shard.unwrap_or((0, 1));
    let mine = shard(&jobs, k, n);
    let threads = args.threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        usize::from,
    );
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: cannot start {threads} threads: {e}");
            return ExitCode::from(EXIT_USAGE);
        }
    };
    // The jobs running at once share the cores (rayon's count: the machine's, or
    // RAYON_NUM_THREADS) for their exercises and starts.
    let cores = rayon::current_num_threads();
    let cores_each = (cores / threads).max(1);
    let bar = progress_bar(mine.len());
    let failed = std::sync::atomic::AtomicUsize::new(0);
    // Each thread takes the next job in the table's order when it is free (list scheduling):
    // a pool's halving split could leave one thread the long jobs at the end.
    let one = |&(order, job): &(usize, &Job)| -> JobRecord {
        let folder = outdir.join(&job.subject);
        let at = |e: String| {
            let (line, _) = source.line_col(job.at);
            format!("{}:{line}: job '{}': {e}", jobs_path.display(), job.subject)
        };
        let record = match prepare(&args, base, order, job).map_err(|e| Stopped::Failed(at(e))) {
            Ok(ready) => match done_before(&folder, &ready) {
                Some(r) => {
                    eprintln!("{}: done before with these inputs; kept", job.subject);
                    Ok(r)
                }
                None => run_job(outdir, &ready, cores_each),
            },
            Err(e) => Err(e),
        };
        let record = record.unwrap_or_else(|stopped| {
            let error = match stopped {
                Stopped::Interrupted => {
                    return failed_record(order, job, "the fit was interrupted".into());
                }
                Stopped::Failed(e) => e,
            };
            let r = failed_record(order, job, error);
            // Its folder holds its record, for --summarise.
            let text = serde_json::to_string_pretty(&r).unwrap_or_default() + "\n";
            let mut outputs = Outputs::new(&[]);
            if outputs
                .stage_directory(&folder, &[("job.json".into(), text)])
                .and_then(|()| outputs.commit().map(|_| ()))
                .is_err()
            {
                eprintln!("{}: cannot write the job's record", folder.display());
            }
            r
        });
        if record.status != Status::Fitted {
            failed.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        if let Some(bar) = &bar {
            bar.inc(1);
            bar.set_message(format!(
                "{} not fitted",
                failed.load(std::sync::atomic::Ordering::Relaxed)
            ));
        }
        record
    };
    let next = std::sync::atomic::AtomicUsize::new(0);
    let slots: Vec<std::sync::Mutex<Option<JobRecord>>> =
        mine.iter().map(|_| std::sync::Mutex::new(None)).collect();
    pool.scope(|s| {
        for _ in 0..threads {
            s.spawn(|_| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(item) = mine.get(i) else { break };
                    let record = one(item);
                    *slots[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(record);
                }
            });
        }
    });
    let results: Vec<JobRecord> = slots
        .into_iter()
        .filter_map(|s| s.into_inner().unwrap_or_else(|e| e.into_inner()))
        .collect();
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    for r in results.iter().filter(|r| r.status == Status::Failed) {
        eprintln!(
            "{}: failed: {}",
            r.subject,
            r.error.as_deref().unwrap_or("")
        );
    }
    if args.shard.is_some() {
        let not_fitted = results
            .iter()
            .filter(|r| r.status != Status::Fitted)
            .count();
        eprintln!(
            "shard {k}/{n}: {} jobs, {not_fitted} not fitted; when every shard is done, `model-tool fit-batch --summarise {}` writes the summary",
            results.len(),
            outdir.display()
        );
        return if not_fitted == 0 {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(1)
        };
    }
    write_summary(outdir, &results)
}

/// The record of a job that could not be started or committed.
fn failed_record(order: usize, job: &Job, error: String) -> JobRecord {
    let unread = |path: &str| Input {
        path: path.to_string(),
        sha256: String::new(),
    };
    JobRecord {
        subject: job.subject.clone(),
        order,
        status: Status::Failed,
        arguments: Vec::new(),
        model: unread(&job.model),
        targets: unread(&job.targets),
        initial_total_abs_error_pct: None,
        total_abs_error_pct: None,
        converged: None,
        on_bound: None,
        iterations: None,
        starts: None,
        not_determined: None,
        determined_combinations: None,
        seconds: 0.0,
        error: Some(error),
    }
}

/// A bar on stderr counting the jobs done, with the failures and an ETA, when stderr is a
/// terminal.
fn progress_bar(jobs: usize) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(jobs as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "fit-batch {bar:30} {pos}/{len} jobs, {msg} [{elapsed}, ETA {eta}]",
    ) {
        bar.set_style(style);
    }
    Some(bar)
}
