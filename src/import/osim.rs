//! Reading an OpenSim 4.x `.osim` model into a model-tool [`Document`], for what the format can
//! express: bodies (mass, mass centre, inertia), CustomJoint rotations (chains through massless
//! intermediate bodies collapsed into one joint, as DAS3 builds its 3-rotation joints),
//! coordinates, markers, muscle path points, one `WrapCylinder`/`WrapSphere` per muscle, and the
//! muscle parameters (volume = F0·Lom/σ). Everything else is listed as a warning at its place in
//! the file — nothing is dropped silently.

use crate::diagnostic::{Diagnostics, Severity, Span};
use crate::format::document::*;
use crate::format::spanned::{At, Spanned};
use crate::format::value::{Value, parse_number};
use crate::format::xml::{self, Element};
use crate::model::DEFAULT_MAX_STRESS;
use crate::path::segment::nearest_to_origin;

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
    settle_obstacles(&mut doc, &im.quadrants, &mut im.d);
    Ok(Imported {
        document: doc,
        diagnostics: im.d,
    })
}

impl Importer {
    fn model(&mut self, model: &Element, options: &ImportOptions) -> Document {
        let ground_name = options.ground.clone().unwrap_or_else(|| "ground".into());
        let mut visual = 0usize;
        count_visual(model, &mut visual);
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
            let name = name_of(b);
            let what = format!("body '{name}'");
            let mass: f64 = self.numbers(b, "mass", &what).unwrap_or(0.0);
            let com: [f64; 3] = self.numbers(b, "mass_center", &what).unwrap_or_default();
            let mut inertia: [f64; 6] = self.numbers(b, "inertia", &what).unwrap_or_default();
            let flipped = [
                inertia[0],
                inertia[1],
                inertia[2],
                -inertia[3],
                -inertia[4],
                -inertia[5],
            ];
            if mass > 0.0
                && let Err(reason) = crate::model::check_inertia(inertia)
            {
                if crate::model::check_inertia(flipped).is_ok() {
                    let c = child(b, "inertia").map_or(b.span, |c| c.span);
                    self.d.warning(
                        c,
                        format!("{what}: the inertia {reason} as matrix elements (OpenSim's convention), but is valid with the products' signs flipped (products of inertia ∫xy dm): imported flipped"),
                    );
                    inertia = flipped;
                } else {
                    let c = child(b, "inertia").map_or(b.span, |c| c.span);
                    self.d.warning(c, format!("{what}: the inertia {reason}; imported as it is (the model will not validate until it is corrected)"));
                }
            }
            for w in objects(b, "WrapObjectSet") {
                wraps.push((name.clone(), w.clone()));
            }
            bodies.push(Body {
                name: s(name),
                ground: None,
                mass: Some(s(mass)),
                mass_center: Some(s(com)),
                inertia: Some(s(inertia)),
                point_masses: vec![],
                markers: vec![],
                at: At(b.span),
            });
        }
        // Joints and coordinates.
        let mut joints: Vec<Joint> = Vec::new();
        let mut coordinates: Vec<Coordinate> = Vec::new();
        for j in objects(model, "JointSet") {
            if let Some(joint) = self.joint(j, &mut coordinates) {
                joints.push(joint);
            }
        }
        // The ground: OpenSim's, or the chosen body with its joints to OpenSim's ground dropped.
        let ground_body = match &options.ground {
            Some(g) => {
                let mut dropped = Vec::new();
                joints.retain(|j| {
                    let to_ground = j.parent == GROUND && j.child == *g;
                    if to_ground {
                        dropped.push((j.name.clone(), j.span, j.coordinates.clone()));
                    }
                    !to_ground
                });
                for (name, span, coords) in dropped {
                    self.d.warning(
                        span,
                        format!("joint '{name}' between OpenSim's ground and '{g}' not imported, nor its coordinates {}: '{g}' is the ground", coords.join(", ")),
                    );
                    coordinates.retain(|c| !coords.contains(&c.name.value));
                }
                if let Some(b) = bodies.iter_mut().find(|b| *b.name == *g) {
                    b.ground = Some(s(true));
                    b.mass = None;
                    b.mass_center = None;
                    b.inertia = None;
                    let span = b.at.0;
                    self.d.warning(
                        span,
                        format!("body '{g}' is the ground: its mass and inertia are not used"),
                    );
                } else {
                    self.d
                        .error(Span::at(0), format!("--ground {g}: no body of that name"));
                }
                g.clone()
            }
            None => {
                bodies.insert(
                    0,
                    Body {
                        name: s(ground_name.clone()),
                        ground: Some(s(true)),
                        mass: None,
                        mass_center: None,
                        inertia: None,
                        point_masses: vec![],
                        markers: vec![],
                        at: At::default(),
                    },
                );
                ground_name.clone()
            }
        };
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
        // Markers.
        for mk in objects(model, "MarkerSet") {
            let name = name_of(mk);
            let body = text(mk, "socket_parent_frame")
                .and_then(frame_body)
                .map(|b| rename(&b));
            let location: Option<[f64; 3]> =
                self.numbers(mk, "location", &format!("marker '{name}'"));
            match (body, location) {
                (Some(body), Some(location)) => {
                    if let Some(b) = bodies.iter_mut().find(|b| *b.name == body) {
                        b.markers.push(Marker {
                            name: s(name),
                            location: s(location),
                            at: At(mk.span),
                        });
                    } else {
                        self.warn(
                            mk,
                            format!("marker '{name}' on '{body}', which is not imported"),
                        );
                    }
                }
                _ => self.warn(
                    mk,
                    format!("marker '{name}' has no parent frame or location; not imported"),
                ),
            }
        }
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

