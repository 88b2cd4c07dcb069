//! The report's figures: what each shows (plain data, snapshotted by the tests) and its SVG.
//!
//! Charts are drawn with plotters' SVG backend (text as SVG `<text>`, no fonts needed); the
//! model views are orthographic projections written directly. Colours are the Okabe–Ito
//! palette, which stays distinguishable with the common colour-vision deficiencies.

use crate::exercise::{Activation, ExerciseResult};
use crate::kinematics::Frames;
use crate::model::{Model, Obstacle};
use crate::path::MusclePaths;
use crate::simulation::Simulation;
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::Serialize;
use std::fmt::Write;

/// A figure the drawing library could not draw (the reason is plotters').
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("cannot draw a figure: {0}")]
pub struct FigureError(pub String);

impl FigureError {
    fn drawing(e: impl std::fmt::Display) -> Self {
        FigureError(e.to_string())
    }
}

/// Okabe–Ito: black, orange, sky blue, bluish green, blue, vermillion, reddish purple.
const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 0, 0),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 158, 115),
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(204, 121, 167),
];
/// Active and passive muscle paths (the thesis's red and blue, as vermillion and blue).
const ACTIVE: &str = "#D55E00";
const PASSIVE: &str = "#0072B2";

/// Measured and simulated exercise forces (the thesis's Figure 28 / B.1–B.5).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ForceFigure {
    pub exercises: Vec<String>,
    pub measured_n: Vec<f64>,
    /// (scenario, force per exercise).
    pub simulated_n: Vec<(String, Vec<f64>)>,
}

impl ForceFigure {
    pub fn new(scenarios: &[(&str, &Simulation)]) -> Self {
        let first = scenarios[0].1;
        ForceFigure {
            exercises: first.exercises.iter().map(|e| e.exercise.clone()).collect(),
            measured_n: first.exercises.iter().map(|e| e.target.force).collect(),
            simulated_n: scenarios
                .iter()
                .map(|(name, s)| {
                    (
                        name.to_string(),
                        s.exercises.iter().map(|e| e.force).collect(),
                    )
                })
                .collect(),
        }
    }

    pub fn svg(&self) -> Result<String, FigureError> {
        let mut out = String::new();
        {
            let root = SVGBackend::with_string(&mut out, (960, 480)).into_drawing_area();
            root.fill(&WHITE).map_err(FigureError::drawing)?;
            let n = self.exercises.len();
            let top = self
                .measured_n
                .iter()
                .chain(self.simulated_n.iter().flat_map(|(_, v)| v))
                .fold(0.0f64, |a, &b| a.max(b))
                * 1.3;
            let mut chart = ChartBuilder::on(&root)
                .caption(
                    "Exercise forces: measured and simulated",
                    ("sans-serif", 20),
                )
                .margin(12)
                .x_label_area_size(60)
                .y_label_area_size(70)
                .build_cartesian_2d(0f64..n as f64, 0f64..top.max(1.0))
                .map_err(FigureError::drawing)?;
            let names = self.exercises.clone();
            chart
                .configure_mesh()
                .disable_x_mesh()
                // Twice as many labels as groups puts key points on the half-integers, the
                // groups' centres, where the names go.
                .x_labels(2 * n + 1)
                .x_label_formatter(&|x| {
                    let k = x.floor() as usize;
                    if (x - k as f64 - 0.5).abs() < 1e-9 {
                        names.get(k).cloned().unwrap_or_default()
                    } else {
                        String::new()
                    }
                })
                .y_desc("force (N)")
                .x_desc("exercise")
                .draw()
                .map_err(FigureError::drawing)?;
            let groups = 1 + self.simulated_n.len();
            let width = 0.8 / groups as f64;
            let series: Vec<(&str, &Vec<f64>)> = std::iter::once(("measured", &self.measured_n))
                .chain(self.simulated_n.iter().map(|(s, v)| (s.as_str(), v)))
                .collect();
            for (g, (label, values)) in series.iter().enumerate() {
                let colour = PALETTE[g % PALETTE.len()];
                chart
                    .draw_series(values.iter().enumerate().map(|(k, &v)| {
                        let x0 = k as f64 + 0.1 + g as f64 * width;
                        Rectangle::new([(x0, 0.0), (x0 + width, v)], colour.filled())
                    }))
                    .map_err(FigureError::drawing)?
                    .label(*label)
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 10, y + 5)], colour.filled())
                    });
                // Each simulated bar's error against the measured force, above it.
                if g > 0 {
                    chart
                        .draw_series(values.iter().enumerate().map(|(k, &v)| {
                            let x0 = k as f64 + 0.1 + g as f64 * width;
                            Text::new(
                                error_label(v, self.measured_n[k]),
                                (x0 + 0.5 * width, v + 0.01 * top),
                                ("sans-serif", 10)
                                    .into_font()
                                    .color(&BLACK)
                                    .pos(Pos::new(HPos::Center, VPos::Bottom)),
                            )
                        }))
                        .map_err(FigureError::drawing)?;
                }
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.9))
                .border_style(BLACK)
                .draw()
                .map_err(FigureError::drawing)?;
            root.present().map_err(FigureError::drawing)?;
        }
        Ok(out)
    }
}

