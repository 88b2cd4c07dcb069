//! Joints and coordinates: `<Joint>` with its `<Rotation>`s, `<Coordinate>`.

use super::{Reader, Shape};
use crate::format::document::*;
use crate::format::spanned::{At, OrPoison};
use crate::format::xml::Element;

impl Reader<'_> {
    pub(super) fn joint(&mut self, el: &Element) -> Option<Joint> {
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

    pub(super) fn coordinate(&mut self, el: &Element) -> Option<Coordinate> {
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
}
