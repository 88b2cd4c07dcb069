//! Bodies and markers.

use super::{Importer, child, frame_body, name_of, objects, s, text};
use crate::format::document::*;
use crate::format::spanned::At;
use crate::format::xml::Element;

impl Importer {
    /// A body, its inertia read as OpenSim's matrix elements (flipped, with a warning, where only
    /// the other sign convention makes it valid); its wrap objects go to `wraps`.
    pub(super) fn body(&mut self, b: &Element, wraps: &mut Vec<(String, Element)>) -> Body {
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
        Body {
            name: s(name),
            ground: None,
            mass: Some(s(mass)),
            mass_center: Some(s(com)),
            inertia: Some(s(inertia)),
            point_masses: vec![],
            markers: vec![],
            outlines: vec![],
            at: At(b.span),
        }
    }

    /// The markers, each onto its (imported) body.
    pub(super) fn markers(
        &mut self,
        model: &Element,
        bodies: &mut [Body],
        rename: &dyn Fn(&str) -> String,
    ) {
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
    }
}
