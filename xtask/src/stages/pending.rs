//! Sections of the paper's figures and tables that later issues reproduce.
//! Each lists its published numbers (all pending) so the report shows, from
//! the first run, everything that remains to be done.

use report::Section;

use super::StageOutput;
use crate::reproduce::Inputs;

fn pending(anchor: &str, title: &str, issue: &str, what: &str, prefixes: &[&str]) -> Section {
    Section {
        anchor: anchor.into(),
        title: title.into(),
        status: format!("pending: {issue}"),
        paragraphs: vec![what.into()],
        figures: vec![],
        tables: vec![],
        check_prefixes: prefixes.iter().map(|p| p.to_string()).collect(),
    }
}

pub fn run(_: &Inputs) -> anyhow::Result<StageOutput> {
    let sections = vec![
        pending("fig04", "Fig. 4 — FRFs of the fourth floor", "issue #4", "H1 FRF of the fourth floor from hammer force and acceleration (Hamming window, 65 % overlap, more than 100 averages), measured (emulated) against numerical.", &["text/modal_test/", "text/frf/"]),
        pending("fig05", "Fig. 5 — acceleration response of the second storey", "issue #4", "Second-storey acceleration under random base excitation of the fixed-base frame, measured (emulated) against numerical.", &["fig5/"]),
    ];
    Ok(StageOutput { sections, reproduced: vec![] })
}
