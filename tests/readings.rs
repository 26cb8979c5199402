//! Project-level checks on the committed inputs: the chosen readings of
//! data/building.toml are the best-scoring ones against Table 1, and the
//! ledger lists every number of Tables 1 and 2.

use std::path::PathBuf;

use roller_isolation::{frame, ledger, params};

fn data(file: &str) -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data").join(file);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn lateral_hz(b: &params::BuildingFile, r: &params::Readings) -> Vec<f64> {
    let spec = model::from_files::frame_spec(b, r).unwrap();
    let asm = spec.assemble(frame::BaseCondition::Fixed).unwrap();
    let modes = frame::solve(&asm).unwrap();
    frame::lateral_modes(&asm, &modes, spec.storeys()).iter().take(4).map(|m| m.frequency_hz).collect()
}

#[test]
fn chosen_frame_reading_scores_best_against_table1() {
    let b = params::BuildingFile::parse(&data("building.toml"), "building.toml").unwrap();
    let l = ledger::Ledger::parse(&data("published.toml"), "published.toml").unwrap();
    let target: Vec<f64> = (1..=4).map(|n| l.get(&format!("table1/mode{n}/f_num")).unwrap().published).collect();
    let chosen = ledger::rms_relative_error_pct(&lateral_hz(&b, &b.readings), &target);
    for alt in b.readings.frequency_alternatives() {
        let s = ledger::rms_relative_error_pct(&lateral_hz(&b, &alt), &target);
        assert!(chosen <= s, "reading {} scores {s:.4} % < chosen {chosen:.4} %", alt.label());
    }
}

#[test]
fn chosen_rayleigh_anchors_score_best_against_table1() {
    let b = params::BuildingFile::parse(&data("building.toml"), "building.toml").unwrap();
    let l = ledger::Ledger::parse(&data("published.toml"), "published.toml").unwrap();
    let target: Vec<f64> = (1..=4).map(|n| l.get(&format!("table1/mode{n}/zeta_num")).unwrap().published).collect();
    let omegas: Vec<f64> = lateral_hz(&b, &b.readings).iter().map(|f| f * 2.0 * std::f64::consts::PI).collect();
    let max_err = |r: &params::building_file::RayleighReading| {
        let ray = model::from_files::rayleigh(&b, r, &omegas).unwrap();
        omegas.iter().zip(&target).map(|(w, t)| (ray.ratio_at(*w) * 100.0 - t).abs()).fold(0.0, f64::max)
    };
    let chosen = max_err(&b.readings.rayleigh);
    for alt in params::Readings::rayleigh_alternatives(4) {
        assert!(chosen <= max_err(&alt), "{} beats the chosen anchors", alt.label());
    }
}

#[test]
fn ledger_lists_every_cell_of_tables_1_and_2() {
    let l = ledger::Ledger::parse(&data("published.toml"), "published.toml").unwrap();
    let t1 = l.entries.iter().filter(|e| e.id.starts_with("table1/")).count();
    let t2 = l.entries.iter().filter(|e| e.id.starts_with("table2/")).count();
    assert_eq!(t1, 4 * 6, "Table 1: 4 modes x (f_exp, sd, f_num, zeta_exp, sd, zeta_num)");
    assert_eq!(t2, 162, "Table 2: 9 responses x 3 designs x 6 earthquakes");
    // Spot checks against the paper's Table 2, one cell per design.
    assert_eq!(l.get("table2/theta5/eq1/ub").unwrap().published, 1.91);
    assert_eq!(l.get("table2/theta2/eq4/acc3").unwrap().published, 0.04);
    assert_eq!(l.get("table2/theta2_fds/eq6/shear4").unwrap().published, 0.19);
}

#[test]
fn every_result_states_its_tolerance_reason() {
    let l = ledger::Ledger::parse(&data("published.toml"), "published.toml").unwrap();
    for e in l.entries.iter().filter(|e| e.role == ledger::Role::Result) {
        let t = e.tolerance.as_ref().unwrap();
        assert!(t.reason.len() > 10, "{}: tolerance reason too thin", e.id);
    }
}
