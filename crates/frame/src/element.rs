//! Element matrices of a straight, vertical Euler-Bernoulli frame element.
//!
//! The paper's columns are vertical (Section 2, Fig. 1), so the usual rotation
//! from element to global axes is a permutation: the element's axial direction
//! is the global vertical `y`, its transverse direction the global `x`.  We
//! therefore assemble the bending part (x, rotation) and the axial part (y)
//! directly instead of carrying a 6x6 rotation matrix that would only shuffle
//! entries.

use nalgebra::{Matrix2, Matrix4};

/// Bending stiffness of an Euler-Bernoulli element, DOFs `[x_i, th_i, x_j, th_j]`
/// (m, rad), units N/m, N, N m/rad.  Przemieniecki (1968), Eq. (5.25).
pub fn bending_stiffness(ei_n_m2: f64, length_m: f64) -> Matrix4<f64> {
    let l = length_m;
    let c = ei_n_m2 / l.powi(3);
    Matrix4::new(
        12.0,
        6.0 * l,
        -12.0,
        6.0 * l, //
        6.0 * l,
        4.0 * l * l,
        -6.0 * l,
        2.0 * l * l, //
        -12.0,
        -6.0 * l,
        12.0,
        -6.0 * l, //
        6.0 * l,
        2.0 * l * l,
        -6.0 * l,
        4.0 * l * l,
    ) * c
}

/// Consistent (cubic Hermite) mass of the bending DOFs `[x_i, th_i, x_j, th_j]`.
/// Przemieniecki (1968), Eq. (11.32); `mass_per_length` in kg/m.
pub fn bending_mass_consistent(mass_per_length_kg_m: f64, length_m: f64) -> Matrix4<f64> {
    let l = length_m;
    let c = mass_per_length_kg_m * l / 420.0;
    Matrix4::new(
        156.0,
        22.0 * l,
        54.0,
        -13.0 * l, //
        22.0 * l,
        4.0 * l * l,
        13.0 * l,
        -3.0 * l * l, //
        54.0,
        13.0 * l,
        156.0,
        -22.0 * l, //
        -13.0 * l,
        -3.0 * l * l,
        -22.0 * l,
        4.0 * l * l,
    ) * c
}

/// Lumped mass of the bending DOFs: half the element's mass on each end's
/// translation, no rotary inertia (the rotations are then condensed out).
pub fn bending_mass_lumped(mass_per_length_kg_m: f64, length_m: f64) -> Matrix4<f64> {
    let half = 0.5 * mass_per_length_kg_m * length_m;
    Matrix4::from_diagonal(&nalgebra::Vector4::new(half, 0.0, half, 0.0))
}

/// Axial bar stiffness `[y_i, y_j]`, N/m.
pub fn axial_stiffness(ea_n: f64, length_m: f64) -> Matrix2<f64> {
    let k = ea_n / length_m;
    Matrix2::new(k, -k, -k, k)
}

/// Axial bar mass `[y_i, y_j]`, consistent (linear shape functions) or lumped.
pub fn axial_mass(mass_per_length_kg_m: f64, length_m: f64, consistent: bool) -> Matrix2<f64> {
    let m = mass_per_length_kg_m * length_m;
    if consistent { Matrix2::new(2.0, 1.0, 1.0, 2.0) * (m / 6.0) } else { Matrix2::new(0.5 * m, 0.0, 0.0, 0.5 * m) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rigid_body_translation_has_no_bending_force() {
        let k = bending_stiffness(3.0, 0.7);
        let u = nalgebra::Vector4::new(1.0, 0.0, 1.0, 0.0);
        assert!((k * u).norm() < 1e-9);
        // Rigid rotation about node i: x_j = L * th.
        let u = nalgebra::Vector4::new(0.0, 1.0, 0.7, 1.0);
        assert!((k * u).norm() < 1e-9);
    }

    #[test]
    fn consistent_mass_integrates_to_element_mass() {
        let m = bending_mass_consistent(2.0, 0.5);
        let u = nalgebra::Vector4::new(1.0, 0.0, 1.0, 0.0);
        // Kinetic energy of a unit rigid translation = total mass.
        assert!(((u.transpose() * m * u)[0] - 1.0).abs() < 1e-12);
        let ma = axial_mass(2.0, 0.5, true);
        let v = nalgebra::Vector2::new(1.0, 1.0);
        assert!(((v.transpose() * ma * v)[0] - 1.0).abs() < 1e-12);
    }
}
