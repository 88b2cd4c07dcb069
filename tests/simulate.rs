//! `simulate` on the default model: each reported posture is a fixed point that meets the
//! protocol and the targets, and a maximum of the force along its family; the thesis-format
//! output and the comparison with the thesis's Tables 2 and 5 are snapshotted.

mod common;

use model_tool::diagnostic::{Diagnostics, SourceFile};
use model_tool::exercise::Simulator;
use model_tool::exercise::posture::Posture;
use model_tool::format::targets::{Target, read_targets};
use model_tool::kinematics::Frames;
use model_tool::report::simulation::{to_json_value, to_tables};
use model_tool::simulation::{Simulation, error_pct};
use std::sync::OnceLock;

fn targets(m: &model_tool::model::Model) -> Vec<Target> {
    common::garner_shim_targets(m)
}

fn simulated() -> &'static (model_tool::model::Model, Simulation) {
    static S: OnceLock<(model_tool::model::Model, Simulation)> = OnceLock::new();
    S.get_or_init(|| {
        let m = common::model_file("models/shoulder_girdle.xml");
        let s = Simulation::run(&m, &targets(&m), false).unwrap();
        (m, s)
    })
}

#[test]
fn every_reported_posture_meets_its_protocol_and_targets() {
    let (m, s) = simulated();
    let sim = Simulator::new(m, false).unwrap();
    let mut frames = Frames::new(m);
    for e in &s.exercises {
        assert!(
            (e.elevation - e.target.elevation).abs() <= 1e-4,
            "{}",
            e.exercise
        );
        assert!(
            (e.protraction - e.target.protraction).abs() <= 1e-4,
            "{}",
            e.exercise
        );
        frames.update(m, &e.coordinates);
        assert!(
            sim.solver.residual(m, &frames) <= 1e-12,
            "{}: constraint",
            e.exercise
        );
        for (c, coord) in m.coordinates.iter().enumerate() {
            assert!(
                e.coordinates[c] >= coord.min && e.coordinates[c] <= coord.max,
                "{}: {} out of range",
                e.exercise,
                coord.name
            );
        }
        let p = &m.protocols[m.protocol_index(&e.protocol).unwrap()];
        let apparatus = frames.point(p.apparatus.body, &p.apparatus.location);
        let centre = frames.origin[m.joints[p.humeral_joint].child];
        let u = (apparatus - centre).normalize();
        assert!(
            u.dot(&p.humeral_direction) > 1.0 - 1e-12,
            "{}: humeral axis",
            e.exercise
        );
        for &(c, v) in &p.fixed {
            assert_eq!(e.coordinates[c], v);
        }
    }
}

#[test]
fn re_simulating_a_reported_posture_gives_the_reported_force_and_activations() {
    let (m, s) = simulated();
    let sim = Simulator::new(m, false).unwrap();
    for e in &s.exercises {
        let (force, muscles) = sim
            .force_at(
                &e.exercise,
                m.protocol_index(&e.protocol).unwrap(),
                &e.coordinates,
            )
            .unwrap();
        assert!(
            (force - e.force).abs() <= 1e-9 * e.force.abs().max(1.0),
            "{}: {force} vs {}",
            e.exercise,
            e.force
        );
        for (a, b) in muscles.iter().zip(&e.muscles) {
            assert_eq!(a.activation, b.activation, "{}", e.exercise);
        }
        // The force is Σ gain·muscle force, each muscle at the activation its gain asks for.
        let sum: f64 = e.muscles.iter().map(|r| r.gain * r.state.force).sum();
        assert!((sum - e.force).abs() < 1e-9 * e.force.abs().max(1.0));
        for r in &e.muscles {
            assert!((r.state.active_force + r.state.passive_force - r.state.force).abs() < 1e-6);
            assert_eq!(
                r.activation == model_tool::exercise::Activation::On,
                r.gain > 0.01
            );
        }
    }
}

