//! Exercise protocols: `<Protocol>` and its parts.

use super::{Reader, Shape};
use crate::format::document::*;
use crate::format::spanned::{At, OrPoison};
use crate::format::xml::Element;

impl Reader<'_> {
    pub(super) fn protocol(&mut self, el: &Element) -> Option<Protocol> {
        let what = Self::label(el, "protocol");
        self.check_shape(
            el,
            &what,
            &Shape {
                attributes: &["name", "effort", "method"],
                children: &[
                    "Apparatus",
                    "HumeralAxis",
                    "AxialRotation",
                    "Fixed",
                    "Stabilised",
                    "Elevation",
                    "Protraction",
                ],
            },
            false,
        );
        let name = self.req_attr::<String>(el, "name", &what, "");
        let effort = self.req_attr::<Effort>(el, "effort", &what, "");
        let method = self.attr::<Method>(el, "method", &what, "");
        let apparatus = self
            .req_single(el, "Apparatus", &what, "where the apparatus holds the arm")
            .map(|c| self.apparatus(c, &what));
        let humeral_axis = self
            .req_single(el, "HumeralAxis", &what, "the required humeral direction")
            .map(|c| self.humeral_axis(c, &what));
        let axial_rotation = self
            .req_single(
                el,
                "AxialRotation",
                &what,
                "the required humeral axial rotation",
            )
            .map(|c| self.axial_rotation(c, &what));
        let fixed = el
            .children_named("Fixed")
            .map(|c| self.fixed(c, &what))
            .collect();
        let stabilised = el
            .children_named("Stabilised")
            .map(|c| self.stabilised(c, &what))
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
            method,
            apparatus: apparatus?,
            humeral_axis: humeral_axis?,
            axial_rotation: axial_rotation?,
            fixed,
            stabilised,
            elevation: elevation?,
            protraction: protraction?,
            at: At(el.span),
        })
    }

    /// `<Apparatus body location>`: where the apparatus holds the arm.
    fn apparatus(&mut self, c: &Element, owner: &str) -> Apparatus {
        let w = format!("{owner}: <Apparatus>");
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
    }

    /// `<HumeralAxis joint direction>`: the required humeral direction.
    fn humeral_axis(&mut self, c: &Element, owner: &str) -> HumeralAxis {
        let w = format!("{owner}: <HumeralAxis>");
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
    }

    /// `<AxialRotation medial lateral reference internal_rotation>`: the required humeral axial
    /// rotation.
    fn axial_rotation(&mut self, c: &Element, owner: &str) -> AxialRotation {
        let w = format!("{owner}: <AxialRotation>");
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
    }

    /// `<Fixed coordinate value>`: a coordinate the protocol holds.
    fn fixed(&mut self, c: &Element, owner: &str) -> Fixed {
        let w = format!("{owner}: <Fixed>");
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
    }

    /// `<Stabilised joint>`: a joint the static method holds by reactions.
    fn stabilised(&mut self, c: &Element, owner: &str) -> Stabilised {
        let w = format!("{owner}: <Stabilised>");
        self.check_shape(
            c,
            &w,
            &Shape {
                attributes: &["joint"],
                children: &[],
            },
            false,
        );
        let joint = self.req_attr::<String>(c, "joint", &w, "");
        Stabilised {
            joint: joint.or_poison(),
            at: At(c.span),
        }
    }

    pub(super) fn angle_measure(&mut self, el: &Element, owner: &str) -> Option<AngleMeasure> {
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
