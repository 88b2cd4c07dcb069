//! Writing a whole [`Document`] as XML (two-space indentation, one element per line).
//!
//! Numbers are written in their shortest form that reads back to the same f64, so
//! read → write → read gives an equal document. For changing a few values in a file a person
//! wrote, use `patch` instead: it keeps every other byte.

use super::document::*;
use super::spanned::Spanned;
use std::fmt::Write;

/// The shortest text that parses back to exactly `x`: plain decimals, or the exponent form for
/// magnitudes below 1e-3 or from 1e7 up when that is shorter (`1e-12`, not twelve zeros;
/// `3.9760000000000006e-5`, not `0.0000397…`; but `330000`, not `3.3e5`).
pub fn format_number(x: f64) -> String {
    let plain = format!("{x}");
    let a = x.abs();
    if a != 0.0 && !(1e-3..1e7).contains(&a) {
        let exponent = format!("{x:e}");
        if exponent.len() < plain.len() {
            return exponent;
        }
    }
    plain
}

/// `s` as XML (or HTML) text or attribute value: the five special characters as entities, and
/// newlines and tabs as character references.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Attribute-value normalisation would turn these into spaces on read.
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            '\t' => out.push_str("&#9;"),
            c => out.push(c),
        }
    }
    out
}

/// Text of one value as it appears in the file.
pub trait ToText {
    fn to_text(&self) -> String;
}

impl ToText for f64 {
    fn to_text(&self) -> String {
        format_number(*self)
    }
}
impl ToText for u32 {
    fn to_text(&self) -> String {
        self.to_string()
    }
}
impl ToText for bool {
    fn to_text(&self) -> String {
        self.to_string()
    }
}
impl ToText for String {
    fn to_text(&self) -> String {
        self.clone()
    }
}
impl ToText for Vec<String> {
    fn to_text(&self) -> String {
        self.join(" ")
    }
}
impl<const N: usize> ToText for [f64; N] {
    fn to_text(&self) -> String {
        self.iter()
            .map(|&x| format_number(x))
            .collect::<Vec<_>>()
            .join(" ")
    }
}
macro_rules! keyword_text {
    ($($ty:ty),+) => { $(impl ToText for $ty { fn to_text(&self) -> String { self.name().to_string() } })+ };
}
keyword_text!(
    CurveSet,
    TendonModel,
    WrapSense,
    Effort,
    Method,
    AngleReference
);

/// A start tag being built: attributes in order, then closed as empty or with children.
struct Tag {
    text: String,
}

impl Tag {
    fn new(name: &str) -> Self {
        Tag {
            text: format!("<{name}"),
        }
    }
    fn attr<T: ToText>(mut self, name: &str, v: &Spanned<T>) -> Self {
        let _ = write!(self.text, " {name}=\"{}\"", escape(&v.to_text()));
        self
    }
    fn opt<T: ToText>(self, name: &str, v: &Option<Spanned<T>>) -> Self {
        match v {
            Some(v) => self.attr(name, v),
            None => self,
        }
    }
}

struct Out {
    text: String,
    depth: usize,
}

impl Out {
    fn line(&mut self, s: &str) {
        for _ in 0..self.depth {
            self.text.push_str("  ");
        }
        self.text.push_str(s);
        self.text.push('\n');
    }
    fn empty(&mut self, tag: Tag) {
        self.line(&format!("{}/>", tag.text));
    }
    fn open(&mut self, tag: Tag) {
        self.line(&format!("{}>", tag.text));
        self.depth += 1;
    }
    fn close(&mut self, name: &str) {
        self.depth -= 1;
        self.line(&format!("</{name}>"));
    }
    fn value<T: ToText>(&mut self, tag: Tag, name: &str, v: &Spanned<T>) {
        self.line(&format!("{}>{}</{name}>", tag.text, escape(&v.to_text())));
    }
    fn opt_value<T: ToText>(&mut self, name: &str, v: &Option<Spanned<T>>) {
        if let Some(v) = v {
            self.value(Tag::new(name), name, v);
        }
    }
    /// A section such as `<Bodies>`; omitted when empty unless `always`.
    fn section<T>(
        &mut self,
        name: &str,
        items: &[T],
        always: bool,
        mut each: impl FnMut(&mut Self, &T),
    ) {
        if items.is_empty() {
            if always {
                self.empty(Tag::new(name));
            }
            return;
        }
        self.open(Tag::new(name));
        for item in items {
            each(self, item);
        }
        self.close(name);
    }
}

