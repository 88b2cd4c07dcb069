//! The native module of the `model_tool` Python package: the library the command line uses,
//! with Python values in and out. `model_tool/__init__.py` turns targets and poses given as rows
//! into the CSV text read here, and the JSON text returned here into dicts.
//!
//! Every failure is a Python exception (`ModelError` with the positioned diagnostics, `OSError`,
//! `ValueError`); the long calls run without the GIL, and `fit` stops cleanly on Ctrl-C.

use model_tool::diagnostic::{
    Diagnostic as Problem, Diagnostics, Located, Severity, SourceFile, Span,
};
use model_tool::fit::{Fit, Interrupt, Options, Progress};
use model_tool::format::document::Method;
use model_tool::format::targets::{Target, read_targets};
use model_tool::model::MuscleParameter;
use model_tool::report::provenance::{Provenance, fit_options};
use model_tool::report::simulation::pretty;
use model_tool::simulation::{Simulation, SimulationError};
use model_tool::static_simulation::StaticSimulation;
use numpy::PyArray;
use numpy::ndarray::{Array1, Array2, Array3};
use pyo3::exceptions::{PyException, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

pyo3::create_exception!(
    model_tool,
    ModelError,
    PyException,
    "A model, targets or poses the tool cannot use, or a run that failed; `diagnostics` lists \
     every problem with its file, line and column."
);

/// One problem found in a file, as `model-tool validate` prints it.
#[pyclass(frozen, get_all, module = "model_tool")]
#[derive(Clone)]
struct Diagnostic {
    file: String,
    line: usize,
    column: usize,
    /// `"error"` or `"warning"`.
    severity: String,
    message: String,
}

#[pymethods]
impl Diagnostic {
    fn __str__(&self) -> String {
        format!(
            "{}:{}:{}: {}: {}",
            self.file, self.line, self.column, self.severity, self.message
        )
    }

    fn __repr__(&self) -> String {
        format!("<Diagnostic {}>", self.__str__())
    }
}

impl From<&Located> for Diagnostic {
    fn from(l: &Located) -> Self {
        Diagnostic {
            file: l.file.clone(),
            line: l.line,
            column: l.column,
            severity: l.severity.to_string(),
            message: l.message.clone(),
        }
    }
}

/// A `ModelError` whose message is every diagnostic's line, carrying them as `diagnostics`.
fn model_error(py: Python<'_>, summary: &str, located: &[Located]) -> PyErr {
    let mut message = summary.to_string();
    for l in located {
        message.push('\n');
        message.push_str(&l.to_string());
    }
    let err = ModelError::new_err(message);
    let list: Vec<Diagnostic> = located.iter().map(Diagnostic::from).collect();
    if let Ok(list) = list.into_pyobject(py) {
        let _ = err.value(py).setattr("diagnostics", list);
    }
    err
}

fn read_text(path: &str) -> PyResult<String> {
    std::fs::read_to_string(path)
        .map_err(|e| PyOSError::new_err(format!("{path}: cannot read: {e}")))
}

/// A loaded, valid model.
#[pyclass(frozen, module = "model_tool")]
struct Model {
    /// The file it was read from.
    path: String,
    text: String,
    model: model_tool::model::Model,
    /// What validation found (warnings only: a model with errors does not load).
    located: Vec<Located>,
}

#[pymethods]
impl Model {
    /// Every problem `model-tool validate` reports for the file (warnings; errors stop `load`).
    fn validate(&self) -> Vec<Diagnostic> {
        self.located.iter().map(Diagnostic::from).collect()
    }

    /// The file it was read from.
    #[getter]
    fn path(&self) -> &str {
        &self.path
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> &str {
        &self.model.name
    }

    /// The muscles' names, in the file's order.
    #[getter]
    fn muscles(&self) -> Vec<String> {
        self.model.muscles.iter().map(|m| m.name.clone()).collect()
    }

    /// The coordinates' names, in the file's order.
    #[getter]
    fn coordinates(&self) -> Vec<String> {
        self.model
            .coordinates
            .iter()
            .map(|c| c.name.clone())
            .collect()
    }

    /// The protocols' names.
    #[getter]
    fn protocols(&self) -> Vec<String> {
        self.model
            .protocols
            .iter()
            .map(|p| p.name.clone())
            .collect()
    }

    /// The model file's text.
    #[getter]
    fn text(&self) -> &str {
        &self.text
    }

    fn __repr__(&self) -> String {
        format!(
            "<Model '{}' from {}: {} muscles, {} coordinates>",
            self.model.name,
            self.path,
            self.model.muscles.len(),
            self.model.coordinates.len()
        )
    }
}

/// Reads and checks a model file; `ModelError` with every problem when it is not valid.
#[pyfunction]
fn load(py: Python<'_>, path: PathBuf) -> PyResult<Model> {
    let name = path.display().to_string();
    let text = read_text(&name)?;
    let loaded = model_tool::load_model_text(&name, text.clone());
    let located = loaded.located();
    match loaded.model {
        Some(model) => Ok(Model {
            path: name,
            text,
            model,
            located,
        }),
        None => Err(model_error(
            py,
            &format!("{name}: not a valid model"),
            &located,
        )),
    }
}

/// Every problem of a model file, as `model-tool validate` reports them; an empty list for a
/// clean file. Raises only when the file cannot be read.
#[pyfunction]
fn validate(path: PathBuf) -> PyResult<Vec<Diagnostic>> {
    let name = path.display().to_string();
    let text = read_text(&name)?;
    let loaded = model_tool::load_model_text(&name, text);
    Ok(loaded.located().iter().map(Diagnostic::from).collect())
}

/// A table (targets or poses): the file `name`, or `text` labelled `name`.
fn table(name: &str, text: Option<String>) -> PyResult<SourceFile> {
    let text = match text {
        Some(t) => t,
        None => read_text(name)?,
    };
    Ok(SourceFile::new(name, text))
}

/// What `read` makes of the table `source` (`what` it is, for the message), or `ModelError`
/// with its problems; a warning alone does not stop it, as on the command line.
fn read_table<T>(
    py: Python<'_>,
    source: &SourceFile,
    what: &str,
    read: impl FnOnce(&SourceFile, &mut Diagnostics) -> Option<T>,
) -> PyResult<T> {
    let mut diags = Diagnostics::default();
    let read = read(source, &mut diags);
    let located: Vec<Located> = diags
        .into_sorted()
        .iter()
        .map(|d| source.locate(d))
        .collect();
    let has_errors = located
        .iter()
        .any(|l| matches!(l.severity, Severity::Error));
    match read {
        Some(t) if !has_errors => Ok(t),
        _ => Err(model_error(
            py,
            &format!("{}: not a valid {what}", source.name),
            &located,
        )),
    }
}

/// The targets of `source` for `model`.
fn targets(py: Python<'_>, model: &Model, source: &SourceFile) -> PyResult<Vec<Target>> {
    let protocols: Vec<&str> = model
        .model
        .protocols
        .iter()
        .map(|p| p.name.as_str())
        .collect();
    read_table(py, source, "targets table", |s, d| {
        read_targets(s, &protocols, d)
    })
}

fn method(
    py: Python<'_>,
    model: &Model,
    targets: &[Target],
    chosen: Option<&str>,
) -> PyResult<Method> {
    // The format's own keyword reading, as for a protocol's `method` attribute.
    let chosen = chosen
        .map(|m| {
            use model_tool::format::value::Value;
            Method::parse(m).map_err(|(why, _)| {
                PyValueError::new_err(format!("method: expected {}; {why}", Method::EXPECTED))
            })
        })
        .transpose()?;
    model_tool::simulation::method_of(&model.model, targets, chosen).map_err(|e| {
        model_error(
            py,
            &format!("{}: {e}; choose one with method=", model.path),
            &[],
        )
    })
}

/// A run's failure as `ModelError`, placed at the targets row of the exercise it is about.
fn run_error(
    py: Python<'_>,
    model: &Model,
    source: &SourceFile,
    targets: &[Target],
    e: &SimulationError,
) -> PyErr {
    if matches!(e, SimulationError::Interrupted) {
        return pyo3::exceptions::PyKeyboardInterrupt::new_err("the fit was interrupted");
    }
    let row = match e {
        SimulationError::Exercise(x) => targets.iter().find(|t| t.exercise == x.exercise()),
        _ => None,
    };
    let located = row.map(|t| {
        source.locate(&Problem::error(
            Span::at(t.at),
            format!("{e} (model {})", model.path),
        ))
    });
    model_error(py, &format!("{}: {e}", model.path), located.as_slice())
}

fn provenance(
    call: Vec<String>,
    options: serde_json::Value,
    model: &Model,
    targets: &SourceFile,
) -> Provenance {
    Provenance::of(
        call,
        options,
        &[
            (&model.path, model.text.as_bytes()),
            (&targets.name, targets.text.as_bytes()),
        ],
    )
}

/// `model-tool simulate --format json`, as JSON text.
#[pyfunction]
#[pyo3(signature = (model, targets, targets_text, method=None, gravity=false))]
fn simulate(
    py: Python<'_>,
    model: &Model,
    targets: &str,
    targets_text: Option<String>,
    method: Option<&str>,
    gravity: bool,
) -> PyResult<String> {
    let source = table(targets, targets_text)?;
    let list = self::targets(py, model, &source)?;
    let chosen = self::method(py, model, &list, method)?;
    let name = chosen.name();
    let call = vec![
        "model_tool.simulate".to_string(),
        model.path.clone(),
        source.name.clone(),
        format!("method={name}"),
        format!("gravity={gravity}"),
    ];
    let options = serde_json::json!({ "gravity": gravity, "method": name });
    let json = py.detach(|| match chosen {
        Method::Thesis => Simulation::run(&model.model, &list, gravity)
            .map(|s| model_tool::report::simulation::to_json_value(&model.model, &s)),
        Method::Static => StaticSimulation::run(&model.model, &list, gravity)
            .map(|s| model_tool::report::statics::to_json_value(&model.model, &s)),
    });
    let mut json = json.map_err(|e| run_error(py, model, &source, &list, &e))?;
    provenance(call, options, model, &source).add_to(&mut json);
    Ok(pretty(&json))
}

/// A finished fit: its results as `model-tool fit --format json` gives them, and the fitted
/// model's text (the model file with only the fitted numbers changed).
#[pyclass(frozen, module = "model_tool")]
struct FitResult {
    json: String,
    fitted_text: String,
    converged: bool,
    total_abs_error_pct: f64,
}

#[pymethods]
impl FitResult {
    /// The fit's results, as the JSON text of `model-tool fit --format json`.
    #[getter]
    fn json(&self) -> &str {
        &self.json
    }

    /// The fit's results as a dict (the JSON of `model-tool fit --format json`).
    #[getter]
    fn result<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (&self.json,))
    }

    /// The fitted model file's text.
    #[getter]
    fn text(&self) -> &str {
        &self.fitted_text
    }

    /// Whether the solver converged.
    #[getter]
    fn converged(&self) -> bool {
        self.converged
    }

    /// Σ|error| over the fitted exercises, %.
    #[getter]
    fn total_abs_error_pct(&self) -> f64 {
        self.total_abs_error_pct
    }

    /// Writes the fitted model to `path` atomically (a temporary file renamed into place). A
    /// fit that did not converge is written only with `allow_unconverged=True`, as on the
    /// command line.
    #[pyo3(signature = (path, allow_unconverged=false))]
    fn write(&self, path: PathBuf, allow_unconverged: bool) -> PyResult<()> {
        if !self.converged && !allow_unconverged {
            return Err(ModelError::new_err(
                "the fit did not converge, so nothing is written; write(path, allow_unconverged=True) writes its best point",
            ));
        }
        model_tool::output::write_atomic(&path, self.fitted_text.as_bytes())
            .map_err(|e| PyOSError::new_err(e.to_string()))
    }

    fn __repr__(&self) -> String {
        format!(
            "<FitResult Σ|error| {:.1} %{}>",
            self.total_abs_error_pct,
            if self.converged {
                ""
            } else {
                ", not converged"
            }
        )
    }
}

