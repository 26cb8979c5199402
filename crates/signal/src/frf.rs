//! Welch-averaged spectra and the H1 / H2 FRF estimators.

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use serde::Serialize;

use crate::{SignalError, hamming};

/// Segmenting of a Welch estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WelchOptions {
    /// Samples per segment.
    pub segment: usize,
    /// Overlap of consecutive segments, fraction (Section 3.2: 0.65).
    pub overlap: f64,
}

/// An FRF estimate output / input at each frequency line.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfEstimate {
    /// The frequency lines, Hz.
    pub freq_hz: Vec<f64>,
    /// H1 = G_xy / G_xx (x the input): unbiased by output noise.
    pub h1: Vec<Complex<f64>>,
    /// H2 = G_yy / G_yx: unbiased by input noise.
    pub h2: Vec<Complex<f64>>,
    /// Ordinary coherence |G_xy|^2 / (G_xx G_yy).
    pub coherence: Vec<f64>,
    /// Number of averaged segments.
    pub averages: usize,
}

/// H1, H2 and coherence of `output` over `input`, Hamming-windowed Welch
/// averages (Bendat & Piersol 2010, Eqs. 9.13-9.15).
pub fn welch_frf(input: &[f64], output: &[f64], fs_hz: f64, opts: &WelchOptions) -> Result<FrfEstimate, SignalError> {
    let n = opts.segment;
    if input.len() != output.len() {
        return Err(SignalError::Invalid(format!("input has {} samples, output {}", input.len(), output.len())));
    }
    if n < 8 || n > input.len() {
        return Err(SignalError::Invalid(format!("segment of {n} samples does not fit a record of {}", input.len())));
    }
    if !(0.0..0.95).contains(&opts.overlap) {
        return Err(SignalError::Invalid(format!("overlap {} outside [0, 0.95)", opts.overlap)));
    }
    let hop = ((n as f64) * (1.0 - opts.overlap)).round().max(1.0) as usize;
    let w = hamming(n);
    let fft = FftPlanner::new().plan_fft_forward(n);
    let lines = n / 2 + 1;
    let mut gxx = vec![0.0; lines];
    let mut gyy = vec![0.0; lines];
    let mut gxy = vec![Complex::new(0.0, 0.0); lines];
    let mut count = 0;
    let mut start = 0;
    let mut bx = vec![Complex::new(0.0, 0.0); n];
    let mut by = vec![Complex::new(0.0, 0.0); n];
    while start + n <= input.len() {
        for i in 0..n {
            bx[i] = Complex::new(input[start + i] * w[i], 0.0);
            by[i] = Complex::new(output[start + i] * w[i], 0.0);
        }
        fft.process(&mut bx);
        fft.process(&mut by);
        for k in 0..lines {
            gxx[k] += bx[k].norm_sqr();
            gyy[k] += by[k].norm_sqr();
            gxy[k] += bx[k].conj() * by[k];
        }
        count += 1;
        start += hop;
    }
    let freq_hz = (0..lines).map(|k| k as f64 * fs_hz / n as f64).collect();
    let h1 = (0..lines).map(|k| if gxx[k] > 0.0 { gxy[k] / gxx[k] } else { Complex::new(0.0, 0.0) }).collect();
    let h2 = (0..lines)
        .map(|k| if gxy[k].norm() > 0.0 { Complex::new(gyy[k], 0.0) / gxy[k].conj() } else { Complex::new(0.0, 0.0) })
        .collect();
    let coherence =
        (0..lines).map(|k| if gxx[k] * gyy[k] > 0.0 { gxy[k].norm_sqr() / (gxx[k] * gyy[k]) } else { 0.0 }).collect();
    Ok(FrfEstimate { freq_hz, h1, h2, coherence, averages: count })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact FRF of y[k] = x[k] + a x[k-1] (a known linear system).
    #[test]
    fn h1_of_a_known_filter() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let x: Vec<f64> = (0..65536).map(|_| rnd()).collect();
        let a = 0.6;
        let y: Vec<f64> = (0..x.len()).map(|k| x[k] + if k > 0 { a * x[k - 1] } else { 0.0 }).collect();
        let est = welch_frf(&x, &y, 100.0, &WelchOptions { segment: 512, overlap: 0.65 }).unwrap();
        assert!(est.averages > 100);
        for (k, f) in est.freq_hz.iter().enumerate().step_by(16) {
            let w = 2.0 * std::f64::consts::PI * f / 100.0;
            let exact = Complex::new(1.0 + a * w.cos(), -a * w.sin());
            assert!((est.h1[k] - exact).norm() < 0.02, "f = {f}: {} vs {exact}", est.h1[k]);
            assert!(est.coherence[k] > 0.95);
        }
    }

    #[test]
    fn h1_is_unbiased_by_output_noise_h2_by_input_noise() {
        let mut seed = 99u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let x: Vec<f64> = (0..65536).map(|_| rnd()).collect();
        let y: Vec<f64> = x.iter().map(|v| 2.0 * v).collect();
        let y_noisy: Vec<f64> = y.iter().map(|v| v + rnd()).collect();
        let est = welch_frf(&x, &y_noisy, 100.0, &WelchOptions { segment: 256, overlap: 0.5 }).unwrap();
        let m1 = est.h1.iter().skip(1).map(|h| h.norm()).sum::<f64>() / (est.h1.len() - 1) as f64;
        let m2 = est.h2.iter().skip(1).map(|h| h.norm()).sum::<f64>() / (est.h2.len() - 1) as f64;
        assert!((m1 - 2.0).abs() < 0.03, "H1 {m1}");
        assert!(m2 > 2.1, "H2 is biased up by output noise: {m2}");
    }
}
