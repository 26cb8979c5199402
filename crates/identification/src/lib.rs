//! Modal identification's estimators: one home for each, from spectra to
//! modal tables. They read no file and draw nothing: the path from a
//! file's bytes to a result and its figures is `identify_workflow`'s.
//!
//! The chain, each step a module:
//!
//! - [`analysis`]: what a run produces (the modal table's rows, STFT and
//!   FDD/EFDD estimates, the whole [`Analysis`]).
//! - [`clocks`]: sensors whose clocks disagree, found from the modes'
//!   phases (a delay turns each mode in proportion to its frequency).
//! - [`forced_series`]: a forced test's time series (a force and its responses)
//!   and the judgement of its excitation.
//! - [`spectra`]: windows, the real FFT, the one Welch estimator (H1, H2,
//!   coherence; Bendat & Piersol 2010) and spectral peaks.
//! - [`hits`]: the one impact detector (any sign and offset, double hits and
//!   clipping rejected with the reason) and the impact FRFs with force and
//!   exponential windows (Ewins 2000; Brandt 2011).
//! - [`decay`]: free decays by the short-time Fourier transform (Bucher
//!   2001), the paper's Table 1 method, hit by hit.
//! - [`lscf`](mod@lscf): the poly-reference least-squares complex frequency-domain
//!   estimator (pLSCF, "PolyMAX": Guillaume et al. 2003, Peeters et al.
//!   2004) swept over model orders.
//! - [`stabilisation`]: the stabilisation diagram (frequency, damping and
//!   shape criteria) and the automatic, reproducible choice of stable poles.
//! - [`pole_clusters`]: the default choice of modes from a time-domain
//!   diagram, by clustering its consistent poles (Neu et al. 2017,
//!   Magalhães et al. 2009), with no threshold for the user.
//! - [`lsfd`](mod@lsfd): least-squares frequency-domain fit of the residues with
//!   lower and upper residuals, and the synthesized FRFs.
//! - [`quality`]: the one MAC (complex and real shapes), MPC and MPD, to
//!   tell a physical mode from a numerical one.
//! - [`modes`]: [`modes_from_frfs`] runs LSCF, the diagram, LSFD and the
//!   quality on an [`FrfSet`].
//! - [`multi_setup`]: set-ups that share reference channels, their modes
//!   merged into one set (PoSER).
//! - [`ambient_choices`]: the output-only path's band and block rows
//!   chosen from the data (the first singular value's peaks, a lag window
//!   of several periods of the lowest).
//! - [`subspace_uncertainty`]: SSI-cov's standard deviations of frequency,
//!   damping and shape from one set-up's data (Reynders et al. 2008;
//!   Döhler & Mevel 2013), from the covariance of block Hankel matrices.
//! - [`known_systems`]: test problems with known poles and residues, as library
//!   code, so that users can check the estimators on their own grids.
//! - [`stats`]: mean and deviation, line fits, correlation.
//!
//! Slices, values and bytes in, values out; no I/O. Units are SI:
//! frequencies in Hz where the name says `_hz`, poles in rad/s, damping
//! ratios as fractions of critical.

#![warn(missing_docs)]

pub mod ambient_choices;
pub mod analysis;
pub mod clocks;
pub mod decay;
pub mod fdd;
pub mod forced_series;
pub mod free_decays;
pub mod frf;
pub mod hits;
pub mod known_systems;
pub mod lscf;
pub mod lsfd;
pub mod modes;
pub mod multi_setup;
pub mod pole_clusters;
pub mod quality;
pub mod realisation;
pub mod spectra;
pub mod stabilisation;
pub mod stats;
pub mod subspace_uncertainty;

pub use analysis::{Analysis, ModeRow};
pub use frf::{FrfKind, FrfSet};
pub use lscf::{LscfOptions, OrderPoles, Pole, lscf};
pub use lsfd::{LsfdFit, lsfd};
pub use modes::{ModalModel, ModalOptions, Mode, modes_from_frfs};
pub use nalgebra::Complex;
pub use stabilisation::{Criteria, StabilisationDiagram, Stability, select, stabilise};

/// A complex number of f64, the FRF value type.
pub type C64 = Complex<f64>;

/// What went wrong, in words a user can act on. The callers add the file.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum ModalError {
    /// The data given cannot be analysed as it is.
    #[error("{0}")]
    Input(String),
    /// The band asked for holds too few lines for the model.
    #[error(
        "the band {lo_hz:.2}-{hi_hz:.2} Hz holds {lines} frequency lines; a model of order {order} needs at least {needed}"
    )]
    BandTooNarrow {
        /// Lower edge of the band, Hz.
        lo_hz: f64,
        /// Upper edge, Hz.
        hi_hz: f64,
        /// Frequency lines in it.
        lines: usize,
        /// The model order asked for.
        order: usize,
        /// Lines that order needs.
        needed: usize,
    },
    /// No pole met the stability criteria.
    #[error(
        "no stable pole in {lo_hz:.2}-{hi_hz:.2} Hz over model orders up to {max_order} (criteria: {criteria}); widen the band, raise --max-order, or check the FRFs' coherence"
    )]
    NoStablePole {
        /// Lower edge of the band, Hz.
        lo_hz: f64,
        /// Upper edge, Hz.
        hi_hz: f64,
        /// The highest order swept.
        max_order: usize,
        /// The stability criteria, in words.
        criteria: String,
    },
    /// An impact record yields no usable hit.
    #[error("no usable hit: {0}")]
    NoUsableHit(String),
    /// A linear-algebra step failed (a singular or non-convergent system).
    #[error("numerical failure: {0}")]
    Numerical(String),
}

/// Serialises complex numbers as `[re, im]` pairs.
pub(crate) mod ser {
    use crate::C64;
    use serde::ser::{SerializeSeq, Serializer};

    pub fn complex<S: Serializer>(c: &C64, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(2))?;
        seq.serialize_element(&c.re)?;
        seq.serialize_element(&c.im)?;
        seq.end()
    }

    pub fn complex_vec<S: Serializer>(v: &[C64], s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(v.len()))?;
        for c in v {
            seq.serialize_element(&[c.re, c.im])?;
        }
        seq.end()
    }
}
