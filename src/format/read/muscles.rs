//! Muscles and their paths: `<Muscles>`, `<Muscle>`, the path points and obstacles, the fitted parameters.

use super::{Reader, Shape};
use crate::format::document::*;
use crate::format::spanned::{At, OrPoison};
use crate::format::xml::Element;

impl Reader<'_> {
    pub(super) fn muscle_set(&mut self, el: &Element) -> MuscleSet {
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

    pub(super) fn muscle(&mut self, el: &Element) -> Option<Muscle> {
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
    pub(super) fn path(&mut self, el: &Element, what: &str) -> Option<Vec<PathElement>> {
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

    pub(super) fn path_point(&mut self, el: &Element, owner: &str) -> Option<PathPoint> {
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

    pub(super) fn cylinder(&mut self, el: &Element, owner: &str) -> Option<Cylinder> {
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

    pub(super) fn double_cylinder(&mut self, el: &Element, owner: &str) -> Option<DoubleCylinder> {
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

    pub(super) fn sphere(&mut self, el: &Element, owner: &str) -> Option<Sphere> {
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

    pub(super) fn stub(&mut self, el: &Element, owner: &str) -> Option<Stub> {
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

    pub(super) fn parameter(&mut self, el: &Element, name: &str, what: &str) -> Option<Parameter> {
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
}