/// Why a fit gave no result: its run failed, or its values could not be written back.
enum Failure {
    Run(SimulationError),
    WriteBack(String),
}

/// What a fit run gives back from its thread.
type Finished = Result<FitResult, Box<Failure>>;

/// `model-tool fit`, with the command line's options.
#[pyfunction]
#[pyo3(signature = (model, targets, targets_text, exercises=None, params=None, restarts=8, starts=1, seed=1, max_iterations=60, method=None, gravity=false))]
#[allow(clippy::too_many_arguments)]
fn fit(
    py: Python<'_>,
    model: &Model,
    targets: &str,
    targets_text: Option<String>,
    exercises: Option<&str>,
    params: Option<Vec<String>>,
    restarts: usize,
    starts: usize,
    seed: u64,
    max_iterations: usize,
    method: Option<&str>,
    gravity: bool,
) -> PyResult<FitResult> {
    let source = table(targets, targets_text)?;
    let list = self::targets(py, model, &source)?;
    let names: Vec<&str> = list.iter().map(|t| t.exercise.as_str()).collect();
    let fitted = match exercises {
        None => (0..list.len()).collect(),
        Some(e) => model_tool::fit::selection::select(e, &names)
            .map_err(|e| PyValueError::new_err(e.to_string()))?,
    };
    if fitted.is_empty() {
        return Err(model_error(
            py,
            &format!("{}: the targets list no exercise", source.name),
            &[],
        ));
    }
    if starts == 0 {
        return Err(PyValueError::new_err("starts must be at least 1"));
    }
    let mut parameters: Vec<MuscleParameter> = Vec::new();
    for p in params.unwrap_or_else(|| vec!["lom".into(), "lst".into()]) {
        let p: MuscleParameter = p.parse().map_err(|e: String| PyValueError::new_err(e))?;
        if !parameters.contains(&p) {
            parameters.push(p);
        }
    }
    let chosen = self::method(py, model, &list, method)?;
    let flag = Arc::new(AtomicBool::new(false));
    let mut options = Options {
        restarts,
        starts,
        seed,
        parameters,
        interrupt: Interrupt::new(flag.clone()),
        ..Options::default()
    };
    options.solver.max_iterations = max_iterations;
    let call = vec![
        "model_tool.fit".to_string(),
        model.path.clone(),
        source.name.clone(),
        format!("exercises={}", exercises.unwrap_or("*")),
        format!("restarts={restarts}"),
        format!("starts={starts}"),
        format!("seed={seed}"),
        format!("max_iterations={max_iterations}"),
        format!("method={}", chosen.name()),
        format!("gravity={gravity}"),
    ];
    let run = || -> Finished {
        let quiet = |_: Progress| {};
        // The fit's JSON with the call's provenance, and the fitted model's text.
        let record = |mut json: serde_json::Value,
                      options: serde_json::Value,
                      written: Result<String, String>,
                      converged: bool,
                      error: f64|
         -> Finished {
            provenance(call.clone(), options, model, &source).add_to(&mut json);
            Ok(FitResult {
                json: pretty(&json),
                fitted_text: written.map_err(|e| Box::new(Failure::WriteBack(e)))?,
                converged,
                total_abs_error_pct: error,
            })
        };
        let failed = |e| Box::new(Failure::Run(e));
        let m = &model.model;
        match chosen {
            Method::Thesis => {
                let f = model_tool::fit::fit(m, &list, &fitted, gravity, &options, &quiet)
                    .map_err(failed)?;
                record(
                    model_tool::report::fit::to_json_value(m, &f),
                    fit_options(&f, &list, gravity, "thesis"),
                    written(&model.text, &f),
                    f.outcome.converged,
                    f.fitted.total_abs_error_pct(),
                )
            }
            Method::Static => {
                let f = model_tool::fit::fit_static(m, &list, &fitted, gravity, &options, &quiet)
                    .map_err(failed)?;
                record(
                    model_tool::report::static_fit::to_json_value(m, &f),
                    fit_options(&f, &list, gravity, "static"),
                    written(&model.text, &f),
                    f.outcome.converged,
                    f.fitted.total_abs_error_pct(),
                )
            }
        }
    };
    // The fit runs on its own thread while this one, without the GIL, looks for Ctrl-C.
    let finished = std::thread::scope(|scope| -> PyResult<Finished> {
        let worker = scope.spawn(run);
        while !worker.is_finished() {
            py.detach(|| std::thread::sleep(std::time::Duration::from_millis(20)));
            if let Err(signal) = py.check_signals() {
                flag.store(true, Ordering::Relaxed);
                let _ = py.detach(|| worker.join());
                return Err(signal);
            }
        }
        worker.join().map_err(|_| {
            PyException::new_err("the fit failed unexpectedly (a panic); please report it")
        })
    })?;
    match finished.map_err(|e| *e) {
        Ok(result) => Ok(result),
        Err(Failure::WriteBack(write_error)) => Err(model_error(
            py,
            &format!(
                "{}: cannot write the fitted values back: {write_error}",
                model.path
            ),
            &[],
        )),
        Err(Failure::Run(e)) => Err(run_error(py, model, &source, &list, &e)),
    }
}

