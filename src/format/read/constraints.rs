//! Constraints: `<EllipsoidContact>` with its `<Point>`s.

use super::{Reader, Shape};
use crate::format::document::*;
use crate::format::spanned::{At, OrPoison};
use crate::format::xml::Element;

impl Reader<'_> {
    pub(super) fn ellipsoid_contact(&mut self, el: &Element) -> Option<EllipsoidContact> {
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
}
