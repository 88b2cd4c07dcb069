//! The thesis's fit scenarios on the default model (the initial one is the simulate snapshot,
//! tests/simulate.rs): all 12 exercises fitted, and elevation/depression only. Each is the
//! library's fit with its default options (the first bounded Levenberg–Marquardt run and its
//! seeded restarts), every evaluation re-finding the maximal-force postures.

mod common;

use model_tool::fit::{Fit, Options, fit};
use model_tool::model::Model;
use model_tool::simulation::{Simulation, error_pct};

fn run(m: &Model, fitted: &[usize]) -> Fit {
    let t = common::garner_shim_targets(m);
    let f = fit(m, &t, fitted, false, &Options::default(), &|_| {}).unwrap();
    let fitted_total: f64 = fitted
        .iter()
        .map(|&i| error_pct(&f.fitted.exercises[i]).abs())
        .sum();
    let at_bound: Vec<String> = f
        .variables
        .iter()
        .zip(&f.outcome.x)
        .filter(|(v, x)| **x <= v.min || **x >= v.max)
        .map(|(v, _)| format!("{} {:?}", f.model.muscles[v.muscle].name, v.kind))
        .collect();
    eprintln!(
        "sum |error| {:.1} -> {:.1} (fitted exercises {fitted_total:.2}) in {} runs, {} iterations, {} evaluations, converged {}; at a bound: {at_bound:?}",
        f.initial.total_abs_error_pct(),
        f.fitted.total_abs_error_pct(),
        f.runs.len(),
        f.iterations(),
        f.evaluations(),
        f.outcome.converged
    );
    assert!(f.outcome.converged);
    for (v, x) in f.variables.iter().zip(&f.outcome.x) {
        assert!(*x >= v.min && *x <= v.max, "{v:?}: {x}");
    }
    // The fitted model simulated afresh gives the fit's forces.
    let again = Simulation::run(&f.model, &t, false).unwrap();
    for (a, b) in again.exercises.iter().zip(&f.fitted.exercises) {
        assert!((a.force - b.force).abs() <= 1e-9 * b.force.abs().max(1.0));
    }
    f
}

/// Muscle `i`'s mean normalised fibre length over a simulation's exercises (Table 10).
fn mean_fibre(s: &Simulation, i: usize) -> f64 {
    s.exercises
        .iter()
        .map(|e| e.muscles[i].state.normalized_fiber_length)
        .sum::<f64>()
        / s.exercises.len() as f64
}

/// The mean normalised fibre length of every muscle over the 12 exercises of the fit.
fn mean_fibre_lengths(f: &Fit) -> Vec<(String, f64)> {
    f.model
        .muscles
        .iter()
        .enumerate()
        .map(|(i, m)| (m.name.clone(), mean_fibre(&f.fitted, i)))
        .collect()
}

/// The aim for antagonists (the thesis's optimum leaned on up to 455 N of passive force): no
/// inactive muscle's passive force above 5 % of the exercise's active muscle force.
fn passive_share_within_goal(f: &Fit) {
    let worst = largest_inactive_passive_share(f);
    eprintln!(
        "largest inactive passive force: {:.1} % ({})",
        100.0 * worst.0,
        worst.1
    );
    assert!(worst.0 <= 0.05, "{worst:?}");
}

/// The largest passive force of an inactive muscle as a share of its exercise's active muscle
/// force, and where.
fn largest_inactive_passive_share(f: &Fit) -> (f64, String) {
    let mut worst = (0.0f64, String::new());
    for e in &f.fitted.exercises {
        let active: f64 = e
            .muscles
            .iter()
            .filter(|m| m.activation == model_tool::exercise::Activation::On)
            .map(|m| m.state.force)
            .sum();
        for (i, mu) in e.muscles.iter().enumerate() {
            if mu.activation != model_tool::exercise::Activation::On {
                let share = mu.state.passive_force / active;
                if share > worst.0 {
                    worst = (
                        share,
                        format!("{} at {}", f.model.muscles[i].name, e.exercise),
                    );
                }
            }
        }
    }
    worst
}

fn snapshot(name: &str, m: &Model, f: &Fit) {
    // Tables 5–10 of the run (the simulate tables that follow them are those of the fitted
    // model; the initial model's are snapshotted in tests/simulate.rs).
    // The fitted model's contact forces follow: where its maxima lean on the thorax pulling
    // the scapula (docs/fit.md).
    let tables = model_tool::report::fit::to_tables(m, f);
    let head = tables.split("\nModel '").next().unwrap();
    let contact = tables.split("\nContact forces:").nth(1).unwrap();
    let text = format!("{head}\nContact forces:{contact}");
    common::with_snapshots("", || {
        insta::assert_snapshot!(name, text);
    });
}

