//! The stages of `cargo xtask reproduce`, in the order they run.  Each reads
//! the loaded inputs, calls the library crates, and returns report sections
//! and the values it reproduced for the ledger.

pub mod bearing;
pub mod common;
pub mod identify;
mod inputs;
pub mod isolated;
mod measured;
pub mod performance;
mod table1;
pub mod table2;

use crate::inputs::Inputs;
pub use common::StageOutput;

pub struct Stage {
    pub name: &'static str,
    pub run: fn(&Inputs) -> anyhow::Result<StageOutput>,
    /// The input files it reads, relative to the project root.
    pub inputs: fn(&Inputs) -> Vec<String>,
}

fn files(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

pub const ALL: &[Stage] = &[
    Stage { name: "table1", run: table1::run, inputs: |_| files(&["data/building.toml", "data/published.toml"]) },
    Stage {
        name: "identify",
        run: identify::run,
        inputs: |_| {
            files(&["data/building.toml", "data/bearing.toml", "data/lab/impact.mcap", "data/lab/random-base.mcap"])
        },
    },
    Stage { name: "measured", run: measured::run, inputs: |_| measured::input_files() },
    Stage {
        name: "bearing",
        run: bearing::run,
        inputs: |_| {
            files(&[
                "data/bearing.toml",
                "data/published.toml",
                "data/lab/bearing-cycles.mcap",
                "data/lab/bearing-free.mcap",
                "data/lab/bearing-forced.mcap",
            ])
        },
    },
    Stage {
        name: "isolated",
        run: isolated::run,
        inputs: |_| {
            files(&[
                "data/building.toml",
                "data/bearing.toml",
                "data/lab/isolated-free.mcap",
                "data/lab/isolated-random.mcap",
            ])
        },
    },
    Stage {
        name: "table2",
        run: table2::run,
        inputs: |i| {
            let mut v = files(&["data/building.toml", "data/bearing.toml", "data/study.toml", "data/published.toml"]);
            v.extend(i.study.record.iter().flat_map(|r| r.components.iter().map(|c| format!("data/{c}"))));
            v
        },
    },
    Stage {
        name: "performance",
        run: performance::run,
        // Optional: without the file the section says how to make it.
        inputs: |_| {
            if crate::paths::data("performance.json").exists() { files(&["data/performance.json"]) } else { Vec::new() }
        },
    },
    Stage {
        name: "inputs",
        run: inputs::run,
        inputs: |_| {
            files(&[
                "data/building.toml",
                "data/bearing.toml",
                "data/study.toml",
                "data/lab/emulator.toml",
                "data/published.toml",
            ])
        },
    },
];
