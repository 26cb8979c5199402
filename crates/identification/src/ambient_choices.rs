//! The output-only path's settings chosen from the data, so that a user who
//! gives no band and no Hankel size still gets the fundamental modes:
//! - the band from the peaks of the first singular value of the spectral
//!   matrix (FDD's spectrum, Brincker, Zhang and Andersen 2001) that stand
//!   above its noise floor;
//! - block rows whose lag window spans several periods of the lowest peak
//!   (the correlation functions must hold a decay of the slowest mode for
//!   SSI-cov to realise it; Peeters and De Roeck 1999 take the lags
//!   "sufficiently long" for the same reason).
//!
//! A fixed rule (15 block rows for 6 channels at 128 Hz: 0.12 s, a seventh
//! of a 1.2 Hz mode's period) loses a tall frame's first bending and torsion
//! modes; these choices follow the data instead, and say why.

use crate::ModalError;
use crate::fdd::singular_spectrum;

/// How far a peak of the first singular value stands over the floor (the
/// median line) to count: 10 times, an order of magnitude in power. A
/// threshold, not a measured property of every spectrum: the known cases
/// clear it (this file's test finds both synthetic modes and nothing else),
/// and the choice it drives is printed, so `--band` can overrule it.
pub const PEAK_OVER_FLOOR: f64 = 10.0;

/// Periods of the lowest peak that the lag window spans by default: three
/// periods hold a decay of the slowest mode (its correlation function) long
/// enough to tell it from its neighbours a few per cent away.
pub const LAG_PERIODS: f64 = 3.0;

/// Lag windows the record holds at least for the lag rule to apply: the
/// correlation functions' estimates scatter more as the lag nears the
/// record's length (their variance grows with lag / length, Bendat and
/// Piersol). Set between two measured cases: the real shake-table frame's
/// 22.6 s bonus event holds 28 windows of three periods of its first mode
/// and loses its second mode with the longer window (30 block rows) or
/// all of them (48); the emulated tall frame's 120 s record holds 49 and
/// needs them. Below 40 the record is taken as too short, and the band and
/// block rows are chosen as for the order alone.
pub const MIN_WINDOWS: usize = 40;

/// The most rows the block Hankel matrix may have (block rows times
/// channels): its SVD costs as rows^3, so the bound keeps one realisation
/// to a 1,500-row matrix whatever the channel count.
pub const MAX_HANKEL_ROWS: usize = 1500;

/// The first singular value's peaks above the floor.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectrumPeaks {
    /// The peaks' frequencies, Hz, ascending.
    pub peaks_hz: Vec<f64>,
    /// The floor (the median line of the first singular value), in the
    /// data's unit squared per Hz.
    pub floor: f64,
    /// The spectrum's line spacing, Hz.
    pub resolution_hz: f64,
}

/// The peaks of the first singular value of `y`'s spectral matrix (Welch,
/// Hamming, 65 % overlap) within `band_hz`: each the largest line within
/// three lines either side, [`PEAK_OVER_FLOOR`] times the median line of
/// the band (the noise floor) and as many times the median of the lines
/// within 20 % of its frequency (its background: a spectrum's tails fall
/// by decades between its lowest and highest modes, so one floor for all
/// would take every line below the highest mode for a peak). The segment
/// is the largest power of two within a quarter of the record (at least
/// about nine averages), at most 2^14 samples.
pub fn spectrum_peaks(y: &[Vec<f64>], fs_hz: f64, band_hz: (f64, f64)) -> Result<SpectrumPeaks, ModalError> {
    let n = y.first().map_or(0, Vec::len);
    if n < 64 {
        return Err(ModalError::Input(format!("{n} samples are too few for a spectrum (64 at least)")));
    }
    let mut segment = 1usize << 14;
    while segment > 64 && segment > n / 4 {
        segment /= 2;
    }
    let s = singular_spectrum(y, fs_hz, segment)?;
    let lines: Vec<usize> =
        (2..s.s1.len()).filter(|&k| s.freq_hz[k] >= band_hz.0 && s.freq_hz[k] <= band_hz.1).collect();
    let median = |ks: &mut Vec<f64>| {
        ks.sort_by(f64::total_cmp);
        ks.get(ks.len() / 2).copied().unwrap_or(0.0)
    };
    let floor = median(&mut lines.iter().map(|&k| s.s1[k]).collect());
    let last = s.s1.len() - 1;
    let peaks_hz = lines
        .iter()
        .copied()
        .filter(|&k| {
            let (lo, hi) = (k.saturating_sub(3).max(1), (k + 3).min(last));
            let w = (k / 5).max(8);
            let background = median(&mut s.s1[k.saturating_sub(w).max(1)..=(k + w).min(last)].to_vec());
            s.s1[k] > PEAK_OVER_FLOOR * floor.max(background) && (lo..=hi).all(|j| j == k || s.s1[j] < s.s1[k])
        })
        .map(|k| s.freq_hz[k])
        .collect();
    Ok(SpectrumPeaks { peaks_hz, floor, resolution_hz: fs_hz / segment as f64 })
}

