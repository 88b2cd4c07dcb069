//! `inspect`: muscle lengths, moment arms and path points at given poses.
//!
//! A pose is the model's default with the listed coordinates replaced. When no dependent
//! coordinate is listed they are solved from the constraints; when all of them are listed (in
//! particular when every coordinate is) the pose is used as given and its constraint residual
//! reported; listing only some of them is an error.

use crate::diagnostic::{Diagnostic, Span};
use crate::format::poses::GivenPose;
use crate::format::write::format_number;
use crate::kinematics::constraint::TOLERANCE;
use crate::kinematics::{ConstraintError, ConstraintSolver, Frames};
use crate::model::Model;
use crate::path::MusclePaths;
use serde::Serialize;

#[derive(Clone, Debug, Serialize)]
pub struct MuscleAtPose {
    pub name: String,
    pub length_m: f64,
    /// Per coordinate, m, r = −∂L/∂q (OpenSim's sign).
    pub moment_arms_m: Vec<f64>,
    /// The path in the ground (thorax) frame, m: end points, via points, contact points and arc
    /// samples.
    pub path_points: Vec<[f64; 3]>,
    pub in_contact: bool,
    pub inside_obstacle: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct PoseResult {
    pub pose: String,
    /// Largest |g| of the constraints at the pose used.
    pub constraint_residual: f64,
    /// The pose used, per coordinate, rad.
    pub coordinates: Vec<f64>,
    pub muscles: Vec<MuscleAtPose>,
}

#[derive(Debug, thiserror::Error)]
pub enum InspectError {
    #[error("pose '{pose}': {source}")]
    Constraint {
        pose: String,
        source: ConstraintError,
    },
    #[error("the model's default pose: {0}")]
    Default(ConstraintError),
    #[error(
        "pose '{pose}': it lists dependent coordinate(s) {listed} but not {missing}; list all of a model's dependent coordinates (used as given) or none (solved)"
    )]
    PartialDependents {
        pose: String,
        listed: String,
        missing: String,
    },
}

