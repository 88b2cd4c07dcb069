//! The files of a report directory, in the order they are written: the figures and data first,
//! `index.html` last, so an index never points at a missing file.

use super::figures::FigureError;
use super::html::{Scenario, report};
use super::provenance::Provenance;
use super::static_html::StaticScenario;
use crate::fit::Fit;
use crate::model::Model;
use crate::static_simulation::StaticSimulation;

/// (file name, contents) of the HTML report of `scenarios`: the SVG figures, then `index.html`
/// (with `section` after its forces figure).
pub fn html_files(
    scenarios: &[Scenario],
    provenance: Option<&Provenance>,
    section: &str,
) -> Result<Vec<(String, String)>, FigureError> {
    let (mut files, _) = report(scenarios, provenance, section)?;
    // `report` lists index.html first.
    files.rotate_left(1);
    Ok(files)
}

/// The files of a fit's report directory: the run's tables (`fit.txt`) and JSON (`fit.json`),
/// the fitted model's exercises (`exercises.csv`) and postures (`poses.csv`), then the HTML
/// report of the initial model, the rescaled start when the fit took one, and the fitted
/// model, with the strip plot of the parameters over the starts (`determination.svg`;
/// docs/report.md).
/// With a `provenance`, `fit.json` carries it and the HTML report shows it in its footer.
pub fn fit_files(
    initial: &Model,
    fit: &Fit,
    provenance: Option<&Provenance>,
) -> Result<Vec<(String, String)>, FigureError> {
    let mut scenarios = vec![Scenario {
        name: "initial",
        model: initial,
        simulation: &fit.initial,
    }];
    if let Some(r) = &fit.rescaling {
        scenarios.push(Scenario {
            name: "rescaled_start",
            model: &r.model,
            simulation: &r.simulation,
        });
    }
    scenarios.push(Scenario {
        name: "fitted",
        model: &fit.model,
        simulation: &fit.fitted,
    });
    let mut files = vec![
        ("fit.txt".to_string(), super::fit::to_tables(initial, fit)),
        ("fit.json".to_string(), {
            let mut json = super::fit::to_json_value(initial, fit);
            if let Some(p) = provenance {
                p.add_to(&mut json);
            }
            super::simulation::pretty(&json)
        }),
        (
            "exercises.csv".to_string(),
            super::simulation::to_csv(&fit.model, &fit.fitted),
        ),
        (
            "poses.csv".to_string(),
            super::simulation::to_poses_csv(&fit.model, &fit.fitted),
        ),
    ];
    files.push((
        "determination.svg".to_string(),
        super::determination::strip_plot(initial, fit),
    ));
    files.extend(html_files(
        &scenarios,
        provenance,
        &super::determination::html_section(initial, fit),
    )?);
    Ok(files)
}

/// The files of a static-method fit's report directory: as `fit_files`, with the static
/// method's tables, JSON, exercises and postures, and its `index.html` (docs/report.md).
pub fn static_fit_files(
    initial: &Model,
    fit: &Fit<StaticSimulation>,
    provenance: Option<&Provenance>,
) -> Vec<(String, String)> {
    let scenarios = [
        StaticScenario {
            name: "initial",
            model: initial,
            simulation: &fit.initial,
        },
        StaticScenario {
            name: "fitted",
            model: &fit.model,
            simulation: &fit.fitted,
        },
    ];
    let mut json = super::static_fit::to_json_value(initial, fit);
    if let Some(p) = provenance {
        p.add_to(&mut json);
    }
    vec![
        (
            "fit.txt".to_string(),
            super::static_fit::to_tables(initial, fit),
        ),
        ("fit.json".to_string(), super::simulation::pretty(&json)),
        (
            "exercises.csv".to_string(),
            super::statics::to_csv(&fit.model, &fit.fitted),
        ),
        (
            "poses.csv".to_string(),
            super::statics::to_poses_csv(&fit.model, &fit.fitted),
        ),
        (
            "determination.svg".to_string(),
            super::determination::strip_plot(initial, fit),
        ),
        (
            "index.html".to_string(),
            super::static_html::index(
                &scenarios,
                provenance,
                &super::determination::html_section(initial, fit),
            ),
        ),
    ]
}
