//! The identify workflow, above the estimators of `identification`: from
//! the bytes of a lab's files to a modal table and its figures, the path
//! `roller-isolation identify` and the reproduction's "Identification on
//! real measurements" share.
//!
//! - [`files`]: what a file is (MCAP, CSV series, FRF CSV, with the unit
//!   rule), which channel is the force, impact or continuous, averaged or
//!   roving files, the spread over hits and files, the figures;
//!   [`files::IdentifyError`] names the file and the fix.
//! - [`request`]: what a request is made of: [`Options`], a [`Loaded`]
//!   file, the [`IdentifyError`] that names the file and the fix.
//! - [`response_only`]: output-only tests (SSI-cov, FDD/EFDD), a base
//!   channel as the input of a base-excited test, the channel globs.
//! - [`shape_drawing`]: mode shapes drawn on the structure from a
//!   geometry file (`params::geometry_file`), animated in the HTML.
//! - `uncertainty_rows`: SSI-cov's standard deviations on the rows of one
//!   ambient record (its blocks' covariance, propagated).
//! - [`multi_setup_run`]: multi-setup tests, each set-up identified, then merged by
//!   `identification::multi_setup::merge`.
//!
//! It opens no file: the caller hands it each file's bytes and name.

#![warn(missing_docs)]

mod fdd_rows;
pub mod files;
pub mod multi_setup_run;
pub mod request;
pub mod response_only;
pub mod shape_drawing;
mod uncertainty_rows;

pub use files::{
    IdentifyError, Loaded, Options, frf_export, identify, load_bytes, stabilisation_figure, synthesis_figure,
};
pub use identification::{Analysis, ModeRow};
