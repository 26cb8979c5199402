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
    /// Parses and validates `text`; errors name `origin` and the field.
    pub fn parse(text: &str, origin: &str) -> Result<Self, ParamError> {
        let file: BearingFile = toml::from_str(text)
            .map_err(|e| crate::layout::error::<BearingFile>(text, origin, crate::template::BEARING_TOML, e))?;
        file.validate().map_err(|e| e.in_file(origin))?;
        Ok(file)
    }

    fn validate(&self) -> Result<(), ParamError> {
        let b = &self.bearing;
        slope(&b.theta, "bearing.theta")?;
        b.d.si_positive("bearing.d", "m")?;
        b.capacity.si_positive("bearing.capacity", "m")?;
        b.roller_mass.si_positive("bearing.roller_mass", "kg")?;
        let c = &self.characterisation;
        c.equivalent_mass.si_positive("characterisation.equivalent_mass", "kg")?;
        c.cycle_amplitude.si_positive("characterisation.cycle_amplitude", "m")?;
        c.fv_initial_displacement.si_positive("characterisation.fv_initial_displacement", "m")?;
        unit_interval(&c.fv_mu_r, "characterisation.fv_mu_r")?;
        c.fv_duration.si_positive("characterisation.fv_duration", "s")?;
        c.fov_frequency.si_positive("characterisation.fov_frequency", "Hz")?;
        c.fov_amplitude.si_positive("characterisation.fov_amplitude", "m/s^2")?;
        c.fov_duration.si_positive("characterisation.fov_duration", "s")?;
        let i = &self.isolated;
        i.u0.si_positive("isolated.u0", "m")?;
        unit_interval(&i.mu_r, "isolated.mu_r")?;
        i.d.si_positive("isolated.d", "m")?;
        slope(&i.theta, "isolated.theta")?;
        i.fv_duration.si_positive("isolated.fv_duration", "s")?;
        i.random_band_max.si_positive("isolated.random_band_max", "Hz")?;
        i.random_rms.si_positive("isolated.random_rms", "m/s^2")?;
        i.random_duration.si_positive("isolated.random_duration", "s")?;
        let seed = i.random_seed.si("isolated.random_seed", "1")?;
        if seed < 0.0 || seed.fract() != 0.0 || seed > 9.0e15 {
            return Err(ParamError::Invalid {
                field: "isolated.random_seed".into(),
                reason: "must be a whole number >= 0".into(),
            });
        }
        self.solver.rtol.si_positive("solver.rtol", "1")?;
        self.solver.atol.si_positive("solver.atol", "1")?;
        self.solver.output_interval.si_positive("solver.output_interval", "s")?;
        Ok(())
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

/// A bearing's slope, checked by `bearing::theta_problem` (the one check).
fn slope(q: &Quantity, field: &str) -> Result<(), ParamError> {
    match bearing::theta_problem(q.si(field, "rad")?) {
        Some(reason) => Err(ParamError::Invalid {
            field: field.into(),
            reason: format!("{reason} (as written: {} {})", q.value, q.unit),
        }),
        None => Ok(()),
    }
}

/// The value of a parsed quantity in SI, for fields validated at parse time.
pub fn si(q: &Quantity, field: &str, unit: &str) -> f64 {
    q.si(field, unit).unwrap_or_else(|e| unreachable!("validated at parse time: {e}"))
}
