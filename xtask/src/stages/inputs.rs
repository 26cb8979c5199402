//! Checks that the parameter files carry the paper's printed inputs exactly:
//! for each ledger input a stage uses, the value in `data/*.toml`, in the
//! ledger's unit.

use params::quantity::si_factor;
use params::Quantity;

use super::{reproduced, StageOutput};
use crate::reproduce::Inputs;

const CODE: &str = "xtask/src/stages/inputs.rs";

/// The value of `q` expressed in `unit` (both must be units of one quantity).
fn in_unit(field: &str, q: &Quantity, value: f64, unit: &str) -> anyhow::Result<f64> {
    if q.unit == unit {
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

pub fn run(inputs: &Inputs) -> anyhow::Result<StageOutput> {
    let f = &inputs.building.frame;
    let scalar: Vec<(&str, &str, &Quantity)> = vec![
        ("text/frame/E", "frame.elasticity_modulus", &f.elasticity_modulus),
        ("text/frame/I", "frame.moment_of_inertia", &f.moment_of_inertia),
        ("text/frame/A", "frame.area", &f.area),
        ("text/frame/rho", "frame.density", &f.density),
        ("text/frame/k_beta", "frame.k_beta", &f.k_beta),
        ("text/frame/m_b", "frame.base_mass", &f.base_mass),
        ("text/frame/added_mass", "frame.added_mass", &f.added_mass),
        ("text/frame/column_count", "frame.column_count", &f.column_count),
    ];
    let mut rep = Vec::new();
    let section = "table1";
    for (id, field, q) in scalar {
        let unit = &inputs.ledger.get(id).ok_or_else(|| anyhow::anyhow!("the ledger has no `{id}`"))?.unit;
        rep.push(reproduced(id, in_unit(field, q, q.value, unit)?, section, &format!("{CODE}: data/building.toml {field}")));
    }
    let lists: [(&str, &str, &Quantity<Vec<f64>>); 2] =
        [("text/frame/m", "frame.floor_masses", &f.floor_masses), ("text/frame/h", "frame.storey_heights", &f.storey_heights)];
    for (prefix, field, q) in lists {
        let scalar_view = Quantity { value: 0.0, unit: q.unit.clone(), source: q.source.clone(), note: None };
        for (i, v) in q.value.iter().enumerate() {
            let id = format!("{prefix}{}", i + 1);
            let unit = &inputs.ledger.get(&id).ok_or_else(|| anyhow::anyhow!("the ledger has no `{id}`"))?.unit;
            rep.push(reproduced(id, in_unit(field, &scalar_view, *v, unit)?, section, &format!("{CODE}: data/building.toml {field}[{i}]")));
        }
    }
    Ok(StageOutput { sections: vec![], reproduced: rep })
}
