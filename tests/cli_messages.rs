//! What the command line says when something is wrong, through the binary: every failure names
//! the file, the place and what to do.

mod common;

use common::{root, stderr, stdout, test_dir, tool};

/// `validate` on an OpenSim file says what it is and how to convert it.
#[test]
fn validate_on_an_osim_file_names_import() {
    let out = tool(&["validate", "models/sources/das4_v4.osim"]);
    assert_eq!(out.status.code(), Some(1));
    let text = stdout(&out);
    assert!(text.contains("this is an OpenSim model file"), "{text}");
    assert!(text.contains("model-tool import"), "{text}");
}

/// A CSV as a spreadsheet program writes it: a byte-order mark is accepted in every table the
/// tool reads; a semicolon- or tab-separated file is one error that says so and how to fix it.
#[test]
fn spreadsheet_csv_files_are_read_or_explained() {
    let dir = test_dir("spreadsheet");
    let targets = std::fs::read_to_string(root("models/targets/garner_shim_male.csv")).unwrap();
    let bom = dir.join("bom.csv");
    std::fs::write(&bom, format!("\u{feff}{targets}")).unwrap();
    let plain = tool(&[
        "simulate",
        "models/shoulder_girdle.xml",
        "models/targets/garner_shim_male.csv",
        "--format",
        "csv",
    ]);
    let with_bom = tool(&[
        "simulate",
        "models/shoulder_girdle.xml",
        bom.to_str().unwrap(),
        "--format",
        "csv",
    ]);
    assert!(with_bom.status.success(), "{}", stderr(&with_bom));
    assert_eq!(with_bom.stdout, plain.stdout);
    // A pose file with a byte-order mark, through inspect.
    let poses = dir.join("poses.csv");
    std::fs::write(&poses, "\u{feff}pose,sc_elevation\nup,0.2\n").unwrap();
    let out = tool(&[
        "inspect",
        "models/shoulder_girdle.xml",
        "--poses",
        poses.to_str().unwrap(),
        "--format",
        "csv",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    for (name, separator, word) in [
        ("semicolon.csv", ";", "semicolon"),
        ("tab.csv", "\t", "tab"),
    ] {
        let file = dir.join(name);
        std::fs::write(&file, targets.replace(',', separator)).unwrap();
        let out = tool(&[
            "simulate",
            "models/shoulder_girdle.xml",
            file.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(1));
        let text = stderr(&out);
        let errors: Vec<&str> = text.lines().filter(|l| l.contains("error")).collect();
        assert_eq!(errors.len(), 1, "{text}");
        assert!(
            errors[0].contains(&format!("{}:1:1:", file.display())),
            "{text}"
        );
        assert!(
            errors[0].contains(&format!("separated by {word}s")),
            "{text}"
        );
        assert!(errors[0].contains("replace each"), "{text}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `inspect` at a pose with a coordinate outside its range, every coordinate listed (so the
/// constraint is not solved): a warning at the value, and one at the row for the residual.
#[test]
fn inspect_warns_of_out_of_range_values_and_unsolved_constraints() {
    let m = common::model_file("models/shoulder_girdle.xml");
    let solver = model_tool::kinematics::ConstraintSolver::new(&m).unwrap();
    let names: Vec<&str> = m.coordinates.iter().map(|c| c.name.as_str()).collect();
    let mut q = solver.default_pose.clone();
    let k = names
        .iter()
        .position(|n| *n == "sc_axial_rotation")
        .unwrap();
    q[k] = 9.0;
    let dir = test_dir("inspect-warnings");
    let poses = dir.join("poses.csv");
    let values: Vec<String> = q.iter().map(|v| v.to_string()).collect();
    std::fs::write(
        &poses,
        format!(
            "pose,{}\nfar,{}\nrest,{}\n",
            names.join(","),
            values.join(","),
            solver
                .default_pose
                .iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(",")
        ),
    )
    .unwrap();
    let out = tool(&[
        "inspect",
        "models/shoulder_girdle.xml",
        "--poses",
        poses.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stderr(&out);
    let warnings: Vec<&str> = text.lines().filter(|l| l.contains("warning")).collect();
    assert_eq!(warnings.len(), 2, "{text}");
    // The value's column: after "far," and the eight values before it.
    let column = 1 + "far,".len() + values[..k].iter().map(|v| v.len() + 1).sum::<usize>();
    assert!(
        warnings[0].starts_with(&format!("{}:2:{column}: warning: pose 'far': sc_axial_rotation = 9 is outside its range [0, 1.4486]", poses.display())),
        "{text}"
    );
    let mut frames = model_tool::kinematics::Frames::new(&m);
    frames.update(&m, &q);
    let residual = solver.residual(&m, &frames);
    assert!(residual > 1.0);
    assert!(
        warnings[1].starts_with(&format!("{}:2:1: warning: pose 'far': the contact points are off the constraint surface (residual {residual:.3e}, tolerance 1e-12)", poses.display())),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The progress bar (drawn only on a terminal: run under `script`'s pseudo-terminal) counts
/// every run, the polish's too, never past its total, and its last total is the summary's run
/// count; it shows the best Σ|error| so far.
#[test]
fn the_progress_bar_counts_every_run_and_shows_the_best_error() {
    let dir = test_dir("progress");
    std::fs::copy(root("models/shoulder_girdle.xml"), dir.join("m.xml")).unwrap();
    let command = format!(
        "{} fit m.xml {} --restarts 1 --max-iterations 3 --allow-unconverged -o out.xml",
        env!("CARGO_BIN_EXE_model-tool"),
        root("models/targets/garner_shim_male.csv").display()
    );
    let out = std::process::Command::new("script")
        .args(["-qec", &command, "/dev/null"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let screen = String::from_utf8_lossy(&out.stdout);
    let counts: Vec<(usize, usize)> = screen
        .match_indices("run ")
        .filter_map(|(i, _)| {
            let rest = &screen[i + 4..];
            let (a, rest) = rest.split_once('/')?;
            let b: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
            Some((a.parse().ok()?, b.parse().ok()?))
        })
        .collect();
    assert!(counts.len() > 3, "{screen}");
    assert!(counts.iter().all(|(a, b)| a <= b), "{counts:?}");
    let summary: usize = screen
        .split_once(" runs (seed")
        .and_then(|(before, _)| before.rsplit(' ').next()?.parse().ok())
        .expect("the summary line");
    assert_eq!(
        counts.iter().map(|c| c.1).max(),
        Some(summary),
        "{counts:?}"
    );
    assert!(screen.contains("polish, best Σ|error| "), "{screen}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `sha256sum`'s digest of a file (an implementation the project did not write).
fn sha256sum(path: &std::path::Path) -> String {
    let out = std::process::Command::new("sha256sum")
        .arg(path)
        .output()
        .unwrap();
    String::from_utf8_lossy(&out.stdout)
        .split_whitespace()
        .next()
        .unwrap()
        .to_string()
}

/// The JSON of `simulate` and `fit`, a report's `fit.json` and its page carry the tool's version,
/// the command line, the options in effect and the SHA-256 of every input.
#[test]
fn results_say_how_to_reproduce_them() {
    let dir = test_dir("provenance");
    let model = dir.join("m.xml");
    std::fs::copy(root("models/shoulder_girdle.xml"), &model).unwrap();
    let targets = root("models/targets/garner_shim_male.csv");
    let (m, t) = (model.to_str().unwrap(), targets.to_str().unwrap());
    let check = |json: &serde_json::Value, args: &[&str]| {
        let p = &json["provenance"];
        assert_eq!(p["tool_version"], env!("CARGO_PKG_VERSION"));
        let line: Vec<String> = serde_json::from_value(p["command_line"].clone()).unwrap();
        assert_eq!(
            line[1..],
            args.iter().map(|a| a.to_string()).collect::<Vec<_>>()[..]
        );
        assert_eq!(p["inputs"][0]["path"], m);
        assert_eq!(p["inputs"][0]["sha256"], sha256sum(&model));
        assert_eq!(p["inputs"][1]["sha256"], sha256sum(&targets));
        assert_eq!(p["options"]["gravity"], false);
    };
    let args = ["simulate", m, t, "--format", "json"];
    let out = tool(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    check(&serde_json::from_slice(&out.stdout).unwrap(), &args);
    let report = dir.join("r");
    let out_model = dir.join("out.xml");
    let args = [
        "fit",
        m,
        t,
        "--restarts",
        "0",
        "--max-iterations",
        "3",
        "--allow-unconverged",
        "--format",
        "json",
        "-o",
        out_model.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ];
    let out = tool(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    check(&json, &args);
    let options = &json["provenance"]["options"];
    assert_eq!(options["restarts"], 0);
    assert_eq!(options["max_iterations"], 3);
    assert_eq!(options["seed"], 1);
    assert_eq!(options["params"], serde_json::json!(["lom", "lst"]));
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("fit.json")).unwrap()).unwrap();
    assert_eq!(file, json, "the report's fit.json is what was printed");
    let page = std::fs::read_to_string(report.join("index.html")).unwrap();
    assert!(page.contains("<h2>Provenance</h2>"));
    assert!(page.contains(&sha256sum(&model)));
    // The written model still differs from its input in the fitted numbers only.
    let (before, after) = (
        std::fs::read_to_string(&model).unwrap(),
        std::fs::read_to_string(&out_model).unwrap(),
    );
    assert_eq!(before.lines().count(), after.lines().count());
    for (a, b) in before.lines().zip(after.lines()) {
        if a != b {
            assert!(
                a.contains("optimal_fiber_length") || a.contains("tendon_slack_length"),
                "{a}"
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
