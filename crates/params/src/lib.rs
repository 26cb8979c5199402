//! The parameter files in `data/`: each quantity with its value, unit and
//! source in the paper, converted to SI and validated, and the readings that
//! resolve the paper's ambiguous parameters.
//!
//! This crate parses text it is handed; it opens no file.

pub mod bearing;
pub mod building;
pub mod lab;
pub mod quantity;
pub mod study;

pub use bearing::BearingFile;
pub use building::{BuildingFile, Readings};
pub use quantity::Quantity;
pub use study::StudyFile;

/// A parameter file that cannot be used, with what a user needs to fix it.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ParamError {
    #[error("{origin}: not valid TOML for this file: {message}")]
    Toml { origin: String, message: String },
    #[error("field `{field}`: unit `{unit}` is not {expected}")]
    WrongUnit { field: String, unit: String, expected: String },
    #[error("field `{field}`: {reason}")]
    Invalid { field: String, reason: String },
    /// (`error`, not `source`: the message already holds the inner one, and
    /// a `source` would print it twice in an error chain.)
    #[error("{origin}: {error}")]
    InFile { origin: String, error: Box<ParamError> },
}

impl ParamError {
    /// Prefixes the error with the file it was found in.
    pub fn in_file(self, origin: &str) -> ParamError {
        match self {
            e @ (ParamError::Toml { .. } | ParamError::InFile { .. }) => e,
            e => ParamError::InFile { origin: origin.to_string(), error: Box::new(e) },
        }
    }
}