/// A simulated force's error against the measured one, as a bar's label: `-54%`, `+3%`.
pub fn error_label(simulated: f64, measured: f64) -> String {
    format!("{:+.0}%", 100.0 * (simulated - measured) / measured)
}

/// How a muscle figure's cells are coloured.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub enum Scale {
    /// A ratio to a reference length (the optimal fibre length, the tendon slack length): white
    /// at 1, blue below, vermillion above, as deep at 1 − h as at 1 + h (h the largest distance
    /// from 1, at least the band's); the cells outside `band` outlined.
    Diverging { band: (f64, f64) },
    /// From white at zero to blue at the largest value.
    Sequential,
}

/// The fibre and tendon figures' band: where the fit keeps active fibres (0.5–1.5 Lom).
pub const LENGTH_BAND: (f64, f64) = (0.5, 1.5);

impl Scale {
    /// The colour of value `v` among `values`.
    pub fn colour(self, v: f64, values: &[f64]) -> RGBColor {
        let toward = |t: f64, c: (u8, u8, u8)| {
            let t = if t.is_finite() {
                t.clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mix = |c: u8| (255.0 - t * (255.0 - c as f64)).round() as u8;
            RGBColor(mix(c.0), mix(c.1), mix(c.2))
        };
        match self {
            Scale::Diverging { band } => {
                let h = values
                    .iter()
                    .fold((1.0 - band.0).max(band.1 - 1.0), |h, &x| {
                        h.max((x - 1.0).abs())
                    });
                let d = v - 1.0;
                toward(
                    d.abs() / h,
                    if d < 0.0 { (0, 114, 178) } else { (213, 94, 0) },
                )
            }
            Scale::Sequential => {
                let top = values.iter().fold(0.0f64, |a, &b| a.max(b));
                toward(if top > 0.0 { v / top } else { 0.0 }, (0, 114, 178))
            }
        }
    }

    /// Whether `v`'s cell is outlined (outside the band).
    pub fn outlined(self, v: f64) -> bool {
        match self {
            Scale::Diverging { band } => v < band.0 || v > band.1,
            Scale::Sequential => false,
        }
    }

    /// What the colours mean, for the caption.
    fn key(self) -> String {
        match self {
            Scale::Diverging { band } => format!(
                "white at 1, blue below, vermillion above; outlined outside {}–{}",
                band.0, band.1
            ),
            Scale::Sequential => "white at 0, blue at the largest".into(),
        }
    }
}

/// One value per muscle and exercise, drawn as a grid of cells (Figures 33–38).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct MuscleFigure {
    pub title: String,
    pub quantity: String,
    pub scale: Scale,
    pub muscles: Vec<String>,
    pub exercises: Vec<String>,
    /// [muscle][exercise].
    pub values: Vec<Vec<f64>>,
}

impl MuscleFigure {
    pub fn new(
        title: &str,
        quantity: &str,
        scale: Scale,
        model: &Model,
        s: &Simulation,
        value: impl Fn(usize, &ExerciseResult) -> f64,
    ) -> Self {
        MuscleFigure {
            title: title.into(),
            quantity: quantity.into(),
            scale,
            muscles: model.muscles.iter().map(|m| m.name.clone()).collect(),
            exercises: s.exercises.iter().map(|e| e.exercise.clone()).collect(),
            values: (0..model.muscles.len())
                .map(|i| s.exercises.iter().map(|e| value(i, e)).collect())
                .collect(),
        }
    }

