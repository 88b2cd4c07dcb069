//! Places the default model's chest-wall cylinders (docs/model.md "Obstacles").
//!
//! The postures of the 12 exercises depend on the paths (through the muscle forces), and the
//! paths on the cylinders, so this iterates: simulate, add the postures found to the pose set
//! (with the default pose), and re-place the cylinder of every bundle whose path dips more than
//! 0.5 mm below the thorax ellipsoid (beyond its attachments) at some pose of the set. A
//! cylinder is placed by grid search over vertical thorax cylinders (centre x, z; radius;
//! sense), near the present one first, over the whole chest if that fails: among those keeping
//! both attachments at least 1 mm outside at every pose and the dip within 0.5 mm, the one with
//! the shortest paths. It stops when the latest postures add nothing, and prints the cylinders
//! in the form of `BUNDLES` in `src/import/shoulder.rs`, where they go by hand (the recipe stays
//! readable data).
//!
//! `cargo run --release --example tune_chest_cylinders` (`TUNE_DEBUG=1` also reports, per
//! search, how many candidates clear and how many of those are continuous).

use model_tool::diagnostic::{Diagnostics, SourceFile};
use model_tool::format::targets::read_targets;
use model_tool::kinematics::{Chains, ConstraintSolver, Frames};
use model_tool::model::{CylinderObstacle, Model, Muscle, Obstacle, ObstacleFrame, body_fixed_xyz};
use model_tool::path::clearance::dip;
use model_tool::path::{Placement, evaluate};
use model_tool::simulation::Simulation;
use nalgebra::Vector3;

const CLEAR: f64 = 0.0005;
const END_MARGIN: f64 = 0.001;
const ROUNDS: usize = 8;

/// The worst excess of muscle `m` over the pose set, where, and its total length; stops early
/// once the excess passes `stop`.
fn worst(
    model: &Model,
    chains: &Chains,
    poses: &[(String, Frames)],
    m: &Muscle,
    stop: f64,
) -> (f64, String, f64) {
    let (mut w, mut at, mut total) = (0.0, String::new(), 0.0);
    let mut pts = Vec::new();
    for (name, f) in poses {
        pts.clear();
        let (l, _) = evaluate(f, chains, m, None, Some(&mut pts));
        total += l;
        let x = dip(&model.constraints[0], f, &pts).excess();
        if x > w {
            (w, at) = (x, name.clone());
            if w > stop {
                break;
            }
        }
    }
    (w, at, total)
}

fn range(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let n = ((hi - lo) / step).round() as usize;
    (0..=n).map(|k| lo + step * k as f64).collect()
}

/// The chest cylinder of a muscle (the first of a double cylinder), if it has one.
fn chest_of(m: &Muscle, thorax: usize) -> Option<&CylinderObstacle> {
    match &m.path.obstacle {
        Some((_, Obstacle::DoubleCylinder { u, .. })) => Some(u),
        Some((_, Obstacle::Cylinder(c))) if c.frame.body == thorax => Some(c),
        _ => None,
    }
}

/// Muscle `base` with chest cylinder `c` (before its humeral cylinder, if it has one).
fn with(base: &Muscle, thorax: usize, c: CylinderObstacle) -> Muscle {
    let humeral = match &base.path.obstacle {
        Some((_, Obstacle::DoubleCylinder { v, .. })) => Some(v.clone()),
        Some((_, Obstacle::Cylinder(h))) if h.frame.body != thorax => Some(h.clone()),
        _ => None,
    };
    let mut m = base.clone();
    m.path.obstacle = Some((
        0,
        match humeral {
            Some(v) => Obstacle::DoubleCylinder { u: c, v },
            None => Obstacle::Cylinder(c),
        },
    ));
    m
}

/// Whether the path's length moves continuously over sweeps of ±0.4 rad of every coordinate
/// from the default pose (as `tests/default_model.rs` sweeps).
fn continuous(model: &Model, chains: &Chains, m: &Muscle) -> bool {
    const H: f64 = 2e-3;
    let solver = ConstraintSolver::new(model).unwrap();
    let mut f = Frames::new(model);
    for j in 0..model.coordinates.len() {
        let mut q = solver.default_pose.clone();
        q[j] -= 0.4;
        let mut prev: Option<(f64, bool)> = None;
        for _ in 0..=400 {
            f.update(model, &q);
            let (l, flags) = evaluate(&f, chains, m, None, None);
            if let Some((p, inside)) = prev {
                // A path moves at most its distance from the joint axis per radian (≤ 0.5 m).
                if !inside && !flags.inside_obstacle && (l - p).abs() > 0.5 * H {
                    return false;
                }
            }
            prev = Some((l, flags.inside_obstacle));
            q[j] += H;
        }
    }
    true
}

