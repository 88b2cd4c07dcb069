//! Bodies: `<Body>` with its `<PointMass>`es, `<Marker>`s and `<Outline>`s.

use super::{Reader, Shape};
use crate::format::document::*;
use crate::format::spanned::{At, OrPoison};
use crate::format::xml::Element;

impl Reader<'_> {
    /// A body; `any_ground` says whether some body of the file is marked as the ground.
    pub(super) fn body(&mut self, el: &Element, any_ground: bool) -> Option<Body> {
        let what = Self::label(el, "body");
        self.check_shape(
            el,
            &what,
            &Shape {
                attributes: &["name", "ground"],
                children: &[
                    "mass",
                    "mass_center",
                    "inertia",
                    "PointMass",
                    "Marker",
                    "Outline",
                ],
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
        let outlines = el
            .children_named("Outline")
            .filter_map(|c| self.outline(c, &what))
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
            outlines,
            at: At(el.span),
        })
    }

    pub(super) fn point_mass(&mut self, el: &Element, owner: &str) -> Option<PointMass> {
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

    pub(super) fn marker(&mut self, el: &Element, owner: &str) -> Option<Marker> {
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

    pub(super) fn outline(&mut self, el: &Element, owner: &str) -> Option<Outline> {
        let what = format!("{owner}: outline");
        self.check_shape(
            el,
            &what,
            &Shape {
                attributes: &["markers"],
                children: &[],
            },
            false,
        );
        let markers = self.req_attr::<Vec<String>>(el, "markers", &what, "");
        Some(Outline {
            markers: markers?,
            at: At(el.span),
        })
    }
}
