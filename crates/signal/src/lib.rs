//! Signal processing for the identification of Section 3.2: windows, Welch
//! auto- and cross-spectra, the H1 and H2 FRF estimators with coherence
//! (Bendat & Piersol 2010, Ch. 9), free-decay identification by the
//! short-time Fourier transform (after Bucher 2001: the STFT magnitude at a
//! mode's frequency decays as exp(-zeta omega t)), and the modal assurance
//! criterion.
//!
//! Slices in, values out; no I/O.

#![warn(missing_docs)]

pub mod frf;
pub mod stft;

pub use frf::{FrfEstimate, WelchOptions, welch_frf};
pub use rustfft::num_complex::Complex;
pub use stft::{DecayFit, identify_decay, spectrum_peak_hz};

/// Errors of the estimators, naming what was wrong with the input.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum SignalError {
    /// An input that cannot be analysed (the message says why).
    #[error("{0}")]
    Invalid(String),
}

/// The Hamming window of length n (symmetric), as Section 3.2 prescribes.
pub fn hamming(n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![1.0; n];
    }
    (0..n).map(|i| 0.54 - 0.46 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos()).collect()
}

/// The discrete Fourier transform of a real series, lines 0..=n/2
/// (X_k = sum_j x_j exp(-2 pi i j k / n), unscaled), for any length n.
pub fn rfft(x: &[f64]) -> Vec<Complex<f64>> {
    if x.is_empty() {
        return Vec::new();
    }
    RealFft::new(x.len()).transform(x).to_vec()
}

/// The real series of length n whose transform has lines 0..=n/2 equal to
/// `lines` (the inverse of [`rfft`], scaled by 1/n).
pub fn irfft(lines: &[Complex<f64>], n: usize) -> Vec<f64> {
    if n == 0 {
        return Vec::new();
    }
    let mut buf = vec![Complex::new(0.0, 0.0); n];
    for (k, b) in buf.iter_mut().enumerate() {
        let j = if k <= n / 2 { k } else { n - k };
        let v = lines.get(j).copied().unwrap_or_default();
        *b = if k <= n / 2 { v } else { v.conj() };
    }
    rustfft::FftPlanner::new().plan_fft_inverse(n).process(&mut buf);
    buf.iter().map(|c| c.re / n as f64).collect()
}

/// A planned real FFT of one length, for transforming many segments.
pub struct RealFft {
    plan: std::sync::Arc<dyn rustfft::Fft<f64>>,
    buf: Vec<Complex<f64>>,
}

impl RealFft {
    /// A plan for series of `n` samples.
    pub fn new(n: usize) -> RealFft {
        RealFft {
            plan: rustfft::FftPlanner::new().plan_fft_forward(n.max(1)),
            buf: vec![Complex::new(0.0, 0.0); n.max(1)],
        }
    }

    /// Lines 0..=n/2 of the transform of `x` (of the planned length).
    pub fn transform(&mut self, x: &[f64]) -> &[Complex<f64>] {
        let n = self.buf.len();
        for (b, v) in self.buf.iter_mut().zip(x.iter().chain(std::iter::repeat(&0.0))) {
            *b = Complex::new(*v, 0.0);
        }
        self.plan.process(&mut self.buf);
        &self.buf[..n / 2 + 1]
    }
}

/// The Hann window of length n (symmetric).
pub fn hann(n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![1.0; n];
    }
    (0..n).map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos()).collect()
}

/// Modal assurance criterion |a.b|^2 / ((a.a)(b.b)) (Allemang & Brown 1982).
pub fn mac(a: &[f64], b: &[f64]) -> f64 {
    let ab: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let aa: f64 = a.iter().map(|x| x * x).sum();
    let bb: f64 = b.iter().map(|x| x * x).sum();
    if aa == 0.0 || bb == 0.0 { 0.0 } else { ab * ab / (aa * bb) }
}

/// Mean and sample standard deviation.
pub fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / n;
    let s = if v.len() > 1 { (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt() } else { 0.0 };
    (m, s)
}

/// Straight-line least squares y = a + b x: returns (a, b, standard error of b).
pub fn line_fit(x: &[f64], y: &[f64]) -> (f64, f64, f64) {
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let b = sxy / sxx;
    let a = my - b * mx;
    let resid: f64 = x.iter().zip(y).map(|(xi, yi)| (yi - a - b * xi).powi(2)).sum();
    let se = if x.len() > 2 { (resid / (n - 2.0) / sxx).sqrt() } else { f64::NAN };
    (a, b, se)
}