/// The best score and path so far: (worst excess beyond CLEAR, total length), compared
/// lexicographically.
type Best = Option<((f64, f64), Muscle)>;

/// Scores `candidates` (paths whose attachments clear the obstacle) and keeps in `best` the
/// best-scoring one whose length is continuous, if it beats what `best` holds.
fn pick(
    model: &Model,
    chains: &Chains,
    poses: &[(String, Frames)],
    candidates: Vec<Muscle>,
    best: &mut Best,
) {
    let mut found: Vec<((f64, f64), Muscle)> = candidates
        .into_iter()
        .map(|m| {
            let (w, _, total) = worst(model, chains, poses, &m, 0.02);
            (((w - CLEAR).max(0.0), total), m)
        })
        .collect();
    found.sort_by(|a, b| a.0.partial_cmp(&b.0).expect("finite scores"));
    if std::env::var_os("TUNE_DEBUG").is_some() {
        let clear: Vec<_> = found.iter().filter(|f| f.0.0 == 0.0).collect();
        let smooth = clear
            .iter()
            .filter(|f| continuous(model, chains, &f.1))
            .count();
        eprintln!(
            "{} candidates, {} clear, {} of those continuous",
            found.len(),
            clear.len(),
            smooth
        );
    }
    for (score, m) in found {
        if best.as_ref().is_some_and(|b| b.0 <= score) {
            break;
        }
        if continuous(model, chains, &m) {
            *best = Some((score, m));
            break;
        }
    }
}

fn place(
    model: &Model,
    chains: &Chains,
    poses: &[(String, Frames)],
    base: &Muscle,
) -> Option<Muscle> {
    let thorax = model.ground;
    let upright = body_fixed_xyz([-std::f64::consts::FRAC_PI_2, 0.0, 0.0]);
    let ends = [&base.path.points[0], base.path.points.last().unwrap()];
    let y = {
        let f = &poses[0].1;
        let [a, b] = ends.map(|a| f.point(a.body, &a.location));
        (0.5 * (a.y + b.y) * 1e3).round() / 1e3
    };
    let cylinder = |x: f64, z: f64, r: f64, sense: f64| CylinderObstacle {
        frame: ObstacleFrame {
            body: thorax,
            location: Vector3::new(x, y, z),
            orientation: upright,
        },
        radius: r,
        length: Some(0.3),
        sense,
    };
    let ends_clear = |c: &CylinderObstacle| {
        poses.iter().all(|(_, f)| {
            let o = Placement::new(f, &c.frame);
            ends.iter().all(|a| {
                o.to_local(&f.point(a.body, &a.location)).xy().norm() > c.radius + END_MARGIN
            })
        })
    };
    let mut best: Best = None;
    let search = |best: &mut Best, xs: Vec<f64>, zs: Vec<f64>, rs: Vec<f64>| {
        let mut candidates = Vec::new();
        for &x in &xs {
            for &z in &zs {
                for &r in &rs {
                    for sense in [1.0, -1.0] {
                        let c = cylinder(x, z, r, sense);
                        if ends_clear(&c) {
                            candidates.push(with(base, thorax, c));
                        }
                    }
                }
            }
        }
        pick(model, chains, poses, candidates, best);
    };
    if std::env::var_os("TUNE_DEBUG").is_some() {
        // For comparison: the path without a chest obstacle (the humeral cylinder kept).
        let mut bare = base.clone();
        bare.path.obstacle = match &base.path.obstacle {
            Some((k, Obstacle::DoubleCylinder { v, .. })) => {
                Some((*k, Obstacle::Cylinder(v.clone())))
            }
            Some((_, Obstacle::Cylinder(c))) if c.frame.body == thorax => None,
            other => other.clone(),
        };
        let (w, _, _) = worst(model, chains, poses, &bare, f64::INFINITY);
        eprintln!(
            "{} without a chest cylinder: {:.1} mm, continuous {}",
            base.name,
            w * 1e3,
            continuous(model, chains, &bare)
        );
    }
    let rounded = |v: f64| (v * 1e3).round() / 1e3;
    if let Some(c) = chest_of(base, thorax) {
        let (x, z, r) = (
            rounded(c.frame.location.x),
            rounded(c.frame.location.z),
            rounded(c.radius),
        );
        search(
            &mut best,
            range(x - 0.02, x + 0.02, 0.002),
            range(z - 0.02, z + 0.02, 0.002),
            range((r - 0.02).max(0.004), r + 0.02, 0.002),
        );
    }
    if best.as_ref().is_none_or(|b| b.0.0 > 0.0) {
        search(
            &mut best,
            range(-0.2, 0.2, 0.01),
            range(-0.1, 0.25, 0.01),
            range(0.02, 0.2, 0.01),
        );
        if let Some(c) = best
            .as_ref()
            .and_then(|(_, m)| chest_of(m, thorax))
            .cloned()
        {
            let (x, z, r) = (c.frame.location.x, c.frame.location.z, c.radius);
            search(
                &mut best,
                range(x - 0.01, x + 0.01, 0.002),
                range(z - 0.01, z + 0.01, 0.002),
                range((r - 0.01).max(0.004), r + 0.01, 0.002),
            );
        }
    }
    let has_humeral = matches!(
        &base.path.obstacle,
        Some((_, Obstacle::DoubleCylinder { .. }))
    ) || matches!(&base.path.obstacle, Some((_, Obstacle::Cylinder(h))) if h.frame.body != thorax);
    if best.as_ref().is_none_or(|b| b.0.0 > 0.0) && !has_humeral {
        // Every cylinder's path jumps in some sweep (the arc reaching half a turn): a sphere,
        // whose path goes the short way round and so has no such jump.
        if let Some(m) = place_sphere(model, chains, poses, base, y) {
            return Some(m);
        }
    }
    best.map(|(_, m)| m)
}

