//! Muscles: the path points, one wrap object, and the Hill-type parameters (volume = F0·Lom/σ).

use super::{Importer, child, frame_body, name_of, objects, s, text};
use crate::format::document::*;
use crate::format::spanned::At;
use crate::format::xml::Element;
use crate::model::DEFAULT_MAX_STRESS;

impl Importer {
    pub(super) fn muscle(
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
        let points = self.path_points(path, &what, rename);
        if points.len() < 2 {
            self.warn(
                f,
                format!("{what}: fewer than two fixed path points; not imported"),
            );
            return None;
        }
        let mut path_elements: Vec<PathElement> = Vec::new();
        let n = points.len();
        let mut obstacle = self.obstacle(path, &name, wraps, rename);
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
        if lst <= 0.0 {
            let at = child(f, "tendon_slack_length").unwrap_or(f);
            self.warn(at, format!("{what}: tendon_slack_length is {lst}; imported as it is, but the model will not validate until it is positive (a tendon slack length in m)"));
        }
        let pennation: f64 = self
            .numbers(f, "pennation_angle_at_optimal", &what)
            .unwrap_or(0.0);
        self.unsupported_muscle_parts(f, &what);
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

    /// A muscle's fixed path points, on their (imported) bodies; others are warnings.
    fn path_points(
        &mut self,
        path: &Element,
        what: &str,
        rename: &dyn Fn(&str) -> String,
    ) -> Vec<PathPoint> {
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
            let location: Option<[f64; 3]> = self.numbers(p, "location", what);
            if let (Some(body), Some(location)) = (body, location) {
                points.push(PathPoint {
                    body: s(body),
                    location: s(location),
                    at: At(p.span),
                });
            }
        }
        points
    }

    /// A muscle's one wrap object, as a cylinder or sphere before its insertion; a second one,
    /// a missing one or another kind is a warning.
    fn obstacle(
        &mut self,
        path: &Element,
        name: &str,
        wraps: &[(String, Element)],
        rename: &dyn Fn(&str) -> String,
    ) -> Option<PathElement> {
        let what = format!("muscle '{name}'");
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
                    self.quadrants.push((name.to_string(), text(w, "quadrant").unwrap_or("all").to_string()));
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
        obstacle
    }

    /// A warning for a muscle that is not a Thelen2003Muscle, naming its properties that are not
    /// imported.
    fn unsupported_muscle_parts(&mut self, f: &Element, what: &str) {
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
    }
}
