//! A simulation's outputs: the JSON scripts rely on, a CSV of the exercises, and the
//! thesis-format tables (Tables 2–5, Appendices A and C).

use crate::format::write::format_number;
use crate::model::Model;
use crate::simulation::{Simulation, contact_points, error_pct};
use serde::Serialize;
use std::fmt::Write;

#[derive(Serialize)]
struct JsonMuscle<'a> {
    name: &'a str,
    optimal_fiber_length_m: f64,
    tendon_slack_length_m: f64,
    max_isometric_force_n: f64,
    volume_m3: Option<f64>,
}

#[derive(Serialize)]
struct JsonMuscleInExercise<'a> {
    name: &'a str,
    activation: &'static str,
    gain: f64,
    musculotendon_length_m: f64,
    fiber_length_m: f64,
    normalized_fiber_length: f64,
    active_force_n: f64,
    passive_force_n: f64,
    total_force_n: f64,
}

#[derive(Serialize)]
struct JsonExercise<'a> {
    name: &'a str,
    protocol: &'a str,
    target_force_n: f64,
    force_n: f64,
    error_pct: f64,
    target_elevation_rad: f64,
    elevation_rad: f64,
    target_protraction_rad: f64,
    protraction_rad: f64,
    coordinates: serde_json::Map<String, serde_json::Value>,
    posture_family: &'a str,
    at_limit: Option<&'a str>,
    contact_forces: Vec<JsonContact<'a>>,
    muscles: Vec<JsonMuscleInExercise<'a>>,
}

#[derive(Serialize)]
struct JsonContact<'a> {
    constraint: &'a str,
    point: &'a str,
    /// N, positive pushing the point off the surface; negative: the constraint pulls.
    normal_force_n: f64,
}

#[derive(Serialize)]
struct Json<'a> {
    model: &'a str,
    total_abs_error_pct: f64,
    muscles: Vec<JsonMuscle<'a>>,
    exercises: Vec<JsonExercise<'a>>,
}

/// The simulation's JSON document (and the base of `fit`'s).
pub fn to_json_value(model: &Model, s: &Simulation) -> serde_json::Value {
    let json = Json {
        model: &s.model,
        total_abs_error_pct: s.total_abs_error_pct(),
        muscles: model
            .muscles
            .iter()
            .map(|m| JsonMuscle {
                name: &m.name,
                optimal_fiber_length_m: m.optimal_fiber_length.value,
                tendon_slack_length_m: m.tendon_slack_length.value,
                max_isometric_force_n: m.max_isometric_force(),
                volume_m3: match m.strength {
                    crate::model::Strength::Volume(v) => Some(v),
                    crate::model::Strength::MaxIsometricForce(_) => None,
                },
            })
            .collect(),
        exercises: s
            .exercises
            .iter()
            .zip(&s.contacts)
            .map(|(e, contacts)| JsonExercise {
                name: &e.exercise,
                protocol: &e.protocol,
                target_force_n: e.target.force,
                force_n: e.force,
                error_pct: error_pct(e),
                target_elevation_rad: e.target.elevation,
                elevation_rad: e.elevation,
                target_protraction_rad: e.target.protraction,
                protraction_rad: e.protraction,
                coordinates: model
                    .coordinates
                    .iter()
                    .zip(&e.coordinates)
                    .map(|(c, &v)| (c.name.clone(), serde_json::json!(v)))
                    .collect(),
                posture_family: &e.family,
                at_limit: e.at_limit.as_deref(),
                contact_forces: contact_points(model)
                    .zip(contacts)
                    .map(|((constraint, point), &f)| JsonContact {
                        constraint,
                        point,
                        normal_force_n: f,
                    })
                    .collect(),
                muscles: model
                    .muscles
                    .iter()
                    .zip(&e.muscles)
                    .map(|(m, r)| JsonMuscleInExercise {
                        name: &m.name,
                        activation: r.activation.symbol(),
                        gain: r.gain,
                        musculotendon_length_m: r.length,
                        fiber_length_m: r.state.fiber_length,
                        normalized_fiber_length: r.state.normalized_fiber_length,
                        active_force_n: r.state.active_force,
                        passive_force_n: r.state.passive_force,
                        total_force_n: r.state.force,
                    })
                    .collect(),
            })
            .collect(),
    };
    serde_json::to_value(json).expect("results serialise")
}

