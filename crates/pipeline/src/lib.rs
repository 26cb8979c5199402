//! The reproduction as a pure pipeline: each stage is a function from the
//! loaded inputs to report sections and the values it reproduced, tagged
//! with ledger ids (`stages::ALL`, in the order they run). The crate exports
//! the stages, the [`Inputs`] and the outputs' types; the stages' helpers
//! are private, and what two stages share is in `stages::common` or in a
//! library crate.
//!
//! The crate does no I/O. Every file a stage uses comes through the
//! [`Source`] the caller gives [`Inputs::load`]; `cargo xtask reproduce`
//! gives one that reads `data/` and notes each file, so that a stage's cache
//! key is made of exactly what it read. The building's model is built once
//! in [`Inputs`] and shared by every stage.
//!
//! Errors are `anyhow`: a stage is the top of its call chain, and each
//! error names the file and the place it came from.
//!
//! ```
//! use pipeline::{Inputs, MemorySource};
//! // The inputs come from any source: here one in memory that lacks the
//! // building, which the error names.
//! let err = Inputs::load(Box::new(MemorySource::new([])), "code-example".into()).err().unwrap();
//! assert!(err.to_string().contains("data/building.toml"), "{err}");
//! ```
#![warn(missing_docs)]

mod inputs;
pub mod outcome;
pub mod performance_file;
pub mod stages;

pub use inputs::{Inputs, MemorySource, Source, UNCERTAINTY_FILE};
pub use stages::common::{STATS_HEADER, preamble};
pub use stages::{ALL, Stage, StageOutput};
