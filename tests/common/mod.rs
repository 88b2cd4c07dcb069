//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod browser;
pub mod format_examples;
pub mod microlp;
pub mod xsd;

use model_tool::kinematics::Frames;
use model_tool::load_model_text;
use model_tool::model::Model;
use model_tool::path::MusclePaths;

/// Compiles model text, panicking with the diagnostics if it is invalid.
pub fn model(text: &str) -> Model {
    let loaded = load_model_text("test.xml", text.to_string());
    let problems: Vec<String> = loaded.located().iter().map(|l| l.to_string()).collect();
    loaded
        .model
        .unwrap_or_else(|| panic!("{}", problems.join("\n")))
}

pub fn model_file(rel: &str) -> Model {
    model(
        &std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(rel))
            .unwrap(),
    )
}

/// One arm on a pin joint about z (coordinate `q`), one muscle from ground to arm over
/// `obstacle` (an element placed between origin and insertion), as OpenSim's wrap test model.
pub fn arm(origin: &str, obstacle: &str, insertion: &str) -> Model {
    model(&format!(
        r#"<Model name="arm" format="1">
  <Bodies>
    <Body name="ground" ground="true"/>
    <Body name="arm"><mass>1</mass><mass_center>0.1 0 0</mass_center><inertia>0.01 0.01 0.01 0 0 0</inertia></Body>
  </Bodies>
  <Joints><Joint name="pin" parent="ground" child="arm" location_in_parent="0 0 0"><Rotation coordinate="q" axis="0 0 1"/></Joint></Joints>
  <Coordinates><Coordinate name="q" default="0" min="-3.2" max="3.2"/></Coordinates>
  <Muscles>
    <Muscle name="mus">
      <Origin body="ground" location="{origin}"/>
      {obstacle}
      <Insertion body="arm" location="{insertion}"/>
      <optimal_fiber_length>0.12</optimal_fiber_length>
      <tendon_slack_length>0.25</tendon_slack_length>
      <max_isometric_force>1000</max_isometric_force>
    </Muscle>
  </Muscles>
</Model>"#
    ))
}

/// Lengths (per muscle) and moment arms (per muscle, per coordinate) at `q`, no constraint solve.
pub fn evaluate(model: &Model, q: &[f64]) -> (Vec<f64>, Vec<Vec<f64>>, MusclePaths) {
    let mut frames = Frames::new(model);
    frames.update(model, q);
    let mut paths = MusclePaths::new(model);
    paths.update(model, &frames, true);
    let n = model.coordinates.len();
    let ma = (0..model.muscles.len())
        .map(|i| paths.moment_arms_of(i)[..n].to_vec())
        .collect();
    (paths.lengths.clone(), ma, paths)
}

/// Checks every analytic moment arm of `model` at `q` against central differences (h = 1e-6) to
/// 1e-6 m (paths with an end inside their obstacle included); returns the worst difference.
pub fn assert_moment_arms_match_central_differences(model: &Model, q: &[f64]) -> f64 {
    let (_, ma, _) = evaluate(model, q);
    let mut worst = 0.0f64;
    for (i, row) in ma.iter().enumerate() {
        for (j, analytic) in row.iter().enumerate() {
            let fd = fd_moment_arm(model, q, i, j, 1e-6);
            let err = (analytic - fd).abs();
            worst = worst.max(err);
            assert!(
                err <= 1e-6,
                "{} at q = {q:?}, coordinate {j}: analytic {analytic} vs central difference {fd}",
                model.muscles[i].name
            );
        }
    }
    worst
}

/// −∂L_i/∂q_j by central differences.
pub fn fd_moment_arm(model: &Model, q: &[f64], i: usize, j: usize, h: f64) -> f64 {
    let mut a = q.to_vec();
    let mut b = q.to_vec();
    a[j] += h;
    b[j] -= h;
    -(evaluate(model, &a).0[i] - evaluate(model, &b).0[i]) / (2.0 * h)
}

/// The library's seeded generator, for random poses that repeat.
#[allow(unused_imports)]
pub use model_tool::numeric::random::XorShift as Rng;

/// The Garner & Shim targets of `models/targets/garner_shim_male.csv`, for `m`'s protocols.
pub fn garner_shim_targets(m: &Model) -> Vec<model_tool::format::targets::Target> {
    use model_tool::diagnostic::{Diagnostics, SourceFile};
    let path = "models/targets/garner_shim_male.csv";
    let text = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path))
        .unwrap();
    let protocols: Vec<&str> = m.protocols.iter().map(|p| p.name.as_str()).collect();
    model_tool::format::targets::read_targets(
        &SourceFile::new(path, text),
        &protocols,
        &mut Diagnostics::default(),
    )
    .unwrap()
}

/// A path inside the project.
pub fn root(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The `model-tool` binary, to be given arguments (and a directory) by the caller.
pub fn tool_command() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_model-tool"))
}

