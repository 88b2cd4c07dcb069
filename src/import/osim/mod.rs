//! Reading an OpenSim 4.x `.osim` model into a model-tool [`Document`], for what the format can
//! express: bodies (mass, mass centre, inertia), CustomJoint rotations (chains through massless
//! intermediate bodies collapsed into one joint, as DAS3 builds its 3-rotation joints),
//! coordinates, markers, muscle path points, one `WrapCylinder`/`WrapSphere` per muscle, and the
//! muscle parameters (volume = F0·Lom/σ). Everything else is listed as a warning at its place in
//! the file — nothing is dropped silently.

use crate::diagnostic::{Diagnostics, Span};
use crate::format::document::*;
use crate::format::spanned::{At, Spanned};
use crate::format::value::{Value, parse_number};
use crate::format::xml::{self, Element};
use crate::model::DEFAULT_MAX_STRESS;

mod bodies;
mod joints;
mod muscles;
mod placement;

/// How to import.
#[derive(Clone, Debug, Default)]
pub struct ImportOptions {
    /// Make this body the ground (dropping the joints between it and OpenSim's ground), e.g.
    /// DAS3's `thorax`. Without it, OpenSim's ground becomes a body named `ground`.
    pub ground: Option<String>,
}

/// An imported document and the warnings (every part not imported), with spans in the .osim.
#[derive(Debug)]
pub struct Imported {
    pub document: Document,
    pub diagnostics: Diagnostics,
}

/// OpenSim's `quadrant` of each imported cylinder, by muscle: the side the path passes.
type Quadrants = Vec<(String, String)>;

fn s<T>(v: T) -> Spanned<T> {
    Spanned::bare(v)
}

fn child<'a>(el: &'a Element, name: &str) -> Option<&'a Element> {
    el.children.iter().find(|c| c.name == name)
}

fn objects<'a>(el: &'a Element, set: &str) -> Vec<&'a Element> {
    child(el, set)
        .and_then(|s| child(s, "objects"))
        .map(|o| o.children.iter().collect())
        .unwrap_or_default()
}

fn text<'a>(el: &'a Element, name: &str) -> Option<&'a str> {
    child(el, name).map(|c| c.text.trim())
}

fn name_of(el: &Element) -> String {
    el.attribute("name")
        .map(|a| a.value.clone())
        .unwrap_or_default()
}

/// Elements that only draw the model; counted into one warning.
const VISUAL: [&str; 3] = ["attached_geometry", "FrameGeometry", "Appearance"];

/// A body's last path component: `/bodyset/clavicle_r` → `clavicle_r`, `/ground` → ground.
fn frame_body(path: &str) -> Option<String> {
    let path = path.trim();
    if path == "/ground" || path == "ground" {
        return Some(GROUND.into());
    }
    path.strip_prefix("/bodyset/")
        .map(|b| b.to_string())
        .or_else(|| Some(path.rsplit('/').next()?.to_string()))
}

const GROUND: &str = "\u{0}ground";

struct Joint {
    name: String,
    parent: String,
    child: String,
    location: [f64; 3],
    orientation: [f64; 3],
    rotations: Vec<(String, [f64; 3])>,
    /// Names of the coordinates the joint declares.
    coordinates: Vec<String>,
    span: Span,
}

struct Importer {
    d: Diagnostics,
    quadrants: Quadrants,
}

impl Importer {
    fn warn(&mut self, el: &Element, message: impl Into<String>) {
        self.d.warning(el.span, message);
    }

    /// A coordinate's `<range>`: two numbers, min and max. Anything else is a warning at the
    /// element, and the coordinate keeps only its default value.
    fn range(&mut self, r: &Element, coordinate: &str) -> Option<(f64, f64)> {
        let what = format!("coordinate '{coordinate}': <range>");
        let mut values = Vec::new();
        for token in r.text.split_ascii_whitespace() {
            match parse_number(token) {
                Ok(v) => values.push(v),
                Err(reason) => {
                    self.d.warning(
                        r.value_span(),
                        format!("{what}: {reason}; expected two numbers (min max), so the coordinate keeps only its default value"),
                    );
                    return None;
                }
            }
        }
        match values[..] {
            [min, max] => Some((min, max)),
            _ => {
                self.d.warning(
                    r.value_span(),
                    format!("{what}: {} numbers; expected two (min max), so the coordinate keeps only its default value", values.len()),
                );
                None
            }
        }
    }

    fn numbers<T: Value>(&mut self, el: &Element, name: &str, what: &str) -> Option<T> {
        let c = child(el, name)?;
        match T::parse(&c.text) {
            Ok(v) => Some(v),
            Err((reason, _)) => {
                self.d
                    .error(c.value_span(), format!("{what}: <{name}>: {reason}"));
                None
            }
        }
    }
}