/// Evaluates `poses` (or the solved default pose when `None`).
pub fn inspect(
    model: &Model,
    poses: Option<&[GivenPose]>,
) -> Result<Vec<PoseResult>, InspectError> {
    let solver = ConstraintSolver::new(model).map_err(InspectError::Default)?;
    let mut frames = Frames::new(model);
    let mut paths = MusclePaths::new(model);
    let default = [GivenPose {
        label: "default".into(),
        values: vec![None; model.coordinates.len()],
        value_at: vec![None; model.coordinates.len()],
        at: 0,
    }];
    let poses = poses.unwrap_or(&default);
    let mut out = Vec::with_capacity(poses.len());
    for given in poses {
        let mut q = solver.default_pose.clone();
        for (qi, v) in q.iter_mut().zip(&given.values) {
            if let Some(v) = v {
                *qi = *v;
            }
        }
        let listed: Vec<usize> = solver
            .dependent
            .iter()
            .copied()
            .filter(|&d| given.values[d].is_some())
            .collect();
        if listed.is_empty() {
            solver.solve(model, &mut q, &mut frames).map_err(|source| {
                InspectError::Constraint {
                    pose: given.label.clone(),
                    source,
                }
            })?;
        } else if listed.len() == solver.dependent.len() {
            frames.update(model, &q);
        } else {
            let names = |f: &dyn Fn(usize) -> bool| {
                solver
                    .dependent
                    .iter()
                    .filter(|&&d| f(d))
                    .map(|&d| model.coordinates[d].name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            return Err(InspectError::PartialDependents {
                pose: given.label.clone(),
                listed: names(&|d| given.values[d].is_some()),
                missing: names(&|d| given.values[d].is_none()),
            });
        }
        paths.update(model, &frames, true);
        let muscles = model
            .muscles
            .iter()
            .enumerate()
            .map(|(i, m)| MuscleAtPose {
                name: m.name.clone(),
                length_m: paths.lengths[i],
                moment_arms_m: paths.moment_arms_of(i).to_vec(),
                path_points: paths
                    .points(model, &frames, i)
                    .iter()
                    .map(|p| [p.x, p.y, p.z])
                    .collect(),
                in_contact: paths.flags[i].in_contact,
                inside_obstacle: paths.flags[i].inside_obstacle,
            })
            .collect();
        out.push(PoseResult {
            pose: given.label.clone(),
            constraint_residual: solver.residual(model, &frames),
            coordinates: q,
            muscles,
        });
    }
    Ok(out)
}

/// What a user should know about the poses as given: each value outside its coordinate's range
/// (used as given), and each pose whose constraint residual exceeds the solver's tolerance (its
/// dependent coordinates were listed, so not solved). Warnings at their place in the poses file.
pub fn warnings(model: &Model, poses: &[GivenPose], results: &[PoseResult]) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for (given, result) in poses.iter().zip(results) {
        for (c, coordinate) in model.coordinates.iter().enumerate() {
            let Some(v) = given.values[c] else { continue };
            if v < coordinate.min || v > coordinate.max {
                out.push(Diagnostic::warning(
                    Span::at(given.value_at[c].unwrap_or(given.at)),
                    format!(
                        "pose '{}': {} = {} is outside its range [{}, {}] rad; used as given",
                        given.label,
                        coordinate.name,
                        format_number(v),
                        format_number(coordinate.min),
                        format_number(coordinate.max)
                    ),
                ));
            }
        }
        if result.constraint_residual > TOLERANCE {
            out.push(Diagnostic::warning(
                Span::at(given.at),
                format!(
                    "pose '{}': the contact points are off the constraint surface (residual {:.3e}, tolerance {:.0e}): its dependent coordinates are listed, so they are used as given; leave them out to have them solved",
                    given.label, result.constraint_residual, TOLERANCE
                ),
            ));
        }
    }
    out
}

/// CSV, one row per pose and muscle: `pose,muscle,length_m,constraint_residual`, `q_<c>` for
/// every coordinate, `ma_<c>` for every coordinate.
pub fn to_csv(model: &Model, results: &[PoseResult]) -> String {
    let mut header = vec![
        "pose".to_string(),
        "muscle".into(),
        "length_m".into(),
        "constraint_residual".into(),
    ];
    header.extend(model.coordinates.iter().map(|c| format!("q_{}", c.name)));
    header.extend(model.coordinates.iter().map(|c| format!("ma_{}", c.name)));
    let mut out = header.join(",");
    out.push('\n');
    for r in results {
        for m in &r.muscles {
            let mut row = vec![
                csv_field(&r.pose),
                csv_field(&m.name),
                format_number(m.length_m),
                format_number(r.constraint_residual),
            ];
            row.extend(r.coordinates.iter().map(|&v| format_number(v)));
            row.extend(m.moment_arms_m.iter().map(|&v| format_number(v)));
            out.push_str(&row.join(","));
            out.push('\n');
        }
    }
    out
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[derive(Serialize)]
struct JsonPose<'a> {
    pose: &'a str,
    constraint_residual: f64,
    coordinates: serde_json::Map<String, serde_json::Value>,
    muscles: Vec<JsonMuscle<'a>>,
}

#[derive(Serialize)]
struct JsonMuscle<'a> {
    name: &'a str,
    length_m: f64,
    moment_arms_m: serde_json::Map<String, serde_json::Value>,
    in_contact: bool,
    inside_obstacle: bool,
    path_points_m: &'a [[f64; 3]],
}

/// JSON: the CSV's content per pose, keyed by coordinate name, plus each muscle's path points.
pub fn to_json(model: &Model, results: &[PoseResult]) -> String {
    let by_name = |values: &[f64]| {
        model
            .coordinates
            .iter()
            .zip(values)
            .map(|(c, &v)| (c.name.clone(), serde_json::json!(v)))
            .collect::<serde_json::Map<_, _>>()
    };
    let poses: Vec<JsonPose> = results
        .iter()
        .map(|r| JsonPose {
            pose: &r.pose,
            constraint_residual: r.constraint_residual,
            coordinates: by_name(&r.coordinates),
            muscles: r
                .muscles
                .iter()
                .map(|m| JsonMuscle {
                    name: &m.name,
                    length_m: m.length_m,
                    moment_arms_m: by_name(&m.moment_arms_m),
                    in_contact: m.in_contact,
                    inside_obstacle: m.inside_obstacle,
                    path_points_m: &m.path_points,
                })
                .collect(),
        })
        .collect();
    let mut s = serde_json::to_string_pretty(&poses).expect("results serialise");
    s.push('\n');
    s
}
