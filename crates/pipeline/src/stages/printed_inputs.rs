//! Checks that the parameter files carry the paper's printed inputs exactly:
//! for each ledger input a stage uses, the value in `data/*.toml`, in the
//! ledger's unit.

use params::Quantity;
use params::emulator_file::EmulatorFile;
use params::quantity::si_factor;

use super::common::{StageOutput, reproduced};
use crate::Inputs;

const CODE: &str = "crates/pipeline/src/stages/printed_inputs.rs";

/// The value of `q` expressed in `unit` (both must be units of one quantity).
fn in_unit(field: &str, q: &Quantity, value: f64, unit: &str) -> anyhow::Result<f64> {
    // The ledger writes accelerations in g as the paper does; the parameter
    // files call standard gravity `g0` (`g` is the gram there).
    if q.unit == unit || (unit == "g" && q.unit == "g0") {
        return Ok(value);
    }
    // Convert through SI: both units must name the same SI unit.
    for si in ["m", "kg", "Pa", "m^4", "m^2", "kg/m", "N m/rad", "1", "rad", "Hz", "s", "N", "m/s^2"] {
        if let (Ok(a), Ok(b)) = (si_factor(field, &q.unit, si), si_factor(field, unit, si)) {
            return Ok(value * a / b);
        }
    }
    anyhow::bail!("{field}: unit `{}` cannot be compared with the ledger's `{unit}`", q.unit)
}

/// A value printed in the paper and held by an input file: ledger id, the
/// file and field, the report section, and the quantity.
type Scalar<'a> = (&'static str, &'static str, &'static str, &'a Quantity);

/// The inputs that restate a printed number (E, the masses, the bearing's
/// geometry, the tests' settings), as reproduced values: the ledger checks
/// that data/ holds what the paper prints.
pub fn run(inputs: &Inputs) -> anyhow::Result<StageOutput> {
    let e = inputs.emulator()?;
    let f = &inputs.building().frame;
    let added_mass = f
        .added_mass
        .as_ref()
        .ok_or_else(|| anyhow::anyhow!("data/building.toml: frame.added_mass (Section 3.1) is missing"))?;
    let mut scalars = frame_scalars(f, added_mass);
    scalars.extend(bearing_scalars(inputs.bearing()));
    scalars.extend(test_and_study_scalars(inputs, &e)?);
    let mut rep = Vec::new();
    for (id, field, section, q) in scalars {
        let unit = &inputs.ledger().get(id).ok_or_else(|| anyhow::anyhow!("the ledger has no `{id}`"))?.unit;
        rep.push(reproduced(id, in_unit(field, q, q.value, unit)?, section, &format!("{CODE}: {field}")));
    }
    let rate = &e.impact.sample_rate;
    rep.push(reproduced(
        "text/modal_test/sample_interval",
        1.0 / rate.value,
        "table1-identification",
        &format!("{CODE}: 1 / data/lab/emulator.toml impact.sample_rate"),
    ));
    rep.extend(list_values(inputs, f)?);
    Ok(StageOutput { bands: Vec::new(), sections: vec![], reproduced: rep })
}

/// The frame's printed scalars.
fn frame_scalars<'a>(f: &'a params::building_file::FrameParams, added_mass: &'a Quantity) -> Vec<Scalar<'a>> {
    vec![
        ("text/frame/E", "data/building.toml frame.elasticity_modulus", "table1", &f.elasticity_modulus),
        ("text/frame/I", "data/building.toml frame.moment_of_inertia", "table1", &f.moment_of_inertia),
        ("text/frame/A", "data/building.toml frame.area", "table1", &f.area),
        ("text/frame/rho", "data/building.toml frame.density", "table1", &f.density),
        ("text/frame/k_beta", "data/building.toml frame.k_beta", "table1", &f.k_beta),
        ("text/frame/m_b", "data/building.toml frame.base_mass", "table1", &f.base_mass),
        ("text/frame/added_mass", "data/building.toml frame.added_mass", "table1", added_mass),
        ("text/frame/column_count", "data/building.toml frame.column_count", "table1", &f.column_count),
    ]
}

