//! The targets file: one row per exercise, `exercise,protocol,force_n,elevation_rad,
//! protraction_rad` and an optional `weight` (docs/method.md §6).

use super::table::{self, read_table};
use crate::diagnostic::{Diagnostics, SourceFile, Span, expected_one_of};

/// One measured exercise.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    pub exercise: String,
    pub protocol: String,
    /// Measured strength, N, > 0.
    pub force: f64,
    /// Target angle measures, rad.
    pub elevation: f64,
    pub protraction: f64,
    /// Weight in the fit's objective (default 1).
    pub weight: f64,
    /// Where the row starts.
    pub at: usize,
}

const COLUMNS: [&str; 6] = [
    "exercise",
    "protocol",
    "force_n",
    "elevation_rad",
    "protraction_rad",
    "weight",
];

/// Reads targets for a model with `protocols`; every problem is reported; `None` if any error.
pub fn read_targets(
    source: &SourceFile,
    protocols: &[&str],
    diags: &mut Diagnostics,
) -> Option<Vec<Target>> {
    let before = diags.items.len();
    let t = read_table(source, diags)?;
    table::check_columns(&t, &COLUMNS, "a targets column", diags);
    let col = |name: &str| t.column(name);
    for required in &COLUMNS[..5] {
        if col(required).is_none() {
            diags.error(Span::at(0), format!("missing column '{required}'; a targets file has exercise,protocol,force_n,elevation_rad,protraction_rad[,weight]"));
        }
    }
    if diags.items[before..]
        .iter()
        .any(|d| d.severity == crate::diagnostic::Severity::Error)
    {
        return None;
    }
    let (ce, cp, cf, cel, cpr) = (
        col("exercise")?,
        col("protocol")?,
        col("force_n")?,
        col("elevation_rad")?,
        col("protraction_rad")?,
    );
    let cw = col("weight");
    let mut out: Vec<Target> = Vec::new();
    for row in &t.rows {
        if row.fields.len() != t.header.len() {
            continue; // reported by the table reader
        }
        let f = |i: usize| &row.fields[i];
        let exercise = f(ce).text.clone();
        if exercise.is_empty() {
            diags.error(Span::at(f(ce).at), "column 'exercise': empty name");
        } else if out.iter().any(|o| o.exercise == exercise) {
            diags.error(
                Span::at(f(ce).at),
                format!("exercise '{exercise}' is listed twice"),
            );
        }
        let protocol = f(cp).text.clone();
        if !protocols.contains(&protocol.as_str()) {
            diags.error(
                Span::at(f(cp).at),
                format!(
                    "exercise '{exercise}': the model has no protocol '{protocol}'; {}",
                    expected_one_of(&protocol, protocols)
                ),
            );
        }
        let force = table::number(f(cf), "force_n", diags);
        if let Some(v) = force
            && v <= 0.0
        {
            diags.error(Span::at(f(cf).at), format!("column 'force_n': the measured force must be a positive magnitude in N, found {v}"));
        }
        let elevation = table::number(f(cel), "elevation_rad", diags);
        let protraction = table::number(f(cpr), "protraction_rad", diags);
        let weight = match cw {
            Some(c) => {
                let w = table::number(f(c), "weight", diags);
                if let Some(v) = w
                    && v < 0.0
                {
                    diags.error(
                        Span::at(f(c).at),
                        format!("column 'weight': must be ≥ 0, found {v}"),
                    );
                }
                w
            }
            None => Some(1.0),
        };
        if let (Some(force), Some(elevation), Some(protraction), Some(weight)) =
            (force, elevation, protraction, weight)
        {
            out.push(Target {
                exercise,
                protocol,
                force,
                elevation,
                protraction,
                weight,
                at: row.at,
            });
        }
    }
    if out.is_empty() && t.rows.is_empty() {
        diags.error(
            Span::at(0),
            "no exercises: the file has a header but no rows",
        );
    }
    (!diags.items[before..]
        .iter()
        .any(|d| d.severity == crate::diagnostic::Severity::Error))
    .then_some(out)
}
