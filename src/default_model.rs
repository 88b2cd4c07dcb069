//! The recipe of the default model, `models/shoulder_girdle.xml`: DAS3's shoulder girdle
//! (imported from `models/sources/das4_v4.osim`) with the thesis's 19 muscle bundles and
//! parameters, the scapulothoracic contact, the forearm and hand lumped at the elbow, and the
//! four exercise protocols. `docs/model.md` gives the provenance of every number; running
//! `cargo run --example shoulder_girdle` regenerates the file byte for byte (tested).

// DAS3 numbers such as 0.5236 or 0.4342 are data, not approximations of π/6 or log10(e).
#![allow(clippy::approx_constant)]

use crate::diagnostic::Diagnostics;
use crate::format::document::*;
use crate::format::spanned::{At, Spanned};
use crate::import::osim::{ImportOptions, import_osim};
use crate::model::DEFAULT_MAX_STRESS;
use crate::path::cylinder::sense_toward;

fn s<T>(v: T) -> Spanned<T> {
    Spanned::bare(v)
}

/// DAS3 bodies kept, with their names in the model.
const BODIES: [(&str, &str); 4] = [
    ("thorax", "thorax"),
    ("clavicle_r", "clavicle"),
    ("scapula_r", "scapula"),
    ("humerus_r", "humerus"),
];

/// DAS3 joints (after collapsing its one-rotation chains) and their names in the model.
const JOINTS: [(&str, &str); 3] = [
    ("sc", "sternoclavicular"),
    ("ac", "acromioclavicular"),
    ("gh", "glenohumeral"),
];

/// A coordinate: DAS3 name, model name, the DAS3 rest posture (Chadwick et al. 2014, docs/model.md),
/// and the range used (DAS3's, widened where the exercises need it: docs/model.md).
struct CoordinateRecipe {
    das3: &'static str,
    name: &'static str,
    rest: f64,
    min: f64,
    max: f64,
}

const COORDINATES: [CoordinateRecipe; 9] = [
    CoordinateRecipe {
        das3: "SC_y",
        name: "sc_protraction",
        rest: -0.3708,
        min: -1.1345,
        max: 0.0,
    },
    CoordinateRecipe {
        das3: "SC_z",
        name: "sc_elevation",
        rest: 0.1318,
        min: 0.0,
        max: 0.5236,
    },
    CoordinateRecipe {
        das3: "SC_x",
        name: "sc_axial_rotation",
        rest: 0.2227,
        min: 0.0,
        max: 1.4486,
    },
    CoordinateRecipe {
        das3: "AC_y",
        name: "ac_protraction",
        rest: 0.6206,
        min: 0.276,
        max: 1.5043,
    },
    CoordinateRecipe {
        das3: "AC_z",
        name: "ac_lateral_rotation",
        rest: -0.4353,
        min: -0.6819,
        max: 0.6491,
    },
    CoordinateRecipe {
        das3: "AC_x",
        name: "ac_tilt",
        rest: -0.3132,
        min: -0.5967,
        max: 0.6142,
    },
    CoordinateRecipe {
        das3: "GH_y",
        name: "gh_plane_of_elevation",
        rest: 0.4342,
        min: -2.9671,
        max: 3.0543,
    },
    CoordinateRecipe {
        das3: "GH_z",
        name: "gh_elevation",
        rest: 0.4983,
        min: -0.5236,
        max: 2.0,
    },
    CoordinateRecipe {
        das3: "GH_yy",
        name: "gh_axial_rotation",
        rest: 0.2730,
        min: -1.5184,
        max: 1.5359,
    },
];

/// The coordinates solved from the scapulothoracic contact (docs/model.md: the best-conditioned
/// pair of AC coordinates).
pub const DEPENDENT: [&str; 2] = ["ac_lateral_rotation", "ac_tilt"];

/// DAS3 markers kept (DAS3 name, model name).
const MARKERS: [(&str, &str); 10] = [
    ("IJ", "IJ"),
    ("SC", "SC"),
    ("AC", "AC"),
    ("AA", "AA"),
    ("TS", "TS"),
    ("AI", "AI"),
    ("GH", "GH"),
    ("EL", "EL"),
    ("EM", "EM"),
    ("mid_elbow", "elbow"),
];