/// A command's standard error, as text.
pub fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A command's standard output, as text.
pub fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Runs `model-tool` with `args` from the project root.
pub fn tool(args: &[&str]) -> std::process::Output {
    tool_command()
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

/// Runs `f` with insta writing to `snapshots/` under the project (`dir` below it, "" for the
/// top), snapshot names as given.
pub fn with_snapshots(dir: &str, f: impl FnOnce()) {
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path(root("snapshots").join(dir));
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(f);
}

/// A fresh, empty directory for one test's files.
pub fn test_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("model-tool-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The Python with `opensim==4.6` and the XML Schema validators (scripts/python-env.sh) the
/// OpenSim comparisons and XSD checks run (MODEL_TOOL_PYTHON, else the
/// project's `.venv`); `None` when MODEL_TOOL_NO_OPENSIM=1 says to skip them on purpose, and a
/// failure otherwise, so a missing OpenSim never passes silently.
pub fn python() -> Option<std::path::PathBuf> {
    let candidate = std::env::var_os("MODEL_TOOL_PYTHON")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| root(".venv/bin/python"));
    let ok = std::process::Command::new(&candidate)
        .args(["-c", "import opensim, xmlschema, lxml.etree"])
        .output()
        .is_ok_and(|o| o.status.success());
    if ok {
        return Some(candidate);
    }
    if std::env::var("MODEL_TOOL_NO_OPENSIM").as_deref() == Ok("1") {
        eprintln!("OpenSim comparison skipped (MODEL_TOOL_NO_OPENSIM=1)");
        return None;
    }
    panic!(
        "the project's Python is needed for this test (OpenSim 4.6 and the XML Schema validators): run `bash scripts/test.sh` (it installs them into .venv), or set MODEL_TOOL_NO_OPENSIM=1 to skip"
    );
}

/// Poses as measure.py reads them: a header of coordinate names, one row per pose.
pub fn poses_csv(model: &Model, poses: &[Vec<f64>]) -> String {
    let mut csv = model
        .coordinates
        .iter()
        .map(|c| c.name.clone())
        .collect::<Vec<_>>()
        .join(",");
    csv.push('\n');
    for q in poses {
        csv.push_str(
            &q.iter()
                .map(|v| format!("{v:?}"))
                .collect::<Vec<_>>()
                .join(","),
        );
        csv.push('\n');
    }
    csv
}

/// Scholz contact hints as measure.py reads them, per pose, muscle and obstacle surface: where
/// our path touches the surface at that pose, NaN where it does not (OpenSim's cable then
/// starts lifted off it).
pub fn hints_csv(model: &Model, poses: &[Vec<f64>]) -> String {
    let mut csv = String::from("pose,muscle,x,y,z,obstacle\n");
    let mut frames = Frames::new(model);
    for (k, q) in poses.iter().enumerate() {
        frames.update(model, q);
        for (i, m) in model.muscles.iter().enumerate() {
            let hints = model_tool::export::osim::contact_hints(model, &frames, i);
            for (s, h) in hints.iter().enumerate() {
                let h = h.unwrap_or_else(|| nalgebra::Vector3::repeat(f64::NAN));
                csv.push_str(&format!(
                    "{k},{},{:?},{:?},{:?},{s}\n",
                    m.name, h.x, h.y, h.z
                ));
            }
        }
    }
    csv
}

/// The lines that differ between two texts of the same number of lines, as (before, after);
/// each line must keep its element name, only the text inside changing.
pub fn changed_elements<'a>(before: &'a str, after: &'a str) -> Vec<(&'a str, &'a str)> {
    let (a, b): (Vec<&str>, Vec<&str>) = (before.lines().collect(), after.lines().collect());
    assert_eq!(a.len(), b.len(), "the line count changed");
    let changed: Vec<(&str, &str)> = a
        .iter()
        .zip(&b)
        .filter(|(x, y)| x != y)
        .map(|(x, y)| (*x, *y))
        .collect();
    for (x, y) in &changed {
        let tag = |l: &str| l.trim().split('>').next().unwrap().to_string();
        assert_eq!(tag(x), tag(y), "only the element text changes");
    }
    changed
}

/// What OpenSim gives for one muscle at one pose (tests/opensim/measure.py).
#[derive(Clone, Debug)]
pub struct Peer {
    pub length: f64,
    /// `Muscle::computeMomentArm`, per coordinate.
    pub moment_arms: Vec<f64>,
    /// −dL/dq by central differences of OpenSim's own length (h = 1e-6), per coordinate.
    pub central_differences: Vec<f64>,
}

/// OpenSim's lengths and moment arms of `model`'s muscles at `poses`, with the model given as
/// `osim` text; Scholz cables started from our paths' contact hints at each pose when
/// `hints`. None where OpenSim could not compute the path.
pub fn opensim_paths(
    python: &std::path::Path,
    osim: &str,
    model: &Model,
    poses: &[Vec<f64>],
    hints: bool,
    tag: &str,
) -> Vec<Vec<Option<Peer>>> {
    let dir = test_dir(&format!("opensim-{tag}"));
    let file = dir.join("model.osim");
    std::fs::write(&file, osim).unwrap();
    std::fs::write(dir.join("poses.csv"), poses_csv(model, poses)).unwrap();
    let hints = if hints {
        hints_csv(model, poses)
    } else {
        String::from("pose,muscle,x,y,z,obstacle\n")
    };
    std::fs::write(dir.join("hints.csv"), hints).unwrap();
    let out = std::process::Command::new(python)
        .arg(root("tests/opensim/measure.py"))
        .arg(&file)
        .arg(dir.join("poses.csv"))
        .arg(dir.join("hints.csv"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "OpenSim failed on {tag}:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let n = model.coordinates.len();
    let mut result = vec![vec![None; model.muscles.len()]; poses.len()];
    for line in String::from_utf8(out.stdout).unwrap().lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f[3] != "ok" {
            continue;
        }
        let pose: usize = f[0].parse().unwrap();
        let muscle = model.muscle_index(f[1]).unwrap();
        let numbers = |range: std::ops::Range<usize>| -> Vec<f64> {
            f[range].iter().map(|x| x.parse().unwrap()).collect()
        };
        result[pose][muscle] = Some(Peer {
            length: f[2].parse().unwrap(),
            moment_arms: numbers(4..4 + n),
            central_differences: numbers(4 + n..4 + 2 * n),
        });
    }
    std::fs::remove_dir_all(&dir).unwrap();
    result
}
