//! Generic ODE solvers, apart from any equation of motion (as diffsol keeps
//! its equations apart from its solvers): a problem is an [`OdeSystem`],
//! x' = f(t, x) with an analytic Jacobian and optional structure
//! (quadratures, second-order form, piecewise-affine pieces, breakpoints),
//! and a solver returns a [`Solution`] with its [`SolverStats`].
//!
//! - [`trbdf2`]: TR-BDF2, the implicit one-step method of the paper's
//!   ode23tb (Hosea & Shampine 1996), adaptive, with dense output.
//! - [`ode23tb`]: the paper's integrator as Matlab documents ode23tb (its
//!   defaults, infinity-norm error test, MaxStep, finite-difference
//!   Jacobian), to measure what its error does to a result.
//! - [`explicit`]: classical RK4 at a fixed step and Dormand-Prince 5(4),
//!   adaptive (Dormand & Prince 1980), for comparison.
//! - [`linear`]: the exact first-order-hold discretisation of a linear
//!   system under an input linear between samples (Franklin, Powell &
//!   Workman 1998).
//! - [`piecewise`]: the exact, event-driven solution of piecewise-linear
//!   systems under inputs linear between samples or harmonic: matrix
//!   exponentials per region, switching events located to round-off.
//! - [`fixed_size`]: fixed-size kernels for the small dense matrices the
//!   implicit methods factorise.
//! - [`problems`]: test problems with known solutions, as library code, so
//!   that a user can check a solver (or a tolerance) on them.
//!
//! Knows nothing of frames, bearings or the paper: vectors in, vectors out.

#![warn(missing_docs)]

pub mod explicit;
pub mod fixed_size;
pub mod linear;
pub mod ode23tb;
pub mod piecewise;
pub mod problems;
pub mod system;
pub mod trbdf2;

pub use linear::FirstOrderHold;
pub use system::{ForcingChange, OdeSystem, Progress, Solution, SolveError, SolverStats, Steps, Tolerances};