/// How the report draws the bones (body, markers): the clavicle from the sternoclavicular to the
/// acromioclavicular joint, the scapula's outline through its bony landmarks (acromioclavicular
/// joint, acromial angle, trigonum spinae, inferior angle), the humerus from the joint centre to
/// the elbow and its epicondyle axis.
const OUTLINES: [(&str, &[&str]); 4] = [
    ("clavicle", &["SC", "AC"]),
    ("scapula", &["AC", "AA", "TS", "AI"]),
    ("humerus", &["GH", "elbow"]),
    ("humerus", &["EL", "EM"]),
];

/// A bundle: its name, the DAS3 elements whose attachment points are averaged, the thesis's
/// initial Lom, Lst (Tables 6, 7) and Fom (Table 8), m and N, and its obstacle set.
struct Bundle {
    name: &'static str,
    elements: &'static [&'static str],
    lom: f64,
    lst: f64,
    fom: f64,
    wrap: Wrap,
}

/// A vertical cylinder on the thorax that keeps a bundle from cutting through the thorax
/// ellipsoid at the default pose and the 12 simulated postures, placed by
/// `examples/tune_chest_cylinders.rs` (docs/model.md): the one giving the shortest paths among
/// those whose paths dip at most 0.5 mm deeper than their attachments, with both attachments
/// at least 1 mm outside it at every one of those poses.
struct ThoraxCylinder {
    center: [f64; 3],
    radius: f64,
    sense: WrapSense,
}

/// The obstacle set of a bundle.
enum Wrap {
    None,
    /// Over the chest wall cylinder.
    Thorax(ThoraxCylinder),
    /// Over a sphere on the thorax (centre, radius, m): where every vertical cylinder clearing
    /// the thorax would hold the path past half a turn in some posture (a jump in length).
    ThoraxSphere([f64; 3], f64),
    /// Over the chest wall cylinder, then DAS3's humeral cylinder `ter_lat_pec`.
    ThoraxThenHumerus(ThoraxCylinder),
}

const fn chest(center: [f64; 3], radius: f64, sense: WrapSense) -> ThoraxCylinder {
    ThoraxCylinder {
        center,
        radius,
        sense,
    }
}

