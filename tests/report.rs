//! `model-tool report`: every SVG is well-formed and referenced by `index.html`, nothing loads
//! from a network, the figures' data are snapshotted, and the page renders in a real browser
//! (Debian's Chromium, headless: `scripts/test.sh` installs it; MODEL_TOOL_NO_BROWSER=1 skips
//! that part on purpose): the model views' bones on their rendered pixels, and the 3-D view
//! drawn, turned, zoomed and switched by the page's self-test.
//!
//! MODEL_TOOL_REVIEW_IMAGES=1 also writes the review screenshots under tests/review/.

mod common;

use common::browser;
use common::tool;
use model_tool::report::html::{Scenario, report};
use model_tool::simulation::Simulation;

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
    // Nothing from a network: no external URLs, and the one script inline (the SVGs have none;
    // the SVG namespace is a name, not a load).
    for (name, text) in std::iter::once(("index.html".to_string(), index.clone())).chain(
        svgs.iter()
            .map(|f| (f.to_string(), std::fs::read_to_string(dir.join(f)).unwrap())),
    ) {
        let cleaned = text.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
        for bad in ["http://", "https://", "<script src", "@import", "url("] {
            assert!(!cleaned.contains(bad), "{name} contains {bad}");
        }
        let scripts = cleaned.matches("<script").count();
        let expected = if name == "index.html" { 3 } else { 0 };
        assert_eq!(
            scripts, expected,
            "{name}: its scripts (two viewers' data and the viewer)"
        );
    }
    browser_renders(&dir);
}

/// Headless Chromium opens index.html without a load error or console message and draws
/// something.
fn browser_renders(dir: &std::path::Path) {
    let Some(chromium) = browser::chromium() else {
        return;
    };
    let shot = browser::screenshot(
        &chromium,
        &dir.join("index.html"),
        "",
        (1200, 1600),
        &dir.join("shot.png"),
    );
    let first = shot.at(0, 0);
    let differing = (0..shot.height)
        .flat_map(|y| (0..shot.width).map(move |x| (x, y)))
        .filter(|&(x, y)| shot.at(x, y) != first)
        .count();
    // Not blank: the headings, the chart and the tables cover well over 1 % of the page.
    assert!(
        differing * 100 > shot.width * shot.height,
        "the screenshot is (nearly) blank: {differing} pixels differ"
    );
}

#[test]
fn the_figures_draw_the_simulations_values() {
    let m = common::model_file("models/shoulder_girdle.xml");
    let s = Simulation::run(&m, &common::garner_shim_targets(&m), false).unwrap();
    let (files, data) = initial_report(&m, &s);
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
    use model_tool::report::model_view::{Anatomy, View, model_view};
    use model_tool::report::scene::{Scene, scapula_caption};
    let (m, s, rest) = default_simulation();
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
    let scene = Scene::of_exercise(&m, e, &rest);
    for view in View::ALL {
        let svg = model_view(&m, &scene, view);
        let (what, values) = caption.split_once(": ").unwrap();
        assert!(
            svg.contains(&format!(">{what}:</text>")) && svg.contains(&format!(">{values}</text>")),
            "{view:?}"
        );
        // Each bone's outline at rest in grey, beneath the posture's: the default model's four
        // (clavicle, scapula, humerus shaft and epicondyle axis).
        assert_eq!(svg.matches("data-rest=").count(), 4, "{view:?}");
        assert_eq!(svg.matches("data-bone=").count(), 4, "{view:?}");
        assert!(svg.rfind("data-rest=") < svg.find("data-bone="));
    }
}

