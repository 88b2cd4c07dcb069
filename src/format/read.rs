//! Reading a model file: XML text → [`Document`], reporting every problem it can find.
//!
//! Shape rules live here (which elements and attributes exist, which are required, how values
//! are written); rules about meaning (names that must resolve, ranges, the joint tree) live in
//! `crate::model`. An element with a problem is still read as far as possible so that later
//! problems are reported too.

use super::document::*;
use super::spanned::{At, OrPoison, Spanned};
use super::value::Value;
use super::xml::{self, Element};
use crate::diagnostic::{Diagnostics, Span, expected_one_of, suggestion};
use std::collections::HashSet;

/// Largest model file read, bytes. The default shoulder model is ~40 kB.
pub const MAX_FILE_BYTES: usize = 16 * 1024 * 1024;

/// Reads a whole document; `None` when the text is not a readable `<Model>` at all. Shape
/// problems are added to `diags` and the document is still returned when its skeleton is there.
pub fn read_document(text: &str, diags: &mut Diagnostics) -> Option<Document> {
    if text.len() > MAX_FILE_BYTES {
        diags.error(
            Span::at(0),
            format!(
                "file is {:.1} MiB, larger than the {} MiB limit for model files",
                text.len() as f64 / 1048576.0,
                MAX_FILE_BYTES / 1048576
            ),
        );
        return None;
    }
    let root = xml::parse(text, diags)?;
    let mut r = Reader {
        src: text,
        d: diags,
        suggested: HashSet::new(),
    };
    r.document(&root)
}

struct Reader<'a> {
    src: &'a str,
    d: &'a mut Diagnostics,
    /// (element start, name) pairs already offered as "did you mean"; a missing required part
    /// of that name is then not reported a second time.
    suggested: HashSet<(usize, String)>,
}

/// The attributes and child elements an element may have.
struct Shape<'s> {
    attributes: &'s [&'s str],
    children: &'s [&'s str],
}

