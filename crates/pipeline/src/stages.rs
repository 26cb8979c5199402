//! The stages of `cargo xtask reproduce`, in the order they run.  Each reads
//! the loaded inputs, calls the library crates, and returns report sections
//! and the values it reproduced for the ledger.

mod bearing_characterisation;
pub(crate) mod common;
mod isolated_building;
mod joint_readings;
mod paper_consistency;
mod performance;
mod printed_inputs;
mod real_measurements;
mod table1_identification;
mod table1_model;
pub(crate) mod table2;
mod table2_sobol;
mod table2_uncertainty;

use crate::Inputs;
pub use common::StageOutput;

/// One stage: its name (also its module's) and the function that runs it.
/// What it reads is not listed here: every file comes through the
/// [`Source`](crate::Source) of its [`Inputs`], and the caller keys its cache
/// on what the source was asked for.
pub struct Stage {
    /// The stage's name, also its module's.
    pub name: &'static str,
    /// Runs the stage on the loaded inputs.
    pub run: fn(&Inputs) -> anyhow::Result<StageOutput>,
}

/// Every stage, in the order they run (and the report shows them).
pub const ALL: &[Stage] = &[
    Stage { name: "table1_model", run: table1_model::run },
    Stage { name: "table1_identification", run: table1_identification::run },
    Stage { name: "real_measurements", run: real_measurements::run },
    Stage { name: "bearing_characterisation", run: bearing_characterisation::run },
    Stage { name: "isolated_building", run: isolated_building::run },
    Stage { name: "table2", run: table2::run },
    Stage { name: "joint_readings", run: joint_readings::run },
    Stage { name: "table2_uncertainty", run: table2_uncertainty::run },
    Stage { name: "table2_sobol", run: table2_sobol::run },
    Stage { name: "performance", run: performance::run },
    Stage { name: "printed_inputs", run: printed_inputs::run },
    Stage { name: "paper_consistency", run: paper_consistency::run },
];
