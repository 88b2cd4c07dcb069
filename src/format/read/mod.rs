//! Reading a model file: XML text → [`Document`], reporting every problem it can find.
//!
//! Shape rules live here (which elements and attributes exist, which are required, how values
//! are written); rules about meaning (names that must resolve, ranges, the joint tree) live in
//! `crate::model`. An element with a problem is still read as far as possible so that later
//! problems are reported too.

use super::document::*;
use super::spanned::{At, Spanned};
use super::value::Value;
use super::xml::{self, Element};
use crate::diagnostic::{Diagnostics, Span, expected_one_of, suggestion};
use std::collections::HashSet;

mod bodies;
mod constraints;
mod joints;
mod muscles;
mod protocols;

/// The two attributes by which a model names its XML Schema (`schemas/model.xsd`), root only.
const XMLNS_XSI: &str = "xmlns:xsi";
const XSI_SCHEMA_LOCATION: &str = "xsi:noNamespaceSchemaLocation";
const XSI_NAMESPACE: &str = "http://www.w3.org/2001/XMLSchema-instance";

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
    /// `None` when `name` is one of `known`; else what to say: that it is one of `other`
    /// (`other_kind` says what that makes it), or the names it could be (a close one remembered as suggested, so a
    /// missing required part of that name is not reported again).
    fn unknown(
        &mut self,
        el: &Element,
        name: &str,
        known: &[&str],
        other: &[&str],
        other_kind: &str,
    ) -> Option<String> {
        if known.contains(&name) {
            return None;
        }
        if other.contains(&name) {
            return Some(format!("`{name}` {other_kind}"));
        }
        if let Some(s) = suggestion(name, known.iter().copied()) {
            self.suggested.insert((el.span.start, s.to_string()));
        }
        Some(expected_one_of(name, known))
    }

    /// Reports unknown attributes and children (with suggestions), and text where none belongs.
    fn check_shape(&mut self, el: &Element, what: &str, shape: &Shape, text_allowed: bool) {
        for a in &el.attributes {
            if let Some(hint) = self.unknown(
                el,
                &a.name,
                shape.attributes,
                shape.children,
                "is a child element here, not an attribute",
            ) {
                self.d.error(
                    a.name_span,
                    format!("{what}: unknown attribute `{}`; {hint}", a.name),
                );
            }
        }
        for c in &el.children {
            if let Some(hint) = self.unknown(
                el,
                &c.name,
                shape.children,
                shape.attributes,
                "is an attribute here, not a child element",
            ) {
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
                "this is an OpenSim model file (<OpenSimDocument>), not a model-tool model; \
                 convert it with `model-tool import FILE.osim -o MODEL.xml` (docs/format.md)"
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
                attributes: &["name", "format", XMLNS_XSI, XSI_SCHEMA_LOCATION],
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
        self.schema_location(root);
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

    /// The root may name its XML Schema for editors: `xmlns:xsi` bound to the XML Schema
    /// instance namespace, and `xsi:noNamespaceSchemaLocation` (only with that binding).
    fn schema_location(&mut self, root: &Element) {
        let binding = root.attribute(XMLNS_XSI);
        if let Some(b) = binding
            && b.value != XSI_NAMESPACE
        {
            self.d.error(
                b.value_span,
                format!(
                    "<Model>: `{XMLNS_XSI}` must be `{XSI_NAMESPACE}` (the XML Schema instance namespace); found `{}`",
                    b.value
                ),
            );
        }
        if let Some(location) = root.attribute(XSI_SCHEMA_LOCATION)
            && binding.is_none()
        {
            self.d.error(
                location.name_span,
                format!(
                    "<Model>: `{XSI_SCHEMA_LOCATION}` needs `{XMLNS_XSI}=\"{XSI_NAMESPACE}\"` on the same element"
                ),
            );
        }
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
}