    fn frame(&mut self, joint: &Element, socket: &str) -> Option<(String, [f64; 3], [f64; 3])> {
        let frame_name = text(joint, socket)?.to_string();
        let frames = child(joint, "frames")
            .map(|f| f.children.iter().collect::<Vec<_>>())
            .unwrap_or_default();
        match frames.iter().find(|f| name_of(f) == frame_name) {
            Some(f) => {
                let body = text(f, "socket_parent").and_then(frame_body)?;
                let t: [f64; 3] = self.numbers(f, "translation", "frame").unwrap_or_default();
                let o: [f64; 3] = self.numbers(f, "orientation", "frame").unwrap_or_default();
                Some((body, t, o))
            }
            None => Some((frame_body(&frame_name)?, [0.0; 3], [0.0; 3])),
        }
    }

    fn joint(&mut self, j: &Element, coordinates: &mut Vec<Coordinate>) -> Option<Joint> {
        let name = name_of(j);
        let what = format!("joint '{name}'");
        let (parent, location, orientation) = self.frame(j, "socket_parent_frame")?;
        let (child_body, ct, co) = self.frame(j, "socket_child_frame")?;
        if ct != [0.0; 3] || co != [0.0; 3] {
            self.warn(j, format!("{what}: an offset on the child side has no counterpart (the child frame is the joint centre); joint not imported"));
            return None;
        }
        let mut declared = Vec::new();
        for c in child(j, "coordinates")
            .map(|c| c.children.iter().collect::<Vec<_>>())
            .unwrap_or_default()
        {
            let cname = name_of(c);
            declared.push(cname.clone());
            let default: f64 = self
                .numbers(c, "default_value", &format!("coordinate '{cname}'"))
                .unwrap_or(0.0);
            // Each value spanned where the .osim file has it, so later checks point there.
            let at = |name: &str| child(c, name).map_or(Span::at(0), |e| e.value_span());
            let (min, max) = child(c, "range")
                .and_then(|r| self.range(r, &cname))
                .unwrap_or((default, default));
            let locked = text(c, "locked") == Some("true");
            coordinates.push(Coordinate {
                name: s(cname),
                default: Spanned::new(default, at("default_value")),
                min: Spanned::new(min, at("range")),
                max: Spanned::new(max, at("range")),
                locked: locked.then(|| s(true)),
                at: At(c.span),
            });
        }
        let mut rotations = Vec::new();
        match j.name.as_str() {
            "CustomJoint" => {
                for ta in child(j, "SpatialTransform")
                    .map(|t| t.children.iter().collect::<Vec<_>>())
                    .unwrap_or_default()
                {
                    let axis_name = name_of(ta);
                    let coord = text(ta, "coordinates").unwrap_or("").to_string();
                    let axis: [f64; 3] = self.numbers(ta, "axis", &what).unwrap_or_default();
                    let function = ta
                        .children
                        .iter()
                        .find(|c| !matches!(c.name.as_str(), "axis" | "coordinates"));
                    let linear_identity = function.is_some_and(|f| {
                        f.name == "LinearFunction"
                            && text(f, "coefficients")
                                .map(|c| c.split_ascii_whitespace().collect::<Vec<_>>())
                                == Some(vec!["1", "0"])
                    });
                    let constant_zero = function.is_none_or(|f| {
                        f.name == "Constant"
                            && text(f, "value").and_then(|v| parse_number(v).ok()) == Some(0.0)
                    });
                    if coord.is_empty() {
                        if !constant_zero {
                            self.warn(ta, format!("{what}: {axis_name} is a non-zero constant or function of no coordinate; not imported"));
                        }
                        continue;
                    }
                    if axis_name.starts_with("translation") {
                        self.warn(ta, format!("{what}: translation '{axis_name}' driven by '{coord}' has no counterpart (rotations only); not imported"));
                        coordinates.retain(|c| *c.name != coord);
                        continue;
                    }
                    if !linear_identity {
                        self.warn(ta, format!("{what}: {axis_name} is not the coordinate itself (a coupling function); imported as q = '{coord}'"));
                    }
                    rotations.push((coord, axis));
                }
            }
            "PinJoint" => {
                if let Some(c) = coordinates.last() {
                    rotations.push((c.name.value.clone(), [0.0, 0.0, 1.0]));
                }
            }
            "WeldJoint" => {}
            other => {
                self.warn(
                    j,
                    format!(
                        "{what}: <{other}> not imported (CustomJoint, PinJoint and WeldJoint are)"
                    ),
                );
                return None;
            }
        }
        Some(Joint {
            name,
            parent,
            child: child_body,
            location,
            orientation,
            rotations,
            coordinates: declared,
            span: j.span,
        })
    }