/// The bearing's printed scalars and those of its tests.
fn bearing_scalars(bf: &params::BearingFile) -> Vec<Scalar<'_>> {
    vec![
        ("text/bearing/roller_mass", "data/bearing.toml bearing.roller_mass", "fig08", &bf.bearing.roller_mass),
        ("text/bearing/theta", "data/bearing.toml bearing.theta", "fig08", &bf.bearing.theta),
        ("text/bearing/capacity", "data/bearing.toml bearing.capacity", "table2", &bf.bearing.capacity),
        (
            "text/bearing/equivalent_mass",
            "data/bearing.toml characterisation.equivalent_mass",
            "fig08",
            &bf.characterisation.equivalent_mass,
        ),
        (
            "text/bearing/fv_initial_displacement",
            "data/bearing.toml characterisation.fv_initial_displacement",
            "fig09",
            &bf.characterisation.fv_initial_displacement,
        ),
        (
            "text/bearing/fov_frequency",
            "data/bearing.toml characterisation.fov_frequency",
            "fig10",
            &bf.characterisation.fov_frequency,
        ),
        (
            "text/bearing/fov_amplitude",
            "data/bearing.toml characterisation.fov_amplitude",
            "fig10",
            &bf.characterisation.fov_amplitude,
        ),
        ("text/isolated/u0", "data/bearing.toml isolated.u0", "fig11", &bf.isolated.u0),
        ("text/isolated/d", "data/bearing.toml isolated.d", "fig11", &bf.isolated.d),
        ("text/isolated/theta", "data/bearing.toml isolated.theta", "fig11", &bf.isolated.theta),
        (
            "text/isolated/random_band_max",
            "data/bearing.toml isolated.random_band_max",
            "fig12",
            &bf.isolated.random_band_max,
        ),
    ]
}

/// The modal test's settings (the emulator's file) and the study's designs.
fn test_and_study_scalars<'a>(inputs: &'a Inputs, e: &'a EmulatorFile) -> anyhow::Result<Vec<Scalar<'a>>> {
    let design = |key: &str| {
        inputs
            .study()
            .design
            .iter()
            .find(|d| d.key == key)
            .ok_or_else(|| anyhow::anyhow!("data/study.toml has no design `{key}`"))
    };
    Ok(vec![
        (
            "text/modal_test/record_length",
            "data/lab/emulator.toml impact.duration",
            "table1-identification",
            &e.impact.duration,
        ),
        (
            "text/modal_test/sampling_rate",
            "data/lab/emulator.toml impact.sample_rate",
            "table1-identification",
            &e.impact.sample_rate,
        ),
        ("text/study/theta_variant", "data/study.toml design theta2 theta", "table2", &design("theta2")?.theta),
        (
            "text/study/sliding_force",
            "data/study.toml design theta2_fds sliding_force",
            "table2",
            &design("theta2_fds")?.sliding_force,
        ),
    ])
}

/// The floor masses and storey heights, one value per level.
fn list_values(inputs: &Inputs, f: &params::building_file::FrameParams) -> anyhow::Result<Vec<ledger::Reproduced>> {
    let mut rep = Vec::new();
    let section = "table1";
    let lists: [(&str, &str, &Quantity<Vec<f64>>); 2] = [
        ("text/frame/m", "frame.floor_masses", &f.floor_masses),
        ("text/frame/h", "frame.storey_heights", &f.storey_heights),
    ];
    for (prefix, field, q) in lists {
        let scalar_view = Quantity { value: 0.0, unit: q.unit.clone(), source: q.source.clone(), note: None };
        for (i, v) in q.value.iter().enumerate() {
            let id = format!("{prefix}{}", i + 1);
            let unit = &inputs.ledger().get(&id).ok_or_else(|| anyhow::anyhow!("the ledger has no `{id}`"))?.unit;
            rep.push(reproduced(
                id,
                in_unit(field, &scalar_view, *v, unit)?,
                section,
                &format!("{CODE}: data/building.toml {field}[{i}]"),
            ));
        }
    }
    Ok(rep)
}