    pub fn svg(&self) -> Result<String, FigureError> {
        let (nm, ne) = (self.muscles.len(), self.exercises.len());
        let all: Vec<f64> = self.values.iter().flatten().copied().collect();
        let mut out = String::new();
        {
            let root =
                SVGBackend::with_string(&mut out, (960, 120 + 24 * nm as u32)).into_drawing_area();
            root.fill(&WHITE).map_err(FigureError::drawing)?;
            let mut chart = ChartBuilder::on(&root)
                .caption(
                    format!("{} ({}): {}", self.title, self.quantity, self.scale.key()),
                    ("sans-serif", 18),
                )
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(80)
                .build_cartesian_2d(0f64..ne as f64, 0f64..nm as f64)
                .map_err(FigureError::drawing)?;
            let (muscles, exercises) = (self.muscles.clone(), self.exercises.clone());
            let centre = |x: f64| (x - x.floor() - 0.5).abs() < 1e-9;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_labels(2 * ne + 1)
                .y_labels(2 * nm + 1)
                .x_label_formatter(&|x| {
                    if centre(*x) {
                        exercises
                            .get(x.floor() as usize)
                            .cloned()
                            .unwrap_or_default()
                    } else {
                        String::new()
                    }
                })
                .y_label_formatter(&|y| {
                    if centre(*y) {
                        muscles
                            .get(nm - 1 - y.floor() as usize)
                            .cloned()
                            .unwrap_or_default()
                    } else {
                        String::new()
                    }
                })
                .draw()
                .map_err(FigureError::drawing)?;
            for (i, row) in self.values.iter().enumerate() {
                let y = (nm - 1 - i) as f64;
                for (k, &v) in row.iter().enumerate() {
                    // The scale's colour, the number printed too.
                    let colour = self.scale.colour(v, &all);
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(k as f64, y), (k as f64 + 1.0, y + 1.0)],
                            colour.filled(),
                        )))
                        .map_err(FigureError::drawing)?;
                    if self.scale.outlined(v) {
                        chart
                            .draw_series(std::iter::once(Rectangle::new(
                                [(k as f64 + 0.04, y + 0.08), (k as f64 + 0.96, y + 0.92)],
                                BLACK.stroke_width(2),
                            )))
                            .map_err(FigureError::drawing)?;
                    }
                    // Dark cells take white ink.
                    let luminance = (0.2126 * colour.0 as f64
                        + 0.7152 * colour.1 as f64
                        + 0.0722 * colour.2 as f64)
                        / 255.0;
                    let ink = if luminance < 0.45 { WHITE } else { BLACK };
                    chart
                        .draw_series(std::iter::once(Text::new(
                            format!("{v:.2}"),
                            (k as f64 + 0.3, y + 0.7),
                            ("sans-serif", 12).into_font().color(&ink),
                        )))
                        .map_err(FigureError::drawing)?;
                }
            }
            root.present().map_err(FigureError::drawing)?;
        }
        Ok(out)
    }
}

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

/// The scapula's rotations at a posture relative to rest, for a view's caption: each coordinate
/// of the joint that carries the scapulothoracic contact points (rad).
pub fn scapula_caption(model: &Model, q: &[f64], rest: &[f64]) -> String {
    let moved: Vec<String> = model
        .contact_joint_coordinates()
        .into_iter()
        .map(|c| format!("{} {:+.2}", model.coordinates[c].name, q[c] - rest[c]))
        .collect();
    if moved.is_empty() {
        "no scapulothoracic contact in this model".into()
    } else {
        format!("scapula from rest (rad): {}", moved.join(", "))
    }
}

