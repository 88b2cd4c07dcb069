//! A model view (the thesis's Figures 17, 21, 22): a `Scene` in orthographic projection, as SVG.
//!
//! Drawn bottom to top: the thorax ellipsoid's shadow, lightly shaded; the bones at rest in grey;
//! the touched obstacles in light grey; the bones (long bones as thick segments, the scapula as
//! the filled shadow of its landmarks); the muscle paths, active in vermillion, passive in blue, under the static
//! method as wide as their activation; the scapular contact points.

use super::scene::{BoneShape, Outline, Point, Scene};
use crate::model::Model;
use nalgebra::{Matrix2, Matrix2x3, Matrix3, Vector2, Vector3};
use serde::Serialize;
use std::fmt::Write;

/// Active and passive muscle paths (the thesis's red and blue, as Okabe–Ito vermillion and
/// blue).
pub const ACTIVE: &str = "#D55E00";
pub const PASSIVE: &str = "#0072B2";
/// The bones: a long bone's segment and outline strokes, and a flat bone's fill.
pub const BONE: &str = "#7A5C3A";
pub const BONE_FILL: &str = "#E3D3B0";
/// The bones at rest.
pub const REST: &str = "#BBBBBB";
pub const REST_FILL: &str = "#EEEEEE";
/// Touched obstacles, lighter than any path.
pub const OBSTACLE: &str = "#C4C4C4";
/// The scapular contact points (Okabe–Ito bluish green).
pub const CONTACT: &str = "#009E73";
/// A long bone's segment width, px.
pub const BONE_WIDTH: f64 = 7.0;
/// The view's drawing square, px; the title and caption above it, the legend below.
const SIZE: f64 = 480.0;
const TOP: f64 = 60.0;
const BOTTOM: f64 = 50.0;

/// An orthographic view: from the front, from the subject's right side, or from above. None is
/// mirrored: the screen's right × up points at the viewer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum View {
    /// From the front: the subject's right on the viewer's left.
    Anterior,
    /// From the subject's right side: anterior to the viewer's right.
    Lateral,
    /// From above: anterior up, the subject's right on the viewer's right.
    Superior,
}

impl View {
    pub const ALL: [View; 3] = [View::Anterior, View::Lateral, View::Superior];

    /// The screen's right and up in the ground frame, from the model's anatomical directions
    /// (lateral, up, anterior).
    pub fn axes(self, anatomy: &Anatomy) -> (Vector3<f64>, Vector3<f64>) {
        match self {
            View::Anterior => (-anatomy.lateral, anatomy.up),
            View::Lateral => (anatomy.anterior, anatomy.up),
            View::Superior => (anatomy.lateral, anatomy.anterior),
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            View::Anterior => "anterior",
            View::Lateral => "lateral",
            View::Superior => "superior",
        }
    }
}

/// The thorax's anatomical directions in the ground frame.
#[derive(Clone, Debug, Serialize)]
pub struct Anatomy {
    pub lateral: Vector3<f64>,
    pub up: Vector3<f64>,
    pub anterior: Vector3<f64>,
}

impl Anatomy {
    /// From the model's angle measures, which define them (docs/method.md §6: elevation is
    /// atan2(v·up, v·lateral), protraction atan2(v·anterior, v·lateral)); without protocols,
    /// OpenSim's convention (x anterior, y up, z to the right).
    pub fn of(model: &Model) -> Self {
        match model.protocols.first() {
            Some(p) => Anatomy {
                lateral: p.protraction.zero.into_inner(),
                up: p.elevation.toward.into_inner(),
                anterior: p.protraction.toward.into_inner(),
            },
            None => Anatomy {
                lateral: Vector3::z(),
                up: Vector3::y(),
                anterior: Vector3::x(),
            },
        }
    }
}

/// A static path's width for activation `a`: 0.75 px passive to 3.75 px at full activation.
pub fn path_width(activation: Option<f64>) -> f64 {
    activation.map_or(1.5, |a| 0.75 + 3.0 * a.clamp(0.0, 1.0))
}

/// The orthographic outline of ellipsoid shape `s` (centre `c`) on the view rows `p`: the
/// ellipse c + L·(cos t, sin t), L Lᵀ = P S Pᵀ.
pub fn shadow(p: &Matrix2x3<f64>, s: &[[f64; 3]; 3], c: Vector2<f64>) -> Option<Vec<Vector2<f64>>> {
    let s = Matrix3::from_fn(|i, j| s[i][j]);
    let l: Matrix2<f64> = (p * s * p.transpose()).cholesky()?.l();
    Some(
        (0..=72)
            .map(|k| {
                let t = k as f64 * std::f64::consts::TAU / 72.0;
                c + l * Vector2::new(t.cos(), t.sin())
            })
            .collect(),
    )
}

