//! The frame's FRFs from its modes: the accelerance between two floors as
//! the sum of the modal contributions (Ewins 2000, Eq. 2.83, with Rayleigh
//! damping's ratio at each mode), the numerical side of Fig. 4.

use nalgebra::Complex;

use crate::{LateralMode, Rayleigh};

/// The accelerance H(w) = a_out / f_in, (m/s^2)/N, between floor `out` and
/// floor `input` (0-based floors, levels 1..n) at each frequency (Hz): the
/// sum over `modes` (mass-normalised) of -w^2 phi_out phi_in / (wr^2 - w^2 +
/// 2 i zr wr w), zr the Rayleigh ratio at wr. A floor past the shapes'
/// length contributes nothing.
pub fn accelerance(
    modes: &[LateralMode],
    ray: &Rayleigh,
    out: usize,
    input: usize,
    freq_hz: &[f64],
) -> Vec<Complex<f64>> {
    let two_pi = 2.0 * std::f64::consts::PI;
    freq_hz
        .iter()
        .map(|f| {
            let w = two_pi * f;
            modes
                .iter()
                .map(|m| {
                    let wr = two_pi * m.frequency_hz;
                    let zr = ray.ratio_at(wr);
                    let phi = |k: usize| m.floor_shape.get(k).copied().unwrap_or(0.0);
                    Complex::new(-w * w * phi(out) * phi(input), 0.0) / Complex::new(wr * wr - w * w, 2.0 * zr * wr * w)
                })
                .sum()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One mode at resonance: |H| = phi_out phi_in / (2 zeta), the
    /// textbook peak of an accelerance.
    #[test]
    fn one_mode_peaks_at_its_known_value() {
        let mode = LateralMode { frequency_hz: 5.0, floor_shape: vec![0.3, 0.8], participation: 1.0 };
        // Rayleigh with alpha = 0 and beta chosen for zeta = 2 % at 5 Hz.
        let wr = 2.0 * std::f64::consts::PI * 5.0;
        let ray = Rayleigh { alpha_per_s: 0.0, beta_s: 2.0 * 0.02 / wr };
        let h = accelerance(&[mode], &ray, 1, 0, &[5.0, 50.0]);
        assert!((h[0].norm() - 0.8 * 0.3 / (2.0 * 0.02)).abs() < 1e-9, "{}", h[0].norm());
        // Far above resonance the accelerance tends to phi_out phi_in.
        assert!((h[1].norm() - 0.24).abs() < 0.01, "{}", h[1].norm());
    }
}