const BUNDLES: [Bundle; 19] = [
    Bundle {
        name: "subclav",
        elements: &[],
        lom: 0.0202,
        lst: 0.0507,
        fom: 144.0,
        wrap: Wrap::Thorax(chest([0.042, -0.028, 0.032], 0.028, WrapSense::Left)),
    },
    Bundle {
        name: "serants",
        elements: &["serr_ant_9", "serr_ant10", "serr_ant11", "serr_ant12"],
        lom: 0.1135,
        lst: 0.0027,
        fom: 268.1,
        wrap: Wrap::ThoraxSphere([0.078, -0.014, 0.066], 0.028),
    },
    Bundle {
        name: "serantm",
        elements: &["serr_ant_7", "serr_ant_8"],
        lom: 0.1791,
        lst: 0.0075,
        fom: 132.1,
        wrap: Wrap::Thorax(chest([0.100, -0.004, 0.062], 0.016, WrapSense::Right)),
    },
    Bundle {
        name: "seranti",
        elements: &[
            "serr_ant_1",
            "serr_ant_2",
            "serr_ant_3",
            "serr_ant_4",
            "serr_ant_5",
            "serr_ant_6",
        ],
        lom: 0.2315,
        lst: 0.0001,
        fom: 277.5,
        wrap: Wrap::Thorax(chest([0.090, -0.101, 0.058], 0.056, WrapSense::Right)),
    },
    Bundle {
        name: "trapc",
        elements: &["trap_clav_1", "trap_clav_2"],
        lom: 0.1862,
        lst: 0.0048,
        fom: 206.0,
        wrap: Wrap::None,
    },
    Bundle {
        name: "trapc7",
        elements: &["trap_scap_1", "trap_scap_2"],
        lom: 0.2144,
        lst: 0.0060,
        fom: 119.3,
        wrap: Wrap::None,
    },
    Bundle {
        name: "trapt1",
        elements: &["trap_scap_3", "trap_scap_4", "trap_scap_5"],
        lom: 0.1937,
        lst: 0.0032,
        fom: 114.0,
        wrap: Wrap::None,
    },
    Bundle {
        name: "trapt",
        elements: &[
            "trap_scap_6",
            "trap_scap_7",
            "trap_scap_8",
            "trap_scap_9",
            "trap_scap10",
            "trap_scap11",
        ],
        lom: 0.1591,
        lst: 0.0042,
        fom: 409.2,
        wrap: Wrap::Thorax(chest([0.024, -0.029, 0.110], 0.036, WrapSense::Right)),
    },
    Bundle {
        name: "lvs",
        elements: &["lev_scap_1", "lev_scap_2"],
        lom: 0.1902,
        lst: 0.0090,
        fom: 124.8,
        wrap: Wrap::None,
    },
    Bundle {
        name: "rmn",
        elements: &["rhomboid_1"],
        lom: 0.1755,
        lst: 0.0044,
        fom: 221.5,
        wrap: Wrap::Thorax(chest([0.104, 0.044, 0.096], 0.014, WrapSense::Right)),
    },
    Bundle {
        name: "rmjt2",
        elements: &["rhomboid_2", "rhomboid_3"],
        lom: 0.1747,
        lst: 0.0067,
        fom: 136.5,
        wrap: Wrap::Thorax(chest([0.060, -0.001, 0.034], 0.092, WrapSense::Right)),
    },
    Bundle {
        name: "rmjt3",
        elements: &["rhomboid_4", "rhomboid_5"],
        lom: 0.1833,
        lst: 0.0024,
        fom: 81.9,
        wrap: Wrap::Thorax(chest([0.056, -0.034, 0.040], 0.094, WrapSense::Right)),
    },
    Bundle {
        name: "pmn",
        elements: &["pect_min_1", "pect_min_2", "pect_min_3", "pect_min_4"],
        lom: 0.1503,
        lst: 0.0001,
        fom: 160.6,
        wrap: Wrap::Thorax(chest([0.064, -0.049, 0.024], 0.040, WrapSense::Left)),
    },
    Bundle {
        name: "pmjc",
        elements: &["pect_maj_c_1", "pect_maj_c_2"],
        lom: 0.2265,
        lst: 0.0045,
        fom: 342.5,
        wrap: Wrap::ThoraxThenHumerus(chest([0.108, -0.043, 0.030], 0.010, WrapSense::Left)),
    },
    Bundle {
        name: "pmjs",
        elements: &["pect_maj_t_4", "pect_maj_t_5", "pect_maj_t_6"],
        lom: 0.1658,
        lst: 0.0903,
        fom: 484.4,
        wrap: Wrap::ThoraxThenHumerus(chest([0.028, -0.070, 0.096], 0.116, WrapSense::Left)),
    },
    Bundle {
        name: "pmjr",
        elements: &["pect_maj_t_1", "pect_maj_t_2", "pect_maj_t_3"],
        lom: 0.1776,
        lst: 0.0958,
        fom: 367.8,
        wrap: Wrap::ThoraxThenHumerus(chest([0.084, -0.116, -0.002], 0.016, WrapSense::Left)),
    },
    Bundle {
        name: "ltdt",
        elements: &["lat_dorsi_1", "lat_dorsi_2"],
        lom: 0.3487,
        lst: 0.1475,
        fom: 173.4,
        wrap: Wrap::ThoraxThenHumerus(chest([0.050, -0.115, 0.058], 0.088, WrapSense::Right)),
    },
    Bundle {
        name: "ltdl",
        elements: &["lat_dorsi_3", "lat_dorsi_4"],
        lom: 0.3478,
        lst: 0.1992,
        fom: 173.9,
        wrap: Wrap::ThoraxThenHumerus(chest([0.066, -0.174, 0.070], 0.074, WrapSense::Right)),
    },
    Bundle {
        name: "ltdi",
        elements: &["lat_dorsi_5", "lat_dorsi_6"],
        lom: 0.4817,
        lst: 0.1089,
        fom: 125.5,
        wrap: Wrap::ThoraxThenHumerus(chest([0.122, -0.185, 0.072], 0.034, WrapSense::Right)),
    },
];

