//! A static simulation's outputs (docs/method.md §8): the forces and errors, the least-effort
//! activations (a Table 2 with fractions), the thorax's push on each contact point, the
//! stabilised joints' reaction moments, the scapula's rotations at the maximum against rest, and
//! what limits each force (the largest-force programme's multipliers); as tables and as JSON.

use super::simulation::column_header;
use crate::exercise::statics::StaticResult;
use crate::format::write::format_number;
use crate::model::Model;
use crate::simulation::contact_points;
use crate::static_simulation::{StaticSimulation, error_pct};
use serde::Serialize;
use std::fmt::Write;

#[derive(Serialize)]
struct JsonMuscle<'a> {
    name: &'a str,
    /// In [0, 1]: the activation whose equilibrium force is the muscle's force.
    activation: f64,
    force_n: f64,
    passive_force_n: f64,
    full_force_n: f64,
    musculotendon_length_m: f64,
    /// l/Lom at the muscle's force.
    normalized_fiber_length: f64,
    /// ∂F*/∂A_m: N of exercise force per N of the muscle's full force (≥ 0; > 0 where the
    /// muscle at full activation limits the force).
    force_per_full_force: f64,
    /// ∂F*/∂P_m: per N of its passive force (≤ 0; < 0 where an antagonist's passive force
    /// limits it).
    force_per_passive_force: f64,
}

#[derive(Serialize)]
struct JsonContact<'a> {
    constraint: &'a str,
    point: &'a str,
    /// N, the thorax pushing the point off its surface (never negative).
    normal_force_n: f64,
}

#[derive(Serialize)]
struct JsonExercise<'a> {
    name: &'a str,
    protocol: &'a str,
    target_force_n: f64,
    force_n: f64,
    error_pct: f64,
    coordinates: serde_json::Map<String, serde_json::Value>,
    /// The scapula's coordinates at the maximum minus at rest, rad.
    scapula_from_rest_rad: serde_json::Map<String, serde_json::Value>,
    contact_forces: Vec<JsonContact<'a>>,
    /// Per stabilised coordinate, the moment the structures the model leaves out supply, N·m.
    stabilised_reactions_nm: serde_json::Map<String, serde_json::Value>,
    /// Per free coordinate, ∂F*/∂τ: N of exercise force per N·m of an external moment applied
    /// there in its positive sense (from the equilibrium row's multiplier; one of several where
    /// the optimal vertex is degenerate).
    force_per_moment_n_per_nm: serde_json::Map<String, serde_json::Value>,
    muscles: Vec<JsonMuscle<'a>>,
}

#[derive(Serialize)]
struct Json<'a> {
    model: &'a str,
    method: &'static str,
    total_abs_error_pct: f64,
    exercises: Vec<JsonExercise<'a>>,
}

fn by_name(
    model: &Model,
    values: impl Iterator<Item = (usize, f64)>,
) -> serde_json::Map<String, serde_json::Value> {
    values
        .map(|(c, v)| (model.coordinates[c].name.clone(), serde_json::json!(v)))
        .collect()
}

