//! Joints and coordinates: CustomJoint rotations, PinJoints and WeldJoints; chains through
//! massless bodies collapsed into one joint; the choice of the ground.

use super::{GROUND, ImportOptions, Importer, Joint, child, frame_body, name_of, s, text};
use crate::diagnostic::Span;
use crate::format::document::*;
use crate::format::spanned::{At, Spanned};
use crate::format::value::parse_number;
use crate::format::xml::Element;

impl Importer {
    fn frame(&mut self, joint: &Element, socket: &str) -> Option<(String, [f64; 3], [f64; 3])> {
        let frame_name = text(joint, socket)?.to_string();
        let frames = child(joint, "frames")
            .map(|f| f.children.iter().collect::<Vec<_>>())
            .unwrap_or_default();
        match frames.iter().find(|f| name_of(f) == frame_name) {
            Some(f) => {
                let body = text(f, "socket_parent").and_then(frame_body)?;
                let t: [f64; 3] = self.numbers(f, "translation", "frame").unwrap_or_default();
                let o: [f64; 3] = self.numbers(f, "orientation", "frame").unwrap_or_default();
                Some((body, t, o))
            }
            None => Some((frame_body(&frame_name)?, [0.0; 3], [0.0; 3])),
        }
    }

    pub(super) fn joint(
        &mut self,
        j: &Element,
        coordinates: &mut Vec<Coordinate>,
    ) -> Option<Joint> {
        let name = name_of(j);
        let what = format!("joint '{name}'");
        // The joint type first: what an unsupported joint loses is said before anything else.
        if !matches!(j.name.as_str(), "CustomJoint" | "PinJoint" | "WeldJoint") {
            self.unsupported_joint(j, &what);
            return None;
        }
        let (parent, location, orientation) = self.frame(j, "socket_parent_frame")?;
        let (child_body, ct, co) = self.frame(j, "socket_child_frame")?;
        if ct != [0.0; 3] || co != [0.0; 3] {
            let lost = self.declared_coordinates(j);
            self.warn(j, format!("{what}: an offset on the child side has no counterpart (the child frame is the joint centre); joint not imported, so '{child_body}' is not attached to '{parent}' and {lost}"));
            return None;
        }
        let mut declared = Vec::new();
        for c in child(j, "coordinates")
            .map(|c| c.children.iter().collect::<Vec<_>>())
            .unwrap_or_default()
        {
            declared.push(name_of(c));
            coordinates.push(self.coordinate(c));
        }
        let mut rotations = Vec::new();
        match j.name.as_str() {
            "CustomJoint" => rotations = self.custom_rotations(j, &what, coordinates),
            "PinJoint" => {
                if let Some(c) = coordinates.last() {
                    rotations.push((c.name.value.clone(), [0.0, 0.0, 1.0]));
                }
            }
            _ => {}
        }
        Some(Joint {
            name,
            parent,
            child: child_body,
            location,
            orientation,
            rotations,
            coordinates: declared,
            span: j.span,
        })
    }

