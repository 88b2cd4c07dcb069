//! What a model view draws at one posture, in the ground frame: the bones (by the bodies'
//! `<Outline>`s, else by their joint centres) at the posture and at rest, the thorax ellipsoid,
//! the scapular contact points, the obstacles a path touches and the muscle paths. The SVG views
//! (`model_view.rs`) project it; the report's 3-D viewer (`viewer.rs`) gets it as JSON.

use crate::exercise::statics::StaticResult;
use crate::exercise::{Activation, ExerciseResult};
use crate::fit::static_objective::ACTIVE_SHARE;
use crate::kinematics::Frames;
use crate::model::{Model, Obstacle, ObstacleFrame};
use crate::path::{MusclePaths, Placement};
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

/// A point in the ground frame, m.
pub type Point = [f64; 3];

/// How close to an obstacle's surface (share of its radius) a path point counts as touching it.
const ON_SURFACE: f64 = 1e-6;
/// How far beyond the contact a touched cylinder is drawn, m: enough to show its axis's
/// direction, short enough that the thorax's large cylinders do not cover the view.
const BEYOND_CONTACT: f64 = 0.01;

/// One exercise's drawing.
#[derive(Clone, Debug, Serialize)]
pub struct Scene {
    pub exercise: String,
    /// The scapula's rotations from rest, in words (`scapula_caption`).
    pub caption: String,
    pub bones: Vec<Bone>,
    /// The same bones at rest, drawn beneath in grey so the motion shows.
    pub rest: Vec<Bone>,
    pub ellipsoids: Vec<Ellipsoid>,
    /// The scapulothoracic contact points.
    pub contacts: Vec<Point>,
    /// The obstacles a path touches, each once per touching path.
    pub obstacles: Vec<Outline>,
    pub paths: Vec<PathLine>,
}

/// How a bone is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BoneShape {
    /// A thick segment between two markers (a long bone).
    Segment,
    /// A filled polygon through three or more markers (a flat bone).
    Polygon,
    /// A body without an outline: the polyline parent origin, joint centre, body origin.
    Joints,
}

#[derive(Clone, Debug, Serialize)]
pub struct Bone {
    pub body: String,
    pub shape: BoneShape,
    /// The markers it runs through (none for `Joints`).
    pub markers: Vec<String>,
    pub points: Vec<Point>,
}

/// The ellipsoid (x − c)ᵀ S⁻¹ (x − c) = 1: its orthographic shadow on a view's rows P is the
/// ellipse with matrix P S Pᵀ.
#[derive(Clone, Debug, Serialize)]
pub struct Ellipsoid {
    pub center: Point,
    /// S = R diag(radii²) Rᵀ, row by row, m².
    pub shape: [[f64; 3]; 3],
}

/// A touched obstacle's extent: a cylinder over the length its contact spans and BEYOND_CONTACT
/// either side, or a sphere (also a stub's cap).
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Outline {
    Cylinder {
        muscle: String,
        from: Point,
        to: Point,
        radius: f64,
    },
    Sphere {
        muscle: String,
        center: Point,
        radius: f64,
    },
}

#[derive(Clone, Debug, Serialize)]
pub struct PathLine {
    pub muscle: String,
    pub points: Vec<Point>,
    /// Active (vermillion) or passive (blue).
    pub active: bool,
    /// The static method's activation in [0, 1], which sets the line's width; none under the
    /// thesis method (on or off).
    pub activation: Option<f64>,
}

impl Scene {
    /// The thesis method's exercise `e`, `rest` the default pose.
    pub fn of_exercise(model: &Model, e: &ExerciseResult, rest: &[f64]) -> Scene {
        let active: Vec<(bool, Option<f64>)> = e
            .muscles
            .iter()
            .map(|m| (m.activation == Activation::On, None))
            .collect();
        Scene::at(model, &e.exercise, &e.coordinates, rest, &active)
    }

    /// The static method's exercise `r`: a muscle is active above ACTIVE_SHARE.
    pub fn of_static(model: &Model, r: &StaticResult, rest: &[f64]) -> Scene {
        let active: Vec<(bool, Option<f64>)> = r
            .activations
            .iter()
            .map(|&a| (a > ACTIVE_SHARE, Some(a)))
            .collect();
        Scene::at(model, r.exercise(), r.coordinates(), rest, &active)
    }

    /// `model` at posture `q`, with per muscle (active, activation).
    pub fn at(
        model: &Model,
        exercise: &str,
        q: &[f64],
        rest: &[f64],
        active: &[(bool, Option<f64>)],
    ) -> Scene {
        let mut frames = Frames::new(model);
        frames.update(model, q);
        let mut at_rest = Frames::new(model);
        at_rest.update(model, rest);
        let paths = MusclePaths::new(model);
        let grounded: Vec<Vec<Vector3<f64>>> = (0..model.muscles.len())
            .map(|i| paths.points(model, &frames, i))
            .collect();
        let ellipsoids = model
            .constraints
            .iter()
            .map(|c| {
                let r = Matrix3::from(frames.rotation[c.body]) * c.orientation.matrix();
                let s =
                    r * Matrix3::from_diagonal(&c.radii.component_mul(&c.radii)) * r.transpose();
                Ellipsoid {
                    center: point(&frames.point(c.body, &c.center)),
                    shape: [0, 1, 2].map(|i| [0, 1, 2].map(|j| s[(i, j)])),
                }
            })
            .collect();
        let contacts = model
            .constraints
            .iter()
            .flat_map(|c| c.points.iter())
            .map(|p| point(&frames.point(p.body, &p.location)))
            .collect();
        let obstacles = model
            .muscles
            .iter()
            .zip(&grounded)
            .flat_map(|(m, pts)| match &m.path.obstacle {
                Some((_, o)) => touched(&frames, o, pts, &m.name),
                None => vec![],
            })
            .collect();
        Scene {
            exercise: exercise.to_string(),
            caption: scapula_caption(model, q, rest),
            bones: bones(model, &frames),
            rest: bones(model, &at_rest),
            ellipsoids,
            contacts,
            obstacles,
            paths: model
                .muscles
                .iter()
                .zip(&grounded)
                .zip(active)
                .map(|((m, pts), &(active, activation))| PathLine {
                    muscle: m.name.clone(),
                    points: pts.iter().map(point).collect(),
                    active,
                    activation,
                })
                .collect(),
        }
    }

