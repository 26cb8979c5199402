//! What an identification run produces, whatever the test: the modal
//! table's rows ([`ModeRow`]), the paper's STFT estimates of free decays
//! ([`StftRow`]), FDD and EFDD beside SSI-cov ([`FddRow`]) and the whole
//! [`Analysis`] the tool prints, writes as JSON and draws.

use serde::Serialize;

use crate::hits::Hit;
use crate::{FrfKind, FrfSet, ModalModel};

/// One mode as the table and the JSON show it.
#[derive(Debug, Clone, Serialize)]
pub struct ModeRow {
    /// Mode number, 1 for the lowest.
    pub mode: usize,
    /// Natural frequency, Hz.
    pub frequency_hz: f64,
    /// Damping ratio, % of critical.
    pub damping_percent: f64,
    /// Standard deviation over the hits (impact), files (averaged FRF or
    /// continuous tests) or decays where more than one estimate exists; for
    /// SSI-cov on one ambient record, the first-order standard deviation
    /// from the covariance of its blocks ([`crate::subspace_uncertainty`];
    /// [`Analysis::uncertainty`] says which).
    pub frequency_sd_hz: Option<f64>,
    /// The damping ratio's standard deviation, %, from the same source.
    pub damping_sd_percent: Option<f64>,
    /// Hits or files whose own FRFs showed this mode, of those analysed.
    pub estimates: Option<(usize, usize)>,
    /// Modal phase collinearity, 0-1.
    pub mpc: f64,
    /// Mean phase deviation, degrees.
    pub mpd_deg: f64,
    /// Share of the synthesised FRFs' energy it carries.
    pub contribution: f64,
    /// Share of the synthesis near the mode's resonance that it carries.
    pub local_share: f64,
    /// Stable links of its chain in the stabilisation diagram.
    pub stable_links: usize,
    /// The model order it was taken from.
    pub order: usize,
    /// Shape per output (normalised complex residue): (channel, re, im).
    pub shape: Vec<(String, f64, f64)>,
    /// The shape's standard deviations per output, (channel, sd of re, sd
    /// of im), where SSI-cov's uncertainty was computed; empty otherwise.
    pub shape_sd: Vec<(String, f64, f64)>,
}

/// A mode's STFT estimate over the free decays: mean and spread of the
/// decays whose STFT line stayed above the noise for five frames.
#[derive(Debug, Clone, Serialize)]
pub struct StftRow {
    /// The mode (as in the modal table).
    pub mode: usize,
    /// Mean damped natural frequency, Hz.
    pub frequency_hz: f64,
    /// Its standard deviation over the decays, Hz.
    pub frequency_sd_hz: Option<f64>,
    /// Mean damping ratio, %.
    pub damping_percent: f64,
    /// Its standard deviation, %.
    pub damping_sd_percent: Option<f64>,
    /// Decays that gave an estimate, of those found.
    pub estimates: (usize, usize),
}

/// A mode of an output-only test by FDD and EFDD, beside SSI-cov's.
#[derive(Debug, Clone, Serialize)]
pub struct FddRow {
    /// The mode (as in the modal table).
    pub mode: usize,
    /// FDD: the peak of the first singular value, Hz.
    pub fdd_hz: f64,
    /// EFDD: natural frequency, Hz (None where its bell gave too few crossings).
    pub efdd_hz: Option<f64>,
    /// EFDD: damping ratio, %.
    pub efdd_damping_percent: Option<f64>,
    /// MAC of FDD's shape (the first singular vector) with SSI-cov's.
    pub mac_with_ssi: f64,
}