    /// A CustomJoint's rotations (coordinate, axis), in order; a translation drops its
    /// coordinate, a coupling function is imported as the coordinate itself, each with a warning.
    fn custom_rotations(
        &mut self,
        j: &Element,
        what: &str,
        coordinates: &mut Vec<Coordinate>,
    ) -> Vec<(String, [f64; 3])> {
        let mut rotations = Vec::new();
        for ta in child(j, "SpatialTransform")
            .map(|t| t.children.iter().collect::<Vec<_>>())
            .unwrap_or_default()
        {
            let axis_name = name_of(ta);
            let coord = text(ta, "coordinates").unwrap_or("").to_string();
            let axis: [f64; 3] = self.numbers(ta, "axis", what).unwrap_or_default();
            let function = ta
                .children
                .iter()
                .find(|c| !matches!(c.name.as_str(), "axis" | "coordinates"));
            let linear_identity = function.is_some_and(|f| {
                f.name == "LinearFunction"
                    && text(f, "coefficients")
                        .map(|c| c.split_ascii_whitespace().collect::<Vec<_>>())
                        == Some(vec!["1", "0"])
            });
            let constant_zero = function.is_none_or(|f| {
                f.name == "Constant"
                    && text(f, "value").and_then(|v| parse_number(v).ok()) == Some(0.0)
            });
            if coord.is_empty() {
                if !constant_zero {
                    self.warn(ta, format!("{what}: {axis_name} is a non-zero constant or function of no coordinate; not imported"));
                }
                continue;
            }
            if axis_name.starts_with("translation") {
                self.warn(ta, format!("{what}: translation '{axis_name}' driven by '{coord}' has no counterpart (rotations only); not imported"));
                coordinates.retain(|c| *c.name != coord);
                continue;
            }
            if !linear_identity {
                self.warn(ta, format!("{what}: {axis_name} is not the coordinate itself (a coupling function); imported as q = '{coord}'"));
            }
            rotations.push((coord, axis));
        }
        rotations
    }
    /// A joint of a type the format has no counterpart for: a warning naming the type, the bodies
    /// it joined and the coordinates lost with it.
    fn unsupported_joint(&mut self, j: &Element, what: &str) {
        let body = |r: &mut Self, socket: &str| {
            r.frame(j, socket).map_or_else(
                || "?".to_string(),
                |(b, _, _)| b.trim_start_matches('\u{0}').to_string(),
            )
        };
        let (parent, child_body) = (
            body(self, "socket_parent_frame"),
            body(self, "socket_child_frame"),
        );
        let lost = self.declared_coordinates(j);
        self.warn(
            j,
            format!(
                "{what}: a <{}> has no counterpart (CustomJoint, PinJoint and WeldJoint are imported); not imported, so '{child_body}' is not attached to '{parent}' and {lost}",
                j.name
            ),
        );
    }

    /// The coordinates a joint declares, in words, for a warning that they are lost.
    fn declared_coordinates(&self, j: &Element) -> String {
        let names: Vec<String> = child(j, "coordinates")
            .map(|c| {
                c.children
                    .iter()
                    .map(|c| format!("'{}'", name_of(c)))
                    .collect()
            })
            .unwrap_or_default();
        match names.len() {
            0 => "it has no coordinates".to_string(),
            1 => format!("its coordinate {} is lost", names[0]),
            _ => format!("its coordinates {} are lost", names.join(", ")),
        }
    }

    /// One coordinate: its default and range, each spanned where the file has it.
    fn coordinate(&mut self, c: &Element) -> Coordinate {
        let cname = name_of(c);
        let default: f64 = self
            .numbers(c, "default_value", &format!("coordinate '{cname}'"))
            .unwrap_or(0.0);
        // Each value spanned where the .osim file has it, so later checks point there.
        let at = |name: &str| child(c, name).map_or(Span::at(0), |e| e.value_span());
        let (min, max) = child(c, "range")
            .and_then(|r| self.range(r, &cname))
            .unwrap_or((default, default));
        let locked = text(c, "locked") == Some("true");
        Coordinate {
            name: s(cname),
            default: Spanned::new(default, at("default_value")),
            min: Spanned::new(min, at("range")),
            max: Spanned::new(max, at("range")),
            locked: locked.then(|| s(true)),
            at: At(c.span),
        }
    }

