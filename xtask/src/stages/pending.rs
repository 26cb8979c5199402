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
        pending("fig08", "Fig. 8 — restoring force of the bearing", "issues #3 and #4", "Restoring force against displacement of the bearing carrying 7.58 kg, Eq. (2) with the saturating function of Eq. (5).", &["text/restoring_force_max", "text/bearing/d", "text/bearing/theta", "text/bearing/equivalent_mass", "text/bearing/roller", "text/bearing/capacity"]),
        pending("fig09", "Fig. 9 — free vibration of the bearing", "issues #3 and #4", "Acceleration of the bearing released from 35 mm, mu_r = 0.005, d = 1.2 mm.", &["text/bearing/fv_", "text/bearing/mu_r", "text/bearing/avallone"]),
        pending("fig10", "Fig. 10 — forced vibration of the bearing", "issues #3 and #4", "Acceleration of the bearing under a 3 Hz, 0.11 g harmonic base excitation.", &["text/bearing/fov_"]),
        pending("fig11", "Fig. 11 — free vibration of the building on bearings", "issues #3 and #4", "Floor accelerations of the building on bearings released from u0 = 0.025 m, mu_r = 0.0054, d = 1.2 mm, theta = 5 deg.", &["text/isolated/u0", "text/isolated/mu_r", "text/isolated/d", "text/isolated/theta"]),
        pending("fig12", "Fig. 12 — random base excitation of the building on bearings", "issues #3 and #4", "Floor accelerations of the building on bearings under a 0-6 Hz random base excitation.", &["text/isolated/random"]),
        pending("table2", "Table 2 — seismic response of the building on roller bearings", "issue #5", "Peak base displacement, floor accelerations and storey shears of the building on bearings divided by those of the fixed-base building, for three bearing designs and six earthquake inputs.", &["table2/", "text/study/"]),
    ];
    Ok(StageOutput { sections, reproduced: vec![] })
}
