//! `model-tool report`: every SVG is well-formed and referenced by `index.html`, nothing loads
//! from a network, the figures' data are snapshotted, and the page renders in a real browser
//! (Debian's Chromium, headless: `scripts/test.sh` installs it; MODEL_TOOL_NO_BROWSER=1 skips
//! that part on purpose).

mod common;

use common::tool;
use model_tool::report::html::{Scenario, report};
use model_tool::simulation::Simulation;
use std::process::Command;

/// Reads every event of `text` as XML; the first error, if any.
fn xml_error(text: &str) -> Option<String> {
    let mut reader = quick_xml::Reader::from_str(text);
    reader.config_mut().check_end_names = true;
    loop {
        match reader.read_event() {
            Ok(quick_xml::events::Event::Eof) => return None,
            Ok(_) => {}
            Err(e) => return Some(format!("{e} at byte {}", reader.error_position())),
        }
    }
}

#[test]
fn the_report_is_self_contained_well_formed_and_renders() {
    let dir = common::test_dir("report");
    let out = tool(&[
        "report",
        "models/shoulder_girdle.xml",
        "models/targets/garner_shim_male.csv",
        "-o",
        dir.to_str().unwrap(),
        "--fitted",
        "models/shoulder_girdle.xml",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let index = std::fs::read_to_string(dir.join("index.html")).unwrap();
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    let svgs: Vec<&String> = files.iter().filter(|f| f.ends_with(".svg")).collect();
    // Forces, then per scenario 4 muscle figures and 12 exercises × 3 views.
    assert_eq!(svgs.len(), 1 + 2 * (4 + 36), "{files:?}");
    for f in &svgs {
        let text = std::fs::read_to_string(dir.join(f)).unwrap();
        assert_eq!(xml_error(&text), None, "{f} is not well-formed");
        assert!(
            index.contains(&format!("src=\"{f}\"")),
            "{f} is not in index.html"
        );
    }
    // Everything index.html references exists beside it.
    for part in index.split("src=\"").skip(1) {
        let name = part.split('"').next().unwrap();
        assert!(
            dir.join(name).exists(),
            "index.html references a missing {name}"
        );
    }
    // Nothing from a network: no scripts, no external URLs (the SVG namespace is a name, not a
    // load).
    for (name, text) in std::iter::once(("index.html".to_string(), index.clone())).chain(
        svgs.iter()
            .map(|f| (f.to_string(), std::fs::read_to_string(dir.join(f)).unwrap())),
    ) {
        let cleaned = text.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
        for bad in ["http://", "https://", "<script", "@import", "url("] {
            assert!(!cleaned.contains(bad), "{name} contains {bad}");
        }
    }
    browser_renders(&dir);
}

/// Headless Chromium opens index.html without a load error and draws something.
fn browser_renders(dir: &std::path::Path) {
    let chromium = std::path::Path::new("/usr/bin/chromium");
    if !chromium.exists() {
        if std::env::var("MODEL_TOOL_NO_BROWSER").as_deref() == Ok("1") {
            eprintln!("browser check skipped (MODEL_TOOL_NO_BROWSER=1)");
            return;
        }
        panic!(
            "Chromium is needed for this test: `bash scripts/test.sh` installs it, or set MODEL_TOOL_NO_BROWSER=1 to skip"
        );
    }
    let shot = dir.join("shot.png");
    let profile = dir.join("chromium-profile");
    let out = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            "--window-size=1200,1600",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("file://{}", dir.join("index.html").display()))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let log = String::from_utf8_lossy(&out.stderr);
    for bad in ["Failed to load resource", "ERR_FILE_NOT_FOUND", "Uncaught"] {
        assert!(!log.contains(bad), "Chromium reported a page error: {log}");
    }
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&shot).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut pixels).unwrap();
    let pixels = &pixels[..info.buffer_size()];
    let first = &pixels[..4];
    let differing = pixels.chunks(4).filter(|p| p != &first).count();
    // Not blank: the headings, the chart and the tables cover well over 1 % of the page.
    assert!(
        differing * 100 > pixels.len() / 4,
        "the screenshot is (nearly) blank: {differing} pixels differ"
    );
}

