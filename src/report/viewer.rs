//! The report's 3-D view of a scenario: a canvas that turns (drag) and zooms (wheel), with a
//! selector for the exercise, drawn by the page's own small script (`viewer.js`) from the same
//! scenes as the SVG views, embedded as JSON. Nothing is loaded from anywhere.

use super::model_view::{
    ACTIVE, Anatomy, BONE, BONE_FILL, BONE_WIDTH, CONTACT, OBSTACLE, PASSIVE, REST, REST_FILL,
};
use super::scene::Scene;
use crate::format::write::escape;
use crate::model::Model;
use serde::Serialize;
use serde_json::Value;

/// The viewer's script, once per page, after the viewers.
pub const SCRIPT: &str = include_str!("viewer.js");

/// The canvas, px.
const WIDTH: u32 = 640;
const HEIGHT: u32 = 480;
/// Coordinates are written to 1 µm, well below a pixel at any zoom the viewer allows.
const DECIMALS: i32 = 6;

#[derive(Serialize)]
struct Colours {
    active: &'static str,
    passive: &'static str,
    bone: &'static str,
    bone_fill: &'static str,
    bone_width: f64,
    rest: &'static str,
    rest_fill: &'static str,
    obstacle: &'static str,
    contact: &'static str,
}

/// The thorax's directions (`Anatomy`), which the viewer turns about.
#[derive(Serialize)]
struct Directions {
    lateral: [f64; 3],
    up: [f64; 3],
    anterior: [f64; 3],
}

#[derive(Serialize)]
struct Data<'a> {
    anatomy: Directions,
    colours: Colours,
    exercises: &'a [Scene],
}

/// The viewer of `scenes` (one per exercise) of `model`, as an HTML fragment with its data.
pub fn viewer(model: &Model, scenes: &[Scene]) -> String {
    let a = Anatomy::of(model);
    let data = Data {
        anatomy: Directions {
            lateral: a.lateral.into(),
            up: a.up.into(),
            anterior: a.anterior.into(),
        },
        colours: Colours {
            active: ACTIVE,
            passive: PASSIVE,
            bone: BONE,
            bone_fill: BONE_FILL,
            bone_width: BONE_WIDTH,
            rest: REST,
            rest_fill: REST_FILL,
            obstacle: OBSTACLE,
            contact: CONTACT,
        },
        exercises: scenes,
    };
    let mut value = serde_json::to_value(&data).unwrap_or(Value::Null);
    round(&mut value);
    // Inside <script>, "</" would end it: JSON may write "<" as \u003c.
    let json = value.to_string().replace('<', "\\u003c");
    format!(
        "<div class=\"viewer\">\n<p><label>Exercise <select></select></label> drag to turn, wheel to zoom</p>\n<canvas width=\"{WIDTH}\" height=\"{HEIGHT}\" aria-label=\"{}\"></canvas>\n<p class=\"caption\"></p>\n<script type=\"application/json\">{json}</script>\n</div>\n",
        escape(&format!("3-D view of {}", model.name))
    )
}

/// Every number of `v` to DECIMALS places.
fn round(v: &mut Value) {
    match v {
        Value::Number(n) => {
            if let Some(x) = n.as_f64().filter(|_| n.is_f64()) {
                let scale = 10f64.powi(DECIMALS);
                if let Some(r) = serde_json::Number::from_f64((x * scale).round() / scale) {
                    *n = r;
                }
            }
        }
        Value::Array(items) => items.iter_mut().for_each(round),
        Value::Object(fields) => fields.values_mut().for_each(round),
        _ => {}
    }
}