/// Subclavius, authored from anatomy (DAS3 has none): from the first costal cartilage, just
/// below and lateral of the sternoclavicular joint, to the inferior surface of the clavicle's
/// middle third (x = 0.08 m along the clavicle), giving about the thesis's 0.064 m length.
const SUBCLAVIUS_ORIGIN: [f64; 3] = [0.0295, -0.0424, -0.002];
const SUBCLAVIUS_INSERTION: [f64; 3] = [0.08, -0.01, 0.0];

/// Scapular contact points (TS, AI) in the scapula frame: DAS3 release-2 model data, quoted from
/// Chadwick et al. (docs/model.md).
const CONTACT_POINTS: [(&str, [f64; 3]); 2] = [
    ("TS", [-0.1274, -0.0228, -0.0346]),
    ("AI", [-0.1257, -0.1223, -0.0275]),
];

/// Forearm and hand, lumped at the elbow: DAS3 ulna 0.5464 + radius 0.5464 + hand 0.525 kg.
const FOREARM_AND_HAND_KG: f64 = 0.5464 + 0.5464 + 0.525;

/// Bounds given to every bundle for `fit`: Lom within ×0.25…×4 of its initial value, Lst within
/// 0.0001…0.25 m (docs/model.md).
const LOM_BOUND_FACTORS: (f64, f64) = (0.25, 4.0);
const LST_BOUNDS: (f64, f64) = (0.0001, 0.25);

#[derive(Debug, thiserror::Error)]
pub enum RecipeError {
    #[error("the DAS3 file does not import: {0}")]
    Import(String),
    #[error("the DAS3 file lacks {0}")]
    Missing(String),
}

fn round(x: f64, digits: i32) -> f64 {
    let f = 10f64.powi(digits);
    (x * f).round() / f
}