#[test]
fn each_posture_is_a_maximum_along_its_family() {
    let (m, s) = simulated();
    let sim = Simulator::new(m, false).unwrap();
    let mut reference = Frames::new(m);
    reference.update(m, &sim.solver.default_pose);
    for e in &s.exercises {
        let protocol = m.protocol_index(&e.protocol).unwrap();
        let posture = Posture::new(
            m,
            &sim.solver,
            &reference,
            &m.protocols[protocol],
            e.target.elevation,
            e.target.protraction,
        )
        .unwrap();
        // Both ways along the family's tangent (a step in one coordinate would miss the
        // family where it folds back in that coordinate).
        let mut towards = nalgebra::DVector::zeros(posture.unknowns.len() + 1);
        towards[0] = 1.0;
        let here = posture.point(e.coordinates.clone(), &towards).unwrap();
        for step in [-2e-3, 2e-3] {
            let Some(q) = posture.along(&here, step) else {
                continue; // the family ends there: the optimum is at a limit
            };
            // A posture with an end inside its obstacle is no candidate (docs/method.md §6):
            // pro_front's maximum sits where rmjt3's insertion reaches its cylinder.
            let (f, _) = match sim.force_at(&e.exercise, protocol, &q) {
                Err(model_tool::exercise::ExerciseError::Geometry {
                    source: model_tool::exercise::GeometryError::InsideObstacle(_),
                    ..
                }) => continue,
                other => other.unwrap(),
            };
            assert!(
                f <= e.force + 1e-6 * e.force.abs(),
                "{}: {f} at {step:+} beats {}",
                e.exercise,
                e.force
            );
        }
    }
}

#[test]
fn thesis_format_tables_and_the_comparison_with_the_thesis() {
    let (m, s) = simulated();
    // Thesis Table 2 (activations) and Table 5 'Initial' (forces), tests/data/thesis/.
    let table2 = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/thesis/table2_activations.csv"
    ))
    .unwrap();
    let table5 = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/thesis/table5_forces.csv"
    ))
    .unwrap();
    let mut lines = table2.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (mut agree, mut cells) = (0, 0);
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let i = m.muscle_index(f[0]).unwrap();
        for (k, ex) in header.iter().enumerate().skip(1) {
            let e = s.exercises.iter().find(|e| e.exercise == *ex).unwrap();
            let ours = e.muscles[i].activation.symbol() == "1";
            cells += 1;
            if ours == (f[k] == "1") {
                agree += 1;
            }
        }
    }
    let mut comparison = format!(
        "Table 2 activation cells that agree with the thesis: {agree} of {cells}\n\nexercise   thesis initial (N)  ours (N)  ours % error  thesis % error\n"
    );
    for line in table5.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let Some(e) = s.exercises.iter().find(|e| e.exercise == f[0]) else {
            continue;
        };
        let thesis: f64 = f[2].parse::<f64>().unwrap().abs();
        comparison.push_str(&format!(
            "{:10} {:>18.0} {:>9.1} {:>13.1} {:>15}\n",
            f[0],
            thesis,
            e.force,
            error_pct(e),
            f[3]
        ));
    }
    comparison.push_str(&format!(
        "TOTAL |% error|: ours {:.1}, thesis 403\n",
        s.total_abs_error_pct()
    ));
    println!("{comparison}");
    common::with_snapshots("", || {
        insta::assert_snapshot!("simulate_default_vs_thesis", comparison);
        insta::assert_snapshot!("simulate_default_tables", to_tables(m, s));
    });
    // The JSON has what scripts rely on.
    let v = to_json_value(m, s);
    assert_eq!(v["exercises"].as_array().unwrap().len(), 12);
    for key in [
        "name",
        "protocol",
        "target_force_n",
        "force_n",
        "error_pct",
        "target_elevation_rad",
        "elevation_rad",
        "target_protraction_rad",
        "protraction_rad",
        "coordinates",
        "muscles",
    ] {
        assert!(!v["exercises"][0][key].is_null(), "{key}");
    }
    for key in [
        "name",
        "activation",
        "gain",
        "musculotendon_length_m",
        "fiber_length_m",
        "normalized_fiber_length",
        "active_force_n",
        "passive_force_n",
        "total_force_n",
    ] {
        assert!(!v["exercises"][0]["muscles"][0][key].is_null(), "{key}");
    }
    let total: f64 = v["exercises"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["error_pct"].as_f64().unwrap().abs())
        .sum();
    assert!((total - v["total_abs_error_pct"].as_f64().unwrap()).abs() < 1e-9);
}

#[test]
fn bad_targets_get_positioned_errors() {
    let m = common::model_file("models/shoulder_girdle.xml");
    let protocols: Vec<&str> = m.protocols.iter().map(|p| p.name.as_str()).collect();
    let text = "exercise,protocol,force_n,elevation_rad,protraction_rad\nelev_lo,elevaton,1331.5,-0.05729,0.00506\nelev_lo,elevation,-5,0,0\nx,depression,abc,0,0\n";
    let src = SourceFile::new("t.csv", text);
    let mut d = Diagnostics::default();
    assert!(read_targets(&src, &protocols, &mut d).is_none());
    let lines: Vec<String> = d
        .into_sorted()
        .iter()
        .map(|x| src.locate(x).to_string())
        .collect();
    assert_eq!(
        lines,
        [
            "t.csv:2:9: error: exercise 'elev_lo': the model has no protocol 'elevaton'; did you mean `elevation`? (expected one of `elevation`, `depression`, `protraction`, `retraction`)",
            "t.csv:3:1: error: exercise 'elev_lo' is listed twice",
            "t.csv:3:19: error: column 'force_n': the measured force must be a positive magnitude in N, found -5",
            "t.csv:4:14: error: column 'force_n': expected a finite number; `abc` is not a number",
        ]
    );
}

