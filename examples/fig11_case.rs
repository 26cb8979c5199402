//! The case of the SciPy comparison (tests/scipy/fig11_bdf.py): Fig. 11's
//! free vibration of the building on its bearings (data/building.toml and
//! data/bearing.toml, `[isolated]`, the level model the reproduction runs),
//! written as JSON for SciPy's BDF to solve again: M, C, K and Gamma of
//! Eq. (6), the bearing's laws (Eqs. 2-5) as plateaus and d, the released
//! initial state, the output times, our exact solution at them, and the
//! time ours takes (the median of 21 runs, exact and TR-BDF2) on SciPy's
//! job, the response without the energy integrals (and, for the reader,
//! the exact solver's time with them, as the reproduction runs Fig. 11).
//!
//! `cargo run --example fig11_case -- OUT.json`

use std::time::Instant;

use roller_isolation::bearing::FrictionModel;
use roller_isolation::dynamics::{GroundMotion, Method, Tolerances, sample_times, simulate, simulate_without_energy};
use roller_isolation::model::{Building, equations::Discretisation, released};
use roller_isolation::params::{BearingFile, BuildingFile};
use serde_json::json;

fn read(path: &str) -> Result<String, Box<dyn std::error::Error>> {
    std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}").into())
}

/// The median wall time of 21 runs of `f`, s.
fn median_s(mut f: impl FnMut() -> Result<(), Box<dyn std::error::Error>>) -> Result<f64, Box<dyn std::error::Error>> {
    let mut times = Vec::new();
    for _ in 0..21 {
        let start = Instant::now();
        f()?;
        times.push(start.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    Ok(times[times.len() / 2])
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).ok_or("usage: fig11_case OUT.json")?;
    let bf = BuildingFile::parse(&read("data/building.toml")?, "data/building.toml")?;
    let brf = BearingFile::parse(&read("data/bearing.toml")?, "data/bearing.toml")?;
    let b = Building::from_file(&bf)?;
    let bearing = b.bearing(&brf, &brf.readings)?;
    let s = b.on_bearings(bearing, brf.readings.isolated_damping, Discretisation::Levels)?;
    let u0 = brf.si.isolated.u0_m;
    let init = released(&s, u0, brf.readings.pull);
    let t_end = brf.si.isolated.fv_duration_s;
    let t = sample_times(t_end, brf.si.solver.output_interval_s);
    // The response SciPy computes, and its statistics (no energy integrals).
    let exact = simulate_without_energy(&s, &GroundMotion::None, &init, &t, Method::Exact)?;
    let tol = Tolerances { rtol: brf.si.solver.rtol, atol: brf.si.solver.atol, ..Tolerances::default() };
    let response = |method| simulate_without_energy(&s, &GroundMotion::None, &init, &t, method).map(|_| ());
    let seconds_exact = median_s(|| Ok(response(Method::Exact)?))?;
    let seconds_trbdf2 = median_s(|| Ok(response(Method::TrBdf2(tol))?))?;
    let seconds_exact_energy = median_s(|| {
        Ok(simulate(&s, &GroundMotion::None, &init, &t, Method::Exact, dynamics::Progress::NONE).map(|_| ())?)
    })?;
    let law = bearing.law();
    let matrix = |m: &roller_isolation::nalgebra::DMatrix<f64>| -> Vec<Vec<f64>> {
        (0..m.nrows()).map(|i| m.row(i).iter().copied().collect()).collect()
    };
    let top = s.mass.nrows() - 1;
    let doc = json!({
        "mass_kg": matrix(&s.mass),
        "damping_n_s_m": matrix(&s.damping),
        "stiffness_n_m": matrix(&s.stiffness),
        "gamma": s.gamma.as_slice(),
        "bearing": {
            "dof": 0,
            "restoring_max_n": law.restoring_max_n(),
            "preslip_max_n": law.preslip_max_n(),
            "velocity_max_n": law.velocity_max_n(),
            "d_m": bearing.d_m,
            "preslip": bearing.friction == FrictionModel::PreSlip,
        },
        "u0_m": init.u_m.as_slice(),
        "v0_m_s": init.v_m_s.as_slice(),
        "y0_m": init.aux_m,
        "t_s": t,
        "tolerances": { "rtol": tol.rtol, "atol": tol.atol },
        "ours": {
            "base_u_m": exact.u_m[0],
            "top_u_m": exact.u_m[top],
            "seconds_exact": seconds_exact,
            "seconds_trbdf2": seconds_trbdf2,
            "seconds_exact_with_energy": seconds_exact_energy,
            "stats": exact.stats.to_string(),
        },
    });
    std::fs::write(&out, serde_json::to_string(&doc)?)?;
    eprintln!(
        "Fig. 11: {} DOFs, {} outputs, exact {:.2} ms ({:.2} ms with the energy integrals), TR-BDF2 {:.2} ms",
        s.mass.nrows(),
        t.len(),
        seconds_exact * 1e3,
        seconds_exact_energy * 1e3,
        seconds_trbdf2 * 1e3
    );
    Ok(())
}