pub fn to_json(model: &Model, s: &Simulation) -> String {
    pretty(&to_json_value(model, s))
}

/// A JSON document as printed: indented, with a final newline.
pub fn pretty(v: &serde_json::Value) -> String {
    let mut text = serde_json::to_string_pretty(v).expect("results serialise");
    text.push('\n');
    text
}

/// One row per exercise: target and simulated force, error, angles, then the coordinates.
pub fn to_csv(model: &Model, s: &Simulation) -> String {
    let mut header = vec![
        "exercise",
        "protocol",
        "target_force_n",
        "force_n",
        "error_pct",
        "target_elevation_rad",
        "elevation_rad",
        "target_protraction_rad",
        "protraction_rad",
    ]
    .into_iter()
    .map(String::from)
    .collect::<Vec<_>>();
    header.extend(model.coordinates.iter().map(|c| format!("q_{}", c.name)));
    let mut out = header.join(",");
    out.push('\n');
    for e in &s.exercises {
        let mut row = vec![e.exercise.clone(), e.protocol.clone()];
        row.extend(
            [
                e.target.force,
                e.force,
                error_pct(e),
                e.target.elevation,
                e.elevation,
                e.target.protraction,
                e.protraction,
            ]
            .map(format_number),
        );
        row.extend(e.coordinates.iter().map(|&v| format_number(v)));
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// The maximal-force postures as a pose file for `inspect --poses`: `pose` (the exercise) and
/// one column per coordinate, rad.
pub fn to_poses_csv(model: &Model, s: &Simulation) -> String {
    poses_csv(
        model,
        s.exercises
            .iter()
            .map(|e| (e.exercise.as_str(), e.coordinates.as_slice())),
    )
}

/// A pose file (`inspect --poses`) of labelled postures.
pub fn poses_csv<'a>(model: &Model, poses: impl Iterator<Item = (&'a str, &'a [f64])>) -> String {
    let mut out = String::from("pose");
    for c in &model.coordinates {
        out.push(',');
        out.push_str(&c.name);
    }
    out.push('\n');
    for (label, q) in poses {
        out.push_str(label);
        for &v in q {
            out.push(',');
            out.push_str(&format_number(v));
        }
        out.push('\n');
    }
    out
}

/// A table's header: `first` in `width` characters, then one column of 9 per exercise.
pub fn column_header(o: &mut String, exercises: &[&str], first: &str, width: usize) {
    let _ = write!(o, "{first:<width$}");
    for n in exercises {
        let _ = write!(o, " {n:>9}");
    }
    o.push('\n');
}

/// The thesis-format tables of a simulation: Table 2 (activations), Table 3 (joint angles),
/// Table 4 (angles achieved), Table 5 (forces and errors), Appendix A (forces per muscle),
/// Appendix C (fibre lengths).
pub fn to_tables(model: &Model, s: &Simulation) -> String {
    let mut o = String::new();
    let names: Vec<&str> = s.exercises.iter().map(|e| e.exercise.as_str()).collect();
    let header = |o: &mut String, first: &str, width: usize| column_header(o, &names, first, width);
    let _ = writeln!(o, "Model '{}': {} exercises\n", s.model, s.exercises.len());
    let _ = writeln!(
        o,
        "Table 2: activations (1 active, 0 passive, - negligible gain)"
    );
    header(&mut o, "muscle", 10);
    for (i, m) in model.muscles.iter().enumerate() {
        let _ = write!(o, "{:<10}", m.name);
        for e in &s.exercises {
            let _ = write!(o, " {:>9}", e.muscles[i].activation.symbol());
        }
        o.push('\n');
    }
    let _ = writeln!(
        o,
        "\nTable 3: joint angles at the maximal-force posture (rad)"
    );
    header(&mut o, "coordinate", 22);
    for (c, coord) in model.coordinates.iter().enumerate() {
        let _ = write!(o, "{:<22}", coord.name);
        for e in &s.exercises {
            let _ = write!(o, " {:>9.3}", e.coordinates[c]);
        }
        o.push('\n');
    }
    let _ = writeln!(o, "\nTable 4: shoulder angles, target and simulated (rad)");
    let _ = writeln!(
        o,
        "{:<10} {:>10} {:>10} {:>10} {:>10}  posture",
        "exercise", "elev tgt", "elev sim", "prot tgt", "prot sim"
    );
    for e in &s.exercises {
        let _ = writeln!(
            o,
            "{:<10} {:>10.5} {:>10.5} {:>10.5} {:>10.5}  {}",
            e.exercise,
            e.target.elevation,
            e.elevation,
            e.target.protraction,
            e.protraction,
            e.at_limit
                .as_deref()
                .map_or(String::from("interior optimum"), |l| format!(
                    "at a limit: {l}"
                ))
        );
    }
    let _ = writeln!(o, "\nTable 5: exercise forces (N)");
    let _ = writeln!(
        o,
        "{:<10} {:>12} {:>12} {:>9}",
        "exercise", "experimental", "simulated", "% error"
    );
    for e in &s.exercises {
        let _ = writeln!(
            o,
            "{:<10} {:>12.1} {:>12.1} {:>9.1}",
            e.exercise,
            e.target.force,
            e.force,
            error_pct(e)
        );
    }
    let _ = writeln!(
        o,
        "{:<10} {:>12} {:>12} {:>9.1}",
        "TOTAL",
        "",
        "",
        s.total_abs_error_pct()
    );
    for (title, pick) in [
        ("Appendix A: total muscle force (N)", 0),
        ("Appendix A: active muscle force (N)", 1),
        ("Appendix A: passive muscle force (N)", 2),
    ] {
        let _ = writeln!(o, "\n{title}");
        header(&mut o, "muscle", 10);
        for (i, m) in model.muscles.iter().enumerate() {
            let _ = write!(o, "{:<10}", m.name);
            for e in &s.exercises {
                let st = &e.muscles[i].state;
                let v = [st.force, st.active_force, st.passive_force][pick];
                let _ = write!(o, " {v:>9.1}");
            }
            o.push('\n');
        }
    }
    let _ = writeln!(
        o,
        "\nAppendix C: fibre lengths (m), mean, standard deviation, Lom, mean/Lom (%)"
    );
    let _ = write!(o, "{:<10}", "muscle");
    for n in &names {
        let _ = write!(o, " {n:>9}");
    }
    let _ = writeln!(o, " {:>9} {:>9} {:>9} {:>7}", "mean", "std dev", "Lom", "%");
    for (i, m) in model.muscles.iter().enumerate() {
        let lengths: Vec<f64> = s
            .exercises
            .iter()
            .map(|e| e.muscles[i].state.fiber_length)
            .collect();
        let mean = lengths.iter().sum::<f64>() / lengths.len() as f64;
        let sd = (lengths.iter().map(|l| (l - mean).powi(2)).sum::<f64>()
            / (lengths.len().max(2) - 1) as f64)
            .sqrt();
        let _ = write!(o, "{:<10}", m.name);
        for l in &lengths {
            let _ = write!(o, " {l:>9.3}");
        }
        let lom = m.optimal_fiber_length.value;
        let _ = writeln!(
            o,
            " {mean:>9.3} {sd:>9.3} {lom:>9.4} {:>7.1}",
            mean / lom * 100.0
        );
    }
    if !model.constraints.is_empty() {
        let _ = writeln!(
            o,
            "\nContact forces: the surface's normal force on each contact point (N; negative: the bilateral constraint pulls, where a real scapula would lift off)"
        );
        header(&mut o, "point", 24);
        for (k, (constraint, point)) in contact_points(model).enumerate() {
            let _ = write!(o, "{:<24}", format!("{constraint} {point}"));
            for c in &s.contacts {
                let _ = write!(o, " {:>9.1}", c[k]);
            }
            o.push('\n');
        }
    }
    o
}