#[test]
fn a_view_draws_only_the_obstacles_its_paths_touch() {
    use model_tool::kinematics::Frames;
    use model_tool::model::Obstacle;
    use model_tool::path::MusclePaths;
    use model_tool::report::model_view::{View, model_view};
    use model_tool::report::scene::Scene;
    let (m, s, rest) = default_simulation();
    let (mut touched, mut drawn, mut every) = (0, 0, 0);
    for e in &s.exercises {
        let mut frames = Frames::new(&m);
        frames.update(&m, &e.coordinates);
        let mut paths = MusclePaths::new(&m);
        paths.update(&m, &frames, false);
        let scene = Scene::of_exercise(&m, e, &rest);
        for view in View::ALL {
            let svg = model_view(&m, &scene, view);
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

/// The default model, its simulation of the Garner & Shim targets, and its rest pose.
/// The report of the one scenario "initial": `m` and its simulation `s`.
fn initial_report(
    m: &model_tool::model::Model,
    s: &Simulation,
) -> (Vec<(String, String)>, model_tool::report::html::FigureData) {
    report(
        &[Scenario {
            name: "initial",
            model: m,
            simulation: s,
        }],
        None,
        "",
    )
    .unwrap()
}

fn default_simulation() -> (model_tool::model::Model, Simulation, Vec<f64>) {
    let m = common::model_file("models/shoulder_girdle.xml");
    let s = Simulation::run(&m, &common::garner_shim_targets(&m), false).unwrap();
    let rest = model_tool::kinematics::ConstraintSolver::new(&m)
        .unwrap()
        .default_pose;
    (m, s, rest)
}

/// The `points` of the SVG element carrying `tag`, in px.
fn element_points(svg: &str, tag: &str) -> Vec<(f64, f64)> {
    let line = svg
        .lines()
        .find(|l| l.contains(tag))
        .unwrap_or_else(|| panic!("no element with {tag}"));
    let points = line
        .split("points=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap();
    points
        .split(' ')
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

fn hex(colour: &str) -> [u8; 3] {
    let v = |k: usize| u8::from_str_radix(&colour[1 + 2 * k..3 + 2 * k], 16).unwrap();
    [v(0), v(1), v(2)]
}

/// Within 8 of `colour` in every channel (anti-aliasing leaves the middle of a line exact).
fn near(pixel: [u8; 3], colour: [u8; 3]) -> bool {
    pixel.iter().zip(colour).all(|(&p, c)| p.abs_diff(c) <= 8)
}

/// Where review images go: tests/review/ when asked for, else the test's own folder.
fn review_dir(dir: &std::path::Path) -> std::path::PathBuf {
    if std::env::var("MODEL_TOOL_REVIEW_IMAGES").as_deref() == Ok("1") {
        let review = common::root("tests/review");
        std::fs::create_dir_all(&review).unwrap();
        review
    } else {
        dir.to_path_buf()
    }
}

#[test]
fn the_views_draw_recognisable_bones_in_a_browser() {
    use model_tool::kinematics::Frames;
    use model_tool::report::model_view::{BONE, BONE_FILL, View, model_view};
    use model_tool::report::scene::{BoneShape, Scene};
    let (m, s, rest) = default_simulation();
    let dir = common::test_dir("views");
    let review = review_dir(&dir);
    let chromium = browser::chromium();
    for exercise in ["elev_mid", "pro_mid"] {
        let e = s.exercises.iter().find(|e| e.exercise == exercise).unwrap();
        let scene = Scene::of_exercise(&m, e, &rest);
        // The scapula's landmarks are not coplanar: AC lies 3.6 cm off the plane of AA, TS, AI
        // (docs/report.md: why its outline is their hull).
        let at = |name: &str| m.markers[m.marker_index(name).unwrap()].location;
        let normal = (at("TS") - at("AA"))
            .cross(&(at("AI") - at("AA")))
            .normalize();
        let off = (at("AC") - at("AA")).dot(&normal).abs();
        assert!((off - 0.036).abs() < 5e-4, "AC is {off} m off the plane");
        // The humerus's segment runs from the GH marker to the elbow's at the posture.
        let mut frames = Frames::new(&m);
        frames.update(&m, &e.coordinates);
        let humerus = scene
            .bones
            .iter()
            .find(|b| b.body == "humerus" && b.shape == BoneShape::Segment && b.markers[0] == "GH")
            .unwrap();
        for (name, p) in humerus.markers.iter().zip(&humerus.points) {
            let mk = &m.markers[m.marker_index(name).unwrap()];
            let at = frames.point(mk.body, &mk.location);
            assert!((at - nalgebra::Vector3::from(*p)).norm() < 1e-12, "{name}");
        }
        let Some(chromium) = &chromium else {
            continue;
        };
        for view in View::ALL {
            let svg = model_view(&m, &scene, view);
            let file = dir.join(format!("{exercise}_{}.svg", view.name()));
            std::fs::write(&file, &svg).unwrap();
            let png = review.join(format!("{exercise}_{}.png", view.name()));
            let shot = browser::screenshot(chromium, &file, "", (480, 590), &png);
            let what = format!("{exercise}, {} view", view.name());
            // The bone colour along GH → elbow: 17 points from 10 % to 90 % of the way; paths
            // crossing the shaft may cover a few.
            let ends = element_points(&svg, "data-bone=\"humerus\" data-markers=\"GH elbow\"");
            let (a, b) = (ends[0], ends[1]);
            let on_bone = (0..17)
                .filter(|&k| {
                    let t = 0.1 + 0.05 * k as f64;
                    let x = a.0 + t * (b.0 - a.0);
                    let y = a.1 + t * (b.1 - a.1);
                    near(shot.at(x.round() as usize, y.round() as usize), hex(BONE))
                })
                .count();
            assert!(
                on_bone >= 13,
                "{what}: {on_bone} of 17 points along the humerus are bone"
            );
            // The scapula's fill at its outline's centroid (by area), over a 5 × 5 px patch.
            let outline = element_points(&svg, "data-bone=\"scapula\"");
            let n = outline.len();
            let (mut area, mut cx, mut cy) = (0.0, 0.0, 0.0);
            for k in 0..n {
                let (p, q) = (outline[k], outline[(k + 1) % n]);
                let cross = p.0 * q.1 - q.0 * p.1;
                area += cross / 2.0;
                cx += (p.0 + q.0) * cross;
                cy += (p.1 + q.1) * cross;
            }
            let (cx, cy) = (cx / (6.0 * area), cy / (6.0 * area));
            let filled = (-2..=2)
                .flat_map(|dy| (-2..=2).map(move |dx| (dx, dy)))
                .filter(|&(dx, dy)| {
                    let x = (cx.round() as i64 + dx) as usize;
                    let y = (cy.round() as i64 + dy) as usize;
                    near(shot.at(x, y), hex(BONE_FILL))
                })
                .count();
            assert!(
                filled >= 13,
                "{what}: {filled} of 25 pixels at the scapula's centroid are its fill"
            );
            // Exactly the touched obstacles are drawn.
            assert_eq!(
                svg.matches("data-muscle=").count(),
                scene.obstacles.len(),
                "{what}"
            );
        }
    }
}

#[test]
fn the_3d_view_draws_turns_zooms_and_switches_in_a_browser() {
    use model_tool::report::scene::Scene;
    use model_tool::report::viewer;
    let (m, s, rest) = default_simulation();
    let targets = common::garner_shim_targets(&m);
    let statics =
        model_tool::static_simulation::StaticSimulation::run(&m, &targets, false).unwrap();
    let dir = common::test_dir("viewer");
    let (files, _) = initial_report(&m, &s);
    for (name, text) in &files {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let static_index = model_tool::report::static_html::index(
        &[model_tool::report::static_html::StaticScenario {
            name: "initial",
            model: &m,
            simulation: &statics,
        }],
        None,
        "",
    );
    std::fs::write(dir.join("static.html"), &static_index).unwrap();
    // The viewer alone, for the review images.
    let scenes: Vec<Scene> = s
        .exercises
        .iter()
        .map(|e| Scene::of_exercise(&m, e, &rest))
        .collect();
    std::fs::write(
        dir.join("viewer.html"),
        format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>viewer</title></head><body style=\"margin:8px;font-family:sans-serif\">\n{}<script>\n{}</script></body></html>\n",
            viewer::viewer(&m, &scenes),
            viewer::SCRIPT
        ),
    )
    .unwrap();
    let Some(chromium) = browser::chromium() else {
        return;
    };
    for page in ["index.html", "static.html"] {
        let dom = browser::dom(&chromium, &dir.join(page), "#selftest");
        let json = dom
            .split("<pre id=\"viewer-selftest\">")
            .nth(1)
            .and_then(|r| r.split("</pre>").next())
            .unwrap_or_else(|| panic!("{page}: the self-test wrote no result"));
        let result: serde_json::Value = serde_json::from_str(json).unwrap();
        assert_eq!(result["errors"], serde_json::json!([]), "{page}");
        let viewers = result["viewers"].as_array().unwrap();
        assert_eq!(viewers.len(), 1, "{page}");
        let v = &viewers[0];
        let pixels = v["width"].as_f64().unwrap() * v["height"].as_f64().unwrap();
        let share = |key: &str| v[key].as_f64().unwrap() / pixels;
        // Drawn: bones, paths and the ellipsoid cover over 5 % of the canvas; a 60 px drag, a
        // zoom and the next exercise each change over 1 % of it.
        assert!(share("drawn") > 0.05, "{page}: {v}");
        for key in ["dragged", "zoomed", "switched"] {
            assert!(share(key) > 0.01, "{page}: {key}: {v}");
        }
    }
    let review = review_dir(&dir);
    for (fragment, name) in [("", "viewer_3d.png"), ("#selftest", "viewer_3d_turned.png")] {
        let shot = browser::screenshot(
            &chromium,
            &dir.join("viewer.html"),
            fragment,
            (660, 600),
            &review.join(name),
        );
        let first = shot.at(0, 0);
        assert!((0..shot.height).any(|y| (0..shot.width).any(|x| shot.at(x, y) != first)));
    }
}
