//! Writing a command's outputs all or nothing.
//!
//! Every output is checked before any work (`Outputs::check_file`, `check_directory`): it may not
//! be one of the command's inputs (the same file after resolving links, or the same device and
//! inode), and its folder must exist and take a file. The outputs are then staged in temporary
//! files and folders beside their targets and committed together (`Outputs::commit`): each is
//! renamed into place, a replaced one kept aside until all are in, so a failure part way puts
//! every pre-existing file back. A staged output that is not committed is removed when the
//! `Outputs` is dropped, and by `remove_staged_and_exit` (the command line's SIGINT/SIGTERM
//! handler), which stops any child process filling a staged folder and waits for a staging or
//! commit under way to finish, so an interrupted command leaves its outputs complete or absent
//! and no temporary file behind.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Temporary files and folders staged and not yet committed or removed, for
/// `remove_staged_and_exit`. Held while an output is staged and for the whole of a commit.
static STAGED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Child processes filling staged folders (`Outputs::stage_directory_by`), each with its key:
/// `remove_staged_and_exit` stops them before it removes their folders.
static CHILDREN: Mutex<Vec<(usize, std::process::Child)>> = Mutex::new(Vec::new());
static NEXT_CHILD: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error(
        "{output}: is the input {input}; choose another output file (only `fit --in-place` replaces its model)"
    )]
    IsInput { output: PathBuf, input: PathBuf },
    #[error("{0}: the folder it goes in does not exist")]
    NoFolder(PathBuf),
    #[error("{path}: cannot write there: {source}")]
    NotWritable {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: is a folder; expected a file name")]
    IsFolder { path: PathBuf },
    #[error("{path}: exists and is not a folder")]
    NotAFolder { path: PathBuf },
    #[error("{path}: cannot write: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// A staged output: its temporary path and where it goes.
#[derive(Debug)]
struct Staged {
    temporary: PathBuf,
    target: PathBuf,
}

/// One command's outputs, checked against its inputs, staged, then committed together.
#[derive(Debug)]
pub struct Outputs {
    inputs: Vec<PathBuf>,
    /// An input that may be replaced (`fit --in-place`'s model).
    replaceable: Option<PathBuf>,
    staged: Vec<Staged>,
}

fn lock() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    STAGED.lock().unwrap_or_else(|e| e.into_inner())
}

fn children() -> std::sync::MutexGuard<'static, Vec<(usize, std::process::Child)>> {
    CHILDREN.lock().unwrap_or_else(|e| e.into_inner())
}