/// Everything an identification run produced.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Analysis {
    /// The files analysed.
    pub files: Vec<String>,
    /// Whether any of them is an EMULATED recording.
    pub emulated: bool,
    /// The estimator, in words.
    pub method: String,
    /// The settings chosen from the data where the user gave none, and
    /// why, in one line (output-only tests).
    pub choices: Option<String>,
    /// Where the modal table's standard deviations come from, or why an
    /// ambient record has none, in one line.
    pub uncertainty: Option<String>,
    /// Impact or continuous.
    pub excitation: String,
    /// Receptance, mobility or accelerance (tests with an input).
    pub frf_kind: Option<FrfKind>,
    /// Each unit converted to SI on reading, `file: name [unit] -> si x factor`.
    pub conversions: Vec<String>,
    /// The free decays found (response-only decay tests).
    pub decays: Vec<crate::free_decays::Decay>,
    /// The paper's STFT estimate of each mode over the decays (Bucher 2001).
    pub stft: Vec<StftRow>,
    /// FDD and EFDD at each mode of an output-only test (Brincker et al. 2001).
    pub fdd: Vec<FddRow>,
    /// The stabilisation diagram (not in the JSON).
    #[serde(skip)]
    pub diagram: Option<crate::StabilisationDiagram>,
    /// The band fitted, Hz.
    pub band_hz: (f64, f64),
    /// Exponential window time constant (s) and its added damping at each
    /// mode (percent), taken off the results.
    pub exponential_tau_s: Option<f64>,
    /// The hits found (impact tests), accepted or rejected.
    pub hits: Vec<Hit>,
    /// The estimator's statistics.
    pub estimator: crate::modes::EstimatorStats,
    /// The stabilisation criteria, in words.
    pub criteria: String,
    /// The modes.
    pub modes: Vec<ModeRow>,
    /// Channels whose modal phases are those of a clock offset (time
    /// series; `clocks`).
    pub clock_offsets: Vec<ClockOffset>,
    /// What the user should know.
    pub warnings: Vec<String>,
    /// The modal model (not in the JSON).
    #[serde(skip)]
    pub model: Option<ModalModel>,
    /// The FRFs fitted (not in the JSON).
    #[serde(skip)]
    pub frfs: Option<FrfSet>,
}

impl Analysis {
    /// The band, the estimator's statistics and the synthesis error in one
    /// line, as the tool prints them and the report states them.
    pub fn estimator_summary(&self) -> String {
        let e = &self.estimator;
        // Time series (no FRF kind) count samples of channels; FRFs, lines.
        let data = if self.frf_kind.is_none() {
            format!("{} samples of {} channels", e.lines, e.frfs)
        } else {
            format!("{} lines, {} FRFs", e.lines, e.frfs)
        };
        // Only the time-domain realisations have singular values.
        let values: Vec<String> =
            e.singular_values.iter().map(|v| if *v >= 0.01 { format!("{v:.2}") } else { format!("{v:.1e}") }).collect();
        let singular = if values.is_empty() {
            String::new()
        } else {
            format!("; the realisation's first singular values over the largest: {}", values.join(", "))
        };
        format!(
            "band {:.2}-{:.2} Hz, {data}; {} orders up to {}, {} physical poles, {} stable; synthesis error {:.2} %{singular}",
            self.band_hz.0,
            self.band_hz.1,
            e.orders,
            e.max_order,
            e.poles,
            e.stable_poles,
            100.0 * e.synthesis_error
        )
    }
}

/// A channel whose modal phases are those of a clock offset (found by
/// `clocks::clock_offsets`; here with the other results, so that the
/// results do not use the method).
#[derive(Debug, Clone, Serialize)]
pub struct ClockOffset {
    /// The channel.
    pub channel: String,
    /// The channel it is timed against (the one that moves most).
    pub reference: String,
    /// How late the channel's samples are stamped, s (negative: early).
    pub offset_s: f64,
    /// The same in samples.
    pub samples: f64,
    /// RMS of the phases the offset leaves unexplained, degrees (mod 180).
    pub residual_deg: f64,
    /// RMS of the phases without an offset, degrees (mod 180).
    pub residual_without_deg: f64,
    /// Modes the fit used.
    pub modes: usize,
}
