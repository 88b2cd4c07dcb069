//! Ends inside an obstacle. An origin or insertion within an obstacle's radius has no tangent
//! to it; dropping the obstacle there (the straight line through it, OpenSim's rule) makes the
//! length jump as the end crosses the surface. Instead the obstacle is shrunk to the depth of
//! the deeper end, so that end lies on its surface: at the crossing the radius is the model's, so
//! the length is continuous. The path is still a geodesic over a fixed surface, so its force
//! system stays exact; the radius's dependence on the end adds one term, ∂L/∂r · ∇ρ at that end
//! (ρ its distance from the obstacle's axis or centre), taken by the end's body and, with the
//! opposite sign, by the obstacle's (docs/method.md §3).

use nalgebra::Vector3;

/// How an obstacle measures the depth of a point in its own frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// Distance from the z axis.
    Cylinder,
    /// Distance from the centre.
    Sphere,
    /// A cylinder along −z capped by a hemisphere at the origin: the sphere's measure above the
    /// seam (z > 0), the cylinder's below it.
    Stub,
}

impl Shape {
    /// ρ(x) and its gradient (zero at the axis or centre, where ρ is not differentiable).
    pub fn depth(self, x: &Vector3<f64>) -> (f64, Vector3<f64>) {
        let radial = match self {
            Shape::Sphere => *x,
            Shape::Stub if x.z > 0.0 => *x,
            Shape::Cylinder | Shape::Stub => Vector3::new(x.x, x.y, 0.0),
        };
        let rho = radial.norm();
        let gradient = if rho > 0.0 {
            radial / rho
        } else {
            Vector3::zeros()
        };
        (rho, gradient)
    }
}

/// Which attachment sets a shrunk radius.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    Origin,
    Insertion,
}

/// The radius an obstacle takes at one pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Radius {
    pub radius: f64,
    /// The end that set it, when deeper than the model's radius, and ∇ρ there (obstacle frame).
    pub set_by: Option<(End, Vector3<f64>)>,
}

impl Radius {
    /// The radius `r` of `shape`, shrunk so that neither `p` nor `s` (obstacle frame) is inside.
    pub fn new(shape: Shape, r: f64, p: &Vector3<f64>, s: &Vector3<f64>) -> Radius {
        let (dp, gp) = shape.depth(p);
        let (ds, gs) = shape.depth(s);
        let mut out = Radius {
            radius: r,
            set_by: None,
        };
        if dp < out.radius {
            out = Radius {
                radius: dp,
                set_by: Some((End::Origin, gp)),
            };
        }
        if ds < out.radius {
            out = Radius {
                radius: ds,
                set_by: Some((End::Insertion, gs)),
            };
        }
        out
    }

    /// Whether an end lies inside the model's radius (the geometry is wrong at this pose).
    pub fn shrunk(&self) -> bool {
        self.set_by.is_some()
    }

    /// The gradient of the length with respect to the end that set the radius, through the
    /// radius alone (obstacle frame), given ∂L/∂r of the wrap.
    pub fn pull(&self, d_length_d_radius: f64) -> Option<(End, Vector3<f64>)> {
        self.set_by.map(|(end, g)| (end, g * d_length_d_radius))
    }
}

/// ∂L/∂r of a geodesic over an obstacle that scales with its radius about its origin (a sphere,
/// a stub): L(λp, λs, λr) = λL, so by Euler's theorem on homogeneous functions
/// r ∂L/∂r = L − ∇ₚL·p − ∇ₛL·s, with ∇ₚL = −e_p and ∇ₛL = e_s (the unit directions leaving p and
/// arriving at s).
pub fn d_length_d_radius_scaling(
    length: f64,
    p: &Vector3<f64>,
    s: &Vector3<f64>,
    e_p: &Vector3<f64>,
    e_s: &Vector3<f64>,
    r: f64,
) -> f64 {
    (length + e_p.dot(p) - e_s.dot(s)) / r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_deeper_end_sets_the_radius() {
        let p = Vector3::new(0.03, 0.0, 1.0);
        let s = Vector3::new(0.0, -0.02, -0.5);
        let r = Radius::new(Shape::Cylinder, 0.05, &p, &s);
        assert_eq!(r.radius, 0.02);
        assert_eq!(
            r.set_by,
            Some((End::Insertion, Vector3::new(0.0, -1.0, 0.0)))
        );
        // The sphere measures from the centre: the same insertion is 0.5 m from it.
        assert!(!Radius::new(Shape::Sphere, 0.05, &p, &s).shrunk());
        let near = Vector3::new(0.0, -0.02, 0.01);
        let r = Radius::new(Shape::Sphere, 0.05, &p, &near);
        assert_eq!(r.radius, near.norm());
        assert_eq!(r.set_by, Some((End::Insertion, near / near.norm())));
        let outside = Radius::new(Shape::Cylinder, 0.01, &p, &s);
        assert!(!outside.shrunk() && outside.radius == 0.01);
        // The stub measures from the centre above its seam and from the axis below it.
        assert_eq!(Shape::Stub.depth(&Vector3::new(0.03, 0.0, 0.04)).0, 0.05);
        assert_eq!(Shape::Stub.depth(&Vector3::new(0.03, 0.0, -0.04)).0, 0.03);
    }
}