/// The block rows of a covariance Hankel matrix, and why: enough for
/// `max_order` with `refs` reference channels, and for a lag window of
/// [`LAG_PERIODS`] periods of `lowest_hz` at the step `dt_s`, within
/// [`MAX_HANKEL_ROWS`] rows of `outputs` channels and a [`MIN_WINDOWS`]th
/// of the `samples` (never fewer than the order needs).
pub fn block_rows(
    lowest_hz: Option<f64>,
    dt_s: f64,
    outputs: usize,
    refs: usize,
    max_order: usize,
    samples: usize,
) -> (usize, String) {
    let for_order = (max_order.div_ceil(refs.min(outputs).max(1)) + 1).max(2);
    let for_lags = lowest_hz.map_or(0, |f| (LAG_PERIODS / (f * dt_s)).ceil() as usize);
    let limit = (MAX_HANKEL_ROWS / outputs.max(1)).min(samples / MIN_WINDOWS);
    let rows = for_order.max(for_lags.min(limit)).max(2);
    let window = rows as f64 * dt_s;
    let why = match lowest_hz {
        Some(f) if for_lags > limit => format!(
            "{rows} block rows, a lag window of {window:.3} s, {:.1} periods of {f:.3} Hz (the {LAG_PERIODS} asked for would pass {MAX_HANKEL_ROWS} Hankel rows or a {MIN_WINDOWS}th of the record)",
            window * f
        ),
        Some(f) if for_lags >= for_order => {
            format!(
                "{rows} block rows, a lag window of {window:.3} s, {:.1} periods of the lowest peak, {f:.3} Hz",
                window * f
            )
        }
        _ => format!("{rows} block rows, a lag window of {window:.3} s, enough for model orders up to {max_order}"),
    };
    (rows, why)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two modes of known frequency in seeded ambient data, plus white
    /// noise: both peaks are found, within a line, and nothing else.
    #[test]
    fn the_peaks_of_two_known_modes_are_found() {
        let (fs, n) = (100.0, 20_000);
        let shapes = vec![vec![1.0, 0.5], vec![0.7, -1.0]];
        let y = crate::known_systems::ambient(&[(2.0, 0.01), (7.5, 0.01)], &shapes, fs, n, 3);
        let p = spectrum_peaks(&y, fs, (0.0, 50.0)).unwrap();
        assert_eq!(p.peaks_hz.len(), 2, "{p:?}");
        assert!(
            (p.peaks_hz[0] - 2.0).abs() <= p.resolution_hz && (p.peaks_hz[1] - 7.5).abs() <= p.resolution_hz,
            "{p:?}"
        );
    }

    /// Three periods of 1.2 Hz at 50 Hz are 125 block rows; the Hankel
    /// limit and the record's length cap them, and say so.
    #[test]
    fn the_lag_window_spans_three_periods_of_the_lowest_mode() {
        let (rows, why) = block_rows(Some(1.2), 0.02, 6, 6, 80, 30_000);
        assert_eq!(rows, 125, "{why}");
        assert!(why.contains("3.0 periods"), "{why}");
        let (rows, why) = block_rows(Some(0.1), 0.02, 6, 6, 80, 30_000);
        assert_eq!(rows, MAX_HANKEL_ROWS / 6, "{why}");
        assert!(why.contains("would pass"), "{why}");
        // A short record: a MIN_WINDOWS-th of it, but never fewer than the order needs.
        let (rows, _) = block_rows(Some(1.2), 0.02, 6, 6, 80, 4_000);
        assert_eq!(rows, 4_000 / MIN_WINDOWS);
        let (rows, _) = block_rows(Some(1.2), 0.02, 6, 6, 80, 500);
        assert_eq!(rows, 15);
        let (rows, _) = block_rows(None, 0.02, 6, 6, 80, 30_000);
        assert_eq!(rows, 15);
    }
}