fn with_sphere(base: &Muscle, thorax: usize, centre: Vector3<f64>, radius: f64) -> Muscle {
    let mut m = base.clone();
    m.path.obstacle = Some((
        0,
        Obstacle::Sphere {
            frame: ObstacleFrame {
                body: thorax,
                location: centre,
                orientation: body_fixed_xyz([0.0; 3]),
            },
            radius,
        },
    ));
    m
}

fn place_sphere(
    model: &Model,
    chains: &Chains,
    poses: &[(String, Frames)],
    base: &Muscle,
    y: f64,
) -> Option<Muscle> {
    let thorax = model.ground;
    let ends = [&base.path.points[0], base.path.points.last().unwrap()];
    let ends_clear = |c: &Vector3<f64>, r: f64| {
        poses.iter().all(|(_, f)| {
            ends.iter()
                .all(|a| (f.point(a.body, &a.location) - c).norm() > r + END_MARGIN)
        })
    };
    let mut best: Best = None;
    let search = |best: &mut Best, xs: Vec<f64>, ys: Vec<f64>, zs: Vec<f64>, rs: Vec<f64>| {
        let mut candidates = Vec::new();
        for &x in &xs {
            for &yy in &ys {
                for &z in &zs {
                    for &r in &rs {
                        let c = Vector3::new(x, yy, z);
                        if ends_clear(&c, r) {
                            candidates.push(with_sphere(base, thorax, c, r));
                        }
                    }
                }
            }
        }
        pick(model, chains, poses, candidates, best);
    };
    search(
        &mut best,
        range(-0.1, 0.2, 0.01),
        range(y - 0.06, y + 0.06, 0.01),
        range(-0.05, 0.2, 0.01),
        range(0.02, 0.2, 0.01),
    );
    let sphere = |m: &Muscle| match &m.path.obstacle {
        Some((_, Obstacle::Sphere { frame, radius })) => Some((frame.location, *radius)),
        _ => None,
    };
    if let Some((c, r)) = best.as_ref().and_then(|(_, m)| sphere(m)) {
        search(
            &mut best,
            range(c.x - 0.01, c.x + 0.01, 0.002),
            range(c.y - 0.01, c.y + 0.01, 0.002),
            range(c.z - 0.01, c.z + 0.01, 0.002),
            range((r - 0.01).max(0.004), r + 0.01, 0.002),
        );
    }
    best.map(|(_, m)| m)
}

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("models/shoulder_girdle.xml")).unwrap();
    let loaded = model_tool::load_model_text("models/shoulder_girdle.xml", text);
    let mut model = loaded.model.expect("the default model compiles");
    let tpath = "models/targets/garner_shim_male.csv";
    let ttext = std::fs::read_to_string(root.join(tpath)).unwrap();
    let protocols: Vec<&str> = model.protocols.iter().map(|p| p.name.as_str()).collect();
    let targets = read_targets(
        &SourceFile::new(tpath, ttext),
        &protocols,
        &mut Diagnostics::default(),
    )
    .unwrap();
    let chains = Chains::new(&model);
    let frames_at = |model: &Model, q: &[f64]| {
        let mut f = Frames::new(model);
        f.update(model, q);
        f
    };
    let solver = ConstraintSolver::new(&model).unwrap();
    let mut poses = vec![(
        "default".to_string(),
        frames_at(&model, &solver.default_pose),
    )];
    let mut changed = vec![false; model.muscles.len()];
    for round in 1..=ROUNDS {
        let sim = Simulation::run(&model, &targets, false).unwrap();
        let latest: Vec<(String, Frames)> = sim
            .exercises
            .iter()
            .map(|e| {
                (
                    format!("{} (round {round})", e.exercise),
                    frames_at(&model, &e.coordinates),
                )
            })
            .collect();
        let mut latest_set = vec![(poses[0].0.clone(), frames_at(&model, &solver.default_pose))];
        latest_set.extend(latest.iter().map(|(n, f)| (n.clone(), f.clone())));
        println!("round {round}: worst excess at the default pose and the latest postures:");
        let mut all_clear = true;
        for m in &model.muscles {
            let (w, at, _) = worst(&model, &chains, &latest_set, m, f64::INFINITY);
            let smooth = continuous(&model, &chains, m);
            all_clear &= w <= CLEAR && smooth;
            let contacts = latest_set
                .iter()
                .filter(|(_, f)| evaluate(f, &chains, m, None, None).1.in_contact)
                .count();
            let mut pts = Vec::new();
            evaluate(&latest_set[0].1, &chains, m, None, Some(&mut pts));
            let d = dip(&model.constraints[0], &latest_set[0].1, &pts);
            println!(
                "  {:8} {:5.1} mm  {}{}  [default pose: deepest {:.1}, ends {:.1} mm; in contact at {} of the poses]",
                m.name,
                w * 1e3,
                at,
                if smooth {
                    ""
                } else {
                    "  (length jumps in a sweep)"
                },
                d.deepest * 1e3,
                d.ends * 1e3,
                contacts
            );
        }
        if all_clear {
            break;
        }
        poses.extend(latest);
        for (i, changed) in changed.iter_mut().enumerate() {
            let (w, _, _) = worst(&model, &chains, &poses, &model.muscles[i], f64::INFINITY);
            if w <= CLEAR && continuous(&model, &chains, &model.muscles[i]) {
                continue;
            }
            match place(&model, &chains, &poses, &model.muscles[i]) {
                Some(m) => {
                    model.muscles[i] = m;
                    *changed = true;
                }
                None => println!(
                    "  {}: no cylinder keeps the attachments clear",
                    model.muscles[i].name
                ),
            }
        }
    }
    println!("chest cylinders placed:");
    for (m, _) in model.muscles.iter().zip(&changed).filter(|(_, c)| **c) {
        if let Some((_, Obstacle::Sphere { frame, radius })) = &m.path.obstacle {
            let l = frame.location;
            println!(
                "  {}: sphere([{:.3}, {:.3}, {:.3}], {:.3})",
                m.name, l.x, l.y, l.z, radius
            );
            continue;
        }
        let c = chest_of(m, model.ground).expect("placed");
        let l = c.frame.location;
        let sense = if c.sense > 0.0 { "Right" } else { "Left" };
        println!(
            "  {}: chest([{:.3}, {:.3}, {:.3}], {:.3}, WrapSense::{sense})",
            m.name, l.x, l.y, l.z, c.radius
        );
    }
}