#[test]
fn the_all_12_fit_reaches_the_thesis_optimum_with_muscles_near_their_optimal_length() {
    let m = common::model_file("models/shoulder_girdle.xml");
    let f = run(&m, &(0..12).collect::<Vec<_>>());
    // The thesis's full optimisation: 96 (Table 5).
    let total = f.fitted.total_abs_error_pct();
    assert!(total <= 96.0, "sum |error| {total:.1}");
    // Table 10: the thesis's optimum kept every mean within 60–140 % of Lom.
    for (name, mean) in mean_fibre_lengths(&f) {
        assert!((0.6..=1.4).contains(&mean), "{name}: mean l/Lom {mean:.3}");
    }
    passive_share_within_goal(&f);
    snapshot("fit_default_all_12", &m, &f);
}

#[test]
fn the_elevation_depression_fit_matches_those_six_exercises() {
    let m = common::model_file("models/shoulder_girdle.xml");
    let t = common::garner_shim_targets(&m);
    let names: Vec<&str> = t.iter().map(|t| t.exercise.as_str()).collect();
    let fitted = model_tool::fit::selection::select("elev_*,dep_*", &names).unwrap();
    assert_eq!(fitted, vec![0, 1, 2, 3, 4, 5]);
    let f = run(&m, &fitted);
    // The thesis's elevation/depression optimisation: under 1.5 % each, 3.4 over the six.
    let six: f64 = fitted
        .iter()
        .map(|&i| error_pct(&f.fitted.exercises[i]).abs())
        .sum();
    assert!(six <= 3.4, "sum |error| over the six {six:.2}");
    for (name, mean) in mean_fibre_lengths(&f) {
        assert!((0.6..=1.4).contains(&mean), "{name}: mean l/Lom {mean:.3}");
    }
    snapshot("fit_default_elev_dep", &m, &f);
}

/// Fibre lengths outside 0.5–1.5 Lom over every muscle and exercise.
fn fibres_off_the_curve(s: &Simulation) -> usize {
    s.exercises
        .iter()
        .flat_map(|e| &e.muscles)
        .filter(|m| !(0.5..=1.5).contains(&m.state.normalized_fiber_length))
        .count()
}

