//! The fit's gradient: the derivative of each exercise's maximal force with respect to a muscle's
//! Lom and Lst (src/exercise/gradient.rs, the envelope theorem) equals the central difference of
//! the maximal force found by re-running the whole posture search with the parameter moved.

mod common;

use model_tool::exercise::Simulator;
use model_tool::exercise::gradient::force_gradient;
use model_tool::format::targets::Target;
use model_tool::model::Model;

fn targets(m: &model_tool::model::Model) -> Vec<Target> {
    common::garner_shim_targets(m)
}

fn max_force(m: &Model, target: &Target) -> f64 {
    Simulator::new(m, false)
        .unwrap()
        .simulate(target)
        .unwrap()
        .force
}

#[test]
fn the_envelope_gradient_equals_central_differences_of_the_maximal_force() {
    let m = common::model_file("models/shoulder_girdle.xml");
    let targets = targets(&m);
    let sim = Simulator::new(&m, false).unwrap();
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    // Interior maxima (elev_lo, pro_mid, ret_front) and family-end maxima (dep_lo, ret_back).
    for name in ["elev_lo", "pro_mid", "ret_front", "dep_lo", "ret_back"] {
        let target = targets.iter().find(|t| t.exercise == name).unwrap();
        let result = sim.simulate(target).unwrap();
        let gradient = force_gradient(&m, &result.muscles);
        // The three muscles the force depends on most.
        let mut order: Vec<usize> = (0..m.muscles.len()).collect();
        order.sort_by(|&a, &b| {
            let size = |i: usize| {
                gradient[i].optimal_fiber_length.abs() + gradient[i].tendon_slack_length.abs()
            };
            size(b).partial_cmp(&size(a)).unwrap()
        });
        for &i in &order[..3] {
            for lst in [false, true] {
                let h = 1e-6;
                let moved = |delta: f64| {
                    let mut p = m.clone();
                    let param = if lst {
                        &mut p.muscles[i].tendon_slack_length
                    } else {
                        &mut p.muscles[i].optimal_fiber_length
                    };
                    param.value += delta;
                    max_force(&p, target)
                };
                let fd = (moved(h) - moved(-h)) / (2.0 * h);
                let analytic = if lst {
                    gradient[i].tendon_slack_length
                } else {
                    gradient[i].optimal_fiber_length
                };
                let err = (analytic - fd).abs() / analytic.abs().max(1.0);
                assert!(
                    err <= 1e-4,
                    "{name}, {} {}: analytic {analytic} vs central difference {fd}",
                    m.muscles[i].name,
                    if lst { "Lst" } else { "Lom" }
                );
                worst = worst.max(err);
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 30);
    eprintln!("worst relative difference {worst:.2e} over {checked} derivatives");
}

/// The posture's slide along its family (src/exercise/slide.rs): at an interior maximum, how a
/// muscle's fibre length moves with another muscle's parameter (through the posture alone)
/// equals the central difference of the fibre length at the re-found maximum.
#[test]
fn the_slide_predicts_how_fibre_lengths_move_with_other_muscles_parameters() {
    let m = common::model_file("models/shoulder_girdle.xml");
    let targets = targets(&m);
    let mut checked = 0;
    for name in ["pro_back", "ret_mid", "ret_front"] {
        let target = targets.iter().find(|t| t.exercise == name).unwrap();
        let result = Simulator::new(&m, false).unwrap().simulate(target).unwrap();
        let slide = result
            .slide
            .as_ref()
            .unwrap_or_else(|| panic!("{name}: an interior, smooth maximum"));
        // The parameter that moves the posture most, and the fibre length it moves most
        // (another muscle's).
        let (p, lom) = (0..m.muscles.len())
            .flat_map(|i| [(i, true), (i, false)])
            .max_by(|a, b| {
                let size = |(i, lom): (usize, bool)| {
                    let (a, b) = slide.sigma_per_parameter[i];
                    if lom { a.abs() } else { b.abs() }
                };
                size(*a).partial_cmp(&size(*b)).unwrap()
            })
            .unwrap();
        let i = (0..m.muscles.len())
            .filter(|&i| i != p)
            .max_by(|&a, &b| {
                slide.fibre_per_sigma[a]
                    .abs()
                    .partial_cmp(&slide.fibre_per_sigma[b].abs())
                    .unwrap()
            })
            .unwrap();
        let per = if lom {
            slide.sigma_per_parameter[p].0
        } else {
            slide.sigma_per_parameter[p].1
        };
        let predicted = slide.fibre_per_sigma[i] * per;
        // The re-found maximum is refined to 1e-7 rad along the family, so the fibre length
        // it gives carries about fibre_per_sigma·1e-7 of noise: with h = 1e-5 that was a few
        // per cent of the quotient (pro_back: −4.47 against the slide's −4.63), with 1e-4 the
        // three agree to 0.4 %.
        let h = 1e-4;
        let fibre = |delta: f64| {
            let mut moved = m.clone();
            let param = if lom {
                &mut moved.muscles[p].optimal_fiber_length
            } else {
                &mut moved.muscles[p].tendon_slack_length
            };
            param.value += delta;
            Simulator::new(&moved, false)
                .unwrap()
                .simulate(target)
                .unwrap()
                .muscles[i]
                .state
                .normalized_fiber_length
        };
        let fd = (fibre(h) - fibre(-h)) / (2.0 * h);
        eprintln!(
            "{name}: {} through {}: slide {predicted:.5} vs central difference {fd:.5}",
            m.muscles[i].name, m.muscles[p].name
        );
        // Central differences of second differences (STEP 1e-4 along σ): a few per cent.
        assert!(
            (predicted - fd).abs() <= 0.03 * fd.abs() && fd.abs() > 1e-3,
            "{name}: {} through {} {}: slide {predicted} vs central difference {fd}",
            m.muscles[i].name,
            m.muscles[p].name,
            if lom { "Lom" } else { "Lst" }
        );
        checked += 1;
    }
    assert_eq!(checked, 3);
}

/// The fit scans the families with force tables (src/muscle/table.rs); the maxima it finds are
/// those of the exact search: the refined posture moves only within the flat top of the peak,
/// so the exact force there differs by a second-order amount.
#[test]
fn the_table_scanned_maximum_is_the_exact_one() {
    use model_tool::exercise::ForceTables;
    use model_tool::simulation::Simulation;
    let m = common::model_file("models/shoulder_girdle.xml");
    let families = Simulation::families(&m, &targets(&m), false).unwrap();
    let tables = ForceTables::new(&m, &ForceTables::ranges(&m, &families)).unwrap();
    let sim = Simulator::new(&m, false).unwrap();
    for f in &families {
        let exact = sim.maximum(f).unwrap();
        let scanned = sim.maximum_with(f, Some(&tables)).unwrap();
        assert!(
            (exact.force - scanned.force).abs() <= 1e-5 * exact.force.abs(),
            "{}: {} vs {}",
            f.target.exercise,
            exact.force,
            scanned.force
        );
    }
}

/// The fit's residual Jacobian (src/fit/objective.rs: the envelope gradient for the force rows,
/// the held-posture derivatives plus the posture's slide for the penalty rows) equals central
/// differences of the residuals through the whole search, at the default model's parameters
/// with all 12 exercises fitted, relative in the Frobenius norm per kind of row (measured
/// below). Without the slide (tried by disabling it) the penalty and mean rows miss the
/// posture's part.
#[test]
fn the_fit_residuals_jacobian_equals_central_differences() {
    use model_tool::exercise::{ExerciseResult, ForceTables};
    use model_tool::fit::objective::{residuals, set, values, variables};
    use model_tool::simulation::Simulation;
    let m = common::model_file("models/shoulder_girdle.xml");
    let families = Simulation::families(&m, &targets(&m), false).unwrap();
    let ranges = ForceTables::ranges(&m, &families);
    let vars = variables(&m);
    let fitted = vec![true; families.len()];
    let mut work = m.clone();
    let mut evaluate = |x: &[f64]| {
        set(&mut work, &vars, x);
        let sim = Simulator::new(&work, false).unwrap();
        let tables = ForceTables::new(&work, &ranges);
        let exercises: Vec<ExerciseResult> = families
            .iter()
            .map(|f| sim.maximum_with(f, tables.as_ref()).unwrap())
            .collect();
        residuals(&work, &exercises, &fitted, &vars)
    };
    let x0 = values(&m, &vars);
    let (r0, j0) = evaluate(&x0);
    let n = families.len();
    // Rows: the force rows, the fibre and passive penalty rows, then two mean rows per muscle.
    let means = r0.len() - 2 * m.muscles.len();
    let mut sums = [(0.0, 0.0); 3];
    let mut compared = 0;
    for c in 0..vars.len() {
        let h = 1e-4 * (vars[c].max - vars[c].min);
        let moved = |delta: f64| {
            let mut x = x0.clone();
            x[c] += delta;
            x
        };
        let (plus, _) = evaluate(&moved(h));
        let (minus, _) = evaluate(&moved(-h));
        // A penalty row appearing or vanishing between the two sides: not comparable.
        if plus.len() != r0.len() || minus.len() != r0.len() {
            continue;
        }
        compared += 1;
        for row in 0..r0.len() {
            let fd = (plus[row] - minus[row]) / (2.0 * h);
            let e = (fd - j0[(row, c)]).powi(2);
            let kind = if row < n {
                0
            } else if row < means {
                1
            } else {
                2
            };
            sums[kind] = (sums[kind].0 + e, sums[kind].1 + fd * fd);
        }
    }
    let [force, penalty, mean] = sums.map(|(e, f)| (e / f).sqrt());
    eprintln!(
        "relative Jacobian error over {compared} variables: force rows {force:.2e}, penalty rows {penalty:.2e}, mean rows {mean:.2e}"
    );
    assert!(compared >= 30, "{compared}");
    assert!(force <= 1e-3, "force rows: {force:.2e}");
    // The slide's σ-derivatives are central differences over ±1e-4 along the family.
    assert!(penalty <= 2e-2, "penalty rows: {penalty:.2e}");
    assert!(mean <= 2e-2, "mean rows: {mean:.2e}");
}

/// The static method's fit residuals (src/fit/static_objective.rs): their Jacobian at the
/// default model's parameters, all 12 exercises fitted, against central differences of the
/// residuals re-solved at every traced point, per kind of row. A variable whose step moves an
/// exercise's best traced point, or wakes or silences a penalty row, is not comparable (the
/// maximum over points has a kink there) and is counted apart.
#[test]
fn the_static_fit_residuals_jacobian_equals_central_differences() {
    use model_tool::fit::objective::{set, values, variables};
    use model_tool::fit::{static_objective, statics};
    let m = common::model_file("models/shoulder_girdle.xml");
    let families = statics::families(&m, &targets(&m), false).unwrap();
    let vars = variables(&m);
    let fitted = vec![true; families.len()];
    let mut work = m.clone();
    let mut evaluate = |x: &[f64]| {
        set(&mut work, &vars, x);
        let peaks = statics::peaks(&work, &families, &mut statics::Hints::new(&families)).unwrap();
        let points: Vec<usize> = peaks.iter().map(|p| p.point).collect();
        let (r, j) = static_objective::residuals(&work, &peaks, &fitted, &vars);
        (r, j, points)
    };
    let x0 = values(&m, &vars);
    let (r0, j0, points0) = evaluate(&x0);
    let n = families.len();
    let means = r0.len() - 2 * m.muscles.len();
    let mut sums = [(0.0, 0.0); 3];
    let (mut compared, mut kinked) = (0, 0);
    for c in 0..vars.len() {
        let h: f64 = std::env::var("H").map_or(1e-5, |v| v.parse().unwrap());
        let moved = |delta: f64| {
            let mut x = x0.clone();
            x[c] += delta;
            x
        };
        let (plus, _, points_plus) = evaluate(&moved(h));
        let (minus, _, points_minus) = evaluate(&moved(-h));
        if plus.len() != r0.len()
            || minus.len() != r0.len()
            || points_plus != points0
            || points_minus != points0
        {
            kinked += 1;
            continue;
        }
        compared += 1;
        for row in 0..r0.len() {
            let fd = (plus[row] - minus[row]) / (2.0 * h);
            let e = (fd - j0[(row, c)]).powi(2);
            let kind = if row < n {
                0
            } else if row < means {
                1
            } else {
                2
            };
            sums[kind] = (sums[kind].0 + e, sums[kind].1 + fd * fd);
        }
    }
    let [force, penalty, mean] = sums.map(|(e, f)| if f > 0.0 { (e / f).sqrt() } else { 0.0 });
    eprintln!(
        "static: relative Jacobian error over {compared} variables ({kinked} at a kink): force rows {force:.2e}, penalty rows {penalty:.2e}, mean rows {mean:.2e}"
    );
    assert!(compared >= 30, "{compared}");
    assert!(force <= 1e-4, "force rows: {force:.2e}");
    assert!(penalty <= 1e-3, "penalty rows: {penalty:.2e}");
    assert!(mean <= 1e-3, "mean rows: {mean:.2e}");
}

/// A muscle shorter than its tendon's slack length at every posture (the subclavius with a
/// 0.25 m tendon, its musculotendon about 0.07 m long) has no fibre: the static fit's
/// residuals and Jacobian stay finite there (0/0 in the fibre's derivatives made the whole
/// mean-band row NaN, which the solver read as a vanished gradient).
#[test]
fn a_muscle_shorter_than_its_tendon_leaves_the_static_jacobian_finite() {
    use model_tool::fit::objective::{set, values, variables};
    use model_tool::fit::{static_objective, statics};
    use model_tool::model::MuscleParameter;
    let m = common::model_file("models/shoulder_girdle.xml");
    let families = statics::families(&m, &targets(&m), false).unwrap();
    let vars = variables(&m);
    let subclav = m.muscles.iter().position(|u| u.name == "subclav").unwrap();
    let lst = vars
        .iter()
        .position(|v| v.muscle == subclav && v.kind == MuscleParameter::TendonSlackLength)
        .unwrap();
    let mut x = values(&m, &vars);
    x[lst] = 0.25;
    let mut work = m.clone();
    set(&mut work, &vars, &x);
    let peaks = statics::peaks(&work, &families, &mut statics::Hints::new(&families)).unwrap();
    assert!(
        peaks.iter().all(|p| p.fibres[subclav].fibre == 0.0),
        "the subclavius is slack at every peak"
    );
    let (r, j) = static_objective::residuals(&work, &peaks, &vec![true; peaks.len()], &vars);
    let bad: Vec<(usize, usize)> = (0..j.nrows())
        .flat_map(|row| (0..j.ncols()).map(move |c| (row, c)))
        .filter(|&(row, c)| !j[(row, c)].is_finite() || !r[row].is_finite())
        .collect();
    assert!(
        bad.is_empty(),
        "{} entries not finite: {:?}",
        bad.len(),
        &bad[..bad.len().min(5)]
    );
}
