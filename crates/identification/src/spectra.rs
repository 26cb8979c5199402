//! Spectra: windows, the real FFT, the one Welch estimator of the crate
//! (auto- and cross-spectra summed over segments and records, H1, H2 and
//! coherence), the estimators of H1/H2 from summed spectra that the impact
//! FRFs share, and spectral peak picking.

use crate::forced_series::{ForcedSeries, check_alike};
use crate::{C64, FrfSet, ModalError};
pub use rustfft::num_complex::Complex;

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

/// Settings of the Welch estimate for continuous excitation.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct WelchSettings {
    /// Samples per segment (None: the largest power of two, at most 2^16,
    /// that gives at least 4 averages at the overlap per record: enough for
    /// a coherence to mean something, few enough to resolve lightly damped
    /// modes of a short sweep).
    pub segment: Option<usize>,
    /// Overlap, fraction (Section 3.2: 0.65).
    pub overlap: f64,
    /// What is taken off each segment before its window.
    pub detrend: Detrend,
}

/// What is taken off each Welch segment before its window (SciPy's
/// `detrend` of `csd`: 'constant' or False).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Detrend {
    /// The segment's mean: a DC offset of a sensor would otherwise leak into
    /// the low lines through the window's side lobes.
    Mean,
    /// Nothing (the paper's Section 3.2 estimate, of recordings without offset).
    None,
}

impl Default for WelchSettings {
    fn default() -> Self {
        WelchSettings { segment: None, overlap: 0.65, detrend: Detrend::Mean }
    }
}

/// FRFs of random, burst or swept excitation, Hamming-windowed Welch
/// averages summed over every record.
#[derive(Debug, Clone)]
pub struct WelchFrfs {
    /// H1 = G_fx / G_ff per output.
    pub h1: FrfSet,
    /// H2 = G_xx / G_xf per output.
    pub h2: FrfSet,
    /// Ordinary coherence per output and line.
    pub coherence: Vec<Vec<f64>>,
    /// Welch segments averaged over all records.
    pub averages: usize,
    /// Samples per segment.
    pub segment: usize,
    /// Where the force autospectrum stays within 20 dB of its maximum, Hz.
    pub force_band_hz: (f64, f64),
}

/// Welch H1/H2/coherence over one or more records of the same channels
/// (Bendat & Piersol 2010, Eqs. 9.13-9.15): the one Welch estimator of the
/// crate, for continuous excitation and for the paper's hammer FRFs (Section
/// 3.2: Hamming window, 65 % overlap).
pub fn welch_frfs(records: &[ForcedSeries], s: &WelchSettings) -> Result<WelchFrfs, ModalError> {
    let first = records.first().ok_or_else(|| ModalError::Input("no record given".into()))?;
    check_alike(records)?;
    let shortest = records.iter().map(|r| r.force.len()).min().unwrap_or(0);
    if !(0.0..0.95).contains(&s.overlap) {
        return Err(ModalError::Input(format!("overlap {} outside [0, 0.95)", s.overlap)));
    }
    let n = match s.segment {
        Some(n) => n,
        None => {
            let mut n = 1usize << 16;
            while n > 64 && (shortest as f64) < n as f64 * (1.0 + 3.0 * (1.0 - s.overlap)) {
                n /= 2;
            }
            n
        }
    };
    if n < 64 || n > shortest {
        return Err(ModalError::Input(format!(
            "a Welch segment of {n} samples does not fit the shortest record ({shortest} samples; at least 64 needed)"
        )));
    }
    let lines = n / 2 + 1;
    let no = first.responses.len();
    // The force is channel 0 and the one reference: G_xf = sum X conj(F).
    let mut acc = CrossSpectra::new(no + 1, 1, lines);
    let mut fft = RealFft::new(n);
    for r in records {
        let mut channels: Vec<&[f64]> = vec![&r.force];
        channels.extend(r.responses.iter().map(Vec::as_slice));
        acc.add(&channels, &[0], n, s.overlap, s.detrend, &mut fft);
    }
    let gff = acc.auto[0].clone();
    let gxf: Vec<Vec<C64>> = acc.g[1..].iter().map(|g| g[0].clone()).collect();
    let gxx: Vec<Vec<f64>> = acc.auto[1..].to_vec();
    let averages = acc.averages;
    let fs = first.sample_rate_hz;
    let freq: Vec<f64> = (0..lines).map(|k| k as f64 * fs / n as f64).collect();
    let (h1, h2, coherence) = estimators(&gff, &gxf, &gxx);
    let force_band_hz = continuous_band(&freq, &gff);
    Ok(WelchFrfs {
        h1: FrfSet::single_reference(freq.clone(), first.response_names.clone(), &first.force_name, first.kind, h1),
        h2: FrfSet::single_reference(freq, first.response_names.clone(), &first.force_name, first.kind, h2),
        coherence,
        averages,
        segment: n,
        force_band_hz,
    })
}

