//! The angle measures of a protocol (docs/method.md §6): atan2(v·toward, v·zero), v from one marker
//! to another in the ground frame, optionally relative to the solved default pose.

use super::forward::Frames;
use crate::model::{AngleMeasure, Model};

/// The measure as seen at `frames`, rad (absolute).
pub fn absolute(model: &Model, frames: &Frames, m: &AngleMeasure) -> f64 {
    let at = |i: usize| frames.point(model.markers[i].body, &model.markers[i].location);
    let v = at(m.to) - at(m.from);
    v.dot(&m.toward).atan2(v.dot(&m.zero))
}

/// The measure as reported: absolute, or minus its value at the default pose (`reference` is
/// the frames of the solved default pose).
pub fn measured(model: &Model, frames: &Frames, reference: &Frames, m: &AngleMeasure) -> f64 {
    let a = absolute(model, frames, m);
    if m.relative_to_default {
        a - absolute(model, reference, m)
    } else {
        a
    }
}
