//! Classical Rayleigh damping, C = a0 M + a1 K (Section 2, "In the
//! construction of matrix C, classical Rayleigh damping was considered").

use nalgebra::{DMatrix, Matrix2, Vector2};
use serde::{Deserialize, Serialize};

use crate::FrameError;

/// How viscous damping acts once the base is free (the paper's Section 2
/// leaves it open; `data/bearing.toml` and `data/study.toml` name the
/// reading, and the report scores both).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IsolatedDamping {
    /// The fixed-base Rayleigh matrix on the drifts relative to the base:
    /// C = L^T C_fixed L with L = [-Gamma | I].  The isolation DOF is damped
    /// only by the bearing's friction.
    SuperstructureRelative,
    /// alpha M + beta K of the whole isolated model, the base DOF included.
    RayleighWhole,
}

/// Rayleigh coefficients: `alpha_per_s` multiplies M (1/s), `beta_s` K (s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rayleigh {
    /// Coefficient of the mass matrix, 1/s.
    pub alpha_per_s: f64,
    /// Coefficient of the stiffness matrix, s.
    pub beta_s: f64,
}

impl Rayleigh {
    /// Coefficients that give damping ratio `zeta_i` at circular frequency
    /// `omega_i` (rad/s) for the two anchors: solves
    /// zeta = alpha / (2 omega) + beta omega / 2 at both (Chopra 2012, Eq. 11.4.9).
    pub fn from_anchors(omega_a: f64, zeta_a: f64, omega_b: f64, zeta_b: f64) -> Result<Self, FrameError> {
        if !(omega_a > 0.0 && omega_b > 0.0) || (omega_a - omega_b).abs() < 1e-12 * omega_a.max(omega_b) {
            return Err(FrameError::Invalid(format!(
                "Rayleigh anchors need two distinct positive frequencies, got {omega_a} and {omega_b} rad/s"
            )));
        }
        let a = Matrix2::new(0.5 / omega_a, 0.5 * omega_a, 0.5 / omega_b, 0.5 * omega_b);
        let x = a.lu().solve(&Vector2::new(zeta_a, zeta_b)).ok_or(FrameError::Singular("Rayleigh anchor system"))?;
        Ok(Rayleigh { alpha_per_s: x[0], beta_s: x[1] })
    }

    /// Damping ratio (fraction of critical) this damping gives at `omega` rad/s.
    pub fn ratio_at(&self, omega_rad_s: f64) -> f64 {
        self.alpha_per_s / (2.0 * omega_rad_s) + self.beta_s * omega_rad_s / 2.0
    }

    /// C = alpha M + beta K.
    pub fn matrix(&self, mass: &DMatrix<f64>, stiffness: &DMatrix<f64>) -> DMatrix<f64> {
        mass * self.alpha_per_s + stiffness * self.beta_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn anchors_are_reproduced_and_the_formula_holds_between() {
        let r = Rayleigh::from_anchors(10.0, 0.02, 60.0, 0.03).unwrap();
        assert!((r.ratio_at(10.0) - 0.02).abs() < 1e-15);
        assert!((r.ratio_at(60.0) - 0.03).abs() < 1e-15);
        // Closed form of the coefficients (Chopra 2012, Eq. 11.4.9).
        let (wi, wj, zi, zj) = (10.0_f64, 60.0_f64, 0.02, 0.03);
        let alpha = 2.0 * wi * wj * (zi * wj - zj * wi) / (wj * wj - wi * wi);
        let beta = 2.0 * (zj * wj - zi * wi) / (wj * wj - wi * wi);
        assert!((r.alpha_per_s - alpha).abs() < 1e-12);
        assert!((r.beta_s - beta).abs() < 1e-15);
        // Minimum of zeta(omega) lies at sqrt(alpha / beta).
        let w_min = (alpha / beta).sqrt();
        assert!(r.ratio_at(w_min) <= r.ratio_at(w_min * 1.01));
        assert!(r.ratio_at(w_min) <= r.ratio_at(w_min * 0.99));
    }

    #[test]
    fn equal_anchors_are_rejected() {
        assert!(Rayleigh::from_anchors(5.0, 0.01, 5.0, 0.02).is_err());
    }
}
