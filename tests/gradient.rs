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
        let gradient = force_gradient(&m, &result);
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
