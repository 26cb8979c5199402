//! FDD and EFDD beside SSI-cov's modes of an output-only test (Brincker,
//! Zhang and Andersen 2001): a row per mode, with EFDD's damping given only
//! where the spectrum's lines resolve it, and named where it and SSI-cov's
//! disagree.

use identification::analysis::{FddRow, ModeRow};

/// The half-power lines EFDD's damping needs: its bell is cut out of the
/// first singular value, so a half-power band narrower than one line is
/// the window's main lobe, not the mode's. Measured: the synthetic shear
/// building's bands of 2-7 lines give EFDD's damping within 40 % of the
/// truth; a tall frame's bands of 0.2 line gave ten times SSI-cov's.
const EFDD_MIN_HALF_POWER_LINES: f64 = 1.0;

/// EFDD's damping error, as a share of it: on the synthetic shear building
/// of known modes the tests hold EFDD's damping within 40 % of the truth.
const EFDD_DAMPING_ERROR: f64 = 0.4;

/// EFDD's damping beside SSI-cov's is named in a warning, where SSI-cov's
/// standard deviation is not known (a record too short for its blocks),
/// when one is more than twice the other: on the synthetic shear building
/// the tests hold EFDD's damping within 40 % of the truth and SSI-cov's
/// within 20 %, so there they differ by at most 1.2 / 0.6 = 2. Where it is
/// known, the bound is EFDD's 40 % and three of SSI-cov's deviations.
const EFDD_SSI_DAMPING_FACTOR: f64 = 2.0;

/// FDD and EFDD at each of `modes` on the responses `y` sampled at
/// `fs_hz` (Welch segments as long as the record allows with 16 averages
/// at 65 % overlap), what EFDD cannot resolve and where it disagrees told
/// in `warnings`; no rows for one channel or a record under 256 samples.
pub(crate) fn fdd_rows(y: &[Vec<f64>], fs_hz: f64, modes: &[ModeRow], warnings: &mut Vec<String>) -> Vec<FddRow> {
    let n = y.first().map_or(0, Vec::len);
    let mut segment = 1usize << 14;
    while segment > 256 && (n as f64) < segment as f64 * (1.0 + 15.0 * 0.35) {
        segment /= 2;
    }
    if segment > n || y.len() < 2 {
        return Vec::new();
    }
    let Ok(s) = identification::fdd::singular_spectrum(y, fs_hz, segment) else { return Vec::new() };
    let guesses: Vec<f64> = modes.iter().map(|m| m.frequency_hz).collect();
    let line_hz = fs_hz / s.segment as f64;
    identification::fdd::fdd_at(&s, &guesses)
        .into_iter()
        .zip(modes)
        .map(|(f, m)| {
            let ssi: Vec<identification::C64> =
                m.shape.iter().map(|(_, re, im)| identification::C64::new(*re, *im)).collect();
            // The half-power band SSI-cov's damping gives the mode, in lines.
            let lines = 2.0 * m.damping_percent / 100.0 * m.frequency_hz / line_hz;
            let mut damping = f.efdd_damping_ratio.map(|z| 100.0 * z);
            if let Some(z) = damping {
                if lines < EFDD_MIN_HALF_POWER_LINES {
                    warnings.push(format!(
                        "mode {} ({:.3} Hz): EFDD's damping ({z:.2} %) is not given: the half-power band of SSI-cov's {:.2} % spans {lines:.1} line(s) of {line_hz:.4} Hz, fewer than the {EFDD_MIN_HALF_POWER_LINES} its bell needs (a longer record gives finer lines)",
                        m.mode, m.frequency_hz, m.damping_percent
                    ));
                    damping = None;
                } else if let Some(sd) = m.damping_sd_percent {
                    // SSI-cov's own uncertainty known: the two disagree when
                    // they lie further apart than EFDD's measured 40 % and
                    // three of SSI-cov's standard deviations together.
                    let apart = (z - m.damping_percent).abs();
                    if apart > EFDD_DAMPING_ERROR * z + 3.0 * sd {
                        warnings.push(format!(
                            "mode {} ({:.3} Hz): EFDD's damping {z:.2} % and SSI-cov's {:.2} % (sd {sd:.3} %) lie {apart:.2} % apart, more than EFDD's 40 % and three of SSI-cov's standard deviations: trust neither without a longer record",
                            m.mode, m.frequency_hz, m.damping_percent
                        ));
                    }
                } else if z > EFDD_SSI_DAMPING_FACTOR * m.damping_percent || m.damping_percent > EFDD_SSI_DAMPING_FACTOR * z {
                    warnings.push(format!(
                        "mode {} ({:.3} Hz): EFDD's damping {z:.2} % and SSI-cov's {:.2} % differ by more than a factor {EFDD_SSI_DAMPING_FACTOR}: trust neither without a longer record",
                        m.mode, m.frequency_hz, m.damping_percent
                    ));
                }
            }
            FddRow {
                mode: m.mode,
                fdd_hz: f.fdd_hz,
                efdd_hz: f.efdd_hz,
                efdd_damping_percent: damping,
                mac_with_ssi: identification::quality::mac(&f.shape, &ssi),
            }
        })
        .collect()
}
