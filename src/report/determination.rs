//! What the measurements determine, as a fit reports it (both methods): the starts, each
//! parameter's spread over those near the best, and the singular values at the optimum, in the
//! JSON, the tables and the report's strip plot (docs/fit.md, "What the data determine").

use crate::fit::identifiability::{
    Combination, DETERMINED_RATIO, NEAR_BEST, SPREAD_LIMIT, combination_text, variable_name,
};
use crate::fit::{Fit, START_SPREAD, start_seed};
use crate::format::write::escape;
use crate::model::Model;
use std::fmt::Write;

/// The words a parameter the starts disagree on is flagged with.
pub const UNDETERMINED: &str = "not determined by these measurements";

fn combination_json<S>(model: &Model, f: &Fit<S>, c: &Combination) -> serde_json::Value {
    serde_json::json!({
        "singular_value": c.singular_value,
        "text": combination_text(model, &f.variables, c),
        "components": c.components.iter().map(|&(i, w)| {
            let v = &f.variables[i];
            serde_json::json!({
                "muscle": model.muscles[v.muscle].name,
                "parameter": v.kind.label(),
                "weight": w,
            })
        }).collect::<Vec<_>>(),
    })
}

/// Adds `starts`, `parameter_spread` and `identifiability` to a fit's JSON.
pub fn add_json<S>(v: &mut serde_json::Value, model: &Model, f: &Fit<S>) {
    let near = &f.spreads.near_best;
    v["starts"] = serde_json::json!({
        "count": f.starts.len(),
        "kept": f.kept_start,
        "spread": START_SPREAD,
        "near_best_share": NEAR_BEST,
        "near_best": near,
        "runs": f.starts.iter().enumerate().map(|(k, s)| serde_json::json!({
            "start": k,
            "seed": start_seed(f.options.seed, k),
            "cost": s.outcome.cost,
            "total_abs_error_pct": s.total_abs_error_pct,
            "converged": s.outcome.converged,
            "iterations": s.iterations(),
            "evaluations": s.evaluations(),
        })).collect::<Vec<_>>(),
    });
    v["parameter_spread"] = serde_json::json!(
        f.spreads
            .parameters
            .iter()
            .map(|p| {
                let var = &f.variables[p.variable];
                serde_json::json!({
                    "muscle": model.muscles[var.muscle].name,
                    "parameter": var.kind.label(),
                    "min": p.min,
                    "median": p.median,
                    "max": p.max,
                    "relative_spread": p.relative(),
                    "determined": p.determined(),
                    "values": f.starts.iter().map(|s| s.outcome.x[p.variable]).collect::<Vec<_>>(),
                })
            })
            .collect::<Vec<_>>()
    );
    let id = &f.identifiability;
    v["identifiability"] = serde_json::json!({
        "parameters_off_bound": id.off_bound.len(),
        "singular_values": id.singular_values,
        "determined_ratio": DETERMINED_RATIO,
        "determined_combinations": id.determined,
        "strongest": id.strongest.iter().map(|c| combination_json(model, f, c)).collect::<Vec<_>>(),
        "undetermined": id.undetermined.iter().map(|c| combination_json(model, f, c)).collect::<Vec<_>>(),
    });
}

/// The section of a fit's tables.
pub fn table<S>(o: &mut String, model: &Model, f: &Fit<S>) {
    let _ = writeln!(o, "What the measurements determine");
    let _ = writeln!(
        o,
        "Starts: {} (seed {}; the first from the start values, the others from draws within ±{:.0} % of them); kept: start {}",
        f.starts.len(),
        f.options.seed,
        START_SPREAD * 100.0,
        f.kept_start
    );
    let _ = writeln!(
        o,
        "{:>5} {:>12} {:>10} {:>9} {:>10} {:>9}",
        "start", "cost", "Σ|error|", "converged", "iterations", "near best"
    );
    for (k, s) in f.starts.iter().enumerate() {
        let _ = writeln!(
            o,
            "{:>5} {:>12.6} {:>10.1} {:>9} {:>10} {:>9}",
            k,
            s.outcome.cost,
            s.total_abs_error_pct,
            if s.outcome.converged { "yes" } else { "no" },
            s.iterations(),
            if f.spreads.near_best.contains(&k) {
                "yes"
            } else {
                "no"
            }
        );
    }
    let near = f.spreads.near_best.len();
    if !f.spreads.compared() {
        let _ = writeln!(
            o,
            "Only the kept start is within {:.0} % of the best cost, so no spread is shown; more starts (--starts) show it",
            NEAR_BEST * 100.0
        );
    } else {
        let _ = writeln!(
            o,
            "Parameters over the {near} starts within {:.0} % of the best cost (m); ! spread (max − min) over {:.0} % of the median: {UNDETERMINED}",
            NEAR_BEST * 100.0,
            SPREAD_LIMIT * 100.0
        );
        let _ = writeln!(
            o,
            "{:<16} {:>9} {:>9} {:>9} {:>9}",
            "parameter", "min", "median", "max", "spread %"
        );
        for p in &f.spreads.parameters {
            let _ = writeln!(
                o,
                "{:<16} {:>9.4} {:>9.4} {:>9.4} {:>8.1}{}",
                variable_name(model, &f.variables[p.variable]),
                p.min,
                p.median,
                p.max,
                p.relative() * 100.0,
                if p.determined() { " " } else { "!" }
            );
        }
        let flagged = f
            .spreads
            .parameters
            .iter()
            .filter(|p| !p.determined())
            .count();
        let _ = writeln!(
            o,
            "{flagged} of {} parameters {UNDETERMINED}",
            f.spreads.parameters.len()
        );
    }
    let id = &f.identifiability;
    let _ = writeln!(
        o,
        "Singular values of the weighted residual Jacobian at the optimum (per relative change, ∂r/∂ln p), over the {} parameters off their bounds:",
        id.off_bound.len()
    );
    let values: Vec<String> = id
        .singular_values
        .iter()
        .map(|s| format!("{s:.3e}"))
        .collect();
    let _ = writeln!(o, "  {}", values.join(" "));
    let _ = writeln!(
        o,
        "  {} above {:.0e} of the largest: the forces (with the penalties) determine {} combinations of the {} parameters",
        id.determined,
        DETERMINED_RATIO,
        id.determined,
        id.off_bound.len()
    );
    for (k, c) in id.strongest.iter().enumerate() {
        let _ = writeln!(
            o,
            "  strongest {}: σ {:.3e}  {}",
            k + 1,
            c.singular_value,
            combination_text(model, &f.variables, c)
        );
    }
    for c in &id.undetermined {
        let _ = writeln!(
            o,
            "  undetermined: σ {:.3e}  {}",
            c.singular_value,
            combination_text(model, &f.variables, c)
        );
    }
    o.push('\n');
}

