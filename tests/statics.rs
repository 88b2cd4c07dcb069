//! The static method (docs/method.md §8) on the default model with the glenohumeral joint
//! stabilised: equilibrium, a thorax that only pushes, activations that reproduce the forces,
//! and no dependence on inertia.

mod common;

use common::{garner_shim_targets, model_file};
use model_tool::exercise::Simulator;
use model_tool::exercise::statics::StaticResult;
use model_tool::model::Model;
use model_tool::muscle::Unit;

fn stabilised(m: &Model) -> Vec<usize> {
    vec![
        m.joints
            .iter()
            .position(|j| j.name == "glenohumeral")
            .unwrap(),
    ]
}

fn run(m: &Model) -> Vec<StaticResult> {
    let sim = Simulator::new(m, false).unwrap();
    garner_shim_targets(m)
        .iter()
        .map(|t| {
            let family = sim.traced(t).unwrap();
            sim.static_maximum(&family, &stabilised(m)).unwrap()
        })
        .collect()
}

#[test]
fn each_static_maximum_is_in_equilibrium_with_a_pushing_thorax() {
    let m = model_file("models/shoulder_girdle.xml");
    let results = run(&m);
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for r in &results {
        let eq = &r.posture.equilibrium;
        let p = &r.pattern;
        // Recomputed from the columns: every free coordinate balances.
        for &q in &eq.free {
            let residual = eq.residual(q, &p.muscle_forces, &p.contact_forces, p.force);
            worst.0 = worst.0.max(residual.abs());
            assert!(
                residual.abs() <= 1e-9,
                "{}: {} N·m on coordinate {q}",
                r.exercise(),
                residual
            );
        }
        for &n in &p.contact_forces {
            assert!(n >= -1e-9, "{}: the thorax pulls with {n} N", r.exercise());
        }
        assert!(
            r.force() > 0.0
                && p.force >= r.force() * (1.0 - 2e-9)
                && p.force <= r.force() * (1.0 + 1e-9)
        );
        // Each activation's equilibrium force is the pattern's force, to 1e-9 of the muscle's
        // maximal isometric force (the scale of the equilibrium's own precision: a pattern
        // force of 0.12 N just above the passive one is met to 1.6e-9 N).
        for (i, muscle) in m.muscles.iter().enumerate() {
            let a = r.activations[i];
            assert!((0.0..=1.0).contains(&a));
            let f = Unit::of(muscle)
                .equilibrium(eq.lengths[i], a)
                .unwrap()
                .force;
            let want = p.muscle_forces[i];
            let rel = (f - want).abs() / Unit::of(muscle).max_isometric_force;
            worst.1 = worst.1.max(rel);
            assert!(
                rel <= 1e-9,
                "{} {}: a = {a} gives {f} N, the pattern {want} N",
                r.exercise(),
                muscle.name
            );
        }
        worst.2 = worst
            .2
            .max(-p.contact_forces.iter().cloned().fold(0.0, f64::min));
    }
    eprintln!(
        "worst residual {:.1e} N·m, activation {:.1e} relative",
        worst.0, worst.1
    );
    for r in &results {
        let names: Vec<String> = r
            .activations
            .iter()
            .enumerate()
            .filter(|(_, a)| **a > 0.05)
            .map(|(i, a)| format!("{} {a:.2}", m.muscles[i].name))
            .collect();
        eprintln!(
            "{} {:.1} N contacts {:?} reactions {:?}: {}",
            r.exercise(),
            r.force(),
            r.pattern.contact_forces,
            r.reactions,
            names.join(", ")
        );
    }
}

/// The printed limits are F*'s rates: each external moment's and each muscle's full and passive
/// forces' rate lies between F*'s one-sided differences (F* is concave in both; they differ only where
/// the optimal vertex is degenerate), re-solving the programme at the maximum's posture.
#[test]
fn what_limits_each_force_is_its_rate_of_change() {
    use model_tool::exercise::statics::programme;
    let m = model_file("models/shoulder_girdle.xml");
    let (mut moments, mut muscles) = (0, 0);
    for r in run(&m) {
        let eq = &r.posture.equilibrium;
        let bounds = &r.posture.bounds;
        let f = r.force();
        let within = |rate: f64, up: f64, down: f64, what: &str| {
            let (lo, hi) = (up.min(down), up.max(down));
            let slack = 1e-6 * rate.abs().max(1.0);
            assert!(
                rate >= lo - slack && rate <= hi + slack,
                "{} {what}: rate {rate}, one-sided {up} and {down}",
                r.exercise()
            );
        };
        const STEP: f64 = 1e-4;
        for (q, rate) in r.force_per_moment() {
            // An external moment τ at q adds to the row: Σ … + τ_gravity + τ = 0.
            let at = |tau: f64| {
                let mut moved = eq.clone();
                moved.columns.gravity[q] += tau;
                programme::largest(&moved, bounds).unwrap().force
            };
            within(
                rate,
                (at(STEP) - f) / STEP,
                (f - at(-STEP)) / STEP,
                &m.coordinates[q].name,
            );
            moments += 1;
        }
        for (i, muscle) in m.muscles.iter().enumerate() {
            // F*'s one-sided differences with muscle i's full (`active`) and passive bounds
            // moved by ±step.
            let sides = |step: f64, active: bool, passive: bool| {
                let at = |d: f64| {
                    let mut moved = bounds.clone();
                    if active {
                        moved.active[i] += d;
                    }
                    if passive {
                        moved.passive[i] += d;
                    }
                    programme::largest(eq, &moved).unwrap().force
                };
                ((at(step) - f) / step, (f - at(-step)) / step)
            };
            let l = &r.posture.largest;
            // A muscle whose activation changes nothing (a range under programme::span's floor)
            // has its rate split between its two equal bounds; their sum is its rate.
            if bounds.active[i] - bounds.passive[i] <= 1e-9 * bounds.active[i].abs().max(1.0) {
                let (up, down) = sides(STEP, true, true);
                within(l.per_active[i] + l.per_passive[i], up, down, &muscle.name);
                muscles += 1;
                continue;
            }
            let (up, down) = sides(STEP, true, false);
            within(l.per_active[i], up, down, &muscle.name);
            // The passive bound below the full one: moved only as far as the range allows.
            let step = STEP.min(0.5 * (bounds.active[i] - bounds.passive[i]));
            if step > 0.0 {
                let (up, down) = sides(step, false, true);
                within(l.per_passive[i], up, down, &muscle.name);
            }
            muscles += 1;
        }
    }
    assert_eq!((moments, muscles), (12 * 5, 12 * 19));
}

