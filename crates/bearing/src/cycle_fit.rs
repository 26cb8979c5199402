//! Fitting the bearing laws to a measured force-displacement record.

use crate::f1;

/// The bearing seen in a slow force-displacement cycle (Fig. 8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleFit {
    /// "Yield" displacement d of Eq. (5), m.
    pub d_m: f64,
    /// Plateau of the restoring force, N.
    pub restoring_max_n: f64,
    /// Plateau of the friction force, N.
    pub friction_n: f64,
    /// rms of the residual force, N.
    pub rms_residual_n: f64,
}

/// Least-squares fit of F = F_s f1(u, d) + F_f f1(y, d), with y the pre-slip
/// variable following u within +-d, over a grid of d (m): at each d the two
/// plateaus are a linear least-squares problem; the d with the smallest
/// residual wins.
pub fn fit_cycles(u_m: &[f64], force_n: &[f64], d_grid_m: &[f64]) -> Option<CycleFit> {
    let mut best: Option<CycleFit> = None;
    for &d in d_grid_m {
        if d <= 0.0 {
            continue;
        }
        let mut y: f64 = 0.0;
        let mut prev = u_m.first().copied().unwrap_or(0.0);
        let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let mut cols = Vec::with_capacity(u_m.len());
        for (&u, &f) in u_m.iter().zip(force_n) {
            y = (y + (u - prev)).clamp(-d, d);
            prev = u;
            let (x1, x2) = (f1(u, d), f1(y, d));
            a11 += x1 * x1;
            a12 += x1 * x2;
            a22 += x2 * x2;
            b1 += x1 * f;
            b2 += x2 * f;
            cols.push((x1, x2, f));
        }
        let det = a11 * a22 - a12 * a12;
        if det.abs() < 1e-12 {
            continue;
        }
        let fs = (a22 * b1 - a12 * b2) / det;
        let ff = (a11 * b2 - a12 * b1) / det;
        let ssr: f64 = cols.iter().map(|(x1, x2, f)| (f - fs * x1 - ff * x2).powi(2)).sum();
        let rms = (ssr / cols.len() as f64).sqrt();
        if best.is_none_or(|b| rms < b.rms_residual_n) {
            best = Some(CycleFit { d_m: d, restoring_max_n: fs, friction_n: ff, rms_residual_n: rms });
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_synthetic_cycle() {
        let (d, fs, ff) = (1.2e-3, 3.24, 0.37);
        let u: Vec<f64> = (0..4000).map(|i| 0.035 * (i as f64 * 0.005).sin()).collect();
        let mut y: f64 = 0.0;
        let mut prev = 0.0;
        let f: Vec<f64> = u
            .iter()
            .map(|&x| {
                y = (y + (x - prev)).clamp(-d, d);
                prev = x;
                fs * f1(x, d) + ff * f1(y, d)
            })
            .collect();
        let grid: Vec<f64> = (1..300).map(|i| i as f64 * 1e-5).collect();
        let fit = fit_cycles(&u, &f, &grid).unwrap();
        assert!((fit.d_m - d).abs() < 1.1e-5, "{fit:?}");
        assert!((fit.restoring_max_n - fs).abs() < 1e-3 && (fit.friction_n - ff).abs() < 1e-3, "{fit:?}");
    }
}
