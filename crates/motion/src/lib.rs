//! Ground motions for the parametric study (Section 5.2): the PEER `.AT2`
//! format (NGA-West2 and the older PEER header), peak ground acceleration,
//! velocity and displacement, the 5 %-damped pseudo-acceleration response
//! spectrum, and the time-step reduction of the "expanded spectra" records.
//!
//! Parses text it is handed; opens no file.

#![warn(missing_docs)]

pub mod at2;
pub mod measures;

pub use at2::{MotionError, Record, parse_at2};
pub use measures::{PeakGroundMotion, SpectrumPoint, peak_ground_motion, response_spectrum};