/// Vermillion for the starts near the best, grey for the others, black for the kept one.
const NEAR: &str = "#D55E00";
const FAR: &str = "#999999";

/// A strip plot of every parameter over the starts: one row per parameter, each start a dot at
/// its value relative to the kept start's (%), the rows the starts disagree on marked.
pub fn strip_plot<S>(model: &Model, f: &Fit<S>) -> String {
    let kept = &f.starts[f.kept_start].outcome.x;
    let relative = |k: usize, i: usize| (f.starts[k].outcome.x[i] / kept[i] - 1.0) * 100.0;
    let finite = |k: usize| f.starts[k].outcome.cost.is_finite();
    let reach = (0..f.starts.len())
        .filter(|&k| finite(k))
        .flat_map(|k| (0..kept.len()).map(move |i| (k, i)))
        .map(|(k, i)| relative(k, i).abs())
        .fold(5.0f64, f64::max)
        .min(100.0)
        .ceil();
    let (left, width, row, top) = (190.0, 560.0, 16.0, 52.0);
    let height = top + row * kept.len() as f64 + 40.0;
    let x_of = |pct: f64| left + width * (pct.clamp(-reach, reach) + reach) / (2.0 * reach);
    let mut o = String::new();
    let _ = writeln!(
        o,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{height}\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>",
        left + width + 30.0
    );
    let _ = writeln!(
        o,
        "<text x=\"{left}\" y=\"14\">each parameter over the starts: its value relative to the kept start's (%; beyond ±{reach:.0} % at the edge)</text>"
    );
    let legend = [
        (
            NEAR,
            format!("within {:.0} % of the best cost", NEAR_BEST * 100.0),
        ),
        (FAR, "the others".to_string()),
        ("black", "the kept start".to_string()),
    ];
    for (k, (colour, words)) in legend.iter().enumerate() {
        let x = left + 190.0 * k as f64;
        let _ = writeln!(
            o,
            "<circle cx=\"{:.1}\" cy=\"26\" r=\"3.5\" fill=\"{colour}\"/><text x=\"{:.1}\" y=\"30\">{words}</text>",
            x + 4.0,
            x + 12.0
        );
    }
    for tick in [-reach, -reach / 2.0, 0.0, reach / 2.0, reach] {
        let x = x_of(tick);
        let _ = writeln!(
            o,
            "<line x1=\"{x:.1}\" y1=\"{}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#ddd\"/>\n<text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{tick:+.0}</text>",
            top - 8.0,
            height - 30.0,
            height - 16.0
        );
    }
    for (i, v) in f.variables.iter().enumerate() {
        let y = top + row * i as f64;
        let flagged = f.spreads.undetermined(i);
        let _ = writeln!(
            o,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\"{}>{}{}</text>",
            left - 8.0,
            y + 4.0,
            if flagged { " font-weight=\"bold\"" } else { "" },
            escape(&variable_name(model, v)),
            if flagged { " !" } else { "" }
        );
        for k in (0..f.starts.len()).filter(|&k| finite(k) && k != f.kept_start) {
            let colour = if f.spreads.near_best.contains(&k) {
                NEAR
            } else {
                FAR
            };
            let _ = writeln!(
                o,
                "<circle cx=\"{:.1}\" cy=\"{y:.1}\" r=\"3.5\" fill=\"{colour}\" fill-opacity=\"0.7\"><title>start {k}: {:.5} m</title></circle>",
                x_of(relative(k, i)),
                f.starts[k].outcome.x[i]
            );
        }
        let _ = writeln!(
            o,
            "<circle cx=\"{:.1}\" cy=\"{y:.1}\" r=\"3.5\" fill=\"black\"><title>start {} (kept): {:.5} m</title></circle>",
            x_of(0.0),
            f.kept_start,
            kept[i]
        );
    }
    o.push_str("</svg>\n");
    o
}

/// The report's section: the strip plot (`determination.svg` beside the page) and the table.
pub fn html_section<S>(model: &Model, f: &Fit<S>) -> String {
    let mut text = String::new();
    table(&mut text, model, f);
    format!(
        "<h2>What the measurements determine</h2>\n<p>Each parameter over the fit's {} starts; a bold row (!) spreads over more than {:.0} % of its median among the starts within {:.0} % of the best cost: {UNDETERMINED}.</p>\n<img src=\"determination.svg\" alt=\"strip plot of each parameter over the starts\">\n<pre>{}</pre>\n",
        f.starts.len(),
        SPREAD_LIMIT * 100.0,
        NEAR_BEST * 100.0,
        escape(&text)
    )
}
