//! The isolated building's peaks by TR-BDF2 converge to the exact solution
//! as its tolerance tightens: `cargo xtask study --solver trbdf2` on
//! earthquake 1 (Imperial Valley, El Centro #6) at rtol 1e-6, 1e-7 and
//! 1e-8, in copies of data/ that differ in the tolerances of bearing.toml's
//! [solver] only (the file the tool reads them from), against the same
//! study solved exactly.
//!
//! A regression test: TR-BDF2 once started its stages from the previous
//! step's stage slope and judged their convergence against that first,
//! whole-stage increment; these peaks then wandered by 10-20 % between
//! tolerances (a storey shear of 11.7, 9.3 and 11.1 N) instead of
//! converging (11.67, 11.72, 11.73 N).

mod common;

use std::process::Command;

use common::{copy_tree, root};

/// The ratios (isolated over fixed base) of earthquake 1 on the 5-degree
/// bearing by TR-BDF2 at the given tolerance, or exactly (`None`).
fn ratios(rtol: Option<f64>) -> Vec<f64> {
    let solver = if rtol.is_some() { "trbdf2" } else { "exact" };
    let rtol = rtol.unwrap_or(1e-6);
    let dir = std::env::temp_dir().join(format!("roller-convergence-{}-{solver}-{rtol:e}", std::process::id()));
    let data = dir.join("data");
    copy_tree(&root().join("data"), &data, Some("mcap"));
    let study = data.join("bearing.toml");
    let text = std::fs::read_to_string(&study).unwrap();
    let (from_r, from_a) = ("rtol = { value = 1e-6,", "atol = { value = 1e-9,");
    assert!(
        text.contains(from_r) && text.contains(from_a),
        "data/bearing.toml no longer has `{from_r}` and `{from_a}`"
    );
    let text = text.replacen(from_r, &format!("rtol = {{ value = {rtol:e},"), 1).replacen(
        from_a,
        &format!("atol = {{ value = {:e},", rtol * 1e-3),
        1,
    );
    std::fs::write(&study, text).unwrap();
    let record = root().join("data/records/ImperialValley1979_ElCentroArray6_RSN181/RSN181_IMPVALL.H_H-E06140.AT2");
    let csv = dir.join("out.csv");
    let o = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .arg("--data")
        .arg(&data)
        .args(["study", "--solver", solver, "--theta-deg", "5", "--record"])
        .arg(&record)
        .arg("--csv")
        .arg(&csv)
        .output()
        .expect("xtask runs");
    assert!(o.status.success(), "study failed:\n{}", String::from_utf8_lossy(&o.stderr));
    let out = std::fs::read_to_string(&csv).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let row = out.lines().nth(1).expect("one result row");
    // record, design (both quoted), then the numbers.
    row.rsplit("\",").next().unwrap().split(',').map(|v| v.parse().unwrap()).collect()
}

#[test]
fn trbdf2_peaks_converge_to_the_exact_ones_as_the_tolerance_tightens() {
    let exact = ratios(None);
    let runs: Vec<Vec<f64>> = [1e-6, 1e-7, 1e-8].into_iter().map(|r| ratios(Some(r))).collect();
    let off = |a: &[f64]| a.iter().zip(&exact).map(|(x, y)| ((x - y) / y).abs()).fold(0.0, f64::max);
    let distances: Vec<f64> = runs.iter().map(|r| off(r)).collect();
    // Second order: a tenth of the tolerance, about 4.6 times less error;
    // the peaks follow stick-slip transitions, so at least a factor 2 per
    // decade is asked. Measured: 1.8 %, 0.63 %, 0.17 % (2026-12-17).
    assert!(
        distances[1] < 0.5 * distances[0] && distances[2] < 0.5 * distances[1],
        "TR-BDF2 at rtol 1e-6, 1e-7, 1e-8 is off the exact peaks by {distances:?}: not converging\n{runs:?}\nexact {exact:?}"
    );
}
