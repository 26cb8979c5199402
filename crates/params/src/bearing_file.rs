//! `data/bearing.toml`: the roller bearing and the tests of Sections 4.1 and
//! 5.1, and the readings of their ambiguities.

use serde::{Deserialize, Serialize};

use crate::ParamError;
use crate::quantity::Quantity;

/// `data/bearing.toml`: the roller bearing and its tests.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingFile {
    /// `[bearing]`: the roller bearing as built.
    pub bearing: BearingSection,
    /// `[characterisation]`: the tests of the bearing alone (Section 4.1, Figs. 7-10).
    pub characterisation: Characterisation,
    /// `[isolated]`: the building on bearings (Section 5.1, Figs. 11-12).
    pub isolated: Isolated,
    /// `[solver]`: the integrator's tolerances and output interval.
    pub solver: Solver,
    /// `[readings]`: the chosen reading of each ambiguity of Sections 4-5.
    pub readings: BearingReadings,
    /// Every quantity above in SI, converted and range-checked once by
    /// [`BearingFile::parse`]: what the code computes with (the
    /// [`Quantity`] fields keep the value as written, its unit and source,
    /// for the report).
    #[serde(skip)]
    pub si: BearingFileSi,
}

/// `data/bearing.toml` in SI ([`BearingFile::si`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BearingFileSi {
    /// `[bearing]`.
    pub bearing: BearingSi,
    /// `[characterisation]`.
    pub characterisation: CharacterisationSi,
    /// `[isolated]`.
    pub isolated: IsolatedSi,
    /// `[solver]`.
    pub solver: SolverSi,
}

/// `[bearing]` in SI.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BearingSi {
    /// Slope of the rolling surface, rad (checked by `bearing::theta_problem`).
    pub theta_rad: f64,
    /// Pre-slip displacement d of Eq. (5), m.
    pub d_m: f64,
    /// Displacement capacity, m.
    pub capacity_m: f64,
    /// Mass of the rollers, kg.
    pub roller_mass_kg: f64,
}

/// `[characterisation]` in SI.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CharacterisationSi {
    /// Mass carried, kg.
    pub equivalent_mass_kg: f64,
    /// Amplitude of Fig. 8's cycles, m.
    pub cycle_amplitude_m: f64,
    /// Initial displacement of Fig. 9, m.
    pub fv_initial_displacement_m: f64,
    /// Rolling friction coefficient of Fig. 9, in [0, 1).
    pub fv_mu_r: f64,
    /// Duration of Fig. 9, s.
    pub fv_duration_s: f64,
    /// Frequency of Fig. 10's base motion, Hz.
    pub fov_frequency_hz: f64,
    /// Amplitude of that base acceleration, m/s^2.
    pub fov_amplitude_m_s2: f64,
    /// Duration of Fig. 10, s.
    pub fov_duration_s: f64,
}

/// `[isolated]` in SI.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct IsolatedSi {
    /// Initial displacement of the pull test (Fig. 11), m.
    pub u0_m: f64,
    /// Rolling friction coefficient under the building, in [0, 1).
    pub mu_r: f64,
    /// Pre-slip displacement d under the building, m.
    pub d_m: f64,
    /// Slope under the building, rad.
    pub theta_rad: f64,
    /// Duration of Fig. 11, s.
    pub fv_duration_s: f64,
    /// Upper frequency of Fig. 12's random base motion, Hz.
    pub random_band_max_hz: f64,
    /// Its rms acceleration, m/s^2.
    pub random_rms_m_s2: f64,
    /// Its duration, s.
    pub random_duration_s: f64,
    /// Its seed.
    pub random_seed: u64,
}

/// `[solver]` in SI.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SolverSi {
    /// Relative tolerance (1).
    pub rtol: f64,
    /// Absolute tolerance (m, m/s).
    pub atol: f64,
    /// Interval of the output samples, s.
    pub output_interval_s: f64,
}

/// The roller bearing as built (Section 4.1).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingSection {
    /// Slope of the rolling surface (deg in the file).
    pub theta: Quantity,
    /// Pre-slip (transition) displacement d of Eq. (5) (mm in the file).
    pub d: Quantity,
    /// Displacement capacity of the bearing (mm in the file).
    pub capacity: Quantity,
    /// Mass of the rollers (g in the file).
    pub roller_mass: Quantity,
}

