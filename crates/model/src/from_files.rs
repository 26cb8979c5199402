//! The files' checked SI values, under their readings, as the domain's
//! objects: the frame's [`FrameSpec`], its [`Rayleigh`] damping and the
//! bearings' [`BearingParams`]. `params` parses and checks the files; this
//! is where a reading of the paper's ambiguous numbers becomes a model.

use bearing::{BearingParams, G};
use frame::{ColumnMass, ColumnSection, FrameSpec, LevelRestraint, Rayleigh};
use params::bearing_file::{BearingFile, BearingReadings, CharacterisationMass, IsolatedMass};
use params::building_file::{
    BuildingFile, ColumnMassReading, DensityReading, KBetaReading, RayleighReading, Readings, SectionReading,
    TopMassReading, kebab,
};
use params::{ParamError, Quantity};

/// The frame model under `readings` (validated at parse time, so the
/// conversions below cannot fail on a parsed file).
pub fn frame_spec(file: &BuildingFile, readings: &Readings) -> Result<FrameSpec, ParamError> {
    let f = &file.frame;
    let mut masses = f.floor_masses.si_positive("frame.floor_masses", "kg")?;
    let storeys = f.storey_heights.value.len();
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
    let added = || f.added_mass.as_ref().map_or(Ok(0.0), |q| q.si_positive("frame.added_mass", "kg"));
    let top = match readings.top_mass {
        TopMassReading::EqualToFirstFloor => Some(masses[0]),
        TopMassReading::ThirdFloorLessAddedMass => Some(masses[masses.len() - 1] - added()?),
        TopMassReading::EqualToSecondFloor => Some(masses[1.min(masses.len() - 1)]),
        TopMassReading::None => Some(0.0),
        TopMassReading::Given => None,
    };
    masses.extend(top);
    let columns = f.column_count.si_positive("frame.column_count", "1")?;
    let scale = match readings.section {
        SectionReading::TotalOfColumns => 1.0,
        SectionReading::PerColumn => columns,
    };
    let a = f.area.si_positive("frame.area", "m^2")? * scale;
    let rho = readings.density.density_si(&f.density)?;
    let mass_per_length = match readings.density {
        DensityReading::VolumetricKgPerM3 => rho * a,
        DensityReading::LinearKgPerM => rho * scale,
        DensityReading::SpecificWeightNPerM3 => rho * a / G,
    };
    let k = f.k_beta.si_positive("frame.k_beta", "N m/rad")?;
    let restraint = match readings.k_beta {
        KBetaReading::GroundedPerLevel => LevelRestraint::Grounded { k_nm_per_rad: k },
        KBetaReading::SemiRigidJoints => LevelRestraint::SemiRigidJoints { k_nm_per_rad: k },
        KBetaReading::GroundedPerLevelNmm => LevelRestraint::Grounded { k_nm_per_rad: k * 1e-3 },
    };
    Ok(FrameSpec {
        storey_heights_m: f.storey_heights.si_positive("frame.storey_heights", "m")?,
        floor_masses_kg: masses,
        base_mass_kg: f.base_mass.si_positive("frame.base_mass", "kg")?,
        column: ColumnSection {
            e_pa: f.elasticity_modulus.si_positive("frame.elasticity_modulus", "Pa")?,
            i_m4: f.moment_of_inertia.si_positive("frame.moment_of_inertia", "m^4")? * scale,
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
    let z = file.damping.zeta_exp.si_positive("damping.zeta_exp", "1")?;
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
    let m = file.characterisation.equivalent_mass.si_positive("characterisation.equivalent_mass", "kg")?;
    let rollers = file.bearing.roller_mass.si_positive("bearing.roller_mass", "kg")?;
    let carried = match readings.characterisation_mass {
        CharacterisationMass::EquivalentMass => m,
        CharacterisationMass::EquivalentMassAndRollers => m + rollers,
    };
    rolling_bearing(
        readings,
        (&file.bearing.theta, "bearing.theta"),
        (&file.characterisation.fv_mu_r, "characterisation.fv_mu_r"),
        (&file.bearing.d, "bearing.d"),
        carried,
    )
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
        IsolatedMass::EquivalentMass => {
            file.characterisation.equivalent_mass.si_positive("characterisation.equivalent_mass", "kg")?
        }
    };
    rolling_bearing(
        readings,
        (&file.isolated.theta, "isolated.theta"),
        (&file.isolated.mu_r, "isolated.mu_r"),
        (&file.isolated.d, "isolated.d"),
        carried,
    )
}

/// A rolling bearing without the sliding device, of the files' friction
/// laws: the slope, rolling friction and pre-slip displacement from the
/// quantities named (field, for errors), carrying `carried_mass_kg`.
fn rolling_bearing(
    readings: &BearingReadings,
    theta: (&Quantity, &str),
    mu_r: (&Quantity, &str),
    d: (&Quantity, &str),
    carried_mass_kg: f64,
) -> Result<BearingParams, ParamError> {
    Ok(BearingParams {
        theta_rad: theta.0.si_positive(theta.1, "rad")?,
        mu_r: mu_r.0.si(mu_r.1, "1")?,
        sliding_force_n: 0.0,
        d_m: d.0.si_positive(d.1, "m")?,
        carried_mass_kg,
        friction: readings.friction,
        sliding_friction: readings.sliding_friction,
    })
}
