//! The HTML report of static-method scenarios: `index.html` alone, self-contained (the model
//! views inline, its one script inline, no fonts or images from anywhere), with per scenario the
//! forces and their errors, the activations as a heat map, the thorax's contact forces, the
//! model at each maximum (paths as wide as their activation) and in a 3-D view, the stabilised
//! joints' reactions and the scapula's rotations at the maxima, then the tables as text.

use super::model_view::{View, model_view};
use super::provenance::Provenance;
use super::scene::Scene;
use super::statics::to_tables;
use super::viewer;
use crate::format::write::escape;
use crate::model::Model;
use crate::simulation::contact_points;
use crate::static_simulation::{StaticSimulation, error_pct};
use std::fmt::Write;

/// One scenario: a model and its static simulation.
pub struct StaticScenario<'a> {
    pub name: &'a str,
    pub model: &'a Model,
    pub simulation: &'a StaticSimulation,
}

/// The colour of `t` ∈ [0, 1] on a sequential scale from white to `to` (r, g, b).
fn shade(t: f64, to: (u8, u8, u8)) -> String {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mix = |c: u8| (255.0 + (f64::from(c) - 255.0) * t).round() as u8;
    format!("#{:02x}{:02x}{:02x}", mix(to.0), mix(to.1), mix(to.2))
}

/// Vermillion and blue (Okabe–Ito), the report's active and passive colours.
const ACTIVE: (u8, u8, u8) = (0xd5, 0x5e, 0x00);
const PUSH: (u8, u8, u8) = (0x00, 0x72, 0xb2);

/// A table of `rows` (label, values per exercise), each cell shaded by `scale(value)` and
/// printed with `decimals`.
fn heat_table(
    o: &mut String,
    corner: &str,
    exercises: &[&str],
    rows: &[(String, Vec<f64>)],
    scale: &dyn Fn(f64) -> f64,
    colour: (u8, u8, u8),
    decimals: usize,
) {
    let _ = write!(o, "<table class=\"heat\">\n<tr><th>{}</th>", escape(corner));
    for e in exercises {
        let _ = write!(o, "<th>{}</th>", escape(e));
    }
    o.push_str("</tr>\n");
    for (label, values) in rows {
        let _ = write!(o, "<tr><th>{}</th>", escape(label));
        for &v in values {
            let t = scale(v);
            let ink = if t > 0.6 { "#fff" } else { "#111" };
            let _ = write!(
                o,
                "<td style=\"background:{};color:{ink}\">{v:.decimals$}</td>",
                shade(t, colour)
            );
        }
        o.push_str("</tr>\n");
    }
    o.push_str("</table>\n");
}

/// `index.html` of the `scenarios`; a `provenance` is shown in the page's footer; `section`
/// (HTML) precedes the scenarios.
pub fn index(
    scenarios: &[StaticScenario],
    provenance: Option<&Provenance>,
    section: &str,
) -> String {
    let title = scenarios.first().map_or("", |s| s.model.name.as_str());
    let mut o = String::new();
    let _ = writeln!(
        o,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>model-tool report (static method): {t}</title>\n<style>\nbody {{ font-family: sans-serif; margin: 2em; color: #111; }}\ntable {{ border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 12px; }}\nth, td {{ border: 1px solid #ddd; padding: 2px 6px; text-align: right; }}\nth {{ background: #f2f2f2; }}\npre {{ font-size: 12px; overflow-x: auto; background: #f7f7f7; padding: 1em; }}\n.views svg {{ width: 32%; height: auto; border: 1px solid #ddd; margin: 0.5em 0; }}\n</style>\n</head>\n<body>\n<h1>model-tool report (static method): {t}</h1>\n<p>Each exercise's force is the largest the muscles hold in static equilibrium with the thorax only pushing the scapula and the stabilised joints held (docs/method.md §8); the pattern shown is the least effort reaching it.</p>",
        t = escape(title)
    );
    o.push_str(section);
    for s in scenarios {
        let sim = s.simulation;
        let exercises: Vec<&str> = sim.exercises.iter().map(|e| e.exercise()).collect();
        let _ = writeln!(o, "<h2>Scenario: {}</h2>", escape(s.name));
        let _ = writeln!(
            o,
            "<h3>Forces (N) and errors (%)</h3>\n<p>Σ|error| {:.1} %.</p>",
            sim.total_abs_error_pct()
        );
        let forces = vec![
            (
                "measured".to_string(),
                sim.exercises.iter().map(|e| e.target.force).collect(),
            ),
            (
                "static".to_string(),
                sim.exercises.iter().map(|e| e.force()).collect(),
            ),
            (
                "error %".to_string(),
                sim.exercises.iter().map(error_pct).collect(),
            ),
        ];
        heat_table(&mut o, "", &exercises, &forces, &|_| 0.0, ACTIVE, 1);
        let _ = writeln!(
            o,
            "<h3>Activations</h3>\n<p>Least effort at the maximal force: 0 passive (white), 1 full (vermillion).</p>"
        );
        let activations: Vec<(String, Vec<f64>)> = s
            .model
            .muscles
            .iter()
            .enumerate()
            .map(|(i, m)| {
                (
                    m.name.clone(),
                    sim.exercises.iter().map(|e| e.activations[i]).collect(),
                )
            })
            .collect();
        heat_table(
            &mut o,
            "muscle",
            &exercises,
            &activations,
            &|a| a,
            ACTIVE,
            2,
        );
        let contacts: Vec<(String, Vec<f64>)> = contact_points(s.model)
            .enumerate()
            .map(|(j, (constraint, point))| {
                (
                    format!("{constraint} {point}"),
                    sim.exercises
                        .iter()
                        .map(|e| e.pattern.contact_forces[j])
                        .collect(),
                )
            })
            .collect();
        let largest = contacts
            .iter()
            .flat_map(|(_, v)| v.iter().copied())
            .fold(0.0_f64, f64::max)
            .max(1.0);
        let _ = writeln!(
            o,
            "<h3>Contact forces (N)</h3>\n<p>The thorax's push on each scapular contact point (it never pulls); shaded up to the largest, {largest:.1} N.</p>"
        );
        heat_table(
            &mut o,
            "point",
            &exercises,
            &contacts,
            &|n| n / largest,
            PUSH,
            1,
        );
        let scenes: Vec<Scene> = sim
            .exercises
            .iter()
            .map(|e| Scene::of_static(s.model, e, &sim.rest))
            .collect();
        let _ = writeln!(
            o,
            "<h3>The model at each maximum</h3>\n<p>Paths vermillion where active (a &gt; 0.05), blue where passive, as wide as their activation; the bones at rest in grey.</p>\n<div class=\"views\">"
        );
        for scene in &scenes {
            for view in View::ALL {
                o.push_str(&model_view(s.model, scene, view));
            }
        }
        let _ = writeln!(
            o,
            "</div>\n<h3>The model in 3-D</h3>\n{}",
            viewer::viewer(s.model, &scenes)
        );
        let _ = writeln!(
            o,
            "<h3>Tables</h3>\n<pre>{}</pre>",
            escape(&to_tables(s.model, sim))
        );
    }
    if let Some(p) = provenance {
        o.push_str(&p.html_footer());
    }
    if !scenarios.is_empty() {
        let _ = writeln!(o, "<script>\n{}</script>", viewer::SCRIPT);
    }
    o.push_str("</body>\n</html>\n");
    o
}