/// The tests of the bearing alone (Section 4.1).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Characterisation {
    /// Mass carried in the characterisation tests, kg.
    pub equivalent_mass: Quantity,
    /// Amplitude of the force-displacement cycles of Fig. 8.
    pub cycle_amplitude: Quantity,
    /// Initial displacement of the free-vibration test (Fig. 9).
    pub fv_initial_displacement: Quantity,
    /// Rolling friction coefficient of the free-vibration test (Fig. 9).
    pub fv_mu_r: Quantity,
    /// Duration simulated for Fig. 9.
    pub fv_duration: Quantity,
    /// Frequency of the harmonic base motion of Fig. 10.
    pub fov_frequency: Quantity,
    /// Amplitude of that base acceleration (g0 in the file).
    pub fov_amplitude: Quantity,
    /// Duration simulated for Fig. 10.
    pub fov_duration: Quantity,
}

/// The building on bearings (Section 5.1).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Isolated {
    /// Initial displacement of the pull test (Fig. 11).
    pub u0: Quantity,
    /// Rolling friction coefficient of the bearings under the building.
    pub mu_r: Quantity,
    /// Pre-slip displacement d of Eq. (5) under the building.
    pub d: Quantity,
    /// Slope of the bearings under the building.
    pub theta: Quantity,
    /// Duration simulated for Fig. 11.
    pub fv_duration: Quantity,
    /// Upper frequency of the random base motion of Fig. 12.
    pub random_band_max: Quantity,
    /// Its rms acceleration (g0 in the file).
    pub random_rms: Quantity,
    /// Its duration.
    pub random_duration: Quantity,
    /// Its seed.
    pub random_seed: Quantity,
}

/// How the equations of motion on bearings are solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolverMethod {
    /// Exactly, region by region of the piecewise-linear bearing laws
    /// (event-driven matrix exponentials; no tolerance).
    #[default]
    Exact,
    /// By adaptive TR-BDF2 at the file's rtol and atol (the cross-check,
    /// and the method for laws that are not piecewise linear).
    Trbdf2,
    /// By the paper's integrator as Matlab documents ode23tb, with the
    /// file's rtol and atol as RelTol and AbsTol (Matlab's defaults: 1e-3
    /// and 1e-6): a reading of how the paper computed, not an exact answer.
    Ode23tb,
}

/// The integrator of the bearing tests.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Solver {
    /// `exact` (the default) or `trbdf2`.
    #[serde(default)]
    pub method: SolverMethod,
    /// Relative tolerance of TR-BDF2.
    pub rtol: Quantity,
    /// Absolute tolerance (m, m/s).
    pub atol: Quantity,
    /// Interval of the output samples.
    pub output_interval: Quantity,
}

/// The mass m_t of Eqs. (2)-(3) for the bearing with the equivalent mass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CharacterisationMass {
    /// The 7.58 kg alone.
    EquivalentMass,
    /// The 7.58 kg and the rollers.
    EquivalentMassAndRollers,
}

/// The mass m_t of Eqs. (2)-(3) under the building.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IsolatedMass {
    /// Everything above the rollers: base plate, floors and columns.
    StructureTotal,
    /// The frame without the base plate.
    StructureWithoutBase,
    /// The 7.58 kg "equivalent mass" of the characterisation tests.
    EquivalentMass,
}

/// Which acceleration "the RB responds with" in the forced test (Fig. 10).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FovAcceleration {
    /// The absolute acceleration of the bearing.
    Absolute,
    /// Its acceleration relative to the table.
    Relative,
}

/// What "pulling the base" to u0 displaces (Fig. 11).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Pull {
    /// The whole building moves with the base (a slow pull deforms nothing).
    WholeBuilding,
    /// Only the base DOF; the floors start at rest at zero.
    BaseOnly,
}

/// The damping matrix of the building on bearings (one enum for the files
/// and the models).
pub use frame::IsolatedDamping;

/// The chosen reading of each ambiguity of Sections 4-5.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingReadings {
    /// The rollers' Sng (Eq. 3): pre-slip or velocity threshold.
    pub friction: bearing::FrictionModel,
    /// The sliding device's Sng (Eq. 4); see `bearing::BearingParams::sliding_friction`.
    pub sliding_friction: bearing::FrictionModel,
    /// Which mass the bearing carries in Figs. 8-10.
    pub characterisation_mass: CharacterisationMass,
    /// Which mass the bearings carry under the building (m_t).
    pub isolated_mass: IsolatedMass,
    /// Which acceleration Fig. 10 shows.
    pub fov_acceleration: FovAcceleration,
    /// What the pull of Fig. 11 displaces.
    pub pull: Pull,
    /// How the building on bearings is damped.
    pub isolated_damping: IsolatedDamping,
}

