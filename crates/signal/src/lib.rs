//! Signal processing for the identification of Section 3.2: windows, Welch
//! auto- and cross-spectra, the H1 and H2 FRF estimators with coherence
//! (Bendat & Piersol 2010, Ch. 9), free-decay identification by the
//! short-time Fourier transform (after Bucher 2001: the STFT magnitude at a
//! mode's frequency decays as exp(-zeta omega t)), and the modal assurance
//! criterion.
//!
//! Slices in, values out; no I/O.

pub mod frf;
pub mod stft;

pub use frf::{welch_frf, FrfEstimate, WelchOptions};
pub use stft::{identify_decay, spectrum_peak_hz, DecayFit};

/// Errors of the estimators, naming what was wrong with the input.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum SignalError {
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
