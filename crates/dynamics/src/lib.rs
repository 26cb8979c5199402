//! The equations of motion of a structure on roller bearings (Eqs. 1, 6-7)
//! and their integration: [`Structure`] (M, C, K, the influence vector Gamma
//! and the bearing's force on one DOF through R, Eqs. 2-5) as an
//! [`ode::OdeSystem`], base excitations, the energy balance, and
//! [`simulate`] over the solvers of the `ode` crate. The frame's structure,
//! fixed or on bearings, is assembled by `model::equations`.
//!
//! Values in, values out: no I/O, no knowledge of the paper's numbers.

#![warn(missing_docs)]

pub mod excitation;
pub mod regions;
pub mod response;
pub mod structure;

pub use excitation::{GroundMotion, band_limited_random, sample_times};
/// The solver types in this crate's signatures, from `ode`.
/// What a user sets for the emulated ode23tb ([`Method::Ode23tb`]).
pub use ode::ode23tb::{Options as Ode23tbOptions, Undocumented as Ode23tbUndocumented};
/// The exact solver's regions kept from run to run ([`simulate_outputs_in`]).
pub use ode::piecewise::Cache as ExactCache;
pub use ode::{
    FirstOrderHold, ForcingChange, OdeSystem, Progress, Solution, SolveError, SolverStats, Steps, Tolerances,
};
pub use response::{EnergyBalance, Method, Response, Sample, simulate, simulate_outputs_in, simulate_without_energy};
pub use structure::{InitialState, Structure, System};
