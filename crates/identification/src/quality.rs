//! Indicators that tell a physical mode from a numerical one.
//!
//! - MAC (Allemang & Brown 1982): |a^H b|^2 / ((a^H a)(b^H b)), of complex
//!   shapes ([`mac`]) and of real ones ([`mac_real`], the same formula).
//! - MPC, modal phase collinearity (Pappa, Elliott & Schenk 1993), in the
//!   eigenvalue form: with x, y the real and imaginary parts of the shape,
//!   MPC = ((s1 - s2) / (s1 + s2))^2 for the eigenvalues s1 >= s2 of
//!   [[x.x, x.y], [x.y, y.y]]. 1 for a real (normal) mode, 0 for a shape whose
//!   components point every way in the complex plane.
//! - MPD, mean phase deviation (degrees): the |phi|-weighted mean angle
//!   between each component and the shape's principal direction (the
//!   eigenvector of s1), folded to [0, 90]. 0 for a real mode.
//!
//! A lightly and proportionally damped structure has MPC near 1 and MPD near
//! 0; a numerical pole fitted to noise has neither.

use crate::C64;

/// MAC of two real vectors (mode shapes of a model, or real parts): the
/// complex formula on real values, which it reproduces to the bit.
pub fn mac_real(a: &[f64], b: &[f64]) -> f64 {
    let c = |v: &[f64]| -> Vec<C64> { v.iter().map(|x| C64::new(*x, 0.0)).collect() };
    mac(&c(a), &c(b))
}

/// MAC of two complex vectors; 0 when either is zero.
pub fn mac(a: &[C64], b: &[C64]) -> f64 {
    let ab: C64 = a.iter().zip(b).map(|(x, y)| x.conj() * y).sum();
    let aa: f64 = a.iter().map(|x| x.norm_sqr()).sum();
    let bb: f64 = b.iter().map(|x| x.norm_sqr()).sum();
    if aa == 0.0 || bb == 0.0 { 0.0 } else { ab.norm_sqr() / (aa * bb) }
}

/// The 2 x 2 moment matrix of the real and imaginary parts, its eigenvalues
/// (s1 >= s2) and the angle of s1's eigenvector.
fn principal(phi: &[C64]) -> (f64, f64, f64) {
    let sxx: f64 = phi.iter().map(|p| p.re * p.re).sum();
    let syy: f64 = phi.iter().map(|p| p.im * p.im).sum();
    let sxy: f64 = phi.iter().map(|p| p.re * p.im).sum();
    let tr = sxx + syy;
    let disc = ((sxx - syy).powi(2) + 4.0 * sxy * sxy).sqrt();
    let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    (0.5 * (tr + disc), 0.5 * (tr - disc), angle)
}

/// Modal phase collinearity, in [0, 1]; 0 for a zero vector.
pub fn mpc(phi: &[C64]) -> f64 {
    let (s1, s2, _) = principal(phi);
    if s1 + s2 <= 0.0 { 0.0 } else { ((s1 - s2) / (s1 + s2)).powi(2) }
}

/// Mean phase deviation, degrees in [0, 90]; 0 for a zero vector.
pub fn mpd_deg(phi: &[C64]) -> f64 {
    let (_, _, angle) = principal(phi);
    let (mut num, mut den) = (0.0, 0.0);
    for p in phi {
        let m = p.norm();
        if m == 0.0 {
            continue;
        }
        let mut d = (p.arg() - angle).rem_euclid(std::f64::consts::PI);
        if d > std::f64::consts::FRAC_PI_2 {
            d = std::f64::consts::PI - d;
        }
        num += m * d;
        den += m;
    }
    if den == 0.0 { 0.0 } else { (num / den).to_degrees() }
}

/// The shape rotated so that its largest component is real and positive,
/// scaled to unit largest magnitude.
pub fn normalised(phi: &[C64]) -> Vec<C64> {
    let big = phi.iter().copied().max_by(|a, b| a.norm().total_cmp(&b.norm())).unwrap_or(C64::new(0.0, 0.0));
    if big.norm() == 0.0 {
        return phi.to_vec();
    }
    phi.iter().map(|p| p / big).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mac_of_parallel_and_orthogonal_vectors() {
        assert!((mac_real(&[1.0, 2.0, 3.0], &[-2.0, -4.0, -6.0]) - 1.0).abs() < 1e-15);
        assert!(mac_real(&[1.0, 0.0], &[0.0, 1.0]).abs() < 1e-15);
    }

    #[test]
    fn a_real_mode_has_mpc_one_and_mpd_zero() {
        let rot = C64::from_polar(1.0, 0.7);
        let phi: Vec<C64> = [1.0, -0.5, 0.25, 0.8].iter().map(|v| rot * v).collect();
        assert!((mpc(&phi) - 1.0).abs() < 1e-12);
        assert!(mpd_deg(&phi) < 1e-9);
        assert!(
            (mac(&phi, &[C64::new(2.0, 0.0), C64::new(-1.0, 0.0), C64::new(0.5, 0.0), C64::new(1.6, 0.0)]) - 1.0).abs()
                < 1e-12
        );
    }

    #[test]
    fn components_in_quadrature_have_mpc_zero_and_mpd_45() {
        let phi = [C64::new(1.0, 0.0), C64::new(0.0, 1.0)];
        assert!(mpc(&phi).abs() < 1e-12);
        assert!((mpd_deg(&phi) - 45.0).abs() < 1e-9, "{}", mpd_deg(&phi));
    }
}
