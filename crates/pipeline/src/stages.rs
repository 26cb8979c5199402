//! The stages of `cargo xtask reproduce`, in the order they run.  Each reads
//! the loaded inputs, calls the library crates, and returns report sections
//! and the values it reproduced for the ledger.

mod bearing;
pub(crate) mod common;
mod identify;
mod inputs;
mod isolated;
mod measured;
mod performance;
mod readings;
mod table1;
mod table2;
mod uncertainty;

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
    Stage { name: "table1", run: table1::run },
    Stage { name: "identify", run: identify::run },
    Stage { name: "measured", run: measured::run },
    Stage { name: "bearing", run: bearing::run },
    Stage { name: "isolated", run: isolated::run },
    Stage { name: "table2", run: table2::run },
    Stage { name: "readings", run: readings::run },
    Stage { name: "uncertainty", run: uncertainty::run },
    Stage { name: "performance", run: performance::run },
    Stage { name: "inputs", run: inputs::run },
];