/// Runs `command` to its end with its output captured, registered so that an interruption
/// stops it first. It is polled rather than waited on, so the register is never held for long.
fn run_registered(command: &mut std::process::Command) -> std::io::Result<std::process::Output> {
    use std::io::Read;
    use std::process::Stdio;
    command
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let key = NEXT_CHILD.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let (stdout, stderr) = {
        // Spawned under the register's lock, so an interruption cannot miss it.
        let mut register = children();
        let mut child = command.spawn()?;
        let drain = |pipe: Option<Box<dyn Read + Send>>| {
            std::thread::spawn(move || {
                let mut bytes = Vec::new();
                if let Some(mut p) = pipe {
                    let _ = p.read_to_end(&mut bytes);
                }
                bytes
            })
        };
        let out = drain(
            child
                .stdout
                .take()
                .map(|p| Box::new(p) as Box<dyn Read + Send>),
        );
        let err = drain(
            child
                .stderr
                .take()
                .map(|p| Box::new(p) as Box<dyn Read + Send>),
        );
        register.push((key, child));
        (out, err)
    };
    let status = loop {
        {
            let mut register = children();
            let Some(i) = register.iter().position(|(k, _)| *k == key) else {
                return Err(std::io::Error::other("the child process was stopped"));
            };
            if let Some(status) = register[i].1.try_wait()? {
                register.remove(i);
                break status;
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    Ok(std::process::Output {
        status,
        stdout: stdout.join().unwrap_or_default(),
        stderr: stderr.join().unwrap_or_default(),
    })
}

/// The file `path` names, links resolved; for a path that does not exist yet, its folder's
/// resolved path with the name.
fn resolved(path: &Path) -> Option<PathBuf> {
    if let Ok(p) = std::fs::canonicalize(path) {
        return Some(p);
    }
    let name = path.file_name()?;
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    Some(std::fs::canonicalize(folder).ok()?.join(name))
}

/// Whether two paths are the same file: equal once resolved, or the same device and inode.
fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    if let (Some(x), Some(y)) = (resolved(a), resolved(b))
        && x == y
    {
        return true;
    }
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
        _ => false,
    }
}

/// A hidden name beside `target`: `.<name>.<kind>-<pid>-<n>` (`tmp` for a staged output, `old`
/// for a replaced one kept aside).
fn beside(target: &Path, kind: &str, n: usize) -> PathBuf {
    let name = target
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    target.with_file_name(format!(".{name}.{kind}-{}-{n}", std::process::id()))
}

/// Writes `bytes` to a new file at `path`, flushed to disk.
fn write_new(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = std::fs::File::create(path)?;
    f.write_all(bytes)?;
    f.sync_all()
}

fn remove(path: &Path) {
    if path.is_dir() {
        let _ = std::fs::remove_dir_all(path);
    } else {
        let _ = std::fs::remove_file(path);
    }
}

impl Outputs {
    /// Outputs for a command that reads `inputs`.
    pub fn new(inputs: &[&Path]) -> Self {
        Outputs {
            inputs: inputs.iter().map(|p| p.to_path_buf()).collect(),
            replaceable: None,
            staged: Vec::new(),
        }
    }

    /// Lets `input` be replaced by an output (`fit --in-place`).
    pub fn replacing(mut self, input: &Path) -> Self {
        self.replaceable = Some(input.to_path_buf());
        self
    }

    fn check_not_input(&self, output: &Path) -> Result<(), OutputError> {
        for input in &self.inputs {
            let allowed = self.replaceable.as_deref() == Some(input.as_path());
            if !allowed && same_file(output, input) {
                return Err(OutputError::IsInput {
                    output: output.to_path_buf(),
                    input: input.clone(),
                });
            }
        }
        Ok(())
    }

    /// Checks that a file may be written at `path` (not an input, its folder there and taking
    /// a file); returns where it will be written: through a link to the file it names.
    pub fn check_file(&self, path: &Path) -> Result<PathBuf, OutputError> {
        self.check_not_input(path)?;
        if path.is_dir() {
            return Err(OutputError::IsFolder {
                path: path.to_path_buf(),
            });
        }
        let target = resolved(path).ok_or_else(|| OutputError::NoFolder(path.to_path_buf()))?;
        let probe = beside(&target, "tmp", usize::MAX);
        // Under the lock, so an interruption waits until the probe is gone.
        let _live = lock();
        write_new(&probe, b"").map_err(|source| OutputError::NotWritable {
            path: path.to_path_buf(),
            source,
        })?;
        let _ = std::fs::remove_file(&probe);
        Ok(target)
    }

    /// Checks that a folder of files may be written at `path` (created if missing, replaced
    /// whole if there); returns its resolved path.
    pub fn check_directory(&self, path: &Path) -> Result<PathBuf, OutputError> {
        self.check_not_input(path)?;
        for input in &self.inputs {
            if let (Some(d), Some(i)) = (resolved(path), resolved(input))
                && i.starts_with(&d)
            {
                return Err(OutputError::IsInput {
                    output: path.to_path_buf(),
                    input: input.clone(),
                });
            }
        }
        if path.exists() && !path.is_dir() {
            return Err(OutputError::NotAFolder {
                path: path.to_path_buf(),
            });
        }
        let target = resolved(path).ok_or_else(|| OutputError::NoFolder(path.to_path_buf()))?;
        let probe = beside(&target, "tmp", usize::MAX);
        // Under the lock, so an interruption waits until the probe is gone.
        let _live = lock();
        std::fs::create_dir(&probe).map_err(|source| OutputError::NotWritable {
            path: path.to_path_buf(),
            source,
        })?;
        let _ = std::fs::remove_dir(&probe);
        Ok(target)
    }

    /// Stages `bytes` for the file at `path` (checked first).
    pub fn stage_file(&mut self, path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
        let target = self.check_file(path)?;
        self.stage(path, target, |temporary| write_new(temporary, bytes))
    }

    /// Stages a folder at `path` holding `files` (name, contents), in the order given.
    pub fn stage_directory(
        &mut self,
        path: &Path,
        files: &[(String, String)],
    ) -> Result<(), OutputError> {
        let target = self.check_directory(path)?;
        self.stage(path, target, |temporary| {
            std::fs::create_dir(temporary)?;
            for (name, text) in files {
                write_new(&temporary.join(name), text.as_bytes())?;
            }
            Ok(())
        })
    }

    /// Stages a folder at `path` (checked first) filled by `command`, run to its end with the
    /// folder as its working directory and its output captured, then by `finish` (given the
    /// folder and that output). An interruption stops the command and removes the folder.
    pub fn stage_directory_by(
        &mut self,
        path: &Path,
        command: &mut std::process::Command,
        finish: impl FnOnce(&Path, &std::process::Output) -> std::io::Result<()>,
    ) -> Result<std::process::Output, OutputError> {
        let target = self.check_directory(path)?;
        let temporary = beside(&target, "tmp", self.staged.len());
        let failed = |source| OutputError::Write {
            path: path.to_path_buf(),
            source,
        };
        {
            let mut live = lock();
            live.push(temporary.clone());
            self.staged.push(Staged {
                temporary: temporary.clone(),
                target,
            });
            std::fs::create_dir(&temporary).map_err(failed)?;
        }
        let output = run_registered(command.current_dir(&temporary)).map_err(failed)?;
        // Under the lock, so an interruption removes the folder whole.
        let _live = lock();
        finish(&temporary, &output).map_err(failed)?;
        Ok(output)
    }

    /// Registers a temporary beside `target` and makes it with `write`, both under the lock, so
    /// an interruption removes it whole.
    fn stage(
        &mut self,
        path: &Path,
        target: PathBuf,
        write: impl FnOnce(&Path) -> std::io::Result<()>,
    ) -> Result<(), OutputError> {
        let temporary = beside(&target, "tmp", self.staged.len());
        let mut live = lock();
        live.push(temporary.clone());
        self.staged.push(Staged {
            temporary: temporary.clone(),
            target,
        });
        write(&temporary).map_err(|source| OutputError::Write {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Moves every staged output into place, or none: a target that existed is kept aside
    /// until all are in, and put back if one fails. Returns the paths written, in order.
    pub fn commit(mut self) -> Result<Vec<PathBuf>, OutputError> {
        let mut live = lock();
        let staged = std::mem::take(&mut self.staged);
        let mut done: Vec<(&Staged, Option<PathBuf>)> = Vec::new();
        let mut failure = None;
        for (n, s) in staged.iter().enumerate() {
            let aside = s.target.exists().then(|| beside(&s.target, "old", n));
            let result = (|| {
                if let Some(a) = &aside {
                    std::fs::rename(&s.target, a)?;
                }
                std::fs::rename(&s.temporary, &s.target)
            })();
            match result {
                Ok(()) => done.push((s, aside)),
                Err(source) => {
                    if let Some(a) = &aside
                        && !s.target.exists()
                    {
                        let _ = std::fs::rename(a, &s.target);
                    }
                    failure = Some(OutputError::Write {
                        path: s.target.clone(),
                        source,
                    });
                    break;
                }
            }
        }
        if failure.is_some() {
            // Put back what was replaced; drop what was staged.
            for (s, aside) in done.iter().rev() {
                remove(&s.target);
                if let Some(a) = aside {
                    let _ = std::fs::rename(a, &s.target);
                }
            }
            for s in &staged {
                remove(&s.temporary);
            }
        } else {
            for (_, aside) in &done {
                if let Some(a) = aside {
                    remove(a);
                }
            }
        }
        live.retain(|p| !staged.iter().any(|s| &s.temporary == p));
        match failure {
            Some(e) => Err(e),
            None => Ok(staged.into_iter().map(|s| s.target).collect()),
        }
    }
}

impl Drop for Outputs {
    fn drop(&mut self) {
        if self.staged.is_empty() {
            return;
        }
        let mut live = lock();
        for s in &self.staged {
            remove(&s.temporary);
            live.retain(|p| p != &s.temporary);
        }
    }
}

/// Removes every staged output not yet committed and exits with `code` (for a signal handler).
/// It waits for a staging or a commit under way to finish, and exits still holding the lock, so
/// nothing is staged or committed after it.
pub fn remove_staged_and_exit(code: i32) -> ! {
    // Child processes first, so that none writes into a folder after it is removed.
    let mut register = children();
    for (_, child) in register.iter_mut() {
        let _ = child.kill();
        let _ = child.wait();
    }
    let mut live = lock();
    for p in live.drain(..) {
        remove(&p);
    }
    std::process::exit(code)
}

/// Writes `bytes` to `path` via a temporary file in the same directory and a rename, so a
/// reader never sees a partial file and a failed write leaves the old file untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let mut outputs = Outputs::new(&[]);
    outputs.stage_file(path, bytes)?;
    outputs.commit().map(|_| ())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("model-tool-out-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn names(d: &Path) -> Vec<String> {
        let mut n: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        n.sort();
        n
    }

    #[test]
    fn writes_whole_files_and_leaves_no_temporary() {
        let d = dir("atomic");
        let target = d.join("out.txt");
        write_atomic(&target, b"one").unwrap();
        write_atomic(&target, b"two").unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "two");
        assert_eq!(names(&d), ["out.txt"]);
        // A directory that does not exist fails and creates nothing.
        assert!(write_atomic(&d.join("missing/out.txt"), b"x").is_err());
        assert_eq!(names(&d), ["out.txt"]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn an_input_is_never_an_output_even_through_a_link() {
        let d = dir("input");
        let input = d.join("model.xml");
        std::fs::write(&input, "model").unwrap();
        let link = d.join("link.xml");
        std::os::unix::fs::symlink(&input, &link).unwrap();
        let outputs = Outputs::new(&[&input]);
        assert!(matches!(
            outputs.check_file(&input),
            Err(OutputError::IsInput { .. })
        ));
        assert!(matches!(
            outputs.check_file(&link),
            Err(OutputError::IsInput { .. })
        ));
        assert!(matches!(
            outputs.check_file(&d.join("./model.xml")),
            Err(OutputError::IsInput { .. })
        ));
        assert!(outputs.check_file(&d.join("other.xml")).is_ok());
        // The one exception writes through the link to the file it names.
        let mut replacing = Outputs::new(&[&link]).replacing(&link);
        replacing.stage_file(&link, b"fitted").unwrap();
        assert_eq!(replacing.commit().unwrap(), [input.canonicalize().unwrap()]);
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read_to_string(&input).unwrap(), "fitted");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn uncommitted_outputs_leave_nothing_and_committed_ones_replace_together() {
        let d = dir("commit");
        let file = d.join("a.txt");
        std::fs::write(&file, "old").unwrap();
        {
            let mut outputs = Outputs::new(&[]);
            outputs.stage_file(&file, b"new").unwrap();
            outputs
                .stage_directory(&d.join("report"), &[("index.html".into(), "x".into())])
                .unwrap();
        }
        assert_eq!(names(&d), ["a.txt"]);
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "old");
        let mut outputs = Outputs::new(&[]);
        outputs.stage_file(&file, b"new").unwrap();
        outputs
            .stage_directory(&d.join("report"), &[("index.html".into(), "x".into())])
            .unwrap();
        outputs.commit().unwrap();
        assert_eq!(names(&d), ["a.txt", "report"]);
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "new");
        assert_eq!(names(&d.join("report")), ["index.html"]);
        // A second report replaces the first whole.
        let mut outputs = Outputs::new(&[]);
        outputs
            .stage_directory(&d.join("report"), &[("other.svg".into(), "y".into())])
            .unwrap();
        outputs.commit().unwrap();
        assert_eq!(names(&d.join("report")), ["other.svg"]);
        assert_eq!(names(&d), ["a.txt", "report"]);
        std::fs::remove_dir_all(&d).unwrap();
    }
}