/// docs/model.md "Obstacles": no path dips more than 0.5 mm deeper into the thorax ellipsoid
/// than its deeper attachment, at the default pose or any simulated posture (0.5 mm: the
/// criterion the chest obstacles were placed by; the ellipsoid itself only approximates the
/// rib cage to several millimetres).
#[test]
fn no_path_passes_through_the_thorax_at_the_default_pose_or_the_12_postures() {
    use model_tool::path::MusclePaths;
    use model_tool::path::clearance::dip;
    let (m, s) = simulated();
    let sim = Simulator::new(m, false).unwrap();
    let mut poses = vec![("default".to_string(), sim.solver.default_pose.clone())];
    poses.extend(
        s.exercises
            .iter()
            .map(|e| (e.exercise.clone(), e.coordinates.clone())),
    );
    let paths = MusclePaths::new(m);
    let mut frames = Frames::new(m);
    let mut worst = (0.0f64, String::new());
    for (pose, q) in &poses {
        frames.update(m, q);
        for (i, muscle) in m.muscles.iter().enumerate() {
            let x = dip(&m.constraints[0], &frames, &paths.points(m, &frames, i)).excess();
            assert!(
                x <= 5e-4,
                "{} at {pose}: {:.2} mm deeper than its attachments",
                muscle.name,
                x * 1e3
            );
            if x > worst.0 {
                worst = (x, format!("{} at {pose}", muscle.name));
            }
        }
    }
    // The measure is live: without its chest cylinder latissimus ltdt cuts deep at some pose.
    let mut bare = m.clone();
    let ltdt = bare.muscles.iter().position(|x| x.name == "ltdt").unwrap();
    bare.muscles[ltdt].path.obstacle = None;
    let bare_paths = MusclePaths::new(&bare);
    let deepest = poses
        .iter()
        .map(|(_, q)| {
            frames.update(&bare, q);
            dip(
                &bare.constraints[0],
                &frames,
                &bare_paths.points(&bare, &frames, ltdt),
            )
            .excess()
        })
        .fold(0.0, f64::max);
    assert!(deepest > 0.02, "straight ltdt dips only {deepest}");
}

/// The traced posture families (src/exercise/family.rs): every point meets the posture
/// equations, each end lies exactly on the range bound that ends it, and the trace goes round
/// the folds where the family coordinate turns back (the parameterisation by one coordinate
/// that broke there made the maximal force jump, docs/fit.md).
#[test]
fn each_posture_family_is_traced_round_its_folds_to_its_range_ends() {
    use model_tool::exercise::family::End;
    let (m, _) = simulated();
    let sim = Simulator::new(m, false).unwrap();
    let mut reference = Frames::new(m);
    reference.update(m, &sim.solver.default_pose);
    let mut folds = 0;
    for t in &targets(m) {
        let family = sim.family(t).unwrap();
        let protocol = m.protocol_index(&t.protocol).unwrap();
        let posture = Posture::new(
            m,
            &sim.solver,
            &reference,
            &m.protocols[protocol],
            t.elevation,
            t.protraction,
        )
        .unwrap();
        let points = &family.trace.points;
        assert!(points.len() > 10, "{}: {} points", t.exercise, points.len());
        for p in points {
            assert!(
                posture.residuals(&p.q).amax() <= 1e-12,
                "{}: a traced point misses the equations",
                t.exercise
            );
            assert!(posture.check(&p.q).is_ok(), "{}", t.exercise);
        }
        for (end, p) in family
            .trace
            .ends
            .iter()
            .zip([&points[0], points.last().unwrap()])
        {
            let End::Range(c, bound) = end else {
                panic!("{}: the family ends otherwise: {end:?}", t.exercise)
            };
            assert_eq!(p.q[*c], *bound, "{}", t.exercise);
        }
        // A fold: the family coordinate's share of the tangent changes sign.
        let turns = points
            .windows(2)
            .filter(|w| w[0].tangent[0] * w[1].tangent[0] < 0.0)
            .count();
        if turns > 0 {
            folds += 1;
        }
    }
    eprintln!("{folds} of 12 families fold back in their family coordinate");
    assert!(
        folds > 0,
        "no family folds: the test no longer covers the folds"
    );
}