fn written<S>(text: &str, fit: &Fit<S>) -> Result<String, String> {
    model_tool::fit::write_back(text, fit).map_err(|e| e.to_string())
}

/// `model-tool inspect`: per pose, the coordinates used, the constraint residual, and each
/// muscle's length and moment arms, as numpy arrays.
#[pyfunction]
#[pyo3(signature = (model, poses=None, poses_text=None))]
fn inspect<'py>(
    py: Python<'py>,
    model: &Model,
    poses: Option<&str>,
    poses_text: Option<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let m = &model.model;
    let given = match poses {
        None => None,
        Some(name) => {
            let source = table(name, poses_text)?;
            let names: Vec<&str> = m.coordinates.iter().map(|c| c.name.as_str()).collect();
            let poses = read_table(py, &source, "poses table", |s, d| {
                model_tool::format::poses::read_poses(s, &names, d)
            })?;
            Some((poses, source))
        }
    };
    let results = py
        .detach(|| model_tool::inspect::inspect(m, given.as_ref().map(|(p, _)| p.as_slice())))
        .map_err(|e| model_error(py, &format!("{}: {e}", model.path), &[]))?;
    let (np, nm, nc) = (results.len(), m.muscles.len(), m.coordinates.len());
    let mut lengths = Array2::<f64>::zeros((np, nm));
    let mut arms = Array3::<f64>::zeros((np, nm, nc));
    let mut coordinates = Array2::<f64>::zeros((np, nc));
    let mut residual = Array1::<f64>::zeros(np);
    let mut in_contact = Array2::<bool>::from_elem((np, nm), false);
    for (p, r) in results.iter().enumerate() {
        residual[p] = r.constraint_residual;
        for (c, &v) in r.coordinates.iter().enumerate() {
            coordinates[(p, c)] = v;
        }
        for (k, muscle) in r.muscles.iter().enumerate() {
            lengths[(p, k)] = muscle.length_m;
            in_contact[(p, k)] = muscle.in_contact;
            for (c, &a) in muscle.moment_arms_m.iter().enumerate() {
                arms[(p, k, c)] = a;
            }
        }
    }
    let out = PyDict::new(py);
    out.set_item(
        "poses",
        results.iter().map(|r| r.pose.clone()).collect::<Vec<_>>(),
    )?;
    out.set_item("muscles", model.muscles())?;
    out.set_item("coordinate_names", model.coordinates())?;
    out.set_item("coordinates", PyArray::from_owned_array(py, coordinates))?;
    out.set_item(
        "constraint_residual",
        PyArray::from_owned_array(py, residual),
    )?;
    out.set_item("lengths", PyArray::from_owned_array(py, lengths))?;
    out.set_item("moment_arms", PyArray::from_owned_array(py, arms))?;
    out.set_item("in_contact", PyArray::from_owned_array(py, in_contact))?;
    // A value outside its range, or a pose off the constraint, as `inspect` warns.
    let warnings: Vec<Diagnostic> = match &given {
        Some((given, source)) => model_tool::inspect::warnings(m, given, &results)
            .iter()
            .map(|w| Diagnostic::from(&source.locate(w)))
            .collect(),
        None => Vec::new(),
    };
    out.set_item("warnings", warnings)?;
    Ok(out)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("ModelError", m.py().get_type::<ModelError>())?;
    m.add_class::<Diagnostic>()?;
    m.add_class::<Model>()?;
    m.add_class::<FitResult>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(inspect, m)?)?;
    Ok(())
}
