//! What a user's request of the workflow is made of, shared by its parts:
//! the options, a loaded file, and the error that names the file and the
//! fix. (Its own module, so that the forced path in `files` and the
//! output-only path in `response_only` use it without using each other.)

use identification::FrfSet;
use identification::forced_series::Excitation;
use identification::hits::ExpWindow;

/// Why an identification cannot be made, naming the file where one is to blame.
#[derive(Debug, thiserror::Error)]
pub enum IdentifyError {
    /// A file that cannot be read as a recording or an FRF file.
    #[error(transparent)]
    Recording(#[from] recording::RecordingError),
    /// A file (or the files, joined by commas) that cannot be used as it is.
    #[error("{origin}: {reason}")]
    Input {
        /// The file or files.
        origin: String,
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// Files that cannot be identified together.
    #[error("{0}")]
    Together(String),
    /// The estimator's failure on a file's FRFs.
    #[error("{origin}: {error}")]
    Modal {
        /// The file or files.
        origin: String,
        /// The estimator's reason.
        error: identification::ModalError,
    },
}

/// The result of this crate's functions.
pub type Result<T, E = IdentifyError> = std::result::Result<T, E>;

pub(crate) fn input(origin: &str, reason: impl Into<String>) -> IdentifyError {
    IdentifyError::Input { origin: origin.to_string(), reason: reason.into() }
}

pub(crate) fn modal_error(origin: &str) -> impl FnOnce(identification::ModalError) -> IdentifyError + '_ {
    move |error| IdentifyError::Modal { origin: origin.to_string(), error }
}

/// What the user asks of the identification (every field has a default
/// that a file alone determines).
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// The force channel (default: the one channel in N).
    pub force: Option<String>,
    /// The band to fit, Hz (default: the force's useful band, within 20 dB of its peak, or the whole file of measured FRFs).
    pub band_hz: Option<(f64, f64)>,
    /// How many modes (default: every chain that meets the criteria).
    pub modes: Option<usize>,
    /// The highest model order (default: what the lines determine).
    pub max_order: Option<usize>,
    /// `(channel, unit)` for CSV channels whose header carries no unit.
    pub units: Vec<(String, String)>,
    /// Each file adds its own FRFs (a roving test) instead of being averaged.
    pub roving: bool,
    /// Impact or continuous (default: judged from the force).
    pub excitation: Option<Excitation>,
    /// The exponential window of impact records.
    pub exponential: Option<ExpWindow>,
    /// Identify from the responses alone (SSI-cov), whatever the files hold.
    pub output_only: bool,
    /// Response channels to use: a glob (`*`, `?`) on `NAME` or `FILESTEM:NAME`.
    pub channels: Option<String>,
    /// Reference channels of an output-only test (default: every channel).
    pub references: Option<String>,
    /// The base (shake-table) acceleration channel of a base-excited test.
    pub base: Option<String>,
    /// Identify from the free decays only (after the base stops, where
    /// there is a base; after each strike otherwise).
    pub free_decays: bool,
    /// Base excitation: the responses' absolute accelerations over the
    /// base's (T = 1 + relative; the 1 goes into the upper residual)
    /// instead of their accelerations relative to it.
    pub absolute: bool,
    /// Block rows of the Hankel matrix of an output-only or free-decay test
    /// (default: chosen from the data, `identification::ambient_choices`).
    pub block_rows: Option<usize>,
    /// Blocks the record is cut into for SSI-cov's standard deviations
    /// (default: `identification::subspace_uncertainty::blocks_for`).
    pub blocks: Option<usize>,
    /// How an output-only or free-decay test's modes are chosen from its
    /// stabilisation diagram (default: clusters of consistent poles).
    pub selector: identification::pole_clusters::Selector,
}

/// The synthesis error above which no modal model is reported: a model
/// that reproduces under a tenth of the data's energy is not a model of it
/// (the real and emulated sets of data/ give 0.3-55 %; noise, 99.6-99.9 %).
pub const MAX_SYNTHESIS_ERROR: f64 = 0.9;

/// The mean coherence in the band below which a test is refused.
pub const MIN_MEAN_COHERENCE: f64 = 0.5;

/// A loaded input file.
#[derive(Clone, Debug)]
pub enum Loaded {
    /// Time series: a forced test, free decays, a base-excited or an ambient test.
    Series(recording::LabSeries),
    /// Measured FRFs.
    Frf(FrfSet),
}