    fn muscle(
        &mut self,
        f: &Element,
        wraps: &[(String, Element)],
        rename: &dyn Fn(&str) -> String,
    ) -> Option<Muscle> {
        let name = name_of(f);
        let what = format!("muscle '{name}'");
        if !f.name.contains("Muscle") {
            self.warn(
                f,
                format!(
                    "force '{name}' (<{}>) not imported: only muscles are",
                    f.name
                ),
            );
            return None;
        }
        let Some(path) = child(f, "GeometryPath") else {
            self.warn(f, format!("{what}: no <GeometryPath>; not imported"));
            return None;
        };
        let mut points = Vec::new();
        for p in objects(path, "PathPointSet") {
            match p.name.as_str() {
                "PathPoint" => {}
                other => {
                    self.warn(p, format!("{what}: <{other}> '{}' not imported (fixed path points only); the path skips it", name_of(p)));
                    continue;
                }
            }
            let body = text(p, "socket_parent_frame")
                .and_then(frame_body)
                .map(|b| rename(&b));
            let location: Option<[f64; 3]> = self.numbers(p, "location", &what);
            if let (Some(body), Some(location)) = (body, location) {
                points.push(PathPoint {
                    body: s(body),
                    location: s(location),
                    at: At(p.span),
                });
            }
        }
        if points.len() < 2 {
            self.warn(
                f,
                format!("{what}: fewer than two fixed path points; not imported"),
            );
            return None;
        }
        let mut path_elements: Vec<PathElement> = Vec::new();
        let n = points.len();
        let mut obstacle: Option<PathElement> = None;
        for pw in objects(path, "PathWrapSet") {
            let wrap_name = text(pw, "wrap_object").unwrap_or("").to_string();
            let Some((body, w)) = wraps.iter().find(|(_, w)| name_of(w) == wrap_name) else {
                self.warn(
                    pw,
                    format!("{what}: wrap object '{wrap_name}' not found; not imported"),
                );
                continue;
            };
            if obstacle.is_some() {
                self.warn(pw, format!("{what}: a second wrap object '{wrap_name}'; a path has at most one obstacle set; not imported"));
                continue;
            }
            let location: [f64; 3] = self.numbers(w, "translation", &what).unwrap_or_default();
            let rotation: [f64; 3] = self
                .numbers(w, "xyz_body_rotation", &what)
                .unwrap_or_default();
            let orientation = (rotation != [0.0; 3]).then(|| s(rotation));
            let body = s(rename(body));
            match w.name.as_str() {
                "WrapCylinder" => {
                    let radius: f64 = self.numbers(w, "radius", &what).unwrap_or(0.0);
                    let length: Option<f64> = self.numbers(w, "length", &what);
                    // The sense comes from the quadrant and the geometry; set after compiling.
                    self.quadrants.push((name.clone(), text(w, "quadrant").unwrap_or("all").to_string()));
                    obstacle = Some(PathElement::Cylinder(Cylinder {
                        body,
                        location: s(location),
                        orientation,
                        radius: s(radius),
                        length: length.map(s),
                        wrap: s(WrapSense::Right),
                        at: At(w.span),
                    }));
                }
                "WrapSphere" => {
                    let radius: f64 = self.numbers(w, "radius", &what).unwrap_or(0.0);
                    obstacle = Some(PathElement::Sphere(Sphere { body, location: s(location), orientation, radius: s(radius), at: At(w.span) }));
                }
                other => self.warn(pw, format!("{what}: wrap object '{wrap_name}' is a <{other}>, which has no counterpart (cylinders and spheres are imported); the path goes straight there")),
            }
        }
        // The obstacle goes before the insertion; the import step moves it to the segment it
        // wraps at the default pose (`place_obstacles`).
        for (k, p) in points.into_iter().enumerate() {
            if k + 1 == n
                && let Some(o) = obstacle.take()
            {
                path_elements.push(o);
            }
            path_elements.push(match k {
                0 => PathElement::Origin(p),
                k if k + 1 == n => PathElement::Insertion(p),
                _ => PathElement::ViaPoint(p),
            });
        }
        let f0: f64 = self.numbers(f, "max_isometric_force", &what).unwrap_or(0.0);
        let lom: f64 = self
            .numbers(f, "optimal_fiber_length", &what)
            .unwrap_or(0.0);
        let lst: f64 = self.numbers(f, "tendon_slack_length", &what).unwrap_or(0.0);
        let pennation: f64 = self
            .numbers(f, "pennation_angle_at_optimal", &what)
            .unwrap_or(0.0);
        let known = [
            "GeometryPath",
            "max_isometric_force",
            "optimal_fiber_length",
            "tendon_slack_length",
            "pennation_angle_at_optimal",
            "appliesForce",
            "isDisabled",
        ];
        let dropped: Vec<&str> = f
            .children
            .iter()
            .map(|c| c.name.as_str())
            .filter(|n| !known.contains(n))
            .collect();
        if !dropped.is_empty() || f.name != "Thelen2003Muscle" {
            self.warn(
                f,
                format!(
                    "{what}: a <{}>; imported as a Hill-type unit with model-tool's curves (volume = F0·Lom/σ){}",
                    f.name,
                    if dropped.is_empty() { String::new() } else { format!("; not imported: {}", dropped.join(", ")) }
                ),
            );
        }
        Some(Muscle {
            name: s(name),
            max_stress: None,
            curves: None,
            tendon_strain_at_fom: None,
            tendon: None,
            path: path_elements,
            optimal_fiber_length: Parameter {
                value: s(lom),
                min: None,
                max: None,
                at: At::default(),
            },
            tendon_slack_length: Parameter {
                value: s(lst),
                min: None,
                max: None,
                at: At::default(),
            },
            volume: Some(s(f0 * lom / DEFAULT_MAX_STRESS)),
            max_isometric_force: None,
            pennation_angle: (pennation != 0.0).then(|| s(pennation)),
            at: At(f.span),
        })
    }