/// Welch cross-spectra summed over segments (Hamming window): `g[c][j][k]`
/// = sum X_c conj(X_r), r = `refs[j]`, and `auto[c][k]` = sum |X_c|^2 at line k. The
/// one Welch path of the crate: FRFs (the force the one reference) and the
/// output spectral matrix of FDD (every channel a reference) both sum here.
#[derive(Debug, Clone)]
pub struct CrossSpectra {
    /// Cross-spectra of each channel with each reference, per line.
    pub g: Vec<Vec<Vec<C64>>>,
    /// Autospectrum of each channel, per line.
    pub auto: Vec<Vec<f64>>,
    /// Segments summed.
    pub averages: usize,
}

impl CrossSpectra {
    /// Zero sums for `channels` channels, `refs` references and `lines` lines.
    pub fn new(channels: usize, refs: usize, lines: usize) -> CrossSpectra {
        CrossSpectra {
            g: vec![vec![vec![C64::new(0.0, 0.0); lines]; refs]; channels],
            auto: vec![vec![0.0; lines]; channels],
            averages: 0,
        }
    }

    /// Adds the segments of `n` samples (overlapping by `overlap`) of one
    /// record's `channels`, each windowed after `detrend`.
    pub fn add(
        &mut self,
        channels: &[&[f64]],
        refs: &[usize],
        n: usize,
        overlap: f64,
        detrend: Detrend,
        fft: &mut RealFft,
    ) {
        let hop = ((n as f64) * (1.0 - overlap)).round().max(1.0) as usize;
        let win = hamming(n);
        let len = channels.iter().map(|c| c.len()).min().unwrap_or(0);
        let mut start = 0;
        while start + n <= len {
            let seg = |x: &[f64]| -> Vec<f64> {
                let m = match detrend {
                    Detrend::Mean => x[start..start + n].iter().sum::<f64>() / n as f64,
                    Detrend::None => 0.0,
                };
                (0..n).map(|i| (x[start + i] - m) * win[i]).collect()
            };
            let spectra: Vec<Vec<C64>> = channels.iter().map(|c| fft.transform(&seg(c)).to_vec()).collect();
            for (c, xc) in spectra.iter().enumerate() {
                for (j, &rf) in refs.iter().enumerate() {
                    for (g, (x, r)) in self.g[c][j].iter_mut().zip(xc.iter().zip(&spectra[rf])) {
                        *g += x * r.conj();
                    }
                }
                for (a, x) in self.auto[c].iter_mut().zip(xc) {
                    *a += x.norm_sqr();
                }
            }
            self.averages += 1;
            start += hop;
        }
    }
}

/// The summed Welch cross-spectra of one record's `channels` with the
/// channels `refs` ([`CrossSpectra`]), segments of `n` samples.
pub fn cross_spectra(
    channels: &[&[f64]],
    refs: &[usize],
    n: usize,
    overlap: f64,
    detrend: Detrend,
) -> Result<CrossSpectra, ModalError> {
    let len = channels.iter().map(|c| c.len()).min().unwrap_or(0);
    if n < 64 || n > len {
        return Err(ModalError::Input(format!(
            "a Welch segment of {n} samples does not fit the record ({len} samples; at least 64 needed)"
        )));
    }
    if refs.iter().any(|&r| r >= channels.len()) {
        return Err(ModalError::Input("a reference channel is not among the channels".into()));
    }
    let mut acc = CrossSpectra::new(channels.len(), refs.len(), n / 2 + 1);
    acc.add(channels, refs, n, overlap, detrend, &mut RealFft::new(n));
    Ok(acc)
}

/// From the lowest to the highest line where the force autospectrum is
/// within 20 dB of its maximum (a sweep's or a shaped noise's band). Not the
/// contiguous region around the maximum: a shaker's force drops at the
/// structure's resonances, inside the band.
fn continuous_band(freq: &[f64], gff: &[f64]) -> (f64, f64) {
    let max = gff.iter().skip(1).copied().fold(0.0, f64::max);
    let inside: Vec<usize> = (1..gff.len()).filter(|&k| gff[k] >= 0.01 * max).collect();
    let lo = inside.first().copied().unwrap_or(1);
    let hi = inside.last().copied().unwrap_or(gff.len() - 1);
    (freq[lo.min(freq.len() - 1)], freq[hi.min(freq.len() - 1)])
}