/// The static simulation's JSON document.
pub fn to_json_value(model: &Model, s: &StaticSimulation) -> serde_json::Value {
    let points: Vec<(&str, &str)> = contact_points(model).collect();
    let json = Json {
        model: &s.model,
        method: "static",
        total_abs_error_pct: s.total_abs_error_pct(),
        exercises: s
            .exercises
            .iter()
            .map(|e| JsonExercise {
                name: e.exercise(),
                protocol: &e.target.protocol,
                target_force_n: e.target.force,
                force_n: e.force(),
                error_pct: error_pct(e),
                coordinates: by_name(model, e.coordinates().iter().copied().enumerate()),
                scapula_from_rest_rad: by_name(
                    model,
                    s.scapula(model)
                        .into_iter()
                        .map(|(c, rest)| (c, e.coordinates()[c] - rest)),
                ),
                contact_forces: points
                    .iter()
                    .zip(&e.pattern.contact_forces)
                    .map(|(&(constraint, point), &n)| JsonContact {
                        constraint,
                        point,
                        normal_force_n: n,
                    })
                    .collect(),
                stabilised_reactions_nm: by_name(model, e.reactions.iter().copied()),
                force_per_moment_n_per_nm: by_name(model, e.force_per_moment()),
                muscles: model
                    .muscles
                    .iter()
                    .enumerate()
                    .map(|(i, m)| JsonMuscle {
                        name: &m.name,
                        activation: e.activations[i],
                        force_n: e.pattern.muscle_forces[i],
                        passive_force_n: e.posture.bounds.passive[i],
                        full_force_n: e.posture.bounds.active[i],
                        musculotendon_length_m: e.posture.equilibrium.lengths[i],
                        normalized_fiber_length: crate::muscle::Unit::of(m)
                            .fibre_at_force(
                                e.posture.equilibrium.lengths[i],
                                e.pattern.muscle_forces[i],
                                0.0,
                            )
                            .fibre,
                        force_per_full_force: e.posture.largest.per_active[i],
                        force_per_passive_force: e.posture.largest.per_passive[i],
                    })
                    .collect(),
            })
            .collect(),
    };
    serde_json::to_value(json).expect("results serialise")
}

/// A muscle's value at an exercise (muscle index).
type Rate = dyn Fn(&StaticResult, usize) -> f64;

/// `v` for a 3-decimal table, a rate that rounds to zero printed without a sign (a muscle on its
/// passive bound has 0 · a negative rate, or a rounding's −1e-17).
fn unsigned_zero(v: f64) -> f64 {
    if v.abs() < 5e-4 { 0.0 } else { v }
}

