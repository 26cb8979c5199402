//! Free-decay identification by the short-time Fourier transform.
//!
//! For a decay x(t) = sum_r A_r exp(-zeta_r w_r t) cos(w_dr t + phi_r), the
//! STFT magnitude at the line of mode r (window short against the decay,
//! long against the spacing of the modes) is proportional to
//! exp(-zeta_r w_r t): a straight line in ln|X| whose slope gives zeta_r w_r
//! (Bucher 2001).  The frequency is the peak of the zero-padded spectrum of
//! the whole decay, refined by parabolic interpolation.

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use serde::Serialize;

use crate::{SignalError, hann, line_fit};

/// One mode identified from one free decay.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DecayFit {
    /// Damped natural frequency of the decay, Hz.
    pub frequency_hz: f64,
    /// Fraction of critical.
    pub damping_ratio: f64,
    /// Standard error of the damping ratio from the line fit.
    pub damping_std_error: f64,
    /// STFT frames used in the fit.
    pub frames: usize,
}

/// The frequency (Hz) of the largest spectral peak of `x` within
/// [f_lo, f_hi], from a Hann-windowed FFT zero-padded to `padded` points,
/// refined by a parabola through the log-magnitudes of the three top lines.
pub fn spectrum_peak_hz(x: &[f64], fs_hz: f64, f_lo: f64, f_hi: f64, padded: usize) -> Result<f64, SignalError> {
    let n = padded.max(x.len()).next_power_of_two();
    let w = hann(x.len());
    let mut buf: Vec<Complex<f64>> =
        (0..n).map(|i| Complex::new(if i < x.len() { x[i] * w[i] } else { 0.0 }, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let df = fs_hz / n as f64;
    let k_lo = (f_lo / df).ceil().max(1.0) as usize;
    let k_hi = ((f_hi / df).floor() as usize).min(n / 2 - 1);
    if k_lo >= k_hi {
        return Err(SignalError::Invalid(format!("band {f_lo}-{f_hi} Hz holds no spectral line")));
    }
    let k = (k_lo..=k_hi).max_by(|a, b| buf[*a].norm().total_cmp(&buf[*b].norm())).expect("non-empty band");
    let (a, b, c) = (buf[k - 1].norm().ln(), buf[k].norm().ln(), buf[k + 1].norm().ln());
    let denom = a - 2.0 * b + c;
    let delta = if denom.abs() > 1e-300 { 0.5 * (a - c) / denom } else { 0.0 };
    Ok((k as f64 + delta.clamp(-0.5, 0.5)) * df)
}

/// Identifies one mode near `f_guess_hz` (searched within +-`half_band_hz`)
/// from a free decay `x` sampled at `fs_hz`: STFT frames of `window_s`
/// seconds every `hop_s`, fitted while the magnitude stays above
/// `floor_ratio` times its first value.
pub fn identify_decay(
    x: &[f64],
    fs_hz: f64,
    f_guess_hz: f64,
    half_band_hz: f64,
    window_s: f64,
    hop_s: f64,
    floor_ratio: f64,
) -> Result<DecayFit, SignalError> {
    let f = spectrum_peak_hz(x, fs_hz, f_guess_hz - half_band_hz, f_guess_hz + half_band_hz, 1 << 17)?;
    let nw = (window_s * fs_hz).round() as usize;
    let hop = ((hop_s * fs_hz).round() as usize).max(1);
    if nw < 16 || nw >= x.len() {
        return Err(SignalError::Invalid(format!("STFT window of {nw} samples does not fit a decay of {}", x.len())));
    }
    let w = hann(nw);
    let omega = 2.0 * std::f64::consts::PI * f / fs_hz;
    let mut times = Vec::new();
    let mut logs = Vec::new();
    let mut first = None;
    let mut start = 0;
    while start + nw <= x.len() {
        // A single DFT line at the identified frequency (Goertzel-like sum).
        let mut acc = Complex::new(0.0, 0.0);
        for i in 0..nw {
            let ph = omega * (start + i) as f64;
            acc += Complex::new(ph.cos(), -ph.sin()) * (x[start + i] * w[i]);
        }
        let mag = acc.norm();
        let m0 = *first.get_or_insert(mag);
        if mag < floor_ratio * m0 || mag <= 0.0 {
            break;
        }
        times.push((start as f64 + 0.5 * nw as f64) / fs_hz);
        logs.push(mag.ln());
        start += hop;
    }
    if times.len() < 5 {
        return Err(SignalError::Invalid(format!(
            "only {} STFT frames above the noise for the mode near {f:.2} Hz",
            times.len()
        )));
    }
    let (_, slope, se) = line_fit(&times, &logs);
    let w0 = 2.0 * std::f64::consts::PI * f;
    Ok(DecayFit { frequency_hz: f, damping_ratio: -slope / w0, damping_std_error: se / w0, frames: times.len() })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decay(modes: &[(f64, f64, f64)], fs: f64, secs: f64) -> Vec<f64> {
        (0..(fs * secs) as usize)
            .map(|i| {
                let t = i as f64 / fs;
                modes
                    .iter()
                    .map(|(f, z, a)| {
                        let w = 2.0 * std::f64::consts::PI * f;
                        a * (-z * w * t).exp() * (w * (1.0 - z * z).sqrt() * t).cos()
                    })
                    .sum()
            })
            .collect()
    }

    #[test]
    fn one_mode() {
        let x = decay(&[(6.82, 0.0059, 1.0)], 500.0, 12.0);
        let fit = identify_decay(&x, 500.0, 7.0, 2.0, 1.0, 0.1, 0.02).unwrap();
        assert!((fit.frequency_hz - 6.82 * (1.0f64 - 0.0059 * 0.0059).sqrt()).abs() < 0.005, "{fit:?}");
        assert!((fit.damping_ratio - 0.0059).abs() < 0.0002, "{fit:?}");
    }

    #[test]
    fn two_close_modes_with_noise() {
        let mut x = decay(&[(31.70, 0.0030, 1.0), (36.65, 0.0034, 0.8)], 500.0, 10.0);
        let mut s = 1u64;
        for v in &mut x {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            *v += 0.002 * (((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5);
        }
        let a = identify_decay(&x, 500.0, 31.7, 2.0, 1.0, 0.1, 0.05).unwrap();
        let b = identify_decay(&x, 500.0, 36.6, 2.0, 1.0, 0.1, 0.05).unwrap();
        assert!((a.frequency_hz - 31.70).abs() < 0.01 && (a.damping_ratio - 0.0030).abs() < 0.0002, "{a:?}");
        assert!((b.frequency_hz - 36.65).abs() < 0.01 && (b.damping_ratio - 0.0034).abs() < 0.0002, "{b:?}");
    }
}