    /// Merges joint chains through massless bodies that carry nothing (DAS3's `clavicle_1`,
    /// `clavicle_2`, …) into one joint with the rotations in order.
    pub(super) fn collapse(
        &mut self,
        bodies: &mut Vec<Body>,
        joints: &mut Vec<Joint>,
        muscles: &[Muscle],
    ) {
        loop {
            let carries = |name: &str, bodies: &[Body]| {
                bodies
                    .iter()
                    .any(|b| *b.name == name && !b.markers.is_empty())
                    || muscles.iter().any(|m| {
                        m.path.iter().any(|e| match e {
                            PathElement::Origin(p)
                            | PathElement::ViaPoint(p)
                            | PathElement::Insertion(p) => *p.body == name,
                            PathElement::Cylinder(c) => *c.body == name,
                            PathElement::Sphere(sp) => *sp.body == name,
                            _ => false,
                        })
                    })
            };
            let candidate = bodies.iter().position(|b| {
                let massless = b.mass.as_ref().is_some_and(|m| m.value == 0.0)
                    && b.inertia
                        .as_ref()
                        .is_some_and(|i| i.value.iter().all(|&x| x == 0.0));
                let name = b.name.value.as_str();
                let children: Vec<&Joint> = joints.iter().filter(|j| j.parent == name).collect();
                massless
                    && b.ground.is_none()
                    && children.len() == 1
                    && children[0].location == [0.0; 3]
                    && children[0].orientation == [0.0; 3]
                    && joints.iter().filter(|j| j.child == name).count() == 1
                    && !carries(name, bodies)
            });
            let Some(bi) = candidate else { break };
            let name = bodies[bi].name.value.clone();
            let below = joints
                .iter()
                .position(|j| j.parent == name)
                .expect("checked");
            let next = joints.remove(below);
            let above = joints
                .iter_mut()
                .find(|j| j.child == name)
                .expect("checked");
            above.child = next.child;
            above.rotations.extend(next.rotations);
            above.coordinates.extend(next.coordinates);
            above.name = merged_name(&above.name, &next.name);
            bodies.remove(bi);
        }
    }

    /// The ground body's name: OpenSim's ground (a body named `ground`, or `--ground`'s name is
    /// unset), or the chosen body, with its joints to OpenSim's ground and their coordinates
    /// dropped.
    pub(super) fn ground(
        &mut self,
        options: &ImportOptions,
        bodies: &mut Vec<Body>,
        joints: &mut Vec<Joint>,
        coordinates: &mut Vec<Coordinate>,
    ) -> String {
        let ground_name = options.ground.clone().unwrap_or_else(|| "ground".into());
        match &options.ground {
            Some(g) => {
                let mut dropped = Vec::new();
                joints.retain(|j| {
                    let to_ground = j.parent == GROUND && j.child == *g;
                    if to_ground {
                        dropped.push((j.name.clone(), j.span, j.coordinates.clone()));
                    }
                    !to_ground
                });
                for (name, span, coords) in dropped {
                    self.d.warning(
                    span,
                    format!("joint '{name}' between OpenSim's ground and '{g}' not imported, nor its coordinates {}: '{g}' is the ground", coords.join(", ")),
                );
                    coordinates.retain(|c| !coords.contains(&c.name.value));
                }
                if let Some(b) = bodies.iter_mut().find(|b| *b.name == *g) {
                    b.ground = Some(s(true));
                    b.mass = None;
                    b.mass_center = None;
                    b.inertia = None;
                    let span = b.at.0;
                    self.d.warning(
                        span,
                        format!("body '{g}' is the ground: its mass and inertia are not used"),
                    );
                } else {
                    self.d
                        .error(Span::at(0), format!("--ground {g}: no body of that name"));
                }
                g.clone()
            }
            None => {
                bodies.insert(
                    0,
                    Body {
                        name: s(ground_name.clone()),
                        ground: Some(s(true)),
                        mass: None,
                        mass_center: None,
                        inertia: None,
                        point_masses: vec![],
                        markers: vec![],
                        outlines: vec![],
                        at: At::default(),
                    },
                );
                ground_name.clone()
            }
        }
    }
}

/// `sc1` + `sc2` → `sc`; otherwise `a_b`.
fn merged_name(a: &str, b: &str) -> String {
    let stem = |s: &str| s.trim_end_matches(|c: char| c.is_ascii_digit()).to_string();
    if stem(a) == stem(b) && !stem(a).is_empty() {
        stem(a)
    } else {
        format!("{a}_{b}")
    }
}
