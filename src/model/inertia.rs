//! Physical admissibility of an inertia tensor.

use super::Body;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// The inertia matrix from OpenSim's order `xx yy zz xy xz yz`.
pub fn inertia_matrix(i: [f64; 6]) -> Matrix3<f64> {
    Matrix3::new(i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2])
}

/// `Ok` when the tensor is positive definite and its principal moments obey the triangle
/// inequality (each at most the sum of the other two, as for any real mass distribution);
/// otherwise the reason, with the principal moments.
pub fn check_inertia(i: [f64; 6]) -> Result<(), String> {
    let mut moments: Vec<f64> = SymmetricEigen::new(inertia_matrix(i))
        .eigenvalues
        .iter()
        .copied()
        .collect();
    moments.sort_by(f64::total_cmp);
    let scale = moments.iter().map(|m| m.abs()).fold(0.0, f64::max);
    let list = moments
        .iter()
        .map(|m| format!("{m:.4e}"))
        .collect::<Vec<_>>()
        .join(", ");
    if moments[0] <= 1e-12 * scale || scale == 0.0 {
        return Err(format!(
            "is not positive definite (principal moments {list} kg·m²)"
        ));
    }
    // Relative slack for rounding in the file's numbers (a thin rod sits exactly on the bound).
    if moments[2] > (moments[0] + moments[1]) * (1.0 + 1e-9) {
        return Err(format!(
            "breaks the triangle inequality: the largest principal moment exceeds the sum of the \
             other two (principal moments {list} kg·m²)"
        ));
    }
    Ok(())
}

/// The body's mass, mass centre and inertia (about the mass centre, matrix elements) with its
/// point masses included (the parallel-axis theorem).
pub fn combined_inertia(b: &Body) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let mass: f64 = b.mass + b.point_masses.iter().map(|p| p.mass).sum::<f64>();
    if b.point_masses.is_empty() || mass == 0.0 {
        return (b.mass, b.mass_center, b.inertia);
    }
    let com = (b.mass * b.mass_center
        + b.point_masses
            .iter()
            .map(|p| p.mass * p.location)
            .sum::<Vector3<f64>>())
        / mass;
    let shift =
        |m: f64, d: Vector3<f64>| m * (d.norm_squared() * Matrix3::identity() - d * d.transpose());
    let mut inertia = b.inertia + shift(b.mass, b.mass_center - com);
    for p in &b.point_masses {
        inertia += shift(p.mass, p.location - com);
    }
    (mass, com, inertia)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_real_bodies_and_rejects_impossible_ones() {
        assert!(check_inertia([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]).is_ok());
        // DAS3's clavicle (das4_v4.osim) read as SimTK matrix elements has principal moments
        // 1.26e-6, 2.26e-5, 3.31e-5 kg·m²: impossible (3.31 > 1.26 + 2.26). With the products'
        // signs flipped (the other convention) it is a valid slender body.
        assert!(
            check_inertia([6.4e-6, 2.63e-5, 2.43e-5, -6.7e-6, -9.5e-6, 2.9e-6])
                .unwrap_err()
                .contains("triangle")
        );
        assert!(check_inertia([6.4e-6, 2.63e-5, 2.43e-5, 6.7e-6, 9.5e-6, -2.9e-6]).is_ok());
        assert!(
            check_inertia([1.0, 1.0, 0.0, 0.0, 0.0, 0.0])
                .unwrap_err()
                .contains("positive definite")
        );
        assert!(check_inertia([1.0, -1.0, 1.0, 0.0, 0.0, 0.0]).is_err());
        assert!(
            check_inertia([1.0, 1.0, 3.0, 0.0, 0.0, 0.0])
                .unwrap_err()
                .contains("triangle")
        );
        // A thin rod: Izz = 0 is not allowed, Ixx = Iyy = Izz·… boundary case is fine.
        assert!(check_inertia([1.0, 1.0, 2.0, 0.0, 0.0, 0.0]).is_ok());
        // Off-diagonal terms that make it indefinite.
        assert!(check_inertia([1.0, 1.0, 1.0, 2.0, 0.0, 0.0]).is_err());
    }
}