/// The whole document as XML text, with an XML declaration.
pub fn write_document(doc: &Document) -> String {
    let mut o = Out {
        text: "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n".into(),
        depth: 0,
    };
    o.open(
        Tag::new("Model")
            .attr("name", &doc.name)
            .attr("format", &doc.format),
    );
    o.opt_value("credits", &doc.credits);
    o.opt_value("gravity", &doc.gravity);
    o.section("Bodies", &doc.bodies, true, write_body);
    o.section("Joints", &doc.joints, false, write_joint);
    o.section("Coordinates", &doc.coordinates, false, |o, c| {
        o.empty(
            Tag::new("Coordinate")
                .attr("name", &c.name)
                .attr("default", &c.default)
                .attr("min", &c.min)
                .attr("max", &c.max)
                .opt("locked", &c.locked),
        )
    });
    o.section("Constraints", &doc.constraints, false, |o, c| match c {
        Constraint::EllipsoidContact(e) => write_ellipsoid_contact(o, e),
    });
    if let Some(m) = &doc.muscles {
        let tag = Tag::new("Muscles")
            .opt("max_stress", &m.max_stress)
            .opt("curves", &m.curves)
            .opt("tendon_strain_at_fom", &m.tendon_strain_at_fom)
            .opt("tendon", &m.tendon);
        if m.muscles.is_empty() {
            o.empty(tag);
        } else {
            o.open(tag);
            for muscle in &m.muscles {
                write_muscle(&mut o, muscle);
            }
            o.close("Muscles");
        }
    }
    o.section("Protocols", &doc.protocols, false, write_protocol);
    o.close("Model");
    o.text
}

fn write_body(o: &mut Out, b: &Body) {
    let tag = Tag::new("Body")
        .attr("name", &b.name)
        .opt("ground", &b.ground);
    if b.mass.is_none()
        && b.mass_center.is_none()
        && b.inertia.is_none()
        && b.point_masses.is_empty()
        && b.markers.is_empty()
        && b.outlines.is_empty()
    {
        return o.empty(tag);
    }
    o.open(tag);
    o.opt_value("mass", &b.mass);
    o.opt_value("mass_center", &b.mass_center);
    o.opt_value("inertia", &b.inertia);
    for p in &b.point_masses {
        o.empty(
            Tag::new("PointMass")
                .attr("name", &p.name)
                .attr("location", &p.location)
                .attr("mass", &p.mass),
        );
    }
    for m in &b.markers {
        o.empty(
            Tag::new("Marker")
                .attr("name", &m.name)
                .attr("location", &m.location),
        );
    }
    for l in &b.outlines {
        o.empty(Tag::new("Outline").attr("markers", &l.markers));
    }
    o.close("Body");
}

fn write_joint(o: &mut Out, j: &Joint) {
    let tag = Tag::new("Joint")
        .attr("name", &j.name)
        .attr("parent", &j.parent)
        .attr("child", &j.child)
        .attr("location_in_parent", &j.location_in_parent)
        .opt("orientation_in_parent", &j.orientation_in_parent);
    if j.rotations.is_empty() {
        return o.empty(tag);
    }
    o.open(tag);
    for r in &j.rotations {
        o.empty(
            Tag::new("Rotation")
                .attr("coordinate", &r.coordinate)
                .attr("axis", &r.axis),
        );
    }
    o.close("Joint");
}

fn write_ellipsoid_contact(o: &mut Out, e: &EllipsoidContact) {
    let tag = Tag::new("EllipsoidContact")
        .attr("name", &e.name)
        .attr("body", &e.body)
        .attr("center", &e.center)
        .attr("radii", &e.radii)
        .opt("orientation", &e.orientation)
        .attr("dependent", &e.dependent);
    if e.points.is_empty() {
        return o.empty(tag);
    }
    o.open(tag);
    for p in &e.points {
        o.empty(
            Tag::new("Point")
                .attr("name", &p.name)
                .attr("body", &p.body)
                .attr("location", &p.location),
        );
    }
    o.close("EllipsoidContact");
}

fn cylinder_tag(name: &str, c: &Cylinder) -> Tag {
    Tag::new(name)
        .attr("body", &c.body)
        .attr("location", &c.location)
        .opt("orientation", &c.orientation)
        .attr("radius", &c.radius)
        .opt("length", &c.length)
        .attr("wrap", &c.wrap)
}

