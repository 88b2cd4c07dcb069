//! The report's figures: what each shows (plain data, snapshotted by the tests) and its SVG.
//!
//! Charts are drawn with plotters' SVG backend (text as SVG `<text>`, no fonts needed); the
//! model views are `model_view.rs`. Colours are the Okabe–Ito
//! palette, which stays distinguishable with the common colour-vision deficiencies.

use crate::exercise::ExerciseResult;
use crate::model::Model;
use crate::simulation::Simulation;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::Serialize;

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