/// H1 = G_xf / G_ff, H2 = G_xx / conj(G_xf) and the coherence
/// |G_xf|^2 / (G_ff G_xx) per output from summed spectra (Bendat & Piersol
/// 2010, Eqs. 9.13-9.15); zero where a denominator is.
#[allow(clippy::type_complexity)]
pub(crate) fn estimators(
    gff: &[f64],
    gxf: &[Vec<C64>],
    gxx: &[Vec<f64>],
) -> (Vec<Vec<C64>>, Vec<Vec<C64>>, Vec<Vec<f64>>) {
    let zero = C64::new(0.0, 0.0);
    let h1 =
        gxf.iter().map(|row| row.iter().zip(gff).map(|(x, f)| if *f > 0.0 { x / f } else { zero }).collect()).collect();
    let h2 = gxf
        .iter()
        .zip(gxx)
        .map(|(row, xx)| {
            row.iter()
                .zip(xx)
                .map(|(x, a)| if x.norm_sqr() > 0.0 { C64::new(*a, 0.0) / x.conj() } else { zero })
                .collect()
        })
        .collect();
    let coh = gxf
        .iter()
        .zip(gxx)
        .map(|(row, xx)| {
            row.iter()
                .zip(xx)
                .zip(gff)
                .map(|((x, a), f)| if f * a > 0.0 { x.norm_sqr() / (f * a) } else { 0.0 })
                .collect()
        })
        .collect();
    (h1, h2, coh)
}

/// The `count` largest local maxima of `mag` over `freq` in [f_lo, f_hi],
/// at least `min_sep_hz` apart, ascending in frequency (Hz).
pub fn peak_frequencies(freq: &[f64], mag: &[f64], f_lo: f64, f_hi: f64, count: usize, min_sep_hz: f64) -> Vec<f64> {
    let mut cands: Vec<(f64, f64)> = (1..freq.len().saturating_sub(1))
        .filter(|&k| freq[k] >= f_lo && freq[k] <= f_hi && mag[k] > mag[k - 1] && mag[k] >= mag[k + 1])
        .map(|k| (mag[k], freq[k]))
        .collect();
    cands.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut chosen: Vec<f64> = Vec::new();
    for (_, f) in cands {
        if chosen.iter().all(|c| (c - f).abs() >= min_sep_hz) {
            chosen.push(f);
        }
        if chosen.len() == count {
            break;
        }
    }
    chosen.sort_by(f64::total_cmp);
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FrfKind;

    /// H1, H2 and coherence of `y` over `x` as one record, no detrending.
    fn welch_one(x: &[f64], y: &[f64], fs: f64, segment: usize, overlap: f64) -> WelchFrfs {
        let r = ForcedSeries {
            origin: "test".into(),
            sample_rate_hz: fs,
            force: x.to_vec(),
            force_name: "x".into(),
            responses: vec![y.to_vec()],
            response_names: vec!["y".into()],
            kind: FrfKind::Accelerance,
        };
        welch_frfs(&[r], &WelchSettings { segment: Some(segment), overlap, detrend: Detrend::None }).unwrap()
    }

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
        let est = welch_one(&x, &y, 100.0, 512, 0.65);
        assert!(est.averages > 100);
        for (k, f) in est.h1.freq_hz.iter().enumerate().step_by(16) {
            let w = 2.0 * std::f64::consts::PI * f / 100.0;
            let exact = Complex::new(1.0 + a * w.cos(), -a * w.sin());
            assert!((est.h1.h[0][0][k] - exact).norm() < 0.02, "f = {f}: {} vs {exact}", est.h1.h[0][0][k]);
            assert!(est.coherence[0][k] > 0.95);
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
        let est = welch_one(&x, &y_noisy, 100.0, 256, 0.5);
        let m1 = est.h1.h[0][0].iter().skip(1).map(|h| h.norm()).sum::<f64>() / (est.h1.h[0][0].len() - 1) as f64;
        let m2 = est.h2.h[0][0].iter().skip(1).map(|h| h.norm()).sum::<f64>() / (est.h2.h[0][0].len() - 1) as f64;
        assert!((m1 - 2.0).abs() < 0.03, "H1 {m1}");
        assert!(m2 > 2.1, "H2 is biased up by output noise: {m2}");
    }
}
