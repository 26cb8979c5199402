//! Planar finite-element model of the paper's four-storey frame (Section 2,
//! Fig. 1; parameters of Section 3.2): assembly, eigen-analysis with
//! mass-normalised modes, Rayleigh damping and the state-space matrices of
//! Eqs. (6)-(7).
//!
//! This crate does no I/O and knows nothing of the paper's published numbers:
//! it turns a [`FrameSpec`] into matrices and modes.

#![warn(missing_docs)]

pub mod assembly;
pub mod closed_form;
pub mod damping;
pub mod eigen;
pub mod element;
pub mod modal_frf;
pub mod reduced;
pub mod state_space;

pub use assembly::{Assembled, BaseCondition, ColumnMass, ColumnSection, Dof, DofKind, FrameSpec, LevelRestraint};
pub use damping::{IsolatedDamping, Rayleigh};
pub use eigen::{LateralMode, Modes, lateral_modes, solve};
pub use reduced::{LevelModel, level_frequencies_hz, reduce_to_levels};
pub use state_space::{StateSpace, state_space};

/// What can go wrong when building or solving the frame model.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum FrameError {
    /// The parameters describe no frame that can be built (the reason says which).
    #[error("invalid frame parameters: {0}")]
    Invalid(String),
    /// A matrix that must be invertible is not (the name says which).
    #[error("singular matrix: {0}")]
    Singular(&'static str),
}