/// `scene` of `model` in `view`, as an SVG document.
pub fn model_view(model: &Model, scene: &Scene, view: View) -> String {
    let (right, up) = view.axes(&Anatomy::of(model));
    let rows = Matrix2x3::from_rows(&[right.transpose(), up.transpose()]);
    let project = |p: &Point| {
        let v = Vector3::from(*p);
        Vector2::new(right.dot(&v), up.dot(&v))
    };
    // Fit everything drawn, the ellipsoids' whole outlines too.
    let outlines: Vec<Vec<Vector2<f64>>> = scene
        .ellipsoids
        .iter()
        .filter_map(|e| shadow(&rows, &e.shape, project(&e.center)))
        .collect();
    let (mut lo, mut hi) = (
        Vector2::repeat(f64::INFINITY),
        Vector2::repeat(f64::NEG_INFINITY),
    );
    for p in scene
        .points()
        .map(project)
        .chain(outlines.iter().flatten().copied())
    {
        lo = lo.inf(&p);
        hi = hi.sup(&p);
    }
    let span = (hi - lo).max().max(1e-6) * 1.1;
    let mid = 0.5 * (lo + hi);
    let scale = SIZE / span;
    let px = |p: &Vector2<f64>| {
        (
            SIZE * (0.5 + (p.x - mid.x) / span),
            SIZE * (0.5 - (p.y - mid.y) / span) + TOP,
        )
    };
    let coords = |pts: &[Vector2<f64>]| {
        pts.iter()
            .map(|p| {
                let (x, y) = px(p);
                format!("{x:.1},{y:.1}")
            })
            .collect::<Vec<_>>()
            .join(" ")
    };
    let esc = crate::format::write::escape;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\">",
        w = SIZE as u32,
        h = (SIZE + TOP + BOTTOM) as u32
    );
    let _ = writeln!(o, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
    let _ = writeln!(
        o,
        "<text x=\"10\" y=\"20\" font-size=\"16\">{} — {} view</text>",
        esc(&scene.exercise),
        view.name()
    );
    // The caption on two lines: what, then the rotations.
    let (what, values) = scene
        .caption
        .split_once(": ")
        .unwrap_or((&scene.caption, ""));
    let _ = writeln!(
        o,
        "<text x=\"10\" y=\"38\" font-size=\"12\">{}:</text>\n<text x=\"10\" y=\"54\" font-size=\"12\">{}</text>",
        esc(what),
        esc(values)
    );
    for outline in &outlines {
        let _ = writeln!(
            o,
            "<polygon points=\"{}\" fill=\"#000000\" fill-opacity=\"0.06\" stroke=\"#999999\" stroke-width=\"1\" stroke-dasharray=\"4 3\" data-ellipsoid=\"\"/>",
            coords(outline)
        );
    }
    let bone = |o: &mut String, b: &super::scene::Bone, stroke: &str, fill: &str, tag: &str| {
        let pts: Vec<Vector2<f64>> = b.points.iter().map(project).collect();
        let body = format!("data-{tag}=\"{}\"", esc(&b.body));
        let _ = match b.shape {
            BoneShape::Polygon => writeln!(
                o,
                "<polygon points=\"{}\" fill=\"{fill}\" stroke=\"{stroke}\" stroke-width=\"1.5\" stroke-linejoin=\"round\" {body}/>",
                coords(&convex_hull(&pts))
            ),
            BoneShape::Segment => writeln!(
                o,
                "<polyline points=\"{}\" fill=\"none\" stroke=\"{stroke}\" stroke-width=\"{BONE_WIDTH:.1}\" stroke-linecap=\"round\" {body} data-markers=\"{}\"/>",
                coords(&pts),
                esc(&b.markers.join(" "))
            ),
            BoneShape::Joints => writeln!(
                o,
                "<polyline points=\"{}\" fill=\"none\" stroke=\"{stroke}\" stroke-width=\"3.0\" stroke-linejoin=\"round\" {body}/>",
                coords(&pts)
            ),
        };
    };
    for b in &scene.rest {
        bone(&mut o, b, REST, REST_FILL, "rest");
    }
    for ob in &scene.obstacles {
        // A cylinder's orthographic outline: the rectangle of its diameter along the projected
        // axis (a circle when the axis points at the viewer).
        let (muscle, shape) = match ob {
            Outline::Cylinder {
                muscle,
                from,
                to,
                radius,
            } => {
                let (a, b) = (project(from), project(to));
                let along = b - a;
                if along.norm() < 1e-3 * radius.max(1e-9) {
                    (muscle, Err((a, *radius)))
                } else {
                    let n = Vector2::new(-along.y, along.x).normalize() * *radius;
                    (muscle, Ok(vec![a + n, b + n, b - n, a - n]))
                }
            }
            Outline::Sphere {
                muscle,
                center,
                radius,
            } => (muscle, Err((project(center), *radius))),
        };
        let tag = format!("data-muscle=\"{}\"", esc(muscle));
        let _ = match shape {
            Ok(corners) => writeln!(
                o,
                "<polygon points=\"{}\" fill=\"none\" stroke=\"{OBSTACLE}\" stroke-width=\"0.8\" {tag}/>",
                coords(&corners)
            ),
            Err((c, r)) => {
                let (x, y) = px(&c);
                writeln!(
                    o,
                    "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"{:.1}\" fill=\"none\" stroke=\"{OBSTACLE}\" stroke-width=\"0.8\" {tag}/>",
                    r * scale
                )
            }
        };
    }
    for b in &scene.bones {
        bone(&mut o, b, BONE, BONE_FILL, "bone");
    }
    for p in &scene.paths {
        let pts: Vec<Vector2<f64>> = p.points.iter().map(project).collect();
        let _ = writeln!(
            o,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{:.2}\" stroke-linejoin=\"round\" data-path=\"{}\"/>",
            coords(&pts),
            if p.active { ACTIVE } else { PASSIVE },
            path_width(p.activation),
            esc(&p.muscle)
        );
    }
    for c in &scene.contacts {
        let (x, y) = px(&project(c));
        let _ = writeln!(
            o,
            "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"3.5\" fill=\"white\" stroke=\"{CONTACT}\" stroke-width=\"2\" data-contact=\"\"/>"
        );
    }
    // Legend and scale.
    let y = SIZE + TOP + 15.0;
    let width_note = if scene.paths.iter().any(|p| p.activation.is_some()) {
        "; width: activation"
    } else {
        ""
    };
    let _ = writeln!(
        o,
        "<line x1=\"10\" y1=\"{y}\" x2=\"30\" y2=\"{y}\" stroke=\"{ACTIVE}\" stroke-width=\"3\"/><text x=\"35\" y=\"{t}\" font-size=\"12\">active</text><line x1=\"90\" y1=\"{y}\" x2=\"110\" y2=\"{y}\" stroke=\"{PASSIVE}\" stroke-width=\"3\"/><text x=\"115\" y=\"{t}\" font-size=\"12\">passive{width_note}</text>",
        t = y + 4.0
    );
    let _ = writeln!(
        o,
        "<line x1=\"{x0}\" y1=\"{y}\" x2=\"{x1:.1}\" y2=\"{y}\" stroke=\"#000000\" stroke-width=\"2\"/><text x=\"{x2:.1}\" y=\"{t}\" font-size=\"12\">0.1 m</text>",
        x0 = SIZE - 60.0 - 0.1 * scale,
        x1 = SIZE - 60.0,
        x2 = SIZE - 55.0,
        t = y + 4.0
    );
    let _ = writeln!(
        o,
        "<text x=\"10\" y=\"{}\" font-size=\"11\">bones brown, at rest grey; contacts green; touched obstacles light grey</text>",
        y + 24.0
    );
    let _ = writeln!(o, "</svg>");
    o
}

/// The convex hull of `points`, counter-clockwise (Andrew's monotone chain): a flat bone's
/// shadow. Its landmarks need not be coplanar (the default model's AC marker lies 3.6 cm off the
/// plane of AA, TS and AI), so joined in order they can cross in a view seen edge-on.
pub fn convex_hull(points: &[Vector2<f64>]) -> Vec<Vector2<f64>> {
    let mut p: Vec<Vector2<f64>> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let turn = |o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>| {
        (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
    };
    let mut hull: Vec<Vector2<f64>> = Vec::with_capacity(2 * p.len());
    for pass in [p.clone(), p.iter().rev().copied().collect()] {
        let start = hull.len();
        for q in pass {
            while hull.len() >= start + 2
                && turn(&hull[hull.len() - 2], &hull[hull.len() - 1], &q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}
