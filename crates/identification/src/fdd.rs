//! Frequency-domain decomposition of output-only data (FDD: Brincker,
//! Zhang & Andersen 2001) and its enhanced form (EFDD: Brincker, Ventura &
//! Andersen 2001), as pyOMA2's `FDD` and `EFDD` compute them.
//!
//! The output spectral matrix G(f) (Welch cross-spectra of every channel
//! with every other, the crate's one Welch path) is decomposed line by
//! line, G = U S U^H. Near a mode its first singular value peaks and its
//! first singular vector is the mode's shape (FDD). EFDD takes the lines
//! around the peak whose first singular vector stays within MAC 0.8 of
//! the peak's (the mode's "SDOF bell"), back to the time domain by the
//! inverse FFT: a free decay of that mode alone, whose zero crossings give
//! the damped frequency and whose extrema's logarithmic decrement gives
//! the damping.

use nalgebra::DMatrix;

use crate::quality::mac;
use crate::spectra::{Detrend, cross_spectra};
use crate::{C64, ModalError};

/// The first singular value and vector of the spectral matrix at every line.
#[derive(Debug, Clone)]
pub struct SingularSpectrum {
    /// The lines, Hz.
    pub freq_hz: Vec<f64>,
    /// First singular value at each line.
    pub s1: Vec<f64>,
    /// First singular vector at each line (a shape).
    pub u1: Vec<Vec<C64>>,
    /// Samples per Welch segment.
    pub segment: usize,
    /// Welch segments averaged.
    pub averages: usize,
}

/// The singular spectrum of channels `y[c]` sampled at `fs_hz`: Welch
/// cross-spectra with a Hamming window of `segment` samples, 65 % overlap,
/// each segment's mean taken off.
pub fn singular_spectrum(y: &[Vec<f64>], fs_hz: f64, segment: usize) -> Result<SingularSpectrum, ModalError> {
    let l = y.len();
    let channels: Vec<&[f64]> = y.iter().map(Vec::as_slice).collect();
    let refs: Vec<usize> = (0..l).collect();
    let c = cross_spectra(&channels, &refs, segment, 0.65, Detrend::Mean)?;
    let lines = segment / 2 + 1;
    let mut s1 = Vec::with_capacity(lines);
    let mut u1 = Vec::with_capacity(lines);
    for k in 0..lines {
        let g = DMatrix::from_fn(l, l, |i, j| c.g[i][j][k]);
        // nalgebra's SVD panics on a NaN; data whose squares overflow
        // (magnitudes near 1e154 and above) give one here.
        if !g.iter().all(|v| v.re.is_finite() && v.im.is_finite()) {
            return Err(ModalError::Numerical(format!(
                "the spectral matrix is not finite at {:.4} Hz: the data's magnitudes overflow its products",
                k as f64 * fs_hz / segment as f64
            )));
        }
        let svd = g.svd(true, false);
        let u = svd.u.ok_or_else(|| ModalError::Numerical("the spectral matrix's SVD did not converge".into()))?;
        let top = (0..l).max_by(|a, b| svd.singular_values[*a].total_cmp(&svd.singular_values[*b])).unwrap_or(0);
        s1.push(svd.singular_values[top]);
        u1.push((0..l).map(|i| u[(i, top)]).collect());
    }
    Ok(SingularSpectrum {
        freq_hz: (0..lines).map(|k| k as f64 * fs_hz / segment as f64).collect(),
        s1,
        u1,
        segment,
        averages: c.averages,
    })
}

/// One mode by FDD and EFDD.
#[derive(Debug, Clone, serde::Serialize)]
pub struct FddMode {
    /// FDD: the line where the first singular value peaks, Hz.
    pub fdd_hz: f64,
    /// EFDD: the natural frequency from the SDOF bell's zero crossings, Hz.
    pub efdd_hz: Option<f64>,
    /// EFDD: the damping ratio from its logarithmic decrement.
    pub efdd_damping_ratio: Option<f64>,
    /// Lines in the SDOF bell (MAC >= 0.8 with the peak's vector).
    pub bell_lines: usize,
    /// The shape: the first singular vector at the peak.
    #[serde(serialize_with = "crate::ser::complex_vec")]
    pub shape: Vec<C64>,
}