/// Imports `text` (an .osim file's contents).
pub fn import_osim(text: &str, options: &ImportOptions) -> Result<Imported, Diagnostics> {
    let mut diags = Diagnostics::default();
    let Some(root) = xml::parse(text, &mut diags) else {
        return Err(diags);
    };
    if root.name != "OpenSimDocument" {
        diags.error(
            root.span,
            format!(
                "root element is <{}>; an OpenSim model file has <OpenSimDocument>",
                root.name
            ),
        );
        return Err(diags);
    }
    let Some(model) = child(&root, "Model") else {
        diags.error(root.span, "<OpenSimDocument> holds no <Model>");
        return Err(diags);
    };
    let mut im = Importer {
        d: diags,
        quadrants: Vec::new(),
    };
    let mut doc = im.model(model, options);
    if im.d.has_errors() {
        return Err(im.d);
    }
    placement::settle_obstacles(&mut doc, &im.quadrants, &mut im.d);
    Ok(Imported {
        document: doc,
        diagnostics: im.d,
    })
}

impl Importer {
    fn model(&mut self, model: &Element, options: &ImportOptions) -> Document {
        let mut visual = 0usize;
        count_visual(model, &mut visual);
        self.unsupported_sets(model);
        if visual > 0 {
            self.d.warning(model.span, format!("{visual} visual element(s) (attached geometry, frame geometry, appearance) not imported"));
        }
        // Bodies.
        let mut bodies: Vec<Body> = Vec::new();
        let mut wraps: Vec<(String, Element)> = Vec::new();
        if let Some(g) = child(model, "Ground") {
            for w in objects(g, "WrapObjectSet") {
                wraps.push((GROUND.into(), w.clone()));
            }
        }
        for b in objects(model, "BodySet") {
            bodies.push(self.body(b, &mut wraps));
        }
        // Joints and coordinates.
        let mut joints: Vec<Joint> = Vec::new();
        let mut coordinates: Vec<Coordinate> = Vec::new();
        for j in objects(model, "JointSet") {
            if let Some(joint) = self.joint(j, &mut coordinates) {
                joints.push(joint);
            }
        }
        let ground_body = self.ground(options, &mut bodies, &mut joints, &mut coordinates);
        let rename = |b: &str| {
            if b == GROUND {
                ground_body.clone()
            } else {
                b.to_string()
            }
        };
        for j in &mut joints {
            j.parent = rename(&j.parent);
            j.child = rename(&j.child);
        }
        self.markers(model, &mut bodies, &rename);
        // Muscles.
        let mut muscles = Vec::new();
        for f in objects(model, "ForceSet") {
            if let Some(m) = self.muscle(f, &wraps, &rename) {
                muscles.push(m);
            }
        }
        // Collapse chains through massless intermediate bodies.
        self.collapse(&mut bodies, &mut joints, &muscles);
        let gravity: Option<[f64; 3]> = self.numbers(model, "gravity", "model");
        Document {
            name: s(name_of(model)),
            format: s(1),
            credits: text(model, "credits")
                .filter(|t| !t.is_empty())
                .map(|t| s(t.to_string())),
            gravity: gravity.map(s),
            bodies,
            joints: joints
                .into_iter()
                .map(|j| crate::format::document::Joint {
                    name: s(j.name),
                    parent: s(j.parent),
                    child: s(j.child),
                    location_in_parent: s(j.location),
                    orientation_in_parent: (j.orientation != [0.0; 3]).then(|| s(j.orientation)),
                    rotations: j
                        .rotations
                        .into_iter()
                        .map(|(c, a)| Rotation {
                            coordinate: s(c),
                            axis: s(a),
                            at: At::default(),
                        })
                        .collect(),
                    at: At(j.span),
                })
                .collect(),
            coordinates,
            constraints: vec![],
            muscles: (!muscles.is_empty()).then(|| MuscleSet {
                max_stress: Some(s(DEFAULT_MAX_STRESS)),
                curves: None,
                tendon_strain_at_fom: None,
                tendon: None,
                muscles,
                at: At::default(),
            }),
            protocols: vec![],
            at: At::default(),
        }
    }

    /// A warning for each of the model's sets that is not imported and is not empty.
    fn unsupported_sets(&mut self, model: &Element) {
        for c in &model.children {
            match c.name.as_str() {
                "BodySet" | "JointSet" | "ForceSet" | "MarkerSet" | "Ground" | "gravity"
                | "credits" | "publications" | "defaults" | "length_units" | "force_units" => {}
                "ConstraintSet" | "ProbeSet" | "ControllerSet" | "ContactGeometrySet"
                | "ComponentSet" => {
                    let n = child(c, "objects").map_or(0, |o| o.children.len());
                    if n > 0 {
                        let kinds: Vec<String> = child(c, "objects")
                            .unwrap()
                            .children
                            .iter()
                            .map(|o| format!("{} '{}'", o.name, name_of(o)))
                            .collect();
                        self.warn(
                            c,
                            format!("<{}> not imported: {}", c.name, kinds.join(", ")),
                        );
                    }
                }
                other => self.warn(c, format!("<{other}> not imported")),
            }
        }
    }
}

fn count_visual(el: &Element, n: &mut usize) {
    for c in &el.children {
        if VISUAL.contains(&c.name.as_str()) {
            *n += 1;
        } else {
            count_visual(c, n);
        }
    }
}