/// The correlation coefficient (Pearson) of two signals over their common
/// length: 1 for proportional signals, -1 for opposite ones, 0 for
/// orthogonal ones, and 0 where either is constant (no variation to
/// correlate), so that the value is always finite.
pub fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    if n == 0 {
        return 0.0;
    }
    let (a, b) = (&a[..n], &b[..n]);
    let ma = a.iter().sum::<f64>() / n as f64;
    let mb = b.iter().sum::<f64>() / n as f64;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    if saa > 0.0 && sbb > 0.0 { sab / (saa * sbb).sqrt() } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mac_of_parallel_and_orthogonal_vectors() {
        assert!((mac(&[1.0, 2.0, 3.0], &[-2.0, -4.0, -6.0]) - 1.0).abs() < 1e-15);
        assert!(mac(&[1.0, 0.0], &[0.0, 1.0]).abs() < 1e-15);
    }

    #[test]
    fn line_fit_recovers_a_line() {
        let x: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| 2.0 - 0.5 * v).collect();
        let (a, b, se) = line_fit(&x, &y);
        assert!((a - 2.0).abs() < 1e-12 && (b + 0.5).abs() < 1e-12 && se < 1e-12);
    }
}

/// Minimises a unimodal `f` on [lo, hi] by golden-section search to an
/// interval of `tol`; returns (argmin, min, evaluations).
pub fn golden_section(mut f: impl FnMut(f64) -> f64, lo: f64, hi: f64, tol: f64) -> (f64, f64, usize) {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (lo, hi);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    let mut n = 2;
    while (b - a).abs() > tol {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
        n += 1;
    }
    if fc < fd { (c, fc, n) } else { (d, fd, n) }
}

/// A one-parameter least-squares fit: the minimiser of the sum of squared
/// residuals `ssr(p)` over [lo, hi], and its 95 % confidence half-width from
/// the curvature of the ssr at the minimum (Gauss-Newton: var(p) =
/// s^2 / (J^T J), s^2 = ssr_min / (n - 1), J^T J = ssr'' / 2).
///
/// The ssr of an oscillating response is far from unimodal (a wrong
/// parameter drifts the phase through whole cycles), so a scan of `grid`
/// points brackets the global minimum before the golden-section search.
pub fn fit_one_parameter(
    mut ssr: impl FnMut(f64) -> f64,
    n_residuals: usize,
    lo: f64,
    hi: f64,
    tol: f64,
    grid: usize,
) -> (f64, f64, f64) {
    let grid = grid.max(3);
    let step = (hi - lo) / (grid - 1) as f64;
    let best = (0..grid).map(|i| (i, ssr(lo + i as f64 * step))).min_by(|a, b| a.1.total_cmp(&b.1)).map_or(0, |b| b.0);
    let a = lo + best.saturating_sub(1) as f64 * step;
    let b = lo + (best + 1).min(grid - 1) as f64 * step;
    let (p, smin, _) = golden_section(&mut ssr, a, b, tol);
    let h = (hi - lo) * 1e-3;
    let curv = (ssr(p + h) - 2.0 * smin + ssr(p - h)) / (h * h);
    let s2 = smin / (n_residuals.saturating_sub(1).max(1)) as f64;
    let half = if curv > 0.0 { 1.96 * (s2 / (curv / 2.0)).sqrt() } else { f64::INFINITY };
    (p, half, smin)
}

#[cfg(test)]
mod fit_tests {
    use super::*;

    #[test]
    fn golden_section_finds_a_parabola_minimum() {
        let (x, fx, _) = golden_section(|x| (x - 0.3).powi(2) + 1.0, 0.0, 1.0, 1e-9);
        // A flat minimum is located only to about sqrt(machine epsilon).
        assert!((x - 0.3).abs() < 1e-6 && (fx - 1.0).abs() < 1e-12);
    }

    #[test]
    fn confidence_of_a_linear_fit() {
        // y = p x + noise, sd 0.1: the 95 % half-width is 1.96 * 0.1 / sqrt(sum x^2).
        let x: Vec<f64> = (1..=100).map(|i| i as f64 / 100.0).collect();
        let mut s = 5u64;
        let noise: Vec<f64> = x
            .iter()
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let u1 = ((s >> 11) as f64 / (1u64 << 53) as f64).max(1e-12);
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let u2 = (s >> 11) as f64 / (1u64 << 53) as f64;
                0.1 * (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
            })
            .collect();
        let y: Vec<f64> = x.iter().zip(&noise).map(|(x, e)| 2.0 * x + e).collect();
        let (p, half, _) =
            fit_one_parameter(|p| x.iter().zip(&y).map(|(x, y)| (y - p * x).powi(2)).sum(), 100, 0.0, 4.0, 1e-10, 9);
        let sxx: f64 = x.iter().map(|v| v * v).sum();
        assert!((p - 2.0).abs() < 3.0 * 0.1 / sxx.sqrt(), "{p}");
        assert!((half / (1.96 * 0.1 / sxx.sqrt()) - 1.0).abs() < 0.25, "{half}");
    }
}
