//! Problems with known solutions, kept as library code so that tests (and
//! anyone checking the model) can use them.

use std::f64::consts::PI;

/// Roots beta_n L of 1 + cos(x) cosh(x) = 0, the clamped-free Euler-Bernoulli
/// beam (Blevins 1979, Table 8-1).
pub const CANTILEVER_BETA_L: [f64; 4] = [1.875_104_068_7, 4.694_091_133_0, 7.854_757_438_2, 10.995_540_734_9];

/// Natural frequency (Hz) of mode `n` (0-based, n < 4) of a uniform
/// cantilever: f = (beta L)^2 / (2 pi L^2) sqrt(EI / mu).
pub fn cantilever_frequency_hz(n: usize, ei_n_m2: f64, mass_per_length_kg_m: f64, length_m: f64) -> f64 {
    let bl = CANTILEVER_BETA_L[n];
    bl * bl / (2.0 * PI * length_m * length_m) * (ei_n_m2 / mass_per_length_kg_m).sqrt()
}

/// Circular frequencies (rad/s) of a two-storey shear building with storey
/// stiffnesses k1, k2 (N/m) and floor masses m1, m2 (kg): the roots of
/// m1 m2 w^4 - (m1 k2 + m2 (k1 + k2)) w^2 + k1 k2 = 0.
pub fn two_storey_shear_omegas(m1: f64, m2: f64, k1: f64, k2: f64) -> [f64; 2] {
    let a = m1 * m2;
    let b = -(m1 * k2 + m2 * (k1 + k2));
    let c = k1 * k2;
    let disc = (b * b - 4.0 * a * c).sqrt();
    [((-b - disc) / (2.0 * a)).sqrt(), ((-b + disc) / (2.0 * a)).sqrt()]
}

/// Lateral stiffness (N/m) of a column clamped at both ends against rotation
/// and sway: 12 EI / h^3.
pub fn fixed_fixed_sway_stiffness(ei_n_m2: f64, height_m: f64) -> f64 {
    12.0 * ei_n_m2 / height_m.powi(3)
}
