//! `Document` → `Model`, in named phases: index the names, bodies, the joint tree, coordinates,
//! markers, constraints, muscles, protocols. Every rule that is about meaning is checked here;
//! every violation is reported (not only the first) and no model is returned if any is an error.

use super::inertia::{check_inertia, inertia_matrix};
use super::*;
use crate::diagnostic::{Diagnostics, expected_one_of};
use crate::format::document as doc;
use crate::format::spanned::Spanned;
use std::collections::HashMap;

/// Compiles a document; `None` when any error was reported (warnings alone still compile).
pub fn compile(d: &doc::Document, diags: &mut Diagnostics) -> Option<Model> {
    let mut c = Compiler {
        d: Diagnostics::default(),
        names: Names::default(),
    };
    let model = c.run(d);
    let failed = c.d.has_errors();
    diags.extend(c.d);
    if failed { None } else { model }
}

/// Name → index tables for everything that can be referred to.
#[derive(Default)]
struct Names {
    bodies: HashMap<String, usize>,
    joints: HashMap<String, usize>,
    coordinates: HashMap<String, usize>,
    markers: HashMap<String, usize>,
}

struct Compiler {
    d: Diagnostics,
    names: Names,
}

fn vec3(v: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

fn orientation(o: &Option<Spanned<[f64; 3]>>) -> Rotation3<f64> {
    o.as_ref()
        .map_or_else(Rotation3::identity, |o| body_fixed_xyz(o.value))
}

/// Relative size below which a direction counts as zero.
const ZERO_DIRECTION: f64 = 1e-12;

impl Compiler {
    /// Indexes names of one kind, reporting duplicates at the later one.
    fn index<'a>(
        &mut self,
        kind: &str,
        names: impl Iterator<Item = &'a Spanned<String>>,
    ) -> HashMap<String, usize> {
        let mut map: HashMap<String, usize> = HashMap::new();
        for (i, n) in names.enumerate() {
            if map.contains_key(&n.value) {
                self.d.error(
                    n.span,
                    format!(
                        "duplicate {kind} name '{}'; {kind} names must be unique",
                        n.value
                    ),
                );
            } else {
                map.insert(n.value.clone(), i);
            }
        }
        map
    }

    /// Resolves a reference, reporting a dangling one with the closest existing name.
    fn resolve(
        &mut self,
        kind: &str,
        table: Table,
        name: &Spanned<String>,
        context: &str,
    ) -> Option<usize> {
        let map = match table {
            Table::Bodies => &self.names.bodies,
            Table::Joints => &self.names.joints,
            Table::Coordinates => &self.names.coordinates,
            Table::Markers => &self.names.markers,
        };
        if let Some(&i) = map.get(&name.value) {
            return Some(i);
        }
        let mut known: Vec<&str> = map.keys().map(String::as_str).collect();
        known.sort_unstable();
        let hint = if known.is_empty() {
            format!("the model has no {kind}s")
        } else {
            expected_one_of(&name.value, &known)
        };
        self.d.error(
            name.span,
            format!("{context}: no {kind} named '{}'; {hint}", name.value),
        );
        None
    }

    fn positive(&mut self, v: &Spanned<f64>, what: &str, unit: &str) -> bool {
        if v.value > 0.0 {
            return true;
        }
        self.d.error(
            v.span,
            format!("{what} must be > 0 {unit}, found {}", v.value),
        );
        false
    }

    fn positive3(&mut self, v: &Spanned<[f64; 3]>, what: &str) {
        if v.value.iter().any(|&x| x <= 0.0) {
            let found = v
                .value
                .iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(" ");
            self.d
                .error(v.span, format!("{what} must all be > 0 m, found {found}"));
        }
    }

    fn direction(&mut self, v: &Spanned<[f64; 3]>, what: &str) -> Option<Unit<Vector3<f64>>> {
        let x = vec3(&v.value);
        let scale = v.value.iter().map(|a| a.abs()).fold(0.0, f64::max);
        if scale == 0.0 || x.norm() <= ZERO_DIRECTION * scale.max(1.0) {
            self.d.error(
                v.span,
                format!("{what} must be a non-zero direction, found 0 0 0"),
            );
            return None;
        }
        Some(Unit::new_normalize(x))
    }

    fn run(&mut self, d: &doc::Document) -> Option<Model> {
        // Phase 1: index names.
        self.names.bodies = self.index("body", d.bodies.iter().map(|b| &b.name));
        self.names.joints = self.index("joint", d.joints.iter().map(|j| &j.name));
        self.names.coordinates = self.index("coordinate", d.coordinates.iter().map(|c| &c.name));
        self.names.markers = self.index(
            "marker",
            d.bodies
                .iter()
                .flat_map(|b| b.markers.iter().map(|m| &m.name)),
        );
        let constraint_names: Vec<&Spanned<String>> = d
            .constraints
            .iter()
            .map(|c| match c {
                doc::Constraint::EllipsoidContact(e) => &e.name,
            })
            .collect();
        self.index("constraint", constraint_names.into_iter());
        if let Some(m) = &d.muscles {
            self.index("muscle", m.muscles.iter().map(|m| &m.name));
        }
        self.index("protocol", d.protocols.iter().map(|p| &p.name));

        // Phase 2: bodies.
        let bodies = self.bodies(d);
        let ground = self.ground(d);

        // Phase 3: the joint tree.
        let joints = self.joints(d);
        let order = self.tree(d, ground, &joints);

        // Phase 4: coordinates, each driven by exactly one rotation.
        let coordinates = self.coordinates(d);

        // Phase 5: markers.
        let markers = self.markers(d);

        // Phase 6: constraints.
        let constraints = self.constraints(d, &joints, &coordinates);

        let dependent: usize = constraints
            .iter()
            .flatten()
            .map(|c| c.dependent.len())
            .sum();
        if dependent > super::MAX_DEPENDENT {
            self.d.error(
                d.at.0,
                format!(
                    "the constraints have {dependent} dependent coordinates; at most {} are supported",
                    super::MAX_DEPENDENT
                ),
            );
        }

        // Phase 7: muscles.
        let muscles = self.muscles(d);

        // Phase 8: protocols.
        let protocols = self.protocols(d, &joints, &constraints);

        if self.d.has_errors() {
            return None;
        }
        let ground = ground?;
        let order = order?;
        // Every part compiled (a part that failed to read was reported by the reader).
        let joints: Vec<Joint> = joints.into_iter().collect::<Option<_>>()?;
        let mut bodies: Vec<Body> = bodies.into_iter().collect::<Option<_>>()?;
        let mut coordinates: Vec<Coordinate> = coordinates.into_iter().collect::<Option<_>>()?;
        let markers: Vec<Marker> = markers.into_iter().collect::<Option<_>>()?;
        let constraints: Vec<EllipsoidContact> = constraints.into_iter().collect::<Option<_>>()?;
        let muscles: Vec<Muscle> = muscles.into_iter().collect::<Option<_>>()?;
        let mut protocols: Vec<Protocol> = protocols.into_iter().collect::<Option<_>>()?;
        // Reorder joints parents-first and renumber the references to them.
        let renumber: HashMap<usize, usize> = order
            .iter()
            .enumerate()
            .map(|(new, &old)| (old, new))
            .collect();
        let joints: Vec<Joint> = order.iter().map(|&i| joints[i].clone()).collect();
        for (ji, j) in joints.iter().enumerate() {
            bodies[j.child].joint = Some(ji);
        }
        for c in &mut coordinates {
            c.joint = c.joint.map(|j| renumber[&j]);
        }
        for p in &mut protocols {
            p.humeral_joint = renumber[&p.humeral_joint];
        }
        Some(Model {
            name: d.name.value.clone(),
            gravity: d
                .gravity
                .as_ref()
                .map_or(vec3(&DEFAULT_GRAVITY), |g| vec3(&g.value)),
            bodies,
            ground,
            joints,
            coordinates,
            markers,
            constraints,
            muscles,
            protocols,
        })
    }

    fn bodies(&mut self, d: &doc::Document) -> Vec<Option<Body>> {
        d.bodies
            .iter()
            .map(|b| {
                let what = format!("body '{}'", b.name.value);
                if b.ground.as_ref().is_some_and(|g| g.is_poisoned()) {
                    return None;
                }
                let mut point_names: HashMap<&str, ()> = HashMap::new();
                let mut point_masses = Vec::new();
                for p in &b.point_masses {
                    if point_names.insert(&p.name.value, ()).is_some() {
                        self.d.error(
                            p.name.span,
                            format!("{what}: duplicate point mass name '{}'", p.name.value),
                        );
                    }
                    self.positive(
                        &p.mass,
                        &format!("{what}: point mass '{}': mass", p.name.value),
                        "kg",
                    );
                    point_masses.push(PointMass {
                        name: p.name.value.clone(),
                        location: vec3(&p.location),
                        mass: p.mass.value,
                    });
                }
                let outlines = self.outlines(b, &what);
                if b.ground.as_ref().is_some_and(|g| g.value) {
                    // Inertial properties on the ground were reported by the reader.
                    return Some(Body {
                        name: b.name.value.clone(),
                        mass: 0.0,
                        mass_center: Vector3::zeros(),
                        inertia: Matrix3::zeros(),
                        point_masses,
                        outlines,
                        joint: None,
                    });
                }
                // Missing inertial properties were reported by the reader.
                let mut ok = b.mass.is_some() && b.mass_center.is_some() && b.inertia.is_some();
                if let Some(m) = &b.mass {
                    ok &= self.positive(m, &format!("{what}: mass"), "kg");
                }
                if let Some(i) = &b.inertia
                    && let Err(e) = check_inertia(i.value)
                {
                    self.d.error(i.span, format!("{what}: inertia {e}"));
                    ok = false;
                }
                ok.then(|| Body {
                    name: b.name.value.clone(),
                    mass: b.mass.as_ref().map_or(0.0, |m| m.value),
                    mass_center: b
                        .mass_center
                        .as_ref()
                        .map_or_else(Vector3::zeros, |c| vec3(&c.value)),
                    inertia: b
                        .inertia
                        .as_ref()
                        .map_or_else(Matrix3::zeros, |i| inertia_matrix(i.value)),
                    point_masses,
                    outlines,
                    joint: None,
                })
            })
            .collect()
    }

    /// A body's outlines as marker indices: each names at least two markers of the model, each
    /// once.
    fn outlines(&mut self, b: &doc::Body, what: &str) -> Vec<Vec<usize>> {
        let mut out = Vec::new();
        for l in &b.outlines {
            let names = &l.markers;
            if names.value.len() < 2 {
                self.d.error(
                    names.span,
                    format!(
                        "{what}: outline: needs at least 2 markers (2 draw a segment, 3 or more a filled polygon), found {}",
                        names.value.len()
                    ),
                );
                continue;
            }
            let mut markers = Vec::new();
            for (k, name) in names.value.iter().enumerate() {
                if names.value[..k].contains(name) {
                    self.d.error(
                        names.span,
                        format!("{what}: outline: marker '{name}' is listed twice"),
                    );
                    continue;
                }
                let named = Spanned::new(name.clone(), names.span);
                if let Some(i) = self.resolve(
                    "marker",
                    Table::Markers,
                    &named,
                    &format!("{what}: outline"),
                ) {
                    markers.push(i);
                }
            }
            if markers.len() == names.value.len() {
                out.push(markers);
            }
        }
        out
    }

    fn ground(&mut self, d: &doc::Document) -> Option<BodyIndex> {
        if d.bodies
            .iter()
            .any(|b| b.ground.as_ref().is_some_and(|g| g.is_poisoned()))
        {
            return None; // which body is the ground could not be read
        }
        let grounds: Vec<usize> = (0..d.bodies.len())
            .filter(|&i| d.bodies[i].ground.as_ref().is_some_and(|g| g.value))
            .collect();
        match grounds.as_slice() {
            [g] => Some(*g),
            [] => {
                self.d.error(
                    d.at.0,
                    "the model has no ground body; mark the fixed body (the thorax) with ground=\"true\"",
                );
                None
            }
            [first, rest @ ..] => {
                for &r in rest {
                    self.d.error(
                        d.bodies[r].name.span,
                        format!(
                            "body '{}' is a second ground body; the model has one (already '{}')",
                            d.bodies[r].name.value, d.bodies[*first].name.value
                        ),
                    );
                }
                None
            }
        }
    }

    fn joints(&mut self, d: &doc::Document) -> Vec<Option<Joint>> {
        d.joints
            .iter()
            .map(|j| {
                let what = format!("joint '{}'", j.name.value);
                let parent =
                    self.resolve("body", Table::Bodies, &j.parent, &format!("{what}: parent"));
                let child =
                    self.resolve("body", Table::Bodies, &j.child, &format!("{what}: child"));
                if let (Some(p), Some(c)) = (parent, child)
                    && p == c
                {
                    self.d.error(
                        j.child.span,
                        format!(
                            "{what}: parent and child are the same body '{}'",
                            j.child.value
                        ),
                    );
                }
                let mut rotations = Vec::new();
                let mut ok = true;
                for r in &j.rotations {
                    let coordinate = self.resolve(
                        "coordinate",
                        Table::Coordinates,
                        &r.coordinate,
                        &format!("{what}: rotation"),
                    );
                    let axis = self.direction(&r.axis, &format!("{what}: rotation axis"));
                    match (coordinate, axis) {
                        (Some(coordinate), Some(axis)) => {
                            rotations.push(JointRotation { coordinate, axis })
                        }
                        _ => ok = false,
                    }
                }
                Some(Joint {
                    name: j.name.value.clone(),
                    parent: parent?,
                    child: child?,
                    location: vec3(&j.location_in_parent),
                    orientation: orientation(&j.orientation_in_parent),
                    rotations,
                })
                .filter(|_| ok)
            })
            .collect()
    }

    /// Checks that the joints form a tree rooted at the ground and returns them parents-first.
    fn tree(
        &mut self,
        d: &doc::Document,
        ground: Option<BodyIndex>,
        joints: &[Option<Joint>],
    ) -> Option<Vec<JointIndex>> {
        let ground = ground?;
        let mut joint_of_child: Vec<Option<JointIndex>> = vec![None; d.bodies.len()];
        let mut ok = true;
        for (ji, j) in joints.iter().enumerate() {
            let Some(j) = j else {
                ok = false;
                continue;
            };
            if j.child == ground {
                self.d.error(
                    d.joints[ji].child.span,
                    format!(
                        "joint '{}': the ground body '{}' cannot be a joint's child",
                        j.name, d.bodies[ground].name.value
                    ),
                );
                ok = false;
            } else if let Some(prev) = joint_of_child[j.child] {
                self.d.error(
                    d.joints[ji].child.span,
                    format!(
                        "joint '{}': body '{}' is already the child of joint '{}'; each body has one parent joint",
                        j.name, d.bodies[j.child].name.value, d.joints[prev].name.value
                    ),
                );
                ok = false;
            } else {
                joint_of_child[j.child] = Some(ji);
            }
        }
        if !ok {
            return None;
        }
        // Walk down from the ground; what is not reached is disconnected or in a cycle.
        let mut order = Vec::new();
        let mut reached = vec![false; d.bodies.len()];
        reached[ground] = true;
        let mut frontier = vec![ground];
        while let Some(b) = frontier.pop() {
            for (ji, j) in joints.iter().enumerate() {
                let j = j.as_ref().expect("checked");
                if j.parent == b && !reached[j.child] {
                    reached[j.child] = true;
                    order.push(ji);
                    frontier.push(j.child);
                }
            }
        }
        // Parents first in document order where possible: sort by depth, stable.
        let depth = |mut b: usize| {
            let mut n = 0;
            while let Some(ji) = joint_of_child[b] {
                b = joints[ji].as_ref().expect("checked").parent;
                n += 1;
                if n > joints.len() {
                    break;
                }
            }
            n
        };
        order.sort_by_key(|&ji| (depth(joints[ji].as_ref().expect("checked").child), ji));
        for (bi, b) in d.bodies.iter().enumerate() {
            // A body with a duplicate name was reported already and cannot be referred to.
            if reached[bi] || self.names.bodies.get(&b.name.value) != Some(&bi) {
                continue;
            }
            match joint_of_child[bi] {
                None => self.d.error(
                    b.name.span,
                    format!("body '{}' is not connected to the ground: no joint has it as child", b.name.value),
                ),
                Some(ji) => self.d.error(
                    d.joints[ji].at.0,
                    format!(
                        "joint '{}': body '{}' is not connected to the ground '{}' (its chain of parents is a cycle or ends at a body without a joint)",
                        d.joints[ji].name.value, b.name.value, d.bodies[ground].name.value
                    ),
                ),
            }
        }
        (!self.d.has_errors()).then_some(order)
    }

    fn coordinates(&mut self, d: &doc::Document) -> Vec<Option<Coordinate>> {
        let mut driver: Vec<Option<usize>> = vec![None; d.coordinates.len()];
        // A misspelt coordinate in a rotation makes the intended one look unused: warn only
        // when every rotation resolved.
        let dangling_rotation = d
            .joints
            .iter()
            .flat_map(|j| &j.rotations)
            .any(|r| !self.names.coordinates.contains_key(&r.coordinate.value));
        for (ji, j) in d.joints.iter().enumerate() {
            for r in &j.rotations {
                let Some(&ci) = self.names.coordinates.get(&r.coordinate.value) else {
                    continue;
                };
                if let Some(prev) = driver[ci] {
                    self.d.error(
                        r.coordinate.span,
                        format!(
                            "joint '{}': coordinate '{}' already drives a rotation of joint '{}'; each coordinate drives one rotation",
                            j.name.value, r.coordinate.value, d.joints[prev].name.value
                        ),
                    );
                } else {
                    driver[ci] = Some(ji);
                }
            }
        }
        d.coordinates
            .iter()
            .enumerate()
            .map(|(ci, c)| {
                let what = format!("coordinate '{}'", c.name.value);
                let mut ok = true;
                let readable = !(c.min.is_poisoned() || c.max.is_poisoned() || c.default.is_poisoned());
                if !readable {
                    ok = false;
                } else if c.min.value > c.max.value {
                    self.d.error(c.max.span, format!("{what}: max {} is below min {}", c.max.value, c.min.value));
                    ok = false;
                } else if c.default.value < c.min.value || c.default.value > c.max.value {
                    self.d.error(
                        c.default.span,
                        format!("{what}: default {} is outside its range [{}, {}]; expected min <= default <= max", c.default.value, c.min.value, c.max.value),
                    );
                    ok = false;
                }
                let joint = match driver[ci] {
                    Some(j) => Some(j),
                    None if dangling_rotation => None,
                    None => {
                        self.d.warning(c.name.span, format!("{what} drives no joint rotation; it has no effect"));
                        None
                    }
                };
                ok.then(|| Coordinate {
                    name: c.name.value.clone(),
                    default: c.default.value,
                    min: c.min.value,
                    max: c.max.value,
                    locked: c.locked.as_ref().is_some_and(|l| l.value),
                    joint,
                })
            })
            .collect()
    }

    fn markers(&mut self, d: &doc::Document) -> Vec<Option<Marker>> {
        d.bodies
            .iter()
            .enumerate()
            .flat_map(|(bi, b)| {
                b.markers.iter().map(move |m| {
                    Some(Marker {
                        name: m.name.value.clone(),
                        body: bi,
                        location: vec3(&m.location),
                    })
                })
            })
            .collect()
    }

    /// The bodies from `b` up to the ground, `b` first.
    fn chain(joints: &[Option<Joint>], mut b: BodyIndex) -> Vec<BodyIndex> {
        let mut out = vec![b];
        while let Some(j) = joints.iter().flatten().find(|j| j.child == b) {
            b = j.parent;
            if out.contains(&b) {
                break;
            }
            out.push(b);
        }
        out
    }

    fn constraints(
        &mut self,
        d: &doc::Document,
        joints: &[Option<Joint>],
        coordinates: &[Option<Coordinate>],
    ) -> Vec<Option<EllipsoidContact>> {
        let mut dependent_of: HashMap<usize, String> = HashMap::new();
        d.constraints
            .iter()
            .map(|c| {
                let doc::Constraint::EllipsoidContact(e) = c;
                let what = format!("constraint '{}'", e.name.value);
                let body = self.resolve("body", Table::Bodies, &e.body, &format!("{what}: body"));
                self.positive3(&e.radii, &format!("{what}: radii"));
                let mut point_names: HashMap<&str, ()> = HashMap::new();
                let mut points = Vec::new();
                for p in &e.points {
                    let w = format!("{what}: point '{}'", p.name.value);
                    if point_names.insert(&p.name.value, ()).is_some() {
                        self.d.error(p.name.span, format!("{what}: duplicate point name '{}'", p.name.value));
                    }
                    let pb = self.resolve("body", Table::Bodies, &p.body, &w);
                    if let (Some(pb), Some(b)) = (pb, body)
                        && pb == b
                    {
                        self.d.error(p.body.span, format!("{w}: is on the ellipsoid's own body '{}'; the points must be on other bodies", p.body.value));
                    }
                    if let Some(pb) = pb {
                        points.push(ContactPoint { name: p.name.value.clone(), body: pb, location: vec3(&p.location) });
                    }
                }
                let mut dependent = Vec::new();
                let mut seen: Vec<&str> = Vec::new();
                for name in &e.dependent.value {
                    if seen.contains(&name.as_str()) {
                        self.d.error(e.dependent.span, format!("{what}: dependent coordinate '{name}' is listed twice"));
                        continue;
                    }
                    seen.push(name);
                    let named = Spanned::new(name.clone(), e.dependent.span);
                    let Some(ci) = self.resolve("coordinate", Table::Coordinates, &named, &format!("{what}: dependent")) else { continue };
                    if let Some(other) = dependent_of.insert(ci, e.name.value.clone()) {
                        self.d.error(e.dependent.span, format!("{what}: coordinate '{name}' is already dependent in constraint '{other}'"));
                    }
                    if d.coordinates[ci].locked.as_ref().is_some_and(|l| l.value) {
                        self.d.error(e.dependent.span, format!("{what}: dependent coordinate '{name}' is locked; a solved coordinate must be free"));
                    }
                    // It must move some point relative to the ellipsoid.
                    if let (Some(Some(coord)), Some(b)) = (coordinates.get(ci), body)
                        && let Some(cj) = coord.joint
                        && let Some(j) = &joints[cj]
                    {
                        let moves_ellipsoid = Self::chain(joints, b).contains(&j.child);
                        let moves_point = points.iter().any(|p| Self::chain(joints, p.body).contains(&j.child));
                        if !moves_point || moves_ellipsoid {
                            self.d.error(
                                e.dependent.span,
                                format!(
                                    "{what}: dependent coordinate '{name}' (joint '{}') does not move the constrained points relative to the ellipsoid; choose a coordinate between body '{}' and the points' bodies",
                                    j.name, e.body.value
                                ),
                            );
                        }
                    } else if let Some(Some(coord)) = coordinates.get(ci)
                        && coord.joint.is_none()
                    {
                        self.d.error(e.dependent.span, format!("{what}: dependent coordinate '{name}' drives no joint, so it cannot move the points"));
                    }
                    dependent.push(ci);
                }
                if e.points.len() >= 2 && e.dependent.value.len() != e.points.len() {
                    self.d.error(
                        e.dependent.span,
                        format!(
                            "{what}: {} dependent coordinate(s) for {} points; give one dependent coordinate per point so the constraint can be solved",
                            e.dependent.value.len(),
                            e.points.len()
                        ),
                    );
                }
                Some(EllipsoidContact {
                    name: e.name.value.clone(),
                    body: body?,
                    center: vec3(&e.center),
                    radii: vec3(&e.radii),
                    orientation: orientation(&e.orientation),
                    points,
                    dependent,
                })
            })
            .collect()
    }

    fn frame(
        &mut self,
        body: &Spanned<String>,
        location: &[f64; 3],
        o: &Option<Spanned<[f64; 3]>>,
        what: &str,
    ) -> Option<ObstacleFrame> {
        let body = self.resolve("body", Table::Bodies, body, what)?;
        Some(ObstacleFrame {
            body,
            location: vec3(location),
            orientation: orientation(o),
        })
    }

    fn sense(w: doc::WrapSense) -> Sense {
        match w {
            doc::WrapSense::Right => 1.0,
            doc::WrapSense::Left => -1.0,
        }
    }

    fn cylinder(&mut self, c: &doc::Cylinder, what: &str) -> Option<CylinderObstacle> {
        let frame = self.frame(&c.body, &c.location, &c.orientation, what);
        let r = self.positive(&c.radius, &format!("{what}: radius"), "m");
        if let Some(l) = &c.length {
            self.positive(l, &format!("{what}: length"), "m");
        }
        r.then_some(())?;
        Some(CylinderObstacle {
            frame: frame?,
            radius: c.radius.value,
            length: c.length.as_ref().map(|l| l.value),
            sense: Self::sense(c.wrap.value),
        })
    }

    fn parameter(&mut self, p: &doc::Parameter, what: &str) -> Option<Parameter> {
        if p.value.is_poisoned()
            || [&p.min, &p.max]
                .into_iter()
                .flatten()
                .any(|b| b.is_poisoned())
        {
            return None;
        }
        let mut ok = self.positive(&p.value, what, "m");
        for b in [&p.min, &p.max].into_iter().flatten() {
            ok &= self.positive(b, &format!("{what}: bound"), "m");
        }
        if let (Some(lo), Some(hi)) = (&p.min, &p.max)
            && lo.value >= hi.value
        {
            self.d.error(
                hi.span,
                format!("{what}: max {} must be above min {}", hi.value, lo.value),
            );
            ok = false;
        }
        if let Some(lo) = &p.min
            && p.value.value < lo.value
        {
            self.d.error(
                p.value.span,
                format!(
                    "{what}: value {} is below its min {}",
                    p.value.value, lo.value
                ),
            );
            ok = false;
        }
        if let Some(hi) = &p.max
            && p.value.value > hi.value
        {
            self.d.error(
                p.value.span,
                format!(
                    "{what}: value {} is above its max {}",
                    p.value.value, hi.value
                ),
            );
            ok = false;
        }
        ok.then(|| Parameter {
            value: p.value.value,
            min: p.min.as_ref().map(|m| m.value),
            max: p.max.as_ref().map(|m| m.value),
        })
    }

    fn muscles(&mut self, d: &doc::Document) -> Vec<Option<Muscle>> {
        let Some(set) = &d.muscles else {
            return Vec::new();
        };
        if let Some(s) = &set.max_stress {
            self.positive(s, "<Muscles>: max_stress", "Pa");
        }
        if let Some(s) = &set.tendon_strain_at_fom {
            self.strain(s, "<Muscles>");
        }
        set.muscles.iter().map(|m| self.muscle(d, set, m)).collect()
    }

    /// One muscle, its values falling back to the set's defaults, then the model's.
    fn muscle(
        &mut self,
        d: &doc::Document,
        set: &doc::MuscleSet,
        m: &doc::Muscle,
    ) -> Option<Muscle> {
        let what = format!("muscle '{}'", m.name.value);
        let mut ok = true;
        if let Some(s) = &m.max_stress {
            ok &= self.positive(s, &format!("{what}: max_stress"), "Pa");
        }
        if let Some(s) = &m.tendon_strain_at_fom {
            ok &= self.strain(s, &what);
        }
        let path = self.muscle_path(d, m, &what);
        ok &= path.is_some();
        let lom = self.parameter(
            &m.optimal_fiber_length,
            &format!("{what}: optimal_fiber_length"),
        );
        let lst = self.parameter(
            &m.tendon_slack_length,
            &format!("{what}: tendon_slack_length"),
        );
        let strength = self.strength(m, &what);
        let pennation = m.pennation_angle.as_ref().map_or(0.0, |p| p.value);
        if let Some(p) = &m.pennation_angle
            && !(0.0..std::f64::consts::FRAC_PI_2).contains(&p.value)
        {
            self.d.error(
                p.span,
                format!(
                    "{what}: pennation_angle must be in [0, π/2) rad, found {}",
                    p.value
                ),
            );
            ok = false;
        }
        let curves = m
            .curves
            .as_ref()
            .or(set.curves.as_ref())
            .map_or(doc::CurveSet::Thesis, |c| c.value);
        let tendon = m
            .tendon
            .as_ref()
            .or(set.tendon.as_ref())
            .map_or(doc::TendonModel::Compliant, |t| t.value);
        Some(Muscle {
            name: m.name.value.clone(),
            path: path?,
            optimal_fiber_length: lom?,
            tendon_slack_length: lst?,
            strength: strength?,
            max_stress: m
                .max_stress
                .as_ref()
                .or(set.max_stress.as_ref())
                .map_or(DEFAULT_MAX_STRESS, |s| s.value),
            curves,
            tendon_strain_at_fom: m
                .tendon_strain_at_fom
                .as_ref()
                .or(set.tendon_strain_at_fom.as_ref())
                .map_or(DEFAULT_TENDON_STRAIN_AT_FOM, |s| s.value),
            tendon,
            pennation_angle: pennation,
        })
        .filter(|_| ok)
    }

    /// A muscle's path: its points with their bodies resolved, and its obstacle placed after
    /// the point before it. Every element is checked, so each problem is reported.
    fn muscle_path(
        &mut self,
        d: &doc::Document,
        m: &doc::Muscle,
        what: &str,
    ) -> Option<MusclePath> {
        let mut ok = true;
        let mut points = Vec::new();
        let mut obstacle = None;
        for e in &m.path {
            let w = format!("{what}: <{}>", e.element_name());
            match e {
                doc::PathElement::Origin(p)
                | doc::PathElement::ViaPoint(p)
                | doc::PathElement::Insertion(p) => {
                    match self.resolve("body", Table::Bodies, &p.body, &w) {
                        Some(body) => points.push(Attachment {
                            body,
                            location: vec3(&p.location),
                        }),
                        None => ok = false,
                    }
                }
                _ => {
                    obstacle = self
                        .obstacle(e, &w)
                        .map(|o| (points.len().saturating_sub(1), o));
                    ok &= obstacle.is_some();
                }
            }
        }
        if ok
            && let Some(first) = points.first()
            && points.iter().all(|p| p.body == first.body)
        {
            self.d.warning(
                m.name.span,
                format!(
                    "{what}: the whole path is on body '{}', so its length never changes",
                    d.bodies[first.body].name.value
                ),
            );
        }
        ok.then_some(MusclePath { points, obstacle })
    }

    /// A path's obstacle (`e` is not a path point).
    fn obstacle(&mut self, e: &doc::PathElement, w: &str) -> Option<Obstacle> {
        match e {
            doc::PathElement::Origin(_)
            | doc::PathElement::ViaPoint(_)
            | doc::PathElement::Insertion(_) => None,
            doc::PathElement::Cylinder(c) => self.cylinder(c, w).map(Obstacle::Cylinder),
            doc::PathElement::DoubleCylinder(dc) => {
                let u = self.cylinder(&dc.u_cylinder, &format!("{w}: <UCylinder>"));
                let v = self.cylinder(&dc.v_cylinder, &format!("{w}: <VCylinder>"));
                Some(Obstacle::DoubleCylinder { u: u?, v: v? })
            }
            doc::PathElement::Sphere(s) => {
                let frame = self.frame(&s.body, &s.location, &s.orientation, w);
                let r = self.positive(&s.radius, &format!("{w}: radius"), "m");
                frame.filter(|_| r).map(|frame| Obstacle::Sphere {
                    frame,
                    radius: s.radius.value,
                })
            }
            doc::PathElement::Stub(s) => {
                let frame = self.frame(&s.body, &s.location, &s.orientation, w);
                let r = self.positive(&s.radius, &format!("{w}: radius"), "m");
                let l = s
                    .length
                    .as_ref()
                    .is_none_or(|l| self.positive(l, &format!("{w}: length"), "m"));
                frame.filter(|_| r && l).map(|frame| Obstacle::Stub {
                    frame,
                    radius: s.radius.value,
                    length: s.length.as_ref().map(|l| l.value),
                    sense: Self::sense(s.wrap.value),
                })
            }
        }
    }

    /// Where the muscle's Fom comes from: its volume or a force given directly.
    fn strength(&mut self, m: &doc::Muscle, what: &str) -> Option<Strength> {
        match (&m.volume, &m.max_isometric_force) {
            (Some(v), None) => self
                .positive(v, &format!("{what}: volume"), "m³")
                .then_some(Strength::Volume(v.value)),
            (None, Some(f)) => self
                .positive(f, &format!("{what}: max_isometric_force"), "N")
                .then_some(Strength::MaxIsometricForce(f.value)),
            _ => None, // reported by the reader
        }
    }

    fn strain(&mut self, s: &Spanned<f64>, what: &str) -> bool {
        if s.value > 0.0 && s.value < 1.0 {
            return true;
        }
        self.d.error(
            s.span,
            format!(
                "{what}: tendon_strain_at_fom must be in (0, 1), found {}",
                s.value
            ),
        );
        false
    }

    fn protocols(
        &mut self,
        d: &doc::Document,
        joints: &[Option<Joint>],
        constraints: &[Option<EllipsoidContact>],
    ) -> Vec<Option<Protocol>> {
        let dependent: Vec<usize> = constraints
            .iter()
            .flatten()
            .flat_map(|c| c.dependent.iter().copied())
            .collect();
        d.protocols
            .iter()
            .map(|p| {
                let what = format!("protocol '{}'", p.name.value);
                let apparatus_body = self.resolve("body", Table::Bodies, &p.apparatus.body, &format!("{what}: <Apparatus>"));
                let w = format!("{what}: <HumeralAxis>");
                let humeral_joint = self.resolve("joint", Table::Joints, &p.humeral_axis.joint, &w);
                if let (Some(ji), Some(b)) = (humeral_joint, apparatus_body)
                    && let Some(j) = &joints[ji]
                    && j.child != b
                {
                    self.d.error(
                        p.humeral_axis.joint.span,
                        format!("{w}: joint '{}' moves body '{}', but the apparatus is on body '{}'; name the joint whose child holds the apparatus", j.name, d.bodies[j.child].name.value, p.apparatus.body.value),
                    );
                }
                let humeral_direction = self.direction(&p.humeral_axis.direction, &format!("{w}: direction"));
                let a = &p.axial_rotation;
                let w = format!("{what}: <AxialRotation>");
                let medial = self.resolve("marker", Table::Markers, &a.medial, &format!("{w}: medial"));
                let lateral = self.resolve("marker", Table::Markers, &a.lateral, &format!("{w}: lateral"));
                let reference = self.direction(&a.reference, &format!("{w}: reference"));
                if let (Some(r), Some(h)) = (reference, humeral_direction)
                    && r.cross(&h).norm() < 1e-6
                {
                    self.d.error(a.reference.span, format!("{w}: reference is along the humeral axis, so it gives no axial rotation"));
                }
                let mut fixed = Vec::new();
                for f in &p.fixed {
                    let w = format!("{what}: <Fixed>");
                    let Some(ci) = self.resolve("coordinate", Table::Coordinates, &f.coordinate, &w) else { continue };
                    if dependent.contains(&ci) {
                        self.d.error(f.coordinate.span, format!("{w}: coordinate '{}' is solved by a constraint and cannot be held fixed", f.coordinate.value));
                    }
                    let c = &d.coordinates[ci];
                    if c.locked.as_ref().is_some_and(|l| l.value) {
                        self.d.warning(f.coordinate.span, format!("{w}: coordinate '{}' is locked already", f.coordinate.value));
                    }
                    let value = f.value.as_ref().map_or(c.default.value, |v| v.value);
                    if let Some(v) = &f.value
                        && !c.min.is_poisoned()
                        && !c.max.is_poisoned()
                        && (v.value < c.min.value || v.value > c.max.value)
                    {
                        self.d.error(v.span, format!("{w}: value {} is outside coordinate '{}''s range [{}, {}]", v.value, c.name.value, c.min.value, c.max.value));
                    }
                    fixed.push((ci, value));
                }
                let mut stabilised = Vec::new();
                for s in &p.stabilised {
                    let w = format!("{what}: <Stabilised>");
                    let Some(ji) = self.resolve("joint", Table::Joints, &s.joint, &w) else { continue };
                    // The joint must move the apparatus: on the chain from the ground to its body.
                    let mut on_chain = false;
                    let mut body = apparatus_body;
                    // At most one step per joint, whatever loops a broken file has.
                    for _ in 0..joints.len() {
                        let Some(b) = body else { break };
                        let Some(j) = joints.iter().position(|j| j.as_ref().is_some_and(|j| j.child == b)) else { break };
                        on_chain |= j == ji;
                        body = joints[j].as_ref().map(|j| j.parent);
                    }
                    if apparatus_body.is_some() && !on_chain {
                        self.d.error(s.joint.span, format!("{w}: joint '{}' does not move the apparatus body '{}'; a stabilised joint must lie between the ground and the apparatus", s.joint.value, p.apparatus.body.value));
                    }
                    if stabilised.contains(&ji) {
                        self.d.warning(s.joint.span, format!("{w}: joint '{}' is stabilised already", s.joint.value));
                    }
                    stabilised.push(ji);
                }
                let elevation = self.angle_measure(&p.elevation, &format!("{what}: <Elevation>"));
                let protraction = self.angle_measure(&p.protraction, &format!("{what}: <Protraction>"));
                Some(Protocol {
                    name: p.name.value.clone(),
                    effort: p.effort.value,
                    apparatus: Attachment { body: apparatus_body?, location: vec3(&p.apparatus.location) },
                    humeral_joint: humeral_joint?,
                    humeral_direction: humeral_direction?,
                    medial_epicondyle: medial?,
                    lateral_epicondyle: lateral?,
                    epicondyle_reference: reference?,
                    internal_rotation: a.internal_rotation.as_ref().map_or(0.0, |r| r.value),
                    fixed,
                    method: p.method.as_ref().map_or_else(Default::default, |m| m.value),
                    stabilised,
                    elevation: elevation?,
                    protraction: protraction?,
                })
            })
            .collect()
    }

    fn angle_measure(&mut self, m: &doc::AngleMeasure, what: &str) -> Option<AngleMeasure> {
        let from = self.resolve("marker", Table::Markers, &m.from, &format!("{what}: from"));
        let to = self.resolve("marker", Table::Markers, &m.to, &format!("{what}: to"));
        if let (Some(f), Some(t)) = (from, to)
            && f == t
        {
            self.d.error(
                m.to.span,
                format!("{what}: from and to are the same marker '{}'", m.to.value),
            );
        }
        let zero = self.direction(&m.zero, &format!("{what}: zero"));
        let toward = self.direction(&m.toward, &format!("{what}: toward"));
        if let (Some(z), Some(t)) = (zero, toward)
            && z.cross(&t).norm() < 1e-6
        {
            self.d.error(
                m.toward.span,
                format!("{what}: toward is parallel to zero; they must span a plane"),
            );
        }
        Some(AngleMeasure {
            from: from?,
            to: to?,
            zero: zero?,
            toward: toward?,
            relative_to_default: m
                .reference
                .as_ref()
                .is_none_or(|r| r.value == doc::AngleReference::Default),
        })
    }
}

#[derive(Clone, Copy)]
enum Table {
    Bodies,
    Joints,
    Coordinates,
    Markers,
}
