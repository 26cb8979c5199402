//! The parameter files in `data/`: each quantity with its value, unit and
//! source in the paper, converted to SI and validated, and the readings that
//! resolve the paper's ambiguous parameters.
//!
//! This crate parses text it is handed; it opens no file.

#![warn(missing_docs)]

pub mod bearing_file;
pub mod building_file;
pub mod emulator_file;
pub mod geometry_file;
pub mod layout;
pub mod quantity;
pub mod study_file;
pub mod template;

pub use bearing_file::BearingFile;
pub use building_file::{BuildingFile, Readings};
pub use geometry_file::GeometryFile;
pub use quantity::Quantity;
pub use study_file::StudyFile;

/// A parameter file that cannot be used, with what a user needs to fix it.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ParamError {
    /// Not TOML, or not this file's layout (an unknown or missing field).
    #[error("{origin}: not valid TOML for this file: {message}")]
    Toml {
        /// The file.
        origin: String,
        /// The parser's message, with line and column.
        message: String,
    },
    /// Not this file's layout, every problem found at once (`layout`).
    #[error("{origin}: {} problem(s) with this file's layout (see `roller-isolation init` for a complete file):\n  {}", problems.len(), problems.join("\n  "))]
    Layout {
        /// The file.
        origin: String,
        /// Each problem, `line N: field: what is wrong`, in the file's order.
        problems: Vec<String>,
    },
    /// A quantity written in a unit that is not of its kind.
    #[error("field `{field}`: unit `{unit}` is not {expected}")]
    WrongUnit {
        /// The field, as a TOML path.
        field: String,
        /// The unit written.
        unit: String,
        /// The kind of unit it needs (or the units accepted).
        expected: String,
    },
    /// A value outside its range, or inconsistent with another.
    #[error("field `{field}`: {reason}")]
    Invalid {
        /// The field, as a TOML path.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// Any of the above, with the file it is in.
    /// (`error`, not `source`: the message already holds the inner one, and
    /// a `source` would print it twice in an error chain.)
    #[error("{origin}: {error}")]
    InFile {
        /// The file.
        origin: String,
        /// The error in it.
        error: Box<ParamError>,
    },
}

impl ParamError {
    /// Prefixes the error with the file it was found in.
    pub fn in_file(self, origin: &str) -> ParamError {
        match self {
            e @ (ParamError::Toml { .. } | ParamError::Layout { .. } | ParamError::InFile { .. }) => e,
            e => ParamError::InFile { origin: origin.to_string(), error: Box::new(e) },
        }
    }
}
