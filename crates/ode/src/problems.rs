//! Test problems with known solutions: each an [`OdeSystem`] with its exact
//! solution, for checking a solver's accuracy and order of convergence.

use nalgebra::{DMatrix, DVector};

use crate::system::OdeSystem;

/// A damped linear oscillator u'' + 2 zeta wn u' + wn^2 u = 0 in first-order
/// form x = [u, u'] (zeta < 1: underdamped).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedOscillator {
    /// Natural circular frequency, rad/s.
    pub wn_rad_s: f64,
    /// Damping ratio, fraction of critical (0 <= zeta < 1).
    pub zeta: f64,
}

impl DampedOscillator {
    /// The exact state [u, u'] at time t from u(0) = u0, u'(0) = 0.
    pub fn exact(&self, u0: f64, t: f64) -> [f64; 2] {
        let (wn, z) = (self.wn_rad_s, self.zeta);
        let wd = wn * (1.0 - z * z).sqrt();
        let e = (-z * wn * t).exp();
        let (s, c) = (wd * t).sin_cos();
        let u = u0 * e * (c + z * wn / wd * s);
        let v = -u0 * e * wn * wn / wd * s;
        [u, v]
    }
}

impl OdeSystem for DampedOscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &DVector<f64>, dx: &mut DVector<f64>) {
        let (wn, z) = (self.wn_rad_s, self.zeta);
        dx[0] = x[1];
        dx[1] = -wn * wn * x[0] - 2.0 * z * wn * x[1];
    }
    fn jacobian(&self, _t: f64, _x: &DVector<f64>, jac: &mut DMatrix<f64>) {
        let (wn, z) = (self.wn_rad_s, self.zeta);
        jac[(0, 0)] = 0.0;
        jac[(0, 1)] = 1.0;
        jac[(1, 0)] = -wn * wn;
        jac[(1, 1)] = -2.0 * z * wn;
    }
    fn second_order(&self) -> usize {
        1
    }
}

/// Exponential decay x' = -lambda x, with its exact solution x0 exp(-lambda
/// t): with lambda large, a stiff problem on which an explicit method's step
/// is bounded by stability, an L-stable one's by accuracy alone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decay {
    /// The decay rate, 1/s.
    pub lambda_per_s: f64,
}

impl Decay {
    /// The exact solution at t from x(0) = x0.
    pub fn exact(&self, x0: f64, t: f64) -> f64 {
        x0 * (-self.lambda_per_s * t).exp()
    }
}

impl OdeSystem for Decay {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, x: &DVector<f64>, dx: &mut DVector<f64>) {
        dx[0] = -self.lambda_per_s * x[0];
    }
    fn jacobian(&self, _t: f64, _x: &DVector<f64>, jac: &mut DMatrix<f64>) {
        jac[(0, 0)] = -self.lambda_per_s;
    }
}
