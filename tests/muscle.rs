//! Musculotendon units against the thesis's own numbers and against OpenSim's curves.

mod common;

use model_tool::format::document::CurveSet;
use model_tool::muscle::{Curves, Unit};
use std::collections::BTreeMap;

fn data(rel: &str) -> String {
    std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data")
            .join(rel),
    )
    .unwrap()
}

/// A table keyed by its first column, then by header name.
fn table(rel: &str) -> BTreeMap<String, BTreeMap<String, String>> {
    let text = data(rel);
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].to_string(),
                header
                    .iter()
                    .cloned()
                    .zip(f.iter().map(|s| s.to_string()))
                    .collect(),
            )
        })
        .collect()
}

fn num(t: &BTreeMap<String, BTreeMap<String, String>>, row: &str, col: &str) -> f64 {
    t[row][col]
        .parse()
        .unwrap_or_else(|_| panic!("{row} {col}: {}", t[row][col]))
}

const EXERCISES: [&str; 12] = [
    "elev_lo",
    "elev_mid",
    "elev_hi",
    "dep_lo",
    "dep_mid",
    "dep_hi",
    "pro_back",
    "pro_mid",
    "pro_front",
    "ret_back",
    "ret_mid",
    "ret_front",
];
const SETS: [(&str, &str); 3] = [
    ("initial", "initial"),
    ("full", "full"),
    ("elevdep", "elevdep"),
];

const THESIS: Curves = Curves {
    set: CurveSet::Thesis,
    tendon_strain_at_fom: 0.0335,
};

/// The cells where the thesis's forces and fibre lengths disagree with each other
/// (the serratus bundles at pro_front in the optimised sets: their Appendix A forces do not follow
/// from their Appendix C fibre lengths through any one curve).
const INCONSISTENT: [(&str, &str, &str); 4] = [
    ("full", "serants", "pro_front"),
    ("full", "serantm", "pro_front"),
    ("full", "seranti", "pro_front"),
    ("elevdep", "seranti", "pro_front"),
];

#[test]
fn thelen_curves_equal_opensim_to_1e_12() {
    let thelen = Curves {
        set: CurveSet::Thelen2003,
        tendon_strain_at_fom: 0.04,
    };
    for (file, f) in [
        (
            "opensim/thelen2003_active_force_length.csv",
            Curves::active as fn(&Curves, f64) -> (f64, f64),
        ),
        (
            "opensim/thelen2003_passive_force_length.csv",
            Curves::passive,
        ),
        ("opensim/thelen2003_tendon_force_strain.csv", Curves::tendon),
    ] {
        let text = data(file);
        let mut n = 0;
        for line in text.lines().skip(1) {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            let ours = f(&thelen, v[0]).0;
            assert!(
                (ours - v[1]).abs() <= 1e-12,
                "{file} at {}: {ours} vs {}",
                v[0],
                v[1]
            );
            n += 1;
        }
        assert!(n > 100, "{file}: {n} samples");
    }
}

