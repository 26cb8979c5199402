//! The emulated laboratory: physical simulations of the paper's test
//! set-ups, deterministic from a seed, producing [`recording::Recording`]s
//! marked `emulated`.  The original recordings are not public; these stand
//! in for them so that the identification chain runs on raw series.
//!
//! What is emulated is stated per test: the structure (modal properties),
//! the excitation (hammer pulses, shaker signals), and the sensors (noise,
//! ADC resolution).  [`emulated_tests`] builds every test from the parameter
//! files, as `cargo xtask emulate` runs them.  No I/O.

#![warn(missing_docs)]

pub mod emulated_tests;
pub mod impact;
pub mod noise;
pub mod tests_of_bearing;

pub use impact::{EmulatedMode, ImpactSpec, RandomBaseSpec, SensorSpec, impact_test, random_base_test};

/// Why the laboratory's set-ups cannot be built or run.
#[derive(Debug, thiserror::Error)]
pub enum LabError {
    /// A value of the emulator's or a parameter file.
    #[error(transparent)]
    Param(#[from] params::ParamError),
    /// The building or bearing model built from the files.
    #[error(transparent)]
    Model(#[from] model::ModelError),
    /// A simulation of a test.
    #[error("a simulated test: {0}")]
    Solve(#[from] dynamics::SolveError),
    /// An emulated test that the files describe inconsistently.
    #[error("{0}")]
    Emulation(String),
}