fn write_muscle(o: &mut Out, m: &Muscle) {
    o.open(
        Tag::new("Muscle")
            .attr("name", &m.name)
            .opt("max_stress", &m.max_stress)
            .opt("curves", &m.curves)
            .opt("tendon_strain_at_fom", &m.tendon_strain_at_fom)
            .opt("tendon", &m.tendon),
    );
    for e in &m.path {
        match e {
            PathElement::Origin(p) | PathElement::ViaPoint(p) | PathElement::Insertion(p) => o
                .empty(
                    Tag::new(e.element_name())
                        .attr("body", &p.body)
                        .attr("location", &p.location),
                ),
            PathElement::Cylinder(c) => o.empty(cylinder_tag("Cylinder", c)),
            PathElement::DoubleCylinder(d) => {
                o.open(Tag::new("DoubleCylinder"));
                o.empty(cylinder_tag("UCylinder", &d.u_cylinder));
                o.empty(cylinder_tag("VCylinder", &d.v_cylinder));
                o.close("DoubleCylinder");
            }
            PathElement::Sphere(s) => o.empty(
                Tag::new("Sphere")
                    .attr("body", &s.body)
                    .attr("location", &s.location)
                    .opt("orientation", &s.orientation)
                    .attr("radius", &s.radius),
            ),
            PathElement::Stub(s) => o.empty(
                Tag::new("Stub")
                    .attr("body", &s.body)
                    .attr("location", &s.location)
                    .opt("orientation", &s.orientation)
                    .attr("radius", &s.radius)
                    .opt("length", &s.length)
                    .attr("wrap", &s.wrap),
            ),
        }
    }
    for (name, p) in [
        ("optimal_fiber_length", &m.optimal_fiber_length),
        ("tendon_slack_length", &m.tendon_slack_length),
    ] {
        o.value(
            Tag::new(name).opt("min", &p.min).opt("max", &p.max),
            name,
            &p.value,
        );
    }
    o.opt_value("volume", &m.volume);
    o.opt_value("max_isometric_force", &m.max_isometric_force);
    o.opt_value("pennation_angle", &m.pennation_angle);
    o.close("Muscle");
}

fn write_protocol(o: &mut Out, p: &Protocol) {
    o.open(
        Tag::new("Protocol")
            .attr("name", &p.name)
            .attr("effort", &p.effort)
            .opt("method", &p.method),
    );
    o.empty(
        Tag::new("Apparatus")
            .attr("body", &p.apparatus.body)
            .attr("location", &p.apparatus.location),
    );
    o.empty(
        Tag::new("HumeralAxis")
            .attr("joint", &p.humeral_axis.joint)
            .attr("direction", &p.humeral_axis.direction),
    );
    let a = &p.axial_rotation;
    o.empty(
        Tag::new("AxialRotation")
            .attr("medial", &a.medial)
            .attr("lateral", &a.lateral)
            .attr("reference", &a.reference)
            .opt("internal_rotation", &a.internal_rotation),
    );
    for f in &p.fixed {
        o.empty(
            Tag::new("Fixed")
                .attr("coordinate", &f.coordinate)
                .opt("value", &f.value),
        );
    }
    for s in &p.stabilised {
        o.empty(Tag::new("Stabilised").attr("joint", &s.joint));
    }
    for (name, m) in [("Elevation", &p.elevation), ("Protraction", &p.protraction)] {
        o.empty(
            Tag::new(name)
                .attr("from", &m.from)
                .attr("to", &m.to)
                .attr("zero", &m.zero)
                .attr("toward", &m.toward)
                .opt("reference", &m.reference),
        );
    }
    o.close("Protocol");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_exactly_and_stay_short() {
        for x in [
            0.0,
            -0.0,
            1.0,
            0.1,
            1.0 / 3.0,
            206.0,
            1e-12,
            1e300,
            5e-324,
            123456.789,
            -2.5e-7,
            1e16,
        ] {
            let s = format_number(x);
            assert_eq!(
                s.parse::<f64>().unwrap().to_bits(),
                x.to_bits(),
                "{x} -> {s}"
            );
            assert!(s.len() <= 24, "{s}");
        }
        assert_eq!(format_number(0.30000000000000004), "0.30000000000000004");
        assert_eq!(format_number(1e-12), "1e-12");
        assert_eq!(format_number(206.0), "206");
        assert_eq!(
            format_number(3.9760000000000006e-5),
            "3.9760000000000006e-5"
        );
        assert_eq!(format_number(0.0001), "1e-4");
        assert_eq!(format_number(330000.0), "330000");
        assert_eq!(format_number(0.0048), "0.0048");
        assert_eq!(format_number(0.2343), "0.2343");
    }
}
