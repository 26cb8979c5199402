//! A physical quantity as written in `data/*.toml`: a value, the unit it is
//! written in, and where in the paper it comes from.

use serde::Deserialize;

use crate::ParamError;

/// `{ value = 65.4, unit = "GPa", source = "Section 3.2" }`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Quantity<T = f64> {
    /// The value, in `unit`.
    pub value: T,
    /// The unit it is written in (converted to SI on use).
    pub unit: String,
    /// Where the value comes from (the paper's section, or "not printed").
    pub source: String,
    /// Free text: why the value is what it is, where that needs saying.
    #[serde(default)]
    pub note: Option<String>,
}

/// The units the parameter files may use: name, SI unit it converts to, and
/// the factor that takes a value in `name` to SI.
const UNITS: &[(&str, &str, f64)] = &[
    ("m", "m", 1.0),
    ("mm", "m", 1e-3),
    ("cm", "m", 1e-2),
    ("kg", "kg", 1.0),
    ("g", "kg", 1e-3),
    ("t", "kg", 1e3),
    ("Pa", "Pa", 1.0),
    ("MPa", "Pa", 1e6),
    ("GPa", "Pa", 1e9),
    ("m^4", "m^4", 1.0),
    ("mm^4", "m^4", 1e-12),
    ("m^2", "m^2", 1.0),
    ("mm^2", "m^2", 1e-6),
    ("kg/m^3", "kg/m^3", 1.0),
    ("t/m^3", "kg/m^3", 1e3),
    ("g/cm^3", "kg/m^3", 1e3),
    ("N/m^3", "N/m^3", 1.0),
    ("kN/m^3", "N/m^3", 1e3),
    ("kg/m", "kg/m", 1.0),
    ("N m/rad", "N m/rad", 1.0),
    ("N mm/rad", "N m/rad", 1e-3),
    ("kN m/rad", "N m/rad", 1e3),
    ("MN m/rad", "N m/rad", 1e6),
    ("N", "N", 1.0),
    ("deg", "rad", std::f64::consts::PI / 180.0),
    ("rad", "rad", 1.0),
    ("Hz", "Hz", 1.0),
    ("s", "s", 1.0),
    ("m/s^2", "m/s^2", 1.0),
    ("g0", "m/s^2", 9.80665),
    ("1", "1", 1.0),
    ("%", "1", 1e-2),
];

/// Factor from `unit` to the SI unit `si`, or an error naming the field.
pub fn si_factor(field: &str, unit: &str, si: &str) -> Result<f64, ParamError> {
    match UNITS.iter().find(|(name, _, _)| *name == unit) {
        Some((_, target, factor)) if *target == si => Ok(*factor),
        Some((_, target, _)) => Err(ParamError::WrongUnit {
            field: field.to_string(),
            unit: unit.to_string(),
            expected: format!("a unit of {si} (this one is a unit of {target})"),
        }),
        None => Err(ParamError::WrongUnit {
            field: field.to_string(),
            unit: unit.to_string(),
            expected: format!(
                "a unit of {si}, one of: {}",
                UNITS.iter().filter(|u| u.1 == si).map(|u| u.0).collect::<Vec<_>>().join(", ")
            ),
        }),
    }
}

/// The largest magnitude a value may have, 1e150: about the square root of
/// the largest double (1.8e308), so that the model's products and squares
/// of two values (a mass times an acceleration, the energies) stay finite.
/// The largest quantity of a building (a modulus of 10^12 Pa, a mass of
/// 10^9 kg) is far below it.
pub const MAX_MAGNITUDE: f64 = 1e150;

fn finite(field: &str, v: f64) -> Result<f64, ParamError> {
    if !v.is_finite() {
        Err(ParamError::Invalid { field: field.to_string(), reason: format!("{v} is not a finite number") })
    } else if v.abs() > MAX_MAGNITUDE {
        Err(ParamError::Invalid {
            field: field.to_string(),
            reason: format!(
                "{v:e} is beyond the {MAX_MAGNITUDE:e} any quantity of a structure may have (its products would overflow)"
            ),
        })
    } else {
        Ok(v)
    }
}

impl Quantity<f64> {
    /// The value in the SI unit `si` (crate-private: the files hand out
    /// their quantities in SI, converted once where they are read).
    pub(crate) fn si(&self, field: &str, si: &str) -> Result<f64, ParamError> {
        Ok(finite(field, self.value)? * si_factor(field, &self.unit, si)?)
    }

    /// The value in SI, required to be strictly positive.
    pub(crate) fn si_positive(&self, field: &str, si: &str) -> Result<f64, ParamError> {
        let v = self.si(field, si)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(ParamError::Invalid {
                field: field.to_string(),
                reason: format!("must be positive, got {}", self.value),
            })
        }
    }
}

impl Quantity<Vec<f64>> {
    /// Every element in SI, each strictly positive.
    pub(crate) fn si_positive(&self, field: &str, si: &str) -> Result<Vec<f64>, ParamError> {
        let f = si_factor(field, &self.unit, si)?;
        self.value
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let name = format!("{field}[{i}]");
                let v = finite(&name, *v)? * f;
                if v > 0.0 {
                    Ok(v)
                } else {
                    Err(ParamError::Invalid { field: name, reason: format!("must be positive, got {v}") })
                }
            })
            .collect()
    }
}
