//! The files' checked SI values, under their readings, as the domain's
//! objects: the frame's [`FrameSpec`], its [`Rayleigh`] damping and the
//! bearings' [`BearingParams`]. `params` parses and checks the files; this
//! is where a reading of the paper's ambiguous numbers becomes a model.

use bearing::{BearingParams, G};
use frame::{ColumnMass, ColumnSection, FrameSpec, LevelRestraint, Rayleigh};
use params::ParamError;
use params::bearing_file::{BearingFile, BearingReadings, CharacterisationMass, IsolatedMass};
use params::building_file::{
    BuildingFile, ColumnMassReading, DensityReading, KBetaReading, RayleighReading, Readings, SectionReading,
    TopMassReading, kebab,
};

/// The frame model under `readings`, from the file's SI values (converted
/// and range-checked at parse time; an alternative reading can still
/// disagree with the file, and gets an error naming the field).
pub fn frame_spec(file: &BuildingFile, readings: &Readings) -> Result<FrameSpec, ParamError> {
    let f = &file.frame;
    let si = &file.si;
    let mut masses = si.floor_masses_kg.clone();
    let storeys = si.storey_heights_m.len();
    let expected = if readings.top_mass == TopMassReading::Given { storeys } else { storeys - 1 };
    if masses.len() != expected {
        return Err(ParamError::Invalid {
            field: "frame.floor_masses".into(),
            reason: format!(
                "{} masses for {storeys} storeys under the top-mass reading {}",
                masses.len(),
                kebab(&readings.top_mass)
            ),
        });
    }
    let added = si.added_mass_kg.unwrap_or(0.0);
    let top = match readings.top_mass {
        TopMassReading::EqualToFirstFloor => Some(masses[0]),
        TopMassReading::ThirdFloorLessAddedMass => Some(masses[masses.len() - 1] - added),
        TopMassReading::EqualToSecondFloor => Some(masses[1.min(masses.len() - 1)]),
        TopMassReading::None => Some(0.0),
        TopMassReading::Given => None,
    };
    masses.extend(top);
    let columns = si.column_count;
    let scale = match readings.section {
        SectionReading::TotalOfColumns => 1.0,
        SectionReading::PerColumn => columns,
    };
    let a = si.area_m2 * scale;
    let rho = readings.density.density_si(&f.density)?;
    let mass_per_length = match readings.density {
        DensityReading::VolumetricKgPerM3 => rho * a,
        DensityReading::LinearKgPerM => rho * scale,
        DensityReading::SpecificWeightNPerM3 => rho * a / G,
    };
    let k = si.k_beta_n_m_rad;
    let restraint = match readings.k_beta {
        KBetaReading::GroundedPerLevel => LevelRestraint::Grounded { k_nm_per_rad: k },
        KBetaReading::SemiRigidJoints => LevelRestraint::SemiRigidJoints { k_nm_per_rad: k },
        KBetaReading::GroundedPerLevelNmm => LevelRestraint::Grounded { k_nm_per_rad: k * 1e-3 },
    };
    Ok(FrameSpec {
        storey_heights_m: si.storey_heights_m.clone(),
        floor_masses_kg: masses,
        base_mass_kg: si.base_mass_kg,
        column: ColumnSection {
            e_pa: si.elasticity_modulus_pa,
            i_m4: si.moment_of_inertia_m4 * scale,
            a_m2: a,
            mass_per_length_kg_m: mass_per_length,
        },
        restraint,
        column_mass: match readings.column_mass {
            ColumnMassReading::Consistent => ColumnMass::Consistent,
            ColumnMassReading::Lumped => ColumnMass::Lumped,
        },
        elements_per_storey: f.elements_per_storey,
    })
}

/// Rayleigh coefficients from the measured damping of the two anchor
/// modes, at the measured frequencies or at `model_omegas_rad_s`.
pub fn rayleigh(
    file: &BuildingFile,
    reading: &RayleighReading,
    model_omegas_rad_s: &[f64],
) -> Result<Rayleigh, ParamError> {
    let z = &file.si.zeta_exp;
    let [i, j] = reading.modes.map(|m| m - 1);
    let omega = |k: usize| -> Result<f64, ParamError> {
        if reading.at_measured_frequencies {
            let fe = file.measured_frequencies_hz()?;
            let f = fe.get(k).ok_or_else(|| ParamError::Invalid {
                field: "damping.f_exp".into(),
                reason: format!("no measured frequency of mode {}", k + 1),
            })?;
            Ok(2.0 * std::f64::consts::PI * f)
        } else {
            model_omegas_rad_s.get(k).copied().ok_or_else(|| ParamError::Invalid {
                field: "readings.rayleigh.modes".into(),
                reason: format!("the model has no lateral mode {}", k + 1),
            })
        }
    };
    Rayleigh::from_anchors(omega(i)?, z[i], omega(j)?, z[j])
        .map_err(|e| ParamError::Invalid { field: "readings.rayleigh".into(), reason: e.to_string() })
}

/// The bearing carrying the equivalent mass (Figs. 8-10), under `readings`.
pub fn characterisation_bearing(file: &BearingFile, readings: &BearingReadings) -> Result<BearingParams, ParamError> {
    let (m, rollers) = (file.si.characterisation.equivalent_mass_kg, file.si.bearing.roller_mass_kg);
    let carried = match readings.characterisation_mass {
        CharacterisationMass::EquivalentMass => m,
        CharacterisationMass::EquivalentMassAndRollers => m + rollers,
    };
    let b = &file.si.bearing;
    Ok(rolling_bearing(readings, b.theta_rad, file.si.characterisation.fv_mu_r, b.d_m, carried))
}

/// The bearings under the building (Figs. 11-12): `total_mass_kg` is the
/// mass above the rollers (base plate, floors, columns), `base_mass_kg`
/// the base plate's.
pub fn isolated_bearing(
    file: &BearingFile,
    readings: &BearingReadings,
    total_mass_kg: f64,
    base_mass_kg: f64,
) -> Result<BearingParams, ParamError> {
    let carried = match readings.isolated_mass {
        IsolatedMass::StructureTotal => total_mass_kg,
        IsolatedMass::StructureWithoutBase => total_mass_kg - base_mass_kg,
        IsolatedMass::EquivalentMass => file.si.characterisation.equivalent_mass_kg,
    };
    let i = &file.si.isolated;
    Ok(rolling_bearing(readings, i.theta_rad, i.mu_r, i.d_m, carried))
}

/// A rolling bearing without the sliding device, of the files' friction
/// laws: slope (rad), rolling friction and pre-slip displacement (m),
/// carrying `carried_mass_kg`.
fn rolling_bearing(
    readings: &BearingReadings,
    theta_rad: f64,
    mu_r: f64,
    d_m: f64,
    carried_mass_kg: f64,
) -> BearingParams {
    BearingParams {
        theta_rad,
        mu_r,
        sliding_force_n: 0.0,
        d_m,
        carried_mass_kg,
        friction: readings.friction,
        sliding_friction: readings.sliding_friction,
    }
}