/// The default model's text, from DAS3's `.osim` text.
pub fn shoulder_girdle(das3: &str) -> Result<String, RecipeError> {
    let imported = import_osim(
        das3,
        &ImportOptions {
            ground: Some("thorax".into()),
        },
    )
    .map_err(|d| {
        RecipeError::Import(
            d.items
                .iter()
                .map(|d| d.message.clone())
                .collect::<Vec<_>>()
                .join("; "),
        )
    })?;
    let src = imported.document;
    let missing = |what: String| RecipeError::Missing(what);
    let renamed = |das3: &str| {
        BODIES
            .iter()
            .find(|(d, _)| *d == das3)
            .map(|(_, n)| n.to_string())
    };

    // Bodies, with the markers kept.
    let mut bodies = Vec::new();
    for (das3_name, name) in BODIES {
        let b = src
            .bodies
            .iter()
            .find(|b| *b.name == das3_name)
            .ok_or_else(|| missing(format!("body {das3_name}")))?;
        let mut body = Body {
            name: s(name.to_string()),
            markers: vec![],
            point_masses: vec![],
            outlines: OUTLINES
                .iter()
                .filter(|(body, _)| *body == name)
                .map(|(_, markers)| Outline {
                    markers: s(markers.iter().map(|m| m.to_string()).collect()),
                    at: At::default(),
                })
                .collect(),
            at: At::default(),
            ..b.clone()
        };
        body.at = At::default();
        for (d, n) in MARKERS {
            if let Some(m) = b.markers.iter().find(|m| *m.name == d) {
                body.markers.push(Marker {
                    name: s(n.to_string()),
                    location: s(m.location.value),
                    at: At::default(),
                });
            }
        }
        if name == "humerus" {
            let elbow = body
                .markers
                .iter()
                .find(|m| *m.name == "elbow")
                .ok_or_else(|| missing("marker mid_elbow".into()))?
                .location
                .value;
            body.point_masses.push(PointMass {
                name: s("forearm_and_hand".into()),
                location: s(elbow),
                mass: s(round(FOREARM_AND_HAND_KG, 4)),
                at: At::default(),
            });
        }
        strip(&mut body);
        bodies.push(body);
    }
    // Joints and coordinates.
    let coordinate_name = |das3: &str| {
        COORDINATES
            .iter()
            .find(|c| c.das3 == das3)
            .map(|c| c.name.to_string())
    };
    let mut joints = Vec::new();
    for (das3_name, name) in JOINTS {
        let j = src
            .joints
            .iter()
            .find(|j| *j.name == das3_name)
            .ok_or_else(|| missing(format!("joint {das3_name}")))?;
        joints.push(Joint {
            name: s(name.to_string()),
            parent: s(renamed(&j.parent).ok_or_else(|| missing(format!("parent of {das3_name}")))?),
            child: s(renamed(&j.child).ok_or_else(|| missing(format!("child of {das3_name}")))?),
            location_in_parent: s(j.location_in_parent.value),
            orientation_in_parent: j.orientation_in_parent.as_ref().map(|o| s(o.value)),
            rotations: j
                .rotations
                .iter()
                .map(|r| {
                    Ok(Rotation {
                        coordinate: s(coordinate_name(&r.coordinate)
                            .ok_or_else(|| missing(format!("coordinate {}", *r.coordinate)))?),
                        axis: s(r.axis.value),
                        at: At::default(),
                    })
                })
                .collect::<Result<_, RecipeError>>()?,
            at: At::default(),
        });
    }
    let coordinates = COORDINATES
        .iter()
        .map(|c| Coordinate {
            name: s(c.name.to_string()),
            default: s(c.rest),
            min: s(c.min),
            max: s(c.max),
            locked: None,
            at: At::default(),
        })
        .collect();
    let ellipsoid = EllipsoidContact {
        name: s("scapulothoracic".into()),
        body: s("thorax".into()),
        center: s([0.0, -0.1486, 0.0591]),
        radii: s([0.147, 0.2079, 0.0944]),
        orientation: None,
        dependent: s(DEPENDENT.iter().map(|d| d.to_string()).collect()),
        points: CONTACT_POINTS
            .iter()
            .map(|(n, l)| ContactPoint {
                name: s(n.to_string()),
                body: s("scapula".into()),
                location: s(*l),
                at: At::default(),
            })
            .collect(),
        at: At::default(),
    };
    // Muscles.
    let src_muscles = &src
        .muscles
        .as_ref()
        .ok_or_else(|| missing("muscles".into()))?
        .muscles;
    let mut muscles = Vec::new();
    for b in &BUNDLES {
        let (origin, insertion, obstacle) = if b.elements.is_empty() {
            (
                ("thorax".to_string(), SUBCLAVIUS_ORIGIN),
                ("clavicle".to_string(), SUBCLAVIUS_INSERTION),
                None,
            )
        } else {
            let parts: Vec<&Muscle> = b
                .elements
                .iter()
                .map(|e| {
                    src_muscles
                        .iter()
                        .find(|m| *m.name == *e)
                        .ok_or_else(|| missing(format!("muscle {e}")))
                })
                .collect::<Result<_, _>>()?;
            let ends = |pick: fn(&Muscle) -> Option<&PathPoint>| -> Result<(String, [f64; 3]), RecipeError> {
                let points: Vec<&PathPoint> = parts.iter().map(|m| pick(m).ok_or_else(|| missing(format!("path of {}", *m.name)))).collect::<Result<_, _>>()?;
                let body = renamed(&points[0].body).ok_or_else(|| missing(format!("body {}", *points[0].body)))?;
                let n = points.len() as f64;
                let mut mean = [0.0; 3];
                for p in &points {
                    for (k, m) in mean.iter_mut().enumerate() {
                        *m += p.location.value[k] / n;
                    }
                }
                Ok((body, mean.map(|x| round(x, 6))))
            };
            fn first(m: &Muscle) -> Option<&PathPoint> {
                m.path.iter().find_map(|e| {
                    if let PathElement::Origin(p) = e {
                        Some(p)
                    } else {
                        None
                    }
                })
            }
            fn last(m: &Muscle) -> Option<&PathPoint> {
                m.path.iter().find_map(|e| {
                    if let PathElement::Insertion(p) = e {
                        Some(p)
                    } else {
                        None
                    }
                })
            }
            let humeral = parts[0].path.iter().find_map(|e| match e {
                PathElement::Cylinder(c) => Some(Cylinder {
                    body: s(renamed(&c.body).unwrap_or_else(|| c.body.value.clone())),
                    at: At::default(),
                    ..c.clone()
                }),
                _ => None,
            });
            (ends(first)?, ends(last)?, humeral)
        };
        let mut path = vec![PathElement::Origin(PathPoint {
            body: s(origin.0),
            location: s(origin.1),
            at: At::default(),
        })];
        let humeral = || {
            obstacle.clone().ok_or_else(|| {
                RecipeError::Missing(format!("DAS3's humeral cylinder on {}", b.name))
            })
        };
        match &b.wrap {
            Wrap::None => {}
            Wrap::Thorax(t) => path.push(PathElement::Cylinder(chest_cylinder(t))),
            Wrap::ThoraxSphere(center, radius) => path.push(PathElement::Sphere(Sphere {
                body: s("thorax".into()),
                location: s(*center),
                orientation: None,
                radius: s(*radius),
                at: At::default(),
            })),
            Wrap::ThoraxThenHumerus(t) => {
                path.push(PathElement::DoubleCylinder(Box::new(DoubleCylinder {
                    u_cylinder: chest_cylinder(t),
                    v_cylinder: humeral()?,
                    at: At::default(),
                })))
            }
        }
        path.push(PathElement::Insertion(PathPoint {
            body: s(insertion.0),
            location: s(insertion.1),
            at: At::default(),
        }));
        let volume = b.fom * b.lom / DEFAULT_MAX_STRESS;
        muscles.push(Muscle {
            name: s(b.name.to_string()),
            max_stress: None,
            curves: None,
            tendon_strain_at_fom: None,
            tendon: None,
            path,
            optimal_fiber_length: Parameter {
                value: s(b.lom),
                min: Some(s(round(b.lom * LOM_BOUND_FACTORS.0, 6))),
                max: Some(s(round(b.lom * LOM_BOUND_FACTORS.1, 6))),
                at: At::default(),
            },
            tendon_slack_length: Parameter {
                value: s(b.lst),
                min: Some(s(LST_BOUNDS.0)),
                max: Some(s(LST_BOUNDS.1)),
                at: At::default(),
            },
            volume: Some(s(volume)),
            max_isometric_force: None,
            pennation_angle: None,
            at: At::default(),
        });
    }
    let mut doc = Document {
        name: s("shoulder_girdle".into()),
        format: s(1),
        credits: Some(s("Geometry: DAS3 (Chadwick, Blana, Kirsch, van den Bogert, IEEE TBME 61(7), 2014; MIT licence, models/sources/). \
             Muscle bundles and parameters: J. D. White's thesis, Tables 6-8 (initial). Generated by src/default_model.rs; provenance in docs/model.md."
            .into())),
        gravity: Some(s([0.0, -9.80665, 0.0])),
        bodies,
        joints,
        coordinates,
        constraints: vec![Constraint::EllipsoidContact(ellipsoid)],
        muscles: Some(MuscleSet {
            max_stress: Some(s(DEFAULT_MAX_STRESS)),
            curves: Some(s(CurveSet::Thesis)),
            tendon_strain_at_fom: Some(s(0.0335)),
            tendon: None,
            muscles,
            at: At::default(),
        }),
        protocols: protocols(),
        at: At::default(),
    };
    set_senses(&mut doc)?;
    Ok(crate::format::write_document(&doc))
}