/// The static simulation's tables.
pub fn to_tables(model: &Model, s: &StaticSimulation) -> String {
    let mut o = String::new();
    let names: Vec<&str> = s.exercises.iter().map(|e| e.exercise()).collect();
    let header = |o: &mut String, first: &str, width: usize| column_header(o, &names, first, width);
    let row = |o: &mut String,
               first: &str,
               width: usize,
               values: &mut dyn Iterator<Item = f64>,
               decimals: usize| {
        let _ = write!(o, "{first:<width$}");
        for v in values {
            let _ = write!(o, " {v:>9.decimals$}");
        }
        o.push('\n');
    };
    let _ = writeln!(
        o,
        "Model '{}': {} exercises, static method\n",
        s.model,
        s.exercises.len()
    );
    let _ = writeln!(o, "Forces (N) and errors (%)");
    let _ = writeln!(
        o,
        "{:<10} {:>9} {:>9} {:>9}",
        "exercise", "measured", "static", "error"
    );
    for e in &s.exercises {
        let _ = writeln!(
            o,
            "{:<10} {:>9.1} {:>9.1} {:>9.1}",
            e.exercise(),
            e.target.force,
            e.force(),
            error_pct(e)
        );
    }
    let _ = writeln!(o, "TOTAL |% error|: {:.1}", s.total_abs_error_pct());
    // A muscle × exercise table of `value` under `title`.
    let muscle_table = |o: &mut String, title: &str, value: &Rate, decimals: usize| {
        let _ = writeln!(o, "\n{title}");
        header(o, "muscle", 10);
        for (i, m) in model.muscles.iter().enumerate() {
            row(
                o,
                &m.name,
                10,
                &mut s.exercises.iter().map(|e| value(e, i)),
                decimals,
            );
        }
    };
    muscle_table(
        &mut o,
        "Activations (least effort at the maximal force; 1 full, 0 passive)",
        &|e, i| e.activations[i],
        2,
    );
    let _ = writeln!(
        o,
        "\nContact forces: the thorax's push on each contact point (N)"
    );
    header(&mut o, "point", 22);
    for (k, (constraint, point)) in contact_points(model).enumerate() {
        let label = format!("{constraint} {point}");
        row(
            &mut o,
            &label,
            22,
            &mut s.exercises.iter().map(|e| e.pattern.contact_forces[k]),
            1,
        );
    }
    let mut stabilised: Vec<usize> = s
        .exercises
        .iter()
        .flat_map(|e| e.reactions.iter().map(|r| r.0))
        .collect();
    stabilised.sort_unstable();
    stabilised.dedup();
    if !stabilised.is_empty() {
        let _ = writeln!(
            o,
            "\nStabilised joints: the reaction moment the structures left out supply (N·m)"
        );
        header(&mut o, "coordinate", 22);
        for &c in &stabilised {
            // NaN where an exercise's protocol does not stabilise the coordinate.
            let at = |e: &StaticResult| {
                e.reactions
                    .iter()
                    .find(|r| r.0 == c)
                    .map_or(f64::NAN, |r| r.1)
            };
            row(
                &mut o,
                &model.coordinates[c].name,
                22,
                &mut s.exercises.iter().map(at),
                2,
            );
        }
    }
    // What limits each force: the programme's multipliers.
    let mut free: Vec<usize> = s
        .exercises
        .iter()
        .flat_map(|e| e.posture.equilibrium.free.iter().copied())
        .collect();
    free.sort_unstable();
    free.dedup();
    let _ = writeln!(
        o,
        "\nWhat limits the force: N of force per N·m of external moment at each free coordinate (its equilibrium row's multiplier)"
    );
    header(&mut o, "coordinate", 22);
    for &c in &free {
        let at = |e: &StaticResult| {
            e.force_per_moment()
                .find(|m| m.0 == c)
                .map_or(f64::NAN, |m| unsigned_zero(m.1))
        };
        row(
            &mut o,
            &model.coordinates[c].name,
            22,
            &mut s.exercises.iter().map(at),
            3,
        );
    }
    muscle_table(
        &mut o,
        "What limits the force: N of force per N of each muscle's full force (> 0: at full activation, its strength limits the force)",
        &|e, i| unsigned_zero(e.posture.largest.per_active[i]),
        3,
    );
    muscle_table(
        &mut o,
        "What limits the force: N of force per N of each muscle's passive force (< 0: its passive force, as an antagonist, limits the force)",
        &|e, i| unsigned_zero(e.posture.largest.per_passive[i]),
        3,
    );
    // The first-order force the antagonists' passive forces cost: Σ P_m·∂F*/∂P_m over the
    // muscles whose passive force limits it.
    let cost = |e: &StaticResult| -> f64 {
        let l = &e.posture.largest;
        (0..model.muscles.len())
            .map(|i| e.posture.bounds.passive[i] * l.per_passive[i].min(0.0))
            .sum::<f64>()
    };
    row(
        &mut o,
        "Σ P·rate",
        10,
        &mut s.exercises.iter().map(|e| unsigned_zero(cost(e))),
        1,
    );
    let _ = writeln!(
        o,
        "(Σ P·rate: N of force the antagonists' passive forces cost, to first order)"
    );
    let _ = writeln!(o, "\nThe scapula at the maximum relative to rest (rad)");
    header(&mut o, "coordinate", 22);
    for (c, rest) in s.scapula(model) {
        row(
            &mut o,
            &model.coordinates[c].name,
            22,
            &mut s.exercises.iter().map(|e| e.coordinates()[c] - rest),
            3,
        );
    }
    o
}

/// One row per exercise: target and static force, error, then the coordinates.
pub fn to_csv(model: &Model, s: &StaticSimulation) -> String {
    let mut header: Vec<String> = [
        "exercise",
        "protocol",
        "target_force_n",
        "force_n",
        "error_pct",
    ]
    .map(String::from)
    .to_vec();
    header.extend(model.coordinates.iter().map(|c| format!("q_{}", c.name)));
    let mut out = header.join(",");
    out.push('\n');
    for e in &s.exercises {
        let mut row = vec![e.target.exercise.clone(), e.target.protocol.clone()];
        row.extend([e.target.force, e.force(), error_pct(e)].map(format_number));
        row.extend(e.coordinates().iter().map(|&v| format_number(v)));
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// The maximal-force postures as a pose file for `inspect --poses`.
pub fn to_poses_csv(model: &Model, s: &StaticSimulation) -> String {
    super::simulation::poses_csv(
        model,
        s.exercises.iter().map(|e| (e.exercise(), e.coordinates())),
    )
}