    /// Every point drawn (the ellipsoids by their centres and the obstacles by their ends).
    pub fn points(&self) -> impl Iterator<Item = &Point> {
        self.bones
            .iter()
            .chain(&self.rest)
            .flat_map(|b| &b.points)
            .chain(self.paths.iter().flat_map(|p| &p.points))
            .chain(&self.contacts)
            .chain(self.ellipsoids.iter().map(|e| &e.center))
            .chain(self.obstacles.iter().flat_map(|o| match o {
                Outline::Cylinder { from, to, .. } => vec![from, to],
                Outline::Sphere { center, .. } => vec![center],
            }))
    }
}

fn point(v: &Vector3<f64>) -> Point {
    [v.x, v.y, v.z]
}

/// The bones at `frames`: each body's outlines, or its joint's polyline when it has none (the
/// ground, without an outline, is the thorax ellipsoid's).
fn bones(model: &Model, frames: &Frames) -> Vec<Bone> {
    let mut out = Vec::new();
    for (b, body) in model.bodies.iter().enumerate() {
        if body.outlines.is_empty() {
            if let Some(j) = body.joint.map(|j| &model.joints[j]) {
                out.push(Bone {
                    body: body.name.clone(),
                    shape: BoneShape::Joints,
                    markers: vec![],
                    points: vec![
                        point(&frames.origin[j.parent]),
                        point(&frames.point(j.parent, &j.location)),
                        point(&frames.origin[b]),
                    ],
                });
            }
            continue;
        }
        for outline in &body.outlines {
            let markers = outline.iter().map(|&k| &model.markers[k]);
            out.push(Bone {
                body: body.name.clone(),
                shape: if outline.len() == 2 {
                    BoneShape::Segment
                } else {
                    BoneShape::Polygon
                },
                markers: markers.clone().map(|mk| mk.name.clone()).collect(),
                points: markers
                    .map(|mk| point(&frames.point(mk.body, &mk.location)))
                    .collect(),
            });
        }
    }
    out
}

/// The outlines of obstacle `o` that path `pts` (ground) touches: path points on the surface.
fn touched(frames: &Frames, o: &Obstacle, pts: &[Vector3<f64>], muscle: &str) -> Vec<Outline> {
    let on = |d: f64, r: f64| (d - r).abs() <= ON_SURFACE * r;
    let mut out = Vec::new();
    let mut cylinder = |frame: &ObstacleFrame, r: f64, cap: bool| {
        let placement = Placement::new(frames, frame);
        let local: Vec<Vector3<f64>> = pts.iter().map(|p| placement.to_local(p)).collect();
        let along: Vec<f64> = local
            .iter()
            .filter(|x| on(x.x.hypot(x.y), r) && !(cap && x.z > 0.0))
            .map(|x| x.z)
            .collect();
        if let (Some(lo), Some(hi)) = (
            along.iter().copied().reduce(f64::min),
            along.iter().copied().reduce(f64::max),
        ) {
            out.push(Outline::Cylinder {
                muscle: muscle.to_string(),
                from: point(&placement.to_ground(&Vector3::new(0.0, 0.0, lo - BEYOND_CONTACT))),
                to: point(&placement.to_ground(&Vector3::new(0.0, 0.0, hi + BEYOND_CONTACT))),
                radius: r,
            });
        }
        if cap && local.iter().any(|x| x.z >= 0.0 && on(x.norm(), r)) {
            out.push(Outline::Sphere {
                muscle: muscle.to_string(),
                center: point(&placement.to_ground(&Vector3::zeros())),
                radius: r,
            });
        }
    };
    match o {
        Obstacle::Cylinder(c) => cylinder(&c.frame, c.radius, false),
        Obstacle::DoubleCylinder { u, v } => {
            cylinder(&u.frame, u.radius, false);
            cylinder(&v.frame, v.radius, false);
        }
        Obstacle::Stub { frame, radius, .. } => cylinder(frame, *radius, true),
        Obstacle::Sphere { frame, radius } => {
            let centre = Placement::new(frames, frame).to_ground(&Vector3::zeros());
            if pts.iter().any(|p| on((p - centre).norm(), *radius)) {
                out.push(Outline::Sphere {
                    muscle: muscle.to_string(),
                    center: point(&centre),
                    radius: *radius,
                });
            }
        }
    }
    out
}

/// The scapula's rotations at a posture relative to rest, for a view's caption: each coordinate
/// of the joint that carries the scapulothoracic contact points (rad).
pub fn scapula_caption(model: &Model, q: &[f64], rest: &[f64]) -> String {
    let moved: Vec<String> = model
        .contact_joint_coordinates()
        .into_iter()
        .map(|c| format!("{} {:+.2}", model.coordinates[c].name, q[c] - rest[c]))
        .collect();
    if moved.is_empty() {
        "no scapulothoracic contact in this model".into()
    } else {
        format!("scapula from rest (rad): {}", moved.join(", "))
    }
}