/// Axis up (local z = thorax y), local x = thorax x, local y = thorax −z (anterior).
const UPRIGHT: [f64; 3] = [-std::f64::consts::FRAC_PI_2, 0.0, 0.0];

fn chest_cylinder(t: &ThoraxCylinder) -> Cylinder {
    Cylinder {
        body: s("thorax".into()),
        location: s(t.center),
        orientation: Some(s(UPRIGHT)),
        radius: s(t.radius),
        length: Some(s(0.3)),
        wrap: s(t.sense),
        at: At::default(),
    }
}

/// Gives DAS3's humeral cylinder the sense that takes each bundle round the side of its axis
/// that the straight line passes at the solved default pose (the chest cylinders carry theirs).
fn set_senses(doc: &mut Document) -> Result<(), RecipeError> {
    use crate::kinematics::{ConstraintSolver, Frames};
    use crate::path::Placement;
    let mut d = Diagnostics::default();
    let model = crate::model::compile(doc, &mut d).ok_or_else(|| {
        RecipeError::Import(
            d.items
                .iter()
                .map(|d| d.message.clone())
                .collect::<Vec<_>>()
                .join("; "),
        )
    })?;
    let solver = ConstraintSolver::new(&model).map_err(|e| RecipeError::Import(e.to_string()))?;
    let mut frames = Frames::new(&model);
    frames.update(&model, &solver.default_pose);
    let set = doc.muscles.as_mut().expect("built with muscles");
    for (muscle, m) in set.muscles.iter_mut().zip(&model.muscles) {
        let ground = |a: &crate::model::Attachment| frames.point(a.body, &a.location);
        let (p, q) = (
            ground(&m.path.points[0]),
            ground(&m.path.points[m.path.points.len() - 1]),
        );
        for element in muscle.path.iter_mut() {
            if let (
                PathElement::DoubleCylinder(dc),
                Some((_, crate::model::Obstacle::DoubleCylinder { v, .. })),
            ) = (element, &m.path.obstacle)
            {
                let o = Placement::new(&frames, &v.frame);
                dc.v_cylinder.wrap = s(sense_toward(&o.to_local(&p), &o.to_local(&q), None));
            }
        }
    }
    Ok(())
}