#[test]
fn static_forces_do_not_depend_on_inertia() {
    let m = model_file("models/shoulder_girdle.xml");
    let mut heavy = m.clone();
    for b in &mut heavy.bodies {
        b.inertia *= 10.0;
    }
    for (a, b) in run(&m).iter().zip(run(&heavy).iter()) {
        let rel = (a.force() - b.force()).abs() / a.force();
        assert!(
            rel <= 1e-9,
            "{}: {} against {} N",
            a.exercise(),
            a.force(),
            b.force()
        );
    }
}

/// The default model's static tables with its initial parameters, through the binary
/// (`simulate --method static`): forces, least-effort activations, contact forces, the
/// glenohumeral reactions and the scapula's rotations against rest.
#[test]
fn the_static_tables_of_the_default_model() {
    let out = common::tool(&[
        "simulate",
        "models/shoulder_girdle.xml",
        "models/targets/garner_shim_male.csv",
        "--method",
        "static",
    ]);
    assert!(out.status.success(), "{}", common::stderr(&out));
    common::with_snapshots("", || {
        insta::assert_snapshot!("simulate_default_static", common::stdout(&out));
    });
}

/// The thesis method stays the default and ignores `<Stabilised>`: the default model's
/// protocols name the glenohumeral joint, and `simulate` without `--method` gives the thesis's
/// tables (their snapshot is unchanged).
#[test]
fn a_run_takes_one_method() {
    let m = model_file("models/shoulder_girdle.xml");
    assert!(
        m.protocols
            .iter()
            .all(|p| p.method == model_tool::format::document::Method::Thesis
                && p.stabilised == stabilised(&m))
    );
    // A model whose protocols disagree needs --method.
    let text = std::fs::read_to_string(common::root("models/shoulder_girdle.xml"))
        .unwrap()
        .replacen(
            r#"<Protocol name="elevation" effort="proximal">"#,
            r#"<Protocol name="elevation" effort="proximal" method="static">"#,
            1,
        );
    let dir = common::test_dir("methods");
    let file = dir.join("mixed.xml");
    std::fs::write(&file, text).unwrap();
    let file = file.to_str().unwrap();
    let out = common::tool(&["simulate", file, "models/targets/garner_shim_male.csv"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        common::stderr(&out).contains("the targets' protocols use different methods ('elevation' static, 'depression' thesis); choose one for the run with --method"),
        "{}",
        common::stderr(&out)
    );
    let out = common::tool(&[
        "simulate",
        file,
        "models/targets/garner_shim_male.csv",
        "--method",
        "static",
        "--format",
        "json",
    ]);
    assert!(out.status.success(), "{}", common::stderr(&out));
    let json: serde_json::Value = serde_json::from_str(&common::stdout(&out)).unwrap();
    assert_eq!(json["method"], "static");
    assert_eq!(json["provenance"]["options"]["method"], "static");
    assert_eq!(json["exercises"].as_array().unwrap().len(), 12);
}

/// The largest force's envelope derivative at each exercise's static maximum of the default
/// model (the posture held), against one-sided differences of the re-solved programme in every
/// Lom and Lst. The refined maximum sits where the programme's optimal vertex changes along the
/// family, so many parameters meet a kink there: where both one-sided differences agree the
/// derivative must equal them; where they differ it must lie between them (a subgradient: F* is
/// concave in the force bounds). The least-effort pattern's derivative is checked where the fit
/// uses it, at traced points (tests/gradient.rs).
#[test]
fn static_derivatives_equal_differences_of_the_programmes() {
    use model_tool::exercise::statics::sensitivity;
    let m = model_file("models/shoulder_girdle.xml");
    let results = run(&m);
    let stabilised = stabilised(&m);
    let h = 1e-5;
    let (mut smooth, mut kinks) = (0, 0);
    for r in &results {
        let protocol = m.protocol_index(&r.target.protocol).unwrap();
        let solve = |model: &Model| {
            let sim = Simulator::new(model, false).unwrap();
            sim.static_posture(protocol, &stabilised, r.coordinates())
                .unwrap()
                .largest
                .force
        };
        let s = &r.posture;
        let bounds = sensitivity::bound_derivatives(&m, &s.equilibrium);
        let dlargest = sensitivity::largest_derivatives(&s.largest, &bounds);
        let scale = dlargest.iter().fold(1.0_f64, |a, d| a.max(d.abs()));
        for (p, &d) in dlargest.iter().enumerate() {
            let moved = |step: f64| {
                let mut model = m.clone();
                let muscle = &mut model.muscles[p / 2];
                if p % 2 == 0 {
                    muscle.optimal_fiber_length.value += step;
                } else {
                    muscle.tendon_slack_length.value += step;
                }
                solve(&model)
            };
            // One-sided differences, Richardson-extrapolated (2·D(h/2) − D(h)) so that the
            // curvature within one vertex's region does not count.
            let centre = r.force();
            let one_sided = |sign: f64| {
                let d = |step: f64| sign * (moved(sign * step) - centre) / step;
                2.0 * d(0.5 * h) - d(h)
            };
            let (forward, backward) = (one_sided(1.0), one_sided(-1.0));
            // The differences' own noise: the vertex's F* is exact to about 1e-12 of itself, and
            // the extrapolated differences weigh it by 5/h.
            let tol = 1e-5 * scale + 1e-11 * centre / h;

            let name = format!("{} {} p{p}", r.exercise(), m.muscles[p / 2].name);
            if (forward - backward).abs() <= tol {
                smooth += 1;
                assert!(
                    (d - 0.5 * (forward + backward)).abs() <= tol,
                    "{name}: dF*/dp {d} against {forward} / {backward}"
                );
            } else {
                kinks += 1;
                let (lo, hi) = (forward.min(backward), forward.max(backward));
                assert!(
                    d >= lo - tol && d <= hi + tol,
                    "{name}: dF*/dp {d} outside the one-sided {forward} / {backward}"
                );
            }
        }
    }
    eprintln!("{smooth} smooth, {kinks} at a kink");
    assert!(
        smooth + kinks == 12 * 38 && smooth >= 300,
        "{smooth} smooth"
    );
}

/// The default model and its 12 static families.
fn default_families() -> (Model, Vec<model_tool::fit::statics::StaticFamily>) {
    let m = model_file("models/shoulder_girdle.xml");
    let targets = garner_shim_targets(&m);
    let families = model_tool::fit::statics::families(&m, &targets, false).unwrap();
    (m, families)
}

/// Every Lom and Lst of `model` moved by a factor within 1 ± `share`.
fn perturb(model: &mut Model, rng: &mut common::Rng, share: f64) {
    for muscle in &mut model.muscles {
        muscle.optimal_fiber_length.value *= 1.0 + rng.range(-share, share);
        muscle.tendon_slack_length.value *= 1.0 + rng.range(-share, share);
    }
}

/// Calls `f` with every traced posture's programme of the 12 families that has a largest force,
/// with the default model's parameters and then with every Lom and Lst moved by up to ±15 %
/// (drawn with `seed`).
fn each_programme(
    seed: u64,
    mut f: impl FnMut(
        &model_tool::exercise::statics::equilibrium::Equilibrium,
        &model_tool::exercise::statics::programme::Bounds,
        &model_tool::exercise::statics::programme::Largest,
    ),
) {
    use model_tool::exercise::statics::programme;
    let (m, families) = default_families();
    let mut rng = common::Rng::new(seed);
    for moved in [false, true] {
        let mut model = m.clone();
        if moved {
            perturb(&mut model, &mut rng, 0.15);
        }
        for eq in families.iter().flat_map(|f| f.points.iter().flatten()) {
            let bounds = programme::Bounds::at(&model, eq).unwrap();
            if let Ok(largest) = programme::largest(eq, &bounds) {
                f(eq, &bounds, &largest);
            }
        }
    }
}

/// Every traced posture's largest-force programme of the 12 families, with the default model's
/// parameters and with every Lom and Lst moved by up to ±15 %: the simplex's F* equals a second
/// solver's (microlp, an independent simplex) to 1e-10 relative (measured 1.3e-12), and its
/// multipliers' weak-duality bound (`bound.rs`) equals F* (strong duality) to 1e-10 (1.5e-13).
#[test]
fn the_largest_force_is_an_optimal_vertex_at_every_traced_posture() {
    use model_tool::exercise::statics::bound;
    let (mut solved, mut worst, mut worst_dual) = (0, 0.0f64, 0.0f64);
    each_programme(11, |eq, bounds, largest| {
        let other = common::microlp::largest_force(eq, bounds).expect("microlp solves it");
        let scale = largest.force.abs().max(1.0);
        worst = worst.max((largest.force - other).abs() / scale);
        let dual = bound::upper_bound(eq, bounds, &largest.multipliers).unwrap();
        worst_dual = worst_dual.max((dual - largest.force).abs() / scale);
        solved += 1;
    });
    eprintln!(
        "{solved} programmes: microlp within {worst:.1e}, the dual bound within {worst_dual:.1e}"
    );
    assert!(solved > 1500, "{solved} programmes");
    assert!(
        worst <= 1e-10,
        "F* differs from microlp's by {worst:e} relative"
    );
    assert!(
        worst_dual <= 1e-10,
        "the dual bound differs from F* by {worst_dual:e}"
    );
}

/// Every traced posture's least-effort pattern of the 12 families, with the default model's
/// parameters and with every Lom and Lst moved by up to ±15 %: the exact solution on the optimal
/// face (`least_effort.rs`) is found at every posture, holds F = F*, balances every row, and
/// meets the programme's optimality conditions with its multipliers λ (each free muscle's share
/// clamp((A − P)·r·λ/2, 0, 1); each open contact's r·λ ≤ 0, and 0 where it pushes), which
/// certify the minimum of a convex programme. The interior point (Clarabel) minimises over the
/// force sets within 1e-9 of F*, which hold the face: its effort is no more than the exact one's.
#[test]
fn the_least_effort_pattern_meets_its_optimality_conditions() {
    use model_tool::exercise::statics::{least_effort, programme};
    let (mut solved, mut worst_kkt, mut worst_row) = (0, 0.0f64, 0.0f64);
    let (mut worst_share, mut worst_effort) = (0.0f64, f64::NEG_INFINITY);
    each_programme(13, |eq, bounds, largest| {
        let exact = least_effort::pattern(eq, bounds, largest)
            .unwrap_or_else(|| panic!("no exact pattern at F* {}", largest.force));
        let p = &exact.pattern;
        assert_eq!(p.force, largest.force);
        let along = |g: &[f64]| -> f64 {
            eq.free
                .iter()
                .zip(&exact.multipliers)
                .map(|(&q, l)| g[q] * l)
                .sum()
        };
        let share = |p: &programme::Pattern, i: usize| {
            (p.muscle_forces[i] - bounds.passive[i]) / programme::span(bounds, i)
        };
        for (i, r) in eq.columns.muscles.iter().enumerate() {
            let range = programme::range(bounds, i);
            let u = (p.muscle_forces[i] - bounds.passive[i]) / range.max(1e-300);
            let want = match exact.held[i] {
                Some(h) => h,
                None => (0.5 * range * along(r)).clamp(0.0, 1.0),
            };
            if range > 1e-6 {
                worst_kkt = worst_kkt.max((u - want).abs());
            }
        }
        for &j in &exact.open {
            let r = &eq.columns.contacts[j];
            let scale = exact.multipliers.iter().map(|l| l * l).sum::<f64>().sqrt()
                * eq.free.iter().map(|&q| r[q] * r[q]).sum::<f64>().sqrt();
            let slack = along(r) / scale.max(1e-300);
            assert!(slack <= 1e-9, "contact {j}: r·λ {slack:e} of its scale");
            if p.contact_forces[j] > 1e-6 {
                worst_kkt = worst_kkt.max(slack.abs());
            }
        }
        assert!(p.contact_forces.iter().all(|&n| n >= 0.0));
        for &q in &eq.free {
            let r = eq.residual(q, &p.muscle_forces, &p.contact_forces, p.force);
            worst_row = worst_row.max(r.abs());
        }
        let interior = programme::least_effort_interior(eq, bounds, largest.force).unwrap();
        let effort = |p: &programme::Pattern| -> f64 {
            (0..bounds.passive.len()).map(|i| share(p, i).powi(2)).sum()
        };
        worst_effort = worst_effort.max(effort(&interior) - effort(p));
        for i in 0..bounds.passive.len() {
            worst_share = worst_share.max((share(p, i) - share(&interior, i)).abs());
        }
        solved += 1;
    });
    eprintln!(
        "{solved} patterns: optimality conditions to {worst_kkt:.1e}, rows to {worst_row:.1e} N·m; \
         the interior point's shares within {worst_share:.1e}, its effort above by at most {worst_effort:.1e}"
    );
    assert!(solved > 1500, "{solved} patterns");
    assert!(
        worst_kkt <= 1e-9,
        "an optimality condition is off by {worst_kkt:e}"
    );
    assert!(worst_row <= 1e-9, "a row is off by {worst_row:e} N·m");
    assert!(
        worst_effort <= 1e-6,
        "the interior point's effort is above the exact one's by {worst_effort:e}"
    );
}

/// The pruned scan (`bound.rs`) finds the same best point and F* (to 1e-12; measured 5.4e-16, the
/// simplex started from the kept bases) as solving every traced point from phase 1, over a
/// sequence of parameter sets that carry the multipliers and bases from one to the next as the
/// fit does, and solves fewer programmes (1194 of 5233). Without the kept proofs of
/// infeasibility (every infeasible posture solved again) it finds the same point, F* and
/// multipliers to the bit, solving 1770. The points' ceilings leave 2367 of the 5917 bounds to
/// solve.
#[test]
fn the_pruned_scan_equals_the_full_scan() {
    use model_tool::exercise::statics::{bound, programme};
    let (m, families) = default_families();
    let mut hints: Vec<Vec<Option<programme::Largest>>> = families
        .iter()
        .map(|f| vec![None; f.points.len()])
        .collect();
    let mut infeasible: Vec<Vec<Option<Vec<f64>>>> = families
        .iter()
        .map(|f| vec![None; f.points.len()])
        .collect();
    let mut unproved_hints = hints.clone();
    let mut rng = common::Rng::new(5);
    let mut model = m.clone();
    let (mut pruned, mut full, mut worst, mut unproved) = (0, 0, 0.0f64, 0);
    let (mut bounded, mut exact_bounds) = (0, 0);
    for _ in 0..6 {
        for (((f, h), i), u) in families
            .iter()
            .zip(&mut hints)
            .zip(&mut infeasible)
            .zip(&mut unproved_hints)
        {
            let points: Vec<_> = f.points.iter().map(Option::as_ref).collect();
            let scan = bound::scan(&model, &points, h, i);
            let again = bound::scan(&model, &points, u, &mut vec![None; points.len()]);
            let (a, b) = (scan.best.as_ref().unwrap(), again.best.as_ref().unwrap());
            assert_eq!(a.point, b.point, "{}", f.target.exercise);
            assert_eq!(a.largest.force.to_bits(), b.largest.force.to_bits());
            assert_eq!(a.largest.multipliers, b.largest.multipliers);
            unproved += again.solved;
            (bounded, exact_bounds) = (bounded + scan.bounded, exact_bounds + scan.exact_bounds);
            let mut best: Option<(usize, f64)> = None;
            for (k, eq) in points.iter().enumerate() {
                let Some(eq) = eq else { continue };
                let bounds = programme::Bounds::at(&model, eq).unwrap();
                if let Ok(l) = programme::largest(eq, &bounds) {
                    full += 1;
                    if best.is_none_or(|(_, b)| l.force > b) {
                        best = Some((k, l.force));
                    }
                }
            }
            // Started from other bases the simplex reaches the optimum through other vertices:
            // the same value to rounding.
            let (got, want) = (scan.best.unwrap(), best.unwrap());
            let differs = (got.largest.force - want.1).abs() / want.1.abs().max(1.0);
            worst = worst.max(differs);
            assert!(
                got.point == want.0 || differs <= 1e-12,
                "{}: point {} against {}",
                f.target.exercise,
                got.point,
                want.0
            );
            pruned += scan.solved;
        }
        perturb(&mut model, &mut rng, 0.03);
    }
    eprintln!(
        "{pruned} programmes solved of {full} ({unproved} without the proofs); F* within \
         {worst:.1e}; {exact_bounds} bounds solved of {bounded}"
    );
    assert!(exact_bounds < bounded / 2, "{exact_bounds} of {bounded}");
    assert!(pruned < full / 2, "{pruned} of {full}");
    assert!(
        pruned < unproved,
        "{pruned} with the proofs, {unproved} without"
    );
    assert!(worst <= 1e-12, "F* differs by {worst:e}");
}

/// `fit --method static` through the binary, a short search: it lowers Σ|error|, writes only
/// Lom and Lst back, its JSON says which method it used, and its report directory holds the
/// static method's files with the activations' heat map.
#[test]
fn a_static_fit_lowers_the_error_and_changes_only_the_muscle_parameters() {
    let dir = common::test_dir("static_fit");
    let out_model = dir.join("fitted.xml");
    let report = dir.join("report");
    let out = common::tool(&[
        "fit",
        "models/shoulder_girdle.xml",
        "models/targets/garner_shim_male.csv",
        "--method",
        "static",
        "--restarts",
        "0",
        "--max-iterations",
        "2",
        "--allow-unconverged",
        "--format",
        "json",
        "-o",
        out_model.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", common::stderr(&out));
    let json: serde_json::Value = serde_json::from_str(&common::stdout(&out)).unwrap();
    assert_eq!(json["method"], "static");
    let files: Vec<String> = {
        let mut f: Vec<String> = std::fs::read_dir(&report)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        f.sort();
        f
    };
    assert_eq!(
        files,
        [
            "determination.svg",
            "exercises.csv",
            "fit.json",
            "fit.txt",
            "index.html",
            "poses.csv"
        ]
    );
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("fit.json")).unwrap()).unwrap();
    assert_eq!(saved["total_abs_error_pct"], json["total_abs_error_pct"]);
    let html = std::fs::read_to_string(report.join("index.html")).unwrap();
    // Two scenarios, each with one shaded cell per muscle and exercise.
    assert_eq!(html.matches("<h3>Activations</h3>").count(), 2);
    assert!(html.matches("<td style=\"background:").count() >= 2 * 19 * 12);
    assert_eq!(json["provenance"]["options"]["method"], "static");
    let (initial, fitted) = (
        json["initial_total_abs_error_pct"].as_f64().unwrap(),
        json["total_abs_error_pct"].as_f64().unwrap(),
    );
    assert!(fitted < initial - 50.0, "Σ|error| {initial} → {fitted} %");
    // Line by line, only the muscles' optimal fibre and tendon slack lengths differ.
    let before = std::fs::read_to_string(common::root("models/shoulder_girdle.xml")).unwrap();
    let after = std::fs::read_to_string(&out_model).unwrap();
    assert_eq!(before.lines().count(), after.lines().count());
    let mut changed = 0;
    for (a, b) in before.lines().zip(after.lines()) {
        if a != b {
            assert!(
                a.contains("<optimal_fiber_length") || a.contains("<tendon_slack_length"),
                "{a} → {b}"
            );
            changed += 1;
        }
    }
    assert!(changed >= 19, "{changed} lines changed");
}

/// `report --method static`: one self-contained page, the activations of every muscle at every
/// exercise shaded from white (passive) to vermillion (full), the contact forces in blue, the
/// model views with each path as wide as its activation.
#[test]
fn the_static_report_shades_the_activations() {
    let dir = common::test_dir("static_report");
    let out = common::tool(&[
        "report",
        "models/shoulder_girdle.xml",
        "models/targets/garner_shim_male.csv",
        "--method",
        "static",
        "-o",
        dir.join("r").to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", common::stderr(&out));
    let names: Vec<String> = std::fs::read_dir(dir.join("r"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["index.html"]);
    let html = std::fs::read_to_string(dir.join("r/index.html")).unwrap();
    // Nothing from a network (the SVG namespace is a name); the viewer's script inline.
    let cleaned = html.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
    for bad in ["http://", "https://", "<script src", "<img"] {
        assert!(!cleaned.contains(bad), "{bad}");
    }
    // The model at each maximum, inline: 12 exercises × 3 views, and one 3-D view.
    assert_eq!(html.matches("<svg ").count(), 36);
    assert_eq!(html.matches("class=\"viewer\"").count(), 1);
    // A path is as wide as its activation: the levator, fully active in elev_lo (the first
    // exercise, whose anterior view comes first), is vermillion at 3.75 px.
    let lvs = html
        .lines()
        .find(|l| l.contains("data-path=\"lvs\""))
        .unwrap();
    assert!(
        lvs.contains("stroke=\"#D55E00\" stroke-width=\"3.75\""),
        "{lvs}"
    );
    // Full activation is vermillion, none white; the levator is fully active in elev_lo.
    assert!(html.contains("<th>lvs</th><td style=\"background:#d55e00;color:#fff\">1.00</td>"));
    assert!(html.contains("background:#ffffff;color:#111\">0.00</td>"));
    assert_eq!(html.matches("<h3>Contact forces (N)</h3>").count(), 1);
}

/// The default model's all-12 fit by the static method, through the binary with the default
/// options: its forces, parameters and the fitted and initial models' static tables
/// (docs/reproduction.md reads them).
#[test]
fn the_static_tables_of_the_all_12_fit() {
    let (dir, out) = static_fit("static_fit_all_12", &[]);
    common::with_snapshots("", || {
        insta::assert_snapshot!("fit_default_static", common::stdout(&out));
    });
    // The figures docs/reproduction.md reads from the fitted and initial models' static runs.
    let fitted = static_json(dir.join("fitted.xml").to_str().unwrap());
    let initial = static_json("models/shoulder_girdle.xml");
    let six = elevation_depression_error(&fitted);
    let figures = format!(
        "{}\nΣ|error| over the elevations and depressions {six:.1}\nTable 2 cells agreeing, initial parameters: {}\n",
        static_figures(&fitted),
        table_2_agreement(&initial).0
    );
    common::with_snapshots("", || {
        insta::assert_snapshot!("fit_default_static_figures", figures);
    });
}

/// The all-12 static fit with a longer search (`--restarts 60`, 60 kicked restarts from the
/// best point so far): the figures docs/reproduction.md reads for what the search reaches
/// (Σ|error|, the parameters on a bound, the active fibres outside 0.5–1.5 Lom), and what each
/// parameter on a bound buys: Σ|error| and the exercise it moves most with that parameter moved
/// off its bound (Lom ×1.1, ×1.2, ×1.5; Lst to 2, 5, 10, 20 mm), every other one as fitted.
#[test]
fn the_static_fit_with_a_longer_search() {
    let (dir, out) = static_fit(
        "static_fit_restarts",
        &["--restarts", "60", "--format", "json"],
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut on_bound = Vec::new();
    for p in json["parameters"].as_array().unwrap() {
        for (key, name) in [
            ("optimal_fiber_length_m", "Lom"),
            ("tendon_slack_length_m", "Lst"),
        ] {
            let v = &p[key];
            let (x, lo, hi) = (
                v["fitted"].as_f64().unwrap(),
                v["min"].as_f64().unwrap(),
                v["max"].as_f64().unwrap(),
            );
            if x <= lo || x >= hi {
                let muscle = p["muscle"].as_str().unwrap().to_string();
                on_bound.push((format!("{name}({muscle}) {x}"), muscle, key, x, x <= lo));
            }
        }
    }
    let fitted_path = dir.join("fitted.xml");
    let fitted = static_json(fitted_path.to_str().unwrap());
    let text = std::fs::read_to_string(&fitted_path).unwrap();
    let mut off_bound = String::new();
    for (label, muscle, key, x, low) in &on_bound {
        assert!(low, "{label} is on its upper bound");
        let (tag, moves): (&str, Vec<(String, f64)>) = if *key == "optimal_fiber_length_m" {
            let f = [1.1, 1.2, 1.5];
            (
                "optimal_fiber_length",
                f.iter().map(|f| (format!("×{f}"), x * f)).collect(),
            )
        } else {
            let mm = [2.0, 5.0, 10.0, 20.0];
            (
                "tendon_slack_length",
                mm.iter().map(|m| (format!("{m} mm"), m / 1000.0)).collect(),
            )
        };
        off_bound += &format!("{label} off its bound:");
        let mut most_moved = None;
        for (what, value) in moves {
            let moved = dir.join("moved.xml");
            std::fs::write(&moved, with_parameter(&text, muscle, tag, value)).unwrap();
            let run = static_json(moved.to_str().unwrap());
            // The exercise whose error moves most.
            let (name, before, after) = fitted["exercises"]
                .as_array()
                .unwrap()
                .iter()
                .zip(run["exercises"].as_array().unwrap())
                .map(|(a, b)| {
                    let e = |r: &serde_json::Value| r["error_pct"].as_f64().unwrap();
                    (a["name"].as_str().unwrap().to_string(), e(a), e(b))
                })
                .max_by(|a, b| (a.2 - a.1).abs().total_cmp(&(b.2 - b.1).abs()))
                .unwrap();
            off_bound += &format!(
                " {what}: Σ {:.1} ({name} {before:+.1} → {after:+.1} %);",
                run["total_abs_error_pct"].as_f64().unwrap()
            );
            most_moved.get_or_insert(name);
        }
        // The muscle at the exercise it moves most, in the fitted model.
        let name = most_moved.unwrap();
        let exercise = fitted["exercises"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["name"] == name.as_str())
            .unwrap();
        let muscles = exercise["muscles"].as_array().unwrap();
        let it = muscles
            .iter()
            .find(|m| m["name"] == muscle.as_str())
            .unwrap();
        let full: Vec<&str> = muscles
            .iter()
            .filter(|m| m["activation"].as_f64().unwrap() >= 1.0 - 1e-9)
            .map(|m| m["name"].as_str().unwrap())
            .collect();
        // The equilibrium row whose moment is worth most force there.
        let (row, rate) = exercise["force_per_moment_n_per_nm"]
            .as_object()
            .unwrap()
            .iter()
            .map(|(q, v)| (q.as_str(), v.as_f64().unwrap()))
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .unwrap();
        let contact = exercise["contact_forces"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["normal_force_n"].as_f64().unwrap())
            .fold(0.0f64, f64::max);
        off_bound += &format!(
            "\n  at {name}: {muscle} a {:.2}, {:.1} N, {:.2} N per N of full force, l/Lom {:.2}; \
             fully active: {}; largest contact force {contact:.1} N; the {row} row binds most, \
             {rate:+.2} N of force per N·m\n",
            it["activation"].as_f64().unwrap(),
            it["force_n"].as_f64().unwrap(),
            it["force_per_full_force"].as_f64().unwrap(),
            it["normalized_fiber_length"].as_f64().unwrap(),
            full.join(" ")
        );
    }
    let labels: Vec<&str> = on_bound.iter().map(|b| b.0.as_str()).collect();
    let figures = format!(
        "{}\nruns {}, evaluations {}\nparameters on a bound: {}\n{off_bound}",
        static_figures(&fitted),
        json["runs"].as_array().unwrap().len(),
        json["evaluations"],
        labels.join(", ")
    );
    common::with_snapshots("", || {
        insta::assert_snapshot!("fit_static_restarts_figures", figures);
    });
}

/// Model file `text` with muscle `muscle`'s `tag` element (optimal_fiber_length or
/// tendon_slack_length) set to `value`, its bounds kept.
fn with_parameter(text: &str, muscle: &str, tag: &str, value: f64) -> String {
    let start = text.find(&format!("<Muscle name=\"{muscle}\">")).unwrap();
    let open = start + text[start..].find(&format!("<{tag} ")).unwrap();
    let body = open + text[open..].find('>').unwrap() + 1;
    let close = body + text[body..].find('<').unwrap();
    format!("{}{value}{}", &text[..body], &text[close..])
}

/// `fit --method static` of the default model on the Garner & Shim targets with `extra`
/// options, the fitted model written to `fitted.xml` in a fresh directory named `name`.
fn static_fit(name: &str, extra: &[&str]) -> (std::path::PathBuf, std::process::Output) {
    let dir = common::test_dir(name);
    let fitted = dir.join("fitted.xml");
    let mut args = vec![
        "fit",
        "models/shoulder_girdle.xml",
        "models/targets/garner_shim_male.csv",
        "--method",
        "static",
        "-o",
        fitted.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = common::tool(&args);
    assert!(out.status.success(), "{}", common::stderr(&out));
    (dir, out)
}

/// `simulate --method static --format json` of `model` on the Garner & Shim targets.
fn static_json(model: &str) -> serde_json::Value {
    let out = common::tool(&[
        "simulate",
        model,
        "models/targets/garner_shim_male.csv",
        "--method",
        "static",
        "--format",
        "json",
    ]);
    assert!(out.status.success(), "{}", common::stderr(&out));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Σ|error %| of a run's elevations and depressions.
fn elevation_depression_error(run: &serde_json::Value) -> f64 {
    run["exercises"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| {
            let n = e["name"].as_str().unwrap();
            n.starts_with("elev") || n.starts_with("dep")
        })
        .map(|e| e["error_pct"].as_f64().unwrap().abs())
        .sum()
}

/// Activation cells (active: a > 0.05) agreeing with the thesis's Table 2, and the cells it
/// gives.
fn table_2_agreement(run: &serde_json::Value) -> (usize, usize) {
    let text =
        std::fs::read_to_string(common::root("tests/data/thesis/table2_activations.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let table: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let (mut agree, mut cells) = (0, 0);
    for e in run["exercises"].as_array().unwrap() {
        let column = header.iter().position(|h| *h == e["name"]).unwrap();
        for m in e["muscles"].as_array().unwrap() {
            let row = table.iter().find(|r| r[0] == m["name"]).unwrap();
            if row[column] == "-" {
                continue;
            }
            cells += 1;
            let active = m["activation"].as_f64().unwrap() > 0.05;
            agree += usize::from(active == (row[column] == "1"));
        }
    }
    (agree, cells)
}

/// The fibre, passive-share, contact and role figures of a static run.
fn static_figures(run: &serde_json::Value) -> String {
    let exercises = run["exercises"].as_array().unwrap();
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    let muscles: Vec<&str> = exercises[0]["muscles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    let mean = |i: usize| {
        exercises
            .iter()
            .map(|e| f(&e["muscles"][i]["normalized_fiber_length"]))
            .sum::<f64>()
            / exercises.len() as f64
    };
    let means: Vec<f64> = (0..muscles.len()).map(mean).collect();
    let mut out = format!(
        "Σ|error| {:.1}\nmean l/Lom per muscle {:.2}–{:.2}\n",
        f(&run["total_abs_error_pct"]),
        means.iter().cloned().fold(f64::INFINITY, f64::min),
        means.iter().cloned().fold(0.0, f64::max)
    );
    let mut outside = Vec::new();
    let mut passive = (0.0, String::new());
    let mut contacts = (f64::INFINITY, 0.0f64);
    for e in exercises {
        let name = e["name"].as_str().unwrap();
        let list = e["muscles"].as_array().unwrap();
        let active = |m: &serde_json::Value| f(&m["activation"]) > 0.05;
        let total: f64 = list
            .iter()
            .filter(|m| active(m))
            .map(|m| f(&m["force_n"]))
            .sum();
        for m in list {
            let l = f(&m["normalized_fiber_length"]);
            if active(m) && !(0.5..=1.5).contains(&l) {
                outside.push(format!("{} {name} {l:.2}", m["name"].as_str().unwrap()));
            } else if !active(m) && f(&m["passive_force_n"]) / total > passive.0 {
                passive = (
                    f(&m["passive_force_n"]) / total,
                    format!(
                        "{} at {name}, {:.1} N",
                        m["name"].as_str().unwrap(),
                        f(&m["passive_force_n"])
                    ),
                );
            }
        }
        for c in e["contact_forces"].as_array().unwrap() {
            let n = f(&c["normal_force_n"]);
            contacts = (contacts.0.min(n), contacts.1.max(n));
        }
    }
    out += &format!(
        "active fibres outside 0.5–1.5 Lom: {}: {}\nlargest passive share of an inactive muscle {:.1} % ({})\ncontact forces {:.1}–{:.1} N\n",
        outside.len(),
        outside.join(", "),
        100.0 * passive.0,
        passive.1,
        contacts.0,
        contacts.1
    );
    let (agree, cells) = table_2_agreement(run);
    out +=
        &format!("Table 2 cells agreeing: {agree} of {cells}\nroles (activation per exercise):\n");
    let roles = [
        ("lvs", "elev"),
        ("trapc", "elev"),
        ("trapt", "dep"),
        ("pmn", "dep"),
        ("ltdt", "dep"),
        ("ltdl", "dep"),
        ("ltdi", "dep"),
        ("serants", "pro"),
        ("serantm", "pro"),
        ("seranti", "pro"),
        ("pmn", "pro"),
        ("rmn", "ret"),
        ("rmjt2", "ret"),
        ("rmjt3", "ret"),
        ("trapt1", "ret"),
    ];
    for (muscle, family) in roles {
        let i = muscles.iter().position(|m| *m == muscle).unwrap();
        let cells: Vec<String> = exercises
            .iter()
            .filter(|e| e["name"].as_str().unwrap().starts_with(family))
            .map(|e| format!("{:.2}", f(&e["muscles"][i]["activation"])))
            .collect();
        out += &format!("  {muscle:8} {family:5} {}\n", cells.join(" "));
    }
    out
}

/// The static elevation/depression fit: Σ|error| over its six exercises and over all 12, and
/// the parameters it leaves on a bound (docs/reproduction.md).
#[test]
fn the_static_elevation_depression_fit() {
    let (_, out) = static_fit(
        "static_fit_elevdep",
        &["--exercises", "elev_*,dep_*", "--format", "json"],
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let six = elevation_depression_error(&json);
    let on_bound: Vec<String> = json["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["at_bound"].as_bool().unwrap())
        .map(|p| p["muscle"].as_str().unwrap().to_string())
        .collect();
    let figures = format!(
        "Σ|error| over the six {six:.1}, over 12 {:.1}\nparameters on a bound: {}\n",
        json["total_abs_error_pct"].as_f64().unwrap(),
        on_bound.join(", ")
    );
    common::with_snapshots("", || {
        insta::assert_snapshot!("fit_elevdep_static_figures", figures);
    });
}

/// A family that no posture holds, through the binary: with the levator's optimal fibre halved
/// its passive force at every retraction posture exceeds what the other muscles and a pushing
/// thorax can balance. The error is positioned at the exercise's row of the targets file, names
/// the exercise and the motions the muscles cannot hold, not the geometry of the family's first
/// posture (where an end of ltdt is inside its obstacle, which the message named before), and
/// the exit code is 1.
#[test]
fn a_family_no_posture_holds_is_named_with_its_motions() {
    let text = std::fs::read_to_string(common::root("models/shoulder_girdle.xml")).unwrap();
    let at = text.find(r#"<Muscle name="lvs""#).unwrap();
    let open = at + text[at..].find("<optimal_fiber_length").unwrap();
    let start = open + text[open..].find('>').unwrap() + 1;
    let end = start + text[start..].find('<').unwrap();
    let lom: f64 = text[start..end].parse().unwrap();
    let weak = format!("{}{}{}", &text[..start], 0.5 * lom, &text[end..]);
    let dir = common::test_dir("static_infeasible_family");
    let model = dir.join("model.xml");
    std::fs::write(&model, weak).unwrap();
    let all = std::fs::read_to_string(common::root("models/targets/garner_shim_male.csv")).unwrap();
    let mut lines = all.lines();
    let header = lines.next().unwrap();
    let row = lines.find(|l| l.starts_with("ret_back,")).unwrap();
    let targets = dir.join("ret_back.csv");
    std::fs::write(&targets, format!("{header}\n{row}\n")).unwrap();
    let out = common::tool(&[
        "simulate",
        model.to_str().unwrap(),
        targets.to_str().unwrap(),
        "--method",
        "static",
    ]);
    let err = common::stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("ret_back.csv:2:1: error: exercise 'ret_back': at no posture of the family can the muscles, within their force ranges and with the thorax only pushing, balance the motions sc_protraction, sc_elevation, ac_protraction, ac_lateral_rotation, ac_tilt"),
        "{err}"
    );
}