    /// Merges joint chains through massless bodies that carry nothing (DAS3's `clavicle_1`,
    /// `clavicle_2`, …) into one joint with the rotations in order.
    fn collapse(&mut self, bodies: &mut Vec<Body>, joints: &mut Vec<Joint>, muscles: &[Muscle]) {
        loop {
            let carries = |name: &str, bodies: &[Body]| {
                bodies
                    .iter()
                    .any(|b| *b.name == name && !b.markers.is_empty())
                    || muscles.iter().any(|m| {
                        m.path.iter().any(|e| match e {
                            PathElement::Origin(p)
                            | PathElement::ViaPoint(p)
                            | PathElement::Insertion(p) => *p.body == name,
                            PathElement::Cylinder(c) => *c.body == name,
                            PathElement::Sphere(sp) => *sp.body == name,
                            _ => false,
                        })
                    })
            };
            let candidate = bodies.iter().position(|b| {
                let massless = b.mass.as_ref().is_some_and(|m| m.value == 0.0)
                    && b.inertia
                        .as_ref()
                        .is_some_and(|i| i.value.iter().all(|&x| x == 0.0));
                let name = b.name.value.as_str();
                let children: Vec<&Joint> = joints.iter().filter(|j| j.parent == name).collect();
                massless
                    && b.ground.is_none()
                    && children.len() == 1
                    && children[0].location == [0.0; 3]
                    && children[0].orientation == [0.0; 3]
                    && joints.iter().filter(|j| j.child == name).count() == 1
                    && !carries(name, bodies)
            });
            let Some(bi) = candidate else { break };
            let name = bodies[bi].name.value.clone();
            let below = joints
                .iter()
                .position(|j| j.parent == name)
                .expect("checked");
            let next = joints.remove(below);
            let above = joints
                .iter_mut()
                .find(|j| j.child == name)
                .expect("checked");
            above.child = next.child;
            above.rotations.extend(next.rotations);
            above.coordinates.extend(next.coordinates);
            above.name = merged_name(&above.name, &next.name);
            bodies.remove(bi);
        }
    }
}

