//! Facade over the project's library crates, so that an engineer can depend
//! on one crate:
//!
//! - [`frame`]: the planar FE model of the frame (Section 2), eigen-analysis,
//!   Rayleigh damping, state-space matrices (Eqs. 6-7);
//! - [`bearing`]: the roller bearing's force laws (Eqs. 2-5) and the fit of
//!   measured force-displacement cycles;
//! - [`ode`]: generic ODE solvers (TR-BDF2, explicit Runge-Kutta, exact
//!   linear discretisation), their statistics and test problems;
//! - [`dynamics`]: the equations of motion of a structure on bearings,
//!   excitations and the energy balance, integrated by `ode`;
//! - [`motion`]: PEER `.AT2` records, ground-motion measures and spectra;
//! - [`study`]: the parametric study of Section 5.2 (peaks and ratios);
//! - [`recording`]: raw test recordings (MCAP, CSV) and measured FRFs (CSV);
//! - [`model`]: the building on bearings built from its parameters (any
//!   number of storeys): sway modes, damping, the structures to integrate;
//! - [`identify_workflow`]: the identify workflow above the estimators
//!   (files to a modal table and its figures).
//! - [`identification`]: modal identification, every estimator and the
//!   path from someone's files to a modal table: Welch H1/H2, impact hits
//!   and their FRFs, STFT free decays (the paper's Table 1 method),
//!   poly-reference LSCF, stabilisation, LSFD, MAC/MPC/MPD;
//! - [`lab`]: the emulator of the laboratory tests;
//! - [`params`]: the parameter files of `data/` and the readings of the
//!   paper's ambiguous parameters;
//! - [`ledger`]: published values, tolerances and verdicts;
//! - [`uncertainty`]: how much of a study is inside its inputs' uncertainty:
//!   uncertain parameters of the input files, Sobol samples, propagation in
//!   shards, percentile bands, sensitivities.

#![warn(missing_docs)]

pub use bearing;
pub use dynamics;
pub use frame;
pub use identification;
pub use identify_workflow;
pub use lab;
pub use ledger;
pub use model;
pub use motion;
/// The linear algebra the crates' types are made of (`DVector` for an
/// initial state, `DMatrix` for a structure's matrices).
pub use nalgebra;
pub use ode;
pub use params;
pub use recording;
pub use study;
pub use uncertainty;
