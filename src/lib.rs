//! Facade over the project's library crates, so that an engineer can depend
//! on one crate:
//!
//! - [`frame`]: the planar FE model of the frame (Section 2), eigen-analysis,
//!   Rayleigh damping, state-space matrices (Eqs. 6-7);
//! - [`params`]: the parameter files of `data/` and the readings of the
//!   paper's ambiguous parameters;
//! - [`ledger`]: published values, tolerances and verdicts.

pub use frame;
pub use ledger;
pub use params;
