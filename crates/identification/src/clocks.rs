//! Sensors whose clocks are not aligned, found from the modes they gave.
//!
//! A lightly damped structure's modes are nearly real: at every mode, two
//! sensors move in phase or in opposition. A sensor whose samples are
//! stamped `tau` late shows every mode's component turned by -360 f tau
//! degrees, a phase that grows in proportion to the mode's frequency. So
//! the phases of a channel's shape components relative to a reference
//! channel, taken modulo 180 degrees (the sign of a real mode is free),
//! are fitted by the one delay tau that explains them all; where that fit
//! is close and the phases without a delay are not, the channel's clock is
//! off by tau. Cross-correlating the records cannot tell this from the
//! structure's own lag (a resonant frame's correlation oscillates); the
//! modes can, because a delay is the one phase that is linear in frequency.

use crate::C64;
pub use crate::analysis::ClockOffset;
use crate::analysis::ModeRow;

/// At least this many modes: one unknown against phases known modulo 180
/// degrees needs more than two to be told from chance.
pub const MIN_MODES: usize = 3;
/// The offset must leave at most this RMS of the phases unexplained, deg:
/// a real mode identified from noisy data keeps a few degrees of phase
/// (the known-answer tests' MPD), so 15 is a clear fit.
pub const MAX_RESIDUAL_DEG: f64 = 15.0;
/// And explain at least this share of them: without the offset the phases
/// must be three times as far from real.
pub const MIN_IMPROVEMENT: f64 = 3.0;
/// An offset under half a sample is not reported: it is within what the
/// sensors' own filters and non-proportional damping give.
pub const MIN_SAMPLES: f64 = 0.5;

/// A phase in degrees wrapped to [-90, 90): a real mode's sign is free.
fn wrap180(deg: f64) -> f64 {
    (deg + 90.0).rem_euclid(180.0) - 90.0
}

/// The clock offsets the modes' shapes show, relative to the channel with
/// the largest shape components, for data sampled at `fs_hz`: only those
/// that pass [`MIN_MODES`], [`MAX_RESIDUAL_DEG`], [`MIN_IMPROVEMENT`] and
/// [`MIN_SAMPLES`].
pub fn clock_offsets(modes: &[ModeRow], fs_hz: f64) -> Vec<ClockOffset> {
    let Some(first) = modes.first() else { return Vec::new() };
    let channels: Vec<&str> = first.shape.iter().map(|(c, ..)| c.as_str()).collect();
    if modes.len() < MIN_MODES || channels.len() < 2 || fs_hz.is_nan() || fs_hz <= 0.0 {
        return Vec::new();
    }
    let value = |m: &ModeRow, c: usize| m.shape.get(c).map_or(C64::new(0.0, 0.0), |(_, re, im)| C64::new(*re, *im));
    let strength = |c: usize| modes.iter().map(|m| value(m, c).norm()).sum::<f64>();
    let reference = (0..channels.len()).max_by(|a, b| strength(*a).total_cmp(&strength(*b))).unwrap_or(0);
    let f_max = modes.iter().map(|m| m.frequency_hz).fold(0.0, f64::max);
    // At one mode, delays 1/(2 f) apart give the same phase modulo 180; over
    // several modes only the true one fits them all. Search +-20 samples
    // (offsets of a join that lined up the files' rows), at steps that turn
    // the highest mode by 0.25 degrees.
    let span = 20.0 / fs_hz;
    // Modes below Nyquist need at most 14,400 steps a side; a caller's
    // modes far above it (not from this crate) are bounded, not followed.
    let count = ((span * 360.0 * f_max / 0.25).ceil() as i64).clamp(1, 50_000);
    let step = span / count as f64;
    let mut out = Vec::new();
    for (c, name) in channels.iter().enumerate().filter(|(c, _)| *c != reference) {
        // (frequency, phase relative to the reference, weight) per mode.
        let points: Vec<(f64, f64, f64)> = modes
            .iter()
            .filter_map(|m| {
                let (a, r) = (value(m, c), value(m, reference));
                (a.norm() > 0.0 && r.norm() > 0.0)
                    .then(|| (m.frequency_hz, (a / r).arg().to_degrees(), a.norm() * r.norm()))
            })
            .collect();
        if points.len() < MIN_MODES {
            continue;
        }
        let rms = |tau: f64| -> f64 {
            let (num, den) = points.iter().fold((0.0, 0.0), |(n, d), (f, phase, w)| {
                let e = wrap180(phase + 360.0 * f * tau);
                (n + w * e * e, d + w)
            });
            (num / den).sqrt()
        };
        let best = (-count..=count).map(|k| k as f64 * step).min_by(|a, b| rms(*a).total_cmp(&rms(*b))).unwrap_or(0.0);
        let (residual, without) = (rms(best), rms(0.0));
        let samples = best * fs_hz;
        if residual <= MAX_RESIDUAL_DEG
            && without >= MIN_IMPROVEMENT * residual.max(1.0)
            && samples.abs() >= MIN_SAMPLES
        {
            out.push(ClockOffset {
                channel: name.to_string(),
                reference: channels[reference].to_string(),
                offset_s: best,
                samples,
                residual_deg: residual,
                residual_without_deg: without,
                modes: points.len(),
            });
        }
    }
    out
}