impl BearingFile {
    /// Parses `text`, converts every quantity to SI and range-checks it once
    /// ([`BearingFile::si`]); errors name `origin` and the field.
    pub fn parse(text: &str, origin: &str) -> Result<Self, ParamError> {
        let mut file: BearingFile = toml::from_str(text)
            .map_err(|e| crate::layout::error::<BearingFile>(text, origin, crate::template::BEARING_TOML, e))?;
        file.si = file.to_si().map_err(|e| e.in_file(origin))?;
        Ok(file)
    }

    fn to_si(&self) -> Result<BearingFileSi, ParamError> {
        let b = &self.bearing;
        let bearing = BearingSi {
            theta_rad: slope(&b.theta, "bearing.theta")?,
            d_m: b.d.si_positive("bearing.d", "m")?,
            capacity_m: b.capacity.si_positive("bearing.capacity", "m")?,
            roller_mass_kg: b.roller_mass.si_positive("bearing.roller_mass", "kg")?,
        };
        let c = &self.characterisation;
        let characterisation = CharacterisationSi {
            equivalent_mass_kg: c.equivalent_mass.si_positive("characterisation.equivalent_mass", "kg")?,
            cycle_amplitude_m: c.cycle_amplitude.si_positive("characterisation.cycle_amplitude", "m")?,
            fv_initial_displacement_m: c
                .fv_initial_displacement
                .si_positive("characterisation.fv_initial_displacement", "m")?,
            fv_mu_r: unit_interval(&c.fv_mu_r, "characterisation.fv_mu_r")?,
            fv_duration_s: c.fv_duration.si_positive("characterisation.fv_duration", "s")?,
            fov_frequency_hz: c.fov_frequency.si_positive("characterisation.fov_frequency", "Hz")?,
            fov_amplitude_m_s2: c.fov_amplitude.si_positive("characterisation.fov_amplitude", "m/s^2")?,
            fov_duration_s: c.fov_duration.si_positive("characterisation.fov_duration", "s")?,
        };
        let i = &self.isolated;
        let seed = i.random_seed.si("isolated.random_seed", "1")?;
        if seed < 0.0 || seed.fract() != 0.0 || seed > 9.0e15 {
            return Err(ParamError::Invalid {
                field: "isolated.random_seed".into(),
                reason: "must be a whole number >= 0".into(),
            });
        }
        let isolated = IsolatedSi {
            u0_m: i.u0.si_positive("isolated.u0", "m")?,
            mu_r: unit_interval(&i.mu_r, "isolated.mu_r")?,
            d_m: i.d.si_positive("isolated.d", "m")?,
            theta_rad: slope(&i.theta, "isolated.theta")?,
            fv_duration_s: i.fv_duration.si_positive("isolated.fv_duration", "s")?,
            random_band_max_hz: i.random_band_max.si_positive("isolated.random_band_max", "Hz")?,
            random_rms_m_s2: i.random_rms.si_positive("isolated.random_rms", "m/s^2")?,
            random_duration_s: i.random_duration.si_positive("isolated.random_duration", "s")?,
            random_seed: seed as u64,
        };
        let solver = SolverSi {
            rtol: self.solver.rtol.si_positive("solver.rtol", "1")?,
            atol: self.solver.atol.si_positive("solver.atol", "1")?,
            output_interval_s: self.solver.output_interval.si_positive("solver.output_interval", "s")?,
        };
        Ok(BearingFileSi { bearing, characterisation, isolated, solver })
    }
}

fn unit_interval(q: &Quantity, field: &str) -> Result<f64, ParamError> {
    let v = q.si(field, "1")?;
    if (0.0..1.0).contains(&v) {
        Ok(v)
    } else {
        Err(ParamError::Invalid {
            field: field.into(),
            reason: format!("a friction coefficient must lie in [0, 1), got {v}"),
        })
    }
}

/// A bearing's slope in rad, checked by `bearing::theta_problem` (the one
/// check, for the bearing file and the study's designs alike).
pub(crate) fn slope(q: &Quantity, field: &str) -> Result<f64, ParamError> {
    let theta = q.si(field, "rad")?;
    match bearing::theta_problem(theta) {
        Some(reason) => Err(ParamError::Invalid {
            field: field.into(),
            reason: format!("{reason} (as written: {} {})", q.value, q.unit),
        }),
        None => Ok(theta),
    }
}