#[test]
fn appendix_a_forces_follow_from_appendix_c_lengths() {
    let lom = table("thesis/table6_lom.csv");
    let fom = table("thesis/table8_fom.csv");
    let activations = table("thesis/table2_activations.csv");
    let (mut sum, mut n, mut worst) = (0.0, 0, (0.0f64, String::new()));
    let mut report = String::from("set      muscle   exercise   active err  passive err  (Fom)\n");
    for (set, col) in SETS {
        let lengths = table(&format!("thesis/appendixC_{set}_lengths.csv"));
        let active = table(&format!("thesis/appendixA_{set}_active.csv"));
        let passive = table(&format!("thesis/appendixA_{set}_passive.csv"));
        for muscle in lom.keys() {
            let (l_om, f_om) = (num(&lom, muscle, col), num(&fom, muscle, col));
            for ex in EXERCISES {
                let l = num(&lengths, muscle, ex) / l_om;
                // The set's own activation (active force printed > 0); Table 2 says the same
                // except at its two '-' cells, which the thesis in fact activated.
                let a = if num(&active, muscle, ex) > 0.0 {
                    1.0
                } else {
                    0.0
                };
                if (a == 1.0) != (activations[muscle][ex] == "1") {
                    report.push_str(&format!(
                        "{set:8} {muscle:8} {ex:10} active in Appendix A, Table 2 says '{}'\n",
                        activations[muscle][ex]
                    ));
                }
                let e_active = (a * THESIS.active(l).0 - num(&active, muscle, ex) / f_om).abs();
                let e_passive = (THESIS.passive(l).0 - num(&passive, muscle, ex) / f_om).abs();
                let known = INCONSISTENT.contains(&(set, muscle.as_str(), ex));
                if e_active > 0.03 || e_passive > 0.03 || known {
                    report.push_str(&format!(
                        "{set:8} {muscle:8} {ex:10} {e_active:10.4} {e_passive:11.4}{}\n",
                        if known {
                            "  thesis-inconsistent (Appendices A and C disagree)"
                        } else {
                            ""
                        }
                    ));
                }
                if known {
                    continue;
                }
                for e in [e_active, e_passive] {
                    sum += e * e;
                    n += 1;
                    if e > worst.0 {
                        worst = (e, format!("{set} {muscle} {ex}"));
                    }
                }
            }
        }
    }
    let rms = (sum / n as f64).sqrt();
    report.push_str(&format!(
        "rms over {n} forces: {rms:.5} Fom; worst {:.4} Fom ({})\n",
        worst.0, worst.1
    ));
    println!("{report}");
    assert!(rms <= 0.005, "rms {rms}");
    common::with_snapshots("", || {
        insta::assert_snapshot!("appendix_a_from_appendix_c", report);
    });
}

#[test]
fn equilibrium_predicts_the_other_sets_fibre_lengths() {
    let lom = table("thesis/table6_lom.csv");
    let lst = table("thesis/table7_lst.csv");
    let fom = table("thesis/table8_fom.csv");
    let mtl_text = data("thesis/mtl_compliant_tendon.csv");
    let mut mtl: BTreeMap<(String, String), f64> = BTreeMap::new();
    for line in mtl_text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        mtl.insert((f[0].to_string(), f[1].to_string()), f[2].parse().unwrap());
    }
    let mut report = String::new();
    for (set, col) in &SETS[1..] {
        let lengths = table(&format!("thesis/appendixC_{set}_lengths.csv"));
        let active = table(&format!("thesis/appendixA_{set}_active.csv"));
        let (mut sum, mut n, mut worst) = (0.0, 0, 0.0f64);
        for muscle in lom.keys() {
            let unit = Unit {
                optimal_fiber_length: num(&lom, muscle, col),
                tendon_slack_length: num(&lst, muscle, col),
                max_isometric_force: num(&fom, muscle, col),
                pennation_angle: 0.0,
                curves: THESIS,
                rigid_tendon: false,
            };
            for ex in EXERCISES {
                if INCONSISTENT.contains(&(set, muscle.as_str(), ex)) {
                    continue;
                }
                // The set's own activation: active force printed > 0.
                let a = if num(&active, muscle, ex) > 0.0 {
                    1.0
                } else {
                    0.0
                };
                let state = unit
                    .equilibrium(mtl[&(muscle.clone(), ex.to_string())], a)
                    .unwrap();
                let err = (state.fiber_length - num(&lengths, muscle, ex)) * 1000.0;
                sum += err * err;
                n += 1;
                worst = worst.max(err.abs());
            }
        }
        let rms = (sum / n as f64).sqrt();
        report.push_str(&format!("{set}: {n} fibre lengths predicted from the initial set's musculotendon lengths, rms {rms:.3} mm, worst {worst:.2} mm\n"));
        assert!(rms <= 1.0, "{set}: rms {rms} mm");
    }
    println!("{report}");
}
