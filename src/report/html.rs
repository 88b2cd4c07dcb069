//! The HTML report: `index.html` with the figures (SVG files beside it, referenced by name), a
//! 3-D view per scenario and the thesis-format tables, self-contained (its one script is inline;
//! no fonts or anything else from a network).

use super::figures::{FigureError, ForceFigure, LENGTH_BAND, MuscleFigure, Scale};
use super::model_view::{View, model_view};
use super::provenance::Provenance;
use super::scene::Scene;
use super::simulation::to_tables;
use super::viewer;
use crate::format::write::escape;
use crate::model::Model;
use crate::simulation::Simulation;
use serde::Serialize;
use std::fmt::Write;

/// A muscle figure's value for muscle `i` at an exercise.
type PerMuscle<'a> = Box<dyn Fn(usize, &crate::exercise::ExerciseResult) -> f64 + 'a>;

/// One scenario of the report: a model and its simulation.
pub struct Scenario<'a> {
    pub name: &'a str,
    pub model: &'a Model,
    pub simulation: &'a Simulation,
}

/// The figures' data, as the tests snapshot them.
#[derive(Serialize)]
pub struct FigureData {
    pub forces: ForceFigure,
    pub muscles: Vec<(String, MuscleFigure)>,
}

/// The files of a report: (file name, contents), `index.html` first; and the figures' data. A
/// `provenance` is shown in the page's footer; `section` (HTML) follows the forces figure.
pub fn report(
    scenarios: &[Scenario],
    provenance: Option<&Provenance>,
    section: &str,
) -> Result<(Vec<(String, String)>, FigureData), FigureError> {
    let forces = ForceFigure::new(
        &scenarios
            .iter()
            .map(|s| (s.name, s.simulation))
            .collect::<Vec<_>>(),
    );
    let mut files: Vec<(String, String)> = vec![("forces.svg".into(), forces.svg()?)];
    let mut muscles = Vec::new();
    let mut body = String::new();
    let _ = writeln!(
        body,
        "<h2>Exercise forces</h2>\n<p>Measured and simulated maximal forces per exercise (the thesis's Figure 28, B.1–B.5).</p>\n<img src=\"forces.svg\" alt=\"exercise forces, measured and simulated\">"
    );
    body.push_str(section);
    for s in scenarios {
        let m = s.model;
        let lengths = Scale::Diverging { band: LENGTH_BAND };
        let per_muscle: [(&str, &str, &str, Scale, PerMuscle); 4] = [
            (
                "fibre",
                "Fibre length",
                "l / Lom",
                lengths,
                Box::new(|i, e| e.muscles[i].state.normalized_fiber_length),
            ),
            (
                "tendon",
                "Tendon length",
                "l_T / Lst",
                lengths,
                Box::new(|i, e| {
                    e.muscles[i].state.tendon_length / m.muscles[i].tendon_slack_length.value
                }),
            ),
            (
                "active",
                "Active muscle force",
                "F / Fom",
                Scale::Sequential,
                Box::new(|i, e| {
                    e.muscles[i].state.active_force / m.muscles[i].max_isometric_force()
                }),
            ),
            (
                "passive",
                "Passive muscle force",
                "F / Fom",
                Scale::Sequential,
                Box::new(|i, e| {
                    e.muscles[i].state.passive_force / m.muscles[i].max_isometric_force()
                }),
            ),
        ];
        let _ = writeln!(body, "<h2>Scenario: {}</h2>", escape(s.name));
        for (key, title, quantity, scale, value) in per_muscle {
            let figure = MuscleFigure::new(title, quantity, scale, m, s.simulation, value);
            let file = format!("{}_{key}.svg", s.name);
            files.push((file.clone(), figure.svg()?));
            let _ = writeln!(
                body,
                "<h3>{title} per muscle and exercise ({quantity})</h3>\n<img src=\"{file}\" alt=\"{title}, {}\">",
                escape(s.name)
            );
            muscles.push((format!("{}_{key}", s.name), figure));
        }
        let _ = writeln!(
            body,
            "<h3>The model at each exercise posture</h3>\n<div class=\"views\">"
        );
        // Rest: the default pose with the constraints solved.
        let rest = crate::kinematics::ConstraintSolver::new(m)
            .map_err(|e| FigureError(e.to_string()))?
            .default_pose;
        let scenes: Vec<Scene> = s
            .simulation
            .exercises
            .iter()
            .map(|e| Scene::of_exercise(m, e, &rest))
            .collect();
        for (e, scene) in s.simulation.exercises.iter().zip(&scenes) {
            for view in View::ALL {
                let file = format!("{}_{}_{}.svg", s.name, e.exercise, view.name());
                files.push((file.clone(), model_view(m, scene, view)));
                let _ = writeln!(
                    body,
                    "<img src=\"{file}\" alt=\"{} at {}, {} view\">",
                    escape(s.name),
                    escape(&e.exercise),
                    view.name()
                );
            }
        }
        let _ = writeln!(
            body,
            "</div>\n<h3>The model in 3-D</h3>\n{}<h3>Tables</h3>\n<pre>{}</pre>",
            viewer::viewer(m, &scenes),
            escape(&to_tables(m, s.simulation))
        );
    }
    let mut index = String::new();
    let _ = writeln!(
        index,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>model-tool report: {}</title>\n<style>\nbody {{ font-family: sans-serif; margin: 2em; color: #111; }}\nimg {{ max-width: 100%; border: 1px solid #ddd; margin: 0.5em 0; }}\n.views img {{ width: 32%; }}\npre {{ font-size: 12px; overflow-x: auto; background: #f7f7f7; padding: 1em; }}\n</style>\n</head>\n<body>\n<h1>model-tool report: {}</h1>",
        escape(&scenarios[0].model.name),
        escape(&scenarios[0].model.name)
    );
    index.push_str(&body);
    if let Some(p) = provenance {
        index.push_str(&p.html_footer());
    }
    let _ = writeln!(index, "<script>\n{}</script>", viewer::SCRIPT);
    index.push_str("</body>\n</html>\n");
    files.insert(0, ("index.html".into(), index));
    Ok((files, FigureData { forces, muscles }))
}