/// Clears spans so the written file depends on the recipe only.
fn strip(b: &mut Body) {
    b.at = At::default();
    if let Some(m) = &mut b.mass {
        *m = s(m.value);
    }
    if let Some(c) = &mut b.mass_center {
        *c = s(c.value);
    }
    if let Some(i) = &mut b.inertia {
        *i = s(i.value);
    }
}

/// The four protocols of docs/method.md §6.
fn protocols() -> Vec<Protocol> {
    let measure = |toward: [f64; 3]| AngleMeasure {
        from: s("IJ".into()),
        to: s("AC".into()),
        zero: s([1.0, 0.0, 0.0]),
        toward: s(toward),
        reference: Some(s(AngleReference::Default)),
        at: At::default(),
    };
    let protocol =
        |name: &str, effort: Effort, direction: [f64; 3], internal_rotation: f64| Protocol {
            name: s(name.to_string()),
            effort: s(effort),
            method: None,
            apparatus: Apparatus {
                body: s("humerus".into()),
                location: s([0.0, -0.289, 0.0]),
                at: At::default(),
            },
            humeral_axis: HumeralAxis {
                joint: s("glenohumeral".into()),
                direction: s(direction),
                at: At::default(),
            },
            axial_rotation: AxialRotation {
                medial: s("EM".into()),
                lateral: s("EL".into()),
                reference: s([1.0, 0.0, 0.0]),
                internal_rotation: Some(s(internal_rotation)),
                at: At::default(),
            },
            fixed: vec![Fixed {
                coordinate: s("sc_axial_rotation".into()),
                value: None,
                at: At::default(),
            }],
            // The rotator cuff and deltoid are not in the model (the static method).
            stabilised: vec![Stabilised {
                joint: s("glenohumeral".into()),
                at: At::default(),
            }],
            elevation: measure([0.0, 1.0, 0.0]),
            protraction: measure([0.0, 0.0, -1.0]),
            at: At::default(),
        };
    vec![
        protocol("elevation", Effort::Proximal, [0.0, -1.0, 0.0], 0.0),
        protocol("depression", Effort::Distal, [0.0, -1.0, 0.0], 0.0),
        protocol("protraction", Effort::Distal, [0.0, 0.0, -1.0], 1.047),
        protocol("retraction", Effort::Proximal, [0.0, 0.0, -1.0], 1.047),
    ]
}
