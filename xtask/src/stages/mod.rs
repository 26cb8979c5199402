//! The stages of `cargo xtask reproduce`, in the order they run.  Each reads
//! the loaded inputs, calls the library crates, and returns report sections
//! and the values it reproduced for the ledger.

mod inputs;
mod pending;
mod table1;

use ledger::Reproduced;
use report::Section;

use crate::reproduce::Inputs;

pub struct StageOutput {
    pub sections: Vec<Section>,
    pub reproduced: Vec<Reproduced>,
}

pub struct Stage {
    pub name: &'static str,
    pub run: fn(&Inputs) -> anyhow::Result<StageOutput>,
}

pub const ALL: &[Stage] = &[
    Stage { name: "table1", run: table1::run },
    Stage { name: "pending", run: pending::run },
    Stage { name: "inputs", run: inputs::run },
];

pub fn preamble() -> Vec<String> {
    vec![
        "This report reproduces the tables and figures of \"Numerical and experimental studies of a building with roller seismic isolation bearings\" from the inputs in data/, through the project's crates. Every number the paper prints stands beside ours with a tolerance, the tolerance's reason and a verdict; a result not reproduced yet is pending, never passed.".into(),
        "Regenerate with `cargo xtask reproduce`; `cargo xtask reproduce --check` fails when these committed files differ from a fresh run. Published values are only compared against: no published result flows into an output. Where the paper is ambiguous, each section lists the readings tried, their scores against the published numbers, and the one chosen.".into(),
        "The original laboratory recordings are not public. Where a figure shows measured curves, they come from emulated recordings (a physical simulation of the test set-up) and are labelled EMULATED wherever they appear.".into(),
    ]
}

/// The published value of a ledger entry, for scoring readings (never as an
/// input to a result).
pub fn published(inputs: &Inputs, id: &str) -> anyhow::Result<f64> {
    inputs.ledger.get(id).map(|e| e.published).ok_or_else(|| anyhow::anyhow!("the ledger has no entry `{id}`"))
}

pub fn reproduced(id: impl Into<String>, value: f64, section: &str, code: &str) -> Reproduced {
    Reproduced { id: id.into(), value, section: section.into(), code: code.into() }
}