/// The FDD peak nearest each of `guesses_hz` (within 3 % or 3 lines) and
/// its EFDD estimate.
pub fn fdd_at(s: &SingularSpectrum, guesses_hz: &[f64]) -> Vec<FddMode> {
    let df = s.freq_hz[1] - s.freq_hz[0];
    guesses_hz
        .iter()
        .map(|&g| {
            let w = (0.03 * g).max(3.0 * df);
            let lo = ((g - w) / df).floor().max(1.0) as usize;
            let hi = (((g + w) / df).ceil() as usize).min(s.s1.len() - 2);
            let peak = (lo..=hi).max_by(|a, b| s.s1[*a].total_cmp(&s.s1[*b])).unwrap_or(lo);
            efdd(s, peak)
        })
        .collect()
}

/// EFDD at the peak line `peak`: the bell, its correlation function, the
/// crossings and the decrement.
fn efdd(s: &SingularSpectrum, peak: usize) -> FddMode {
    const MAC_BELL: f64 = 0.8;
    let phi = &s.u1[peak];
    let (mut a, mut b) = (peak, peak);
    while a > 1 && mac(&s.u1[a - 1], phi) >= MAC_BELL {
        a -= 1;
    }
    while b + 1 < s.s1.len() - 1 && mac(&s.u1[b + 1], phi) >= MAC_BELL {
        b += 1;
    }
    let n = 2 * (s.s1.len() - 1);
    // A real, even spectrum: the bell at +f and -f, zero elsewhere.
    let mut buf: Vec<rustfft::num_complex::Complex<f64>> = vec![rustfft::num_complex::Complex::new(0.0, 0.0); n];
    for k in a..=b {
        buf[k].re = s.s1[k];
        buf[n - k].re = s.s1[k];
    }
    rustfft::FftPlanner::new().plan_fft_inverse(n).process(&mut buf);
    let dt = 1.0 / (n as f64 * (s.freq_hz[1] - s.freq_hz[0]));
    let r: Vec<f64> = buf.iter().take(n / 2).map(|c| c.re).collect();
    let (f, z) = decrement(&r, dt);
    FddMode { fdd_hz: s.freq_hz[peak], efdd_hz: f, efdd_damping_ratio: z, bell_lines: b - a + 1, shape: phi.clone() }
}

/// The damped-frequency and damping of a decaying correlation function
/// `r` (sampled every `dt`): crossings and extrema while the envelope is
/// between 90 % and 10 % of its start (the part that is neither the bell's
/// truncation nor noise), natural frequency from the crossing times' line
/// fit, damping from ln|extrema| against time.
fn decrement(r: &[f64], dt: f64) -> (Option<f64>, Option<f64>) {
    let r0 = r.first().copied().unwrap_or(0.0).abs();
    if r0 <= 0.0 {
        return (None, None);
    }
    let mut crossings = Vec::new();
    let mut extrema: Vec<(f64, f64)> = Vec::new();
    for i in 1..r.len().saturating_sub(1) {
        if r[i - 1] * r[i] < 0.0 {
            crossings.push(dt * (i as f64 - 1.0 + r[i - 1] / (r[i - 1] - r[i])));
        }
        let e = r[i].abs();
        if e >= r[i - 1].abs() && e >= r[i + 1].abs() && e > 0.0 {
            if e < 0.1 * r0 {
                break;
            }
            if e <= 0.9 * r0 {
                extrema.push((i as f64 * dt, e.ln()));
            }
        }
    }
    let last = extrema.last().map_or(0.0, |e| e.0);
    let crossings: Vec<f64> = crossings.into_iter().filter(|t| *t <= last).collect();
    if crossings.len() < 4 || extrema.len() < 4 {
        return (None, None);
    }
    let idx: Vec<f64> = (0..crossings.len()).map(|k| k as f64).collect();
    let (_, half_period, _) = crate::stats::line_fit(&idx, &crossings);
    let fd = 1.0 / (2.0 * half_period);
    let (t, l): (Vec<f64>, Vec<f64>) = extrema.into_iter().unzip();
    let (_, slope, _) = crate::stats::line_fit(&t, &l);
    // Extrema of |r| come every half period: slope = -zeta omega_n.
    let sigma = -slope;
    let wd = 2.0 * std::f64::consts::PI * fd;
    let wn = (wd * wd + sigma * sigma).sqrt();
    let z = sigma / wn;
    if !(z.is_finite() && wn.is_finite()) || z <= 0.0 {
        return (Some(fd), None);
    }
    (Some(wn / (2.0 * std::f64::consts::PI)), Some(z))
}
