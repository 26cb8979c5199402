//! The cases of the OpenSees comparison (tests/opensees/compare.py), solved
//! by our crates and written as JSON for OpenSeesPy to solve again: the
//! frame of data/building.toml as its FE model (not the level model, so
//! that OpenSees can build the same model from beam elements; the columns'
//! rotations, massless under the lumped-mass reading, condensed out
//! exactly and the axial DOFs, uncoupled from the sway, left out),
//! its fixed-base sway frequencies (Table 1), and the six inputs of Table 2
//! on the fixed base and on the bearing of data/bearing.toml (`[isolated]`,
//! the pre-slip reading of Eqs. 2-3), each solved exactly, with the
//! histories of the base and the top floor and the time it took.
//!
//! `cargo run --example opensees_cases -- OUT.json`

use std::time::Instant;

use roller_isolation::bearing::BearingParams;
use roller_isolation::dynamics::{GroundMotion, InitialState, Method, Structure, simulate};
use roller_isolation::frame::{BaseCondition, DofKind};
use roller_isolation::model::Building;
use roller_isolation::nalgebra::{DMatrix, DVector};
use roller_isolation::params::{BearingFile, BuildingFile, study_file::StudyFile};
use serde_json::json;

fn read(path: &str) -> Result<String, Box<dyn std::error::Error>> {
    std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}").into())
}

/// Every lateral DOF of the FE model of `base` with the rotations
/// condensed out: K* = K_ll - K_lr K_rr^-1 K_rl is exact because the
/// rotations carry no mass (checked) and the Rayleigh damping alpha M +
/// beta K* keeps their equation K_rr theta + K_rl u = 0 at every instant
/// from rest. Returns the structure (Rayleigh damping on the whole model,
/// as OpenSees's `rayleigh` makes it; the bearing on the base) and the
/// index of each level (0 = base) among its DOFs.
type Condensed = (Structure, Vec<Option<usize>>);

fn condensed(
    b: &Building,
    base: BaseCondition,
    bearing: Option<BearingParams>,
) -> Result<Condensed, Box<dyn std::error::Error>> {
    let asm = b.spec.assemble(base)?;
    let of = |k: DofKind| -> Vec<usize> { (0..asm.dofs.len()).filter(|i| asm.dofs[*i].kind == k).collect() };
    let (lat, rot) = (of(DofKind::Lateral), of(DofKind::Rotation));
    let pick = |m: &DMatrix<f64>, r: &[usize], c: &[usize]| DMatrix::from_fn(r.len(), c.len(), |i, j| m[(r[i], c[j])]);
    let m_rot = pick(&asm.mass, &rot, &rot).abs().max() + pick(&asm.mass, &lat, &rot).abs().max();
    if m_rot != 0.0 {
        return Err("the rotations carry mass (consistent column mass?): the condensation would not be exact".into());
    }
    let axial_coupling = pick(&asm.stiffness, &of(DofKind::Axial), &lat).abs().max()
        + pick(&asm.stiffness, &of(DofKind::Axial), &rot).abs().max();
    if axial_coupling != 0.0 {
        return Err("the axial DOFs are coupled to the sway: they cannot be left out".into());
    }
    let k_rr = pick(&asm.stiffness, &rot, &rot).lu();
    let k_rl = pick(&asm.stiffness, &rot, &lat);
    let k = pick(&asm.stiffness, &lat, &lat) - k_rl.transpose() * k_rr.solve(&k_rl).ok_or("singular K_rr")?;
    let m = pick(&asm.mass, &lat, &lat);
    let c = &m * b.rayleigh.alpha_per_s + &k * b.rayleigh.beta_s;
    let levels = (0..=b.storeys()).map(|l| lat.iter().position(|&i| asm.dofs[i].level == Some(l))).collect();
    let gamma = DVector::from_element(lat.len(), 1.0);
    let dof0 = lat.iter().position(|&i| asm.dofs[i].level == Some(0));
    let bearing = match (bearing, dof0) {
        (Some(bb), Some(d)) => Some((d, bb)),
        (None, _) => None,
        (Some(_), None) => return Err("no base DOF to put the bearing on".into()),
    };
    Ok((Structure { mass: m, damping: c, stiffness: k, gamma, bearing }, levels))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).ok_or("usage: opensees_cases OUT.json")?;
    let bf = BuildingFile::parse(&read("data/building.toml")?, "data/building.toml")?;
    let brf = BearingFile::parse(&read("data/bearing.toml")?, "data/bearing.toml")?;
    let sf = StudyFile::parse(&read("data/study.toml")?, "data/study.toml")?;
    let b = Building::from_file(&bf)?;
    let bearing = b.bearing(&brf, &brf.readings)?;
    let law = bearing.law();
    let (fixed, fixed_dofs) = condensed(&b, BaseCondition::Fixed, None)?;
    let (isolated, iso_dofs) = condensed(&b, BaseCondition::Isolated, Some(bearing))?;
    let top = b.storeys();
    let mut cases = Vec::new();
    for rec in &sf.record {
        let first = rec.components.first().ok_or("a record without components")?;
        let path = format!("data/{first}");
        let record = roller_isolation::motion::parse_at2(&read(&path)?, &path)?;
        for compression in [1.0, sf.readings.compression_factor] {
            let r = record.compressed(compression);
            let ground = GroundMotion::Sampled { dt_s: r.dt_s, accel_m_s2: r.accel_m_s2.clone() };
            let t: Vec<f64> = (0..r.accel_m_s2.len()).map(|i| i as f64 * r.dt_s).collect();
            for (kind, s, dofs) in [("fixed", &fixed, &fixed_dofs), ("isolated", &isolated, &iso_dofs)] {
                let start = Instant::now();
                let resp = simulate(
                    s,
                    &ground,
                    &InitialState::rest(s.mass.nrows()),
                    &t,
                    Method::Exact,
                    dynamics::Progress::NONE,
                )?;
                let seconds = start.elapsed().as_secs_f64();
                let history = |level: usize| -> serde_json::Value {
                    match dofs[level] {
                        Some(d) => json!({ "u_m": resp.u_m[d], "a_abs_m_s2": resp.a_abs_m_s2[d] }),
                        None => serde_json::Value::Null,
                    }
                };
                eprintln!("{} x{compression} {kind}: {} ({seconds:.2} s)", rec.key, resp.stats);
                cases.push(json!({
                    "record": rec.key, "file": first, "compression": compression, "kind": kind,
                    "dt_s": r.dt_s, "accel_m_s2": r.accel_m_s2,
                    "ours": { "base": history(0), "top": history(top), "seconds": seconds, "stats": resp.stats.to_string() },
                }));
            }
        }
    }
    let doc = json!({
        "frame": b.spec,
        "rayleigh": { "alpha_per_s": b.rayleigh.alpha_per_s, "beta_s": b.rayleigh.beta_s },
        "fe_frequencies_hz": b.modes.iter().map(|m| m.frequency_hz).collect::<Vec<_>>(),
        "bearing": {
            "d_m": bearing.d_m, "restoring_max_n": law.restoring_max_n(), "preslip_max_n": law.preslip_max_n(),
            "velocity_max_n": law.velocity_max_n(), "friction": bearing.friction, "carried_mass_kg": bearing.carried_mass_kg,
        },
        "cases": cases,
    });
    std::fs::write(&out, serde_json::to_string(&doc)?)?;
    eprintln!("wrote {out}");
    Ok(())
}