/// The warning a clock offset gives, in words.
pub fn warning(o: &ClockOffset) -> String {
    format!(
        "{}: its modal phases grow with frequency as a clock {:.1} ms ({:+.1} samples) {} {} would make them (over {} modes, {:.0} deg left unexplained against {:.0} deg without): the sensors' clocks are not aligned, so the shapes are complex by it; align the files (or their time columns) and identify again",
        o.channel,
        1e3 * o.offset_s.abs(),
        o.samples,
        if o.offset_s > 0.0 { "behind" } else { "ahead of" },
        o.reference,
        o.modes,
        o.residual_deg,
        o.residual_without_deg
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(f: f64, shape: &[(f64, f64)]) -> ModeRow {
        ModeRow {
            mode: 1,
            frequency_hz: f,
            damping_percent: 1.0,
            frequency_sd_hz: None,
            damping_sd_percent: None,
            estimates: None,
            mpc: 1.0,
            mpd_deg: 0.0,
            contribution: 0.3,
            local_share: 0.5,
            stable_links: 5,
            order: 20,
            shape: shape.iter().enumerate().map(|(i, (re, im))| (format!("c{i}"), *re, *im)).collect(),
            shape_sd: Vec::new(),
        }
    }

    /// Real modes whose second channel is stamped 2.5 samples late: found,
    /// to the grid; the same modes on one clock: nothing.
    #[test]
    fn a_late_channel_is_found_and_aligned_ones_are_not() {
        let fs = 120.0;
        let tau = 2.5 / fs;
        let freqs = [3.7, 11.3, 16.8, 32.9];
        let signs = [1.0, -1.0, 1.0, -1.0];
        let late: Vec<ModeRow> = freqs
            .iter()
            .zip(signs)
            .map(|(f, s)| {
                let turn = C64::from_polar(0.6 * s, -2.0 * std::f64::consts::PI * f * tau);
                row(*f, &[(1.0, 0.0), (turn.re, turn.im)])
            })
            .collect();
        let found = clock_offsets(&late, fs);
        assert_eq!(found.len(), 1, "{found:?}");
        assert!((found[0].samples - 2.5).abs() < 0.05 && found[0].residual_deg < 1.0, "{found:?}");
        assert!(warning(&found[0]).contains("behind c0"));
        let aligned: Vec<ModeRow> =
            freqs.iter().zip(signs).map(|(f, s)| row(*f, &[(1.0, 0.0), (0.6 * s, 0.02)])).collect();
        assert!(clock_offsets(&aligned, fs).is_empty());
        // Two modes are not enough to tell.
        assert!(clock_offsets(&late[..2], fs).is_empty());
    }
}
