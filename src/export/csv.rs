//! The muscle parameters as CSV, one row per muscle: what spreadsheets and other tools need to
//! take the fitted values over.

use crate::format::write::format_number;
use crate::model::{Model, Strength};
use std::fmt::Write;

pub const HEADER: &str = "muscle,optimal_fiber_length_m,optimal_fiber_length_min_m,optimal_fiber_length_max_m,tendon_slack_length_m,tendon_slack_length_min_m,tendon_slack_length_max_m,max_isometric_force_n,volume_m3,pennation_angle_rad";

pub fn to_csv(model: &Model) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "{HEADER}");
    let opt = |v: Option<f64>| v.map(format_number).unwrap_or_default();
    for m in &model.muscles {
        let volume = match m.strength {
            Strength::Volume(v) => format_number(v),
            Strength::MaxIsometricForce(_) => String::new(),
        };
        let _ = writeln!(
            o,
            "{},{},{},{},{},{},{},{},{},{}",
            field(&m.name),
            format_number(m.optimal_fiber_length.value),
            opt(m.optimal_fiber_length.min),
            opt(m.optimal_fiber_length.max),
            format_number(m.tendon_slack_length.value),
            opt(m.tendon_slack_length.min),
            opt(m.tendon_slack_length.max),
            format_number(m.max_isometric_force()),
            volume,
            format_number(m.pennation_angle)
        );
    }
    o
}

/// A CSV field, quoted when it holds a comma, quote or line break.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