/// `sc1` + `sc2` → `sc`; otherwise `a_b`.
fn merged_name(a: &str, b: &str) -> String {
    let stem = |s: &str| s.trim_end_matches(|c: char| c.is_ascii_digit()).to_string();
    if stem(a) == stem(b) && !stem(a).is_empty() {
        stem(a)
    } else {
        format!("{a}_{b}")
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

/// With the model compiled at its default pose: moves each obstacle to the path segment that
/// passes nearest it, and gives each cylinder the wrap sense that puts the path on the side its
/// OpenSim quadrant names (or, for `all`, the side the straight line passes).
pub(crate) fn settle_obstacles(doc: &mut Document, quadrants: &Quadrants, diags: &mut Diagnostics) {
    use crate::kinematics::Frames;
    // Kinematics only: inertial properties do not matter here, so invalid ones (DAS3's hand
    // segments have negative moments) are replaced in a copy to let it compile.
    let mut kinematic = doc.clone();
    for b in kinematic.bodies.iter_mut().filter(|b| b.ground.is_none()) {
        if b.inertia
            .as_ref()
            .is_none_or(|i| crate::model::check_inertia(i.value).is_err())
        {
            b.inertia = Some(Spanned::bare([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]));
        }
        if b.mass.as_ref().is_none_or(|m| m.value <= 0.0) {
            b.mass = Some(Spanned::bare(1.0));
        }
        b.mass_center.get_or_insert(Spanned::bare([0.0; 3]));
    }
    let mut kinematic_only = Diagnostics::default();
    let Some(model) = crate::model::compile(&kinematic, &mut kinematic_only) else {
        diags.warning(Span::at(0), "the imported model does not compile, so obstacle placement and wrap senses were not worked out; validate the output");
        // The reasons, each where the .osim file has it.
        for d in kinematic_only
            .items
            .iter()
            .filter(|d| d.severity == Severity::Error)
        {
            diags.warning(d.span, format!("obstacle placement: {}", d.message));
        }
        return;
    };
    let mut frames = Frames::new(&model);
    let q: Vec<f64> = model.coordinates.iter().map(|c| c.default).collect();
    frames.update(&model, &q);
    let Some(set) = doc.muscles.as_mut() else {
        return;
    };
    for (mi, muscle) in set.muscles.iter_mut().enumerate() {
        let m = &model.muscles[mi];
        let Some((_, obstacle)) = &m.path.obstacle else {
            continue;
        };
        let (frame, cylinder) = match obstacle {
            crate::model::Obstacle::Cylinder(c) => (&c.frame, true),
            crate::model::Obstacle::Sphere { frame, .. } => (frame, false),
            _ => continue,
        };
        let o = crate::path::Placement::new(&frames, frame);
        let local: Vec<nalgebra::Vector3<f64>> = m
            .path
            .points
            .iter()
            .map(|p| o.to_local(&frames.point(p.body, &p.location)))
            .collect();
        // The segment nearest the obstacle's centre (or axis).
        let distance = |a: &nalgebra::Vector3<f64>, b: &nalgebra::Vector3<f64>| {
            if cylinder {
                nearest_to_origin(&a.xy(), &b.xy()).norm()
            } else {
                nearest_to_origin(a, b).norm()
            }
        };
        let k = (0..local.len() - 1)
            .min_by(|&i, &j| {
                distance(&local[i], &local[i + 1]).total_cmp(&distance(&local[j], &local[j + 1]))
            })
            .unwrap_or(0);
        let at = muscle
            .path
            .iter()
            .position(PathElement::is_obstacle)
            .expect("has an obstacle");
        let element = muscle.path.remove(at);
        // Insert after the k-th point (points are every non-obstacle element, in order).
        let mut seen = 0;
        let mut insert = muscle.path.len() - 1;
        for (i, e) in muscle.path.iter().enumerate() {
            if !e.is_obstacle() {
                if seen == k {
                    insert = i + 1;
                    break;
                }
                seen += 1;
            }
        }
        muscle.path.insert(insert, element);
        if let Some(PathElement::Cylinder(c)) = muscle.path.get_mut(insert) {
            let quadrant = quadrants
                .iter()
                .find(|(n, _)| *n == *muscle.name)
                .map_or("all", |(_, q)| q.as_str());
            let side = match quadrant {
                "+x" => Some(nalgebra::Vector2::new(1.0, 0.0)),
                "-x" => Some(nalgebra::Vector2::new(-1.0, 0.0)),
                "+y" => Some(nalgebra::Vector2::new(0.0, 1.0)),
                "-y" => Some(nalgebra::Vector2::new(0.0, -1.0)),
                _ => None,
            };
            c.wrap = Spanned::new(
                crate::path::cylinder::sense_toward(&local[k], &local[k + 1], side),
                c.wrap.span,
            );
        }
    }
}
