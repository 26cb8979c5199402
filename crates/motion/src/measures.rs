//! Peak ground motion and response spectra.

use dynamics::FirstOrderHold;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::Record;

/// PGA (m/s^2), PGV (m/s) and PGD (m), velocity and displacement by
/// trapezoidal integration of the record as given (no baseline correction:
/// NGA-West2 records are already processed).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PeakGroundMotion {
    /// Peak ground acceleration, m/s^2.
    pub pga_m_s2: f64,
    /// Peak ground velocity, m/s.
    pub pgv_m_s: f64,
    /// Peak ground displacement, m.
    pub pgd_m: f64,
}

/// PGA, PGV and PGD of a record (see [`PeakGroundMotion`]).
pub fn peak_ground_motion(r: &Record) -> PeakGroundMotion {
    let (mut v, mut d) = (0.0f64, 0.0f64);
    let (mut pgv, mut pgd) = (0.0f64, 0.0f64);
    let a = &r.accel_m_s2;
    for w in a.windows(2) {
        let v1 = v + 0.5 * (w[0] + w[1]) * r.dt_s;
        d += 0.5 * (v + v1) * r.dt_s;
        v = v1;
        pgv = pgv.max(v.abs());
        pgd = pgd.max(d.abs());
    }
    PeakGroundMotion { pga_m_s2: a.iter().fold(0.0, |m, x| m.max(x.abs())), pgv_m_s: pgv, pgd_m: pgd }
}

/// One point of a response spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpectrumPoint {
    /// The oscillator's natural period, s.
    pub period_s: f64,
    /// Pseudo-acceleration omega^2 max|u|, m/s^2.
    pub psa_m_s2: f64,
}

/// Pseudo-acceleration spectrum at `periods_s` for damping ratio `zeta`:
/// the exact response of each oscillator to the piecewise-linear record
/// (first-order hold, Nigam & Jennings 1969), with the free vibration after
/// the record for one natural period.
pub fn response_spectrum(r: &Record, periods_s: &[f64], zeta: f64) -> Vec<SpectrumPoint> {
    periods_s
        .iter()
        .map(|&t| {
            let w = 2.0 * std::f64::consts::PI / t;
            let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * zeta * w]);
            let b = DVector::from_row_slice(&[0.0, -1.0]);
            let foh = FirstOrderHold::new(&a, &b, r.dt_s);
            let tail = (t / r.dt_s).ceil() as usize;
            let mut input = r.accel_m_s2.clone();
            input.extend(std::iter::repeat_n(0.0, tail));
            let umax = foh.run(&DVector::zeros(2), &input).iter().fold(0.0f64, |m, x| m.max(x[0].abs()));
            SpectrumPoint { period_s: t, psa_m_s2: w * w * umax }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_acceleration_integrates_exactly() {
        let r = Record { description: String::new(), dt_s: 0.01, accel_m_s2: vec![2.0; 101] };
        let p = peak_ground_motion(&r);
        assert!((p.pgv_m_s - 2.0).abs() < 1e-12);
        assert!((p.pgd_m - 1.0).abs() < 1e-12);
    }

    #[test]
    fn short_period_spectrum_tends_to_pga() {
        // A rigid oscillator follows the ground: PSA(T -> 0) = PGA.
        let a: Vec<f64> = (0..2000).map(|i| (i as f64 * 0.01 * 2.0).sin() * 3.0).collect();
        let r = Record { description: String::new(), dt_s: 0.01, accel_m_s2: a };
        let s = response_spectrum(&r, &[0.01], 0.05);
        assert!((s[0].psa_m_s2 / 3.0 - 1.0).abs() < 0.01, "{}", s[0].psa_m_s2);
    }
}
