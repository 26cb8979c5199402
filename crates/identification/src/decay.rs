//! Free-decay identification by the short-time Fourier transform: the
//! paper's Table 1 method (Section 3.2).
//!
//! For a decay x(t) = sum_r A_r exp(-zeta_r w_r t) cos(w_dr t + phi_r), the
//! STFT magnitude at the line of mode r (window short against the decay,
//! long against the spacing of the modes) is proportional to
//! exp(-zeta_r w_r t): a straight line in ln|X| whose slope gives zeta_r w_r
//! (Bucher 2001).  The frequency is the peak of the zero-padded spectrum of
//! the whole decay, refined by parabolic interpolation.

use rayon::prelude::*;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use serde::Serialize;

use crate::ModalError;
use crate::forced_series::ForcedSeries;
use crate::hits::{ImpactOptions, hits_of};
use crate::spectra::{Detrend, WelchFrfs, WelchSettings, hann, peak_frequencies, welch_frfs};
use crate::stats::line_fit;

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
pub fn spectrum_peak_hz(x: &[f64], fs_hz: f64, f_lo: f64, f_hi: f64, padded: usize) -> Result<f64, ModalError> {
    let n = padded.max(x.len()).next_power_of_two();
    let w = hann(x.len());
    let mut buf: Vec<Complex<f64>> =
        (0..n).map(|i| Complex::new(if i < x.len() { x[i] * w[i] } else { 0.0 }, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let df = fs_hz / n as f64;
    let k_lo = (f_lo / df).ceil().max(1.0) as usize;
    let k_hi = ((f_hi / df).floor() as usize).min(n / 2 - 1);
    if k_lo >= k_hi {
        return Err(ModalError::Input(format!("band {f_lo}-{f_hi} Hz holds no spectral line")));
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
pub fn stft_decay(
    x: &[f64],
    fs_hz: f64,
    f_guess_hz: f64,
    half_band_hz: f64,
    window_s: f64,
    hop_s: f64,
    floor_ratio: f64,
) -> Result<DecayFit, ModalError> {
    let f = spectrum_peak_hz(x, fs_hz, f_guess_hz - half_band_hz, f_guess_hz + half_band_hz, 1 << 17)?;
    let nw = (window_s * fs_hz).round() as usize;
    let hop = ((hop_s * fs_hz).round() as usize).max(1);
    if nw < 16 || nw >= x.len() {
        return Err(ModalError::Input(format!("STFT window of {nw} samples does not fit a decay of {}", x.len())));
    }
    let w = hann(nw);
    let omega = 2.0 * std::f64::consts::PI * f / fs_hz;
    let mut times = Vec::new();
    let mut logs = Vec::new();
    let mut first = None;
    let mut start = 0;
    // e^(-i omega n) for the samples the frames have reached: the frames
    // overlap, and each sample's phasor is worked out once, not per frame.
    let mut phasors: Vec<Complex<f64>> = Vec::new();
    while start + nw <= x.len() {
        for n in phasors.len()..start + nw {
            let ph = omega * n as f64;
            phasors.push(Complex::new(ph.cos(), -ph.sin()));
        }
        // A single DFT line at the identified frequency (Goertzel-like sum).
        let mut acc = Complex::new(0.0, 0.0);
        for i in 0..nw {
            acc += phasors[start + i] * (x[start + i] * w[i]);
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
        return Err(ModalError::Input(format!(
            "only {} STFT frames above the noise for the mode near {f:.2} Hz",
            times.len()
        )));
    }
    let (_, slope, se) = line_fit(&times, &logs);
    let w0 = 2.0 * std::f64::consts::PI * f;
    Ok(DecayFit { frequency_hz: f, damping_ratio: -slope / w0, damping_std_error: se / w0, frames: times.len() })
}

/// Overlap of the Hamming-windowed Welch segments of the paper's hammer FRFs
/// (Section 3.2: "65% series overlapping").
pub const PAPER_FRF_OVERLAP: f64 = 0.65;

/// The modes of an impact test identified hit by hit from the free decays
/// that follow each hit (Section 3.2, after Bucher 2001).
#[derive(Debug, Clone)]
pub struct ImpactDecays {
    /// The frequencies the peak picking started from, Hz.
    pub guesses_hz: Vec<f64>,
    /// Per mode: (frequency Hz, damping ratio) of every hit whose decay gave one.
    pub per_impact: Vec<Vec<(f64, f64)>>,
    /// The hits analysed.
    pub impacts: usize,
    /// H1 of each response over the force (Hamming window, 65 % overlap).
    pub frf: WelchFrfs,
}

/// The paper's identification of an impact test: the H1 FRFs' summed
/// magnitude gives a guess of each of `modes` modes; after every hit (found
/// by [`hits_of`] at a fifth of the largest pulse, hits at least 0.5 s
/// apart), the decay from 0.1 s after the hit to 0.1 s before the next (at
/// least 3 s of it) gives each mode's frequency and damping by
/// [`stft_decay`], on the response that responds most at that mode.
pub fn impact_decays(record: &ForcedSeries, modes: usize) -> Result<ImpactDecays, ModalError> {
    let fs = record.sample_rate_hz;
    let force = &record.force;
    let segment = 4096.min(force.len() / 4).max(64);
    let settings = WelchSettings { segment: Some(segment), overlap: PAPER_FRF_OVERLAP, detrend: Detrend::None };
    let frf = welch_frfs(std::slice::from_ref(record), &settings)?;
    let h1 = &frf.h1;
    let sum: Vec<f64> = (0..h1.freq_hz.len()).map(|k| h1.h.iter().map(|h| h[0][k].norm()).sum()).collect();
    let guesses = peak_frequencies(&h1.freq_hz, &sum, 2.0, 0.4 * fs, modes, 2.0);
    if guesses.len() != modes {
        return Err(ModalError::Input(format!("{}: found only {} resonance peaks", record.origin, guesses.len())));
    }
    let options = ImpactOptions { threshold_fraction: 0.2, double_hit_window_s: 0.5, ..ImpactOptions::default() };
    let hits: Vec<usize> =
        hits_of(record, &options)?.iter().filter(|h| h.rejected.is_none()).map(|h| h.sample).collect();
    if hits.len() < 2 {
        return Err(ModalError::Input(format!(
            "{}: fewer than two impacts found in `{}`",
            record.origin, record.force_name
        )));
    }
    // Each impact's decays on their own (in parallel), gathered in impact order.
    let fits: Vec<Vec<Option<(f64, f64)>>> = (0..hits.len())
        .into_par_iter()
        .map(|k| {
            let start = hits[k] + (0.1 * fs) as usize;
            let end = hits.get(k + 1).map_or(force.len(), |n| n.saturating_sub((0.1 * fs) as usize));
            if end <= start + (3.0 * fs) as usize {
                return Vec::new();
            }
            guesses
                .iter()
                .map(|g| {
                    // The response that responds most at this mode gives the cleanest decay.
                    let kline = h1.freq_hz.iter().position(|f| f >= g).unwrap_or(0);
                    let best =
                        (0..h1.h.len()).max_by(|a, b| h1.h[*a][0][kline].norm().total_cmp(&h1.h[*b][0][kline].norm()));
                    let x = &record.responses[best.unwrap_or(0)];
                    stft_decay(&x[start..end], fs, *g, 1.5, 1.0, 0.1, 0.05)
                        .ok()
                        .map(|fit| (fit.frequency_hz, fit.damping_ratio))
                })
                .collect()
        })
        .collect();
    let mut per_impact = vec![Vec::new(); modes];
    for impact in fits {
        for (m, fit) in impact.into_iter().enumerate() {
            per_impact[m].extend(fit);
        }
    }
    Ok(ImpactDecays { guesses_hz: guesses, per_impact, impacts: hits.len(), frf })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decay(modes: &[(f64, f64, f64)], fs: f64, secs: f64) -> Vec<f64> {
        crate::known_systems::free_decay(modes, fs, (fs * secs) as usize, 0.0)
    }

    #[test]
    fn one_mode() {
        let x = decay(&[(6.82, 0.0059, 1.0)], 500.0, 12.0);
        let fit = stft_decay(&x, 500.0, 7.0, 2.0, 1.0, 0.1, 0.02).unwrap();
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
        let a = stft_decay(&x, 500.0, 31.7, 2.0, 1.0, 0.1, 0.05).unwrap();
        let b = stft_decay(&x, 500.0, 36.6, 2.0, 1.0, 0.1, 0.05).unwrap();
        assert!((a.frequency_hz - 31.70).abs() < 0.01 && (a.damping_ratio - 0.0030).abs() < 0.0002, "{a:?}");
        assert!((b.frequency_hz - 36.65).abs() < 0.01 && (b.damping_ratio - 0.0034).abs() < 0.0002, "{b:?}");
    }
}
