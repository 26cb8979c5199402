//! Time histories of the frame, fixed or on roller bearings (Eqs. 1, 6-7):
//! the TR-BDF2 integrator of the paper's ode23tb, explicit Runge-Kutta
//! methods for comparison, the exact first-order-hold discretisation for
//! linear systems, base excitations, energy balance and solver statistics.
//!
//! Values in, values out: no I/O, no knowledge of the paper's numbers.

#![warn(missing_docs)]

pub mod building;
pub mod excitation;
pub mod explicit;
pub mod linear;
pub mod ode;
pub mod small;
pub mod structure;
pub mod trbdf2;

pub use excitation::{GroundMotion, band_limited_random};
pub use linear::FirstOrderHold;
pub use ode::{ForcingChange, OdeSystem, Solution, SolveError, SolverStats, Tolerances};
pub use structure::{
    EnergyBalance, InitialState, Method, Response, Structure, System, simulate, simulate_without_energy,
};
