//! The point of a straight segment nearest the origin: where an obstacle (at its frame's origin)
//! sits against a path segment, in any number of dimensions (a cylinder's cross-section is 2-D).

use nalgebra::SVector;

/// The point of the segment a–b nearest the origin (a itself when a = b).
pub fn nearest_to_origin<const D: usize>(
    a: &SVector<f64, D>,
    b: &SVector<f64, D>,
) -> SVector<f64, D> {
    let d = b - a;
    let dd = d.norm_squared();
    let t = if dd > 0.0 {
        (-a.dot(&d) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    a + t * d
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector2, Vector3};

    #[test]
    fn inside_the_segment_the_nearest_point_is_the_foot_of_the_perpendicular() {
        let p = nearest_to_origin(&Vector3::new(-1.0, 2.0, 0.0), &Vector3::new(3.0, 2.0, 0.0));
        assert!((p - Vector3::new(0.0, 2.0, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn beyond_an_end_the_nearest_point_is_that_end() {
        let a = Vector2::new(1.0, 1.0);
        let b = Vector2::new(3.0, 2.0);
        assert_eq!(nearest_to_origin(&a, &b), a);
        assert_eq!(nearest_to_origin(&b, &a), a);
        assert_eq!(nearest_to_origin(&b, &b), b);
    }
}
