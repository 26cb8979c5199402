//! The emulated laboratory: physical simulations of the paper's test
//! set-ups, deterministic from a seed, producing [`recording::Recording`]s
//! marked `emulated`.  The original recordings are not public; these stand
//! in for them so that the identification chain runs on raw series.
//!
//! What is emulated is stated per test: the structure (modal properties),
//! the excitation (hammer pulses, shaker signals), and the sensors (noise,
//! ADC resolution).  No I/O.

#![warn(missing_docs)]

pub mod impact;
pub mod noise;
pub mod tests_of_bearing;

pub use impact::{EmulatedMode, ImpactSpec, RandomBaseSpec, SensorSpec, impact_test, random_base_test};
