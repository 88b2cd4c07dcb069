//! The poses file of `inspect`: a header of coordinate names and an optional `pose` label
//! column, one row per pose, values in rad.

use super::table::{self, read_table};
use crate::diagnostic::{Diagnostics, SourceFile, Span};

/// One pose as given: a label and, per model coordinate (in model order), its value if listed.
#[derive(Clone, Debug, PartialEq)]
pub struct GivenPose {
    pub label: String,
    pub values: Vec<Option<f64>>,
    /// Where each listed value stands in the file.
    pub value_at: Vec<Option<usize>>,
    /// Where the row starts in the file.
    pub at: usize,
}

/// Reads the poses for a model whose coordinates are `names` (model order). Every problem is
/// reported; `None` if any is an error.
pub fn read_poses(
    source: &SourceFile,
    names: &[&str],
    diags: &mut Diagnostics,
) -> Option<Vec<GivenPose>> {
    let before = diags.items.len();
    let t = read_table(source, diags)?;
    let mut known: Vec<&str> = vec!["pose"];
    known.extend_from_slice(names);
    table::check_columns(&t, &known, "a coordinate of the model or `pose`", diags);
    let label = t.column("pose");
    let columns: Vec<Option<usize>> = names.iter().map(|n| t.column(n)).collect();
    if columns.iter().all(Option::is_none) {
        diags.error(Span::at(0), "the header names no coordinate of the model");
    }
    let mut poses = Vec::new();
    for (k, row) in t.rows.iter().enumerate() {
        let values = columns
            .iter()
            .zip(names)
            .map(|(c, name)| {
                c.and_then(|c| row.fields.get(c))
                    .and_then(|f| table::number(f, name, diags))
            })
            .collect();
        let value_at = columns
            .iter()
            .map(|c| c.and_then(|c| row.fields.get(c)).map(|f| f.at))
            .collect();
        let label = label
            .and_then(|c| row.fields.get(c))
            .map_or_else(|| (k + 1).to_string(), |f| f.text.clone());
        poses.push(GivenPose {
            label,
            values,
            value_at,
            at: row.at,
        });
    }
    (diags.items[before..]
        .iter()
        .all(|d| d.severity != crate::diagnostic::Severity::Error))
    .then_some(poses)
}