#[test]
fn the_rescaled_start_scales_each_muscle_by_its_musculotendon_length_ratio() {
    use model_tool::diagnostic::{Diagnostics, SourceFile};
    use model_tool::fit::rescale::Start;
    use model_tool::format::reference_lengths::read_reference_lengths;
    let m = common::model_file("models/shoulder_girdle.xml");
    let t = common::garner_shim_targets(&m);
    let path = "models/reference/white_thesis_musculotendon_lengths.csv";
    let source = SourceFile::new(path, std::fs::read_to_string(common::root(path)).unwrap());
    let muscles: Vec<&str> = m.muscles.iter().map(|m| m.name.as_str()).collect();
    let exercises: Vec<&str> = t.iter().map(|t| t.exercise.as_str()).collect();
    let mut diags = Diagnostics::default();
    let reference = read_reference_lengths(&source, &muscles, &exercises, &mut diags).unwrap();
    assert!(diags.items.is_empty(), "{:?}", diags.items);
    assert_eq!(reference.len(), 19 * 12);
    let options = Options {
        start: Start::Rescaled(reference.clone()),
        ..Options::default()
    };
    let all: Vec<usize> = (0..12).collect();
    let f = fit(&m, &t, &all, false, &options, &|_| {}).unwrap();
    let r = f.rescaling.as_ref().unwrap();
    let mut widest = (0.0f64, 0);
    for (i, muscle) in m.muscles.iter().enumerate() {
        // The mean over the 12 exercises of here / reference, here at the initial postures.
        let each: Vec<f64> = f
            .initial
            .exercises
            .iter()
            .map(|e| {
                let at = reference
                    .iter()
                    .find(|x| x.muscle == muscle.name && x.exercise == e.exercise)
                    .unwrap();
                e.muscles[i].length / at.length
            })
            .collect();
        let ratio = each.iter().sum::<f64>() / 12.0;
        // The ratio of the means, which the documented choice is not (docs/fit.md).
        let (here, there): (f64, f64) = f
            .initial
            .exercises
            .iter()
            .zip(&each)
            .map(|(e, q)| (e.muscles[i].length, e.muscles[i].length / q))
            .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
        let apart = (ratio / (here / there) - 1.0).abs();
        if apart > widest.0 {
            widest = (apart, i);
        }
        let got = r.ratios[i].unwrap();
        assert_eq!(got.exercises, 12);
        assert!((got.ratio - ratio).abs() <= 1e-12, "{}", muscle.name);
        let start = &r.model.muscles[i];
        for (kind, a, b) in [
            (
                "Lom",
                muscle.optimal_fiber_length,
                start.optimal_fiber_length,
            ),
            ("Lst", muscle.tendon_slack_length, start.tendon_slack_length),
        ] {
            let (lo, hi) = (a.min.unwrap(), a.max.unwrap());
            let expected = (a.value * ratio).clamp(lo, hi);
            assert!(
                (b.value - expected).abs() <= 1e-15,
                "{} {kind}",
                muscle.name
            );
        }
        // The volume kept: Fom·Lom is the muscle's.
        let work =
            |x: &model_tool::model::Muscle| x.max_isometric_force() * x.optimal_fiber_length.value;
        assert!(
            (work(start) / work(muscle) - 1.0).abs() <= 1e-12,
            "{}",
            muscle.name
        );
    }
    eprintln!(
        "mean ratio against ratio of means: widest {:.2} % ({})",
        100.0 * widest.0,
        m.muscles[widest.1].name
    );
    assert!(
        widest.0 > 0.01,
        "the two definitions differ enough to matter"
    );
    // The start's simulation is the rescaled model's, and it puts fewer fibres off the
    // force–length curve than the model's values (the point of rescaling: our lines are
    // shorter or longer than those the parameters were made for).
    let again = Simulation::run(&r.model, &t, false).unwrap();
    for (a, b) in again.exercises.iter().zip(&r.simulation.exercises) {
        assert!((a.force - b.force).abs() <= 1e-9 * b.force);
    }
    let (initial_off, start_off) = (
        fibres_off_the_curve(&f.initial),
        fibres_off_the_curve(&r.simulation),
    );
    // The thesis's own initial set on its own geometry (Appendix C, Table 6): fewer still.
    let lengths = std::fs::read_to_string(common::root(
        "tests/data/thesis/appendixC_initial_lengths.csv",
    ))
    .unwrap();
    let thesis_off = lengths
        .lines()
        .skip(1)
        .map(|line| {
            let fields: Vec<f64> = line
                .split(',')
                .skip(1)
                .map(|x| x.parse().unwrap())
                .collect();
            let lom = fields[14];
            fields[..12]
                .iter()
                .filter(|l| !(0.5..=1.5).contains(&(*l / lom)))
                .count()
        })
        .sum::<usize>();
    eprintln!(
        "fibres outside 0.5-1.5 Lom of 228: initial {initial_off}, rescaled start {start_off}, thesis {thesis_off}"
    );
    assert!(start_off < initial_off);
    assert!(thesis_off <= start_off);
    // Rescaled, the muscles start at about the thesis's initial fibre lengths (its Table 10
    // initial column, Appendix C): what the rescaling is for.
    let thesis = std::fs::read_to_string(common::root(
        "tests/data/thesis/appendixC_initial_lengths.csv",
    ))
    .unwrap();
    let (mut from_model, mut from_start) = (0.0, 0.0);
    for line in thesis.lines().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        let i = m.muscles.iter().position(|x| x.name == fields[0]).unwrap();
        let pct: f64 = fields.last().unwrap().parse().unwrap();
        from_model += (mean_fibre(&f.initial, i) - pct / 100.0).abs() / 19.0;
        from_start += (mean_fibre(&r.simulation, i) - pct / 100.0).abs() / 19.0;
    }
    eprintln!(
        "mean |l/Lom - thesis initial|: model's values {from_model:.3}, rescaled start {from_start:.3}"
    );
    assert!(from_start < 0.5 * from_model);
    assert!(f.outcome.converged);
    assert!(f.fitted.total_abs_error_pct() <= 96.0);
    passive_share_within_goal(&f);
    snapshot("fit_rescaled_all_12", &m, &f);
}

#[test]
fn a_raised_interrupt_stops_both_fits_at_their_next_evaluation() {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    let m = common::model_file("models/shoulder_girdle.xml");
    let t = common::garner_shim_targets(&m);
    let all: Vec<usize> = (0..t.len()).collect();
    for method in ["thesis", "static"] {
        let flag = Arc::new(AtomicBool::new(false));
        // Sixteen whole searches: minutes of work unless the flag stops them.
        let options = Options {
            starts: 16,
            interrupt: model_tool::fit::Interrupt::new(flag.clone()),
            ..Options::default()
        };
        let raise = {
            let flag = flag.clone();
            std::thread::spawn(move || {
                std::thread::sleep(std::time::Duration::from_millis(300));
                flag.store(true, Ordering::Relaxed);
            })
        };
        let started = std::time::Instant::now();
        let result = match method {
            "thesis" => fit(&m, &t, &all, false, &options, &|_| {}).map(|_| ()),
            _ => model_tool::fit::fit_static(&m, &t, &all, false, &options, &|_| {}).map(|_| ()),
        };
        raise.join().unwrap();
        assert!(
            matches!(
                result,
                Err(model_tool::simulation::SimulationError::Interrupted)
            ),
            "{method}: {result:?}"
        );
        // Each search ends within an evaluation or so of the flag (about 0.1 s each).
        let took = started.elapsed().as_secs_f64();
        assert!(took < 5.0, "{method}: {took} s");
    }
}