impl Reader<'_> {
    /// Reports unknown attributes and children (with suggestions), and text where none belongs.
    fn check_shape(&mut self, el: &Element, what: &str, shape: &Shape, text_allowed: bool) {
        for a in &el.attributes {
            if !shape.attributes.contains(&a.name.as_str()) {
                let hint = if shape.children.contains(&a.name.as_str()) {
                    format!("`{}` is a child element here, not an attribute", a.name)
                } else {
                    if let Some(s) = suggestion(&a.name, shape.attributes.iter().copied()) {
                        self.suggested.insert((el.span.start, s.to_string()));
                    }
                    expected_one_of(&a.name, shape.attributes)
                };
                self.d.error(
                    a.name_span,
                    format!("{what}: unknown attribute `{}`; {hint}", a.name),
                );
            }
        }
        for c in &el.children {
            if !shape.children.contains(&c.name.as_str()) {
                let hint = if shape.attributes.contains(&c.name.as_str()) {
                    format!("`{}` is an attribute here, not a child element", c.name)
                } else {
                    if let Some(s) = suggestion(&c.name, shape.children.iter().copied()) {
                        self.suggested.insert((el.span.start, s.to_string()));
                    }
                    expected_one_of(&c.name, shape.children)
                };
                self.d.error(
                    c.span,
                    format!("{what}: unknown element <{}>; {hint}", c.name),
                );
            }
        }
        if !text_allowed && let Some(t) = el.first_text {
            self.d.error(
                t,
                format!(
                    "{what}: unexpected text; <{}> holds only elements and attributes",
                    el.name
                ),
            );
        }
    }

    /// Parses `text` found at `span` (raw source); a failure is reported at the bad token.
    fn value<T: Value>(&mut self, text: &str, span: Span, what: &str, unit: &str) -> Option<T> {
        match T::parse(text) {
            Ok(v) => Some(v),
            Err((reason, token)) => {
                // Point at the token when the raw source is the text itself (no references).
                let at = match token {
                    Some((s, e)) if self.src.get(span.start..span.end) == Some(text) => {
                        Span::new(span.start + s, span.start + e)
                    }
                    _ => span,
                };
                let unit = if unit.is_empty() {
                    String::new()
                } else {
                    format!(" in {unit}")
                };
                self.d.error(
                    at,
                    format!("{what}: expected {}{unit}; {reason}", T::EXPECTED),
                );
                None
            }
        }
    }

    fn attr<T: Value>(
        &mut self,
        el: &Element,
        name: &str,
        what: &str,
        unit: &str,
    ) -> Option<Spanned<T>> {
        let a = el.attribute(name)?;
        let label = format!("{what}: attribute `{name}`");
        Some(match self.value(&a.value, a.value_span, &label, unit) {
            Some(v) => Spanned::new(v, a.value_span),
            None => Spanned::poisoned(),
        })
    }

    /// A required attribute; `None` after reporting when it is missing or bad.
    fn req_attr<T: Value>(
        &mut self,
        el: &Element,
        name: &str,
        what: &str,
        unit: &str,
    ) -> Option<Spanned<T>> {
        if el.attribute(name).is_none() {
            // `radiuss` was already reported with "did you mean `radius`?".
            // Also when it was written as a child element (reported as "is an attribute here").
            if self.suggested.contains(&(el.span.start, name.to_string()))
                || el.children_named(name).next().is_some()
            {
                return None;
            }
            let unit = if unit.is_empty() {
                String::new()
            } else {
                format!(" in {unit}")
            };
            self.d.error(
                el.span,
                format!("{what}: missing attribute `{name}` ({}{unit})", T::EXPECTED),
            );
            return None;
        }
        self.attr(el, name, what, unit)
    }

    /// The one child element called `name`, reporting repeats.
    fn single<'e>(&mut self, el: &'e Element, name: &'e str, what: &str) -> Option<&'e Element> {
        let mut found = el.children_named(name);
        let first = found.next();
        for extra in found {
            self.d.error(
                extra.span,
                format!("{what}: <{name}> given more than once; give it once"),
            );
        }
        first
    }

    fn req_single<'e>(
        &mut self,
        el: &'e Element,
        name: &'e str,
        what: &str,
        expected: &str,
    ) -> Option<&'e Element> {
        let found = self.single(el, name, what);
        if found.is_none() && !self.suggested.contains(&(el.span.start, name.to_string())) {
            self.d
                .error(el.span, format!("{what}: missing <{name}> ({expected})"));
        }
        found
    }

    /// The text of a value element such as `<mass>1.2</mass>`, which has no attributes.
    fn text_value<T: Value>(&mut self, el: &Element, what: &str, unit: &str) -> Option<Spanned<T>> {
        let label = format!("{what}: <{}>", el.name);
        self.check_shape(
            el,
            &label,
            &Shape {
                attributes: &[],
                children: &[],
            },
            true,
        );
        self.element_text(el, &label, unit)
    }

    fn element_text<T: Value>(
        &mut self,
        el: &Element,
        label: &str,
        unit: &str,
    ) -> Option<Spanned<T>> {
        let span = el.value_span();
        let text = el.text.trim().to_string();
        if el.bad_reference {
            return None; // the unresolved reference is the error
        }
        if el.text_span.is_none() {
            let unit = if unit.is_empty() {
                String::new()
            } else {
                format!(" in {unit}")
            };
            self.d.error(
                el.span,
                format!("{label}: empty; expected {}{unit}", T::EXPECTED),
            );
            return None;
        }
        self.value(&text, span, label, unit)
            .map(|v| Spanned::new(v, span))
    }

    fn opt_text<T: Value>(
        &mut self,
        el: &Element,
        name: &'static str,
        what: &str,
        unit: &str,
    ) -> Option<Spanned<T>> {
        let c = self.single(el, name, what)?;
        self.text_value(c, what, unit)
    }

    fn document(&mut self, root: &Element) -> Option<Document> {
        if root.name != "Model" {
            let msg = if root.name == "OpenSimDocument" {
                "this is an OpenSim model file (<OpenSimDocument>); model-tool reads its own \
                 <Model> format (see docs/format.md)"
                    .to_string()
            } else {
                format!("root element is <{}>; expected <Model>", root.name)
            };
            self.d.error(root.span, msg);
            return None;
        }
        let what = "<Model>";
        self.check_shape(
            root,
            what,
            &Shape {
                attributes: &["name", "format"],
                children: &[
                    "credits",
                    "gravity",
                    "Bodies",
                    "Joints",
                    "Coordinates",
                    "Constraints",
                    "Muscles",
                    "Protocols",
                ],
            },
            false,
        );
        let name = self.req_attr::<String>(root, "name", what, "");
        let format = self.req_attr::<u32>(root, "format", what, "");
        if let Some(f) = &format
            && f.value != 1
        {
            self.d.error(
                f.span,
                format!(
                    "<Model>: format {} is not supported; this model-tool reads format 1",
                    f.value
                ),
            );
        }
        let credits = self.single(root, "credits", what).map(|c| {
            self.check_shape(
                c,
                "<credits>",
                &Shape {
                    attributes: &[],
                    children: &[],
                },
                true,
            );
            Spanned::new(c.text.trim().to_string(), c.value_span())
        });
        let gravity = self.opt_text::<Vec3>(root, "gravity", what, "m/s²");

        let bodies = match self.req_single(root, "Bodies", what, "the model's bodies") {
            Some(s) => {
                let any_ground = s
                    .children_named("Body")
                    .any(|b| b.attribute("ground").is_some());
                self.section(s, "Body", |r, e| r.body(e, any_ground))
            }
            None => Vec::new(),
        };
        let joints = match self.single(root, "Joints", what) {
            Some(s) => self.section(s, "Joint", |r, e| r.joint(e)),
            None => Vec::new(),
        };
        let coordinates = match self.single(root, "Coordinates", what) {
            Some(s) => self.section(s, "Coordinate", |r, e| r.coordinate(e)),
            None => Vec::new(),
        };
        let constraints = match self.single(root, "Constraints", what) {
            Some(s) => self.section(s, "EllipsoidContact", |r, e| {
                r.ellipsoid_contact(e).map(Constraint::EllipsoidContact)
            }),
            None => Vec::new(),
        };
        let muscles = self
            .single(root, "Muscles", what)
            .map(|s| self.muscle_set(s));
        let protocols = match self.single(root, "Protocols", what) {
            Some(s) => self.section(s, "Protocol", |r, e| r.protocol(e)),
            None => Vec::new(),
        };
        Some(Document {
            name: name.unwrap_or_default(),
            format: format.unwrap_or(Spanned::bare(1)),
            credits,
            gravity,
            bodies,
            joints,
            coordinates,
            constraints,
            muscles,
            protocols,
            at: At(root.span),
        })
    }

    /// A section element holding only `item` children, each read by `read`.
    fn section<T>(
        &mut self,
        el: &Element,
        item: &str,
        mut read: impl FnMut(&mut Self, &Element) -> Option<T>,
    ) -> Vec<T> {
        let what = format!("<{}>", el.name);
        self.check_shape(
            el,
            &what,
            &Shape {
                attributes: &[],
                children: &[item],
            },
            false,
        );
        el.children_named(item)
            .filter_map(|c| read(self, c))
            .collect()
    }

    /// `<Tag name="…">` label for messages, read leniently (the name is checked separately).
    fn label(el: &Element, kind: &str) -> String {
        match el.attribute("name") {
            Some(a) => format!("{kind} '{}'", a.value),
            None => format!("<{}>", el.name),
        }
    }

    /// A body; `any_ground` says whether some body of the file is marked as the ground.
    fn body(&mut self, el: &Element, any_ground: bool) -> Option<Body> {
        let what = Self::label(el, "body");
        self.check_shape(
            el,
            &what,
            &Shape {
                attributes: &["name", "ground"],
                children: &["mass", "mass_center", "inertia", "PointMass", "Marker"],
            },
            false,
        );
        let name = self.req_attr::<String>(el, "name", &what, "");
        let ground = self.attr::<bool>(el, "ground", &what, "");
        let mass = self.opt_text::<f64>(el, "mass", &what, "kg");
        let mass_center = self.opt_text::<Vec3>(el, "mass_center", &what, "m");
        let inertia = self.opt_text::<Inertia>(el, "inertia", &what, "kg·m²");
        let point_masses = el
            .children_named("PointMass")
            .filter_map(|c| self.point_mass(c, &what))
            .collect();
        let markers = el
            .children_named("Marker")
            .filter_map(|c| self.marker(c, &what))
            .collect();
        // The ground is fixed and has no inertia; every other body needs all of it.
        const INERTIAL: [&str; 3] = ["mass", "mass_center", "inertia"];
        match ground.as_ref().map(|g| (g.is_poisoned(), g.value)) {
            Some((true, _)) => {}
            Some((false, true)) => {
                let given: Vec<&Element> = el
                    .children
                    .iter()
                    .filter(|c| INERTIAL.contains(&c.name.as_str()) || c.name == "PointMass")
                    .collect();
                if let Some(first) = given.first() {
                    let names = given
                        .iter()
                        .map(|c| format!("<{}>", c.name))
                        .collect::<Vec<_>>()
                        .join(", ");
                    self.d.error(
                        first.span,
                        format!("{what}: the ground body is fixed and takes no {names}"),
                    );
                }
            }
            _ => {
                let missing: Vec<&str> = INERTIAL
                    .into_iter()
                    .filter(|n| {
                        el.children_named(n).next().is_none()
                            && !self.suggested.contains(&(el.span.start, n.to_string()))
                    })
                    .collect();
                if !missing.is_empty() {
                    let names = missing
                        .iter()
                        .map(|n| format!("<{n}>"))
                        .collect::<Vec<_>>()
                        .join(", ");
                    let hint = if any_ground {
                        "every body but the ground needs mass (kg), mass_center (m) and inertia (kg·m²)"
                    } else {
                        "every body but the ground needs them; if this is the fixed body, mark it ground=\"true\""
                    };
                    self.d
                        .error(el.span, format!("{what}: missing {names}; {hint}"));
                }
            }
        }
        Some(Body {
            name: name?,
            ground,
            mass,
            mass_center,
            inertia,
            point_masses,
            markers,
            at: At(el.span),
        })
    }

    fn point_mass(&mut self, el: &Element, owner: &str) -> Option<PointMass> {
        let what = format!("{owner}: {}", Self::label(el, "point mass"));
        self.check_shape(
            el,
            &what,
            &Shape {
                attributes: &["name", "location", "mass"],
                children: &[],
            },
            false,
        );
        let name = self.req_attr::<String>(el, "name", &what, "");
        let location = self.req_attr::<Vec3>(el, "location", &what, "m");
        let mass = self.req_attr::<f64>(el, "mass", &what, "kg");
        Some(PointMass {
            name: name?,
            location: location.or_poison(),
            mass: mass.or_poison(),
            at: At(el.span),
        })
    }

    fn marker(&mut self, el: &Element, owner: &str) -> Option<Marker> {
        let what = format!("{owner}: {}", Self::label(el, "marker"));
        self.check_shape(
            el,
            &what,
            &Shape {
                attributes: &["name", "location"],
                children: &[],
            },
            false,
        );
        let name = self.req_attr::<String>(el, "name", &what, "");
        let location = self.req_attr::<Vec3>(el, "location", &what, "m");
        Some(Marker {
            name: name?,
            location: location.or_poison(),
            at: At(el.span),
        })
    }

    fn joint(&mut self, el: &Element) -> Option<Joint> {
        let what = Self::label(el, "joint");
        self.check_shape(
            el,
            &what,
            &Shape {
                attributes: &[
                    "name",
                    "parent",
                    "child",
                    "location_in_parent",
                    "orientation_in_parent",
                ],
                children: &["Rotation"],
            },
            false,
        );
        let name = self.req_attr::<String>(el, "name", &what, "");
        let parent = self.req_attr::<String>(el, "parent", &what, "");
        let child = self.req_attr::<String>(el, "child", &what, "");
        let location_in_parent = self.req_attr::<Vec3>(el, "location_in_parent", &what, "m");
        let orientation_in_parent =
            self.attr::<Orientation>(el, "orientation_in_parent", &what, "rad");
        let rotations = el
            .children_named("Rotation")
            .map(|c| {
                let w = format!("{what}: <Rotation>");
                self.check_shape(
                    c,
                    &w,
                    &Shape {
                        attributes: &["coordinate", "axis"],
                        children: &[],
                    },
                    false,
                );
                let coordinate = self.req_attr::<String>(c, "coordinate", &w, "");
                let axis = self.req_attr::<Vec3>(c, "axis", &w, "");
                Rotation {
                    coordinate: coordinate.or_poison(),
                    axis: axis.or_poison(),
                    at: At(c.span),
                }
            })
            .collect();
        Some(Joint {
            name: name?,
            parent: parent.or_poison(),
            child: child.or_poison(),
            location_in_parent: location_in_parent.or_poison(),
            orientation_in_parent,
            rotations,
            at: At(el.span),
        })
    }

    fn coordinate(&mut self, el: &Element) -> Option<Coordinate> {
        let what = Self::label(el, "coordinate");
        self.check_shape(
            el,
            &what,
            &Shape {
                attributes: &["name", "default", "min", "max", "locked"],
                children: &[],
            },
            false,
        );
        let name = self.req_attr::<String>(el, "name", &what, "");
        let default = self.req_attr::<f64>(el, "default", &what, "rad");
        let min = self.req_attr::<f64>(el, "min", &what, "rad");
        let max = self.req_attr::<f64>(el, "max", &what, "rad");
        let locked = self.attr::<bool>(el, "locked", &what, "");
        Some(Coordinate {
            name: name?,
            default: default.or_poison(),
            min: min.or_poison(),
            max: max.or_poison(),
            locked,
            at: At(el.span),
        })
    }

    fn ellipsoid_contact(&mut self, el: &Element) -> Option<EllipsoidContact> {
        let what = Self::label(el, "constraint");
        self.check_shape(
            el,
            &what,
            &Shape {
                attributes: &[
                    "name",
                    "body",
                    "center",
                    "radii",
                    "orientation",
                    "dependent",
                ],
                children: &["Point"],
            },
            false,
        );
        let name = self.req_attr::<String>(el, "name", &what, "");
        let body = self.req_attr::<String>(el, "body", &what, "");
        let center = self.req_attr::<Vec3>(el, "center", &what, "m");
        let radii = self.req_attr::<Vec3>(el, "radii", &what, "m");
        let orientation = self.attr::<Orientation>(el, "orientation", &what, "rad");
        let dependent = self.req_attr::<Vec<String>>(el, "dependent", &what, "");
        let points: Vec<ContactPoint> = el
            .children_named("Point")
            .filter_map(|c| {
                let w = format!("{what}: {}", Self::label(c, "point"));
                self.check_shape(
                    c,
                    &w,
                    &Shape {
                        attributes: &["name", "body", "location"],
                        children: &[],
                    },
                    false,
                );
                let name = self.req_attr::<String>(c, "name", &w, "");
                let body = self.req_attr::<String>(c, "body", &w, "");
                let location = self.req_attr::<Vec3>(c, "location", &w, "m");
                Some(ContactPoint {
                    name: name?,
                    body: body.or_poison(),
                    location: location.or_poison(),
                    at: At(c.span),
                })
            })
            .collect();
        if el.children_named("Point").count() < 2 {
            self.d.error(
                el.span,
                format!("{what}: needs two or more <Point> elements (the constrained points)"),
            );
        }
        Some(EllipsoidContact {
            name: name?,
            body: body.or_poison(),
            center: center.or_poison(),
            radii: radii.or_poison(),
            orientation,
            dependent: dependent.or_poison(),
            points,
            at: At(el.span),
        })
    }

    fn muscle_set(&mut self, el: &Element) -> MuscleSet {
        let what = "<Muscles>";
        self.check_shape(
            el,
            what,
            &Shape {
                attributes: &["max_stress", "curves", "tendon_strain_at_fom", "tendon"],
                children: &["Muscle"],
            },
            false,
        );
        MuscleSet {
            max_stress: self.attr(el, "max_stress", what, "Pa"),
            curves: self.attr(el, "curves", what, ""),
            tendon_strain_at_fom: self.attr(el, "tendon_strain_at_fom", what, ""),
            tendon: self.attr(el, "tendon", what, ""),
            muscles: el
                .children_named("Muscle")
                .filter_map(|c| self.muscle(c))
                .collect(),
            at: At(el.span),
        }
    }

    fn muscle(&mut self, el: &Element) -> Option<Muscle> {
        let what = Self::label(el, "muscle");
        self.check_shape(
            el,
            &what,
            &Shape {
                attributes: &[
                    "name",
                    "max_stress",
                    "curves",
                    "tendon_strain_at_fom",
                    "tendon",
                ],
                children: &[
                    "Origin",
                    "ViaPoint",
                    "Cylinder",
                    "DoubleCylinder",
                    "Sphere",
                    "Stub",
                    "Insertion",
                    "optimal_fiber_length",
                    "tendon_slack_length",
                    "volume",
                    "max_isometric_force",
                    "pennation_angle",
                ],
            },
            false,
        );
        let name = self.req_attr::<String>(el, "name", &what, "");
        let max_stress = self.attr(el, "max_stress", &what, "Pa");
        let curves = self.attr(el, "curves", &what, "");
        let tendon_strain_at_fom = self.attr(el, "tendon_strain_at_fom", &what, "");
        let tendon = self.attr(el, "tendon", &what, "");
        let path = self.path(el, &what);
        let optimal_fiber_length = self.parameter(el, "optimal_fiber_length", &what);
        let tendon_slack_length = self.parameter(el, "tendon_slack_length", &what);
        let volume = self.opt_text::<f64>(el, "volume", &what, "m³");
        let max_isometric_force = self.opt_text::<f64>(el, "max_isometric_force", &what, "N");
        let present = |n: &str| el.children_named(n).next().is_some();
        match (present("volume"), present("max_isometric_force")) {
            (false, false) => self.d.error(
                el.span,
                format!("{what}: missing <volume> (m³) or <max_isometric_force> (N); give one"),
            ),
            (true, true) => self.d.error(
                el.children_named("max_isometric_force")
                    .next()
                    .map_or(el.span, |c| c.span),
                format!("{what}: give <volume> or <max_isometric_force>, not both"),
            ),
            _ => {}
        }
        let pennation_angle = self.opt_text::<f64>(el, "pennation_angle", &what, "rad");
        Some(Muscle {
            name: name?,
            max_stress,
            curves,
            tendon_strain_at_fom,
            tendon,
            path: path?,
            optimal_fiber_length: optimal_fiber_length?,
            tendon_slack_length: tendon_slack_length?,
            volume,
            max_isometric_force,
            pennation_angle,
            at: At(el.span),
        })
    }

    /// The path elements in document order, with the order rules checked.
    fn path(&mut self, el: &Element, what: &str) -> Option<Vec<PathElement>> {
        const PATH: [&str; 7] = [
            "Origin",
            "ViaPoint",
            "Cylinder",
            "DoubleCylinder",
            "Sphere",
            "Stub",
            "Insertion",
        ];
        let nodes: Vec<&Element> = el
            .children
            .iter()
            .filter(|c| PATH.contains(&c.name.as_str()))
            .collect();
        let mut ok = true;
        let count = |n: &str| nodes.iter().filter(|c| c.name == n).count();
        for (end, place) in [("Origin", "first"), ("Insertion", "last")] {
            match count(end) {
                0 => {
                    self.d.error(
                        el.span,
                        format!("{what}: missing <{end}> (the path's {place} point)"),
                    );
                    ok = false;
                }
                1 => {}
                _ => {
                    let extra = nodes
                        .iter()
                        .filter(|c| c.name == end)
                        .nth(1)
                        .expect("counted");
                    self.d.error(
                        extra.span,
                        format!("{what}: more than one <{end}>; a path has one"),
                    );
                    ok = false;
                }
            }
        }
        if let Some(first) = nodes.first()
            && first.name != "Origin"
            && count("Origin") == 1
        {
            self.d.error(
                first.span,
                format!(
                    "{what}: <{}> before <Origin>; the path starts at <Origin>",
                    first.name
                ),
            );
        }
        if let Some(last) = nodes.last()
            && last.name != "Insertion"
            && count("Insertion") == 1
        {
            self.d.error(
                last.span,
                format!(
                    "{what}: <{}> after <Insertion>; the path ends at <Insertion>",
                    last.name
                ),
            );
        }
        let obstacles: Vec<&&Element> = nodes
            .iter()
            .filter(|c| !matches!(c.name.as_str(), "Origin" | "ViaPoint" | "Insertion"))
            .collect();
        if obstacles.len() > 1 {
            self.d.error(
                obstacles[1].span,
                format!(
                    "{what}: a second obstacle <{}>; a path has at most one obstacle set",
                    obstacles[1].name
                ),
            );
        }
        let mut path = Vec::new();
        for node in nodes {
            let element = match node.name.as_str() {
                "Origin" => self.path_point(node, what).map(PathElement::Origin),
                "ViaPoint" => self.path_point(node, what).map(PathElement::ViaPoint),
                "Insertion" => self.path_point(node, what).map(PathElement::Insertion),
                "Cylinder" => self.cylinder(node, what).map(PathElement::Cylinder),
                "DoubleCylinder" => self
                    .double_cylinder(node, what)
                    .map(|d| PathElement::DoubleCylinder(Box::new(d))),
                "Sphere" => self.sphere(node, what).map(PathElement::Sphere),
                "Stub" => self.stub(node, what).map(PathElement::Stub),
                _ => unreachable!("filtered above"),
            };
            match element {
                Some(e) => path.push(e),
                None => ok = false,
            }
        }
        ok.then_some(path)
    }

    fn path_point(&mut self, el: &Element, owner: &str) -> Option<PathPoint> {
        let what = format!("{owner}: <{}>", el.name);
        self.check_shape(
            el,
            &what,
            &Shape {
                attributes: &["body", "location"],
                children: &[],
            },
            false,
        );
        let body = self.req_attr::<String>(el, "body", &what, "");
        let location = self.req_attr::<Vec3>(el, "location", &what, "m");
        Some(PathPoint {
            body: body.or_poison(),
            location: location.or_poison(),
            at: At(el.span),
        })
    }

    fn cylinder(&mut self, el: &Element, owner: &str) -> Option<Cylinder> {
        let what = format!("{owner}: <{}>", el.name);
        self.check_shape(
            el,
            &what,
            &Shape {
                attributes: &[
                    "body",
                    "location",
                    "orientation",
                    "radius",
                    "length",
                    "wrap",
                ],
                children: &[],
            },
            false,
        );
        let body = self.req_attr::<String>(el, "body", &what, "");
        let location = self.req_attr::<Vec3>(el, "location", &what, "m");
        let orientation = self.attr::<Orientation>(el, "orientation", &what, "rad");
        let radius = self.req_attr::<f64>(el, "radius", &what, "m");
        let length = self.attr::<f64>(el, "length", &what, "m");
        let wrap = self.req_attr::<WrapSense>(el, "wrap", &what, "");
        Some(Cylinder {
            body: body.or_poison(),
            location: location.or_poison(),
            orientation,
            radius: radius.or_poison(),
            length,
            wrap: wrap.or_poison(),
            at: At(el.span),
        })
    }

    fn double_cylinder(&mut self, el: &Element, owner: &str) -> Option<DoubleCylinder> {
        let what = format!("{owner}: <DoubleCylinder>");
        self.check_shape(
            el,
            &what,
            &Shape {
                attributes: &[],
                children: &["UCylinder", "VCylinder"],
            },
            false,
        );
        let u = self.req_single(el, "UCylinder", &what, "the first cylinder the path wraps");
        let v = self.req_single(el, "VCylinder", &what, "the second cylinder the path wraps");
        let u = u.and_then(|u| self.cylinder(u, &what));
        let v = v.and_then(|v| self.cylinder(v, &what));
        Some(DoubleCylinder {
            u_cylinder: u?,
            v_cylinder: v?,
            at: At(el.span),
        })
    }

    fn sphere(&mut self, el: &Element, owner: &str) -> Option<Sphere> {
        let what = format!("{owner}: <Sphere>");
        self.check_shape(
            el,
            &what,
            &Shape {
                attributes: &["body", "location", "orientation", "radius"],
                children: &[],
            },
            false,
        );
        let body = self.req_attr::<String>(el, "body", &what, "");
        let location = self.req_attr::<Vec3>(el, "location", &what, "m");
        let orientation = self.attr::<Orientation>(el, "orientation", &what, "rad");
        let radius = self.req_attr::<f64>(el, "radius", &what, "m");
        Some(Sphere {
            body: body.or_poison(),
            location: location.or_poison(),
            orientation,
            radius: radius.or_poison(),
            at: At(el.span),
        })
    }

    fn stub(&mut self, el: &Element, owner: &str) -> Option<Stub> {
        let c = self.cylinder(el, owner)?;
        Some(Stub {
            body: c.body,
            location: c.location,
            orientation: c.orientation,
            radius: c.radius,
            length: c.length,
            wrap: c.wrap,
            at: c.at,
        })
    }

    fn parameter(&mut self, el: &Element, name: &str, what: &str) -> Option<Parameter> {
        let p = self.req_single(el, name, what, "a length in m")?;
        let label = format!("{what}: <{name}>");
        self.check_shape(
            p,
            &label,
            &Shape {
                attributes: &["min", "max"],
                children: &[],
            },
            true,
        );
        let value = self.element_text::<f64>(p, &label, "m");
        let min = self.attr::<f64>(p, "min", &label, "m");
        let max = self.attr::<f64>(p, "max", &label, "m");
        Some(Parameter {
            value: value.or_poison(),
            min,
            max,
            at: At(p.span),
        })
    }

    fn protocol(&mut self, el: &Element) -> Option<Protocol> {
        let what = Self::label(el, "protocol");
        self.check_shape(
            el,
            &what,
            &Shape {
                attributes: &["name", "effort"],
                children: &[
                    "Apparatus",
                    "HumeralAxis",
                    "AxialRotation",
                    "Fixed",
                    "Elevation",
                    "Protraction",
                ],
            },
            false,
        );
        let name = self.req_attr::<String>(el, "name", &what, "");
        let effort = self.req_attr::<Effort>(el, "effort", &what, "");
        let apparatus = self
            .req_single(el, "Apparatus", &what, "where the apparatus holds the arm")
            .map(|c| {
                let w = format!("{what}: <Apparatus>");
                self.check_shape(
                    c,
                    &w,
                    &Shape {
                        attributes: &["body", "location"],
                        children: &[],
                    },
                    false,
                );
                let body = self.req_attr::<String>(c, "body", &w, "");
                let location = self.req_attr::<Vec3>(c, "location", &w, "m");
                Apparatus {
                    body: body.or_poison(),
                    location: location.or_poison(),
                    at: At(c.span),
                }
            });
        let humeral_axis = self
            .req_single(el, "HumeralAxis", &what, "the required humeral direction")
            .map(|c| {
                let w = format!("{what}: <HumeralAxis>");
                self.check_shape(
                    c,
                    &w,
                    &Shape {
                        attributes: &["joint", "direction"],
                        children: &[],
                    },
                    false,
                );
                let joint = self.req_attr::<String>(c, "joint", &w, "");
                let direction = self.req_attr::<Vec3>(c, "direction", &w, "");
                HumeralAxis {
                    joint: joint.or_poison(),
                    direction: direction.or_poison(),
                    at: At(c.span),
                }
            });
        let axial_rotation = self
            .req_single(
                el,
                "AxialRotation",
                &what,
                "the required humeral axial rotation",
            )
            .map(|c| {
                let w = format!("{what}: <AxialRotation>");
                self.check_shape(
                    c,
                    &w,
                    &Shape {
                        attributes: &["medial", "lateral", "reference", "internal_rotation"],
                        children: &[],
                    },
                    false,
                );
                let medial = self.req_attr::<String>(c, "medial", &w, "");
                let lateral = self.req_attr::<String>(c, "lateral", &w, "");
                let reference = self.req_attr::<Vec3>(c, "reference", &w, "");
                let internal_rotation = self.attr::<f64>(c, "internal_rotation", &w, "rad");
                AxialRotation {
                    medial: medial.or_poison(),
                    lateral: lateral.or_poison(),
                    reference: reference.or_poison(),
                    internal_rotation,
                    at: At(c.span),
                }
            });
        let fixed = el
            .children_named("Fixed")
            .map(|c| {
                let w = format!("{what}: <Fixed>");
                self.check_shape(
                    c,
                    &w,
                    &Shape {
                        attributes: &["coordinate", "value"],
                        children: &[],
                    },
                    false,
                );
                let coordinate = self.req_attr::<String>(c, "coordinate", &w, "");
                let value = self.attr::<f64>(c, "value", &w, "rad");
                Fixed {
                    coordinate: coordinate.or_poison(),
                    value,
                    at: At(c.span),
                }
            })
            .collect();
        let elevation = self
            .req_single(el, "Elevation", &what, "the elevation angle measure")
            .and_then(|c| self.angle_measure(c, &what));
        let protraction = self
            .req_single(el, "Protraction", &what, "the protraction angle measure")
            .and_then(|c| self.angle_measure(c, &what));
        Some(Protocol {
            name: name?,
            effort: effort.or_poison(),
            apparatus: apparatus?,
            humeral_axis: humeral_axis?,
            axial_rotation: axial_rotation?,
            fixed,
            elevation: elevation?,
            protraction: protraction?,
            at: At(el.span),
        })
    }

    fn angle_measure(&mut self, el: &Element, owner: &str) -> Option<AngleMeasure> {
        let what = format!("{owner}: <{}>", el.name);
        self.check_shape(
            el,
            &what,
            &Shape {
                attributes: &["from", "to", "zero", "toward", "reference"],
                children: &[],
            },
            false,
        );
        let from = self.req_attr::<String>(el, "from", &what, "");
        let to = self.req_attr::<String>(el, "to", &what, "");
        let zero = self.req_attr::<Vec3>(el, "zero", &what, "");
        let toward = self.req_attr::<Vec3>(el, "toward", &what, "");
        let reference = self.attr::<AngleReference>(el, "reference", &what, "");
        Some(AngleMeasure {
            from: from.or_poison(),
            to: to.or_poison(),
            zero: zero.or_poison(),
            toward: toward.or_poison(),
            reference,
            at: At(el.span),
        })
    }
}