/// The model at one exercise posture, in one view (Figures 17, 21, 22, 39): bones as markers and
/// the segments between joint centres, the ellipsoid's outline, the obstacles, and the muscle
/// paths, active in vermillion, passive in blue.
pub fn model_view(model: &Model, result: &ExerciseResult, rest: &[f64], view: View) -> String {
    let mut frames = Frames::new(model);
    frames.update(model, &result.coordinates);
    let paths = MusclePaths::new(model);
    let (right, up) = view.axes(&Anatomy::of(model));
    let project = |p: &Vector3<f64>| Vector2::new(right.dot(p), up.dot(p));
    // The bones at rest, in grey beneath, so the scapula's motion shows.
    let mut at_rest = Frames::new(model);
    at_rest.update(model, rest);
    let rest_bones: Vec<Vec<Vector2<f64>>> = model
        .joints
        .iter()
        .map(|j| {
            vec![
                project(&at_rest.origin[j.parent]),
                project(&at_rest.point(j.parent, &j.location)),
                project(&at_rest.origin[j.child]),
            ]
        })
        .collect();
    // Everything drawn, to fit the view.
    let mut lines: Vec<(Vec<Vector2<f64>>, &str, f64)> = Vec::new();
    // Each muscle's path in ground, to find where it touches its obstacle.
    let grounded: Vec<Vec<Vector3<f64>>> = (0..model.muscles.len())
        .map(|i| paths.points(model, &frames, i))
        .collect();
    for (i, pts) in grounded.iter().enumerate() {
        let colour = if result.muscles[i].activation == Activation::On {
            ACTIVE
        } else {
            PASSIVE
        };
        lines.push((pts.iter().map(project).collect(), colour, 1.5));
    }
    let mut bones: Vec<Vec<Vector2<f64>>> = Vec::new();
    for j in &model.joints {
        let centre = frames.point(j.parent, &j.location);
        bones.push(vec![
            project(&frames.origin[j.parent]),
            project(&centre),
            project(&frames.origin[j.child]),
        ]);
    }
    let markers: Vec<Vector2<f64>> = model
        .markers
        .iter()
        .map(|mk| project(&frames.point(mk.body, &mk.location)))
        .collect();
    // The ellipsoid's outline: the orthographic shadow of x'A x = 1 is the ellipse with shape
    // matrix (P A⁻¹ Pᵀ)⁻¹, P the view's two rows; drawn as L·(cos t, sin t), L L' = P A⁻¹ Pᵀ.
    let mut outlines: Vec<Vec<Vector2<f64>>> = Vec::new();
    for c in &model.constraints {
        let r = Matrix3::from(frames.rotation[c.body]) * c.orientation.matrix();
        let inverse = r * Matrix3::from_diagonal(&c.radii.component_mul(&c.radii)) * r.transpose();
        let p = nalgebra::Matrix2x3::from_rows(&[right.transpose(), up.transpose()]);
        let shadow: Matrix2<f64> = p * inverse * p.transpose();
        let centre = project(&frames.point(c.body, &c.center));
        if let Some(l) = shadow.cholesky() {
            let l = l.l();
            outlines.push(
                (0..=72)
                    .map(|k| {
                        let t = k as f64 * std::f64::consts::TAU / 72.0;
                        centre + l * Vector2::new(t.cos(), t.sin())
                    })
                    .collect(),
            );
        }
    }
    // Only the obstacles a path touches at this posture (path points on their surface), each
    // tagged with its muscle: a cylinder over the length its contact spans and a radius either
    // side, a sphere (or a stub's cap) as its circle.
    let mut obstacles: Vec<(Vec<Vector2<f64>>, f64, &str)> = Vec::new();
    let mut spheres: Vec<(Vector2<f64>, f64, &str)> = Vec::new();
    for (m, pts) in model.muscles.iter().zip(&grounded) {
        let Some((_, o)) = &m.path.obstacle else {
            continue;
        };
        let on = |d: f64, r: f64| (d - r).abs() <= 1e-6 * r;
        let mut cylinder = |frame: &crate::model::ObstacleFrame, r: f64, cap: bool| {
            let placement = crate::path::Placement::new(&frames, frame);
            let local: Vec<Vector3<f64>> = pts.iter().map(|p| placement.to_local(p)).collect();
            let along: Vec<f64> = local
                .iter()
                .filter(|x| on(x.x.hypot(x.y), r) && !(cap && x.z > 0.0))
                .map(|x| x.z)
                .collect();
            if let (Some(lo), Some(hi)) = (
                along.iter().copied().reduce(f64::min),
                along.iter().copied().reduce(f64::max),
            ) {
                let a = placement.to_ground(&Vector3::new(0.0, 0.0, lo - r));
                let b = placement.to_ground(&Vector3::new(0.0, 0.0, hi + r));
                obstacles.push((vec![project(&a), project(&b)], r, m.name.as_str()));
            }
            if cap && local.iter().any(|x| x.z >= 0.0 && on(x.norm(), r)) {
                spheres.push((
                    project(&placement.to_ground(&Vector3::zeros())),
                    r,
                    m.name.as_str(),
                ));
            }
        };
        match o {
            Obstacle::Cylinder(c) => cylinder(&c.frame, c.radius, false),
            Obstacle::DoubleCylinder { u, v } => {
                cylinder(&u.frame, u.radius, false);
                cylinder(&v.frame, v.radius, false);
            }
            Obstacle::Stub { frame, radius, .. } => cylinder(frame, *radius, true),
            Obstacle::Sphere { frame, radius } => {
                let placement = crate::path::Placement::new(&frames, frame);
                let centre = placement.to_ground(&Vector3::zeros());
                if pts.iter().any(|p| on((p - centre).norm(), *radius)) {
                    spheres.push((project(&centre), *radius, m.name.as_str()));
                }
            }
        }
    }
    let all = lines
        .iter()
        .flat_map(|l| l.0.iter())
        .chain(bones.iter().flatten())
        .chain(rest_bones.iter().flatten())
        .chain(markers.iter())
        .chain(outlines.iter().flatten())
        .chain(obstacles.iter().flat_map(|(axis, _, _)| axis.iter()))
        .chain(spheres.iter().map(|(c, _, _)| c));
    let (mut lo, mut hi) = (
        Vector2::repeat(f64::INFINITY),
        Vector2::repeat(f64::NEG_INFINITY),
    );
    for p in all {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let span = (hi - lo).max().max(1e-6) * 1.1;
    let mid = 0.5 * (lo + hi);
    let size = 480.0;
    let to_px = |p: &Vector2<f64>| {
        (
            size * (0.5 + (p.x - mid.x) / span),
            size * (0.5 - (p.y - mid.y) / span) + 50.0,
        )
    };
    let scale = size / span;
    let polyline = |o: &mut String, pts: &[Vector2<f64>], colour: &str, width: f64, extra: &str| {
        let d: Vec<String> = pts
            .iter()
            .map(|p| {
                let (x, y) = to_px(p);
                format!("{x:.1},{y:.1}")
            })
            .collect();
        let _ = writeln!(
            o,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"{width:.1}\" {extra}/>",
            d.join(" ")
        );
    };
    let mut o = String::new();
    let _ = writeln!(
        o,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\">",
        w = size as u32,
        h = size as u32 + 100
    );
    let _ = writeln!(o, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
    let _ = writeln!(
        o,
        "<text x=\"10\" y=\"20\" font-size=\"16\">{} — {} view</text>",
        result.exercise,
        view.name()
    );
    // The caption on two lines: what, then the rotations.
    let caption = scapula_caption(model, &result.coordinates, rest);
    let (what, values) = caption.split_once(": ").unwrap_or((&caption, ""));
    let _ = writeln!(
        o,
        "<text x=\"10\" y=\"38\" font-size=\"12\">{}:</text>\n<text x=\"10\" y=\"54\" font-size=\"12\">{}</text>",
        crate::format::write::escape(what),
        crate::format::write::escape(values)
    );
    for b in &rest_bones {
        polyline(&mut o, b, "#BBBBBB", 3.0, "stroke-linejoin=\"round\"");
    }
    for outline in &outlines {
        polyline(&mut o, outline, "#999999", 1.0, "stroke-dasharray=\"4 3\"");
    }
    for (axis, radius, muscle) in &obstacles {
        // A cylinder's orthographic outline: the rectangle of its diameter along the projected
        // axis (a circle when the axis points at the viewer), in thin grey so the paths over it
        // stay readable.
        let (a, b) = (axis[0], axis[1]);
        let along = b - a;
        let tag = format!("data-muscle=\"{}\"", crate::format::write::escape(muscle));
        if along.norm() < 1e-3 * radius.max(1e-9) {
            let (x, y) = to_px(&a);
            let _ = writeln!(
                o,
                "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"{:.1}\" fill=\"none\" stroke=\"#999999\" stroke-width=\"0.8\" {tag}/>",
                radius * scale
            );
        } else {
            let n = Vector2::new(-along.y, along.x).normalize() * *radius;
            polyline(
                &mut o,
                &[a + n, b + n, b - n, a - n, a + n],
                "#999999",
                0.8,
                &tag,
            );
        }
    }
    for (centre, radius, muscle) in &spheres {
        let (x, y) = to_px(centre);
        let _ = writeln!(
            o,
            "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"{:.1}\" fill=\"none\" stroke=\"#999999\" stroke-width=\"0.8\" data-muscle=\"{}\"/>",
            radius * scale,
            crate::format::write::escape(muscle)
        );
    }
    for b in &bones {
        polyline(&mut o, b, "#000000", 3.0, "stroke-linejoin=\"round\"");
    }
    for (pts, colour, width) in &lines {
        polyline(&mut o, pts, colour, *width, "");
    }
    for p in &markers {
        let (x, y) = to_px(p);
        let _ = writeln!(
            o,
            "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"3\" fill=\"#000000\"/>"
        );
    }
    // Legend and scale.
    let y = size + 65.0;
    let _ = writeln!(
        o,
        "<line x1=\"10\" y1=\"{y}\" x2=\"30\" y2=\"{y}\" stroke=\"{ACTIVE}\" stroke-width=\"3\"/><text x=\"35\" y=\"{}\" font-size=\"12\">active</text>",
        y + 4.0
    );
    let _ = writeln!(
        o,
        "<line x1=\"90\" y1=\"{y}\" x2=\"110\" y2=\"{y}\" stroke=\"{PASSIVE}\" stroke-width=\"3\"/><text x=\"115\" y=\"{}\" font-size=\"12\">passive</text>",
        y + 4.0
    );
    let _ = writeln!(
        o,
        "<line x1=\"180\" y1=\"{y}\" x2=\"{}\" y2=\"{y}\" stroke=\"#000000\" stroke-width=\"2\"/><text x=\"{}\" y=\"{}\" font-size=\"12\">0.1 m</text>",
        180.0 + 0.1 * scale,
        185.0 + 0.1 * scale,
        y + 4.0
    );
    let _ = writeln!(
        o,
        "<text x=\"10\" y=\"{}\" font-size=\"11\">bones: black, at rest light grey; thorax ellipsoid: dashed; touched obstacles: grey</text>",
        y + 24.0
    );
    let _ = writeln!(o, "</svg>");
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_diverge_from_white_at_one_and_forces_rise_from_white_at_zero() {
        let lengths = Scale::Diverging { band: LENGTH_BAND };
        let values = [0.2, 0.5, 1.0, 1.3, 1.8];
        assert_eq!(lengths.colour(1.0, &values), RGBColor(255, 255, 255));
        // Short fibres blue, long ones vermillion, as deep at 1 − h as at 1 + h (h = 0.8 here).
        let short = lengths.colour(0.2, &values);
        let long = lengths.colour(1.8, &values);
        assert_eq!(short, RGBColor(0, 114, 178));
        assert_eq!(long, RGBColor(213, 94, 0));
        let (half_short, half_long) = (lengths.colour(0.6, &values), lengths.colour(1.4, &values));
        assert_eq!(half_short, RGBColor(128, 185, 217));
        assert_eq!(half_long, RGBColor(234, 175, 128));
        // Outlined exactly outside the band.
        let outlined: Vec<bool> = values.iter().map(|&v| lengths.outlined(v)).collect();
        assert_eq!(outlined, [true, false, false, false, true]);
        // With every value near 1, the band's edges still set the depth.
        assert_eq!(lengths.colour(1.25, &[0.9, 1.1]), RGBColor(234, 175, 128));
        let forces = Scale::Sequential;
        assert_eq!(forces.colour(0.0, &[0.0, 0.4]), RGBColor(255, 255, 255));
        assert_eq!(forces.colour(0.4, &[0.0, 0.4]), RGBColor(0, 114, 178));
        assert!(!forces.outlined(5.0));
    }

    #[test]
    fn the_force_bars_carry_their_error() {
        assert_eq!(error_label(615.58, 1331.5), "-54%");
        assert_eq!(error_label(103.0, 100.0), "+3%");
        let figure = ForceFigure {
            exercises: vec!["elev_lo".into(), "dep_lo".into()],
            measured_n: vec![1331.5, 400.0],
            simulated_n: vec![("initial".into(), vec![615.58, 412.0])],
        };
        let svg = figure.svg().unwrap();
        assert!(svg.contains("\n-54%\n") && svg.contains("\n+3%\n"), "{svg}");
    }
}
