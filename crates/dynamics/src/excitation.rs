//! Base excitations u_g''(t) of Eq. (1), m/s^2.

use rand_core::{RngCore, SeedableRng};
use serde::{Deserialize, Serialize};

/// A ground (or shaking-table) acceleration history.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum GroundMotion {
    /// Free vibration.
    None,
    /// a sin(2 pi f t + phase), m/s^2.
    Harmonic {
        /// Amplitude a, m/s^2.
        amplitude_m_s2: f64,
        /// Frequency f, Hz.
        frequency_hz: f64,
        /// Phase at t = 0, rad.
        phase_rad: f64,
    },
    /// Samples at a fixed interval, linearly interpolated, zero after the end.
    Sampled {
        /// Sample interval, s.
        dt_s: f64,
        /// The acceleration at t = 0, dt, 2 dt, ..., m/s^2.
        accel_m_s2: Vec<f64>,
    },
}

impl GroundMotion {
    /// u_g''(t), m/s^2.
    pub fn accel(&self, t: f64) -> f64 {
        match self {
            GroundMotion::None => 0.0,
            GroundMotion::Harmonic { amplitude_m_s2, frequency_hz, phase_rad } => {
                amplitude_m_s2 * (2.0 * std::f64::consts::PI * frequency_hz * t + phase_rad).sin()
            }
            GroundMotion::Sampled { dt_s, accel_m_s2 } => {
                if t < 0.0 || accel_m_s2.is_empty() {
                    return 0.0;
                }
                let s = t / dt_s;
                // t >= 0, so truncation is the floor; `floor` itself is a
                // libm call on the baseline x86-64 target, and this runs at
                // every evaluation of the equations of motion (perf: 3 % of
                // a Table 2 run).
                let i = s as usize;
                if i + 1 >= accel_m_s2.len() {
                    return if i + 1 == accel_m_s2.len() && (s - i as f64) < 1e-12 { accel_m_s2[i] } else { 0.0 };
                }
                let w = s - i as f64;
                accel_m_s2[i] * (1.0 - w) + accel_m_s2[i + 1] * w
            }
        }
    }

    /// The first time after `t_s` where u_g'' has a kink (a sample of a
    /// sampled record), s; `None` for smooth motions and after the record.
    /// Integrators end a step there rather than step across it.
    pub fn next_kink_s(&self, t_s: f64) -> Option<f64> {
        match self {
            GroundMotion::Sampled { dt_s, accel_m_s2 } => next_kink(t_s, *dt_s, 1.0 / dt_s, accel_m_s2.len()),
            _ => None,
        }
    }

    /// Duration of a sampled record, s (infinite for the others).
    pub fn duration_s(&self) -> f64 {
        match self {
            GroundMotion::Sampled { dt_s, accel_m_s2 } => dt_s * accel_m_s2.len().saturating_sub(1) as f64,
            _ => f64::INFINITY,
        }
    }
}

/// t / dt as a sample position (from `per_sample_hz` = 1 / dt, which a run
/// works out once: a division costs more than the rest of a step's input),
/// nudged up by a relative 1e-12 and 1e-9 of a sample so that a time that
/// is a rounded multiple of dt counts as that sample whichever way t / dt
/// was rounded: the one rounding of a time to a sample, for the next kink
/// and for the segment an input starts in.
pub(crate) fn sample_position(t_s: f64, per_sample_hz: f64) -> f64 {
    (t_s * per_sample_hz) * (1.0 + 1e-12) + 1e-9
}

/// The first sample time after `t_s` of a record of `samples` samples at
/// `dt_s` (1 / dt = `per_sample_hz`), s; `None` after its last.
pub(crate) fn next_kink(t_s: f64, dt_s: f64, per_sample_hz: f64, samples: usize) -> Option<f64> {
    let i = floor(sample_position(t_s, per_sample_hz)).max(-1.0) as i64 + 1;
    let i = i.max(0) as usize;
    (i < samples).then_some(i as f64 * dt_s)
}

/// floor(x), without the libm call `f64::floor` is on the baseline x86-64
/// target (this runs at every step of every isolated run): truncation is
/// the floor for 0 <= x < 2^53, where every such f64 is exact in an i64.
pub(crate) fn floor(x: f64) -> f64 {
    if (0.0..9.0e15).contains(&x) { x as i64 as f64 } else { x.floor() }
}

/// A seeded band-limited random acceleration: a sum of sinusoids at every
/// frequency line of the band (resolution 1 / duration) with equal amplitudes
/// and uniformly random phases (Shinozuka & Deodatis 1991, flat spectrum),
/// scaled to the requested rms.  Deterministic for a given seed.
pub fn band_limited_random(
    seed: u64,
    duration_s: f64,
    dt_s: f64,
    f_lo_hz: f64,
    f_hi_hz: f64,
    rms_m_s2: f64,
) -> Vec<f64> {
    let n = (duration_s / dt_s).round() as usize + 1;
    let df = 1.0 / duration_s;
    let k_lo = (f_lo_hz / df).ceil().max(1.0) as usize;
    let k_hi = (f_hi_hz / df).floor() as usize;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let phases: Vec<f64> = (k_lo..=k_hi)
        .map(|_| (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 * std::f64::consts::PI)
        .collect();
    let mut out = vec![0.0; n];
    for (j, phase) in phases.iter().enumerate() {
        let w = 2.0 * std::f64::consts::PI * (k_lo + j) as f64 * df;
        for (i, o) in out.iter_mut().enumerate() {
            *o += (w * i as f64 * dt_s + phase).cos();
        }
    }
    let rms = (out.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    if rms > 0.0 {
        for o in &mut out {
            *o *= rms_m_s2 / rms;
        }
    }
    out
}

/// Output times 0, dt, ..., t_end, s (the step count rounded to the nearest
/// whole number, so that t_end is on the grid up to rounding).
pub fn sample_times(t_end_s: f64, dt_s: f64) -> Vec<f64> {
    let n = (t_end_s / dt_s).round() as usize;
    (0..=n).map(|i| i as f64 * dt_s).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampled_interpolates_and_ends_at_zero() {
        let g = GroundMotion::Sampled { dt_s: 0.1, accel_m_s2: vec![0.0, 1.0, 3.0] };
        assert!((g.accel(0.05) - 0.5).abs() < 1e-12);
        assert!((g.accel(0.15) - 2.0).abs() < 1e-12);
        assert_eq!(g.accel(0.5), 0.0);
        assert!((g.duration_s() - 0.2).abs() < 1e-12);
    }

    #[test]
    fn random_is_seeded_band_limited_and_scaled() {
        let a = band_limited_random(7, 10.0, 0.01, 0.0, 6.0, 0.5);
        let b = band_limited_random(7, 10.0, 0.01, 0.0, 6.0, 0.5);
        let c = band_limited_random(8, 10.0, 0.01, 0.0, 6.0, 0.5);
        assert_eq!(a, b);
        assert_ne!(a, c);
        let rms = (a.iter().map(|v| v * v).sum::<f64>() / a.len() as f64).sqrt();
        assert!((rms - 0.5).abs() < 1e-12);
    }
}