#[test]
fn the_figures_draw_the_simulations_values() {
    let m = common::model_file("models/shoulder_girdle.xml");
    let s = Simulation::run(&m, &common::garner_shim_targets(&m), false).unwrap();
    let (files, data) = report(
        &[Scenario {
            name: "initial",
            model: &m,
            simulation: &s,
        }],
        None,
        "",
    )
    .unwrap();
    assert_eq!(files[0].0, "index.html");
    // The forces figure: every exercise, measured and simulated, in the targets' order.
    let names: Vec<&str> = s.exercises.iter().map(|e| e.exercise.as_str()).collect();
    assert_eq!(data.forces.exercises, names);
    assert_eq!(data.forces.simulated_n.len(), 1);
    assert_eq!(data.forces.simulated_n[0].0, "initial");
    for (k, e) in s.exercises.iter().enumerate() {
        assert_eq!(data.forces.measured_n[k], e.target.force);
        assert_eq!(data.forces.simulated_n[0].1[k], e.force);
    }
    // Spot values a reader can check against the thesis-format tables: elev_lo's measured force
    // (Garner & Shim's 1331.5 N) and the simulated one of the initial model (Table 5's column).
    assert_eq!(data.forces.measured_n[0], 1331.5);
    assert!((data.forces.simulated_n[0].1[0] - 615.58).abs() < 0.01);
    // The four muscle figures, each cell the simulation's value for that muscle and exercise.
    let keys: Vec<&str> = data.muscles.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(
        keys,
        [
            "initial_fibre",
            "initial_tendon",
            "initial_active",
            "initial_passive"
        ]
    );
    for (key, figure) in &data.muscles {
        assert_eq!(figure.exercises, names);
        assert_eq!(figure.muscles.len(), m.muscles.len());
        for (i, muscle) in m.muscles.iter().enumerate() {
            assert_eq!(figure.muscles[i], muscle.name);
            for (k, e) in s.exercises.iter().enumerate() {
                let state = &e.muscles[i].state;
                let expected = match key.as_str() {
                    "initial_fibre" => state.normalized_fiber_length,
                    "initial_tendon" => state.tendon_length / muscle.tendon_slack_length.value,
                    "initial_active" => state.active_force / muscle.max_isometric_force(),
                    _ => state.passive_force / muscle.max_isometric_force(),
                };
                assert_eq!(
                    figure.values[i][k], expected,
                    "{key}, {}, {}",
                    muscle.name, names[k]
                );
            }
        }
    }
}

#[test]
fn the_views_are_not_mirrored_and_show_the_scapula_against_rest() {
    use model_tool::report::figures::{Anatomy, View, model_view, scapula_caption};
    let m = common::model_file("models/shoulder_girdle.xml");
    let anatomy = Anatomy::of(&m);
    // The screen's right × up points at the viewer: in front, at the right side, above.
    for (view, viewer) in [
        (View::Anterior, anatomy.anterior),
        (View::Lateral, anatomy.lateral),
        (View::Superior, anatomy.up),
    ] {
        let (right, up) = view.axes(&anatomy);
        assert!((right.cross(&up) - viewer).norm() < 1e-12, "{view:?}");
    }
    let s = Simulation::run(&m, &common::garner_shim_targets(&m), false).unwrap();
    let rest = model_tool::kinematics::ConstraintSolver::new(&m)
        .unwrap()
        .default_pose;
    let e = &s.exercises[0];
    let caption = scapula_caption(&m, &e.coordinates, &rest);
    let mut expected = Vec::new();
    for name in ["ac_protraction", "ac_lateral_rotation", "ac_tilt"] {
        let c = m.coordinate_index(name).unwrap();
        expected.push(format!("{name} {:+.2}", e.coordinates[c] - rest[c]));
    }
    assert_eq!(
        caption,
        format!("scapula from rest (rad): {}", expected.join(", "))
    );
    for view in View::ALL {
        let svg = model_view(&m, e, &rest, view);
        let (what, values) = caption.split_once(": ").unwrap();
        assert!(
            svg.contains(&format!(">{what}:</text>")) && svg.contains(&format!(">{values}</text>")),
            "{view:?}"
        );
        // One grey bone polyline per joint at rest, beneath the posture's black ones.
        let grey = svg
            .matches("stroke=\"#BBBBBB\" stroke-width=\"3.0\"")
            .count();
        assert_eq!(grey, m.joints.len(), "{view:?}");
        assert!(svg.find("#BBBBBB") < svg.find("stroke=\"#000000\" stroke-width=\"3.0\""));
    }
}

#[test]
fn a_view_draws_only_the_obstacles_its_paths_touch() {
    use model_tool::kinematics::Frames;
    use model_tool::model::Obstacle;
    use model_tool::path::MusclePaths;
    use model_tool::report::figures::{View, model_view};
    let m = common::model_file("models/shoulder_girdle.xml");
    let s = Simulation::run(&m, &common::garner_shim_targets(&m), false).unwrap();
    let rest = model_tool::kinematics::ConstraintSolver::new(&m)
        .unwrap()
        .default_pose;
    let (mut touched, mut drawn, mut every) = (0, 0, 0);
    for e in &s.exercises {
        let mut frames = Frames::new(&m);
        frames.update(&m, &e.coordinates);
        let mut paths = MusclePaths::new(&m);
        paths.update(&m, &frames, false);
        for view in View::ALL {
            let svg = model_view(&m, e, &rest, view);
            for (i, muscle) in m.muscles.iter().enumerate() {
                let count = svg
                    .matches(&format!("data-muscle=\"{}\"", muscle.name))
                    .count();
                let most = match &muscle.path.obstacle {
                    None => 0,
                    Some((_, Obstacle::DoubleCylinder { .. })) => 2,
                    Some(_) => 1,
                };
                // Drawn exactly when the path touches its obstacle (the path's own flag).
                assert_eq!(
                    count > 0,
                    paths.flags[i].in_contact,
                    "{} at {}, {view:?}",
                    muscle.name,
                    e.exercise
                );
                assert!(count <= most, "{} at {}: {count}", muscle.name, e.exercise);
                touched += usize::from(paths.flags[i].in_contact);
                drawn += count;
                every += most;
            }
        }
    }
    // Fewer than every obstacle in every view: the untouched ones are left out.
    eprintln!("{touched} touching paths, {drawn} of {every} obstacle outlines over 36 views");
    assert!(touched > 0 && drawn < every);
}
