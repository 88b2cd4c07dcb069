//! The muscles as OpenSim forces: each muscle's class, path and parameters; a path with an
//! obstacle as a Scholz cable over contact geometry or as a classic path with wrap objects.

use super::hints::{Surface, classic_quadrant, scholz_hint, surfaces};
use super::{Options, Wrap, frame_path, v3};
use crate::format::write::{escape, format_number};
use crate::kinematics::Frames;
use crate::model::{Model, xyz_angles};
use nalgebra::Vector3;
use std::fmt::Write;

/// The muscles (the force set's contents) and the contact geometry they use; classic wrap
/// objects go into `wrap_objects` by body.
pub(super) fn forces(
    model: &Model,
    options: &Options,
    frames: &Frames,
    wrap_objects: &mut [String],
) -> (String, String) {
    let mut o = String::new();
    let mut contact = String::new();
    let tag = options.muscle.tag();
    for (mi, m) in model.muscles.iter().enumerate() {
        let _ = writeln!(o, "      <{tag} name=\"{}\">", escape(&m.name));
        let obstacle = m
            .path
            .obstacle
            .as_ref()
            .map(|(after, ob)| (*after, surfaces(ob)));
        match (&obstacle, options.wrap) {
            (Some((after, list)), Wrap::Scholz) => {
                scholz_path(&mut o, &mut contact, model, frames, mi, *after, list)
            }
            _ => {
                let list = obstacle.as_ref().map(|(_, l)| l.as_slice());
                classic_path(&mut o, wrap_objects, model, frames, mi, list)
            }
        }
        let _ = writeln!(
            o,
            "        <max_isometric_force>{}</max_isometric_force><optimal_fiber_length>{}</optimal_fiber_length><tendon_slack_length>{}</tendon_slack_length><pennation_angle_at_optimal>{}</pennation_angle_at_optimal>",
            format_number(m.max_isometric_force()),
            format_number(m.optimal_fiber_length.value),
            format_number(m.tendon_slack_length.value),
            format_number(m.pennation_angle)
        );
        let _ = writeln!(o, "      </{tag}>");
    }
    (o, contact)
}

/// One `<PathPoint>` on `body`.
fn path_point(model: &Model, name: &str, body: usize, location: &Vector3<f64>) -> String {
    format!(
        "<PathPoint name=\"{name}\"><socket_parent_frame>{}</socket_parent_frame><location>{}</location></PathPoint>\n",
        frame_path(model, body),
        v3(location)
    )
}

/// A `Scholz2015GeometryPath`: the path points with the obstacle's surfaces after point `after`,
/// each surface a contact geometry (written to `contact`) with our path's contact hint.
fn scholz_path(
    o: &mut String,
    contact: &mut String,
    model: &Model,
    frames: &Frames,
    muscle: usize,
    after: usize,
    surfaces: &[Surface],
) {
    let m = &model.muscles[muscle];
    let _ = writeln!(
        o,
        "        <Scholz2015GeometryPath name=\"path\"><path_elements>"
    );
    for (k, p) in m.path.points.iter().enumerate() {
        let _ = write!(
            o,
            "          <Scholz2015GeometryPathPoint name=\"path_point_{k}\">"
        );
        o.push_str(&path_point(model, "pathpoint", p.body, &p.location));
        o.push_str("          </Scholz2015GeometryPathPoint>\n");
        if k != after {
            continue;
        }
        for (s, surface) in surfaces.iter().enumerate() {
            let name = format!("{}_obstacle{}", m.name, s);
            let kind = if surface.cylinder.is_some() {
                "ContactCylinder"
            } else {
                "ContactSphere"
            };
            let _ = writeln!(
                contact,
                "      <{kind} name=\"{}\"><socket_frame>{}</socket_frame><location>{}</location><orientation>{}</orientation><radius>{}</radius></{kind}>",
                escape(&name),
                frame_path(model, surface.frame.body),
                v3(&surface.frame.location),
                v3(&Vector3::from(xyz_angles(&surface.frame.orientation))),
                format_number(surface.radius)
            );
            let hint = scholz_hint(model, frames, muscle, surface);
            let _ = writeln!(
                o,
                "          <Scholz2015GeometryPathObstacle name=\"obstacle_{s}\"><socket_contact_geometry>/contactgeometryset/{}</socket_contact_geometry><contact_hint>{}</contact_hint></Scholz2015GeometryPathObstacle>",
                escape(&name),
                v3(&hint)
            );
        }
    }
    let _ = writeln!(o, "        </path_elements></Scholz2015GeometryPath>");
}

/// A `GeometryPath`: the path points and, with an obstacle, a `PathWrap` per surface over a
/// wrap object of its body (written to `wrap_objects`).
fn classic_path(
    o: &mut String,
    wrap_objects: &mut [String],
    model: &Model,
    frames: &Frames,
    muscle: usize,
    surfaces: Option<&[Surface]>,
) {
    let m = &model.muscles[muscle];
    let _ = writeln!(
        o,
        "        <GeometryPath name=\"path\"><PathPointSet><objects>"
    );
    for (k, p) in m.path.points.iter().enumerate() {
        o.push_str("          ");
        o.push_str(&path_point(
            model,
            &format!("{}_point{}", m.name, k),
            p.body,
            &p.location,
        ));
    }
    let _ = write!(o, "        </objects></PathPointSet>");
    if let Some(list) = surfaces {
        let _ = write!(o, "<PathWrapSet><objects>");
        for (s, surface) in list.iter().enumerate() {
            let name = format!("{}_wrap{}", m.name, s);
            let translation = v3(&surface.frame.location);
            let rotation = v3(&Vector3::from(xyz_angles(&surface.frame.orientation)));
            let object = match surface.cylinder {
                Some(length) => format!(
                    "<WrapCylinder name=\"{}\"><xyz_body_rotation>{rotation}</xyz_body_rotation><translation>{translation}</translation><quadrant>{}</quadrant><radius>{}</radius><length>{}</length></WrapCylinder>",
                    escape(&name),
                    classic_quadrant(model, frames, muscle, s, surface),
                    format_number(surface.radius),
                    format_number(length)
                ),
                None => format!(
                    "<WrapSphere name=\"{}\"><xyz_body_rotation>{rotation}</xyz_body_rotation><translation>{translation}</translation><quadrant>all</quadrant><radius>{}</radius></WrapSphere>",
                    escape(&name),
                    format_number(surface.radius)
                ),
            };
            let _ = writeln!(wrap_objects[surface.frame.body], "        {object}");
            let _ = write!(
                o,
                "<PathWrap name=\"pathwrap{s}\"><wrap_object>{}</wrap_object><method>hybrid</method></PathWrap>",
                escape(&name)
            );
        }
        let _ = write!(o, "</objects></PathWrapSet>");
    }
    let _ = writeln!(o, "</GeometryPath>");
}
