//! The roller-isolation tool, as a library: each subcommand of the
//! `roller-isolation` binary is a module here, so that `cargo xtask`
//! (the reproduction's automation) calls the same code as an engineer.
//!
//! - [`init`]: every input file to start from (the paper's frame for any
//!   number of storeys, its bearing, a study, its uncertainty, synthetic
//!   records);
//! - [`identify`]: modal identification of measurements (impact, random,
//!   swept or measured FRFs), over the `identification` crate;
//! - [`simulate`]: a frame of any number of storeys on roller bearings (or
//!   fixed) under free vibration, a harmonic or random base motion, or a
//!   PEER `.AT2` record, over `model` and `dynamics`;
//! - [`study`]: the parametric study of Section 5.2 (Table 2) on your own
//!   frame, bearing and records, over `study`;
//! - [`update`]: your frame's parameters fitted to identified frequencies
//!   (model updating, over `model::update`);
//! - [`propagate`]: the uncertainty of a study's inputs propagated through
//!   its fixed-base model and its Table 2, in shards that merge back
//!   (over `uncertainty`);
//! - [`io`]: the one place files are read and written (atomically);
//! - [`progress`]: the progress line of long work, on a terminal only.

#![warn(missing_docs)]

pub mod error_json;
pub mod identify;
pub mod init;
pub mod io;
pub mod model_files;
pub mod progress;
pub mod propagate;
pub mod result_files;
pub mod simulate;
pub mod study;
pub mod update;
